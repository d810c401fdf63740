//! The interval pass's window sweep ([`super::early`]): all of a windowed
//! node's open times in one pass over its operands' bounds — van Herk /
//! Gil-Werman blocks in the scratch — for the nodes no closed spec keeps;
//! a future window over final values, or an until over operands wider than
//! their delay, only at the open times whose bounds the newest frame changes
//! ([`Monitor::lattice_sweep`], [`Monitor::until_sweep`]).

use super::Monitor;
use super::early::{Bound, Cursor, Rings, Stepper, WRITTEN, Written};
use crate::robustness::{and, or};
use crate::table::{NodeId, Op};
use crate::window::{Blocks, Monoid, Summary, Until};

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
        let (mut sp, mut sf) = (Stepper::new(psis), Stepper::new(phis));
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
                let rings = self.rings();
                let (q, p) = (
                    <f32 as Bound>::read_at(&rings, &psis, sp.index(to)),
                    <f32 as Bound>::read_at(&rings, &phis, sf.index(to)),
                );
                open = (
                    Until::combine(open.0, Summary { u: q.0, m: p.0 }),
                    Until::combine(open.1, Summary { u: q.1, m: p.1 }),
                );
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
