//! Witnesses: which predicate, at which frame, gives a formula its value.
//!
//! A formula built from predicates with `min`, `max` and negation takes, at
//! every time, the value of one predicate at one frame (or of a constant, or
//! of an empty window's `±inf`). [`evaluate`] computes that leaf with every
//! value: the reference evaluator's algorithms, written once over its
//! `Value` trait, run over [`Witnessed`] values instead of `f32`s.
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

use crate::hir::{Formula, Program};
use crate::trace::Trace;
use etl_runtime::robustness::{self, BOTTOM, TOP};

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
    /// `true`, and `min ∅`: no witness.
    pub const TOP: Witnessed = Witnessed { rho: TOP, witness: Witness::HIGH };
    /// `false`, and `max ∅`: no witness.
    pub const BOTTOM: Witnessed = Witnessed { rho: BOTTOM, witness: Witness::LOW };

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

impl super::Value for Witnessed {
    const TOP: Witnessed = Witnessed::TOP;
    const BOTTOM: Witnessed = Witnessed::BOTTOM;
    fn min(self, other: Witnessed) -> Witnessed {
        Witnessed::min(self, other)
    }
    fn max(self, other: Witnessed) -> Witnessed {
        Witnessed::max(self, other)
    }
    fn negated(self) -> Witnessed {
        Witnessed::negated(self)
    }
    fn leaf(rho: f32, t: usize, atom: u32) -> Witnessed {
        Witnessed { rho, witness: Witness::at(t, atom) }
    }
}

/// `ρ(formula, t)` with its witness, for every `t`: the reference
/// evaluator's algorithms over witnessed values.
pub fn evaluate(program: &Program, formula: &Formula, trace: &Trace) -> Vec<Witnessed> {
    super::Evaluator::<Witnessed>::keeping_all(program, trace).eval(formula).to_vec()
}
