//! The reference evaluator: robustness over a whole finite trace, written
//! straight from the definitions (see `docs/LANGUAGE.md`). It is slow on
//! purpose — O(n · w) per operator — and it is the oracle the streaming
//! runtime is tested against.
//!
//! Windows are clipped to the trace `[0, n−1]`; `max ∅ = −inf`, `min ∅ = +inf`.

use crate::hir::{Formula, FormulaKind, Program, Signal, Unary};
use crate::trace::Trace;
use etl_runtime::distance;
use etl_runtime::robustness::{self, BOTTOM, TOP, and, not, or};
use etl_runtime::table::{Sense, Window};
use std::collections::HashMap;

/// `ρ(formula, t)` for every `t` in the trace.
///
/// ```
/// use etl_compiler::{reference, trace::Trace};
/// let program = etl_compiler::check_source("input u: f32\nspec reach = F (u > 0)", ".".as_ref()).unwrap();
/// // The paper's worked example: f_u over four frames, and ρ(F(f_u > 0), 0).
/// let trace = Trace::from_frames(1, vec![-0.0461393, -0.05276561, 0.08344626, 0.0541718]);
/// let rho = reference::evaluate(&program, &program.specs[0].formula, &trace);
/// assert_eq!(rho[0], 0.08344626);
/// ```
pub fn evaluate(program: &Program, formula: &Formula, trace: &Trace) -> Vec<f32> {
    Evaluator::new(program, trace, [formula]).eval(formula)
}

/// `ρ(spec, t)` for every spec and every `t`: `result[spec][t]`.
pub fn evaluate_all(program: &Program, trace: &Trace) -> Vec<Vec<f32>> {
    let mut evaluator = Evaluator::new(program, trace, program.specs.iter().map(|s| &*s.formula));
    program.specs.iter().map(|s| evaluator.eval(&s.formula)).collect()
}

/// [`evaluate_all`] over a trace with rejected frames, as the streaming
/// monitor treats them: a frame that `accepted` says no to is missing (its
/// row is NaN), and each run of accepted frames between missing ones is a
/// trace of its own (the monitor restarts after a missing frame; windows end
/// at the run's ends).
pub fn evaluate_segments(program: &Program, trace: &Trace, accepted: &[bool]) -> Vec<Vec<f32>> {
    let n = trace.len();
    let mut out = vec![vec![f32::NAN; n]; program.specs.len()];
    let mut t = 0;
    while t < n {
        if !accepted[t] {
            t += 1;
            continue;
        }
        let end = (t..n).find(|&k| !accepted[k]).unwrap_or(n);
        let values = evaluate_all(program, &trace.slice(t..end));
        for (row, segment) in out.iter_mut().zip(values) {
            row[t..end].copy_from_slice(&segment);
        }
        t = end;
    }
    out
}

struct Evaluator<'a> {
    program: &'a Program,
    trace: &'a Trace,
    /// Sub-formulas with more than one parent (a `let` used twice), and ρ of
    /// those evaluated so far: each is evaluated once, and only they are kept.
    shared: HashMap<*const Formula, Option<Vec<f32>>>,
}

/// The frames `[lo, hi] ∩ [0, n−1]` as a range (empty if disjoint).
fn clip(lo: i64, hi: i64, n: usize) -> std::ops::Range<usize> {
    let lo = lo.max(0);
    let hi = hi.min(n as i64 - 1);
    if lo > hi { 0..0 } else { lo as usize..hi as usize + 1 }
}

impl<'a> Evaluator<'a> {
    fn new<'f>(program: &'a Program, trace: &'a Trace, roots: impl IntoIterator<Item = &'f Formula>) -> Self {
        let mut parents: HashMap<*const Formula, usize> = HashMap::new();
        let mut seen = std::collections::HashSet::new();
        for root in roots {
            *parents.entry(root.key()).or_default() += 1;
            for f in root.post_order() {
                if seen.insert(f.key()) {
                    for child in f.children() {
                        *parents.entry(child.key()).or_default() += 1;
                    }
                }
            }
        }
        let shared = parents.into_iter().filter(|&(_, n)| n > 1).map(|(key, _)| (key, None)).collect();
        Evaluator { program, trace, shared }
    }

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

    fn eval(&mut self, f: &Formula) -> Vec<f32> {
        if let Some(Some(rho)) = self.shared.get(&f.key()) {
            return rho.clone();
        }
        let rho = crate::limits::with_stack(|| self.eval_once(f));
        if let Some(slot) = self.shared.get_mut(&f.key()) {
            *slot = Some(rho.clone());
        }
        rho
    }

    fn eval_once(&mut self, f: &Formula) -> Vec<f32> {
        let n = self.trace.len();
        let ts = 0..n;
        match &f.kind {
            FormulaKind::Const(b) => vec![if *b { TOP } else { BOTTOM }; n],
            FormulaKind::Pred { signal, sense, threshold } => ts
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
