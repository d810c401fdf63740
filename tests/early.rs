//! Early verdicts against the reference evaluator: the bounds always contain
//! the final value, only narrow, close on it when the window closes, and an
//! early verdict's sign is the final one's.

use crate::differential::{formula, program};
use etl::compiler::hir::{Formula, FormulaKind, Program, Signal, Unary};
use etl::compiler::trace::Trace;
use etl::compiler::{lower, reference};
use etl::runtime::table::{InputId, Metric, Range, Sense, SpecId, TargetId, Window};
use etl::runtime::{Monitor, MonitorTable};
use proptest::prelude::*;
use std::collections::HashMap;
use std::rc::Rc;

/// The differential tests' program, with constraints that give the ranges
/// something to work with: `p`, `q` in [-3, 3], `z` normalized.
pub fn constrained(formulas: Vec<Formula>) -> Program {
    let mut p = program(formulas);
    p.inputs[0].bounds = Range { lo: -3.0, hi: 3.0 };
    p.inputs[1].bounds = Range { lo: -3.0, hi: 3.0 };
    p.inputs[2].normalized = true;
    p
}

/// Traces of (p, q, z) that honour the constraints.
pub fn trace() -> impl Strategy<Value = Trace> {
    let scalar = prop_oneof![3 => (-4i32..=4).prop_map(|k| k as f32 * 0.5), 1 => -3.0f32..3.0];
    let unit = (-1.0f32..1.0, -1.0f32..1.0, 0.1f32..1.0).prop_map(|(a, b, c)| {
        let n = (a * a + b * b + c * c).sqrt();
        [a / n, b / n, c / n]
    });
    proptest::collection::vec((scalar.clone(), scalar, unit), 0..120).prop_map(|frames| {
        Trace::from_frames(5, frames.into_iter().flat_map(|(p, q, z)| [p, q, z[0], z[1], z[2]]).collect())
    })
}

/// `(frame, lo, hi)`: the bounds the monitor gave at a frame.
type Bounds = (u64, f32, f32);

/// What the monitor said: every interval it had for every open time, at each
/// frame, and the early verdicts it emitted.
struct Observed {
    /// (spec, t) → bounds in frame order
    intervals: HashMap<(usize, u64), Vec<Bounds>>,
    /// (spec, t, frame, lo, hi)
    early: Vec<(usize, u64, u64, f32, f32)>,
    finals: Vec<Vec<f32>>,
}

fn observe(program: &Program, trace: &Trace) -> Observed {
    let words = lower::lower(program).unwrap_or_else(|d| panic!("{d:?}"));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let mut state = vec![0u32; table.state_words_with_early()];
    let mut m = Monitor::with_early_verdicts(table, &mut state).unwrap();
    let mut o = Observed { intervals: HashMap::new(), early: vec![], finals: vec![vec![]; table.spec_count()] };
    for (f, frame) in trace.frames().enumerate() {
        let f = f as u64;
        for v in m.step(frame).expect("valid frame") {
            let s = v.spec.index();
            assert_eq!(v.frame, f);
            if v.is_final {
                assert_eq!(v.t as usize, o.finals[s].len());
                o.finals[s].push(v.lo);
            } else {
                o.early.push((s, v.t, f, v.lo, v.hi));
            }
        }
        for s in 0..table.spec_count() {
            let d = table.spec(SpecId(s as u32)).delay as u64;
            for t in f.saturating_sub(d)..=f {
                if let Some(r) = m.interval(SpecId(s as u32), t) {
                    o.intervals.entry((s, t)).or_default().push((f, r.lo, r.hi));
                }
            }
        }
    }
    for v in m.finish() {
        assert!(v.is_final);
        o.finals[v.spec.index()].push(v.lo);
    }
    o
}

fn check(program: &Program, trace: &Trace) {
    let o = observe(program, trace);
    let n = trace.len() as u64;
    for (s, spec) in program.specs.iter().enumerate() {
        let want = reference::evaluate(program, &spec.formula, trace);
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&o.finals[s]), bits(&want), "early mode changes no final value");
        let words = lower::lower(program).unwrap();
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let d = table.spec(SpecId(s as u32)).delay as u64;
        let shown = spec.formula.display(program).to_string();
        for t in 0..n {
            let fin = want[t as usize];
            let seen = o.intervals.get(&(s, t)).map_or(&[][..], Vec::as_slice);
            let mut prev: Option<(f32, f32)> = None;
            for &(f, lo, hi) in seen {
                assert!(lo <= fin && fin <= hi, "{shown}: t={t} frame {f}: [{lo}, {hi}] misses {fin}");
                if let Some((plo, phi)) = prev {
                    assert!(plo <= lo && hi <= phi, "{shown}: t={t} frame {f}: [{lo}, {hi}] wider than [{plo}, {phi}]");
                }
                prev = Some((lo, hi));
                if f >= t + d {
                    assert!(
                        lo.to_bits() == fin.to_bits() && hi.to_bits() == fin.to_bits(),
                        "{shown}: closed at {f} but [{lo}, {hi}]"
                    );
                }
            }
            // The window's last frame is in the trace: the bounds closed on the value there.
            if t + d < n && d > 0 {
                assert!(
                    seen.iter().any(|&(f, lo, hi)| f == t + d && lo == fin && hi == fin),
                    "{shown}: t={t} never closed"
                );
            }
            let early: Vec<_> = o.early.iter().filter(|e| e.0 == s && e.1 == t).collect();
            assert!(early.len() <= 1, "{shown}: t={t}: more than one early verdict");
            if let Some(&&(_, _, f, lo, hi)) = early.first() {
                assert!(f < t + d, "early verdicts come before the value is final");
                assert!(
                    (hi < 0.0 && fin < 0.0) || (lo > 0.0 && fin > 0.0),
                    "{shown}: t={t}: early [{lo}, {hi}] vs final {fin}"
                );
                // At the earliest frame: the bounds the frame before were not decisive.
                let before = seen.iter().find(|x| x.0 + 1 == f);
                assert!(before.is_none_or(|&(_, l, h)| !(l > 0.0 || h < 0.0)), "{shown}: t={t}: early verdict late");
            } else {
                // No early verdict: no open-window bounds were decisive.
                assert!(
                    seen.iter().all(|&(f, l, h)| f >= t + d || !(l > 0.0 || h < 0.0)),
                    "{shown}: t={t}: decisive bounds but no early verdict"
                );
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    #[test]
    fn early_bounds_contain_narrow_and_close_on_the_final_value(
        formulas in proptest::collection::vec(formula(true), 1..3),
        trace in trace(),
    ) {
        check(&constrained(formulas), &trace);
    }
}

#[test]
fn a_violation_of_always_is_reported_at_the_first_offending_frame() {
    // G[0,300] (cos(z, fire) > 0.5): cosine distance is bounded, so nothing needs
    // the window to close. The view resembles fire at frame 3.
    let avoid = Formula::new(FormulaKind::Pred {
        signal: Signal::Dist { metric: Metric::Cos, input: InputId(2), target: TargetId(0) },
        sense: Sense::Above,
        threshold: 0.5,
        calibration: None,
    });
    let spec = Formula::new(FormulaKind::Temporal {
        op: Unary::Always,
        window: Some(Window { lo: 0, hi: 300 }),
        body: Rc::new(avoid),
    });
    let program = constrained(vec![spec]);
    // Target a = (1, 0, 0.5)/‖·‖ direction; frames look away from it, except frame 3.
    let away = [0.0, 1.0, 0.0];
    let fire = [0.894_427_2, 0.0, 0.447_213_6];
    let frames: Vec<f32> = (0..10)
        .flat_map(|k| {
            let z = if k == 3 { fire } else { away };
            [0.0, 0.0, z[0], z[1], z[2]]
        })
        .collect();
    let o = observe(&program, &Trace::from_frames(5, frames));
    let at_3: Vec<u64> = o.early.iter().filter(|e| e.2 == 3).map(|e| e.1).collect();
    assert_eq!(at_3, vec![0, 1, 2, 3], "every open time is violated at frame 3, not 300 frames later");
    assert!(o.early.iter().all(|e| e.4 < 0.0 && e.2 == 3));
}
