//! The interval pass's window sweep ([`super::early`]): all of a windowed
//! node's open times in one pass over its operands' bounds — van Herk /
//! Gil-Werman blocks in the scratch — for the nodes no closed spec keeps.

use super::Monitor;
use super::early::{Bound, Cursor, Rings, Stepper};
use crate::table::{NodeId, Op};

/// What a windowed node's bounds fold over its window: the maximum (`F`,
/// `O`), the minimum (`G`, `H`), or the until/since summary (`U`, `S`) —
/// one zero-sized type each, so that a sweep is compiled for each and its
/// combines are the operations themselves.
pub(super) trait Fold {
    /// Bounds of an element in the scratch: `lo` and `hi`, or each one's `(u, m)`.
    const BOUNDS: usize;
    fn identity<B: Bound>() -> Elem<B>;
    /// `older ⊗ newer`, in time order (a window's fold over its times).
    fn combine<B: Bound>(older: Elem<B>, newer: Elem<B>) -> Elem<B>;
}

/// A window element for `lo` and `hi` at once: `(value, unused)` under
/// `max` and `min`, the summary `(u, m)` under until/since.
#[derive(Clone, Copy)]
pub(super) struct Elem<B> {
    lo: (B, B),
    hi: (B, B),
}

pub(super) struct MaxFold;
pub(super) struct MinFold;
pub(super) struct UntilFold;
pub(super) struct SinceFold;

/// `max` or `min` of `lo` and of `hi` (`F`, `O` / `G`, `H`).
macro_rules! lattice_fold {
    ($name:ident, $identity:ident, $combine:ident) => {
        impl Fold for $name {
            const BOUNDS: usize = 2;
            #[inline(always)]
            fn identity<B: Bound>() -> Elem<B> {
                Elem { lo: (B::$identity, B::TOP), hi: (B::$identity, B::TOP) }
            }
            #[inline(always)]
            fn combine<B: Bound>(o: Elem<B>, n: Elem<B>) -> Elem<B> {
                Elem { lo: (o.lo.0.$combine(n.lo.0), o.lo.1), hi: (o.hi.0.$combine(n.hi.0), o.hi.1) }
            }
        }
    };
}
lattice_fold!(MaxFold, BOTTOM, max);
lattice_fold!(MinFold, TOP, min);

/// The until/since summary of `lo` and of `hi`, as [`crate::window`]'s:
/// until `(u₁,m₁)·(u₂,m₂) = (max(u₁, min(m₁,u₂)), min(m₁,m₂))`, since
/// `(max(min(u₁,m₂), u₂), min(m₁,m₂))`; the identity has no witness yet and
/// φ over nothing.
macro_rules! summary_fold {
    ($name:ident, |$u1:ident, $m1:ident, $u2:ident, $m2:ident| $u:expr) => {
        impl Fold for $name {
            const BOUNDS: usize = 4;
            #[inline(always)]
            fn identity<B: Bound>() -> Elem<B> {
                Elem { lo: (B::BOTTOM, B::TOP), hi: (B::BOTTOM, B::TOP) }
            }
            #[inline(always)]
            fn combine<B: Bound>(o: Elem<B>, n: Elem<B>) -> Elem<B> {
                let one = |($u1, $m1): (B, B), ($u2, $m2): (B, B)| ($u, $m1.min($m2));
                Elem { lo: one(o.lo, n.lo), hi: one(o.hi, n.hi) }
            }
        }
    };
}
summary_fold!(UntilFold, |u1, m1, u2, m2| u1.max(m1.min(u2)));
summary_fold!(SinceFold, |u1, m1, u2, m2| u1.min(m2).max(u2));

impl<B: Bound> Elem<B> {
    /// From the scratch: `lo`, `hi`, then (until/since) `lo`'s and `hi`'s `m`.
    #[inline(always)]
    fn load<F: Fold>(words: &[u32]) -> Elem<B> {
        let at = |i: usize| B::load(words.get(i * B::WORDS..).unwrap_or(&[]));
        if F::BOUNDS == 2 {
            Elem { lo: (at(0), B::TOP), hi: (at(1), B::TOP) }
        } else {
            Elem { lo: (at(0), at(2)), hi: (at(1), at(3)) }
        }
    }
    #[inline(always)]
    fn store<F: Fold>(self, words: &mut [u32]) {
        let parts = [self.lo.0, self.hi.0, self.lo.1, self.hi.1];
        for (i, p) in parts.into_iter().take(F::BOUNDS).enumerate() {
            if let Some(w) = words.get_mut(i * B::WORDS..) {
                p.store(w);
            }
        }
    }
}

/// The aggregates of the windows `[i, min(i + w − 1, len − 1)]` over the
/// elements `value(0..len)`, for each window start `i < count`, left in
/// `scratch` (element `i` at `i × F::BOUNDS` bounds): van Herk and
/// Gil-Werman's blocks again (as [`crate::window`]), over one frame's
/// operand bounds. Blocks of `w` positions from 0: a backward pass stores
/// each position's suffix aggregate within its block, a forward pass
/// combines it with the running prefix of the next block up to the window's
/// end. Each element is read twice and combined twice: O(len) for all the
/// windows, where folding each window took O(len × w). With `AHEAD`,
/// positions are in time order; else newest first, so that `combine`
/// swaps its operands.
#[inline(always)]
fn sweep<B: Bound, F: Fold, const AHEAD: bool>(
    scratch: &mut [u32],
    len: usize,
    w: usize,
    count: usize,
    mut value: impl FnMut(usize) -> Elem<B>,
) {
    let words = F::BOUNDS * B::WORDS;
    let combine = |p: Elem<B>, q: Elem<B>| if AHEAD { F::combine(p, q) } else { F::combine(q, p) };
    let w = w.max(1);
    let mut acc = F::identity();
    // Position `i`'s offset in its block, counted down with `i`.
    let mut offset = len.saturating_sub(1) % w;
    for i in (0..len).rev() {
        let v = value(i);
        // A block ends after position `i` when `i + 1` starts the next one.
        acc = if offset == w - 1 || i + 1 == len { v } else { combine(v, acc) };
        if i < count
            && let Some(slot) = scratch.get_mut(i * words..)
        {
            acc.store::<F>(slot);
        }
        offset = if offset == 0 { w - 1 } else { offset - 1 };
    }
    let mut prefix = F::identity();
    let mut offset = 0;
    for i in 0..count.min(len) {
        if offset == 0 {
            prefix = F::identity();
        } else if i + w - 1 < len {
            prefix = combine(prefix, value(i + w - 1));
        }
        if let Some(slot) = scratch.get_mut(i * words..) {
            let suffix = Elem::<B>::load::<F>(slot);
            combine(suffix, prefix).store::<F>(slot);
        }
        offset = if offset + 1 == w { 0 } else { offset + 1 };
    }
}

impl Monitor<'_, '_> {
    /// [`Monitor::open_times`] for a node with a bounded window (its ring `own`): one sweep
    /// over the operand times its open windows cover (see [`sweep`]), then
    /// each open time's bounds from its window's aggregate and, for a window
    /// reaching past `f`, what the unseen frames may add. The same bounds,
    /// bit for bit, as folding each window: `min` and `max` over values
    /// without NaN or `−0.0` (and witnesses in one total order) give the same
    /// result in any bracketing.
    /// `F` is the window's fold, `AHEAD` its direction, `operands` the
    /// element's (`x` twice, or `ψ` then `φ`).
    pub(super) fn windowed<B: Bound, F: Fold, const AHEAD: bool>(
        &mut self,
        own: &Cursor,
        op: Op,
        operands: [NodeId; 2],
        window: crate::table::Window,
        first: u64,
        f: u64,
    ) {
        let table = self.plan.table;
        let (a, b) = (window.lo as u64, window.hi as u64);
        // Position `i` is time `origin + i` ahead, `origin − i` behind:
        // future windows from the first open time's start on, past windows
        // from the newest end back.
        let (len, origin) = if AHEAD {
            let start = first + a;
            (if start > f { 0 } else { (f - start + 1) as usize }, start)
        } else {
            match f.checked_sub(a) {
                Some(e) if e >= first.saturating_sub(b) => ((e - first.saturating_sub(b) + 1) as usize, e),
                _ => (0, 0),
            }
        };
        let open = (f + 1 - first) as usize;
        let count = open.min(len);
        let words = F::BOUNDS * B::WORDS;
        {
            let (head, scratch) = self.state.split_at_mut(self.layout.scratch.min(self.state.len()));
            let rings = Rings { table: &self.plan.table, state: head, layout: self.layout };
            // Each pass reads consecutive times: the slots are stepped.
            let mut cursors = operands.map(|x| Stepper::new(rings.operand(x, f)));
            let value = |i: usize| {
                let k = if AHEAD { origin + i as u64 } else { origin - i as u64 };
                let read = |s: &mut Stepper| {
                    let at = s.index(k);
                    B::read_at(&rings, s.cursor(), at)
                };
                let (l0, h0) = read(&mut cursors[0]);
                if F::BOUNDS == 2 {
                    Elem { lo: (l0, B::TOP), hi: (h0, B::TOP) }
                } else {
                    let (l1, h1) = read(&mut cursors[1]);
                    Elem { lo: (l0, l1), hi: (h0, h1) }
                }
            };
            sweep::<B, F, AHEAD>(scratch, len, window.width() as usize, count, value);
        }
        // Positions past `f` may be absent, or hold anything in the range:
        // a future window's operand range end, looked up once.
        let ahead = if AHEAD { super::closed::Window::of(op) } else { None };
        let unseen = ahead.map(|w| (w.shape, w.shape.range_end(&table, w.psi)));
        // The ring slot of each time written, stepped rather than divided for.
        let mut slot = own.index(if AHEAD { first } else { f });
        for j in 0..open {
            // Open time `t`'s window starts at position `j`.
            let t = if AHEAD { first + j as u64 } else { f - j as u64 };
            let e = if j < count {
                Elem::<B>::load::<F>(self.state.get(self.layout.scratch + j * words..).unwrap_or(&[]))
            } else {
                F::identity()
            };
            let (lo, hi) = match unseen {
                Some((shape, end)) if t + b > f => shape.with_unseen(e.lo.0, e.hi.0, e.hi.1, end),
                _ => (e.lo.0, e.hi.0),
            };
            B::write(self, own, slot, (lo, hi), t == f, false);
            slot = if AHEAD { own.next(slot) } else { own.previous(slot) };
        }
    }
}
