//! A frame's checks (length, finite values, the inputs' declarations) and its
//! signals (scalar inputs and distances), computed into the value slots.

use super::FrameError;
use crate::distance;
use crate::table::{InputId, InputKind, MonitorTable, NodeId, NodeRecord};

/// Who finds a NaN or an infinity in a frame's embeddings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum FiniteCheck {
    /// The frame check reads every value.
    Frame,
    /// Every embedding input is read whole by an L1, L2 or cosine distance,
    /// and those turn any NaN or infinity in it into a non-finite distance
    /// (a sum with a NaN term is NaN; with an infinite non-negative term,
    /// infinite; a cosine with an infinite norm, NaN; and the minimum or
    /// maximum over a target set keeps a non-finite value non-finite, starting
    /// from ±inf). So the frame check reads only the scalars, and a
    /// non-finite distance sends the frame through the full check — which
    /// tells a bad frame (`NonFinite`) from distances that overflow. This
    /// saves a pass over every embedding, which is the first to touch it.
    Distances,
}

/// [`FiniteCheck::Distances`] if every embedding input is read whole by an
/// L1, L2 or cosine distance node (and there is one), else `Frame`.
pub(super) fn finite_check(table: &MonitorTable<'_>) -> FiniteCheck {
    let signals = &table.node_records()[..table.signal_count().min(table.node_records().len())];
    let read_whole = |input: InputId| {
        signals
            .iter()
            .map(NodeRecord::new)
            .any(|r| r.is_dist() && r.dist_input() == input && r.metric().is_some_and(|m| m.propagates_non_finite()))
    };
    let inputs = (0..table.input_count()).map(|i| (InputId(i as u32), table.input_slot(InputId(i as u32)).0));
    let mut embeddings = inputs.filter(|&(_, kind)| kind != InputKind::Scalar).peekable();
    if embeddings.peek().is_some() && embeddings.all(|(i, _)| read_whole(i)) {
        FiniteCheck::Distances
    } else {
        FiniteCheck::Frame
    }
}

/// Checks `frame` and computes every signal node's value into
/// `out[i * stride + j]`: [`check_frame`] and [`signals`], with the embeddings'
/// finite check left to the distances when `finite` says they do it.
#[inline]
pub(super) fn accept(
    table: &MonitorTable<'_>,
    finite: FiniteCheck,
    frame: &[f32],
    out: &mut [u32],
    stride: usize,
    j: usize,
) -> Result<(), FrameError> {
    if finite == FiniteCheck::Frame {
        check_frame(table, frame)?;
        return signals(table, frame, out, stride, j);
    }
    let scalars_ok = frame.len() == table.frame_len()
        && (0..table.input_count()).all(|i| {
            let (kind, offset) = table.input_slot(InputId(i as u32));
            kind != InputKind::Scalar || frame.get(offset).is_some_and(|v| v.is_finite())
        });
    if !scalars_ok || (table.has_declarations() && check_declarations(table, frame).is_err()) {
        // A declaration fails on a NaN too: the full check names the right
        // error (and it fails, as these checks are a part of it).
        check_frame(table, frame)?;
        return signals(table, frame, out, stride, j);
    }
    match signals(table, frame, out, stride, j) {
        Err(bad @ FrameError::BadDistance { .. }) => recheck(table, frame, bad),
        other => other,
    }
}

/// A distance came out non-finite: either the frame has a NaN or an infinity
/// (rejected as `NonFinite`), or its finite values overflowed `f32`
/// arithmetic (rejected as `BadDistance`).
#[cold]
#[inline(never)]
fn recheck(table: &MonitorTable<'_>, frame: &[f32], bad: FrameError) -> Result<(), FrameError> {
    check_frame(table, frame)?;
    Err(bad)
}

/// Every signal node's value for `frame` into `out[i * stride + j]`. A
/// distance that is not finite (NaN or infinite: the frame's values overflow
/// `f32` arithmetic, or hold a NaN or an infinity) refuses the frame as
/// `BadDistance`: a distance outside its metric's range is no measurement,
/// and the early verdicts' bounds hold only inside that range.
///
/// Consecutive distance nodes of one input and metric (the compiler emits an
/// input's distances together) go through [`distance::to_targets`] in groups:
/// the input's norm once, several targets per pass over the embedding — the
/// same bits as one [`distance::to_target`] each, which the reference
/// evaluator calls.
fn signals(
    table: &MonitorTable<'_>,
    frame: &[f32],
    out: &mut [u32],
    stride: usize,
    j: usize,
) -> Result<(), FrameError> {
    /// Distance nodes computed together (a multiple of the AVX-512 kernel's four).
    const GROUP: usize = 16;
    let records = table.node_records();
    let signals = records.get(..table.signal_count()).unwrap_or(&[]);
    let (target_records, floats) = (table.target_records(), table.target_floats());
    // The last input whose norm was computed, and that norm (cosine metrics).
    let mut norm_of: Option<(InputId, f32)> = None;
    let mut i = 0;
    while let Some(r) = signals.get(i).map(NodeRecord::new) {
        if !r.is_dist() {
            // A scalar input (a validated table has nothing else here).
            let value = if r.is_input() { frame.get(table.input_offset(r.scalar_input())) } else { None };
            out[i * stride + j] = value.copied().unwrap_or(0.0).to_bits();
            i += 1;
            continue;
        }
        let Some(metric) = r.metric() else {
            // The loader rejects unknown metrics.
            i += 1;
            continue;
        };
        let x = r.dist_input();
        // The run of distances of the same input and metric that starts here.
        let n = signals[i..].iter().take(GROUP).take_while(|s| r.same_distance(NodeRecord::new(s))).count();
        let targets: [_; GROUP] =
            core::array::from_fn(|k| signals.get(i + k).map_or(0, |s| NodeRecord::new(s).target().index()));
        let (kind, offset) = table.input_slot(x);
        let xs = frame.get(offset..offset + kind.len()).unwrap_or(&[]);
        let x_norm = match norm_of {
            _ if !metric.needs_norm() => 0.0,
            Some((y, norm)) if y == x => norm,
            _ => {
                let norm = distance::norm(xs);
                norm_of = Some((x, norm));
                norm
            }
        };
        let mut values = [0.0f32; GROUP];
        let none = [0; crate::table::TARGET_WORDS];
        let target = |k: usize| target_records.get(targets[k]).unwrap_or(&none);
        distance::to_targets_with(
            metric,
            xs,
            x_norm,
            |k| crate::table::target_embeddings(target(k), floats),
            &mut values[..n],
        );
        for (k, value) in values[..n].iter().enumerate() {
            if !value.is_finite() {
                return Err(FrameError::BadDistance { node: NodeId((i + k) as u32) });
            }
            out[(i + k) * stride + j] = value.to_bits();
        }
        i += n;
    }
    Ok(())
}

/// Checks a frame against a table without stepping anything: its length,
/// finite values, and the inputs' declarations (`normalized`, `in [lo, hi]`).
/// [`Monitor::step`](super::Monitor::step) runs the same checks; a transport calls this first to
/// tell a rejected frame from an accepted one before it touches any state.
///
/// # Errors
/// The [`FrameError`] that [`Monitor::step`](super::Monitor::step) would return (never `BadDistance`
/// or `Finished`, which depend on the monitor).
#[inline]
pub fn check_frame(table: &MonitorTable<'_>, frame: &[f32]) -> Result<(), FrameError> {
    if frame.len() != table.frame_len() || !all_finite(frame) {
        return Err(frame_error(table, frame));
    }
    if !table.has_declarations() {
        return Ok(());
    }
    check_declarations(table, frame)
}

/// Why a frame of the wrong length or with a non-finite value is rejected
/// (kept out of the accepting path).
#[cold]
pub(super) fn frame_error(table: &MonitorTable<'_>, frame: &[f32]) -> FrameError {
    if frame.len() != table.frame_len() {
        return FrameError::WrongLength { expected: table.frame_len(), found: frame.len() };
    }
    FrameError::NonFinite { index: frame.iter().position(|v| !v.is_finite()).unwrap_or(0) }
}

/// The inputs' declarations (`normalized`, `in [lo, hi]`) for a frame of the
/// right length and finite values.
fn check_declarations(table: &MonitorTable<'_>, frame: &[f32]) -> Result<(), FrameError> {
    for i in 0..table.input_count() {
        let id = InputId(i as u32);
        let info = table.input_info(id);
        let (kind, offset) = table.input_slot(id);
        let values = &frame[offset..offset + kind.len()];
        if info.normalized && !unit_rows(values, info.kind) {
            return Err(FrameError::NotNormalized { input: id });
        }
        if info.kind == InputKind::Scalar && !info.bounds.contains(values[0]) {
            return Err(FrameError::OutOfBounds { input: id });
        }
    }
    Ok(())
}

/// Whether no value is NaN or infinite. Chunks of 16 without an early exit
/// inside, so the compiler vectorises the test: 4× faster than `position` on a
/// 768-float frame (60 against 245 ns, measured), which only runs to find the
/// index once a frame is known to be bad.
#[inline(always)]
pub(super) fn all_finite(frame: &[f32]) -> bool {
    if frame.len() < 16 {
        // A few scalars: the plain loop, without the chunking's set-up.
        return frame.iter().all(|v| v.is_finite());
    }
    all_finite_chunked(frame)
}

fn all_finite_chunked(frame: &[f32]) -> bool {
    let (chunks, rest) = frame.as_chunks::<16>();
    !chunks.iter().any(|c| c.iter().fold(false, |bad, v| bad | !v.is_finite())) && rest.iter().all(|v| v.is_finite())
}

/// Whether every row (the embedding, or each patch) has norm 1 within tolerance.
fn unit_rows(values: &[f32], kind: InputKind) -> bool {
    let cols = match kind {
        InputKind::Patches { dims, .. } => dims as usize,
        InputKind::Scalar | InputKind::Vector { .. } => values.len().max(1),
    };
    values.chunks(cols).all(distance::is_unit)
}
