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
    /// Words per value in a monitor's state: the value's order key, then the
    /// witness key's low and high halves ([`Witnessed::load`]).
    pub const WORDS: usize = 3;

    /// The lesser in the witnesses' order (`∧`).
    #[inline(always)]
    pub fn min(self, other: Witnessed) -> Witnessed {
        Key::of(self).min(Key::of(other)).witnessed()
    }
    /// The greater (`∨`).
    #[inline(always)]
    pub fn max(self, other: Witnessed) -> Witnessed {
        Key::of(self).max(Key::of(other)).witnessed()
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
        Key::load(words).witnessed()
    }
    /// Into its state words.
    #[inline(always)]
    pub fn store(self, words: &mut [u32]) {
        Key::of(self).store(words)
    }
}

/// A witnessed value as one integer whose order is the witnesses' order:
/// the value's order key in bits 64..96, the witness key below. The passes
/// compute on these: a minimum is one 128-bit comparison and two conditional
/// moves, where `(f32, u64)` pairs took a float comparison, a tie test and,
/// x86 having no conditional move into a float register, a branch on data —
/// as likely taken as not, so mispredicted half the time.
///
/// The order key maps every float but NaN and `−0.0` (which robustness
/// values never are: [`crate::robustness`]) to a `u32` in the same order,
/// and back: it flips the magnitude bits of negative floats, then the sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Key(u128);

impl Key {
    pub const TOP: Key = Key::of(Witnessed::TOP);
    pub const BOTTOM: Key = Key::of(Witnessed::BOTTOM);

    /// The order key of a float's bits, and its inverse (the map is an involution).
    #[inline(always)]
    const fn order(bits: u32) -> u32 {
        (bits ^ (((bits as i32) >> 31) as u32 >> 1)) ^ 0x8000_0000
    }
    #[inline(always)]
    const fn unorder(key: u32) -> u32 {
        let bits = key ^ 0x8000_0000;
        bits ^ (((bits as i32) >> 31) as u32 >> 1)
    }

    #[inline(always)]
    pub const fn of(w: Witnessed) -> Key {
        Key(((Self::order(w.rho.to_bits()) as u128) << 64) | w.witness.0 as u128)
    }
    /// The comparison of atom rank `rank` at `frame`, of value `rho`.
    #[inline(always)]
    pub fn leaf(rho: f32, frame: u64, rank: u32) -> Key {
        Key::of(Witnessed { rho, witness: Witness::at(frame, rank) })
    }
    #[inline(always)]
    pub fn rho(self) -> f32 {
        f32::from_bits(Self::unorder((self.0 >> 64) as u32))
    }
    #[inline(always)]
    pub fn witness(self) -> Witness {
        Witness(self.0 as u64)
    }
    #[inline(always)]
    pub fn witnessed(self) -> Witnessed {
        Witnessed { rho: self.rho(), witness: self.witness() }
    }
    #[inline(always)]
    pub fn min(self, other: Key) -> Key {
        // A window's minimum changes hands unpredictably: conditional moves
        // (LLVM still makes a branch of it in a seal's loop, measured).
        core::hint::select_unpredictable(other < self, other, self)
    }
    #[inline(always)]
    pub fn max(self, other: Key) -> Key {
        core::hint::select_unpredictable(other > self, other, self)
    }
    /// `¬`, in the keys: `−x`'s order key is `x`'s with every bit flipped,
    /// but for `+0.0`, which `0 − x` keeps (its flip would be `−0.0`'s).
    #[inline(always)]
    pub fn negated(self) -> Key {
        let order = (self.0 >> 64) as u32;
        let negated = (!order).wrapping_add(u32::from(order == Self::order(0)));
        Key((u128::from(negated) << 64) | (self.0 & u128::from(u64::MAX)))
    }
    #[inline(always)]
    pub fn constant(rho: f32) -> Key {
        Key::of(Witnessed::constant(rho))
    }
    /// From its three state words. The witness key is one 8-byte load, as
    /// [`Key::store`] writes it: a load spanning two 4-byte stores made a
    /// moment before cannot take their data from the store buffer, and the
    /// next node reads its operand's key right after it was stored (a stall
    /// of a tenth of the pass, measured).
    #[inline(always)]
    pub fn load(words: &[u32]) -> Key {
        match (words.first(), words.get(1..3)) {
            (Some(&order), Some(key)) => {
                let mut bytes = [0u8; 8];
                bytes.copy_from_slice(bytemuck::cast_slice(key));
                Key((u128::from(order) << 64) | u128::from(from_words(u64::from_ne_bytes(bytes))))
            }
            _ => Key::BOTTOM,
        }
    }
    /// Into its three state words (see [`Key::load`]).
    #[inline(always)]
    pub fn store(self, words: &mut [u32]) {
        if let Some(order) = words.first_mut() {
            *order = (self.0 >> 64) as u32;
        }
        if let Some(key) = words.get_mut(1..3) {
            let bytes: &mut [u8] = bytemuck::cast_slice_mut(key);
            bytes.copy_from_slice(&from_words(self.0 as u64).to_ne_bytes());
        }
    }
}

/// A witness key in its two words, low half first, as one native `u64`, and
/// back (the swap is an involution; none on little-endian targets).
#[inline(always)]
const fn from_words(x: u64) -> u64 {
    if cfg!(target_endian = "little") { x } else { x.rotate_left(32) }
}

/// `max` over witnessed values (F, O).
pub(crate) struct WMax;
/// `min` over witnessed values (G, H).
pub(crate) struct WMin;

macro_rules! lattice_monoid {
    ($name:ident, $identity:expr, $combine:ident) => {
        impl Monoid for $name {
            type E = Key;
            const WORDS: usize = Witnessed::WORDS;
            const IDENTITY: Key = $identity;
            #[inline]
            fn combine(older: Key, newer: Key) -> Key {
                older.$combine(newer)
            }
            #[inline]
            fn load(words: &[u32]) -> Key {
                Key::load(words)
            }
            #[inline]
            fn store(words: &mut [u32], e: Key) {
                e.store(words)
            }
        }
    };
}
lattice_monoid!(WMax, Key::BOTTOM, max);
lattice_monoid!(WMin, Key::TOP, min);

/// The until/since summary `(u, m)` over witnessed values
/// ([`crate::window`]'s `Summary`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WSummary {
    pub u: Key,
    pub m: Key,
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
            const IDENTITY: WSummary = WSummary { u: Key::BOTTOM, m: Key::TOP };
            #[inline]
            fn combine($o: WSummary, $n: WSummary) -> WSummary {
                WSummary { u: $u, m: $o.m.min($n.m) }
            }
            #[inline]
            fn load(words: &[u32]) -> WSummary {
                let (u, m) = words.split_at(Witnessed::WORDS.min(words.len()));
                WSummary { u: Key::load(u), m: Key::load(m) }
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
    fn keys_order_as_the_floats_and_negate_as_robustness_does() {
        let floats = [f32::NEG_INFINITY, f32::MIN, -1.0, -1e-40, 0.0, 1e-45, 0.5, 1.0, f32::MAX, f32::INFINITY];
        for (i, &x) in floats.iter().enumerate() {
            let k = Key::of(Witnessed { rho: x, witness: Witness::at(7, 3) });
            assert_eq!(k.rho().to_bits(), x.to_bits());
            assert_eq!(k.negated().witnessed(), Witnessed { rho: not(x), witness: Witness::at(7, 3) });
            for &y in &floats[i + 1..] {
                assert!(k < Key::of(Witnessed { rho: y, witness: Witness::LOW }), "{x} < {y}");
            }
        }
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
