//! The reference semantics as first written: every operator a fold over its
//! window, O(n · w) per operator and O(n²) for unbounded `U` and `S` — the
//! definitions word for word (docs/LANGUAGE.md). `etl_compiler::reference`
//! now computes the same bits in linear time; this is the oracle both it and
//! the streaming runtime are checked against.

use etl::compiler::hir::{Formula, FormulaKind, Program, Signal, Unary};
use etl::compiler::trace::Trace;
use etl::runtime::distance;
use etl::runtime::robustness::{self, BOTTOM, TOP, and, not, or};
use etl::runtime::table::{Sense, Window};

/// `ρ(formula, t)` for every `t` in the trace, by the definitions.
pub fn evaluate(program: &Program, formula: &Formula, trace: &Trace) -> Vec<f32> {
    Naive { program, trace }.eval(formula)
}

struct Naive<'a> {
    program: &'a Program,
    trace: &'a Trace,
}

/// The frames `[lo, hi] ∩ [0, n−1]` as a range (empty if disjoint).
fn clip(lo: i64, hi: i64, n: usize) -> std::ops::Range<usize> {
    let lo = lo.max(0);
    let hi = hi.min(n as i64 - 1);
    if lo > hi { 0..0 } else { lo as usize..hi as usize + 1 }
}

impl Naive<'_> {
    fn signal(&self, s: Signal, t: usize) -> f32 {
        let frame = self.trace.frame(t);
        match s {
            Signal::Scalar(i) => frame[self.program.input_offset(i)],
            Signal::Dist { metric, input, target } => {
                let at = self.program.input_offset(input);
                let x = &frame[at..at + self.program.inputs[input.index()].kind.len()];
                distance::to_target(metric, x, &self.program.targets[target.index()].view())
            }
        }
    }

    fn eval(&self, f: &Formula) -> Vec<f32> {
        let n = self.trace.len();
        let ts = 0..n;
        match &f.kind {
            FormulaKind::Const(b) => vec![if *b { TOP } else { BOTTOM }; n],
            FormulaKind::Pred { signal, sense, threshold, .. } => ts
                .map(|t| {
                    let s = self.signal(*signal, t);
                    match sense {
                        Sense::Below => robustness::pred(*threshold, s),
                        Sense::Above => robustness::pred(s, *threshold),
                    }
                })
                .collect(),
            FormulaKind::Not(x) => self.eval(x).into_iter().map(not).collect(),
            FormulaKind::And(a, b) => self.eval(a).into_iter().zip(self.eval(b)).map(|(a, b)| and(a, b)).collect(),
            FormulaKind::Or(a, b) => self.eval(a).into_iter().zip(self.eval(b)).map(|(a, b)| or(a, b)).collect(),
            FormulaKind::Implies(a, b) => {
                self.eval(a).into_iter().zip(self.eval(b)).map(|(a, b)| or(not(a), b)).collect()
            }
            FormulaKind::Temporal { op, window, body } => {
                let x = self.eval(body);
                let max = matches!(op, Unary::Eventually | Unary::Once);
                ts.map(|t| {
                    let t = t as i64;
                    let range = match (op.is_past(), window) {
                        (false, Some(Window { lo, hi })) => clip(t + *lo as i64, t + *hi as i64, n),
                        (false, None) => clip(t, n as i64 - 1, n),
                        (true, Some(Window { lo, hi })) => clip(t - *hi as i64, t - *lo as i64, n),
                        (true, None) => clip(0, t, n),
                    };
                    let values = x[range].iter().copied();
                    if max { values.fold(BOTTOM, or) } else { values.fold(TOP, and) }
                })
                .collect()
            }
            FormulaKind::Until { window, phi, psi } => {
                let (p, q) = (self.eval(phi), self.eval(psi));
                ts.map(|t| {
                    let (lo, hi) = window.map_or((0, n as i64 - 1 - t as i64), |w| (w.lo as i64, w.hi as i64));
                    // max over witnesses k of min(ψ(k), min φ over [t, k))
                    clip(t as i64 + lo, t as i64 + hi, n)
                        .map(|k| p[t..k].iter().copied().fold(q[k], and))
                        .fold(BOTTOM, or)
                })
                .collect()
            }
            FormulaKind::Since { window, phi, psi } => {
                let (p, q) = (self.eval(phi), self.eval(psi));
                ts.map(|t| {
                    let (lo, hi) = window.map_or((0, t as i64), |w| (w.lo as i64, w.hi as i64));
                    // max over witnesses k of min(ψ(k), min φ over (k, t])
                    clip(t as i64 - hi, t as i64 - lo, n)
                        .map(|k| p[k + 1..=t].iter().copied().fold(q[k], and))
                        .fold(BOTTOM, or)
                })
                .collect()
            }
        }
    }
}

mod checks {
    use crate::differential::{formula, program, trace};
    use etl::compiler::reference;
    use proptest::prelude::*;

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        /// The linear-time reference evaluator is the definitions, bit for bit,
        /// on every operator (unbounded ones too), nested, over random traces.
        #[test]
        fn the_reference_evaluator_is_the_definitions(
            formulas in proptest::collection::vec(formula(false), 1..4),
            trace in trace(),
        ) {
            let program = program(formulas);
            let all = reference::evaluate_all(&program, &trace);
            for (spec, fast) in program.specs.iter().zip(&all) {
                let slow = super::evaluate(&program, &spec.formula, &trace);
                prop_assert_eq!(bits(fast), bits(&slow), "{}", spec.formula.display(&program));
            }
        }

        /// And so is the streaming runtime, directly against the definitions
        /// (its main differential test compares it with the reference).
        #[test]
        fn the_runtime_is_the_definitions(
            formulas in proptest::collection::vec(formula(true), 1..3),
            trace in trace(),
        ) {
            let program = program(formulas);
            let words = etl::compiler::lower::lower(&program).unwrap();
            let (table, _) = etl::runtime::MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
            let streamed = crate::differential::run_monitor(table, &trace, &[]);
            for (spec, emitted) in program.specs.iter().zip(&streamed) {
                let slow = super::evaluate(&program, &spec.formula, &trace);
                let got: Vec<f32> = emitted.iter().map(|v| v.1).collect();
                prop_assert_eq!(bits(&got), bits(&slow), "{}", spec.formula.display(&program));
            }
        }
    }

    /// 10,000 frames of an unbounded until took over two minutes by the
    /// definitions; linear, it is instant (no timing asserted: the work is
    /// what changed, and the test would hang, not pass, if it regressed).
    #[test]
    fn long_traces_of_unbounded_until_and_wide_windows_evaluate() {
        let src = "input a: f32\ninput b: f32\nspec u = (a > 0) U (b > 0)\nspec s = (a > 0) S[0, 5000] (b > 0)\nspec g = G[100, 9000] (a > -2)";
        let program = etl::compiler::check_source(src, ".".as_ref()).unwrap();
        let n = 10_000;
        let frames: Vec<f32> =
            (0..n).flat_map(|k| [((k % 7) as f32) - 1.0, if k == n - 1 { 1.0 } else { -1.0 }]).collect();
        let trace = etl::compiler::trace::Trace::from_frames(2, frames);
        let values = reference::evaluate_all(&program, &trace);
        // a > 0 fails every 7 frames, so b's single success at the end reaches only the last few frames.
        assert_eq!(values[0][n - 1], 1.0);
        assert!(values[0][0] < 0.0);
        assert_eq!(values[2][0], 1.0, "min of a + 2 over [100, 9000]: a = -1 at some frame there");
    }
}
