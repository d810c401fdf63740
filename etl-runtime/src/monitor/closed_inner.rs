//! The *implicit inner window* of a window over an open operand: in
//! `F[0,10] G[0,w] p` the operand `x = G[0,w] p` is itself a window over an
//! operand of delay 0, read by nothing but the root. The window sweep would
//! rewrite all `w` of its open times at every frame — a falling `p` lowers
//! every open `min p[k, f]` — so a frame cost O(w). Here `x` keeps no open
//! bounds at all: [`super::closed_nested`] asks this module for what it read
//! from `x`'s ring.
//!
//! An open time `k` of `x = W[a,b] y` (`f − b < k ≤ f`) has seen part
//! `y[k + a, f]` (none if `k + a > f`), whose fold is `S(k + a)`, the fold of
//! `y` over a suffix of the frames; its bounds are the sweep's
//! `with_unseen(S, S)` (`G`: `lo = min(S, range(y).lo)`, `hi = S`; `F`:
//! `lo = S`, `hi = max(S, range(y).hi)`). Their signs follow from two
//! positions of `y`:
//! - `k` is decided by meeting (`G`: `hi < 0`, `F`: `lo > 0`) exactly when
//!   its seen part holds a *hit* (`G`: `y < 0`, `F`: `y > 0`), that is
//!   `k + a ≤ L`, the last hit;
//! - it is decided the other way only if the range end agrees (`G`:
//!   `range(y).lo > 0`, `F`: `range(y).hi < 0`) and its seen part holds no
//!   *miss* (`G`: `y ≤ 0`, `F`: `y ≥ 0`): `k + a > M`, the last miss.
//!
//! So a frame's newly decided open times of `x` are a range (`y(f)` a hit:
//! those with `L_before < k + a ≤ f`) and, where the range end agrees, the
//! newest; the one final now was decided before if either rule held for it
//! a frame ago. Bounds are needed only by a verdict or a query: the fold of
//! `x`'s bounds over consecutive open times is `x`'s bound at one end of
//! them (`S` over nested suffixes: the union's fold, or the smallest's), and
//! `S(j)` comes from the extrema of `y` ([`super::extrema`]) — the same
//! element, so the same bits, as the sweep's fold.

use super::Monitor;
use super::closed::Shape;
use super::early::Bound;
use super::extrema::{self, Extrema};
use crate::MonitorTable;
use crate::table::{NodeId, Op, SpecId};

/// An inner window's words (after its root's extrema; and each window's of
/// an implicit combination, [`super::closed_combination`]): the last hit
/// and the last miss of `y`, each `1 + position` (`u64`s; 0: none yet),
/// then the extrema of `y`.
pub(super) const HIT: usize = 0;
pub(super) const MISS: usize = 2;
pub(super) const EXTREMA: usize = 4;

/// Node `x` (spec root `root`'s operand) as an implicit inner window:
/// `F[a,b] y` or `G[a,b] y` with `y` of delay 0, read by no node but the
/// root and the root of no spec.
pub(crate) fn implicit_inner(table: &MonitorTable<'_>, root: NodeId) -> Option<NodeId> {
    let (Op::Eventually { x, .. } | Op::Always { x, .. }) = table.node(root) else { return None };
    inner_window_of(table, root, x)
}

/// `x`, if it can be kept as an implicit inner window of `root` (a window's
/// or, [`super::closed_past`], a past window's operand): `F[a,b] y` or
/// `G[a,b] y` with a delay and `y` of delay 0, read by no node but `root`
/// and the root of no spec.
pub(super) fn inner_window_of(table: &MonitorTable<'_>, root: NodeId, x: NodeId) -> Option<NodeId> {
    let (Op::Eventually { x: y, .. } | Op::Always { x: y, .. }) = table.node(x) else { return None };
    (table.node_delay(y) == 0 && table.node_delay(x) > 0 && read_alone(table, x, root)).then_some(x)
}

/// Whether node `n` is read by no node but `reader` and is the root of no
/// spec: a closed spec rooted above it may keep it without its open bounds.
pub(super) fn read_alone(table: &MonitorTable<'_>, n: NodeId, reader: NodeId) -> bool {
    let only_reader = (0..table.node_count())
        .map(|i| NodeId(i as u32))
        .all(|m| m == reader || table.node(m).operands().all(|o| o != n));
    only_reader && (0..table.spec_count()).all(|s| table.spec_slot(SpecId(s as u32)).0 != n)
}

/// Words of the implicit inner window `x` ([`implicit_inner`]).
pub(crate) fn inner_words(table: &MonitorTable<'_>, x: NodeId) -> usize {
    match table.node(x) {
        Op::Eventually { window, .. } | Op::Always { window, .. } => window_words(window),
        _ => 0,
    }
}

/// Words of a window's state ([`HIT`], [`MISS`], [`EXTREMA`]).
pub(super) fn window_words(window: crate::table::Window) -> usize {
    EXTREMA + extrema::words(window_width(window), extrema::POSITION)
}

/// Entries of `y`'s extrema: the suffixes asked for start in
/// `(f − b + a, f]`.
pub(super) fn window_width(window: crate::table::Window) -> usize {
    (window.width() as usize).max(1)
}

/// A window's bounds at an open time `k` from `S(k + a)` (`s`; none if
/// `k + a > f`): the sweep's `with_unseen(S, S)`.
pub(super) fn window_bounds<B: Bound>(eventually: bool, s: Option<B>, range_end: f32) -> (B, B) {
    let s = s.unwrap_or(if eventually { B::BOTTOM } else { B::TOP });
    let shape = if eventually { Shape::Eventually } else { Shape::Always };
    shape.with_unseen(s, s, B::TOP, range_end)
}

/// An implicit inner window's signs after a frame: what deciding an open
/// time takes (small: every nested spec's frame carries it).
#[derive(Clone, Copy)]
pub(super) struct Inner {
    /// `F` (else `G`).
    pub(super) eventually: bool,
    /// Whether `y`'s range end alone decides the other way
    /// ([`Shape::range_end`]: `G` over values all above 0, `F` all below).
    pub(super) agrees: bool,
    pub(super) a: u64,
    /// `1 + ` the last hit and the last miss of `y` (0: none).
    pub(super) hit: u64,
    pub(super) miss: u64,
    /// Its words.
    pub(super) region: usize,
    /// `y`, the entries of its extrema ([`window_width`]), and the range end
    /// of `y` that `x`'s unseen frames take: decoded once per walk.
    pub(super) y: NodeId,
    pub(super) width: usize,
    pub(super) range_end: f32,
}

/// The last hit and miss of an inner window a frame before ([`Inner`]'s).
#[derive(Clone, Copy)]
pub(super) struct Before {
    hit: u64,
    miss: u64,
}

impl Inner {
    /// Whether open time `k` of `x` is decided by meeting (its seen part
    /// holds a hit), given the last hit.
    fn meets(&self, k: u64, hit: u64) -> bool {
        k + self.a < hit
    }
    /// Whether it is decided the other way, given the last miss.
    fn agreed(&self, k: u64, miss: u64) -> bool {
        self.agrees && k + self.a >= miss
    }

    /// Whether open time `k` is in `P` (`holds`: `lo > 0`) or `N` (`hi < 0`).
    pub(super) fn member(&self, k: u64, holds: bool) -> bool {
        // Meeting is `P` for `F`, `N` for `G`.
        if holds == self.eventually { self.meets(k, self.hit) } else { self.agreed(k, self.miss) }
    }

    /// Whether position `k` of `x`, final at this frame, was decided while
    /// open (at the frame before).
    pub(super) fn was_decided(&self, before: Before, k: u64) -> bool {
        self.meets(k, before.hit) || self.agreed(k, before.miss)
    }

    /// `x`'s open times from `lowest` on newly decided at frame `f` (`x` of
    /// delay `delay`), oldest first, each with whether it is in `P`: the
    /// range newly meeting, then the newest time if the range end decides it.
    pub(super) fn new_members(
        &self,
        before: Before,
        lowest: u64,
        f: u64,
        delay: u64,
    ) -> impl Iterator<Item = (u64, bool)> + use<> {
        let open = (f + 1).saturating_sub(delay);
        let meeting = if self.hit > before.hit {
            // `y(f)` is a hit: `k + a` in `(L_before, f]`.
            let from = before.hit.saturating_sub(self.a).max(open).max(lowest);
            from..f.checked_sub(self.a).map_or(0, |k| k + 1)
        } else {
            0..0
        };
        let newest = (f >= lowest && self.agreed(f, self.miss) && !self.meets(f, self.hit)).then_some(f);
        let holds = self.eventually;
        meeting.map(move |k| (k, holds)).chain(newest.map(move |k| (k, !holds)))
    }

    /// Which end of consecutive open times `[first, last]` the fold (`max`
    /// if `outer_max`, else `min`) of their bounds is at: `S` grows with `k`
    /// under `min` (a shorter suffix) and shrinks under `max`.
    pub(super) fn fold_end(&self, outer_max: bool, first: u64, last: u64) -> u64 {
        if outer_max == self.eventually { first } else { last }
    }
}

/// What `x = W[a,b] y` is: `F` (else `G`), `y`, its window.
fn decode(table: &MonitorTable<'_>, x: NodeId) -> Option<(bool, NodeId, crate::table::Window)> {
    match table.node(x) {
        Op::Eventually { x: y, window } => Some((true, y, window)),
        Op::Always { x: y, window } => Some((false, y, window)),
        _ => None,
    }
}

/// The range end of `y` that `x`'s unseen frames take ([`Shape::range_end`]).
pub(super) fn range_end(table: &MonitorTable<'_>, eventually: bool, y: NodeId) -> f32 {
    (if eventually { Shape::Eventually } else { Shape::Always }).range_end(table, y)
}

impl Monitor<'_, '_> {
    /// The implicit inner window `x` of a nested spec, its words at `region`.
    pub(super) fn inner(&self, x: NodeId, region: usize) -> Option<Inner> {
        let table = self.plan.table;
        let (eventually, y, window) = decode(&table, x)?;
        let end = range_end(&table, eventually, y);
        Some(Inner {
            eventually,
            agrees: if eventually { end < 0.0 } else { end > 0.0 },
            a: u64::from(window.lo),
            hit: self.closed_word(region + HIT),
            miss: self.closed_word(region + MISS),
            region,
            y,
            width: window_width(window),
            range_end: end,
        })
    }

    /// The extrema of an inner window's operand `y` after frame `f`.
    fn inner_extrema(&self, inner: &Inner, f: u64) -> Extrema {
        Extrema {
            region: inner.region + EXTREMA,
            width: inner.width,
            entry: extrema::POSITION,
            values: self.rings().operand(inner.y, f),
            max: inner.eventually,
        }
    }

    /// Frame `f`'s tick of an implicit inner window (of delay `delay`):
    /// `y(f)` a hit or a miss, and pushed on its extrema. Returns the last
    /// hit and miss of the frame before.
    pub(super) fn inner_tick(&mut self, inner: &mut Inner, f: u64, delay: u64) -> Before {
        let before = Before { hit: inner.hit, miss: inner.miss };
        let ys = self.inner_extrema(inner, f);
        // The suffixes asked for start at `x`'s open times plus `a`.
        let lowest = (f + 1).saturating_sub(delay) + inner.a;
        (inner.hit, inner.miss) = self.window_tick(&ys, inner.region, lowest, f, (inner.hit, inner.miss));
        before
    }

    /// Frame `f`'s tick of a window whose words are at `region` and whose
    /// operand's extrema are `ys` (`F` if `ys.max`), with last hit and miss
    /// `last`: `y(f)` a hit or a miss (its words written), then pushed on
    /// the extrema, the positions below `lowest` dropped. Returns the last
    /// hit and miss after the frame.
    pub(super) fn window_tick(
        &mut self,
        ys: &Extrema,
        region: usize,
        lowest: u64,
        f: u64,
        (mut hit, mut miss): (u64, u64),
    ) -> (u64, u64) {
        let (lo, hi) = <f32 as Bound>::read(&self.rings(), &ys.values, f);
        // No NaN: frames with one are refused.
        let (hits, misses) = if ys.max { (lo > 0.0, hi >= 0.0) } else { (hi < 0.0, lo <= 0.0) };
        if hits {
            hit = f + 1;
            self.set_closed_word(region + HIT, hit);
        }
        if misses {
            miss = f + 1;
            self.set_closed_word(region + MISS, miss);
        }
        if self.witnesses {
            self.extrema_tick::<crate::witness::Witnessed>(ys, lowest, Some(f));
        } else {
            self.extrema_tick::<f32>(ys, lowest, Some(f));
        }
        (hit, miss)
    }

    /// Bounds of an implicit inner window at its open time `k` after frame
    /// `f`: `with_unseen(S(k + a))`.
    pub(super) fn inner_bounds<B: Bound>(&self, inner: &Inner, k: u64, f: u64) -> (B, B) {
        let j = k + inner.a;
        let s = if j <= f { self.extremum::<B>(&self.inner_extrema(inner, f), j) } else { None };
        window_bounds(inner.eventually, s, inner.range_end)
    }
}
