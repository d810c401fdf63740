//! The window sweep's walk by the part that changed over *witnessed* bounds
//! ([`crate::Options::witnesses`]): a future window over values whose
//! bounds the sweep keeps (`F[0,w] q` read by another spec) rewrites, at
//! each frame, only the open times whose bounds the newest value changes, as
//! [`Monitor::lattice_sweep`] does over plain ring words — here over
//! [`Bound`]s, so that each bound's witness is kept with it.
//!
//! Every open window reaches past `f` and its operand's values are final, so
//! an open time's bounds are last frame's combined with `x(f)`. `min` and
//! `max` over witnessed values are those of one total order (the witness
//! keys' order, [`crate::witness`]), in which any bracketing gives the same
//! value and witness: the walk's bounds are the block sweep's, witnesses
//! included. Walking back from the newest time with a seen value, once a
//! time's bounds are as before (value and witness) and it was not flagged
//! new, all older ones are as before too.

use super::Monitor;
use super::early::{Bound, Cursor, FLAGS, NEW};
use crate::table::{NodeId, Op, Window};

impl Monitor<'_, '_> {
    /// The open times `first..=f` of future window `op` (`MAX`: `F`, else
    /// `G`) over `x`, its ring `own`, rewritten where `x(f)` changes them, if
    /// `x` has delay 0, every open window reaches past `f` and every open time
    /// has a slot of its own; the earliest open time written. Else `None`:
    /// [`Monitor::windowed`] sweeps all of them.
    pub(super) fn lattice_walk<B: Bound, const MAX: bool>(
        &mut self,
        own: &Cursor,
        op: Op,
        x: NodeId,
        window: Window,
        first: u64,
        f: u64,
    ) -> Option<u64> {
        let (a, b) = (u64::from(window.lo), u64::from(window.hi));
        let final_operand = self.plan.table.node_delay(x) == 0;
        if first + b <= f || !final_operand || f - first >= own.capacity() as u64 {
            return None;
        }
        let combine = |p: B, q: B| if MAX { p.max(q) } else { p.min(q) };
        let identity = if MAX { B::BOTTOM } else { B::TOP };
        let unseen = super::closed::Window::of(op).map(|w| (w.shape, w.shape.range_end(&self.plan.table, w.psi)));
        let with_unseen = |acc: (B, B)| match unseen {
            Some((shape, end)) => shape.with_unseen(acc.0, acc.1, B::TOP, end),
            None => acc,
        };
        let cx = self.rings().operand(x, f);
        let v = B::read(&self.rings(), &cx, f);
        // Without a seen value: the newest opens, the one before keeps its bounds.
        let opening = with_unseen((identity, identity));
        let mut written = f;
        for t in (first..f + 1).rev().take_while(|&t| t + a > f).take(2) {
            B::write(self, own, own.index(t), opening, t == f, false);
            written = t;
        }
        // The newest with a seen value: `x(f)` alone.
        let Some(newest) = f.checked_sub(a).filter(|&t| t >= first) else { return Some(written) };
        let alone = with_unseen((combine(v.0, identity), combine(v.1, identity)));
        B::write(self, own, own.index(newest), alone, newest == f, false);
        written = newest;
        let mut i = own.index(newest);
        for _ in first..newest {
            i = own.previous(i);
            let (lo, hi) = B::read_at(&self.rings(), own, i);
            let (new_lo, new_hi) = (combine(lo, v.0), combine(hi, v.1));
            let flagged = self.state.get(own.slot_at(i) + FLAGS).is_some_and(|w| w & NEW != 0);
            if new_lo.same(lo) && new_hi.same(hi) && !flagged {
                break;
            }
            B::write(self, own, i, (new_lo, new_hi), false, false);
            written -= 1;
        }
        Some(written)
    }
}
