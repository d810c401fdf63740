//! `cargo +nightly fuzz run spec`: parsing, checking, lowering and running never panic.
//! Save interesting inputs in tests/fuzz-inputs/spec/ (replayed by `cargo test`).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    etl::fuzz::spec(data);
});
