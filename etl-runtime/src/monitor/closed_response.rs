//! Early verdicts of a *response*, `G[a,b] (c ∨ F[0,d] q)` with `c` and `q`
//! of delay 0 — `G[0,30] (p → F[0,10] q)` — without witnesses.
//!
//! Its state is a nested spec's ([`super::closed_nested`]: the root's
//! ring flags, the span of this frame's decisions; its region after the
//! closed states holds minima instead of extrema), and its verdicts are
//! the nested pass's, bit for bit. But
//! the operand `x = c ∨ F[0,d] q` keeps no open bounds: the window sweep
//! would rewrite `F`'s and `x`'s open times at every frame, and the nested
//! tick would scan them for new signs. Here both follow from four
//! positions. At an open position `s` (`f − d < s ≤ f`) the sweep's bounds
//! are `lo_x(s) = c(s) ∨ max q[s, f]` and `hi_x(s) = c(s) ∨ max(max q[s, f],
//! range(q).hi)`, so
//! - `s` is in `P` (`lo_x > 0`) exactly when `c(s) > 0` or the last `q > 0`
//!   is at or after `s`;
//! - `s` is never in `N` (`hi_x < 0`): [`response_of`] asks
//!   `range(q).hi ≥ 0`. The members of `N` are the final positions with
//!   `x < 0`, one a frame, in time order.
//!
//! A position that is not in `P` is a *hole*. The holes are the final
//! positions with `x ≤ 0` and the open ones after the last `q > 0` with
//! `c ≤ 0`; so the newest hole before the newest frame is the newest final
//! one or the newest `c ≤ 0`, whichever is newer and still a hole. `G`'s open
//! time `t` (seen part `[t + a, min(t + b, f)]`) is violated once its seen
//! part meets `N`, and satisfied once its window is wholly seen and has no
//! hole (the range of `x` ends at or below 0: [`response_of`] asks it, so
//! the unseen frames never agree). At a frame:
//! - a new member `k` of `N` (the position final now, if its value is
//!   below 0) decides the open times whose seen part holds it, but for
//!   those that hold the member before, which it decided;
//! - `q(f) > 0` puts every open position in `P`: the run of `P` is then
//!   from the newest final hole to `f`, and the times newly satisfied are
//!   those whose window lies in it and reaches a position that may have
//!   been a hole, after the last `q > 0` (as many as the frames since it);
//! - else the newest position in `P` completes `t = f − b` only, if no hole
//!   is in its window.
//!
//! A verdict's bounds fold its seen part — the sweep's combines of the
//! same values, so the same bits — then the unseen frames' range end. The
//! final part's `min` is a bisection of the minima of `x`'s final values
//! ([`super::minima`]). The open part's is the `min` of the open
//! positions' `lo_x` — each `c(s) ∨ q(s)` as it opens, raised to `q(f)` at
//! every frame, so `c(s) ∨ max q[s, f]` — and its `hi` that
//! `min ∨ range(q).hi`:
//! - with `F[0,d]` and `d` at most [`ARRAY_MAX`](layout::ARRAY_MAX), the
//!   values themselves, a ring of `d`, all raised at every frame (a
//!   vector `max`, no branch) and a seen part's `min` a fold of its
//!   positions' (at most `d`), whether it reaches the newest frame or
//!   ends before: no queue's pops, no walk of `c`'s and `q`'s rings
//!   (`G[0,30](p → F[0,10] q)` 1672 → 1625 instructions a frame);
//! - with both `d` and the root's window past [`FOLD_MAX`](layout::FOLD_MAX), a range `min`
//!   of a raise tree ([`super::raise_tree`]): O(log d) whether the seen
//!   part reaches the newest frame or ends before it;
//! - else a bisection of minima of `lo_x` if the seen part reaches the
//!   newest frame, and if it ends before, a fold of its positions (at most
//!   `min(d, b − a + 1)`, so `FOLD_MAX`: cheaper than the tree's paths at
//!   that size) from `c`'s and `q`'s rings from `max q(end, f]` — a
//!   bisection of the maxima of `q` if `F` is long ([`LONG`](layout::LONG)), else walked
//!   from `q`'s ring.
//!
//! A [`Monitor::interval`] query reads the same. Witnessed verdicts keep the
//! nested pass.
//!
//! A *later* window, `F[e,d] q` with `0 < e ≤ d` ("`q` within `e` to `d`
//! frames"): an open position `s` after `f − e` is *pending*, it has seen
//! no `q` of its window, so `lo_x(s) = c(s)` — in `P` exactly when
//! `c(s) > 0`, a hole otherwise. The pending positions' `c` are minima of
//! their own (`e + 1` entries, not raised), or beside a raise tree a tree
//! of their own without raises (`e` leaves: its ranges may end before the
//! newest frame); a position enters the open minima (or sets its leaf of
//! the raise tree, `+∞` while pending) as its window begins, at frame
//! `s + e`, with `c(s) ∨ q(f)`, and is raised from then on. A `q(f) > 0`
//! puts in `P` the positions whose window has begun (those after the last
//! `q > 0`, less `e`, are new there); the windows it satisfies are the one
//! wholly seen now, if it holds no pending hole, and those that hold a hole
//! new in `P` and end before the first pending one: a run, found from the
//! holes (the positions with `c ≤ 0` from the one final now on, in a ring
//! of [`positions`]), not by looking at every window that reaches a pending
//! position (there are `e` of them). A fold's position `s` takes
//! `max q[s + e, f]`. The tick is made for each kind, so the commonest,
//! `e = 0`, carries none of it ([`ClosedKind::Response`]).
//!
//! Its *dual*, `F[a,b] (c ∧ G[0,d] q)` — reach and stay: "within `b`, `c`
//! and then `q` for `d` frames" — is the negation of the response
//! `G[a,b] (¬c ∨ F[0,d] ¬q)`, and runs as that response over the negated
//! values of `c`, `q` and `x` (`0 − v`, [`not`]: exact, and never `−0`),
//! its bounds negated and swapped back as they are given out
//! ([`Parts::dual`]). Negation reverses the order of the values without
//! rounding, so every `min` of the negated values is the negated `max` of
//! the values, bit for bit: the nested pass's bounds. The closed pass runs
//! each kind its own tick ([`ClosedKind::Response`]): a response pays nothing for
//! its dual.

use super::Monitor;
use super::closed::KIND;
use super::closed_kind::ClosedKind;
use super::closed_nested::{DELAY, EXTREMA, NESTED_WORDS, RANGE_END, SPAN_END, SPAN_FIRST, WINDOW_HI, WINDOW_LO, X};
use super::early::{Bound, Cursor, DECIDED, FLAGS, NEW};
use super::positions;
use super::raise_tree::RaiseTree;
use crate::MonitorTable;
use crate::robustness::not;
use crate::table::{NodeId, Op, SpecId};

mod bounds;
mod layout;
mod minima_tick;

pub(crate) use layout::minima_words;
use layout::{ARRAY, SHORT, TREE, final_values, keeps_tree, layout, opens_of, root_width};

/// The kind of a response of `parts`: a dual, `F[a,b] (c ∧ G[0,d] q)`
/// ([`Parts::dual`]), and either with a later window, `F[e,d]` or `G[e,d]`
/// with `e > 0` ([`Parts::e`]), are kinds of their own.
fn kind_of(parts: &Parts) -> ClosedKind {
    ClosedKind::response(parts.dual, parts.e > 0)
}

/// A response's words after a nested spec's ([`NESTED_WORDS`], whose
/// parameters, span and extrema it shares): `c`, `q`, `F`'s delay `d`,
/// `range(q).hi`, then `1 +` four positions (`u64`s; 0: none yet) — the
/// last `q > 0`, the newest final hole (`x ≤ 0`), the newest member of `N`
/// (`x < 0`), the newest `c ≤ 0`.
const C: usize = NESTED_WORDS;
const Q: usize = C + 1;
const D: usize = Q + 1;
const Q_HI: usize = D + 1;
const LAST_Q: usize = Q_HI + 1;
const LAST_HOLE: usize = LAST_Q + 2;
const LAST_N: usize = LAST_HOLE + 2;
const LAST_C: usize = LAST_N + 2;
/// The rings it reads, each its offset and capacity: the root's (its
/// flags and decided bounds), `c`'s and `q`'s (their values, for a fold).
const RINGS: usize = LAST_C + 2;
/// The raise tree's leaf (or [`ARRAY`]'s value) of the newest frame's
/// position (stepped a frame, not `f mod d`), if it keeps one
/// ([`FOLD_MAX`](layout::FOLD_MAX)).
const OPEN_LEAF: usize = RINGS + 6;
/// How it keeps its open positions: [`SHORT`], [`LONG`](layout::LONG), [`TREE`] or [`ARRAY`].
const OPENS: usize = OPEN_LEAF + 1;
/// The root ring's index of this frame's span's first time (its verdicts
/// find their slots from it, without the ring's `f mod cap`).
const SPAN_SLOT: usize = OPENS + 1;
/// `F`'s first offset `e` (`F[e,d] q`; 0 in the commonest response).
const E: usize = SPAN_SLOT + 1;

/// The slot of the newest final position in the ring of final values,
/// stepped as each comes, if it keeps one ([`layout::final_values`]).
const FINAL_LEAF: usize = E + 1;

const RESPONSE_WORDS: usize = FINAL_LEAF + 1;
const _: () = assert!(RESPONSE_WORDS <= super::closed::CLOSED_WORDS, "a response's words fit a closed spec's");

/// A response's nodes: `x = c ∨ F[0,d] q`, its `F`, `c` and `q` (bases of
/// delay 0), and `d`; or those of its dual.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Parts {
    pub(crate) x: NodeId,
    pub(crate) window: NodeId,
    pub(crate) c: NodeId,
    pub(crate) q: NodeId,
    pub(crate) d: u32,
    /// `F`'s first offset, `F[e,d] q` (`e ≤ d`): "`q` within `e` to `d`
    /// frames".
    pub(crate) e: u32,
    /// A *dual* response, `F[a,b] (c ∧ G[0,d] q)` — reach and stay, "some
    /// time soon `c`, then `q` for `d`": the negation of the response
    /// `G[a,b] (¬c ∨ F[0,d] ¬q)`. It runs as that response over the
    /// negated values (`0 − v`: exact, and never `−0`), its bounds negated
    /// and swapped back: `min`, `max` and negation only, so the same bits.
    pub(crate) dual: bool,
}

/// Spec root `root` as a response, if it is one: `G[a,b] x` with
/// `x = c ∨ F[0,d] q` (either order; `c` through its delay line), `c` and
/// `q` of delay 0 with rings that hold `x`'s open positions, `range(q).hi ≥
/// 0` (so `x` is never below 0 while open), `x` read by the root alone and `F` by `x` alone, neither a
/// spec's root, and `range(x).lo ≤ 0` (else every time holds as it opens:
/// the nested pass's rule). `F` may start later, `F[e,d] q`. Or as a dual,
/// `F[a,b] (c ∧ G[e,d] q)` with the same conditions on the negated ranges
/// (`range(q).lo ≤ 0`, `range(x).hi ≥ 0`). Whatever `d`: with witnesses, a long one is an
/// implicit combination ([`super::closed_nested::implicit_operand`]), a
/// short one swept.
pub(crate) fn response_of(table: &MonitorTable<'_>, root: NodeId) -> Option<Parts> {
    let (x, dual) = match table.node(root) {
        Op::Always { x, .. } => (x, false),
        Op::Eventually { x, .. } => (x, true),
        _ => return None,
    };
    let (left, right) = match (table.node(x), dual) {
        (Op::Or { x, y }, false) | (Op::And { x, y }, true) => (x, y),
        _ => return None,
    };
    let window_of = |n: NodeId| match (table.node(n), dual) {
        (Op::Eventually { x: q, window }, false) | (Op::Always { x: q, window }, true) if table.node_delay(q) == 0 => {
            Some((q, window.lo, window.hi))
        }
        _ => None,
    };
    // The ranges the response sees: a dual's negated.
    let range = |n: NodeId| {
        let r = table.node_range(n);
        if dual { (not(r.hi), not(r.lo)) } else { (r.lo, r.hi) }
    };
    let (window, (q, e, d), c) = match (window_of(left), window_of(right)) {
        (Some(w), _) => (left, w, table.base(right)),
        (None, Some(w)) => (right, w, table.base(left)),
        (None, None) => return None,
    };
    // `x`'s open positions (of `q`, the seen frames of their windows).
    let holds = |n: NodeId, times: u32| table.node_record_of(n).is_some_and(|r| r.ring_capacity() >= times as usize);
    let fits = d > 0
        && table.node_delay(c) == 0
        && table.node_delay(x) == d
        && table.node_delay(window) == d
        && holds(c, d)
        && holds(q, d - e.min(d))
        && range(q).1 >= 0.0
        && super::closed_inner::read_alone(table, x, root)
        && super::closed_inner::read_alone(table, window, x)
        && range(x).0 <= 0.0;
    fits.then_some(Parts { x, window, c, q, d, e, dual })
}

/// The response spec root `root` runs as, if any: without witnesses. With
/// them it is a nested spec, whose pass reads `x`'s and `F`'s rings; without,
/// neither ring is read ([`super::final_rings`] leaves them out).
pub(crate) fn running_response(table: &MonitorTable<'_>, root: NodeId, witnesses: bool) -> Option<Parts> {
    if witnesses { None } else { response_of(table, root) }
}

/// Whether the ring of node `n` is read by the response spec root `root`
/// runs as (without witnesses) and nothing else: its `c` or `q` when it
/// keeps its open positions as values ([`ARRAY`]: only the minima's folds
/// and a later window's started positions read those rings), each read
/// by the response alone — `q` by its `F`, `c` by `x` through its delay
/// lines — and no spec's root. The frame then writes neither
/// ([`super::final_rings`]).
pub(crate) fn reads_ring_alone(table: &MonitorTable<'_>, root: NodeId, witnesses: bool, n: NodeId) -> bool {
    let Some(parts) = running_response(table, root, witnesses) else { return false };
    let Some(width) = root_width(table, root) else { return false };
    if opens_of(parts.d, parts.e, width) != ARRAY {
        return false;
    }
    let alone = super::closed_inner::read_alone;
    if n == parts.q {
        return alone(table, parts.q, parts.window);
    }
    if n != parts.c {
        return false;
    }
    // From `x` down to `c`: `x`'s operand other than `F`, then each delay
    // line's, every one read by the one above alone.
    let (Op::Or { x: left, y: right } | Op::And { x: left, y: right }) = table.node(parts.x) else { return false };
    let (mut reader, mut at) = (parts.x, if left == parts.window { right } else { left });
    loop {
        if !alone(table, at, reader) {
            return false;
        }
        if at == parts.c {
            return true;
        }
        match table.node_record_of(at) {
            Some(r) if r.is_delay() => (reader, at) = (at, r.x()),
            _ => return false,
        }
    }
}

/// A response at a frame: its parameters and the rings it reads.
struct Response {
    a: u64,
    b: u64,
    d: u64,
    /// `F`'s first offset (`F[e,d]`): the open positions after `f − e` have
    /// no `q` seen yet, their `lo_x` is `c`.
    e: u64,
    /// The spec's delay, `b + d`.
    delay: u64,
    /// `range(x).lo` (the unseen frames' end) and `range(q).hi`.
    x_lo: f32,
    q_hi: f32,
    x: NodeId,
    c: NodeId,
    q: NodeId,
    f: u64,
    /// The root's ring (its flags), and where `c`'s and `q`'s are (offset
    /// and capacity: their cursors are made only to fold a seen part).
    own: Cursor,
    c_ring: (usize, u64),
    q_ring: (usize, u64),
    /// `1 +` its four positions ([`LAST_Q`] …), and last frame's span.
    positions: [u64; 4],
    spans: [u64; 2],
    /// Where the minima of `x`'s final values (`b − a + 1` entries, or the
    /// values themselves, [`layout::final_values`]) are,
    /// and those of its open positions (`d + 1`), their raise tree or their
    /// values.
    finals: usize,
    opens: usize,
    /// Whether it keeps the tree ([`FOLD_MAX`](layout::FOLD_MAX)) or the
    /// values ([`ARRAY`]), and the leaf (or value) of `f`.
    tree: bool,
    array: bool,
    leaf: usize,
    /// Whether it keeps its final values as values ([`layout::final_values`]),
    /// and the slot of the newest final position there.
    final_values: bool,
    final_leaf: usize,
    /// Where the maxima of `q` over the open positions are, if `F` is long:
    /// the minima of `−q` (`d + 1` entries; `0 − q` and back is `q`, bit
    /// for bit).
    q_maxima: Option<usize>,
    /// Where a later window's pending positions' `c` are (minima, or a tree
    /// beside a raise tree), and the ring of the holes ([`Layout`](layout::Layout)).
    pending: Option<usize>,
    holes: usize,
    /// A dual ([`Parts::dual`]): every value read is negated, and the
    /// bounds given out ([`Response::given`]).
    dual: bool,
}

impl Response {
    /// Entries of the final values' minima: the root's window.
    fn width(&self) -> usize {
        (self.b.saturating_sub(self.a) + 1) as usize
    }
    /// Entries of the open minima (`d + 1`: a push precedes the drop of the
    /// one final now), or leaves of the tree (values of [`ARRAY`]): the
    /// open positions, `f − d < s ≤ f`.
    fn open_cap(&self) -> usize {
        if self.tree || self.array { (self.d as usize).max(1) } else { self.d as usize + 1 }
    }
    /// The first open position.
    fn open(&self) -> u64 {
        (self.f + 1).saturating_sub(self.d)
    }
    /// The raise tree's leaf (or [`ARRAY`]'s value) of open position `s`
    /// (`f − d < s ≤ f`): `f`'s is `leaf` (below `d`: stepped so), `s` is
    /// `f − s` leaves before it.
    fn open_leaf(&self, s: u64) -> usize {
        let cap = self.open_cap();
        let newest = self.leaf.min(cap - 1);
        let back = (self.f - s) as usize;
        if back <= newest { newest - back } else { newest + cap - back }
    }
    /// The first open position whose `q` window has not begun (`f + 1` if
    /// `e = 0`: none).
    fn pending_from(&self) -> u64 {
        (self.f + 1).saturating_sub(self.e)
    }
    /// A value of `c`, `q` or `x` as the response sees it: a dual's negated.
    #[inline(always)]
    fn seen(&self, v: f32) -> f32 {
        if self.dual { not(v) } else { v }
    }
    /// Bounds the response found, as the spec's: a dual's negated and swapped.
    #[inline(always)]
    fn given(&self, (lo, hi): (f32, f32)) -> (f32, f32) {
        if self.dual { (not(hi), not(lo)) } else { (lo, hi) }
    }
}

impl Monitor<'_, '_> {
    /// Makes the nested spec at `base` (written by `init_nested`) a response
    /// of `parts` ([`response_of`]); its positions start at none.
    pub(super) fn init_response(&mut self, s: usize, base: usize, parts: Parts) {
        let table = self.plan.table;
        // `range(q).hi` as the response sees it (a dual's `q` negated).
        let q_range = table.node_range(parts.q);
        let q_hi = if parts.dual { not(q_range.lo) } else { q_range.hi };
        let (root, _) = table.spec_slot(SpecId(s as u32));
        let width = root_width(&table, root);
        let ring =
            |n: NodeId| table.node_record_of(n).map_or((0, 0), |r| (r.ring_offset() as u32, r.ring_capacity() as u32));
        let [(r0, r1), (r2, r3), (r4, r5)] = [root, parts.c, parts.q].map(ring);
        let words = [
            (KIND, kind_of(&parts).word()),
            (C, parts.c.0),
            (Q, parts.q.0),
            (D, parts.d),
            (E, parts.e),
            (Q_HI, q_hi.to_bits()),
            // The first frame steps it to leaf 0, the first final position to slot 0.
            (OPEN_LEAF, parts.d.max(1) - 1),
            (FINAL_LEAF, width.map_or(0, |w| w.max(1) as u32 - 1)),
            (OPENS, width.map_or(SHORT, |w| opens_of(parts.d, parts.e, w))),
        ];
        let rings = [r0, r1, r2, r3, r4, r5].into_iter().enumerate().map(|(i, w)| (RINGS + i, w));
        for (at, word) in words.into_iter().chain(rings) {
            if let Some(w) = self.state.get_mut(base + at) {
                *w = word;
            }
        }
        // Its minima start empty, its tree with no value set (an implicit
        // combination's program, for the witnessed pass, may have been
        // written there).
        let region = usize::try_from(self.closed_word(base + EXTREMA)).unwrap_or(usize::MAX);
        let words = minima_words(&table, root);
        if let Some(w) = self.state.get_mut(region..region.saturating_add(words)) {
            w.fill(0);
        }
        let Some(width) = width.filter(|&width| keeps_tree(parts.d, width)) else { return };
        let at = layout(width as usize, parts.d as usize, parts.e as usize, TREE);
        // The open positions' tree, and a later window's pending positions'.
        let trees = [(Some(at.opens), parts.d as usize), (at.pending, parts.e as usize)];
        for (offset, cap) in trees {
            if let Some(mut tree) = offset
                .and_then(|offset| self.state.get_mut(region.saturating_add(offset)..))
                .and_then(|w| RaiseTree::open(w, cap))
            {
                tree.clear();
            }
        }
    }

    /// The response whose state is at `base`, after frame `f`; `dual`: it is
    /// a dual, `later`: its window starts later ([`ClosedKind::Response`]; constants
    /// where a tick is made for each kind).
    #[inline(always)]
    fn response(&self, base: usize, f: u64, dual: bool, later: bool) -> Option<Response> {
        // Its words read once, as one array (no bounds check a word).
        let w: &[u32; RESPONSE_WORDS] = self.state.get(base..base + RESPONSE_WORDS)?.try_into().ok()?;
        let rings = self.rings();
        let ring = |i: usize| (w[RINGS + 2 * i] as usize, u64::from(w[RINGS + 2 * i + 1]));
        let long = |at: usize| u64::from(w[at]) | (u64::from(w[at + 1]) << 32);
        let (a, b) = (u64::from(w[WINDOW_LO]), u64::from(w[WINDOW_HI]));
        let extrema = w[EXTREMA] as usize;
        let e = if later { u64::from(w[E]) } else { 0 };
        let at = layout((b.saturating_sub(a) + 1) as usize, w[D] as usize, e as usize, w[OPENS]);
        Some(Response {
            a,
            b,
            d: u64::from(w[D]),
            delay: u64::from(w[DELAY]),
            // The nested spec's range end: `range(x).lo` under `G`, a dual's
            // `range(x).hi` under `F` (negated, its `lo` as the response
            // sees it).
            x_lo: if dual { not(f32::from_bits(w[RANGE_END])) } else { f32::from_bits(w[RANGE_END]) },
            q_hi: f32::from_bits(w[Q_HI]),
            x: NodeId(w[X]),
            c: NodeId(w[C]),
            q: NodeId(w[Q]),
            f,
            own: rings.cursor_at(w[RINGS] as usize, u64::from(w[RINGS + 1]), f),
            c_ring: ring(1),
            q_ring: ring(2),
            finals: extrema,
            opens: extrema.saturating_add(at.opens),
            tree: w[OPENS] == TREE,
            array: w[OPENS] == ARRAY,
            leaf: w[OPEN_LEAF] as usize,
            final_values: final_values((b.saturating_sub(a) + 1) as usize, w[OPENS]),
            final_leaf: w[FINAL_LEAF] as usize,
            q_maxima: at.q_maxima.map(|q| extrema.saturating_add(q)),
            pending: at.pending.map(|p| extrema.saturating_add(p)),
            holes: extrema.saturating_add(at.holes),
            e,
            // (Not an array's `map`: it is a call.)
            positions: [long(LAST_Q), long(LAST_HOLE), long(LAST_N), long(LAST_C)],
            spans: [long(SPAN_FIRST), long(SPAN_END)],
            dual,
        })
    }

    /// A response's frame `f` (a dual's if `DUAL`, one with a later window if
    /// `LATER`): the open times it decides, flagged in the root's ring, their
    /// span kept for the verdicts; whether it decided any. Made for each
    /// kind, so that a response reads its values as they are (a dual's
    /// negations, were `DUAL` a word, would be selects on every value read)
    /// and carries no later window's code (in one tick with it, `G30` went
    /// 1634 → 1762 instructions a frame, in spills). Out of line: the closed pass's other
    /// shapes do not carry it. Its open positions kept as values
    /// ([`ARRAY`]) or not, each its own frame too: in one with the other
    /// layouts, the minima's cost 80 instructions a frame more.
    #[inline(never)]
    pub(super) fn response_tick<const DUAL: bool, const LATER: bool>(&mut self, base: usize, f: u64) -> bool {
        if !LATER && self.state.get(base + OPENS) == Some(&ARRAY) {
            self.response_frame::<DUAL, LATER, true>(base, f)
        } else {
            self.response_frame::<DUAL, LATER, false>(base, f)
        }
    }

    /// [`Monitor::response_tick`] of a response that keeps its open
    /// positions as values ([`ARRAY`]) if `VALUES`.
    #[inline(always)]
    fn response_frame<const DUAL: bool, const LATER: bool, const VALUES: bool>(&mut self, base: usize, f: u64) -> bool {
        let Some(mut r) = self.response(base, f, DUAL, LATER) else { return false };
        // Constants from here on (the final values only beside the open ones).
        r.array = VALUES;
        r.final_values &= VALUES;
        // `f`'s leaf, a step from the last frame's.
        if r.tree || r.array {
            r.leaf = if r.leaf + 1 >= r.open_cap() { 0 } else { r.leaf + 1 };
        }
        let first = (f + 1).saturating_sub(r.delay);
        let [span_first, span_end] = r.spans;
        self.open_root_frame(&r.own, first, (span_first, span_end), f);
        let final_now = f.checked_sub(r.d);
        if VALUES && r.final_values && final_now.is_some() {
            // The slot of the one final now, a step from the last one's.
            r.final_leaf = if r.final_leaf + 1 >= r.width() { 0 } else { r.final_leaf + 1 };
        }
        let mut span = (u64::MAX, 0);
        let [last_q, mut last_hole, mut last_n, last_c] = r.positions;
        let (cf, qf) = (r.seen(<f32 as Bound>::current(self, r.c)), r.seen(<f32 as Bound>::current(self, r.q)));
        self.minima_tick(&r, first, final_now, cf, qf);
        // The one new member of `N` a frame may have: the position final now,
        // if its value is below 0 (open, its `hi` was at least `range(q).hi`).
        if let Some(k) = final_now {
            let v = r.seen(<f32 as Bound>::current(self, r.x));
            if v <= 0.0 {
                last_hole = k + 1;
            }
            if v < 0.0 {
                self.response_meets(&r, k, first, &mut last_n, &mut span);
            }
        }
        if qf > 0.0 {
            // Every open position whose `q` window has begun (and the one
            // final now: its value is at least `q(f)`) is in `P`: the run is
            // `[last_hole, f]` but for a later `F`'s positions whose window
            // has not (`c ≤ 0` there is a hole). The windows wholly seen in
            // it that reach a position that may have been a hole, after the
            // last `q > 0` (less `e`).
            let newly = last_q.saturating_sub(r.e).max(final_now.unwrap_or(0));
            let from = last_hole.saturating_sub(r.a).max(newly.saturating_sub(r.b)).max(first);
            if let Some(to) = f.checked_sub(r.b) {
                if r.e == 0 {
                    for t in from..to + 1 {
                        self.response_decide(&r, t, &mut span);
                    }
                } else {
                    self.response_decide_later(&r, newly, from, to, &mut span);
                }
            }
        } else if cf > 0.0
            && let Some(t) = f.checked_sub(r.b).filter(|&t| t >= first)
        {
            // The newest position alone is new in `P`: it completes `f − b`'s
            // window, whose newest hole before `f` is the newest final one
            // or the newest `c ≤ 0` if no `q > 0` came `e` or more after it
            // (no `q > 0` in its window: a hole, open or final).
            let hole = last_hole.max(if last_c + r.e > last_q { last_c } else { 0 });
            if hole <= t + r.a {
                self.response_decide(&r, t, &mut span);
            }
        }
        let last_q = if qf > 0.0 { f + 1 } else { last_q };
        let last_c = if cf <= 0.0 { f + 1 } else { last_c };
        let (span_first, span_end, span_slot) =
            if span.0 < span.1 { (span.0, span.1, r.own.index(span.0) as u32) } else { (0, 0, 0) };
        let longs = [
            (LAST_Q, last_q),
            (LAST_HOLE, last_hole),
            (LAST_N, last_n),
            (LAST_C, last_c),
            (SPAN_FIRST, span_first),
            (SPAN_END, span_end),
        ];
        let words = self
            .state
            .get_mut(base..base + RESPONSE_WORDS)
            .and_then(|w| <&mut [u32; RESPONSE_WORDS]>::try_from(w).ok());
        if let Some(w) = words {
            for (at, v) in longs {
                (w[at], w[at + 1]) = (v as u32, (v >> 32) as u32);
            }
            w[SPAN_SLOT] = span_slot;
            w[OPEN_LEAF] = r.leaf as u32;
            w[FINAL_LEAF] = r.final_leaf as u32;
        }
        span_first < span_end
    }

    /// The times `from ..= to` of a later `F` (`e > 0`) decided at a frame
    /// with `q(f) > 0`, the open positions after `newly` (and before
    /// `f − e`) new in `P`. A time is decided if its window holds no hole
    /// now: none final (`from` is after them), none begun (all are in `P`),
    /// and none pending (`c ≤ 0` after `f − e`, [`Layout`](layout::Layout)'s holes). Those
    /// newly decided are the one whose window is wholly seen now (`to`),
    /// and those whose window holds a hole new in `P` and ends before the
    /// first pending hole — one run, from the oldest such hole less `b` to
    /// the newest less `a`. (Of the run, those between two holes a window
    /// apart were decided before: as many as the positions between, new in
    /// `P` once. So a frame costs the times it decides and its holes new in
    /// `P`, whatever `e`.)
    #[inline(never)]
    fn response_decide_later(&mut self, r: &Response, newly: u64, from: u64, to: u64, span: &mut (u64, u64)) {
        let pending_from = r.pending_from();
        let cap = r.d as usize + 1;
        let Some(holes) = self.state.get(r.holes..).and_then(|w| positions::Kept::read(w, cap)) else { return };
        // The holes about `f − e`, and the newest: found from the newest
        // back (few are pending, `e` at most).
        let pending = holes.below(pending_from);
        let first_pending = holes.get(pending);
        let newest = holes.newest().filter(|&h| h >= pending_from);
        let newest_new = pending.checked_sub(1).and_then(|i| holes.get(i)).filter(|&h| h >= newly);
        let oldest_new = newest_new.and_then(|_| holes.get(holes.below(newly)));
        if let (Some(oldest_new), Some(newest_new)) = (oldest_new, newest_new) {
            let low = from.max(oldest_new.saturating_sub(r.b));
            let high = match first_pending {
                Some(h) => h.checked_sub(r.b + 1),
                None => Some(to),
            };
            if let Some(high) = high.and_then(|h| newest_new.checked_sub(r.a).map(|n| h.min(n).min(to))) {
                for t in low..high + 1 {
                    self.response_decide(r, t, span);
                }
            }
        }
        // The window wholly seen now: its pending part `[to + a, f]` (or
        // from `f − e`) without a hole.
        if to >= from && newest.is_none_or(|h| h < to + r.a) {
            self.response_decide(r, to, span);
        }
    }

    /// `k` new in `N` (members come in time order; `last_n` is `1 +` the
    /// one before): the open times whose seen part holds it are decided,
    /// but for those whose seen part holds the one before, which were.
    #[inline(always)]
    fn response_meets(&mut self, r: &Response, k: u64, first: u64, last_n: &mut u64, span: &mut (u64, u64)) {
        let from = k.saturating_sub(r.b).max(first).max(last_n.saturating_sub(r.a));
        *last_n = k + 1;
        let Some(last) = k.checked_sub(r.a).map(|t| t.min(r.f)) else { return };
        for t in from..last + 1 {
            self.response_decide(r, t, span);
        }
    }

    /// Open time `t` is decided: flagged, unless it was before, with its
    /// bounds at this frame in its slot's other words (an open time's are
    /// not read: its `interval` folds them anew), where its verdict reads
    /// them without decoding the response again.
    #[inline(always)]
    fn response_decide(&mut self, r: &Response, t: u64, span: &mut (u64, u64)) {
        let at = r.own.slot(t);
        if self.state.get(at + FLAGS).is_some_and(|&w| w & DECIDED == 0) {
            let (lo, hi) = r.given(self.response_bounds(r, t));
            if let Some(slot) = self.state.get_mut(at..at + 3) {
                slot.copy_from_slice(&[lo.to_bits(), hi.to_bits(), DECIDED | NEW]);
            }
            *span = (span.0.min(t), span.1.max(t + 1));
        }
    }

    /// The next early verdict of response `s` (state at `base`) from the
    /// `offset`-th time of this frame's span on, and the offset to go on
    /// from, `None` after the span's last (the newest time decided: its end
    /// is exact).
    #[inline]
    pub(super) fn response_verdict(&self, s: usize, base: usize, offset: u64) -> Option<(super::Verdict, Option<u64>)> {
        let w: &[u32; RESPONSE_WORDS] = self.state.get(base..base + RESPONSE_WORDS)?.try_into().ok()?;
        let long = |at: usize| u64::from(w[at]) | (u64::from(w[at + 1]) << 32);
        let (first, end) = (long(SPAN_FIRST), long(SPAN_END));
        // The span's times are open ones: fewer than the ring's slots.
        let (ring, cap) = (self.plan.table.state_words() + w[RINGS] as usize, u64::from(w[RINGS + 1]));
        let slot = |t: u64| {
            let i = u64::from(w[SPAN_SLOT]) + (t - first);
            ring + (if i >= cap { i - cap } else { i }) as usize * crate::table::SLOT_WORDS as usize
        };
        // A span's first time is new (the span is that of the times the tick
        // decided): the first call takes it without a look at its flags.
        let t = if offset == 0 && first < end {
            first
        } else {
            (first + offset..end).find(|&t| self.state.get(slot(t) + FLAGS).is_some_and(|w| w & NEW != 0))?
        };
        let (lo, hi) = match self.state.get(slot(t)..slot(t) + 2) {
            Some(&[lo, hi]) => (f32::from_bits(lo), f32::from_bits(hi)),
            _ => return None,
        };
        let f = self.tick.checked_sub(1)?;
        let v = super::Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness: None };
        Some((v, (t + 1 < end).then_some(t + 1 - first)))
    }

    /// Bounds of the response whose state is at `base` at open time `t`
    /// after frame `f` ([`Monitor::response_bounds`]: bisections of the
    /// minima, and a fold of a seen part that ends before `f`).
    pub(super) fn response_interval(&self, base: usize, t: u64, f: u64) -> Option<(f32, f32)> {
        let (dual, later) = ClosedKind::of_word(*self.state.get(base + KIND)?)?.response_parts()?;
        let r = self.response(base, f, dual, later)?;
        Some(r.given(self.response_bounds(&r, t)))
    }
}
