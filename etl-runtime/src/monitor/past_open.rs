//! The window sweep of a *past window over an operand with open times*:
//! `O[a,b] x` or `H[a,b] x` where `x` has a delay of its own
//! (`H[0,300] F[0,10] p`: every frame of the last 300 saw `p` within 10
//! frames), its window at least as long as that delay.
//!
//! Its open times `t ∈ (f − D, f]` (`D = D_x − a`) have windows
//! `[t − b, t − a]` that start among `x`'s final values (`b ≥ D_x`) and end
//! among its open ones (`t − a > f − D_x`). The block sweep read all of
//! them, `b − a + D` positions a frame. Here the final part of each window
//! is a suffix of `x`'s final values, `[t − b, f − D_x]`: the node keeps
//! their *extrema* — the final positions whose value beats (`O`: `≥`, `H`:
//! `≤`) every final value after them, oldest first, so that the suffix's
//! fold is the value of the first kept position `≥ t − b` — and a frame
//! drops the positions no open window sees and pushes the newly final one
//! over those it beats: constant amortized time. The open part,
//! `(f − D_x, t − a]`, grows by one position per open time: a running fold.
//! A frame costs O(D) whatever the window. `min` and `max` over bounds
//! without NaN or `−0.0` (and witnesses in one total order) are the block
//! sweep's in any bracketing, so the bounds are its bounds, bit for bit.

use super::Monitor;
use super::early::{Bound, Cursor};
use crate::MonitorTable;
use crate::table::{NodeId, NodeRecord, Op, Opcode, Window};

/// A node's extrema (after the closed specs' state, [`past_words`] words
/// each, in node order): the first kept position's index in the ring, how
/// many are kept, then a ring of `b − a + 1` positions (`u64`s, low word
/// first).
const HEAD: usize = 0;
const LEN: usize = 1;
const RING: usize = 2;

/// Words of node `n`'s extrema, if it is a past window over an operand with
/// open times that this sweep takes: `O` or `H` with a delay, over a node
/// that is not a delay line, its window's end `b` at least the operand's
/// delay. Else 0 (the block sweep takes it, or it has no open times).
pub(crate) fn past_words(table: &MonitorTable<'_>, n: NodeId) -> usize {
    match table.node(n) {
        Op::Once { x, window } | Op::Historically { x, window } => {
            let operand = table.node_records().get(x.index()).map(NodeRecord::new);
            let takes =
                table.node_delay(n) > 0 && operand.is_some_and(|r| !r.is_delay()) && window.hi >= table.node_delay(x);
            if takes { RING + 2 * window.width() as usize } else { 0 }
        }
        _ => 0,
    }
}

/// [`past_words`] from node `n`'s record, for the interval pass: 0 at once
/// for every node but a past window with a delay.
#[inline]
pub(super) fn past_words_of(table: &MonitorTable<'_>, r: NodeRecord<'_>, n: NodeId) -> usize {
    if (r.is(Opcode::Once) || r.is(Opcode::Historically)) && r.delay() > 0 { past_words(table, n) } else { 0 }
}

impl Monitor<'_, '_> {
    /// The open times `first..=f` of past window `O[a,b] x` (`MAX`) or
    /// `H[a,b] x` whose ring is `own` and whose extrema start at word
    /// `region`: the extrema moved on to frame `f`, then each open time's
    /// bounds from them and the running fold of `x`'s open bounds.
    pub(super) fn past_open_sweep<B: Bound + PartialEq, const MAX: bool>(
        &mut self,
        own: &Cursor,
        x: NodeId,
        window: Window,
        first: u64,
        f: u64,
        region: usize,
    ) {
        let (a, b) = (u64::from(window.lo), u64::from(window.hi));
        let width = window.width().max(1) as usize;
        let xs = self.rings().cursor(x, f);
        let combine = |p: B, q: B| if MAX { p.max(q) } else { p.min(q) };
        let identity = if MAX { B::BOTTOM } else { B::TOP };
        // `x`'s newest final position, and the oldest position an open
        // window still sees.
        let last_final = f.checked_sub(u64::from(self.plan.table.node_delay(x)));
        let lowest = first.saturating_sub(b);
        let (mut head, mut len) = (self.word(region + HEAD), self.word(region + LEN));
        let slot = |head: usize, i: usize| region + RING + 2 * wrap(head + i, width);
        while len > 0 && self.closed_word(slot(head, 0)) < lowest {
            head = wrap(head + 1, width);
            len -= 1;
        }
        if let Some(k) = last_final {
            let value = |m: &Self, k: u64| B::read(&m.rings(), &xs, k).0;
            let v = value(self, k);
            let beaten = |u: B| combine(u, v) == v;
            while len > 0 && beaten(value(self, self.closed_word(slot(head, len - 1)))) {
                len -= 1;
            }
            if len == width {
                // Cannot happen (the open windows see `b − a` final
                // positions): drop the oldest rather than overrun.
                head = wrap(head + 1, width);
                len -= 1;
            }
            self.set_closed_word(slot(head, len), k);
            len += 1;
        }
        for (at, v) in [(HEAD, head), (LEN, len)] {
            if let Some(w) = self.state.get_mut(region + at) {
                *w = v as u32;
            }
        }
        // The open part's running fold, from `x`'s first open position.
        let open_from = last_final.map_or(0, |k| k + 1);
        let mut open = (identity, identity);
        let mut next_open = open_from;
        let mut own_slot = own.index(first);
        for t in first..f + 1 {
            let (lo, hi) = match t.checked_sub(a) {
                // The window `[t − b, t − a]` before the trace: empty.
                None => (identity, identity),
                Some(end) => {
                    while next_open <= end {
                        let (l, h) = B::read(&self.rings(), &xs, next_open);
                        open = (combine(open.0, l), combine(open.1, h));
                        next_open += 1;
                    }
                    let start = t.saturating_sub(b);
                    match last_final.filter(|&k| start <= k).and_then(|_| self.first_kept(region, width, start)) {
                        Some(k) => {
                            let v = B::read(&self.rings(), &xs, k).0;
                            (combine(v, open.0), combine(v, open.1))
                        }
                        None => open,
                    }
                }
            };
            B::write(self, own, own_slot, (lo, hi), t == f, false);
            own_slot = own.next(own_slot);
        }
    }

    /// The first kept position `≥ start` of the extrema at `region`, by
    /// bisection (positions increase from the first kept).
    fn first_kept(&self, region: usize, width: usize, start: u64) -> Option<u64> {
        let (head, len) = (self.word(region + HEAD), self.word(region + LEN));
        let position = |i: usize| self.closed_word(region + RING + 2 * wrap(head + i, width));
        let (mut lo, mut hi) = (0, len);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if position(mid) < start { lo = mid + 1 } else { hi = mid }
        }
        (lo < len).then(|| position(lo))
    }

    /// State word `at` as a count (0 past the state).
    fn word(&self, at: usize) -> usize {
        self.state.get(at).copied().unwrap_or(0) as usize
    }
}

/// Ring index `i < 2 × width` wrapped once (no division).
#[inline]
fn wrap(i: usize, width: usize) -> usize {
    if i >= width { i - width } else { i }
}
