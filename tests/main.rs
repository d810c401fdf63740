//! The workspace's one integration-test binary.

mod bikes;
mod cli;
mod conformance;
mod diagnostics;
mod differential;
mod early;
mod encoder;
#[cfg(feature = "iceoryx2")]
mod ipc;
mod python;
mod table_loader;

/// A fresh directory for one test's files: `$TMPDIR/etl-<module>-<pid>-<name>`.
pub fn scratch_dir(module: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("etl-{module}-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
