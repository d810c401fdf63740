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
use crate::window::Monoid;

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
    /// Words per value in a monitor's state: the value, then the key's low and high halves.
    pub const WORDS: usize = 3;

    #[inline(always)]
    fn below(self, other: Witnessed) -> bool {
        self.rho < other.rho || (self.rho == other.rho && self.witness < other.witness)
    }
    /// The lesser in the witnesses' order (`∧`).
    #[inline(always)]
    pub fn min(self, other: Witnessed) -> Witnessed {
        if other.below(self) { other } else { self }
    }
    /// The greater (`∨`).
    #[inline(always)]
    pub fn max(self, other: Witnessed) -> Witnessed {
        if self.below(other) { other } else { self }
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
    /// From its [`Witnessed::WORDS`] state words.
    #[inline(always)]
    pub fn load(words: &[u32]) -> Witnessed {
        match words {
            [rho, lo, hi, ..] => {
                Witnessed { rho: f32::from_bits(*rho), witness: Witness(u64::from(*lo) | (u64::from(*hi) << 32)) }
            }
            _ => Witnessed::BOTTOM,
        }
    }
    /// Into its state words.
    #[inline(always)]
    pub fn store(self, words: &mut [u32]) {
        if let [rho, lo, hi, ..] = words {
            *rho = self.rho.to_bits();
            *lo = self.witness.0 as u32;
            *hi = (self.witness.0 >> 32) as u32;
        }
    }
}

/// `max` over witnessed values (F, O).
pub(crate) struct WMax;
/// `min` over witnessed values (G, H).
pub(crate) struct WMin;

macro_rules! lattice_monoid {
    ($name:ident, $identity:expr, $combine:ident) => {
        impl Monoid for $name {
            type E = Witnessed;
            const WORDS: usize = Witnessed::WORDS;
            const IDENTITY: Witnessed = $identity;
            #[inline]
            fn combine(older: Witnessed, newer: Witnessed) -> Witnessed {
                older.$combine(newer)
            }
            #[inline]
            fn load(words: &[u32]) -> Witnessed {
                Witnessed::load(words)
            }
            #[inline]
            fn store(words: &mut [u32], e: Witnessed) {
                e.store(words)
            }
        }
    };
}
lattice_monoid!(WMax, Witnessed::BOTTOM, max);
lattice_monoid!(WMin, Witnessed::TOP, min);

/// The until/since summary `(u, m)` over witnessed values
/// ([`crate::window`]'s `Summary`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WSummary {
    pub u: Witnessed,
    pub m: Witnessed,
}

/// Until over witnessed values: `(max(u₁, min(m₁,u₂)), min(m₁,m₂))`.
pub(crate) struct WUntil;
/// Since over witnessed values: `(max(min(u₁,m₂), u₂), min(m₁,m₂))`.
pub(crate) struct WSince;

macro_rules! summary_monoid {
    ($name:ident, |$o:ident, $n:ident| $u:expr) => {
        impl Monoid for $name {
            type E = WSummary;
            const WORDS: usize = 2 * Witnessed::WORDS;
            const IDENTITY: WSummary = WSummary { u: Witnessed::BOTTOM, m: Witnessed::TOP };
            #[inline]
            fn combine($o: WSummary, $n: WSummary) -> WSummary {
                WSummary { u: $u, m: $o.m.min($n.m) }
            }
            #[inline]
            fn load(words: &[u32]) -> WSummary {
                let (u, m) = words.split_at(Witnessed::WORDS.min(words.len()));
                WSummary { u: Witnessed::load(u), m: Witnessed::load(m) }
            }
            #[inline]
            fn store(words: &mut [u32], e: WSummary) {
                let (u, m) = words.split_at_mut(Witnessed::WORDS.min(words.len()));
                e.u.store(u);
                e.m.store(m);
            }
        }
    };
}
summary_monoid!(WUntil, |o, n| o.u.max(o.m.min(n.u)));
summary_monoid!(WSince, |o, n| o.u.min(n.m).max(n.u));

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
