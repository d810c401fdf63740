//! Facade over the ETL workspace: [`compiler`] (host) and [`runtime`] (`no_std`).
//!
//! Most users depend on one of the two crates directly; this crate exists so the
//! workspace's integration tests and examples can reach both.
pub use etl_compiler as compiler;
pub use etl_runtime as runtime;

pub mod fuzz;
