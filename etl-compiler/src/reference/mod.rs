//! The reference evaluator: robustness over a whole finite trace, from the
//! definitions (see `docs/LANGUAGE.md`), in time linear in the trace for
//! every operator: a window's fold is a sliding fold (`reference/window.rs`), and an
//! unbounded `U` or `S` its one-line recurrence. It is what `etlc eval` and
//! `etlc plot` compute, and the oracle the streaming runtime is tested
//! against; the definitions themselves, fold by fold (O(n · w), O(n²) for
//! unbounded `U`/`S`), stay in the tests (`tests/naive.rs`) as the oracle of
//! both.
//!
//! Windows are clipped to the trace `[0, n−1]`; `max ∅ = −inf`, `min ∅ = +inf`.

pub mod explain;
mod window;
pub mod witness;

use window::{Fold, sliding};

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

/// `max`, for `F` and `O` windows.
#[derive(Clone, Copy)]
struct Max(f32);
impl Fold for Max {
    const IDENTITY: Max = Max(BOTTOM);
    fn then(self, later: Max) -> Max {
        Max(or(self.0, later.0))
    }
}

/// `min`, for `G` and `H` windows (and the `φ` prefix of `U`/`S`).
#[derive(Clone, Copy)]
struct Min(f32);
impl Fold for Min {
    const IDENTITY: Min = Min(TOP);
    fn then(self, later: Min) -> Min {
        Min(and(self.0, later.0))
    }
}

/// A run of frames seen by `φ U ψ` from its start: `u = max_k min(ψ(k),
/// min φ over [start, k))` over its frames `k`, and `m = min φ` over it.
/// Two runs, earlier then later: `u = max(u₁, min(m₁, u₂))`, `m = min(m₁, m₂)`.
#[derive(Clone, Copy)]
struct UntilRun {
    u: f32,
    m: f32,
}
impl Fold for UntilRun {
    const IDENTITY: UntilRun = UntilRun { u: BOTTOM, m: TOP };
    fn then(self, later: UntilRun) -> UntilRun {
        UntilRun { u: or(self.u, and(self.m, later.u)), m: and(self.m, later.m) }
    }
}

/// A run of frames seen by `φ S ψ` from its end: `u = max_k min(ψ(k),
/// min φ over (k, end])`, `m = min φ`. Earlier then later:
/// `u = max(u₂, min(m₂, u₁))`, `m = min(m₁, m₂)`.
#[derive(Clone, Copy)]
struct SinceRun {
    u: f32,
    m: f32,
}
impl Fold for SinceRun {
    const IDENTITY: SinceRun = SinceRun { u: BOTTOM, m: TOP };
    fn then(self, later: SinceRun) -> SinceRun {
        SinceRun { u: or(later.u, and(later.m, self.u)), m: and(self.m, later.m) }
    }
}

/// `min φ` over `[s_t, s_t + w − 1]` (clipped) for each `t`; `+inf` when `w = 0`.
fn window_min(p: &[f32], w: u32, start: impl Fn(usize) -> i64) -> Vec<f32> {
    if w == 0 {
        return vec![TOP; p.len()];
    }
    let x: Vec<Min> = p.iter().map(|&v| Min(v)).collect();
    sliding(&x, w as usize, start).into_iter().map(|m| m.0).collect()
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
                match (op.is_past(), window) {
                    (past, Some(Window { lo, hi })) => {
                        let (lo, hi) = (i64::from(*lo), i64::from(*hi));
                        let w = (hi - lo + 1) as usize;
                        // The window of t: [t + lo, t + hi] ahead, [t − hi, t − lo] behind.
                        let start = |t: usize| if past { t as i64 - hi } else { t as i64 + lo };
                        if max {
                            let x: Vec<Max> = x.iter().map(|&v| Max(v)).collect();
                            sliding(&x, w, start).into_iter().map(|v| v.0).collect()
                        } else {
                            let x: Vec<Min> = x.iter().map(|&v| Min(v)).collect();
                            sliding(&x, w, start).into_iter().map(|v| v.0).collect()
                        }
                    }
                    // To the end of the trace, or from its start: a running fold.
                    (false, None) => {
                        let mut acc = if max { BOTTOM } else { TOP };
                        let mut out: Vec<f32> = x
                            .iter()
                            .rev()
                            .map(|&v| {
                                acc = if max { or(v, acc) } else { and(v, acc) };
                                acc
                            })
                            .collect();
                        out.reverse();
                        out
                    }
                    (true, None) => {
                        let mut acc = if max { BOTTOM } else { TOP };
                        x.iter()
                            .map(|&v| {
                                acc = if max { or(acc, v) } else { and(acc, v) };
                                acc
                            })
                            .collect()
                    }
                }
            }
            FormulaKind::Until { window, phi, psi } => {
                let (p, q) = (self.eval(phi), self.eval(psi));
                match window {
                    // max over witnesses k ∈ [t+a, t+b] of min(ψ(k), min φ over [t, k))
                    //   = min(min φ over [t, t+a), the until run over [t+a, t+b]).
                    Some(Window { lo, hi }) => {
                        let held = window_min(&p, *lo, |t| t as i64);
                        let runs: Vec<UntilRun> = p.iter().zip(&q).map(|(&m, &u)| UntilRun { u, m }).collect();
                        let w = (hi - lo + 1) as usize;
                        let witness = sliding(&runs, w, |t| t as i64 + i64::from(*lo));
                        held.into_iter().zip(witness).map(|(h, r)| and(h, r.u)).collect()
                    }
                    // Witnesses to the end: U(t) = max(ψ(t), min(φ(t), U(t+1))).
                    None => {
                        let mut next = BOTTOM;
                        let mut out: Vec<f32> = p
                            .iter()
                            .zip(&q)
                            .rev()
                            .map(|(&p, &q)| {
                                next = or(q, and(p, next));
                                next
                            })
                            .collect();
                        out.reverse();
                        out
                    }
                }
            }
            FormulaKind::Since { window, phi, psi } => {
                let (p, q) = (self.eval(phi), self.eval(psi));
                match window {
                    // max over witnesses k ∈ [t−b, t−a] of min(ψ(k), min φ over (k, t])
                    //   = min(min φ over (t−a, t], the since run over [t−b, t−a]).
                    Some(Window { lo, hi }) => {
                        let held = window_min(&p, *lo, |t| t as i64 - i64::from(*lo) + 1);
                        let runs: Vec<SinceRun> = p.iter().zip(&q).map(|(&m, &u)| SinceRun { u, m }).collect();
                        let w = (hi - lo + 1) as usize;
                        let witness = sliding(&runs, w, |t| t as i64 - i64::from(*hi));
                        held.into_iter().zip(witness).map(|(h, r)| and(h, r.u)).collect()
                    }
                    // Witnesses from the start: S(t) = max(ψ(t), min(φ(t), S(t−1))).
                    None => {
                        let mut last = BOTTOM;
                        p.iter()
                            .zip(&q)
                            .map(|(&p, &q)| {
                                last = or(q, and(p, last));
                                last
                            })
                            .collect()
                    }
                }
            }
        }
    }
}
