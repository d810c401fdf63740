//! A response's bounds at an open time ([`Monitor::response_bounds`]): the
//! `min` of its operand's bounds over the time's seen part, from the minima
//! of the final values, the open minima (or the raise tree) and a later
//! window's positions' `c`, or a fold of the open positions where the seen
//! part ends before the newest frame; then the unseen frames' range end.
//! The tick ([`super`]) reads them for each time it decides, and a
//! [`Monitor::interval`] query for any.

use super::Response;
use crate::monitor::Monitor;
use crate::monitor::minima;
use crate::monitor::raise_tree;
use crate::robustness::{BOTTOM, TOP, and, not, or};

impl Monitor<'_, '_> {
    /// The `min` of `lo_x` over the open positions `low ..= end` of a
    /// response that keeps a tree: the root's if they are all of them, else
    /// a range of the tree (two if it wraps).
    #[inline(always)]
    fn open_minimum(&self, r: &Response, low: u64, end: u64) -> f32 {
        let Some(w) = self.state.get(r.opens..) else { return TOP };
        if low == r.open() && end == r.f {
            return raise_tree::minimum_all(w);
        }
        let cap = r.open_cap();
        let (l, e) = (r.open_leaf(low), r.open_leaf(end));
        if l <= e {
            raise_tree::minimum(w, cap, l, e)
        } else {
            and(raise_tree::minimum(w, cap, l, cap - 1), raise_tree::minimum(w, cap, 0, e))
        }
    }

    /// The `min` of `lo_x` over the open positions `low ..= end` of a
    /// response that keeps their values ([`super::layout::ARRAY`]).
    #[inline(always)]
    fn open_values_minimum(&self, r: &Response, low: u64, end: u64) -> f32 {
        let Some(values) = self.state.get(r.opens..r.opens.saturating_add(r.open_cap())) else { return TOP };
        ring_minimum(values, r.open_leaf(end), (end - low) as usize)
    }

    /// The `min` of `x`'s final values at positions `from ..= k` (`k` the
    /// newest final one, `k − from` below the root's window) of a response
    /// that keeps them as values ([`super::layout::final_values`]).
    #[inline(always)]
    fn final_values_minimum(&self, r: &Response, from: u64, k: u64) -> f32 {
        let Some(values) = self.state.get(r.finals..r.finals.saturating_add(r.width())) else { return TOP };
        ring_minimum(values, r.final_leaf, (k - from) as usize)
    }

    /// The `min` of `c` over a later window's pending positions `low ..=
    /// end` (`f − e < low ≤ end ≤ f`) beside a raise tree: a range of their
    /// tree at `at` (two if it wraps; position `s` is leaf `s mod e`).
    #[inline(always)]
    fn pending_minimum(&self, r: &Response, at: usize, low: u64, end: u64) -> f32 {
        let Some(w) = self.state.get(at..) else { return TOP };
        let e = r.e.max(1);
        let (l, h) = ((low % e) as usize, (end % e) as usize);
        let cap = e as usize;
        if l <= h {
            raise_tree::minimum(w, cap, l, h)
        } else {
            and(raise_tree::minimum(w, cap, l, cap - 1), raise_tree::minimum(w, cap, 0, h))
        }
    }

    /// The root's bounds at open time `t`: the `min` of `x`'s over its seen
    /// part — the final part's from the minima of the final values, the
    /// open part's from the tree, the open minima or each position's
    /// `c ∨ max q[s, f]` ([`super::layout::FOLD_MAX`]), each `hi` there `lo ∨ range(q).hi`
    /// (the `min` of those is the `min`'s) — then `range(x).lo` if its
    /// window reaches past the newest frame (the sweep's
    /// [`crate::monitor::closed::Shape::with_unseen`]). As the response sees them: a
    /// dual's are the spec's through [`Response::given`].
    #[inline(always)]
    pub(super) fn response_bounds(&self, r: &Response, t: u64) -> (f32, f32) {
        let f = r.f;
        let open = r.open();
        let (from, end) = (t + r.a, (t + r.b).min(f));
        let mut acc = (TOP, TOP);
        if from < open {
            let v = if r.final_values {
                Some(self.final_values_minimum(r, from, open - 1))
            } else {
                self.state.get(r.finals..).and_then(|w| minima::minimum(w, r.width(), from))
            };
            if let Some(v) = v {
                acc = (v, v);
            }
        }
        let low = from.max(open);
        if low <= end && (r.tree || r.array || end == f) {
            let m = if r.array {
                self.open_values_minimum(r, low, end)
            } else if r.tree {
                // The started positions' (a pending one's leaf is `+∞`
                // there), and a later window's pending ones'.
                let pending = match r.pending {
                    Some(at) if end >= r.pending_from() => self.pending_minimum(r, at, low.max(r.pending_from()), end),
                    _ => TOP,
                };
                and(self.open_minimum(r, low, end), pending)
            } else {
                // A suffix of the open positions: the open minima's (those
                // whose `q` window has begun), and of a later `F` the
                // pending positions' `c`.
                let started =
                    self.state.get(r.opens..).and_then(|w| minima::minimum(w, r.open_cap(), low)).unwrap_or(TOP);
                let pending = r.pending.and_then(|at| self.state.get(at..));
                and(started, pending.and_then(|w| minima::minimum(w, r.e as usize + 1, low)).unwrap_or(TOP))
            };
            acc.0 = and(acc.0, m);
            // (Over an unbounded `q` each is `+∞`: nothing to fold.)
            if r.q_hi != TOP {
                acc.1 = and(acc.1, or(m, r.q_hi));
            }
        } else if low <= end {
            // `max q[s, f]` from the seen part's end down to its first open
            // position, from `max q(end, f]` (`end < f`): a long `F`'s
            // maxima's, a short one's walked from `q`'s ring.
            let rings = self.rings();
            let (cs, qs) = [r.c_ring, r.q_ring].map(|(at, cap)| rings.cursor_at(at, cap, f)).into();
            // Position `s`'s `q` window begins at `s + e`: a later window's
            // positions after `f − e` first, by `c` alone, then those whose
            // window has begun, each `c(s) ∨ max q[s + e, f]` from
            // `max q(end + e, f]` (`end + e` at most `f` there).
            let mut ci = cs.index(end);
            let mut s = end;
            let c_at = |ci: usize| r.seen(f32::from_bits(self.state.get(cs.slot_at(ci)).copied().unwrap_or(0)));
            while s + r.e > f {
                let c = c_at(ci);
                acc.0 = and(acc.0, c);
                if r.q_hi != TOP {
                    acc.1 = and(acc.1, or(c, r.q_hi));
                }
                if s == low {
                    return r.unseen(t, acc);
                }
                s -= 1;
                ci = cs.previous(ci);
            }
            let mut qi = qs.index(s + r.e);
            let mut q_max = match r.q_maxima {
                Some(at) => {
                    self.state.get(at..).and_then(|w| minima::minimum(w, r.open_cap(), s + r.e + 1)).map_or(BOTTOM, not)
                }
                None => {
                    let mut i = qs.index(f);
                    let mut q_max = BOTTOM;
                    for _ in (s + r.e)..f {
                        q_max = or(q_max, r.seen(f32::from_bits(self.state.get(qs.slot_at(i)).copied().unwrap_or(0))));
                        i = qs.previous(i);
                    }
                    q_max
                }
            };
            loop {
                let q = r.seen(f32::from_bits(self.state.get(qs.slot_at(qi)).copied().unwrap_or(0)));
                q_max = or(q_max, q);
                let c = c_at(ci);
                acc.0 = and(acc.0, or(c, q_max));
                if r.q_hi != TOP {
                    acc.1 = and(acc.1, or(c, or(q_max, r.q_hi)));
                }
                if s == low {
                    break;
                }
                s -= 1;
                ci = cs.previous(ci);
                qi = qs.previous(qi);
            }
        }
        r.unseen(t, acc)
    }
}

impl Response {
    /// `acc`, the `min` of a seen part's bounds, with the unseen frames'
    /// range end if time `t`'s window reaches past the newest frame.
    #[inline(always)]
    fn unseen(&self, t: u64, mut acc: (f32, f32)) -> (f32, f32) {
        if t + self.b > self.f {
            acc.0 = and(acc.0, self.x_lo);
        }
        acc
    }
}

/// The `min` of the `back + 1` values of the ring `values` that end at
/// slot `newest` (their bits): all of them in one fold, else one run of
/// the ring or two if it wraps.
#[inline(always)]
fn ring_minimum(values: &[u32], newest: usize, back: usize) -> f32 {
    let Some(last) = values.len().checked_sub(1) else { return TOP };
    let (newest, back) = (newest.min(last), back.min(last));
    if back == last {
        // In the ring's order: `min` is exact, any order gives its bits.
        minimum_of(values)
    } else if back <= newest {
        values.get(newest - back..=newest).map_or(TOP, minimum_of)
    } else {
        let start = newest + values.len() - back;
        and(values.get(start..).map_or(TOP, minimum_of), values.get(..=newest).map_or(TOP, minimum_of))
    }
}

/// The `min` of the values `run` (their bits), `+∞` if none.
#[inline(always)]
fn minimum_of(run: &[u32]) -> f32 {
    // Two chains, each a `min` every other value (half the latency of one).
    let mut pairs = run.chunks_exact(2);
    let (mut a, mut b) = (TOP, TOP);
    for pair in &mut pairs {
        if let &[x, y] = pair {
            (a, b) = (and(a, f32::from_bits(x)), and(b, f32::from_bits(y)));
        }
    }
    let rest = pairs.remainder().first().map_or(TOP, |&v| f32::from_bits(v));
    and(and(a, b), rest)
}
