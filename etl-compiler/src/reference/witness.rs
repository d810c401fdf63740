//! Witnesses: which predicate, at which frame, gives a formula its value.
//!
//! A formula built from predicates with `min`, `max` and negation takes, at
//! every time, the value of one predicate at one frame (or of a constant, or
//! of an empty window's `±inf`). [`evaluate`] computes that leaf with every
//! value, by running the reference evaluator's algorithms over
//! [`Witnessed`] values instead of `f32`s.
//!
//! Ties need a rule, and it must not depend on how a fold is bracketed (the
//! reference's sliding blocks, the runtime's, the lowering's rewrite of
//! `U[a,b]`): witnessed values are totally ordered — by value, then by
//! [`Witness`] (frame, then the predicate's atom rank, [`Program::atoms`]) —
//! and `∧`, `G`, `H` take the least, `∨`, `F`, `O` the greatest; `¬` keeps its
//! operand's witness. In one total order `min` and `max` form a distributive
//! lattice, so every rearrangement of a formula that is exact on values
//! (all the evaluators' are) is exact on witnesses too. On an exact tie a
//! minimum thus names the earliest frame, a maximum the latest.

use super::window::{Fold, sliding};
use crate::hir::{Atom, Formula, FormulaKind, Program, Signal, Unary};
use crate::trace::Trace;
use etl_runtime::robustness::{self, BOTTOM, TOP};
use etl_runtime::table::{Sense, Window};
use std::collections::HashMap;
use std::rc::Rc;

/// The leaf a value comes from, as one ordered key: `(frame + 1) << 32 |
/// atom rank`, or [`Witness::LOW`] / [`Witness::HIGH`] for none (an empty
/// window or a constant: the identities of `max` and `min`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Witness(pub u64);

impl Witness {
    /// No leaf, below every leaf: `false` and `max ∅`.
    pub const LOW: Witness = Witness(0);
    /// No leaf, above every leaf: `true` and `min ∅`.
    pub const HIGH: Witness = Witness(u64::MAX);

    /// The predicate of atom rank `atom` at `frame`.
    pub fn at(frame: usize, atom: u32) -> Witness {
        Witness(((frame as u64 + 1) << 32) | u64::from(atom))
    }
    /// The frame, if a predicate gave the value.
    pub fn frame(self) -> Option<usize> {
        self.is_leaf().then(|| ((self.0 >> 32) - 1) as usize)
    }
    /// The atom rank ([`Program::atoms`]), if a predicate gave the value.
    pub fn atom(self) -> Option<u32> {
        self.is_leaf().then_some(self.0 as u32)
    }
    fn is_leaf(self) -> bool {
        self != Witness::LOW && self != Witness::HIGH
    }
}

/// A robustness value and the leaf it comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Witnessed {
    /// The value, bit for bit the reference evaluator's.
    pub rho: f32,
    /// Where it comes from.
    pub witness: Witness,
}

impl Witnessed {
    const TOP: Witnessed = Witnessed { rho: TOP, witness: Witness::HIGH };
    const BOTTOM: Witnessed = Witnessed { rho: BOTTOM, witness: Witness::LOW };

    fn below(self, other: Witnessed) -> bool {
        self.rho < other.rho || (self.rho == other.rho && self.witness < other.witness)
    }
    /// The lesser in the witnesses' order (`∧`).
    pub fn min(self, other: Witnessed) -> Witnessed {
        if other.below(self) { other } else { self }
    }
    /// The greater (`∨`).
    pub fn max(self, other: Witnessed) -> Witnessed {
        if self.below(other) { other } else { self }
    }
    /// `¬`: the value negated, the witness kept.
    pub fn negated(self) -> Witnessed {
        Witnessed { rho: robustness::not(self.rho), witness: self.witness }
    }
    /// The same value and witness (bit for bit).
    pub fn same(self, other: Witnessed) -> bool {
        self.rho.to_bits() == other.rho.to_bits() && self.witness == other.witness
    }
}

#[derive(Clone, Copy)]
struct Max(Witnessed);
impl Fold for Max {
    const IDENTITY: Max = Max(Witnessed::BOTTOM);
    fn then(self, later: Max) -> Max {
        Max(self.0.max(later.0))
    }
}

#[derive(Clone, Copy)]
struct Min(Witnessed);
impl Fold for Min {
    const IDENTITY: Min = Min(Witnessed::TOP);
    fn then(self, later: Min) -> Min {
        Min(self.0.min(later.0))
    }
}

/// The until run of `reference`, over witnessed values.
#[derive(Clone, Copy)]
struct UntilRun {
    u: Witnessed,
    m: Witnessed,
}
impl Fold for UntilRun {
    const IDENTITY: UntilRun = UntilRun { u: Witnessed::BOTTOM, m: Witnessed::TOP };
    fn then(self, later: UntilRun) -> UntilRun {
        UntilRun { u: self.u.max(self.m.min(later.u)), m: self.m.min(later.m) }
    }
}

/// The since run of `reference`, over witnessed values.
#[derive(Clone, Copy)]
struct SinceRun {
    u: Witnessed,
    m: Witnessed,
}
impl Fold for SinceRun {
    const IDENTITY: SinceRun = SinceRun { u: Witnessed::BOTTOM, m: Witnessed::TOP };
    fn then(self, later: SinceRun) -> SinceRun {
        SinceRun { u: later.u.max(later.m.min(self.u)), m: self.m.min(later.m) }
    }
}

/// `min φ` over `[s_t, s_t + w − 1]` (clipped) for each `t`; the identity when `w = 0`.
fn window_min(p: &[Witnessed], w: u32, start: impl Fn(usize) -> i64) -> Vec<Witnessed> {
    if w == 0 {
        return vec![Witnessed::TOP; p.len()];
    }
    let x: Vec<Min> = p.iter().map(|&v| Min(v)).collect();
    sliding(&x, w as usize, start).into_iter().map(|m| m.0).collect()
}

/// Witnessed values of every sub-formula evaluated, kept for the explanation's descent.
pub struct Evaluator<'a> {
    program: &'a Program,
    trace: &'a Trace,
    atoms: Vec<Atom>,
    values: HashMap<*const Formula, Rc<Vec<Witnessed>>>,
}

impl<'a> Evaluator<'a> {
    /// An evaluator over `trace`.
    pub fn new(program: &'a Program, trace: &'a Trace) -> Evaluator<'a> {
        Evaluator { program, trace, atoms: program.atoms(), values: HashMap::new() }
    }

    /// The atoms, by rank.
    pub fn atoms(&self) -> &[Atom] {
        &self.atoms
    }

    /// The rank of the atom of `signal` and `threshold`.
    fn rank(&self, signal: Signal, threshold: f32) -> u32 {
        let atom = Atom { signal, threshold };
        self.atoms.binary_search_by(|a| a.order(&atom)).unwrap_or(0) as u32
    }

    /// A predicate's signal at frame `t`: the distance or the scalar.
    pub fn signal(&self, s: Signal, t: usize) -> f32 {
        let frame = self.trace.frame(t);
        match s {
            Signal::Scalar(i) => frame[self.program.input_offset(i)],
            Signal::Dist { metric, input, target } => {
                let at = self.program.input_offset(input);
                let x = &frame[at..at + self.program.inputs[input.index()].kind.len()];
                etl_runtime::distance::to_target(metric, x, &self.program.targets[target.index()].view())
            }
        }
    }

    /// `f`'s witnessed value at every time of the trace.
    pub fn eval(&mut self, f: &Formula) -> Rc<Vec<Witnessed>> {
        if let Some(v) = self.values.get(&f.key()) {
            return v.clone();
        }
        let v = Rc::new(crate::limits::with_stack(|| self.eval_once(f)));
        self.values.insert(f.key(), v.clone());
        v
    }

    fn eval_once(&mut self, f: &Formula) -> Vec<Witnessed> {
        let n = self.trace.len();
        match &f.kind {
            FormulaKind::Const(b) => vec![if *b { Witnessed::TOP } else { Witnessed::BOTTOM }; n],
            FormulaKind::Pred { signal, sense, threshold, .. } => {
                let atom = self.rank(*signal, *threshold);
                (0..n)
                    .map(|t| {
                        let s = self.signal(*signal, t);
                        let rho = match sense {
                            Sense::Below => robustness::pred(*threshold, s),
                            Sense::Above => robustness::pred(s, *threshold),
                        };
                        Witnessed { rho, witness: Witness::at(t, atom) }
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
                        let start = |t: usize| if past { t as i64 - hi } else { t as i64 + lo };
                        if max {
                            let x: Vec<Max> = x.iter().map(|&v| Max(v)).collect();
                            sliding(&x, w, start).into_iter().map(|v| v.0).collect()
                        } else {
                            let x: Vec<Min> = x.iter().map(|&v| Min(v)).collect();
                            sliding(&x, w, start).into_iter().map(|v| v.0).collect()
                        }
                    }
                    (false, None) => {
                        let mut acc = if max { Witnessed::BOTTOM } else { Witnessed::TOP };
                        let mut out: Vec<Witnessed> = x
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
                        let mut acc = if max { Witnessed::BOTTOM } else { Witnessed::TOP };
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
                    Some(Window { lo, hi }) => {
                        let held = window_min(&p, *lo, |t| t as i64);
                        let runs: Vec<UntilRun> = p.iter().zip(q.iter()).map(|(&m, &u)| UntilRun { u, m }).collect();
                        let w = (hi - lo + 1) as usize;
                        let witness = sliding(&runs, w, |t| t as i64 + i64::from(*lo));
                        held.into_iter().zip(witness).map(|(h, r)| h.min(r.u)).collect()
                    }
                    None => {
                        let mut next = Witnessed::BOTTOM;
                        let mut out: Vec<Witnessed> = p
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
                    Some(Window { lo, hi }) => {
                        let held = window_min(&p, *lo, |t| t as i64 - i64::from(*lo) + 1);
                        let runs: Vec<SinceRun> = p.iter().zip(q.iter()).map(|(&m, &u)| SinceRun { u, m }).collect();
                        let w = (hi - lo + 1) as usize;
                        let witness = sliding(&runs, w, |t| t as i64 - i64::from(*hi));
                        held.into_iter().zip(witness).map(|(h, r)| h.min(r.u)).collect()
                    }
                    None => {
                        let mut last = Witnessed::BOTTOM;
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

/// `ρ(formula, t)` with its witness, for every `t`.
pub fn evaluate(program: &Program, formula: &Formula, trace: &Trace) -> Vec<Witnessed> {
    Evaluator::new(program, trace).eval(formula).to_vec()
}
