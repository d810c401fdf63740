//! `cargo +nightly fuzz run table`: MonitorTable::from_bytes and stepping never panic.
//! Save interesting inputs in tests/fuzz-inputs/table/ (replayed by `cargo test`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = etl::fuzz::table(data);
});
