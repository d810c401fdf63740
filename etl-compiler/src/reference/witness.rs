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

// The witnesses' types and order are the runtime's: one definition, so the
// reference and the monitor cannot order ties differently.
pub use etl_runtime::witness::{Witness, Witnessed};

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
        Witnessed { rho, witness: Witness::at(t as u64, atom) }
    }
}

/// `ρ(formula, t)` with its witness, for every `t`: the reference
/// evaluator's algorithms over witnessed values.
pub fn evaluate(program: &Program, formula: &Formula, trace: &Trace) -> Vec<Witnessed> {
    super::Evaluator::<Witnessed>::keeping_all(program, trace).eval(formula).to_vec()
}
