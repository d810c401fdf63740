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
use std::rc::Rc;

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
    owned(Evaluator::<f32>::new(program, trace, [formula]).eval(formula))
}

fn owned<V: Clone>(values: Rc<Vec<V>>) -> Vec<V> {
    Rc::try_unwrap(values).unwrap_or_else(|shared| (*shared).clone())
}

/// `ρ(spec, t)` for every spec and every `t`: `result[spec][t]`.
pub fn evaluate_all(program: &Program, trace: &Trace) -> Vec<Vec<f32>> {
    let mut evaluator = Evaluator::<f32>::new(program, trace, program.specs.iter().map(|s| &*s.formula));
    program.specs.iter().map(|s| owned(evaluator.eval(&s.formula))).collect()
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

/// A robustness value the evaluator can compute with: a plain `f32`, or one
/// carrying its witness ([`witness::Witnessed`]). The algorithms are written
/// once, over this.
pub(crate) trait Value: Copy {
    /// `true`, and `min ∅`.
    const TOP: Self;
    /// `false`, and `max ∅`.
    const BOTTOM: Self;
    /// `∧`.
    fn min(self, other: Self) -> Self;
    /// `∨`.
    fn max(self, other: Self) -> Self;
    /// `¬`.
    fn negated(self) -> Self;
    /// A predicate's value `rho` at frame `t`, atom rank `atom`.
    fn leaf(rho: f32, t: usize, atom: u32) -> Self;
}

impl Value for f32 {
    const TOP: f32 = TOP;
    const BOTTOM: f32 = BOTTOM;
    #[inline]
    fn min(self, other: f32) -> f32 {
        and(self, other)
    }
    #[inline]
    fn max(self, other: f32) -> f32 {
        or(self, other)
    }
    #[inline]
    fn negated(self) -> f32 {
        not(self)
    }
    #[inline]
    fn leaf(rho: f32, _: usize, _: u32) -> f32 {
        rho
    }
}

/// Evaluates sub-formulas over the whole trace, each once.
pub(crate) struct Evaluator<'a, V> {
    program: &'a Program,
    trace: &'a Trace,
    /// The atoms by rank ([`Program::atoms`]), for witnesses' ties.
    atoms: Vec<crate::hir::Atom>,
    /// Sub-formulas whose values are kept: with more than one parent (a
    /// `let` used twice), or every one ([`Evaluator::keeping_all`]); `None`
    /// until evaluated.
    kept: HashMap<*const Formula, Option<Rc<Vec<V>>>>,
    keep_all: bool,
}

/// `max`, for `F` and `O` windows.
#[derive(Clone, Copy)]
struct Max<V>(V);
impl<V: Value> Fold for Max<V> {
    const IDENTITY: Max<V> = Max(V::BOTTOM);
    fn then(self, later: Max<V>) -> Max<V> {
        Max(self.0.max(later.0))
    }
}

/// `min`, for `G` and `H` windows (and the `φ` prefix of `U`/`S`).
#[derive(Clone, Copy)]
struct Min<V>(V);
impl<V: Value> Fold for Min<V> {
    const IDENTITY: Min<V> = Min(V::TOP);
    fn then(self, later: Min<V>) -> Min<V> {
        Min(self.0.min(later.0))
    }
}

/// A run of frames seen by `φ U ψ` from its start: `u = max_k min(ψ(k),
/// min φ over [start, k))` over its frames `k`, and `m = min φ` over it.
/// Two runs, earlier then later: `u = max(u₁, min(m₁, u₂))`, `m = min(m₁, m₂)`.
#[derive(Clone, Copy)]
struct UntilRun<V> {
    u: V,
    m: V,
}
impl<V: Value> Fold for UntilRun<V> {
    const IDENTITY: UntilRun<V> = UntilRun { u: V::BOTTOM, m: V::TOP };
    fn then(self, later: UntilRun<V>) -> UntilRun<V> {
        UntilRun { u: self.u.max(self.m.min(later.u)), m: self.m.min(later.m) }
    }
}

/// A run of frames seen by `φ S ψ` from its end: `u = max_k min(ψ(k),
/// min φ over (k, end])`, `m = min φ`. Earlier then later:
/// `u = max(u₂, min(m₂, u₁))`, `m = min(m₁, m₂)`.
#[derive(Clone, Copy)]
struct SinceRun<V> {
    u: V,
    m: V,
}
impl<V: Value> Fold for SinceRun<V> {
    const IDENTITY: SinceRun<V> = SinceRun { u: V::BOTTOM, m: V::TOP };
    fn then(self, later: SinceRun<V>) -> SinceRun<V> {
        SinceRun { u: later.u.max(later.m.min(self.u)), m: self.m.min(later.m) }
    }
}

/// `min φ` over `[s_t, s_t + w − 1]` (clipped) for each `t`; `+inf` when `w = 0`.
fn window_min<V: Value>(p: &[V], w: u32, start: impl Fn(usize) -> i64) -> Vec<V> {
    if w == 0 {
        return vec![V::TOP; p.len()];
    }
    let x: Vec<Min<V>> = p.iter().map(|&v| Min(v)).collect();
    sliding(&x, w as usize, start).into_iter().map(|m| m.0).collect()
}

impl<'a, V: Value> Evaluator<'a, V> {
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
        let kept = parents.into_iter().filter(|&(_, n)| n > 1).map(|(key, _)| (key, None)).collect();
        Evaluator { program, trace, atoms: program.atoms(), kept, keep_all: false }
    }

    /// An evaluator that keeps every sub-formula's values (for a descent
    /// through them, as an explanation makes).
    pub(crate) fn keeping_all(program: &'a Program, trace: &'a Trace) -> Self {
        Evaluator { program, trace, atoms: program.atoms(), kept: HashMap::new(), keep_all: true }
    }

    /// The rank of the atom of `signal` and `threshold` ([`Program::atoms`]).
    fn rank(&self, signal: Signal, threshold: f32) -> u32 {
        let atom = crate::hir::Atom { signal, threshold };
        self.atoms.binary_search_by(|a| a.order(&atom)).unwrap_or(0) as u32
    }

    /// A predicate's signal at frame `t`: the distance, or the scalar input.
    pub(crate) fn signal(&self, s: Signal, t: usize) -> f32 {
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

    /// `f`'s value at every time of the trace.
    pub(crate) fn eval(&mut self, f: &Formula) -> Rc<Vec<V>> {
        if let Some(Some(rho)) = self.kept.get(&f.key()) {
            return rho.clone();
        }
        let rho = Rc::new(crate::limits::with_stack(|| self.eval_once(f)));
        if self.keep_all {
            self.kept.insert(f.key(), Some(rho.clone()));
        } else if let Some(slot) = self.kept.get_mut(&f.key()) {
            *slot = Some(rho.clone());
        }
        rho
    }

    fn eval_once(&mut self, f: &Formula) -> Vec<V> {
        let n = self.trace.len();
        let ts = 0..n;
        match &f.kind {
            FormulaKind::Const(b) => vec![if *b { V::TOP } else { V::BOTTOM }; n],
            FormulaKind::Pred { signal, sense, threshold, .. } => {
                let atom = self.rank(*signal, *threshold);
                ts.map(|t| {
                    let s = self.signal(*signal, t);
                    let rho = match sense {
                        Sense::Below => robustness::pred(*threshold, s),
                        Sense::Above => robustness::pred(s, *threshold),
                    };
                    V::leaf(rho, t, atom)
                })
                .collect()
            }
            FormulaKind::Not(x) => self.eval(x).iter().map(|v| v.negated()).collect(),
            FormulaKind::And(a, b) => {
                let (a, b) = (self.eval(a), self.eval(b));
                a.iter().zip(b.iter()).map(|(a, b)| a.min(*b)).collect()
            }
            FormulaKind::Or(a, b) => {
                let (a, b) = (self.eval(a), self.eval(b));
                a.iter().zip(b.iter()).map(|(a, b)| a.max(*b)).collect()
            }
            FormulaKind::Implies(a, b) => {
                let (a, b) = (self.eval(a), self.eval(b));
                a.iter().zip(b.iter()).map(|(a, b)| a.negated().max(*b)).collect()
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
                            let x: Vec<Max<V>> = x.iter().map(|&v| Max(v)).collect();
                            sliding(&x, w, start).into_iter().map(|v| v.0).collect()
                        } else {
                            let x: Vec<Min<V>> = x.iter().map(|&v| Min(v)).collect();
                            sliding(&x, w, start).into_iter().map(|v| v.0).collect()
                        }
                    }
                    // To the end of the trace, or from its start: a running fold.
                    (false, None) => {
                        let mut acc = if max { V::BOTTOM } else { V::TOP };
                        let mut out: Vec<V> = x
                            .iter()
                            .rev()
                            .map(|&v| {
                                acc = if max { v.max(acc) } else { v.min(acc) };
                                acc
                            })
                            .collect();
                        out.reverse();
                        out
                    }
                    (true, None) => {
                        let mut acc = if max { V::BOTTOM } else { V::TOP };
                        x.iter()
                            .map(|&v| {
                                acc = if max { acc.max(v) } else { acc.min(v) };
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
                        let runs: Vec<UntilRun<V>> = p.iter().zip(q.iter()).map(|(&m, &u)| UntilRun { u, m }).collect();
                        let w = (hi - lo + 1) as usize;
                        let witness = sliding(&runs, w, |t| t as i64 + i64::from(*lo));
                        held.into_iter().zip(witness).map(|(h, r)| h.min(r.u)).collect()
                    }
                    // Witnesses to the end: U(t) = max(ψ(t), min(φ(t), U(t+1))).
                    None => {
                        let mut next = V::BOTTOM;
                        let mut out: Vec<V> = p
                            .iter()
                            .zip(q.iter())
                            .rev()
                            .map(|(&p, &q)| {
                                next = q.max(p.min(next));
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
                        let runs: Vec<SinceRun<V>> = p.iter().zip(q.iter()).map(|(&m, &u)| SinceRun { u, m }).collect();
                        let w = (hi - lo + 1) as usize;
                        let witness = sliding(&runs, w, |t| t as i64 - i64::from(*hi));
                        held.into_iter().zip(witness).map(|(h, r)| h.min(r.u)).collect()
                    }
                    // Witnesses from the start: S(t) = max(ψ(t), min(φ(t), S(t−1))).
                    None => {
                        let mut last = V::BOTTOM;
                        p.iter()
                            .zip(q.iter())
                            .map(|(&p, &q)| {
                                last = q.max(p.min(last));
                                last
                            })
                            .collect()
                    }
                }
            }
        }
    }
}
