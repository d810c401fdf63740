//! A *past window shorter than its operands' delay* swept by the part that
//! changed: `O[a,b] x`, `H[a,b] x` or `φ S[a,b] ψ` whose operands have open
//! times and whose window ends before their delay (`b < D_x`: the windows
//! of its newest open times lie among the operands' open positions alone),
//! `(G[0,1000] p) S[0,10] q` — the nodes [`super::past_open`] leaves to the
//! block sweep.
//!
//! A past window's open time `t` folds its operands' bounds over the fixed
//! positions `[t − b, t − a]`, none of them after `f`: nothing unseen. So its
//! bounds change only if an operand's bounds at one of those positions did.
//! An operand's bounds change at its open times it wrote this frame (the
//! interval pass keeps which, [`super::early::SweptParts`]; all of them if
//! it does not know), at its time final now (`f − D_x`), and at `f` if its
//! delay is 0. The times whose windows hold one are at most two ranges per
//! operand: from the part written on, `[from + a, f]`, and around the time
//! final now, `[f − D_x + a, f − D_x + b]`. The block sweep runs over those
//! alone ([`Monitor::windowed`], [`Monitor::lattice_sweep`] with `newest`):
//! the same blocks over fewer positions, and `min` and `max` over bounds
//! without NaN or `−0.0` are the same bits in any bracketing, so the bounds
//! are the block sweep's, bit for bit. Last frame's newly decided times lost
//! their flag without being swept again: they lie in last frame's ranges,
//! the newest of which its newest slot remembers ([`super::early::WRITTEN`]),
//! the one around the time final now a time before this frame's.
//!
//! A plain since's times around the time final now, whose windows straddle
//! the newest position final in both operands, are not swept by blocks:
//! each one's final part is a fold of the value pass's own window, its open
//! part a running fold of the operands' bounds
//! ([`Monitor::since_straddling`]; `(G[0,100] p) S[0,10] q` 10754 → 8630
//! instructions a frame on random frames).
//!
//! A frame costs the part its operands wrote plus `O(b − a)` for the time
//! final now: flat in the operands' delay, linear in the window's own width
//! (a window as long as the delay is [`super::past_open`]'s).

use super::Monitor;
use super::early::{Bound, Cursor, FLAGS, NEW, Stepper, WRITTEN, Written};
use super::sweep::{MaxFold, MinFold, SinceFold};
use crate::table::{NodeId, Op};
use crate::window::{Blocks, Monoid, Since};
use core::ops::Range;

/// At most this many ranges of open times a frame sweeps: the part written
/// on, and one around each operand's time final now.
const RANGES: usize = 3;

impl Monitor<'_, '_> {
    /// The open times `first..=f` of past window `op` (its ring `own`),
    /// swept where its operands changed, if every open time has a slot of
    /// its own; the times written. Else `None`: the block sweep takes all of
    /// them. Plain bounds `O` and `H` sweep the ring words
    /// ([`Monitor::lattice_sweep`]), the others the elements
    /// ([`Monitor::windowed`]; with witnesses, each bound's too).
    pub(super) fn past_part_sweep<B: Bound>(
        &mut self,
        n: NodeId,
        op: Op,
        own: &Cursor,
        first: u64,
        f: u64,
    ) -> Option<Written> {
        let (window, operands) = match op {
            Op::Once { x, window } | Op::Historically { x, window } => (window, [x, x]),
            Op::Since { phi, psi, window } => (window, [psi, phi]),
            _ => return None,
        };
        if f - first >= own.capacity() as u64 {
            return None;
        }
        let (a, b) = (u64::from(window.lo), u64::from(window.hi));
        let open = first..f + 1;
        self.clear_last_new(op, own, &open, a, b, f);
        // This frame's ranges: from the part written on (the newest time, just
        // opened, at least), and around each operand's time final now.
        let mut ranges: [Range<u64>; RANGES] = core::array::from_fn(|_| 0..0);
        let mut newest_from = f;
        // The newest position final in both operands (the oldest open
        // times' windows straddle it).
        let d = operands.into_iter().map(|x| self.base_delay(x).1).max().unwrap_or(0);
        let mut straddling = 0..0;
        for (i, x) in operands.into_iter().enumerate() {
            let (base, delay) = self.base_delay(x);
            let changed = match (delay, self.swept_from.written(base)) {
                (0, _) => f,
                (_, Some(Written { from, oldest_to: 0 })) => from,
                // Two parts, or not known: all of its open times.
                _ => f.saturating_sub(delay),
            };
            newest_from = newest_from.min(changed.saturating_add(a));
            if let Some(k) = f.checked_sub(delay).filter(|_| delay > 0 && (i == 0 || x != operands[0])) {
                ranges[1 + i] = clip(k + a..k + b + 1, &open);
                if delay == d {
                    straddling = ranges[1 + i].clone();
                }
            }
        }
        ranges[0] = clip(newest_from..f + 1, &open);
        let merged = merge(ranges.clone());
        let swept: u64 = merged.iter().map(|r| r.end - r.start).sum();
        // As much as all of them: one sweep of all (the same bits).
        let all = swept * 2 > f + 1 - first;
        let merged = if all { [open.clone(), 0..0, 0..0] } else { merged };
        // A plain since's times straddling the newest final position, apart
        // if no other range meets them: their final part from the value
        // pass's own window. The others swept as before.
        let others = merge(ranges.map(|r| if r == straddling { 0..0 } else { r }));
        let apart = matches!(op, Op::Since { .. })
            && B::PLAIN
            && !all
            && !straddling.is_empty()
            && others.iter().all(|r| r.end <= straddling.start || straddling.end <= r.start);
        let swept = if apart {
            self.since_straddling(n, own, operands, window, straddling, f - d, f);
            &others
        } else {
            &merged
        };
        for r in swept.iter().filter(|r| !r.is_empty()) {
            let newest = r.end - 1;
            match op {
                Op::Once { x, .. } if B::PLAIN => {
                    self.lattice_sweep::<true, false>(own, op, x, window, r.start, newest, f);
                }
                Op::Historically { x, .. } if B::PLAIN => {
                    self.lattice_sweep::<false, false>(own, op, x, window, r.start, newest, f);
                }
                Op::Once { .. } => self.windowed::<B, MaxFold, false>(own, op, operands, window, r.start, newest, f),
                Op::Historically { .. } => {
                    self.windowed::<B, MinFold, false>(own, op, operands, window, r.start, newest, f)
                }
                _ => self.windowed::<B, SinceFold, false>(own, op, operands, window, r.start, newest, f),
            }
        }
        // The newest range's start, for the next frame's flags (0 if it does
        // not fit: all of them then).
        let newest_start = merged.iter().filter(|r| r.end == f + 1).map(|r| r.start).min().unwrap_or(f);
        let back = f - newest_start + 1;
        if back < 1 << (32 - WRITTEN)
            && let Some(w) = self.state.get_mut(own.slot(f) + FLAGS)
        {
            *w |= (back as u32) << WRITTEN;
        }
        Some(written_of(&merged, first, newest_start))
    }

    /// The bounds of a plain since `n`'s open times `times`, whose windows
    /// `[t − b, t − a]` straddle `e`, the newest position final in both
    /// operands `[ψ, φ]`: the final part `[t − b, e]` one fold of the value
    /// pass's own window (the last values it holds, [`Blocks::last`]: O(1)
    /// but in the frames of a block where it folds raw values, once a
    /// frame), the open part `(e, t − a]` the operands' bounds folded onto
    /// the one before — O(b − a) reads a frame where the block sweep read
    /// each of the `2(b − a)` positions twice. The summary's `min` and `max`
    /// over bounds without NaN or `−0.0` are the block sweep's bits in any
    /// bracketing.
    #[allow(clippy::too_many_arguments)]
    fn since_straddling(
        &mut self,
        n: NodeId,
        own: &Cursor,
        [psi, phi]: [NodeId; 2],
        window: crate::table::Window,
        times: Range<u64>,
        e: u64,
        f: u64,
    ) {
        let (a, b) = (u64::from(window.lo), u64::from(window.hi));
        let region = self.plan.table.node_state_offset(n);
        let words = self.plan.table.node_state_words(n);
        let rings = self.rings();
        let (psis, phis) = (rings.operand(psi, f), rings.operand(phi, f));
        let mut steppers = [Stepper::new(psis), Stepper::new(phis)];
        // The open part so far, `(e, t − a]`, of `lo` and of `hi`.
        let mut open = (Since::IDENTITY, Since::IDENTITY);
        let mut to = e;
        let mut slot = own.index(times.start);
        for t in times {
            while to < t - a {
                to += 1;
                open = self.summary_after::<Since>(&mut steppers, to, open);
            }
            // `[t − b, e]`: `e + b − t + 1` values, at least one and fewer
            // than the window's width (`t − a > e`).
            let count = (e + b + 1).saturating_sub(t) as u32;
            let Some(state) = self.state.get_mut(region..region + words) else { return };
            let seen = Blocks::<Since>::new(state, window.width()).last(count);
            let (lo, hi) = (Since::combine(seen, open.0).u, Since::combine(seen, open.1).u);
            <f32 as Bound>::write(self, own, slot, (lo, hi), t == f, false);
            slot = own.next(slot);
        }
    }

    /// Clears the flag of each of last frame's newly decided times: in its
    /// newest range (its newest slot says from where; all open times if it
    /// does not), and around each operand's time final then.
    fn clear_last_new(&mut self, op: Op, own: &Cursor, open: &Range<u64>, a: u64, b: u64, f: u64) {
        let Some(last) = f.checked_sub(1).filter(|&t| t >= open.start) else { return };
        let back = self.state.get(own.slot(last) + FLAGS).map_or(0, |w| u64::from(w >> WRITTEN));
        let newest = match back {
            0 => open.start,
            back => last.saturating_sub(back - 1).max(open.start),
        };
        let mut ranges: [Range<u64>; RANGES] = core::array::from_fn(|_| 0..0);
        ranges[0] = newest..f;
        for (i, x) in op.operands().enumerate().take(RANGES - 1) {
            let (_, delay) = self.base_delay(x);
            if let Some(k) = last.checked_sub(delay).filter(|_| delay > 0) {
                ranges[1 + i] = clip(k + a..k + b + 1, &(open.start..f));
            }
        }
        for r in merge(ranges).into_iter().filter(|r| !r.is_empty()) {
            let mut slot = own.index(r.start);
            for _ in r {
                if let Some(w) = self.state.get_mut(own.slot_at(slot) + FLAGS) {
                    *w &= !NEW;
                }
                slot = own.next(slot);
            }
        }
    }

    /// Operand `x`'s base node (through delay lines) and its delay.
    fn base_delay(&self, x: NodeId) -> (NodeId, u64) {
        self.plan.table.base_record(x).map_or((x, 0), |(n, r)| (n, u64::from(r.delay())))
    }
}

/// `r` within `open` (empty if they do not meet).
fn clip(r: Range<u64>, open: &Range<u64>) -> Range<u64> {
    let r = r.start.max(open.start)..r.end.min(open.end);
    if r.is_empty() { 0..0 } else { r }
}

/// The ranges in time order, those that meet or touch joined (empty ones last).
fn merge(mut ranges: [Range<u64>; RANGES]) -> [Range<u64>; RANGES] {
    ranges.sort_unstable_by_key(|r| (r.is_empty(), r.start));
    let mut out: [Range<u64>; RANGES] = core::array::from_fn(|_| 0..0);
    let mut n = 0usize;
    for r in ranges.into_iter().filter(|r| !r.is_empty()) {
        match n.checked_sub(1).and_then(|i| out.get_mut(i)) {
            Some(prev) if r.start <= prev.end => prev.end = prev.end.max(r.end),
            _ => {
                if let Some(slot) = out.get_mut(n) {
                    *slot = r;
                }
                n += 1;
            }
        }
    }
    out
}

/// The times written, as [`Written`]: the newest range from `newest_start`
/// on and, if the others are one range from the first open time, that as its
/// oldest part; else all from the oldest written on.
fn written_of(merged: &[Range<u64>; RANGES], first: u64, newest_start: u64) -> Written {
    let older: [&Range<u64>; RANGES] = core::array::from_fn(|i| &merged[i]);
    let mut older = older.into_iter().filter(|r| !r.is_empty() && r.end <= newest_start);
    match (older.next(), older.next()) {
        (None, _) => Written::from(newest_start),
        (Some(r), None) if r.start == first => Written { from: newest_start, oldest_to: r.end },
        (Some(r), _) => Written::from(r.start),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_that_meet_or_touch_are_joined_in_time_order() {
        assert_eq!(merge([8..10, 0..3, 3..5]), [0..5, 8..10, 0..0]);
        assert_eq!(merge([4..9, 0..0, 2..5]), [2..9, 0..0, 0..0]);
        assert_eq!(merge([0..0, 0..0, 0..0]), [0..0, 0..0, 0..0]);
    }

    #[test]
    fn written_parts_name_the_oldest_range_only_from_the_first_time() {
        assert_eq!(written_of(&[10..12, 15..20, 0..0], 10, 15), Written { from: 15, oldest_to: 12 });
        assert_eq!(written_of(&[11..12, 15..20, 0..0], 10, 15), Written::from(11));
        assert_eq!(written_of(&[15..20, 0..0, 0..0], 10, 15), Written::from(15));
    }
}
