//! *Minima*: the monotone queue of a sliding `min`, with each kept
//! position's value beside it — the positions whose value is below every
//! value after them, oldest first, in a ring of the early state. The `min`
//! over `[j, newest]` is the value of the first kept position `≥ j` (a
//! bisection). A frame drops positions from the front, may raise every
//! value to a floor, and pushes the newest over the kept values it is at
//! or below: constant amortized time.
//!
//! [`super::extrema`] is the same queue over a signal's final values, read
//! from its interval ring; here the values are kept, because a response's
//! open positions have no ring value ([`super::closed_response`]: `lo_x`
//! rises with each `q(f)`), and reading them beside the positions spares
//! the ring lookups.
//!
//! ```text
//! words: HEAD LEN | position (u64, low word first) value (f32) | …  (cap entries)
//! ```

use super::entry_ring::{self, index, position};

/// Words of an entry: a position and its value ([`entry_ring`]).
const ENTRY: usize = 3;

/// Words of minima of `cap` entries.
pub(super) const fn words(cap: usize) -> usize {
    entry_ring::words(ENTRY, cap)
}

/// A queue of `cap` entries (at least 1) over the words `w`
/// ([`words`]`(cap)` of them): a ring of a position and its value each.
pub(super) type Minima<'w> = entry_ring::Ring<'w, ENTRY>;

fn value(e: &[u32; ENTRY]) -> f32 {
    f32::from_bits(e[2])
}

/// What a missing entry reads as (none is: `index` stays below `cap`).
const NONE: [u32; ENTRY] = [u32::MAX, u32::MAX, crate::robustness::TOP.to_bits()];

impl Minima<'_> {
    /// The entry at ring index `i` (below `cap`).
    fn entry(&self, i: usize) -> &[u32; ENTRY] {
        self.entries.get(i).unwrap_or(&NONE)
    }

    /// Raises every value to at least `floor`: those at or below it become
    /// it, and of them only the newest stays (the one kept that others after
    /// it are not below).
    pub(super) fn raise(&mut self, floor: f32) {
        while self.len > 1 && value(self.entry(self.next(self.head))) <= floor {
            self.pop_front();
        }
        // The front raised by a select, not a branch: whether it was below
        // the floor is the data's (an empty queue's front is unread).
        let head = self.head;
        if let Some(e) = self.entries.get_mut(head) {
            e[2] = crate::robustness::or(f32::from_bits(e[2]), floor).to_bits();
        }
    }

    /// Pushes position `k` (newer than every kept one) with value `v`,
    /// over the kept values at or above it.
    pub(super) fn push(&mut self, k: u64, v: f32) {
        // From the newest kept entry back, a step each (no index from the
        // first).
        let cap = self.cap();
        let mut at = index(self.head, self.len, cap);
        while self.len > 0 {
            let before = if at == 0 { cap - 1 } else { at - 1 };
            if value(self.entries.get(before).unwrap_or(&NONE)) < v {
                break;
            }
            (at, self.len) = (before, self.len - 1);
        }
        if self.len == cap {
            // Cannot happen (the owner's `cap` holds every position asked
            // for): drop the oldest rather than overrun.
            self.pop_front();
            at = index(self.head, self.len, cap);
        }
        if let Some(e) = self.entries.get_mut(at) {
            *e = [k as u32, (k >> 32) as u32, v.to_bits()];
        }
        self.len += 1;
    }
}

/// The `min` over `[j, newest pushed]` of the queue of `cap` entries in
/// `w`: the value of the first kept position `≥ j`, if there is one.
#[inline]
pub(super) fn minimum(w: &[u32], cap: usize, j: u64) -> Option<f32> {
    let cap = cap.max(1);
    let (entries, head, len) = entry_ring::read::<ENTRY>(w, cap)?;
    let at = |i: usize| entries.get(index(head, i, cap)).unwrap_or(&NONE);
    // The whole queue asked for (its first kept position at or after `j`):
    // its first value, without a bisection.
    if len > 0 && position(at(0)) >= j {
        return Some(value(at(0)));
    }
    // Positions increase from the first: a bisection.
    let (mut lo, mut hi) = (0, len);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if position(at(mid)) < j { lo = mid + 1 } else { hi = mid }
    }
    (lo < len).then(|| value(at(lo)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;
    use alloc::vec::Vec;

    /// Against a fold over every position kept by hand, with drops and
    /// raises, through the ring's wrap: queues of 1 to 7 entries over runs
    /// that rise (the queue fills), fall and tie, with and without raises.
    #[test]
    fn minima_are_the_fold() {
        let values = [0.5f32, -1.0, 2.0, 0.25, 0.25, 3.0, -0.5, 1.0, 1.5, 0.0, -2.0, 0.75];
        let mut seed = 0x9e37_79b9u32;
        for cap in 1..=7usize {
            for pattern in 0..4 {
                let mut w = vec![0u32; words(cap)];
                // (position, value) of every position still asked for.
                let mut all: Vec<(u64, f32)> = Vec::new();
                for k in 0..80u64 {
                    seed ^= seed << 13;
                    seed ^= seed >> 17;
                    seed ^= seed << 5;
                    let v = match pattern {
                        0 => values[(k as usize * 7) % values.len()],
                        // Rising runs: every position stays, through the wrap.
                        1 => (k % 11) as f32,
                        2 => values[seed as usize % values.len()],
                        _ => (seed % 3) as f32 - 1.0,
                    };
                    let lowest = k.saturating_sub(cap as u64 - 1);
                    let floor = (pattern != 1 && k % 3 == 0).then(|| values[(k as usize * 5) % values.len()]);
                    let mut m = Minima::open(&mut w, cap).unwrap();
                    m.drop_below(lowest);
                    all.retain(|&(p, _)| p >= lowest);
                    if let Some(floor) = floor {
                        m.raise(floor);
                        for e in &mut all {
                            e.1 = e.1.max(floor);
                        }
                    }
                    m.push(k, v);
                    m.done();
                    all.push((k, v));
                    for j in lowest..=k + 1 {
                        let want = all.iter().filter(|&&(p, _)| p >= j).map(|&(_, v)| v).reduce(f32::min);
                        assert_eq!(minimum(&w, cap, j), want, "cap {cap}, pattern {pattern}: min over [{j}, {k}]");
                    }
                }
            }
        }
    }
}
