//! The workspace's one integration-test binary.

mod cli;
mod conformance;
mod diagnostics;
mod differential;
mod early;
#[cfg(feature = "iceoryx2")]
mod ipc;
mod table_loader;
