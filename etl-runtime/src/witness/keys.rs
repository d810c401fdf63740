//! The witness pass's values: a robustness value and its witness as one
//! unsigned integer whose order is the witnesses' order, so that a witnessed
//! `min`/`max` is one integer comparison and conditional moves (`(f32, u64)`
//! pairs took a float comparison, a tie test and, x86 having no conditional
//! move into a float register, a branch on data — as likely taken as not).
//!
//! Two widths, chosen per table at load time ([`KeyWidth::of`]):
//! - [`Narrow`], 64 bits in two state words: the value's order key above a
//!   32-bit witness that counts frames from an *epoch* the monitor moves
//!   forward now and then ([`Narrow::rebase`]). For a table whose every
//!   witness is younger than a known horizon: no unbounded past operator,
//!   and the horizon and the atom ranks small enough to leave room.
//! - [`Wide`], 96 bits in three words: the value's order key above the
//!   64-bit [`Witness`] itself. For every other table.
//!
//! The order key maps every float but NaN and `−0.0` (which robustness
//! values never are: [`crate::robustness`]) to a `u32` in the same order,
//! and back: it flips the magnitude bits of negative floats, then the sign.

use super::{Witness, Witnessed};
use crate::table::{MonitorTable, NodeId, Op};
use crate::window::Monoid;
use core::marker::PhantomData;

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
/// `¬` on order keys: `−x`'s order key is `x`'s with every bit flipped, but
/// for `+0.0`, which `0 − x` keeps (its flip would be `−0.0`'s).
#[inline(always)]
const fn negated_order(key: u32) -> u32 {
    (!key).wrapping_add((key == order(0)) as u32)
}

/// Which frames a monitor's witness keys count from: the epoch (0 for
/// [`Wide`] keys, which hold the frame itself) and the bits of the atom rank.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Frames {
    pub epoch: u64,
    pub rank_bits: u32,
}

/// A witnessed value in the witness pass ([`Narrow`] or [`Wide`]).
pub(crate) trait Key: Copy + Ord + core::fmt::Debug {
    /// State words per key.
    const WORDS: usize;
    /// `true`, and `min ∅`: the identity of `min`, without a witness.
    const TOP: Self;
    /// `false`, and `max ∅`.
    const BOTTOM: Self;
    /// What the leaves of frame `tick` carry in their witness, before the rank.
    fn stamp(tick: u64, frames: Frames) -> u64;
    /// The comparison of atom rank `rank` at the frame of `stamp`, of value `rho`.
    fn leaf(rho: f32, stamp: u64, rank: u32) -> Self;
    /// A constant's value: `true` (`+inf`) and `false` (`−inf`) are the
    /// identities of `min` and `max`, without a witness.
    fn constant(rho: f32) -> Self;
    /// A value with no witness (a delay line's fill before its first value).
    fn zero() -> Self;
    fn rho(self) -> f32;
    /// The value and its witness, the frame counted from 0.
    fn witnessed(self, frames: Frames) -> Witnessed;
    /// The lesser in the witnesses' order (`∧`; not `Ord::min`, which
    /// promises no conditional move).
    #[inline(always)]
    fn and(self, other: Self) -> Self {
        // A window's minimum changes hands unpredictably: conditional moves
        // (LLVM may still make a branch of it in a seal's loop).
        core::hint::select_unpredictable(other < self, other, self)
    }
    /// The greater (`∨`).
    #[inline(always)]
    fn or(self, other: Self) -> Self {
        core::hint::select_unpredictable(other > self, other, self)
    }
    /// `¬`: the value negated, the witness kept.
    fn negated(self) -> Self;
    /// From its [`Key::WORDS`] state words (a short slice: [`Key::BOTTOM`]).
    fn load(words: &[u32]) -> Self;
    /// Into its state words (a short slice: nothing).
    fn store(self, words: &mut [u32]);
}

/// A witness key's two words, low half first, as one native `u64`, and back
/// (the swap is an involution; none on little-endian targets). Keys are read
/// and written as one 8-byte access: a load spanning two 4-byte stores made
/// a moment before cannot take their data from the store buffer, and the
/// next node reads its operand's key right after it was stored (a stall of a
/// tenth of the pass, measured).
#[inline(always)]
fn load_u64(words: &[u32]) -> Option<u64> {
    let words = words.get(..2)?;
    let mut bytes = [0u8; 8];
    bytes.copy_from_slice(bytemuck::cast_slice(words));
    let x = u64::from_ne_bytes(bytes);
    Some(if cfg!(target_endian = "little") { x } else { x.rotate_left(32) })
}
#[inline(always)]
fn store_u64(words: &mut [u32], x: u64) {
    if let Some(words) = words.get_mut(..2) {
        let x = if cfg!(target_endian = "little") { x } else { x.rotate_left(32) };
        bytemuck::cast_slice_mut::<u32, u8>(words).copy_from_slice(&x.to_ne_bytes());
    }
}

/// A key of 64 bits: the value's order key in bits 32..64, below it the
/// witness as `(frame − epoch + 1) << rank_bits | rank`, `0` for none below
/// every leaf and `u32::MAX` for none above. Two state words: the witness
/// word, then the order key (so that one little-endian load reads the key).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Narrow(u64);

impl Narrow {
    const LOW: u32 = 0;
    const HIGH: u32 = u32::MAX;

    /// Moves the epoch `delta` frames forward in the key whose witness word
    /// is `word`. A key older than the new epoch gets its first frame: no
    /// live key is (the horizon, [`KeyWidth::of`]), so only dead slots do.
    #[inline]
    pub fn rebase(word: &mut u32, delta: u64, rank_bits: u32) {
        let w = *word;
        if w == Self::LOW || w == Self::HIGH {
            return;
        }
        let rank = w & rank_mask(rank_bits);
        let frame = u64::from(w >> rank_bits).saturating_sub(delta).max(1);
        *word = ((frame as u32) << rank_bits) | rank;
    }
}

fn rank_mask(rank_bits: u32) -> u32 {
    ((1u64 << rank_bits) - 1) as u32
}

impl Key for Narrow {
    const WORDS: usize = 2;
    const TOP: Narrow = Narrow(((order(crate::robustness::TOP.to_bits()) as u64) << 32) | Self::HIGH as u64);
    const BOTTOM: Narrow = Narrow((order(crate::robustness::BOTTOM.to_bits()) as u64) << 32);
    #[inline(always)]
    fn stamp(tick: u64, frames: Frames) -> u64 {
        // Below 2³² by the rebase schedule (`Monitor::witness_stamp`).
        (tick - frames.epoch + 1) << frames.rank_bits
    }
    #[inline(always)]
    fn leaf(rho: f32, stamp: u64, rank: u32) -> Narrow {
        Narrow(((order(rho.to_bits()) as u64) << 32) | (stamp | rank as u64))
    }
    #[inline(always)]
    fn constant(rho: f32) -> Narrow {
        if rho > 0.0 {
            Narrow(((order(rho.to_bits()) as u64) << 32) | Self::HIGH as u64)
        } else {
            Narrow((order(rho.to_bits()) as u64) << 32)
        }
    }
    fn zero() -> Narrow {
        Narrow((order(0) as u64) << 32)
    }
    #[inline(always)]
    fn rho(self) -> f32 {
        f32::from_bits(unorder((self.0 >> 32) as u32))
    }
    #[inline]
    fn witnessed(self, frames: Frames) -> Witnessed {
        let w = self.0 as u32;
        let witness = match w {
            Self::LOW => Witness::LOW,
            Self::HIGH => Witness::HIGH,
            _ => {
                // Total, for any word: a real key's frame field is at least 1.
                let frame = u64::from(w >> frames.rank_bits).saturating_sub(1).saturating_add(frames.epoch);
                Witness::at(frame, w & rank_mask(frames.rank_bits))
            }
        };
        Witnessed { rho: self.rho(), witness }
    }
    #[inline(always)]
    fn negated(self) -> Narrow {
        Narrow(((negated_order((self.0 >> 32) as u32) as u64) << 32) | (self.0 & u64::from(u32::MAX)))
    }
    #[inline(always)]
    fn load(words: &[u32]) -> Narrow {
        load_u64(words).map_or(Narrow::BOTTOM, Narrow)
    }
    #[inline(always)]
    fn store(self, words: &mut [u32]) {
        store_u64(words, self.0)
    }
}

/// A key of 96 bits: the value's order key in bits 64..96, the
/// [`Witness`] below. Three state words: the order key, then the witness's
/// low and high halves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Wide(u128);

impl Wide {
    /// Wide keys hold the frame itself.
    pub const FRAMES: Frames = Frames { epoch: 0, rank_bits: super::RANK_BITS };
    #[inline(always)]
    pub const fn of(w: Witnessed) -> Wide {
        Wide(((order(w.rho.to_bits()) as u128) << 64) | w.witness.0 as u128)
    }
    #[inline(always)]
    fn witness(self) -> Witness {
        Witness(self.0 as u64)
    }
}

impl Key for Wide {
    const WORDS: usize = 3;
    const TOP: Wide = Wide::of(Witnessed::TOP);
    const BOTTOM: Wide = Wide::of(Witnessed::BOTTOM);
    #[inline(always)]
    fn stamp(tick: u64, _: Frames) -> u64 {
        Witness::at(tick, 0).0
    }
    #[inline(always)]
    fn leaf(rho: f32, stamp: u64, rank: u32) -> Wide {
        Wide::of(Witnessed { rho, witness: Witness(stamp | u64::from(rank & Witness::MAX_RANK)) })
    }
    #[inline(always)]
    fn constant(rho: f32) -> Wide {
        Wide::of(Witnessed::constant(rho))
    }
    fn zero() -> Wide {
        Wide::of(Witnessed { rho: 0.0, witness: Witness::LOW })
    }
    #[inline(always)]
    fn rho(self) -> f32 {
        f32::from_bits(unorder((self.0 >> 64) as u32))
    }
    #[inline]
    fn witnessed(self, _: Frames) -> Witnessed {
        Witnessed { rho: self.rho(), witness: self.witness() }
    }
    #[inline(always)]
    fn negated(self) -> Wide {
        let negated = negated_order((self.0 >> 64) as u32);
        Wide((u128::from(negated) << 64) | (self.0 & u128::from(u64::MAX)))
    }
    #[inline(always)]
    fn load(words: &[u32]) -> Wide {
        match (words.first(), words.get(1..3).and_then(load_u64)) {
            (Some(&order), Some(witness)) => Wide((u128::from(order) << 64) | u128::from(witness)),
            _ => Wide::BOTTOM,
        }
    }
    #[inline(always)]
    fn store(self, words: &mut [u32]) {
        if let Some(order) = words.first_mut() {
            *order = (self.0 >> 64) as u32;
        }
        if let Some(witness) = words.get_mut(1..3) {
            store_u64(witness, self.0 as u64);
        }
    }
}

/// Which keys a table's witness state holds, fixed at load time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum KeyWidth {
    /// [`Wide`] keys.
    #[default]
    Wide,
    /// [`Narrow`] keys: no key in the witness state is from a frame more
    /// than `horizon` frames before the newest, and a witness word counts
    /// up to `cap` frames from its epoch.
    Narrow { rank_bits: u32, horizon: u64, cap: u64 },
}

impl KeyWidth {
    /// State words per key.
    pub const fn words(self) -> usize {
        match self {
            KeyWidth::Wide => Wide::WORDS,
            KeyWidth::Narrow { .. } => Narrow::WORDS,
        }
    }

    /// The keys `table` can use. Narrow keys need a bound on how old a
    /// witness in the state can be — the *horizon* — and room for three
    /// horizons of frames in the witness word beside the atom ranks, so
    /// that an epoch moved forward by at least three horizons at a time
    /// keeps every live key (the rebase's cost, linear in the state, then
    /// comes once per three horizons or more: constant amortized time).
    ///
    /// The horizon: a node's keys — its value and its region — come from
    /// frames at most `A` before the newest, where `A` is its operands' `A`
    /// plus what it holds back: a window's blocks hold values pushed up to
    /// `2·width` ticks ago, a delay line `ticks`; the flush and the first
    /// ticks push less often, by at most the largest delay. The sum of all
    /// of it over every node, doubled, bounds every node's `A`. An unbounded
    /// past operator keeps its witness for ever: wide keys.
    pub fn of(table: &MonitorTable<'_>) -> KeyWidth {
        let mut held = 0u64;
        let mut max_rank = 0u32;
        for i in 0..table.node_count() {
            let id = NodeId(i as u32);
            let op = table.node(id);
            let holds = match op {
                Op::OnceUnbounded { .. } | Op::HistoricallyUnbounded { .. } | Op::SinceUnbounded { .. } => {
                    return KeyWidth::Wide;
                }
                Op::Eventually { window, .. }
                | Op::Always { window, .. }
                | Op::Once { window, .. }
                | Op::Historically { window, .. }
                | Op::Until { window, .. }
                | Op::Since { window, .. } => 2 * u64::from(window.width()) + 2,
                Op::Delay { ticks, .. } => u64::from(ticks),
                Op::Cmp { .. } => {
                    max_rank = max_rank.max(table.atom_rank(id).unwrap_or(0));
                    0
                }
                Op::Input { .. }
                | Op::Dist { .. }
                | Op::Const { .. }
                | Op::Not { .. }
                | Op::And { .. }
                | Op::Or { .. } => 0,
            };
            held = held.saturating_add(holds);
        }
        let rank_bits = u32::BITS - max_rank.leading_zeros();
        let horizon = held.saturating_add(u64::from(table.max_delay())).saturating_mul(2).saturating_add(2);
        // The largest frame field that leaves `u32::MAX` (no witness) unused.
        let cap = (1u64 << (u32::BITS - rank_bits)) - 2;
        if horizon.saturating_mul(4).saturating_add(4) <= cap {
            KeyWidth::Narrow { rank_bits, horizon, cap }
        } else {
            KeyWidth::Wide
        }
    }
}

/// `max` over witnessed values (F, O).
pub(crate) struct WMax<K>(PhantomData<K>);
/// `min` over witnessed values (G, H).
pub(crate) struct WMin<K>(PhantomData<K>);

macro_rules! lattice_monoid {
    ($name:ident, $identity:ident, $combine:ident) => {
        impl<K: Key> Monoid for $name<K> {
            type E = K;
            const WORDS: usize = K::WORDS;
            const IDENTITY: K = K::$identity;
            #[inline]
            fn combine(older: K, newer: K) -> K {
                older.$combine(newer)
            }
            #[inline]
            fn load(words: &[u32]) -> K {
                K::load(words)
            }
            #[inline]
            fn store(words: &mut [u32], e: K) {
                e.store(words)
            }
        }
    };
}
lattice_monoid!(WMax, BOTTOM, or);
lattice_monoid!(WMin, TOP, and);

/// The until/since summary `(u, m)` over witnessed values
/// ([`crate::window`]'s `Summary`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WSummary<K> {
    pub u: K,
    pub m: K,
}

/// Until over witnessed values: `(max(u₁, min(m₁,u₂)), min(m₁,m₂))`.
pub(crate) struct WUntil<K>(PhantomData<K>);
/// Since over witnessed values: `(max(min(u₁,m₂), u₂), min(m₁,m₂))`.
pub(crate) struct WSince<K>(PhantomData<K>);

macro_rules! summary_monoid {
    ($name:ident, |$o:ident, $n:ident| $u:expr) => {
        impl<K: Key> Monoid for $name<K> {
            type E = WSummary<K>;
            const WORDS: usize = 2 * K::WORDS;
            const IDENTITY: WSummary<K> = WSummary { u: K::BOTTOM, m: K::TOP };
            #[inline]
            fn combine($o: WSummary<K>, $n: WSummary<K>) -> WSummary<K> {
                WSummary { u: $u, m: $o.m.and($n.m) }
            }
            #[inline]
            fn load(words: &[u32]) -> WSummary<K> {
                let (u, m) = words.split_at(K::WORDS.min(words.len()));
                WSummary { u: K::load(u), m: K::load(m) }
            }
            #[inline]
            fn store(words: &mut [u32], e: WSummary<K>) {
                let (u, m) = words.split_at_mut(K::WORDS.min(words.len()));
                e.u.store(u);
                e.m.store(m);
            }
        }
    };
}
summary_monoid!(WUntil, |o, n| o.u.or(o.m.and(n.u)));
summary_monoid!(WSince, |o, n| o.u.and(n.m).or(n.u));

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robustness::not;

    const FLOATS: [f32; 10] =
        [f32::NEG_INFINITY, f32::MIN, -1.0, -1e-40, 0.0, 1e-45, 0.5, 1.0, f32::MAX, f32::INFINITY];

    /// Both widths: keys order as the floats, then the witnesses; negate as
    /// robustness does; decode to the witness they were made from.
    fn keys_agree<K: Key>(frames: Frames) {
        let stamp = K::stamp(frames.epoch + 7, frames);
        let (early, late) = (K::stamp(frames.epoch + 3, frames), K::stamp(frames.epoch + 4, frames));
        for (i, &x) in FLOATS.iter().enumerate() {
            let k = K::leaf(x, stamp, 3);
            assert_eq!(k.rho().to_bits(), x.to_bits());
            assert_eq!(k.witnessed(frames), Witnessed { rho: x, witness: Witness::at(frames.epoch + 7, 3) });
            assert_eq!(
                k.negated().witnessed(frames),
                Witnessed { rho: not(x), witness: Witness::at(frames.epoch + 7, 3) }
            );
            let mut words = [0u32; 3];
            k.store(&mut words);
            assert_eq!(K::load(&words), k);
            for &y in &FLOATS[i + 1..] {
                assert!(k < K::leaf(y, early, 0), "{x} < {y}");
            }
            assert!(K::leaf(x, early, 1) < K::leaf(x, late, 0) && K::leaf(x, late, 0) < K::leaf(x, late, 1));
            assert!(K::BOTTOM <= k && k <= K::TOP);
        }
        assert_eq!(K::TOP.witnessed(frames), Witnessed::TOP);
        assert_eq!(K::BOTTOM.witnessed(frames), Witnessed::BOTTOM);
        assert_eq!(K::load(&[1]), K::BOTTOM, "a short slice");
    }

    #[test]
    fn both_widths_order_negate_and_decode_alike() {
        keys_agree::<Wide>(Frames { epoch: 0, rank_bits: 24 });
        keys_agree::<Narrow>(Frames { epoch: 0, rank_bits: 2 });
        keys_agree::<Narrow>(Frames { epoch: 1_000_000_007, rank_bits: 5 });
        keys_agree::<Narrow>(Frames { epoch: 12, rank_bits: 2 });
    }

    #[test]
    fn a_rebase_keeps_the_frames_and_ranks_of_live_keys() {
        let old = Frames { epoch: 100, rank_bits: 3 };
        let new = Frames { epoch: 160, rank_bits: 3 };
        for frame in [160, 161, 5000] {
            let k = Narrow::leaf(-0.5, Narrow::stamp(frame, old), 6);
            let mut words = [0u32; 2];
            k.store(&mut words);
            Narrow::rebase(&mut words[0], new.epoch - old.epoch, 3);
            assert_eq!(Narrow::load(&words).witnessed(new), k.witnessed(old));
        }
        for none in [Narrow::TOP, Narrow::BOTTOM] {
            let mut words = [0u32; 2];
            none.store(&mut words);
            Narrow::rebase(&mut words[0], 60, 3);
            assert_eq!(Narrow::load(&words), none);
        }
    }
}
