//! The window sweep of a *past window over an operand with open times*:
//! `O[a,b] x` or `H[a,b] x` where `x` has a delay of its own
//! (`H[0,300] F[0,10] p`: every frame of the last 300 saw `p` within 10
//! frames), or `φ S[a,b] ψ` over such operands, its window at least as long
//! as that delay.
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
//! A frame costs O(D) whatever the window. Since keeps the same positions
//! with a value each, that of `min(ψ(s), min φ(s, F])` over the final part
//! ([`Monitor::past_since_sweep`]). `min` and `max` over bounds
//! without NaN or `−0.0` (and witnesses in one total order) are the block
//! sweep's in any bracketing, so the bounds are its bounds, bit for bit.

use super::Monitor;
use super::early::{Bound, Cursor};
use super::extrema::{self, Extrema, wrap};
use crate::MonitorTable;
use crate::table::{NodeId, NodeRecord, Op, Opcode, Window};

/// A node's extrema (the early state's last region, [`past_words`] words
/// each, in node order): [`super::extrema`]'s ring of `b − a + 1` entries,
/// each a position and, for since, its value (a
/// [`crate::witness::Witnessed`]'s words, or a float's).
const SINCE_ENTRY: usize = extrema::POSITION + crate::witness::Witnessed::WORDS;

/// Words of node `n`'s extrema, if it is a past window over operands with
/// open times that this sweep takes: `O`, `H` or `S` with a delay, its
/// window's end `b` at least the operands' delay. Else 0 (the block sweep
/// takes it, or it has no open times).
pub(crate) fn past_words(table: &MonitorTable<'_>, n: NodeId) -> usize {
    let takes = |x: NodeId, window: Window| table.node_delay(n) > 0 && window.hi >= table.node_delay(x);
    match table.node(n) {
        Op::Once { x, window } | Op::Historically { x, window } if takes(x, window) => {
            extrema::words(window.width() as usize, extrema::POSITION)
        }
        Op::Since { psi, window, .. } if takes(psi, window) => extrema::words(window.width() as usize, SINCE_ENTRY),
        _ => 0,
    }
}

/// [`past_words`] from node `n`'s record, for the interval pass: 0 at once
/// for every node but a past window with a delay.
#[inline]
pub(super) fn past_words_of(table: &MonitorTable<'_>, r: NodeRecord<'_>, n: NodeId) -> usize {
    let past = r.is(Opcode::Once) || r.is(Opcode::Historically) || r.is(Opcode::Since);
    if past && r.delay() > 0 { past_words(table, n) } else { 0 }
}

/// One frame's sweep of a past window: its ring `own`, its window, its open
/// times `first..=f`, and the first word of its kept positions.
#[derive(Clone, Copy)]
pub(super) struct Sweep {
    pub(super) own: Cursor,
    pub(super) window: Window,
    pub(super) first: u64,
    pub(super) f: u64,
    pub(super) region: usize,
}

impl Sweep {
    /// `a`, `b`, and the width `b − a + 1` (at least 1).
    fn window(&self) -> (u64, u64, usize) {
        (u64::from(self.window.lo), u64::from(self.window.hi), self.window.width().max(1) as usize)
    }
}

impl Monitor<'_, '_> {
    /// The open times `first..=f` of past window `O[a,b] x` (`MAX`) or
    /// `H[a,b] x` whose ring is `own` and whose extrema start at word
    /// `region`: the extrema moved on to frame `f`, then each open time's
    /// bounds from them and the running fold of `x`'s open bounds.
    pub(super) fn past_open_sweep<B: Bound + PartialEq, const MAX: bool>(&mut self, x: NodeId, s: &Sweep) {
        let Sweep { own, first, f, region, .. } = *s;
        let (a, b, width) = s.window();
        let xs = self.rings().operand(x, f);
        let combine = |p: B, q: B| if MAX { p.max(q) } else { p.min(q) };
        let identity = if MAX { B::BOTTOM } else { B::TOP };
        // `x`'s newest final position, and the oldest position an open
        // window still sees.
        let last_final = f.checked_sub(u64::from(self.plan.table.node_delay(x)));
        let lowest = first.saturating_sub(b);
        // The open windows see `b − a` final positions.
        let extrema = Extrema { region, width, entry: extrema::POSITION, values: xs, max: MAX };
        self.extrema_tick::<B>(&extrema, lowest, last_final);
        // The open part's running fold, from `x`'s first open position.
        let open_from = last_final.map_or(0, |k| k + 1);
        let mut open = (identity, identity);
        let mut next_open = open_from;
        // `x`'s ring slot of `next_open`, stepped with it.
        let mut x_slot = xs.index(next_open);
        let mut own_slot = own.index(first);
        // The first kept position `≥ t − b`: the windows' starts rise with
        // `t`, so a step forward now and then, not a bisection a time.
        let (head, len) = self.extrema_span(&extrema);
        let mut kept = 0;
        for t in first..f + 1 {
            let (lo, hi) = match t.checked_sub(a) {
                // The window `[t − b, t − a]` before the trace: empty.
                None => (identity, identity),
                Some(end) => {
                    while next_open <= end {
                        let (l, h) = B::read_at(&self.rings(), &xs, x_slot);
                        open = (combine(open.0, l), combine(open.1, h));
                        next_open += 1;
                        x_slot = xs.next(x_slot);
                    }
                    let start = t.saturating_sub(b);
                    while kept < len && self.kept_position(&extrema, head, kept) < start {
                        kept += 1;
                    }
                    match last_final.filter(|&k| start <= k && kept < len) {
                        Some(_) => {
                            let k = self.kept_position(&extrema, head, kept);
                            let v = B::read(&self.rings(), &xs, k).0;
                            (combine(v, open.0), combine(v, open.1))
                        }
                        None => open,
                    }
                }
            };
            B::write(self, &own, own_slot, (lo, hi), t == f, false);
            own_slot = own.next(own_slot);
        }
    }

    /// The open times `first..=f` of `φ S[a,b] ψ` (`operands` `[ψ, φ]`)
    /// whose ring is `own` and whose kept positions start at word `region`.
    /// A window's summary `u` over its final part `[t − b, F]` (`F` the
    /// newest final position) is `max over s of g(s) = min(ψ(s), min φ(s, F])`:
    /// the kept positions are those whose `g` beats every later one, with
    /// their `g`; a new final position `F'` caps every `g` by `φ(F')` (the
    /// front, whose values are the largest, collapses to its last) and
    /// pushes `g(F') = ψ(F')` over those it beats. The open part's summary
    /// `(u, m)` is folded as the open times go, and a window's
    /// `u = max(min(u_final, m_open), u_open)`.
    pub(super) fn past_since_sweep<B: Bound + PartialEq>(&mut self, [psi, phi]: [NodeId; 2], s: &Sweep) {
        let Sweep { own, first, f, region, .. } = *s;
        let (a, b, width) = s.window();
        let (psis, phis) = (self.rings().operand(psi, f), self.rings().operand(phi, f));
        let last_final = f.checked_sub(u64::from(self.plan.table.node_delay(psi)));
        let lowest = first.saturating_sub(b);
        let kept = Extrema { region, width, entry: SINCE_ENTRY, values: psis, max: true };
        let (mut head, mut len) = self.extrema_span(&kept);
        let slot = |head: usize, i: usize| kept.entry_at(head, i);
        let value = |m: &Self, at: usize| B::load(m.state.get(at + 2..).unwrap_or(&[]));
        while len > 0 && self.closed_word(slot(head, 0)) < lowest {
            head = wrap(head + 1, width);
            len -= 1;
        }
        if let Some(k) = last_final {
            let rings = self.rings();
            let (psi_k, phi_k) = (B::read(&rings, &psis, k).0, B::read(&rings, &phis, k).0);
            // Every kept `g` capped by `φ(k)`: those at or above it (a prefix:
            // the values fall from the first) become `φ(k)`, and the last of
            // them stands for all.
            let mut capped = 0;
            while capped < len && value(self, slot(head, capped)).min(phi_k) == phi_k {
                capped += 1;
            }
            if capped > 0 {
                head = wrap(head + capped - 1, width);
                len -= capped - 1;
                if let Some(words) = self.state.get_mut(slot(head, 0) + 2..) {
                    phi_k.store(words);
                }
            }
            // `g(k) = ψ(k)`, over the kept ones it beats or equals.
            while len > 0 && value(self, slot(head, len - 1)).max(psi_k) == psi_k {
                len -= 1;
            }
            if len == width {
                // Cannot happen (the open windows see `b − a` final
                // positions): drop the oldest rather than overrun.
                head = wrap(head + 1, width);
                len -= 1;
            }
            let at = slot(head, len);
            self.set_closed_word(at, k);
            if let Some(words) = self.state.get_mut(at + 2..) {
                psi_k.store(words);
            }
            len += 1;
        }
        self.set_extrema_span(&kept, (head, len));
        // The open part's summaries `(u, m)` of `lo` and of `hi`, in time order.
        let (mut lo, mut hi) = ((B::BOTTOM, B::TOP), (B::BOTTOM, B::TOP));
        let mut next_open = last_final.map_or(0, |k| k + 1);
        // The operands' ring slots of `next_open`, stepped with it.
        let (mut psi_slot, mut phi_slot) = (psis.index(next_open), phis.index(next_open));
        let mut own_slot = own.index(first);
        // The first kept position `≥ t − b`, stepped forward as `t` rises
        // (as [`Monitor::past_open_sweep`]'s).
        let mut at = 0;
        for t in first..f + 1 {
            let bounds = match t.checked_sub(a) {
                // The window before the trace: empty.
                None => (B::BOTTOM, B::BOTTOM),
                Some(end) => {
                    while next_open <= end {
                        let rings = self.rings();
                        let ((pl, ph), (fl, fh)) =
                            (B::read_at(&rings, &psis, psi_slot), B::read_at(&rings, &phis, phi_slot));
                        lo = (lo.0.min(fl).max(pl), lo.1.min(fl));
                        hi = (hi.0.min(fh).max(ph), hi.1.min(fh));
                        next_open += 1;
                        (psi_slot, phi_slot) = (psis.next(psi_slot), phis.next(phi_slot));
                    }
                    let start = t.saturating_sub(b);
                    while at < len && self.kept_position(&kept, head, at) < start {
                        at += 1;
                    }
                    let found = last_final.filter(|&k| start <= k && at < len).map(|_| value(self, slot(head, at)));
                    match found {
                        Some(u) => (u.min(lo.1).max(lo.0), u.min(hi.1).max(hi.0)),
                        None => (lo.0, hi.0),
                    }
                }
            };
            B::write(self, &own, own_slot, bounds, t == f, false);
            own_slot = own.next(own_slot);
        }
    }
}
