//! Why the monitor refused something: a frame ([`FrameError`]), its storage
//! ([`StorageError`]) or a batch ([`BatchError`]).

use crate::table::{InputId, NodeId};
use core::fmt;

/// Why a frame was rejected. A rejected frame leaves the monitor's state as it was.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum FrameError {
    /// The frame does not have the table's frame length.
    WrongLength {
        /// Floats the table expects (all inputs in declaration order).
        expected: usize,
        /// Floats given.
        found: usize,
    },
    /// A value is NaN or infinite.
    NonFinite {
        /// Its position in the frame.
        index: usize,
    },
    /// A distance came out NaN or infinite: the embedding's values, finite
    /// themselves, overflow `f32` arithmetic (e.g. 3e38 under `cos`).
    BadDistance {
        /// The distance node.
        node: NodeId,
    },
    /// A `normalized` input's embedding (or one of its patches) does not have
    /// norm 1 within [`crate::table::NORM_TOLERANCE`].
    NotNormalized {
        /// The input.
        input: InputId,
    },
    /// A bounded scalar input (`in [lo, hi]`) is outside its bounds.
    OutOfBounds {
        /// The input.
        input: InputId,
    },
    /// [`Monitor::finish`](super::Monitor::finish) was called; [`Monitor::reset`](super::Monitor::reset) starts a new trace.
    Finished,
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FrameError::WrongLength { expected, found } => {
                write!(f, "frame has {found} floats but the table expects {expected}")
            }
            FrameError::NonFinite { index } => write!(f, "frame value {index} is NaN or infinite"),
            FrameError::BadDistance { node } => {
                write!(f, "distance node {} is not finite for this frame (its values overflow f32 arithmetic)", node.0)
            }
            FrameError::NotNormalized { input } => {
                write!(f, "input {} is declared normalized but its norm is not 1", input.0)
            }
            FrameError::OutOfBounds { input } => write!(f, "input {} is outside its declared bounds", input.0),
            FrameError::Finished => f.write_str("the monitor has finished; reset it to start a new trace"),
        }
    }
}

impl core::error::Error for FrameError {}

/// Caller-supplied storage of the wrong size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StorageError {
    /// Words the table needs ([`MonitorTable::state_words`](crate::MonitorTable::state_words)).
    pub needed: usize,
    /// Words given.
    pub found: usize,
}

impl fmt::Display for StorageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "monitor storage has {} words but the table needs exactly {}", self.found, self.needed)
    }
}

impl core::error::Error for StorageError {}

/// Why [`Monitor::step_batch`](super::Monitor::step_batch) stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum BatchError {
    /// Frame `index` of the batch was rejected; the frames before it were monitored.
    Frame {
        /// Its position in the batch.
        index: usize,
        /// Why.
        error: FrameError,
    },
    /// The scratch cannot hold one frame's node values.
    Scratch {
        /// Words one frame needs ([`Monitor::batch_words_per_frame`](super::Monitor::batch_words_per_frame)).
        needed: usize,
        /// Words given.
        found: usize,
    },
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            BatchError::Frame { index, error } => write!(f, "frame {index} of the batch: {error}"),
            BatchError::Scratch { needed, found } => {
                write!(f, "batch scratch has {found} words but one frame needs {needed}")
            }
        }
    }
}

impl core::error::Error for BatchError {}
