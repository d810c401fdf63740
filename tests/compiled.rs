//! Steady passes compiled to Rust (`etlc rust`, `etl_runtime::compiled`)
//! against the table interpreter: random formulas over every operator, random
//! traces with rejected frames, stepped and batched — the same verdicts, bit
//! for bit.
//!
//! Generated code has to be compiled before it runs, so the passes live in
//! checked-in files (tests/compiled/generate.rs makes them: seeded random
//! programs, the benchmark suite's specs, the firmware example's). The first
//! test makes them again and fails if any changed; `cargo run --example
//! regen_compiled` rewrites them.

use etl::compiler::{compile_source, npy};
use etl::runtime::compiled::{CompiledMismatch, CompiledPass};
use etl::runtime::{Monitor, MonitorTable, Verdict};
use generate::{PROGRAMS, specs};
use proptest::prelude::*;
use std::path::Path;

mod generate;

// Generated: rustfmt leaves them as the generator wrote them.
#[rustfmt::skip]
#[path = "compiled/passes.rs"]
mod passes;

#[test]
fn generated_passes_are_up_to_date() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let stale: Vec<&str> = generate::files(root)
        .into_iter()
        .filter(|(path, bytes)| std::fs::read(root.join(path)).ok().as_deref() != Some(bytes.as_slice()))
        .map(|(path, _)| path)
        .collect();
    assert!(
        stale.is_empty(),
        "generated code is stale (the compiler's output changed): {stale:?}; run `cargo run --example regen_compiled` and commit the diff"
    );
}

/// Every verdict of a monitor over `frames` (3 floats each, NaN frames
/// rejected and counted), stepped one by one or, at the cut points in
/// `batches`, in `step_batch` runs; then the flush.
fn run(table: MonitorTable<'_>, pass: Option<&CompiledPass>, frames: &[f32], batches: &[usize]) -> Vec<Verdict> {
    run_with(table, pass, frames, batches, false)
}

/// [`run`], with early verdicts if `early`.
fn run_with(
    table: MonitorTable<'_>,
    pass: Option<&CompiledPass>,
    frames: &[f32],
    batches: &[usize],
    early: bool,
) -> Vec<Verdict> {
    let mut state = vec![0u32; if early { table.state_words_with_early() } else { table.state_words() }];
    let mut monitor =
        if early { Monitor::with_early_verdicts(table, &mut state) } else { Monitor::new(table, &mut state) }.unwrap();
    if let Some(pass) = pass {
        monitor.use_compiled(pass).unwrap();
    }
    let mut out = Vec::new();
    let mut scratch = vec![0u32; 7 * monitor.batch_words_per_frame()];
    let mut at = 0;
    let n = frames.len() / 3;
    while at < n {
        let frame = &frames[at * 3..at * 3 + 3];
        if let Some(&len) = batches.iter().find(|&&b| b == at) {
            let end = (at + 1 + len % 40).min(n);
            match monitor.step_batch(&frames[at * 3..end * 3], &mut scratch, |v| out.push(v)) {
                Ok(()) => at = end,
                Err(etl::runtime::BatchError::Frame { index, .. }) => at += index + 1,
                Err(e) => panic!("{e}"),
            }
            continue;
        }
        match monitor.step(frame) {
            Ok(verdicts) => out.extend(verdicts),
            Err(e) => assert!(frame.iter().any(|x| x.is_nan()), "{e}"),
        }
        at += 1;
    }
    out.extend(monitor.finish());
    out
}

fn bits(verdicts: &[Verdict]) -> Vec<(u32, u64, u64, u32, u32, bool)> {
    verdicts.iter().map(|v| (v.spec.0, v.t, v.frame, v.lo.to_bits(), v.hi.to_bits(), v.is_final)).collect()
}

/// Frames of `(p, q, r)` on a coarse grid (ties are common), some with a NaN.
fn frames() -> impl Strategy<Value = Vec<f32>> {
    let value = prop_oneof![12 => (-4i32..=4).prop_map(|k| k as f32 * 0.5), 4 => -3.0f32..3.0, 1 => Just(f32::NAN)];
    proptest::collection::vec(value, 0..3 * 120)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn compiled_passes_give_the_interpreters_bits(
        which in 0..PROGRAMS,
        frames in frames(),
        batches in proptest::collection::vec(0usize..120, 0..4),
    ) {
        let (src, words, pass) = &passes::ALL[which];
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
        let interpreted = run(table, None, &frames, &[]);
        let compiled = run(table, Some(pass), &frames, &[]);
        prop_assert_eq!(bits(&interpreted), bits(&compiled), "{}", src);
        let mixed = run(table, Some(pass), &frames, &batches);
        prop_assert_eq!(bits(&interpreted), bits(&mixed), "{} (batches at {:?})", src, batches);
        // With early verdicts (the interval rings follow the node state).
        let early = run_with(table, None, &frames, &batches, true);
        let early_compiled = run_with(table, Some(pass), &frames, &batches, true);
        prop_assert!(early.len() >= interpreted.len());
        prop_assert_eq!(bits(&early), bits(&early_compiled), "{} (early verdicts)", src);
    }
}

#[test]
fn every_program_reaches_its_steady_state_in_the_traces() {
    // The proptest's traces reach 120 frames: past every program's delay, so
    // the compiled pass runs in most cases (the windows are at most 15 wide).
    for (src, words, _) in passes::ALL {
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
        assert!(table.max_delay() < 80, "{src}: delay {}", table.max_delay());
    }
}

#[test]
fn a_pass_for_another_table_is_refused_and_changes_nothing() {
    let (_, words, _) = &passes::ALL[0];
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let (_, _, other) = &passes::ALL[1];
    let mut state = vec![0u32; table.state_words()];
    let mut monitor = Monitor::new(table, &mut state).unwrap();
    let err = monitor.use_compiled(other).unwrap_err();
    assert_eq!(err, CompiledMismatch { table: etl::runtime::compiled::fingerprint(&table), pass: other.fingerprint });
    assert!(err.to_string().contains("run `etlc rust` on the spec again"), "{err}");
    // The monitor still interprets: its verdicts are the plain monitor's.
    let frames: Vec<f32> = (0..300).map(|i| ((i * 7) % 9) as f32 * 0.5 - 2.0).collect();
    for frame in frames.chunks_exact(3) {
        monitor.step(frame).unwrap().for_each(drop);
    }
    let got: Vec<Verdict> = monitor.finish().collect();
    let expected = run(table, None, &frames, &[]);
    assert_eq!(bits(&got), bits(&expected[expected.len() - got.len()..]));
}

#[test]
fn the_frame_pass_serves_the_suites_table_whatever_its_targets() {
    // benches/compiled.rs has the whole-frame spec's pass without a table: it
    // must fit the spec compiled with other target values (the suite's).
    let dir = crate::scratch_dir("compiled", "retarget");
    for i in 0..specs::FRAME_TARGETS {
        let target: Vec<f32> = (0..specs::FRAME_DIMS).map(|k| ((k * 31 + i) % 11) as f32 * 0.1 - 0.5).collect();
        npy::write_npy(&dir.join(format!("t{i}.npy")), &[specs::FRAME_DIMS], &target).unwrap();
    }
    let words = compile_source(&specs::frame_spec(), &dir).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let pass = bench::frame::PASS;
    let mut state = vec![0u32; table.state_words()];
    let mut monitor = Monitor::new(table, &mut state).unwrap();
    monitor.use_compiled(&pass).unwrap();
    // And it gives the interpreter's verdicts over a trace past the spec's delay.
    let frame_len = table.frame_len();
    let frames: Vec<f32> = (0..frame_len * 150).map(|k| ((k * 13) % 17) as f32 * 0.1 - 0.8).collect();
    let mut compiled = Vec::new();
    for frame in frames.chunks_exact(frame_len) {
        compiled.extend(monitor.step(frame).unwrap());
    }
    compiled.extend(monitor.finish());
    let mut state = vec![0u32; table.state_words()];
    let mut plain = Monitor::new(table, &mut state).unwrap();
    let mut interpreted = Vec::new();
    for frame in frames.chunks_exact(frame_len) {
        interpreted.extend(plain.step(frame).unwrap());
    }
    interpreted.extend(plain.finish());
    assert_eq!(bits(&compiled), bits(&interpreted));
}

#[rustfmt::skip]
#[path = "../benches/compiled.rs"]
#[allow(dead_code)]
mod bench;

#[test]
fn etlc_rust_writes_the_module_the_tests_use() {
    let dir = crate::scratch_dir("compiled", "cli");
    let spec = dir.join("s.etl");
    std::fs::write(&spec, specs::peer_spec(specs::PEER_FORMULAS[6].1)).unwrap();
    let out_path = dir.join("s_monitor.rs");
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let args = |extra: &[&str]| -> Vec<std::ffi::OsString> {
        let mut a: Vec<std::ffi::OsString> = vec!["etlc".into(), "rust".into(), spec.clone().into(), "-o".into()];
        a.push(out_path.clone().into());
        a.extend(extra.iter().map(|&e| e.into()));
        a
    };
    let code = etl::etlc::cli::run(args(&[]), &mut out, &mut err);
    assert_eq!(code, 0, "{}", String::from_utf8_lossy(&err));
    assert!(String::from_utf8_lossy(&out).contains("use_compiled"));
    let written = std::fs::read_to_string(&out_path).unwrap();
    // The same module as benches/compiled.rs's `peer6`, but for its name.
    let bench = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/compiled.rs")).unwrap();
    let start = bench.find("pub mod peer6 {").unwrap();
    let end = start + bench[start..].find("\n}\n").unwrap();
    let indented: String =
        bench[start..end].lines().skip(1).map(|l| format!("{}\n", l.strip_prefix("    ").unwrap_or(l))).collect();
    assert_eq!(written.replace("from s.etl:", "from peer6:"), indented);
    // --pass-only leaves the table out.
    let code = etl::etlc::cli::run(args(&["--pass-only"]), &mut out, &mut err);
    assert_eq!(code, 0);
    let pass_only = std::fs::read_to_string(&out_path).unwrap();
    assert!(!pass_only.contains("TABLE:") && pass_only.contains("pub const PASS"), "{pass_only}");
}

#[test]
fn forks_and_resets_keep_the_pass_and_the_verdicts() {
    let (_, words, pass) = &passes::ALL[2];
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let frames: Vec<f32> = (0..600).map(|i| ((i * 5) % 11) as f32 * 0.5 - 2.5).collect();
    let expected = run(table, None, &frames, &[]);
    let mut state = vec![0u32; table.state_words()];
    let mut monitor = Monitor::new(table, &mut state).unwrap();
    assert!(!monitor.uses_compiled());
    monitor.use_compiled(pass).unwrap();
    assert!(monitor.uses_compiled());
    // Half the trace, a fork, the rest on the fork.
    let half = frames.len() / 6 * 3;
    let mut got = Vec::new();
    for frame in frames[..half].chunks_exact(3) {
        got.extend(monitor.step(frame).unwrap());
    }
    let mut other = vec![0u32; table.state_words()];
    let mut fork = monitor.fork_into(&mut other).unwrap();
    assert!(fork.uses_compiled());
    for frame in frames[half..].chunks_exact(3) {
        got.extend(fork.step(frame).unwrap());
    }
    got.extend(fork.finish());
    assert_eq!(bits(&got), bits(&expected));
    // A reset monitor starts again, with its pass.
    monitor.reset();
    assert!(monitor.uses_compiled());
    let mut again = Vec::new();
    for frame in frames.chunks_exact(3) {
        again.extend(monitor.step(frame).unwrap());
    }
    again.extend(monitor.finish());
    assert_eq!(bits(&again), bits(&expected));
}
