//! Recorded traces: `.npy` (one input), `.npz` (one array per input name),
//! `.csv` (scalar inputs by column name).

use crate::npy;
use etl_runtime::table::InputKind;
use std::path::Path;

/// A finite trace: `len` frames, each `frame_len` floats laid out as the
/// monitor expects (inputs in declaration order).
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    frame_len: usize,
    data: Vec<f32>,
    len: usize,
    /// For a CSV trace, each frame's line in the file (1-based), for reports.
    lines: Vec<usize>,
}

impl Trace {
    /// A trace from concatenated frames.
    ///
    /// # Panics
    /// If `data.len()` is not a multiple of `frame_len`, or `frame_len` is 0.
    pub fn from_frames(frame_len: usize, data: Vec<f32>) -> Trace {
        assert!(frame_len > 0 && data.len().is_multiple_of(frame_len), "trace data is not whole frames");
        Trace { frame_len, len: data.len() / frame_len, data, lines: vec![] }
    }
    /// The line of the file that frame `t` came from, for a CSV trace.
    pub fn source_line(&self, t: usize) -> Option<usize> {
        self.lines.get(t).copied()
    }
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether the trace has no frames.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    /// Floats per frame.
    pub fn frame_len(&self) -> usize {
        self.frame_len
    }
    /// Frame `t`.
    pub fn frame(&self, t: usize) -> &[f32] {
        &self.data[t * self.frame_len..(t + 1) * self.frame_len]
    }
    /// All frames.
    pub fn frames(&self) -> impl Iterator<Item = &[f32]> {
        self.data.chunks_exact(self.frame_len)
    }
    /// Frames `range` as a trace of their own.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Trace {
        let data = self.data[range.start * self.frame_len..range.end * self.frame_len].to_vec();
        let lines = self.lines.get(range.clone()).map_or(vec![], <[usize]>::to_vec);
        Trace { frame_len: self.frame_len, len: range.len(), data, lines }
    }
}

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

/// Shape expected of an input's array in a trace file.
fn expected_shape(kind: InputKind) -> String {
    match kind {
        InputKind::Scalar => "(n,)".into(),
        InputKind::Vector { dims } => format!("(n, {dims})"),
        InputKind::Patches { patches, dims } => format!("(n, {patches}, {dims})"),
    }
}

/// Frame count of `a` if it is a trace of `kind`.
fn frames_of(a: &npy::Array, kind: InputKind) -> Option<usize> {
    let n = *a.shape.first()?;
    let ok = match (kind, &a.shape[1..]) {
        (InputKind::Scalar, []) | (InputKind::Scalar, [1]) => true,
        (InputKind::Vector { dims }, [d]) => *d == dims as usize,
        (InputKind::Patches { patches, dims }, [p, d]) => *p == patches as usize && *d == dims as usize,
        _ => false,
    };
    ok.then_some(n)
}

/// Loads a trace for inputs `(name, kind)` (declaration order) from `path`,
/// choosing the format by extension.
///
/// # Errors
/// A message saying which input is missing or has the wrong shape, or why the
/// file could not be read.
pub fn load(path: &Path, inputs: &[(String, InputKind)]) -> Result<Trace, String> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    let frame_len: usize = inputs.iter().map(|(_, k)| k.len()).sum();
    if inputs.is_empty() {
        return Err("the spec declares no inputs, so no trace can feed it".into());
    }
    let arrays: Vec<npy::Array> = match ext.as_str() {
        "npy" => {
            if inputs.len() != 1 {
                let names: Vec<&str> = inputs.iter().map(|(n, _)| n.as_str()).collect();
                return Err(format!(
                    "a .npy trace holds one input, but the spec has {} ({}); save an .npz with one array per input name",
                    inputs.len(),
                    names.join(", ")
                ));
            }
            vec![npy::load_npy(path)?]
        }
        "npz" => {
            let have = npy::npz_names(path)?;
            if let Some((name, _)) = inputs.iter().find(|(name, _)| !have.contains(name)) {
                return Err(format!("the .npz has no array `{name}` (it has: {})", have.join(", ")));
            }
            let names: Vec<&str> = inputs.iter().map(|(n, _)| n.as_str()).collect();
            npy::load_npz_arrays(path, &names)?.into_iter().map(|(_, a)| a).collect()
        }
        "csv" => return load_csv(path, inputs),
        _ => return Err(format!("unknown trace format `.{ext}`: expected .npy, .npz or .csv")),
    };
    let mut len = None;
    for ((name, kind), a) in inputs.iter().zip(&arrays) {
        let n = frames_of(a, *kind).ok_or_else(|| {
            format!("input `{name}` needs an array of shape {}, found {}", expected_shape(*kind), a.shape_text())
        })?;
        match len {
            Some(m) if m != n => return Err(format!("input `{name}` has {n} frames but an earlier input has {m}")),
            _ => len = Some(n),
        }
    }
    let len = len.unwrap_or(0);
    let mut data = Vec::with_capacity(len * frame_len);
    for t in 0..len {
        for ((_, kind), a) in inputs.iter().zip(&arrays) {
            let k = kind.len();
            data.extend_from_slice(&a.data[t * k..(t + 1) * k]);
        }
    }
    Ok(Trace { frame_len, data, len, lines: vec![] })
}

fn load_csv(path: &Path, inputs: &[(String, InputKind)]) -> Result<Trace, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or("the CSV file is empty")?;
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut picks = Vec::new();
    for (name, kind) in inputs {
        if *kind != InputKind::Scalar {
            return Err(format!(
                "input `{name}` is an embedding; CSV traces hold scalar inputs only (use .npy or .npz)"
            ));
        }
        let c = columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| format!("the CSV has no column `{name}` (columns: {})", columns.join(", ")))?;
        picks.push(c);
    }
    let mut data = Vec::new();
    let mut rows = Vec::new();
    for (lineno, line) in lines {
        rows.push(lineno + 1);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        for (&c, (name, _)) in picks.iter().zip(inputs) {
            let cell = cells.get(c).ok_or_else(|| format!("line {}: missing column `{name}`", lineno + 1))?;
            let v: f32 = cell
                .parse()
                .map_err(|_| format!("line {}: `{cell}` in column `{name}` is not a number", lineno + 1))?;
            data.push(v);
        }
    }
    Ok(Trace { frame_len: inputs.len(), len: data.len() / inputs.len(), data, lines: rows })
}
