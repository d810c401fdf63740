//! *Extrema*: the positions of a signal whose value beats every value after
//! them (`max`: is above, `min`: is below), oldest first, kept in a ring of
//! the early state — the monotone queue of a sliding `max` or `min` over
//! final values. The fold of the signal over `[j, newest]` is then the value
//! of the first kept position `≥ j`, found by bisection; a frame drops the
//! positions below the oldest still asked for and pushes the newest over the
//! kept ones it beats or equals: constant amortized time.
//!
//! Used by a window over an open operand for the operand's final values
//! ([`super::closed_nested`]), by its implicit inner window for that
//! window's operand, and by the past windows over open operands
//! ([`super::past_open`]). The values are read from the signal's interval
//! ring; with witnesses in their order ([`crate::witness::Witnessed`]).

use super::Monitor;
use super::early::{Bound, Cursor};

/// A ring's words: the first kept entry's index, how many are kept, then
/// `width` entries, each a position (`u64`, low word first) and what the
/// owner keeps beside it.
pub(super) const HEAD: usize = 0;
pub(super) const LEN: usize = 1;
pub(super) const RING: usize = 2;
/// Words of an entry that is a position alone.
pub(super) const POSITION: usize = 2;

/// Words of extrema of `width` entries of `entry` words.
pub(super) const fn words(width: usize, entry: usize) -> usize {
    RING + entry * width
}

/// Where a signal's extrema are, and how to read the values they order.
#[derive(Clone, Copy)]
pub(super) struct Extrema {
    /// The first word (of [`words`]).
    pub(super) region: usize,
    /// Entries (at least 1): the positions asked for at a frame fit.
    pub(super) width: usize,
    /// Words of an entry.
    pub(super) entry: usize,
    /// The signal's ring (values at the kept positions are final).
    pub(super) values: Cursor,
    /// `max` (else `min`).
    pub(super) max: bool,
}

impl Extrema {
    /// The state word of the `i`-th kept entry from entry `head`.
    pub(super) fn entry_at(&self, head: usize, i: usize) -> usize {
        self.region + RING + self.entry * wrap(head + i, self.width)
    }
}

/// `i mod width` for `i < 2 × width`.
pub(super) fn wrap(i: usize, width: usize) -> usize {
    if i >= width { i - width } else { i }
}

impl Monitor<'_, '_> {
    /// State word `at` as a count (0 past the state).
    pub(super) fn word(&self, at: usize) -> usize {
        self.state.get(at).copied().unwrap_or(0) as usize
    }

    /// The first kept entry and the count of `e`.
    pub(super) fn extrema_span(&self, e: &Extrema) -> (usize, usize) {
        (self.word(e.region + HEAD), self.word(e.region + LEN))
    }

    /// Writes [`Monitor::extrema_span`].
    pub(super) fn set_extrema_span(&mut self, e: &Extrema, (head, len): (usize, usize)) {
        for (at, v) in [(HEAD, head), (LEN, len)] {
            if let Some(w) = self.state.get_mut(e.region + at) {
                *w = v as u32;
            }
        }
    }

    /// The position of the `i`-th kept entry of `e` from entry `head`.
    pub(super) fn kept_position(&self, e: &Extrema, head: usize, i: usize) -> u64 {
        self.closed_word(e.entry_at(head, i))
    }

    /// `e` moved on a frame: the positions below `lowest` dropped, then
    /// `newest` (if a value became final) pushed over the kept ones whose
    /// value it beats or equals. With witnesses the order is theirs (`B`).
    pub(super) fn extrema_tick<B: Bound + PartialEq>(&mut self, e: &Extrema, lowest: u64, newest: Option<u64>) {
        let (mut head, mut len) = self.extrema_span(e);
        while len > 0 && self.kept_position(e, head, 0) < lowest {
            head = wrap(head + 1, e.width);
            len -= 1;
        }
        if let Some(k) = newest {
            let value = |m: &Self, k: u64| B::read(&m.rings(), &e.values, k).0;
            let v = value(self, k);
            let beaten = |u: B| if e.max { u.max(v) == v } else { u.min(v) == v };
            while len > 0 && beaten(value(self, self.kept_position(e, head, len - 1))) {
                len -= 1;
            }
            if len == e.width {
                // Cannot happen (the owner's width holds every position asked
                // for): drop the oldest rather than overrun.
                head = wrap(head + 1, e.width);
                len -= 1;
            }
            self.set_closed_word(e.entry_at(head, len), k);
            len += 1;
        }
        self.set_extrema_span(e, (head, len));
    }

    /// The index (from the first kept) of the first kept position `≥ j`.
    pub(super) fn first_kept_at(&self, e: &Extrema, j: u64) -> Option<usize> {
        let (head, len) = self.extrema_span(e);
        // Positions increase from the first: a bisection.
        let (mut lo, mut hi) = (0, len);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.kept_position(e, head, mid) < j { lo = mid + 1 } else { hi = mid }
        }
        (lo < len).then_some(lo)
    }

    /// The first kept position `≥ j`.
    pub(super) fn first_kept(&self, e: &Extrema, j: u64) -> Option<u64> {
        let i = self.first_kept_at(e, j)?;
        Some(self.kept_position(e, self.extrema_span(e).0, i))
    }

    /// The fold of the signal's values over `[j, newest pushed]`: the value
    /// at the first kept position `≥ j` (none if there is none).
    pub(super) fn extremum<B: Bound>(&self, e: &Extrema, j: u64) -> Option<B> {
        self.first_kept(e, j).map(|k| B::read(&self.rings(), &e.values, k).0)
    }
}
