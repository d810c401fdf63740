//! The ETL runtime: a `no_std`, allocation-free monitor that updates the
//! robustness of Embedding Temporal Logic specs with every embedding a robot's
//! perception model produces, in constant memory and constant amortized time per
//! frame whatever the window lengths.
//!
//! A host compiler (`etl-compiler`, `etlc compile`) turns a spec file into a
//! [`MonitorTable`]: a flat, versioned binary artifact that states exactly how
//! much state the monitor needs. On the robot:
//!
//! 1. load the table with [`MonitorTable::from_bytes`] (validates everything,
//!    never panics);
//! 2. give [`Monitor::new`] a `&mut [u32]` of exactly
//!    [`MonitorTable::state_words`] words (a static array on a microcontroller);
//! 3. call [`Monitor::step`] with each frame — every input's floats, in
//!    declaration order — and act on the [`Verdict`]s it returns;
//! 4. at the end of a recorded trace, [`Monitor::finish`] flushes the values of
//!    the last frames with windows clipped to the trace.
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let words = etl_runtime::doc_example_table(); // spec `slow = G[0,9] (speed < 0.5)`
//! use etl_runtime::{Monitor, MonitorTable};
//! let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
//! let mut state = [0u32; 64];
//! let mut monitor = Monitor::new(table, &mut state[..table.state_words()])?;
//! let mut violated = None;
//! for (frame, speed) in [0.1, 0.2, 0.9, 0.1].iter().enumerate() {
//!     monitor.step(&[*speed])?; // `G[0,9]` waits 9 frames before its first verdict
//!     let _ = frame;
//! }
//! for v in monitor.finish() {
//!     if v.is_violation() && violated.is_none() {
//!         violated = Some(v.t);
//!     }
//! }
//! assert_eq!(violated, Some(0)); // the 0.9 at frame 2 breaks `G[0,9]` from t = 0
//! # Ok(()) }
//! ```
//!
//! Each spec has a *delay* `D` (its future horizon): `ρ(spec, t)` is final once
//! frame `t + D` has been seen, and [`Monitor::step`] returns it then, tagged
//! with `t` — the time it is about, not the frame it was emitted at.
//!
//! Features: `alloc` adds `table::TableBuilder` (for hosts); `std` implies it;
//! `iceoryx2` adds `transport`, the shared-memory frame and verdict payloads.
#![no_std]
// `unsafe` is denied, not forbidden, so that two kinds of code can allow it where
// they are: iceoryx2's `ZeroCopySend` derive (an unsafe marker trait) in
// `transport`, and the calls into the SIMD distance kernels (`distance::sse2`,
// `avx2`, `avx512`: `#[target_feature]` functions, each called right after the
// check that makes it sound, which a comment there states). Nothing else does.
#![deny(unsafe_code)]
#![warn(clippy::undocumented_unsafe_blocks)]
#![deny(missing_docs)]

#[cfg(feature = "alloc")]
extern crate alloc;
#[cfg(feature = "std")]
extern crate std;

pub mod compiled;
pub mod distance;
mod monitor;
pub mod robustness;
pub mod table;
pub mod transport;
mod window;
pub mod witness;

pub use monitor::{
    BatchError, Finish, FrameError, Monitor, Options, Stats, StorageError, Verdict, Verdicts, check_frame,
};
pub use table::{MonitorTable, TableError};

/// A small table for documentation examples: one scalar input `speed` and the
/// spec `slow = G[0,9] (speed < 0.5)`.
#[doc(hidden)]
pub fn doc_example_table() -> [u32; DOC_TABLE.len()] {
    DOC_TABLE
}

// Made by `TableBuilder` (checked by a unit test in `table::builder`'s tests).
#[rustfmt::skip]
const DOC_TABLE: [u32; 69] = [1414288453, 1162625601, 65279, 6, 970757033, 1, 0, 3, 1, 1, 17, 9, 0, 5, 0, 57, 0, 0, 1, 1, 0, 0, 0, 4286578688, 2139095040, 1, 0, 0, 0, 0, 3, 0, 0, 0, 4286578688, 2139095040, 0, 17, 0, 0, 1056964608, 0, 3, 0, 9, 0, 4286578688, 2139095040, 0, 65, 1, 0, 0, 9, 3, 9, 10, 27, 4286578688, 2139095040, 0, 2, 9, 12, 5, 1701146739, 100, 4, 2003790963];
