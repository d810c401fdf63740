//! The bodies of the fuzz targets (`fuzz/`), as plain functions so that an
//! ordinary `cargo test` replays the saved inputs in `tests/fuzz-inputs/`.

use crate::compiler::{AlignedBytes, check_source, lower};
use crate::runtime::{Monitor, MonitorTable, TableError};

/// Loads `bytes` as a table; if valid, steps a monitor over a few frames and
/// finishes it. Must never panic, whatever the bytes.
///
/// # Errors
/// The loader's error for invalid tables.
pub fn table(bytes: &[u8]) -> Result<(), TableError> {
    let aligned = AlignedBytes::new(bytes);
    let (table, _) = MonitorTable::from_bytes(aligned.bytes())?;
    step_some_frames(table);
    Ok(())
}

fn step_some_frames(table: MonitorTable<'_>) {
    if table.state_words() > 1 << 20 || table.frame_len() > 1 << 16 {
        return; // valid, but too large to exercise cheaply
    }
    let mut state = vec![0u32; table.state_words()];
    let Ok(mut monitor) = Monitor::new(table, &mut state) else { return };
    for k in 0..8 {
        let frame = vec![0.25 * k as f32 - 1.0; table.frame_len()];
        let _ = monitor.step(&frame).map(Iterator::count);
    }
    let _ = monitor.finish().take(100_000).count();
}

/// Parses, checks and lowers `bytes` as a spec (targets resolved against a
/// folder that does not exist); if it compiles, runs it. Must never panic.
pub fn spec(bytes: &[u8]) {
    let Ok(src) = std::str::from_utf8(bytes) else { return };
    let Ok(program) = check_source(src, "/nonexistent-etl-fuzz-dir".as_ref()) else { return };
    let Ok(words) = lower::lower(&program) else { return };
    if let Ok((table, _)) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)) {
        step_some_frames(table);
    }
}
