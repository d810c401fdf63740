//! A trace file read a frame at a time.

use super::csv::CsvRows;
use super::{Trace, expected_shape, frames_of};
use crate::npy;
use etl_runtime::table::InputKind;
use std::path::Path;

/// The frames of a trace file, in order, one at a time: `.npy` and `.csv`
/// are read as they go (memory independent of their length); an `.npz`
/// decompresses only the arrays the inputs name, whole, as does a
/// Fortran-order `.npy` (its frames are not contiguous in the file).
pub struct Frames {
    source: Source,
    frame_len: usize,
    /// Frames read so far.
    read: usize,
}

enum Source {
    /// One input's `.npy`, `frames` frames of `frame_len` values.
    Npy {
        stream: npy::NpyStream,
        frames: usize,
    },
    /// Already in memory.
    Memory(Trace),
    Csv(Box<CsvRows>),
    /// An MCAP log, its topics read as they go.
    #[cfg(feature = "mcap")]
    Mcap(Box<super::mcap::McapFrames>),
}

impl Frames {
    /// Opens `path` for inputs `(name, kind)` (declaration order), choosing
    /// the format by extension: `.npy` (one input), `.npz` (one array per
    /// input name; others ignored), `.csv` (scalar inputs by column name) or
    /// `.mcap` (one topic per input, see [`super::mcap`]; needs the `mcap`
    /// feature). `rate_hz` is the spec's `rate`: an MCAP log's times are
    /// placed on it ([`Frames::missing_before`]); other formats have no times.
    ///
    /// # Errors
    /// A message saying which input is missing or has the wrong shape, or why
    /// the file could not be read.
    pub fn open(path: &Path, inputs: &[(String, InputKind)], rate_hz: Option<f64>) -> Result<Frames, String> {
        if inputs.is_empty() {
            return Err("the spec declares no inputs, so no trace can feed it".into());
        }
        let frame_len: usize = inputs.iter().map(|(_, k)| k.len()).sum();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let source = match ext.as_str() {
            "npy" => npy_source(path, inputs)?,
            "npz" => Source::Memory(npz_trace(path, inputs, frame_len)?),
            "csv" => Source::Csv(Box::new(CsvRows::open(path, inputs)?)),
            #[cfg(feature = "mcap")]
            "mcap" => Source::Mcap(Box::new(super::mcap::McapFrames::open(path, inputs, rate_hz)?)),
            #[cfg(not(feature = "mcap"))]
            "mcap" => return Err("this build reads no .mcap traces (etl-compiler's `mcap` feature is off)".into()),
            _ => return Err(format!("unknown trace format `.{ext}`: expected .npy, .npz, .csv or .mcap")),
        };
        // Only an MCAP log has times to place on the rate.
        let _ = rate_hz;
        Ok(Frames { source, frame_len, read: 0 })
    }

    /// Floats per frame.
    pub fn frame_len(&self) -> usize {
        self.frame_len
    }

    /// Frames in the file, when its header says (not for CSV or MCAP).
    pub fn len(&self) -> Option<usize> {
        match &self.source {
            Source::Npy { frames, .. } => Some(*frames),
            Source::Memory(trace) => Some(trace.len()),
            Source::Csv(_) => None,
            #[cfg(feature = "mcap")]
            Source::Mcap(_) => None,
        }
    }

    /// Frames missing just before the frame read last: an MCAP log's gap of
    /// more than one period of the spec's rate (see [`super::mcap`]); 0 for
    /// every other format.
    pub fn missing_before(&self) -> u64 {
        match &self.source {
            Source::Npy { .. } | Source::Memory(_) | Source::Csv(_) => 0,
            #[cfg(feature = "mcap")]
            Source::Mcap(log) => log.missing_before(),
        }
    }

    /// The log time of the frame read last in nanoseconds, for an MCAP trace.
    pub fn time_ns(&self) -> Option<u64> {
        match &self.source {
            Source::Npy { .. } | Source::Memory(_) | Source::Csv(_) => None,
            #[cfg(feature = "mcap")]
            Source::Mcap(log) => log.time_ns(),
        }
    }

    /// Whether the file is known to hold no frame.
    pub fn is_empty(&self) -> bool {
        self.len() == Some(0)
    }

    /// Reads the next frame into `out` (`frame_len` floats): `false` at the end.
    ///
    /// # Errors
    /// A message if the file is cut short or a row is malformed (with its line).
    pub fn next_frame(&mut self, out: &mut [f32]) -> Result<bool, String> {
        let more = match &mut self.source {
            Source::Npy { stream, frames } => {
                if self.read == *frames {
                    return Ok(false);
                }
                stream.read(out).map_err(|e| format!("frame {}: {e}", self.read))?;
                true
            }
            Source::Memory(trace) => {
                if self.read == trace.len() {
                    return Ok(false);
                }
                out.copy_from_slice(trace.frame(self.read));
                true
            }
            Source::Csv(rows) => rows.next_row(out)?,
            #[cfg(feature = "mcap")]
            Source::Mcap(log) => log.next_frame(out)?,
        };
        self.read += usize::from(more);
        Ok(more)
    }

    /// The file's line of the frame read last, for a CSV trace.
    pub fn line(&self) -> Option<usize> {
        match &self.source {
            Source::Csv(rows) => rows.line(),
            Source::Npy { .. } | Source::Memory(_) => None,
            #[cfg(feature = "mcap")]
            Source::Mcap(_) => None,
        }
    }
}

fn npy_source(path: &Path, inputs: &[(String, InputKind)]) -> Result<Source, String> {
    let [(name, kind)] = inputs else {
        let names: Vec<&str> = inputs.iter().map(|(n, _)| n.as_str()).collect();
        return Err(format!(
            "a .npy trace holds one input, but the spec has {} ({}); save an .npz with one array per input name",
            inputs.len(),
            names.join(", ")
        ));
    };
    let Some(stream) = npy::stream_npy(path)? else {
        // Fortran order: read whole, reordered.
        let a = npy::load_npy(path)?;
        let frames = frames_of(&a.shape, *kind).ok_or_else(|| wrong_shape(name, *kind, &a.shape))?;
        return Ok(Source::Memory(Trace::from_parts(kind.len(), a.data, frames)));
    };
    let frames = frames_of(&stream.shape, *kind).ok_or_else(|| wrong_shape(name, *kind, &stream.shape))?;
    Ok(Source::Npy { stream, frames })
}

fn wrong_shape(name: &str, kind: InputKind, shape: &[usize]) -> String {
    format!("input `{name}` needs an array of shape {}, found {}", expected_shape(kind), npy::shape_text(shape))
}

/// The arrays of `inputs` from an `.npz`, interleaved into frames.
fn npz_trace(path: &Path, inputs: &[(String, InputKind)], frame_len: usize) -> Result<Trace, String> {
    let have = npy::npz_names(path)?;
    if let Some((name, _)) = inputs.iter().find(|(name, _)| !have.contains(name)) {
        return Err(format!("the .npz has no array `{name}` (it has: {})", have.join(", ")));
    }
    let names: Vec<&str> = inputs.iter().map(|(n, _)| n.as_str()).collect();
    let arrays: Vec<npy::Array> = npy::load_npz_arrays(path, &names)?.into_iter().map(|(_, a)| a).collect();
    let mut len = None;
    for ((name, kind), a) in inputs.iter().zip(&arrays) {
        let n = frames_of(&a.shape, *kind).ok_or_else(|| wrong_shape(name, *kind, &a.shape))?;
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
    Ok(Trace::from_parts(frame_len, data, len))
}
