//! Frames the monitor must refuse — NaN or ±inf at any position, and finite
//! values so large that a distance overflows — under every metric: the
//! streaming monitor (restarting after each rejected frame, as `etlc run`
//! does) and the reference evaluator over the accepted runs
//! ([`reference::evaluate_segments`], what `etlc eval` does) reject the same
//! frames and give the same bits everywhere else; and no early verdict is
//! contradicted by the final value it announced.

use crate::differential::{formula, program, trace};
use etl::compiler::hir::Program;
use etl::compiler::trace::{self, Trace};
use etl::compiler::{AlignedBytes, lower, reference};
use etl::runtime::{Monitor, MonitorTable};
use proptest::prelude::*;

/// What a corrupted value becomes.
fn poison() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(f32::INFINITY),
        Just(f32::NEG_INFINITY),
        Just(3e38f32),
        Just(-3e38f32),
        Just(1e20f32),
        Just(f32::MAX),
    ]
}

/// The monitor over `trace` with early verdicts, as `etlc run --early`
/// treats a rejected frame (the segment before it ends, the monitor
/// restarts): `(ρ per spec and frame, NaN where rejected; which frames were
/// accepted; every early verdict as (spec, t, lo, hi))`.
type Streamed = (Vec<Vec<f32>>, Vec<bool>, Vec<(usize, usize, f32, f32)>);

fn stream(program: &Program, trace: &Trace) -> Streamed {
    let words = lower::lower(program).unwrap_or_else(|d| panic!("lowering failed: {d:?}"));
    let copy = AlignedBytes::new(bytemuck::cast_slice(&words));
    let (table, _) = MonitorTable::from_bytes(copy.bytes()).expect("compiled table loads");
    let mut state = vec![0u32; table.state_words_with_early()];
    let mut monitor = Monitor::with_early_verdicts(table, &mut state).expect("storage of the stated size");
    let mut values = vec![vec![f32::NAN; trace.len()]; table.spec_count()];
    let mut accepted = vec![true; trace.len()];
    let mut early = Vec::new();
    let mut base = 0;
    let mut put = |values: &mut Vec<Vec<f32>>, base: usize, v: etl::runtime::Verdict| match v.rho() {
        Some(rho) => values[v.spec.index()][base + v.t as usize] = rho,
        None => early.push((v.spec.index(), base + v.t as usize, v.lo, v.hi)),
    };
    for (t, frame) in trace.frames().enumerate() {
        match monitor.step(frame) {
            Ok(verdicts) => verdicts.for_each(|v| put(&mut values, base, v)),
            Err(_) => {
                accepted[t] = false;
                monitor.finish().for_each(|v| put(&mut values, base, v));
                monitor.reset();
                base = t + 1;
            }
        }
    }
    monitor.finish().for_each(|v| put(&mut values, base, v));
    (values, accepted, early)
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn bad_frames_are_refused_alike_and_never_change_a_verdict(
        formulas in proptest::collection::vec(formula(true), 1..4),
        trace in trace(),
        corruptions in proptest::collection::vec((0usize..300, 0usize..5, poison()), 0..6),
    ) {
        let program = program(formulas);
        let mut frames: Vec<f32> = trace.frames().flatten().copied().collect();
        let frame_len = trace.frame_len();
        for &(t, at, value) in &corruptions {
            if t < trace.len() {
                frames[t * frame_len + at % frame_len] = value;
            }
        }
        let trace = Trace::from_frames(frame_len, frames);
        let (streamed, accepted, early) = stream(&program, &trace);
        let checked: Vec<bool> = trace.frames().map(|f| trace::check_frame(&program, f).is_ok()).collect();
        prop_assert_eq!(&accepted, &checked, "the monitor and `eval`'s check reject the same frames");
        let evaluated = reference::evaluate_segments(&program, &trace, &checked);
        for (s, (got, want)) in streamed.iter().zip(&evaluated).enumerate() {
            prop_assert_eq!(bits(got), bits(want), "spec {}: {}", s, program.specs[s].formula.display(&program));
        }
        for (t, ok) in accepted.iter().enumerate() {
            for values in &streamed {
                // A rejected frame's row is missing; an accepted one's never is.
                prop_assert_eq!(values[t].is_nan(), !ok);
            }
        }
        for &(spec, t, lo, hi) in &early {
            let last = streamed[spec][t];
            prop_assert!(lo <= last && last <= hi, "early verdict [{lo}, {hi}] for spec {spec} at {t}, final {last}");
        }
    }
}
