//! The interval pass's window sweep ([`super::early`]): all of a windowed
//! node's open times in one pass over its operands' bounds — van Herk /
//! Gil-Werman blocks in the scratch — for the nodes no closed spec keeps;
//! a future window over final values, or an until over operands wider than
//! their delay, only at the open times whose bounds the newest frame changes
//! ([`Monitor::lattice_sweep`]; the until's in [`super::until_sweep`]).

use super::Monitor;
use super::early::{Bound, Cursor, Rings, Stepper};
use crate::robustness::{and, or};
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

/// The operand positions a windowed node's sweep reads at frame `f`, the
/// open times it writes being `first..=newest` (`newest` is `f` ahead: a
/// past window may write some of its open times alone).
struct Positions {
    /// Positions read: position `i` is time `origin + i` ahead, `origin − i`
    /// behind — future windows from the first open time's start on, past
    /// windows from the newest end back.
    len: usize,
    origin: u64,
    /// Open times, and how many of them have a window with a seen position
    /// (the first `count` of them, in the sweep's order).
    open: usize,
    count: usize,
}

impl Positions {
    #[inline(always)]
    fn of<const AHEAD: bool>(window: crate::table::Window, first: u64, newest: u64, f: u64) -> Positions {
        let (a, b) = (window.lo as u64, window.hi as u64);
        let (len, origin) = if AHEAD {
            let start = first + a;
            (if start > f { 0 } else { (f - start + 1) as usize }, start)
        } else {
            match newest.checked_sub(a) {
                Some(e) if e >= first.saturating_sub(b) => ((e - first.saturating_sub(b) + 1) as usize, e),
                _ => (0, 0),
            }
        };
        let open = (if AHEAD { f } else { newest } + 1).saturating_sub(first) as usize;
        Positions { len, origin, open, count: open.min(len) }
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
    /// element's (`x` twice, or `ψ` then `φ`); a past window writes its open
    /// times `first..=newest` alone (a future one all, `newest` is `f`).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn windowed<B: Bound, F: Fold, const AHEAD: bool>(
        &mut self,
        own: &Cursor,
        op: Op,
        operands: [NodeId; 2],
        window: crate::table::Window,
        first: u64,
        newest: u64,
        f: u64,
    ) {
        let table = self.plan.table;
        let b = window.hi as u64;
        let Positions { len, origin, open, count } = Positions::of::<AHEAD>(window, first, newest, f);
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
        let mut slot = own.index(if AHEAD { first } else { newest });
        for j in 0..open {
            // Open time `t`'s window starts at position `j`.
            let t = if AHEAD { first + j as u64 } else { newest - j as u64 };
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

    /// [`Monitor::windowed`] for `min` (`MAX = false`) or `max` over plain
    /// bounds: the same blocks, the same combines in the same order (so the
    /// same bits), over the ring words themselves — the operand's slots
    /// stepped in both passes, the results written to the node's ring as the
    /// forward pass makes them, no window element built or stored twice.
    /// The earliest open time it wrote (`first` but for the walk back from
    /// the newest time below: the slots before it are as they were). A past
    /// window writes its open times `first..=newest` alone (`newest` is `f`
    /// ahead).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn lattice_sweep<const MAX: bool, const AHEAD: bool>(
        &mut self,
        own: &Cursor,
        op: Op,
        x: NodeId,
        window: crate::table::Window,
        first: u64,
        newest: u64,
        f: u64,
    ) -> u64 {
        let combine = |p: f32, q: f32| if MAX { or(p, q) } else { and(p, q) };
        let identity = if MAX { <f32 as Bound>::BOTTOM } else { <f32 as Bound>::TOP };
        let b = window.hi as u64;
        let Positions { len, origin, open, count } = Positions::of::<AHEAD>(window, first, newest, f);
        let w = (window.width() as usize).max(1);
        let unseen = if AHEAD { super::closed::Window::of(op) } else { None }
            .map(|win| (win.shape, win.shape.range_end(&self.plan.table, win.psi)));
        let cx = self.rings().operand(x, f);
        let scratch_at = self.layout.scratch;
        let (head, scratch) = self.state.split_at_mut(scratch_at.min(self.state.len()));
        // Position `i` (time `origin ± i`) one slot on from position `i − 1`:
        // later in time ahead, earlier behind.
        let later = |i: usize| if AHEAD { cx.next(i) } else { cx.previous(i) };
        let earlier = |i: usize| if AHEAD { cx.previous(i) } else { cx.next(i) };
        let read = |head: &[u32], i: usize| match head.get(cx.slot_at(i)..cx.slot_at(i) + 2) {
            Some(&[lo, hi]) => (f32::from_bits(lo), f32::from_bits(hi)),
            _ => (0.0, 0.0),
        };
        let with_unseen = |acc: (f32, f32)| match unseen {
            Some((shape, end)) => shape.with_unseen(acc.0, acc.1, <f32 as Bound>::TOP, end),
            None => acc,
        };
        // Every open window reaching past `f` (the operand has no open times
        // of its own): each is the suffix `[t + a, f]`, last frame's suffix
        // and `x(f)`. So each open time's bounds are last frame's combined
        // with `x(f)` (`min` and `max` over values without NaN or `−0.0` are
        // the same bits in any bracketing; the range end that `with_unseen`
        // took is combined the same way), and they change only where `x(f)`
        // beats them: the newest times with a seen value, down to the first
        // that does not change (older ones folded more, so none of them
        // changes). A slot not written keeps its flags, so the walk goes on
        // over last frame's newly decided ones to clear them: one range,
        // ending at the newest time that had a seen value, and the time that
        // opened last frame.
        //
        // Only if the operand's values are final (in the first frames,
        // before the node's delay, the windows of a node over an operand
        // with open times reach past `f` too, and that operand's bounds
        // change), and every open time has a slot of its own (a ring may
        // hold fewer times than the node has open, as many as its readers
        // read): otherwise the one pass back below.
        let final_operand = self.plan.table.node_delay(x) == 0;
        if AHEAD && first + b > f && final_operand && (f - first) < own.capacity() as u64 {
            let a = u64::from(window.lo);
            let v = read(head, cx.index(f));
            let write = |head: &mut [u32], t: u64, bounds: (f32, f32), fresh: bool| {
                let at = own.slot_at(own.index(t));
                let slot = head.get_mut(at..at + 3).and_then(|s| <&mut [u32; 3]>::try_from(s).ok());
                if let Some(slot) = slot {
                    super::early::write_slot(slot, bounds.0, bounds.1, fresh, false);
                }
            };
            // Without a seen value: the newest opens, the one before keeps its bounds.
            let opening = with_unseen((identity, identity));
            let mut written = f;
            for t in (first..f + 1).rev().take_while(|&t| t + a > f).take(2) {
                write(head, t, opening, t == f);
                written = t;
            }
            // The newest with a seen value: `x(f)` alone.
            let Some(newest) = f.checked_sub(a).filter(|&t| t >= first) else { return written };
            write(head, newest, with_unseen((combine(v.0, identity), combine(v.1, identity))), newest == f);
            written = newest;
            let mut own_slot = own.index(newest);
            for _ in first..newest {
                own_slot = own.previous(own_slot);
                let at = own.slot_at(own_slot);
                let Some(slot) = head.get_mut(at..at + 3).and_then(|s| <&mut [u32; 3]>::try_from(s).ok()) else {
                    break;
                };
                let (lo, hi) = (f32::from_bits(slot[0]), f32::from_bits(slot[1]));
                let (new_lo, new_hi) = (combine(lo, v.0), combine(hi, v.1));
                let changed = new_lo.to_bits() != slot[0] || new_hi.to_bits() != slot[1];
                if !changed && slot[2] & super::early::NEW == 0 {
                    break;
                }
                super::early::write_slot(slot, new_lo, new_hi, false, false);
                written -= 1;
            }
            return written;
        }
        if AHEAD && first + b > f {
            let a = u64::from(window.lo);
            let (mut acc, mut slot, mut own_slot) = ((identity, identity), cx.index(f), own.index(f));
            for t in (first..f + 1).rev() {
                if t + a <= f {
                    let v = read(head, slot);
                    acc = (combine(v.0, acc.0), combine(v.1, acc.1));
                    slot = cx.previous(slot);
                }
                let at = own.slot_at(own_slot);
                if let Some(slot) = head.get_mut(at..at + 3).and_then(|s| <&mut [u32; 3]>::try_from(s).ok()) {
                    let (lo, hi) = with_unseen(acc);
                    super::early::write_slot(slot, lo, hi, t == f, false);
                }
                own_slot = own.previous(own_slot);
            }
            return first;
        }
        // Backward: each position's fold to the end of its block, kept for
        // the first `count` positions (`lo`, `hi` words in the scratch).
        if len > 0 {
            let mut slot = cx.index(if AHEAD { origin + (len as u64 - 1) } else { origin - (len as u64 - 1) });
            let mut offset = (len - 1) % w;
            let mut acc = (identity, identity);
            for i in (0..len).rev() {
                let v = read(head, slot);
                acc = if offset == w - 1 || i + 1 == len {
                    v
                } else if AHEAD {
                    (combine(v.0, acc.0), combine(v.1, acc.1))
                } else {
                    (combine(acc.0, v.0), combine(acc.1, v.1))
                };
                if let Some([l, h]) = scratch.get_mut(2 * i..2 * i + 2) {
                    (*l, *h) = (acc.0.to_bits(), acc.1.to_bits());
                }
                offset = if offset == 0 { w - 1 } else { offset - 1 };
                slot = earlier(slot);
            }
        }
        // Forward: the running prefix of the next block up to each window's
        // end, combined with the suffix, is the window's fold; then what the
        // unseen frames may add, written to the node's ring.
        let mut prefix = (identity, identity);
        let mut ahead_slot = cx.index(if AHEAD { origin + (w as u64 - 1) } else { origin.wrapping_sub(w as u64 - 1) });
        let mut own_slot = own.index(if AHEAD { first } else { newest });
        let mut offset = 0;
        for j in 0..open {
            let t = if AHEAD { first + j as u64 } else { newest - j as u64 };
            let e = if j < count {
                if offset == 0 {
                    prefix = (identity, identity);
                } else if j + w - 1 < len {
                    let v = read(head, ahead_slot);
                    prefix = if AHEAD {
                        (combine(prefix.0, v.0), combine(prefix.1, v.1))
                    } else {
                        (combine(v.0, prefix.0), combine(v.1, prefix.1))
                    };
                }
                let s = match scratch.get(2 * j..2 * j + 2) {
                    Some(&[l, h]) => (f32::from_bits(l), f32::from_bits(h)),
                    _ => (identity, identity),
                };
                if AHEAD {
                    (combine(s.0, prefix.0), combine(s.1, prefix.1))
                } else {
                    (combine(prefix.0, s.0), combine(prefix.1, s.1))
                }
            } else {
                (identity, identity)
            };
            offset = if offset + 1 == w { 0 } else { offset + 1 };
            ahead_slot = later(ahead_slot);
            let (lo, hi) = match unseen {
                Some((shape, end)) if t + b > f => shape.with_unseen(e.0, e.1, <f32 as Bound>::TOP, end),
                _ => e,
            };
            let at = own.slot_at(own_slot);
            if let Some(slot) = head.get_mut(at..at + 3).and_then(|s| <&mut [u32; 3]>::try_from(s).ok()) {
                super::early::write_slot(slot, lo, hi, t == f, false);
            }
            own_slot = if AHEAD { own.next(own_slot) } else { own.previous(own_slot) };
        }
        first
    }
}
