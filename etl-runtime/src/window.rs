//! Sliding-window aggregators over caller-supplied words, constant amortized
//! time per frame whatever the window length.
//!
//! Frame indices are stored as wrapping `u32`s and compared by signed distance:
//! windows are far shorter than 2³¹ frames ([`crate::table::MAX_FRAMES`]), so a
//! monitor can run for ever without its indices overflowing.

/// `true` if index `i` comes before `bound` (both wrapping).
#[inline]
fn before(i: u32, bound: u32) -> bool {
    (i.wrapping_sub(bound) as i32) < 0
}

/// Lemire's monotonic wedge: the maximum (or minimum) of the values pushed with
/// indices at or after a moving lower bound.
///
/// Layout: `[head, len]`, then `cap` slots of `(index, value bits)`. The values
/// in the deque strictly decrease (for a maximum) from front to back, so the
/// front is the answer; each value is pushed and popped at most once.
pub(crate) struct Wedge<'a> {
    words: &'a mut [u32],
    cap: u32,
    max: bool,
}

impl<'a> Wedge<'a> {
    /// `words` must hold `2 + 2 × cap` words.
    pub fn new(words: &'a mut [u32], cap: u32, max: bool) -> Wedge<'a> {
        Wedge { words, cap, max }
    }

    fn slot(&self, k: u32) -> usize {
        let head = self.words[0];
        let i = head + k;
        2 + 2 * (if i >= self.cap { i - self.cap } else { i }) as usize
    }

    /// Pushes `value` at frame `index`, after evicting what lies before `lo`.
    /// `index − lo < cap` must hold.
    #[inline]
    pub fn push(&mut self, index: u32, value: f32, lo: u32) {
        self.evict(lo);
        // Drop values the new one dominates: they can never be the answer again.
        while self.words[1] > 0 {
            let back = self.slot(self.words[1] - 1);
            let old = f32::from_bits(self.words[back + 1]);
            let dominated = if self.max { old <= value } else { old >= value };
            if !dominated {
                break;
            }
            self.words[1] -= 1;
        }
        let len = self.words[1];
        if len >= self.cap {
            return; // unreachable for a validated table: the window holds at most `cap` indices
        }
        let s = self.slot(len);
        self.words[s] = index;
        self.words[s + 1] = value.to_bits();
        self.words[1] = len + 1;
    }

    /// Removes entries with indices before `lo`.
    #[inline]
    pub fn evict(&mut self, lo: u32) {
        while self.words[1] > 0 && before(self.words[self.slot(0)], lo) {
            let head = self.words[0] + 1;
            self.words[0] = if head == self.cap { 0 } else { head };
            self.words[1] -= 1;
        }
    }

    /// The aggregate of the entries, or the identity (`-inf` for max, `+inf` for min).
    #[inline]
    pub fn get(&self) -> f32 {
        if self.words[1] == 0 {
            return if self.max { f32::NEG_INFINITY } else { f32::INFINITY };
        }
        f32::from_bits(self.words[self.slot(0) + 1])
    }
}

/// Segment summary `(u, m)` of the until/since monoid.
#[derive(Clone, Copy)]
pub(crate) struct Summary {
    pub u: f32,
    pub m: f32,
}

/// The monoid's identity, `(−inf, +inf)`.
pub(crate) const IDENTITY: Summary = Summary { u: f32::NEG_INFINITY, m: f32::INFINITY };

/// Combines an older segment with a newer one.
///
/// Until (`past == false`): `(u₁,m₁)·(u₂,m₂) = (max(u₁, min(m₁,u₂)), min(m₁,m₂))` —
/// a witness in the newer segment needs φ over the whole older one.
/// Since (`past == true`): `(max(min(u₁,m₂), u₂), min(m₁,m₂))` — a witness in
/// the older segment needs φ over the whole newer one.
#[inline]
pub(crate) fn combine(older: Summary, newer: Summary, past: bool) -> Summary {
    use crate::robustness::{and, or};
    let u = if past { or(and(older.u, newer.m), newer.u) } else { or(older.u, and(older.m, newer.u)) };
    Summary { u, m: and(older.m, newer.m) }
}

/// Two-stacks sliding-window aggregation over a non-commutative monoid
/// (Tangwongsan et al., "two-stacks lite"): amortized O(1) push, evict, query.
///
/// Layout: `[head slot, len, front len, head index, back u, back m]`, then `cap`
/// slots of `(raw u, raw m, agg u, agg m)`. Slots `[0, front len)` from the head
/// form the front stack, each holding the aggregate from itself to the end of
/// the front; the rest form the back, whose aggregate is kept in the header.
/// Entries have consecutive frame indices starting at `head index`.
pub(crate) struct Swag<'a> {
    words: &'a mut [u32],
    cap: u32,
    past: bool,
}

impl<'a> Swag<'a> {
    /// `words` must hold `6 + 4 × cap` words; a fresh one must be [`Swag::reset`].
    pub fn new(words: &'a mut [u32], cap: u32, past: bool) -> Swag<'a> {
        Swag { words, cap, past }
    }

    /// Empties the aggregator.
    pub fn reset(words: &mut [u32]) {
        words[..4].fill(0);
        words[4] = IDENTITY.u.to_bits();
        words[5] = IDENTITY.m.to_bits();
    }

    fn slot(&self, k: u32) -> usize {
        let i = self.words[0] + k;
        6 + 4 * (if i >= self.cap { i - self.cap } else { i }) as usize
    }

    fn read(&self, at: usize) -> Summary {
        Summary { u: f32::from_bits(self.words[at]), m: f32::from_bits(self.words[at + 1]) }
    }

    fn write(&mut self, at: usize, s: Summary) {
        self.words[at] = s.u.to_bits();
        self.words[at + 1] = s.m.to_bits();
    }

    /// Appends the frame at `index` (one after the newest entry).
    pub fn push(&mut self, index: u32, e: Summary, lo: u32) {
        self.evict(lo);
        let len = self.words[1];
        if len == 0 {
            self.words[3] = index;
        }
        if len >= self.cap {
            return; // unreachable for a validated table
        }
        let s = self.slot(len);
        self.write(s, e);
        self.words[1] = len + 1;
        let back = combine(self.read(4), e, self.past);
        self.write(4, back);
    }

    /// Removes entries with indices before `lo`.
    pub fn evict(&mut self, lo: u32) {
        while self.words[1] > 0 && before(self.words[3], lo) {
            if self.words[2] == 0 {
                self.flip();
            }
            let head = self.words[0] + 1;
            self.words[0] = if head == self.cap { 0 } else { head };
            self.words[1] -= 1;
            self.words[2] -= 1;
            self.words[3] = self.words[3].wrapping_add(1);
        }
    }

    /// Turns every entry into the front stack, computing suffix aggregates.
    fn flip(&mut self) {
        let len = self.words[1];
        let mut agg = IDENTITY;
        for k in (0..len).rev() {
            let s = self.slot(k);
            agg = combine(self.read(s), agg, self.past);
            self.write(s + 2, agg);
        }
        self.words[2] = len;
        self.write(4, IDENTITY);
    }

    /// The product of all entries, oldest first.
    pub fn get(&self) -> Summary {
        let back = self.read(4);
        if self.words[2] == 0 {
            return back;
        }
        combine(self.read(self.slot(0) + 2), back, self.past)
    }
}
