//! `etlc`, the Embedding Temporal Logic command line, as a library so tests can
//! run it in-process ([`cli::run`]), and the front ends it drives:
//!
//! - [`cli`]: argument parsing and one small function per command;
//! - [`report`]: each spec's and predicate's ρ over a trace, for `etlc plot`;
//! - [`plot`] (feature `plot`): ρ(t) as PNG or SVG, and a planned path;
//! - [`plan_cli`]: `etlc train-world` and `etlc plan` over [`etl_plan`];
//! - `ipc` (feature `iceoryx2`): `etlc monitor` and `etlc replay` over shared memory.
//!
//! The language itself is [`etl_compiler`]; the monitor is [`etl_runtime`].
#![deny(missing_docs)]

pub mod calibrate_cli;
pub mod cli;
pub mod explain_cli;
#[cfg(feature = "iceoryx2")]
pub mod ipc;
pub mod output;
pub mod plan_cli;
#[cfg(feature = "plot")]
pub mod plot;
pub mod report;
pub mod scores;
pub mod verdict_log;
