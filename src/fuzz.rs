//! The bodies of the fuzz targets (`fuzz/`), as plain functions so that an
//! ordinary `cargo test` replays the saved inputs in `tests/fuzz-inputs/`.

use crate::compiler::{AlignedBytes, check_source, lower};
use crate::runtime::table::seal;
use crate::runtime::{Monitor, MonitorTable, TableError};

/// Loads `bytes` as a table; if valid, steps a monitor over a few frames (with
/// and without early verdicts, one by one and in a batch) and finishes it.
/// Then the same with the checksum rewritten ([`seal`]), so that a mutated
/// table reaches the checks behind it. Must never panic, whatever the bytes.
///
/// # Errors
/// The loader's error for the bytes as given.
pub fn table(bytes: &[u8]) -> Result<(), TableError> {
    let mut words: Vec<u32> = bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    seal(&mut words);
    let _ = load_and_step(bytemuck::cast_slice(&words));
    load_and_step(bytes)
}

fn load_and_step(bytes: &[u8]) -> Result<(), TableError> {
    let aligned = AlignedBytes::new(bytes);
    let (table, _) = MonitorTable::from_bytes(aligned.bytes())?;
    step_some_frames(table);
    Ok(())
}

fn step_some_frames(table: MonitorTable<'_>) {
    if table.state_words() > 1 << 20 || table.frame_len() > 1 << 16 {
        return; // valid, but too large to exercise cheaply
    }
    for early in [false, true] {
        let words = if early { table.state_words_with_early() } else { table.state_words() };
        if words > 1 << 21 {
            continue;
        }
        let mut state = vec![0u32; words];
        let monitor =
            if early { Monitor::with_early_verdicts(table, &mut state) } else { Monitor::new(table, &mut state) };
        let Ok(mut monitor) = monitor else { return };
        for k in 0..8 {
            let frame = vec![0.25 * k as f32 - 1.0; table.frame_len()];
            let _ = monitor.step(&frame).map(Iterator::count);
            let _ = monitor.interval(etl_runtime_spec(0), k);
        }
        // The same frames again, batched three per pass, after a fork.
        let mut fork_state = vec![0u32; words];
        if let Ok(mut fork) = monitor.fork_into(&mut fork_state) {
            let frames: Vec<f32> = (0..8).flat_map(|k| vec![0.5 - 0.25 * k as f32; table.frame_len()]).collect();
            let mut scratch = vec![0u32; 3 * fork.batch_words_per_frame()];
            let _ = fork.step_batch(&frames, &mut scratch, |_| {});
            let _ = fork.finish().take(100_000).count();
        }
        let _ = monitor.finish().take(100_000).count();
    }
}

fn etl_runtime_spec(i: u32) -> crate::runtime::table::SpecId {
    crate::runtime::table::SpecId(i)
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
