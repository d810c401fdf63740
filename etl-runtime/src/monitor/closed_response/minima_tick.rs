//! A response's minima moved on a frame ([`Monitor::minima_tick`]): those of
//! `x`'s final values, those of its open positions' `lo_x` (raised to
//! `q(f)`, or their raise tree), of a long `F`'s `q`, and of a later
//! window's positions' `c`.

use super::Response;
use crate::monitor::Monitor;
use crate::monitor::early::Bound;
use crate::monitor::minima::Minima;
use crate::monitor::positions::Positions;
use crate::monitor::raise_tree::RaiseTree;
use crate::robustness::{TOP, not, or};

impl Monitor<'_, '_> {
    /// The minima (or the tree) moved on to frame `f`: of the final values,
    /// those before the open times' seen parts dropped and the one final now
    /// pushed; of the open positions, the one final now dropped, every value
    /// raised to `q(f)`, and `f`'s `c(f) ∨ q(f)` pushed (in the tree: set in
    /// the leaf of the one final now).
    #[inline(always)]
    pub(super) fn minima_tick(&mut self, r: &Response, first: u64, final_now: Option<u64>, cf: f32, qf: f32) {
        let x = r.seen(<f32 as Bound>::current(self, r.x));
        if r.final_values {
            // The one final now in its slot (none is before the first).
            if final_now.is_some()
                && let Some(v) = self.state.get_mut(r.finals.saturating_add(r.final_leaf))
            {
                *v = x.to_bits();
            }
        } else if let Some(mut m) = self.state.get_mut(r.finals..).and_then(|w| Minima::open(w, r.width())) {
            m.drop_below(first + r.a);
            if let Some(k) = final_now {
                m.push(k, x);
            }
            m.done();
        }
        // A later `F`'s position `f − e` begins its `q` window now, with `c`
        // from its ring.
        let started = if r.e == 0 { Some((r.f, cf)) } else { self.started_now(r) };
        if r.array {
            self.open_values_tick(r, cf, qf);
        } else if r.tree {
            self.open_tree_tick(r, started, qf);
        } else if let Some(mut m) = self.state.get_mut(r.opens..).and_then(|w| Minima::open(w, r.open_cap())) {
            m.drop_below(r.open());
            m.raise(qf);
            if let Some((s, c)) = started {
                m.push(s, or(c, qf));
            }
            m.done();
        }
        if let Some(at) = r.pending {
            self.pending_tick(r, at, cf);
        }
        if let Some(mut m) =
            r.q_maxima.and_then(|at| self.state.get_mut(at..)).and_then(|w| Minima::open(w, r.open_cap()))
        {
            m.drop_below(r.open());
            m.push(r.f, not(qf));
            m.done();
        }
    }

    /// The open position whose `q` window begins at this frame, `f − e`
    /// (`e > 0`), and its `c` as the response sees it; `None` if it is not
    /// open (`e = d`: it is final now).
    #[inline(never)]
    fn started_now(&self, r: &Response) -> Option<(u64, f32)> {
        let s = r.f.checked_sub(r.e).filter(|&s| s >= r.open())?;
        let cs = self.rings().cursor_at(r.c_ring.0, r.c_ring.1, r.f);
        let c = f32::from_bits(self.state.get(cs.slot(s)).copied().unwrap_or(0));
        Some((s, r.seen(c)))
    }

    /// The values of the open positions ([`super::layout::ARRAY`]) moved
    /// on to frame `f`: every one raised to `q(f)` (the one final now's
    /// too, written over next), then `f`'s, `c(f) ∨ q(f)`, in its place.
    #[inline(always)]
    fn open_values_tick(&mut self, r: &Response, cf: f32, qf: f32) {
        let cap = r.open_cap();
        if let Some(values) = self.state.get_mut(r.opens..r.opens.saturating_add(cap)) {
            for v in values.iter_mut() {
                *v = or(f32::from_bits(*v), qf).to_bits();
            }
            if let Some(v) = values.get_mut(r.leaf) {
                *v = or(cf, qf).to_bits();
            }
        }
    }

    /// The tree of the open positions moved on to frame `f`: every value
    /// raised to `q(f)`, then the started position's set — `f`'s, or a later
    /// window's `f − e` (`f`'s leaf, the one final now's, is then `+∞`: it
    /// is pending).
    #[inline(always)]
    fn open_tree_tick(&mut self, r: &Response, started: Option<(u64, f32)>, qf: f32) {
        if let Some(mut tree) = self.state.get_mut(r.opens..).and_then(|w| RaiseTree::open(w, r.open_cap())) {
            tree.raise(qf);
            if r.e > 0 {
                tree.set(r.leaf, TOP);
            }
            if let Some((s, c)) = started {
                tree.set(r.open_leaf(s), or(c, qf));
            }
        }
    }

    /// A later window's pending positions (`f − e < s ≤ f`) moved on to
    /// frame `f` (the queues at `at`, [`super::layout::Layout`]): `f`'s `c` pushed on
    /// their minima (those that began their window dropped) or set in their
    /// tree (leaf `f mod e`, the one that began now's); and the holes, the
    /// positions with `c ≤ 0`, kept from the one final now on (it may have
    /// been a hole before this frame's `q`).
    #[inline(always)]
    fn pending_tick(&mut self, r: &Response, at: usize, cf: f32) {
        let e = r.e as usize;
        if r.tree {
            if let Some(mut tree) = self.state.get_mut(at..).and_then(|w| RaiseTree::open(w, e)) {
                tree.set((r.f % r.e.max(1)) as usize, cf);
            }
        } else if let Some(mut m) = self.state.get_mut(at..).and_then(|w| Minima::open(w, e + 1)) {
            m.drop_below(r.pending_from());
            m.push(r.f, cf);
            m.done();
        }
        if let Some(mut holes) = self.state.get_mut(r.holes..).and_then(|w| Positions::open(w, r.d as usize + 1)) {
            holes.drop_below(r.f.saturating_sub(r.d));
            if cf <= 0.0 {
                holes.push(r.f);
            }
            holes.done();
        }
    }
}
