//! `cargo +nightly fuzz run mcap`: reading an MCAP robot log as a trace never panics.
//! Save interesting inputs in tests/fuzz-inputs/mcap/ (replayed by `cargo test`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    etl::fuzz::mcap_trace(data);
});
