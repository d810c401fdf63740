//! Recorded traces: `.npy` (one input), `.npz` (one array per input name),
//! `.csv` (scalar inputs by column name), `.mcap` (robot logs, one topic per
//! input; the `mcap` feature) — read whole ([`load`], a [`Trace`])
//! or a frame at a time ([`Frames`], what `etlc run` does, in memory
//! independent of the trace's length).

mod check;
mod csv;
mod frames;
#[cfg(feature = "mcap")]
pub mod mcap;
#[cfg(feature = "mcap")]
mod mcap_records;
pub mod ros2;

pub use check::{BadFrame, check_frame, check_trace_frame, input_at};
pub use frames::Frames;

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
    /// The frames missing from an MCAP log (ascending): their values are NaN.
    missing: Vec<usize>,
}

impl Trace {
    /// A trace from concatenated frames.
    ///
    /// # Panics
    /// If `data.len()` is not a multiple of `frame_len`, or `frame_len` is 0.
    pub fn from_frames(frame_len: usize, data: Vec<f32>) -> Trace {
        assert!(frame_len > 0 && data.len().is_multiple_of(frame_len), "trace data is not whole frames");
        Trace { frame_len, len: data.len() / frame_len, data, lines: vec![], missing: vec![] }
    }
    /// A trace of `len` frames of `frame_len` floats.
    fn from_parts(frame_len: usize, data: Vec<f32>, len: usize) -> Trace {
        Trace { frame_len, data, len, lines: vec![], missing: vec![] }
    }
    /// The line of the file that frame `t` came from, for a CSV trace.
    pub fn source_line(&self, t: usize) -> Option<usize> {
        self.lines.get(t).copied()
    }
    /// Whether frame `t` is missing from the log it came from (an MCAP log's
    /// gap, see [`Frames::missing_before`]): its values are NaN, and the
    /// monitor treats it as a rejected frame.
    pub fn is_missing(&self, t: usize) -> bool {
        self.missing.binary_search(&t).is_ok()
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
        let missing = self.missing.iter().filter(|t| range.contains(t)).map(|t| t - range.start).collect();
        Trace { frame_len: self.frame_len, len: range.len(), data, lines, missing }
    }
}

/// Shape expected of an input's array in a trace file.
fn expected_shape(kind: InputKind) -> String {
    match kind {
        InputKind::Scalar => "(n,)".into(),
        InputKind::Vector { dims } => format!("(n, {dims})"),
        InputKind::Patches { patches, dims } => format!("(n, {patches}, {dims})"),
    }
}

/// Frame count of an array of `shape` if it is a trace of `kind`.
fn frames_of(shape: &[usize], kind: InputKind) -> Option<usize> {
    let n = *shape.first()?;
    let ok = match (kind, &shape[1..]) {
        (InputKind::Scalar, []) | (InputKind::Scalar, [1]) => true,
        (InputKind::Vector { dims }, [d]) => *d == dims as usize,
        (InputKind::Patches { patches, dims }, [p, d]) => *p == patches as usize && *d == dims as usize,
        _ => false,
    };
    ok.then_some(n)
}

/// Loads a whole trace for inputs `(name, kind)` (declaration order) from
/// `path`, choosing the format by extension (see [`Frames::open`]; `rate_hz`
/// is the spec's `rate`, which places an MCAP log's frames in time). Frames
/// missing from an MCAP log are NaN and [`Trace::is_missing`].
///
/// # Errors
/// A message saying which input is missing or has the wrong shape, or why the
/// file could not be read (for CSV, with the line and column).
pub fn load(path: &Path, inputs: &[(String, InputKind)], rate_hz: Option<f64>) -> Result<Trace, String> {
    let mut frames = Frames::open(path, inputs, rate_hz)?;
    let frame_len = frames.frame_len();
    // Reserve what the header promises only up to 64 MiB: a crafted header
    // may promise terabytes over a file of a few bytes.
    let mut data = Vec::with_capacity(frames.len().unwrap_or(0).saturating_mul(frame_len).min(1 << 24));
    let mut lines = Vec::new();
    let mut missing = Vec::new();
    let mut frame = vec![0.0; frame_len];
    while frames.next_frame(&mut frame)? {
        // An MCAP log bounds its gaps (one gap, and all of them, by the
        // frames it holds), so the NaN frames cannot outgrow the file much.
        for _ in 0..frames.missing_before() {
            missing.push(data.len() / frame_len);
            data.extend(std::iter::repeat_n(f32::NAN, frame_len));
        }
        data.extend_from_slice(&frame);
        lines.extend(frames.line());
    }
    Ok(Trace { frame_len, len: data.len() / frame_len, data, lines, missing })
}
