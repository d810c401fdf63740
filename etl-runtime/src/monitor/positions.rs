//! *Positions*: a ring of increasing positions in the early state — kept
//! oldest first, pushed at the back, dropped from the front — and how many
//! are below any position, searched from the newest back ([`Kept::below`]):
//! so the first kept at or after it, and the last before it.
//!
//! A response with a later window keeps its holes there, the positions
//! with `c ≤ 0` ([`super::closed_response`]): a frame with `q > 0` decides
//! the times whose windows lie between them, found from the holes about
//! where the `q` windows begin, not by looking at every time.
//!
//! ```text
//! words: HEAD LEN | position (u64, low word first) | …  (cap entries)
//! ```
//!
//! (Its test `the_doc_example` pushes 3, 5 and 9 to a ring of four: the
//! first at or after 4 is 5, the last before 9 is 5.)

use super::entry_ring::{self, index, position};

/// Words of an entry: a position, low word first ([`entry_ring`]).
const ENTRY: usize = 2;

/// Words of a ring of `cap` positions.
pub(super) const fn words(cap: usize) -> usize {
    entry_ring::words(ENTRY, cap)
}

/// A ring of `cap` positions (at least 1) over the words `w`, to change.
pub(super) type Positions<'w> = entry_ring::Ring<'w, ENTRY>;

impl Positions<'_> {
    /// Pushes position `k`, after every kept one.
    pub(super) fn push(&mut self, k: u64) {
        let cap = self.entries.len();
        if self.len == cap {
            // Cannot happen (the owner's `cap` holds every position it
            // keeps): drop the oldest rather than overrun.
            self.pop_front();
        }
        if let Some(e) = self.entries.get_mut(index(self.head, self.len, cap)) {
            *e = [k as u32, (k >> 32) as u32];
        }
        self.len += 1;
    }
}

/// A ring of `cap` positions over the words `w`, to read.
pub(super) struct Kept<'w> {
    entries: &'w [[u32; ENTRY]],
    head: usize,
    len: usize,
}

impl<'w> Kept<'w> {
    /// The ring in `w` (`None` if `w` is short).
    pub(super) fn read(w: &'w [u32], cap: usize) -> Option<Kept<'w>> {
        let (entries, head, len) = entry_ring::read::<ENTRY>(w, cap)?;
        Some(Kept { entries, head, len })
    }

    /// The `i`-th kept position from the oldest, if there is one.
    pub(super) fn get(&self, i: usize) -> Option<u64> {
        if i >= self.len {
            return None;
        }
        self.entries.get(index(self.head, i, self.entries.len())).map(|e| position(e))
    }

    /// The newest kept position.
    pub(super) fn newest(&self) -> Option<u64> {
        self.get(self.len.checked_sub(1)?)
    }

    /// How many kept positions are below `j` (the index of the first at or
    /// after it): from the newest back by steps that double, then a
    /// bisection — O(log k) for the `k` at or after `j`, which are few
    /// where its user asks (about the newest frames).
    pub(super) fn below(&self, j: u64) -> usize {
        let at_or_after = |i: usize| self.get(i).is_some_and(|p| p >= j);
        // `lo ..= hi` holds the answer: `lo` is below `j` or 0, `hi` at or
        // after it or `len`.
        let (mut lo, mut hi, mut step) = (self.len, self.len, 1);
        while lo > 0 {
            let i = lo.saturating_sub(step);
            if !at_or_after(i) {
                lo = i + 1;
                break;
            }
            (hi, lo, step) = (i, i, step * 2);
        }
        let mut lo = lo.min(hi);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if at_or_after(mid) { hi = mid } else { lo = mid + 1 }
        }
        lo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;
    use alloc::vec::Vec;

    /// The first kept position at or after `j` in the ring of `cap` in `w`.
    fn first_at_or_after(w: &[u32], cap: usize, j: u64) -> Option<u64> {
        let kept = Kept::read(w, cap)?;
        kept.get(kept.below(j))
    }

    /// The last kept position before `j`.
    fn last_before(w: &[u32], cap: usize, j: u64) -> Option<u64> {
        let kept = Kept::read(w, cap)?;
        kept.get(kept.below(j).checked_sub(1)?)
    }

    /// Against the kept positions by hand, through the ring's wrap: rings
    /// of 1 to 6 over positions pushed with gaps, dropped behind a front
    /// that moves on, every first-at-or-after and last-before asked.
    #[test]
    fn positions_are_the_list() {
        let mut seed = 0x2545_f491u32;
        for cap in 1..=6usize {
            let mut w = vec![0u32; words(cap)];
            let mut kept: Vec<u64> = Vec::new();
            for k in 0..60u64 {
                seed ^= seed << 13;
                seed ^= seed >> 17;
                seed ^= seed << 5;
                let lowest = k.saturating_sub(cap as u64 - 1);
                let mut p = Positions::open(&mut w, cap).unwrap();
                p.drop_below(lowest);
                kept.retain(|&p| p >= lowest);
                if !seed.is_multiple_of(3) {
                    p.push(k);
                    kept.push(k);
                }
                p.done();
                for j in lowest.saturating_sub(1)..=k + 1 {
                    let first = kept.iter().copied().find(|&p| p >= j);
                    let last = kept.iter().copied().rev().find(|&p| p < j);
                    assert_eq!(first_at_or_after(&w, cap, j), first, "cap {cap}, at {k}: first at or after {j}");
                    assert_eq!(last_before(&w, cap, j), last, "cap {cap}, at {k}: last before {j}");
                }
            }
        }
    }

    /// The module doc's example, and the ends.
    #[test]
    fn the_doc_example() {
        let mut w = [0u32; words(4)];
        let mut p = Positions::open(&mut w, 4).unwrap();
        for k in [3, 5, 9] {
            p.push(k);
        }
        p.done();
        assert_eq!(first_at_or_after(&w, 4, 4), Some(5));
        assert_eq!(last_before(&w, 4, 9), Some(5));
        assert_eq!(last_before(&w, 4, 3), None);
        assert_eq!(first_at_or_after(&w, 4, 10), None);
    }
}
