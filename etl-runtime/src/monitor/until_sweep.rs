//! An until's open times swept by the part that changed
//! ([`super::early`]'s interval pass, beside [`super::sweep`]'s window
//! sweep): over operands of delay 0, or with open times wider than their
//! delay, the times whose windows reach past the newest frame walked back
//! from it while their bounds change; the times whose windows are wholly
//! seen (*closing*) from the value pass's own window and the operands' open
//! part — of a *lone* until (a spec's root that nothing else reads) only
//! until each is decided, runs of decided ones jumped over, and
//! [`Monitor::interval`] folding such a time's window anew.

use super::Monitor;
use super::early::{Bound, Cursor, Stepper, WRITTEN, Written};
use crate::table::{NodeId, Op};
use crate::window::{Blocks, Monoid, Summary, Until};

impl Monitor<'_, '_> {
    /// The open times `first..=f` of until `n`, `φ U[a,b] ψ` (`operands`
    /// `[ψ, φ]`), by the part that changed, if its window is wider than its
    /// operands' delay `d` (`n`'s delay less `b`) and its ring has a slot for
    /// each open time; the times written. Else `None`: [`Monitor::windowed`]
    /// then. Witnessed bounds need `d = 0` (the oldest times' fold below
    /// reads the value pass's window, which is plain); `min` and `max` over
    /// them are those of one total order, so the recurrence gives the window
    /// sweep's witnesses too.
    ///
    /// A time whose window reaches past `f` (`t + b > f`) has its bounds
    /// from its seen part `[j, f]` (`j = t + a`) by the until recurrence
    /// backwards: `C(j) = max(ψ(j), min(φ(j), C(j + 1)))`, from `C(f + 1)` =
    /// `−∞` for `lo` (the unseen frames may be absent) and `range(ψ).hi` for
    /// `hi`, over `lo`'s and `hi`'s operand bounds — the window sweep's `u`
    /// and `max(u, min(range(ψ).hi, m))`, the same elements under `max` and
    /// `min`, so the same bits. A new frame changes `C(f + 1)` and the
    /// operands' bounds from the part they wrote on alone: walking back from
    /// the newest seen position, once a time's bounds are as before and its
    /// position is below that part, so are all older ones'. The walk also
    /// goes on over last frame's newly decided times to clear their flag:
    /// over operands of delay 0 the closed until's rule ([`super::closed`])
    /// makes them one run, ending at the newest time with a seen value (and
    /// the time that opened), which the walk starts next to; over operands
    /// with open times, down to where last frame's walk wrote (its newest
    /// slot remembers, [`super::early::WRITTEN`]).
    ///
    /// The `d` oldest times' windows are wholly seen (`t + b ≤ f`), their
    /// final part `[t + a, f − d]` one fold of the value pass's own window
    /// (the last values it holds, [`Blocks::last`]: O(1) but in the `d`
    /// frames of a block where it folds raw values), their open part
    /// `(f − d, t + b]` the operands' bounds, each folded onto the one
    /// before: O(d) for all, written at every frame.
    pub(super) fn until_sweep<B: Bound>(
        &mut self,
        n: NodeId,
        own: &Cursor,
        [psi, phi]: [NodeId; 2],
        window: crate::table::Window,
        first: u64,
        f: u64,
    ) -> Option<Written> {
        let table = self.plan.table;
        let (a, b) = (u64::from(window.lo), u64::from(window.hi));
        // The operands' delay, and the newest position final in both.
        let d = u64::from(table.node_delay(n)).checked_sub(b)?;
        let newest_final = f.checked_sub(d);
        // Witnessed bounds over operands of delay 0 alone: the value pass's
        // window that the oldest times fold is plain.
        let swept = d == 0 || (B::PLAIN && newest_final.is_some() && u64::from(window.width()) > d);
        if f - first >= own.capacity() as u64 || !swept {
            return None;
        }
        let shape = super::closed::Shape::Until;
        let end = shape.range_end(&table, psi);
        let (psis, phis) = (self.rings().operand(psi, f), self.rings().operand(phi, f));
        let write = |m: &mut Self, t: u64, (lo, hi): (B, B), fresh: bool, force: bool| {
            let i = own.index(t);
            let at = own.slot_at(i);
            let &[l, h, flags] = m.state.get(at..at + 3)? else { return None };
            if !force && flags & super::early::NEW == 0 {
                // Plain bounds are the slot's words; witnessed ones read their witnesses too.
                let (l, h) = if B::PLAIN { (B::load(&[l]), B::load(&[h])) } else { B::read_at(&m.rings(), own, i) };
                if l.same(lo) && h.same(hi) {
                    return None;
                }
            }
            B::write(m, own, i, (lo, hi), fresh, false);
            Some(())
        };
        // The times whose windows are wholly seen: `t + b ≤ f`.
        let closing_to = (f + 1).saturating_sub(b).max(first);
        // Of a lone until's closing times, those it flagged new (the others
        // kept their bounds); of any other's, all of them.
        let mut closing_written = closing_to;
        if let Some(e) = newest_final.filter(|_| closing_to > first) {
            let lone = self.is_lone_until(n);
            closing_written = self.closing_untils(n, own, [psis, phis], window, first..closing_to, e, lone);
        }
        // Last frame's walk wrote from here on (over operands of delay 0,
        // every time it flagged new is next to where this one starts).
        let floor = match d {
            0 => f,
            _ => f
                .checked_sub(1)
                .filter(|&newest| newest >= first)
                .and_then(|newest| self.state.get(own.slot(newest) + super::early::FLAGS))
                .map_or(first, |w| match u64::from(w >> super::early::WRITTEN) {
                    0 => first,
                    back => (f - 1).saturating_sub(back - 1),
                }),
        };
        // Below this position the operands' bounds are a frame before's, of
        // those the walk's times read (from `closing_to + a` on: an
        // operand's time final now below it is the closing times' alone).
        let changed = match d {
            // Operands of delay 0: final but at `f`.
            0 => f,
            _ => self.operands_written_from(Op::Until { phi, psi, window }, closing_to + a, f),
        };
        // Without a seen value: the newest opens, the one before keeps its
        // bounds (its flag cleared).
        let opening = shape.with_unseen(B::BOTTOM, B::BOTTOM, B::TOP, end);
        let mut written = f;
        for t in (closing_to..f + 1).rev().take_while(|&t| t + a > f).take(2) {
            write(self, t, opening, t == f, true);
            written = t;
        }
        if let Some(newest) = f.checked_sub(a).filter(|&t| t >= closing_to) {
            // `C(f + 1)` of `lo` and of `hi`.
            let mut next = (B::BOTTOM, B::unseen(end));
            let (mut sp, mut sf) = (Stepper::new(psis), Stepper::new(phis));
            for t in (closing_to..newest + 1).rev() {
                let j = t + a;
                let rings = self.rings();
                let (q, p) = (B::read_at(&rings, &psis, sp.index(j)), B::read_at(&rings, &phis, sf.index(j)));
                next = (q.0.max(p.0.min(next.0)), q.1.max(p.1.min(next.1)));
                // The newest seen time is new (its seen part was empty).
                if write(self, t, next, t == f, t == newest).is_some() {
                    written = t;
                } else if j < changed && t < floor {
                    break;
                }
            }
        }
        // This frame's newly flagged times: `1 +` how far back the walk went,
        // in the newest slot's flags word (0 if it does not fit).
        let back = f - written + 1;
        if d > 0
            && back < 1 << (32 - super::early::WRITTEN)
            && let Some(w) = self.state.get_mut(own.slot(f) + super::early::FLAGS)
        {
            *w |= (back as u32) << super::early::WRITTEN;
        }
        Some(Written { from: written, oldest_to: if closing_written > first { closing_written } else { 0 } })
    }

    /// The bounds of until `n`'s open times `times`, whose windows are wholly
    /// seen, `e` the newest position final in both operands
    /// ([`Monitor::until_sweep`]): the value pass's window's last values
    /// from `t + a` on, then the operands' bounds after `e`. Of a `lone`
    /// until ([`Monitor::is_lone_until`]: its bounds are read by its own
    /// verdicts and [`Monitor::interval`] alone) only the times not yet
    /// decided — the others' flags lose last frame's new mark, their bounds
    /// are left as they were (`interval` folds a closing time's window
    /// anew), runs of them are jumped over, and the operands are read only
    /// up to the newest undecided one's window: a frame costs the closing
    /// times undecided or decided last frame and the runs between them,
    /// where it cost a fold of each. One past the newest time flagged new
    /// here (lone), or `times`' end.
    #[allow(clippy::too_many_arguments)]
    fn closing_untils(
        &mut self,
        n: NodeId,
        own: &Cursor,
        [psis, phis]: [Cursor; 2],
        window: crate::table::Window,
        times: core::ops::Range<u64>,
        e: u64,
        lone: bool,
    ) -> u64 {
        let end = times.end;
        let mut newly_end = 0;
        let (a, b) = (u64::from(window.lo), u64::from(window.hi));
        let region = self.plan.table.node_state_offset(n);
        let words = self.plan.table.node_state_words(n);
        // The open part so far, `(e, t + b]`, of `lo` and of `hi`.
        let mut open = (Until::IDENTITY, Until::IDENTITY);
        let mut to = e;
        let mut steppers = [Stepper::new(psis), Stepper::new(phis)];
        // A lone until's decided closing times are jumped over by runs: the
        // first two of a run of decided times (no new mark) hold, in their
        // flags' bits from `WRITTEN` up, how far the run goes (the oldest
        // leaves a frame, so the second is the next frame's first). Only
        // with `b ≥ 2`: the newest slot's bits there are the walk's count
        // ([`super::early::WRITTEN`]), and the newest closing time `f − b`
        // is then never the newest slot of the frame before, `f − 1`.
        let skips = lone && b >= 2;
        let mut run: Option<u64> = None;
        let mut t = times.start;
        while t < end {
            if lone {
                let at = own.slot(t) + super::early::FLAGS;
                let Some(w) = self.state.get_mut(at) else { return end };
                // The time that closed this frame: its bits there may be the
                // walk's count from when it was the newest, not a run's.
                let flags = if t + 1 == end { *w & (super::early::DECIDED | super::early::NEW) } else { *w };
                if flags & super::early::DECIDED != 0 {
                    // As `write_slot` leaves it (no new mark), a run's
                    // length kept.
                    let skip = if skips && flags & super::early::NEW == 0 { flags >> WRITTEN } else { 0 };
                    *w = super::early::DECIDED | skip << WRITTEN;
                    let skip = u64::from(skip);
                    run.get_or_insert(t);
                    t += skip.max(1);
                    continue;
                }
                if let Some(r) = run.take().filter(|_| skips) {
                    self.mark_run(own, r, t);
                }
            }
            while to < t + b {
                to += 1;
                open = self.summary_after::<Until>(&mut steppers, to, open);
            }
            // `[t + a, e]`: `e − t − a + 1` values, fewer than the window's
            // width (`t` is open), and at least one (the window is wider
            // than the operands' delay).
            let count = (e + 1).saturating_sub(t + a) as u32;
            let Some(state) = self.state.get_mut(region..region + words) else { return end };
            let seen = Blocks::<Until>::new(state, window.width()).last(count);
            let (lo, hi) = (Until::combine(seen, open.0).u, Until::combine(seen, open.1).u);
            let at = own.slot(t);
            if let Some(slot) = self.state.get_mut(at..at + 3).and_then(|s| <&mut [u32; 3]>::try_from(s).ok()) {
                super::early::write_slot(slot, lo, hi, false, false);
                if slot[2] & super::early::NEW != 0 {
                    newly_end = t + 1;
                }
            }
            t += 1;
        }
        if let Some(r) = run.filter(|_| skips) {
            self.mark_run(own, r, end);
        }
        if lone { newly_end } else { end }
    }

    /// `acc`, the running summaries of an open part over `lo`'s and `hi`'s
    /// operand bounds, with position `k`'s `(ψ, φ)` combined onto it under
    /// `M` (until or since), the operands' slots stepped.
    #[inline(always)]
    pub(super) fn summary_after<M: Monoid<E = Summary>>(
        &self,
        [sp, sf]: &mut [Stepper; 2],
        k: u64,
        acc: (Summary, Summary),
    ) -> (Summary, Summary) {
        let rings = self.rings();
        let (i, j) = (sp.index(k), sf.index(k));
        let (q, p) = (<f32 as Bound>::read_at(&rings, sp.cursor(), i), <f32 as Bound>::read_at(&rings, sf.cursor(), j));
        (M::combine(acc.0, Summary { u: q.0, m: p.0 }), M::combine(acc.1, Summary { u: q.1, m: p.1 }))
    }

    /// Marks the run of decided closing times `r..end` (no new mark among
    /// them) in its first two slots' flags: how far it goes from each
    /// (none if that does not fit; the run is then looked at time by time).
    fn mark_run(&mut self, own: &Cursor, r: u64, end: u64) {
        for k in [r, r + 1].into_iter().filter(|&k| k < end) {
            let len = end - k;
            if let Some(w) = self.state.get_mut(own.slot(k) + super::early::FLAGS) {
                *w = super::early::DECIDED | if len < 1 << (32 - WRITTEN) { (len as u32) << WRITTEN } else { 0 };
            }
        }
    }

    /// Whether until `n` is a lone until's root ([`super::plan::Plan::lone_untils`]).
    #[inline]
    pub(super) fn is_lone_until(&self, n: NodeId) -> bool {
        let mut mask = self.plan.lone_untils;
        while mask != 0 {
            let s = mask.trailing_zeros();
            mask &= mask - 1;
            if self.plan.table.spec_slot(crate::table::SpecId(s)).0 == n {
                return true;
            }
        }
        false
    }

    /// Bounds of lone until `root` (`φ U[a,b] ψ`) at a closing time `t`
    /// (`t + b ≤ f`) after frame `f`: its window folded from the operands'
    /// rings, newest first — `C(j) = max(ψ(j), min(φ(j), C(j + 1)))` from
    /// `−∞` past the window, over `lo`'s and `hi`'s bounds (final values
    /// before the operands' open positions): O(b − a). The same elements
    /// under `max` and `min` as the sweep's, so the same bits.
    pub(super) fn lone_until_interval(&self, root: NodeId, t: u64, f: u64) -> Option<(f32, f32)> {
        let Op::Until { phi, psi, window } = self.plan.table.node(root) else { return None };
        let (a, b) = (u64::from(window.lo), u64::from(window.hi));
        let rings = self.rings();
        let (psis, phis) = (rings.operand(psi, f), rings.operand(phi, f));
        let mut c = (Until::IDENTITY.u, Until::IDENTITY.u);
        for j in (t + a..t + b + 1).rev() {
            let (q, p) = (<f32 as Bound>::read(&rings, &psis, j), <f32 as Bound>::read(&rings, &phis, j));
            c = (q.0.max(p.0.min(c.0)), q.1.max(p.1.min(c.1)));
        }
        Some(c)
    }
}
