//! Witnesses: which predicate, at which frame, gives a value.
//!
//! A formula made of predicates, `min`, `max` and negation takes, at every
//! time, the value of one comparison node at one frame — its witness — or of
//! a constant or an empty window (none). A monitor made with
//! [`crate::Options::witnesses`] carries `(value, witness)` pairs beside the
//! values and gives every final verdict its witness.
//!
//! Ties follow one total order — by value, then by frame, then by the
//! comparison's *atom rank* (node word 11, docs/FORMAT.md) — with `∧`, `G`,
//! `H` taking the least and `∨`, `F`, `O` the greatest, and `¬` keeping its
//! operand's witness: in one total order `min` and `max` form a distributive
//! lattice, so the blocks' bracketing and the lowering's rewrites give the
//! same witness as the definitions (docs/LANGUAGE.md, "Explanations"; the
//! reference evaluator's `explain` is the oracle).

use crate::robustness::{BOTTOM, TOP, not};

mod keys;
pub(crate) use keys::{Frames, Key, KeyWidth, Narrow, WMax, WMin, WSince, WSummary, WUntil, Wide};

/// Bits of the atom rank in a [`Witness`] key; the frame takes the rest.
const RANK_BITS: u32 = 24;

/// The leaf a value comes from, as one ordered key: `(frame + 1) << 24 |
/// rank`, or [`Witness::LOW`] / [`Witness::HIGH`] for none.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Witness(pub u64);

impl Witness {
    /// No leaf, below every leaf: `false` and `max ∅`.
    pub const LOW: Witness = Witness(0);
    /// No leaf, above every leaf: `true` and `min ∅`.
    pub const HIGH: Witness = Witness(u64::MAX);
    /// The largest atom rank a table may give a comparison.
    pub const MAX_RANK: u32 = (1 << RANK_BITS) - 1;

    /// The comparison of atom rank `rank` at `frame` (frames below 2⁴⁰).
    #[inline(always)]
    pub const fn at(frame: u64, rank: u32) -> Witness {
        Witness(((frame + 1) << RANK_BITS) | (rank & Self::MAX_RANK) as u64)
    }
    /// The frame, if a comparison gave the value.
    pub fn frame(self) -> Option<u64> {
        self.is_leaf().then(|| (self.0 >> RANK_BITS) - 1)
    }
    /// The atom rank, if a comparison gave the value
    /// ([`crate::MonitorTable::atom_node`] finds its node).
    pub fn rank(self) -> Option<u32> {
        self.is_leaf().then_some((self.0 as u32) & Self::MAX_RANK)
    }
    fn is_leaf(self) -> bool {
        self != Witness::LOW && self != Witness::HIGH
    }
}

/// A robustness value and its witness.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Witnessed {
    /// The value: bit for bit the plain monitor's.
    pub rho: f32,
    /// Where it comes from.
    pub witness: Witness,
}

impl Witnessed {
    /// `true`, and `min ∅`.
    pub const TOP: Witnessed = Witnessed { rho: TOP, witness: Witness::HIGH };
    /// `false`, and `max ∅`.
    pub const BOTTOM: Witnessed = Witnessed { rho: BOTTOM, witness: Witness::LOW };
    /// Words per value in the early verdicts' state: the value's order key,
    /// then the witness key's low and high halves ([`Witnessed::load`]).
    pub const WORDS: usize = 3;

    /// The lesser in the witnesses' order (`∧`).
    #[inline(always)]
    pub fn min(self, other: Witnessed) -> Witnessed {
        Wide::of(self).and(Wide::of(other)).witnessed(Wide::FRAMES)
    }
    /// The greater (`∨`).
    #[inline(always)]
    pub fn max(self, other: Witnessed) -> Witnessed {
        Wide::of(self).or(Wide::of(other)).witnessed(Wide::FRAMES)
    }
    /// `¬`: the value negated, the witness kept.
    #[inline(always)]
    pub fn negated(self) -> Witnessed {
        Witnessed { rho: not(self.rho), witness: self.witness }
    }
    /// A constant's value: `true` (`+inf`) and `false` (`−inf`) are the
    /// identities of `min` and `max`, without a witness.
    #[inline(always)]
    pub fn constant(rho: f32) -> Witnessed {
        Witnessed { rho, witness: if rho > 0.0 { Witness::HIGH } else { Witness::LOW } }
    }
    /// The same value and witness, bit for bit.
    pub fn same(self, other: Witnessed) -> bool {
        self.rho.to_bits() == other.rho.to_bits() && self.witness == other.witness
    }
    /// From its [`Witnessed::WORDS`] state words: the value's order key
    /// (docs/FORMAT.md: the float's bits with the magnitude flipped if
    /// negative, then the sign flipped), the witness key's low half, its high half.
    #[inline(always)]
    pub fn load(words: &[u32]) -> Witnessed {
        Wide::load(words).witnessed(Wide::FRAMES)
    }
    /// Into its state words.
    #[inline(always)]
    pub fn store(self, words: &mut [u32]) {
        Wide::of(self).store(words)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_order_by_frame_then_rank_and_round_trip() {
        let w = Witness::at(1_000_000_007, 12);
        assert_eq!((w.frame(), w.rank()), (Some(1_000_000_007), Some(12)));
        assert!(Witness::at(3, 9) < Witness::at(4, 0) && Witness::at(4, 0) < Witness::at(4, 1));
        assert!(Witness::LOW < Witness::at(0, 0) && Witness::at(1 << 39, Witness::MAX_RANK) < Witness::HIGH);
        assert_eq!((Witness::LOW.frame(), Witness::HIGH.rank()), (None, None));
        let mut words = [0u32; 3];
        let v = Witnessed { rho: -0.25, witness: w };
        v.store(&mut words);
        assert_eq!(Witnessed::load(&words), v);
    }

    #[test]
    fn ties_go_to_the_earliest_frame_for_a_minimum_and_the_latest_for_a_maximum() {
        let a = Witnessed { rho: 1.0, witness: Witness::at(2, 0) };
        let b = Witnessed { rho: 1.0, witness: Witness::at(5, 0) };
        assert_eq!((a.min(b), b.min(a)), (a, a));
        assert_eq!((a.max(b), b.max(a)), (b, b));
        assert_eq!(a.negated().rho, -1.0);
    }
}
