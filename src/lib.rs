//! Facade over the ETL workspace, so its integration tests, examples and
//! benchmarks reach every crate through one dependency. The arrows point one
//! way: [`etlc`] → [`plan`] → [`compiler`] → [`calibrate`] → [`runtime`].
//!
//! - [`runtime`] (`no_std`): the table format, its loader and the monitor;
//! - [`calibrate`]: predicate thresholds by split conformal prediction;
//! - [`compiler`] (host): the language — parse, check, evaluate, lower;
//! - [`plan`]: the ETL-guided planner and its world;
//! - [`etlc`]: the command line and its front ends (plots, the iceoryx2 monitor/replay).
//!
//! Users depend on the crate they need directly.
pub use etl_calibrate as calibrate;
pub use etl_compiler as compiler;
pub use etl_plan as plan;
pub use etl_runtime as runtime;
pub use etlc;

pub mod fuzz;
