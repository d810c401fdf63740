//! The workspace's one integration-test binary.

mod cli;
mod conformance;
mod diagnostics;
mod differential;
mod early;
mod table_loader;
