//! Which frames the streaming monitor accepts, decided on the host: what
//! `etlc eval` rejects exactly as `etlc run` does, and the words both use.

use etl_runtime::table::InputKind;

/// Why a frame cannot be monitored. `etlc run` (from the runtime's
/// [`FrameError`](etl_runtime::FrameError)) and `etlc eval` (from
/// [`check_frame`]) report a rejected frame with this, so both say the same.
#[derive(Clone, Debug, PartialEq)]
pub enum BadFrame {
    /// Value `index` of input `input` is NaN or infinite.
    NonFinite {
        /// Position in the input (a flat index into its embedding or patches).
        index: usize,
        /// The input it belongs to.
        input: String,
    },
    /// A `normalized` input whose embedding (or a patch) has no unit norm.
    NotNormalized {
        /// The input.
        input: String,
    },
    /// A scalar outside its declared `in [lo, hi]`.
    OutOfBounds {
        /// The input.
        input: String,
        /// Its value.
        value: f32,
        /// The declared bounds.
        bounds: etl_runtime::table::Range,
    },
    /// A distance that is not finite although the values are: they overflow
    /// `f32` arithmetic (e.g. 3e38 under `cos`).
    Overflow {
        /// The distance, as written in a spec: `cos(z, kitchen)`.
        distance: String,
    },
    /// Not in the log at all: an MCAP log's gap at the spec's rate.
    Missing,
    /// Anything else the runtime refuses (its own words).
    Other(String),
}

impl std::fmt::Display for BadFrame {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BadFrame::NonFinite { index, input } => write!(f, "value {index} of input `{input}` is NaN or infinite"),
            BadFrame::NotNormalized { input } => {
                write!(f, "input `{input}` is declared normalized but its norm is not 1")
            }
            BadFrame::OutOfBounds { input, value, bounds } => {
                write!(f, "input `{input}` = {value} is outside its declared bounds [{}, {}]", bounds.lo, bounds.hi)
            }
            BadFrame::Overflow { distance } => {
                write!(f, "{distance} is not finite: the values overflow f32 arithmetic")
            }
            BadFrame::Missing => f.write_str("missing from the log (its times skip it at the spec's rate)"),
            BadFrame::Other(why) => f.write_str(why),
        }
    }
}

/// The input that float `index` of a frame belongs to, and the index within it.
pub fn input_at<'a>(inputs: impl IntoIterator<Item = (&'a str, InputKind)>, index: usize) -> (String, usize) {
    let mut start = 0;
    for (name, kind) in inputs {
        if index < start + kind.len() {
            return (name.to_string(), index - start);
        }
        start += kind.len();
    }
    ("?".into(), index)
}

impl BadFrame {
    /// Float `index` of a frame for `inputs` is NaN or infinite.
    pub fn non_finite<'a>(inputs: impl IntoIterator<Item = (&'a str, InputKind)>, index: usize) -> BadFrame {
        let (input, index) = input_at(inputs, index);
        BadFrame::NonFinite { index, input }
    }
}

/// [`check_frame`] for frame `t` of a loaded trace: a frame missing from its
/// log (an MCAP log's gap, [`super::Trace::is_missing`]) is refused as
/// [`BadFrame::Missing`] before its (NaN) values are looked at.
///
/// # Errors
/// Why the frame is refused.
pub fn check_trace_frame(program: &crate::hir::Program, trace: &super::Trace, t: usize) -> Result<(), BadFrame> {
    if trace.is_missing(t) { Err(BadFrame::Missing) } else { check_frame(program, trace.frame(t)) }
}

/// What the streaming monitor would say of `frame` for `program`: `Ok` if it
/// accepts it, else why not — the same checks in the same order as
/// [`etl_runtime::check_frame`] and the monitor's distances: every value
/// finite, the inputs' declarations, every distance the specs use finite.
/// `etlc eval` treats a frame this refuses as `etlc run` does.
///
/// # Errors
/// Why the frame is refused.
pub fn check_frame(program: &crate::hir::Program, frame: &[f32]) -> Result<(), BadFrame> {
    let inputs = || program.inputs.iter().map(|i| (i.name.as_str(), i.kind));
    if let Some(index) = frame.iter().position(|v| !v.is_finite()) {
        return Err(BadFrame::non_finite(inputs(), index));
    }
    let mut at = 0;
    for input in &program.inputs {
        let values = &frame[at..at + input.kind.len()];
        at += input.kind.len();
        let rows = match input.kind {
            InputKind::Patches { dims, .. } => dims as usize,
            InputKind::Scalar | InputKind::Vector { .. } => values.len().max(1),
        };
        if input.normalized && !values.chunks(rows).all(etl_runtime::distance::is_unit) {
            return Err(BadFrame::NotNormalized { input: input.name.clone() });
        }
        if input.kind == InputKind::Scalar && !input.bounds.contains(values[0]) {
            return Err(BadFrame::OutOfBounds { input: input.name.clone(), value: values[0], bounds: input.bounds });
        }
    }
    for signal in program.distance_signals() {
        let crate::hir::Signal::Dist { metric, input, target } = signal else { continue };
        let at = program.input_offset(input);
        let x = &frame[at..at + program.inputs[input.index()].kind.len()];
        if !etl_runtime::distance::to_target(metric, x, &program.targets[target.index()].view()).is_finite() {
            let distance = format!(
                "{}({}, {})",
                metric.name(),
                program.inputs[input.index()].name,
                program.targets[target.index()].name
            );
            return Err(BadFrame::Overflow { distance });
        }
    }
    Ok(())
}
