//! The interval rings' slots: where a node's `[lo, hi]` and flags for a
//! time are ([`Rings`], [`Cursor`], [`Stepper`]), and how a slot is
//! written ([`write_slot`], the flags). The interval pass
//! ([`super::early`]) and every closed spec read and write them.

use crate::table::{NodeId, NodeRecord, SLOT_WORDS};

/// Words of a time's witness keys in an early-witness ring: `lo`'s key, then
/// `hi`'s (each low half first).
pub(super) const WITNESS_SLOT_WORDS: usize = 4;

/// The interval rings of a monitor's state (and their witness keys), read
/// apart from the rest of the state: a window sweep reads its operands'
/// rings while it writes its scratch.
pub(super) struct Rings<'a, 't> {
    pub(super) table: &'a crate::MonitorTable<'t>,
    /// The state up to the sweeps' scratch.
    pub(super) state: &'a [u32],
    pub(super) layout: crate::table::StateLayout,
}

impl Rings<'_, '_> {
    /// Node `n`'s ring (a base, not a delay line) around frame `f`.
    pub(super) fn cursor(&self, n: NodeId, f: u64) -> Cursor {
        self.record_cursor(self.table.node_record_of(n), f)
    }

    /// The ring of the node whose record `r` is (none: an empty one).
    #[inline]
    fn record_cursor(&self, r: Option<NodeRecord<'_>>, f: u64) -> Cursor {
        let (offset, cap) = r.map_or((0, 0), |r| (r.ring_offset(), r.ring_capacity() as u64));
        self.cursor_at(offset, cap, f)
    }

    /// The ring at `offset` in the early state, of `cap` slots, around frame `f`.
    #[inline]
    pub(super) fn cursor_at(&self, offset: usize, cap: u64, f: u64) -> Cursor {
        // Validated tables give every ring read here a capacity ≥ 1; `max`
        // keeps even a broken invariant from dividing by zero.
        let cap = cap.max(1);
        let slots = offset / SLOT_WORDS as usize;
        Cursor {
            ring: self.table.state_words() + offset,
            witness_ring: self.layout.early_witness + slots * WITNESS_SLOT_WORDS,
            cap,
            f,
            anchor: f % cap,
        }
    }

    /// Operand `x`'s ring (through delay lines) around frame `f`.
    pub(super) fn operand(&self, x: NodeId, f: u64) -> Cursor {
        self.record_cursor(self.table.base_record(x).map(|(_, r)| r), f)
    }
}

/// Where a node's ring slot for a time near frame `f` is, without a division
/// for each: the slot of `k` is `k mod cap`, and that of `f` is computed once.
#[derive(Clone, Copy, Debug)]
pub(super) struct Cursor {
    /// The ring's first word.
    ring: usize,
    /// The first word of its slots' witness keys (early-witness rings: they
    /// follow the witness state, four words for every three-word slot).
    witness_ring: usize,
    cap: u64,
    f: u64,
    /// `f mod cap`.
    anchor: u64,
}

impl Cursor {
    /// A cursor over nothing (a placeholder to write over: reads through it
    /// find slot 0 of an empty ring, and the state's bounds checks hold).
    pub(super) const NONE: Cursor = Cursor { ring: 0, witness_ring: 0, cap: 1, f: 0, anchor: 0 };

    /// `k mod cap`: the rings hold the times in `(f − cap, f]`, which is all the
    /// pass reads (the loader checked the capacities); others take the division.
    #[inline]
    pub(super) fn index(&self, k: u64) -> usize {
        let back = self.f.wrapping_sub(k);
        if back < self.cap {
            // `anchor − back`, wrapped once: no division.
            let i = self.anchor + self.cap - back;
            (if i >= self.cap { i - self.cap } else { i }) as usize
        } else {
            (k % self.cap) as usize
        }
    }

    /// Slots in the ring.
    pub(super) fn capacity(&self) -> usize {
        self.cap as usize
    }

    /// Index of the ring slot (three words) for time `k`.
    pub(super) fn slot(&self, k: u64) -> usize {
        self.slot_at(self.index(k))
    }

    /// Index of ring slot `i`'s first word.
    pub(super) fn slot_at(&self, i: usize) -> usize {
        self.ring + i * SLOT_WORDS as usize
    }

    /// The ring index after `i` (the next time's), and before it.
    pub(super) fn next(&self, i: usize) -> usize {
        if i + 1 >= self.cap as usize { 0 } else { i + 1 }
    }
    pub(super) fn previous(&self, i: usize) -> usize {
        if i == 0 { (self.cap as usize).saturating_sub(1) } else { i - 1 }
    }

    /// Index of the witness keys of ring slot `i`.
    pub(super) fn witness_slot_at(&self, i: usize) -> usize {
        self.witness_ring + i * WITNESS_SLOT_WORDS
    }
}

/// A [`Cursor`] that remembers the last time it found: a sweep reads
/// consecutive times, so the next slot is one step from the last instead of
/// [`Cursor::index`]'s comparisons.
#[derive(Clone, Copy)]
pub(super) struct Stepper {
    cursor: Cursor,
    last: Option<(u64, usize)>,
}

impl Stepper {
    pub(super) fn new(cursor: Cursor) -> Stepper {
        Stepper { cursor, last: None }
    }

    pub(super) fn cursor(&self) -> &Cursor {
        &self.cursor
    }

    /// The ring index of time `k`.
    #[inline(always)]
    pub(super) fn index(&mut self, k: u64) -> usize {
        let i = match self.last {
            Some((last, i)) if k == last.wrapping_add(1) => self.cursor.next(i),
            Some((last, i)) if k.wrapping_add(1) == last => self.cursor.previous(i),
            Some((last, i)) if k == last => i,
            _ => self.cursor.index(k),
        };
        self.last = Some((k, i));
        i
    }
}

/// The slot of a ring of `cap` slots that a node of `delay` writes its final
/// value into after frame `f` — that of `t = f − delay`, `t mod cap` — and
/// whether it is the newest frame's; `None` before its first.
#[inline(always)]
pub(super) fn final_slot(f: u64, cap: u32, delay: u32) -> Option<(usize, bool)> {
    let t = f.checked_sub(u64::from(delay))?;
    Some(((t % u64::from(cap.max(1))) as usize, t == f))
}

/// Writes the value at state word `i` into slot `slot` of the ring at word
/// `ring` as a final value (`fresh`: of the newest frame). A function of the
/// state alone: a loop over rings keeps the state's address in a register.
#[inline(always)]
pub(super) fn write_final(state: &mut [u32], ring: usize, i: usize, slot: usize, fresh: bool) {
    let v = f32::from_bits(state.get(i).copied().unwrap_or(0));
    let at = ring + slot * SLOT_WORDS as usize;
    if let Some(slot) = state.get_mut(at..at + 3).and_then(|s| <&mut [u32; 3]>::try_from(s).ok()) {
        write_slot(slot, v, v, fresh, true);
    }
}

/// Writes `[lo, hi]` into a ring slot, with its flags: an open time whose
/// sign became certain is flagged decided, and new at this frame, once.
#[inline(always)]
pub(super) fn write_slot([l, h, flags]: &mut [u32; 3], lo: f32, hi: f32, fresh: bool, is_final: bool) {
    // Masks, not branches: `fresh` and the signs are the data's (a
    // mispredicted branch costs more than the whole write).
    let kept = *flags & DECIDED & u32::from(!fresh).wrapping_neg();
    let newly = ((lo > 0.0) | (hi < 0.0)) & (kept == 0) & !is_final;
    (*l, *h, *flags) = (lo.to_bits(), hi.to_bits(), kept | (u32::from(newly).wrapping_neg() & (DECIDED | NEW)));
}

/// Word of a ring slot's flags.
pub(super) const FLAGS: usize = 2;
/// Slot flag: an early verdict was emitted for this time.
pub(super) const DECIDED: u32 = 1;
/// Slot flag: [`DECIDED`] at this frame (its early verdict is this frame's;
/// cleared when the next frame writes the slot).
pub(super) const NEW: u32 = 2;
/// The flags word's bits from here up, in a `¬`/`∧`/`∨`'s newest slot: `1 +`
/// how many of its newest open times it wrote at that frame (0: unknown), so
/// that the next frame looks for the times it flagged new there alone.
pub(super) const WRITTEN: u32 = 8;
