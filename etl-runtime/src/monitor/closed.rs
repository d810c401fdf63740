//! Early verdicts of a *closed window*, in constant time per frame: a spec
//! whose root is `F[a,b] x`, `G[a,b] x` or `φ U[a,b] ψ` over operands that
//! are final when their frame comes (comparisons, their boolean combinations,
//! past operators over them) and that no other node reads
//! ([`crate::MonitorTable::closed_specs`]).
//!
//! At frame `f`, an open time `t ∈ (f − b, f]` has seen the positions
//! `[s, f]` of its window, `s = t + a`, and the rest of the window may be
//! absent or hold anything in the operand's range. Its bounds (those of
//! [`super::early`]'s window sweep, bit for bit) are folds over `[s, f]`:
//!
//! - `F`: `lo = max x[s, f]`, `hi = max(lo, range(x).hi)`;
//! - `G`: `hi = min x[s, f]`, `lo = min(hi, range(x).lo)`;
//! - `U`: `(u, m)`, the until summary of `(ψ, φ)` over `[s, f]`; `lo = u`,
//!   `hi = max(u, min(range(ψ).hi, m))`.
//!
//! Keeping them for every open time costs `b` writes a frame. They are not
//! kept: which open times become decided at frame `f` — the only thing an
//! early verdict needs — follows from the newest values and the last
//! position at which an operand had each sign, and those times form one
//! contiguous run:
//!
//! - `F` (range hi ≥ 0): if `x(f) > 0`, every open `t` with no positive `x`
//!   in `[s, f − 1]`, i.e. `s` after the last positive position, becomes
//!   satisfied, with `lo = x(f)` (the only positive value of its window).
//!   With `range(x).hi < 0` every time is violated when it opens.
//! - `G`: the same with the signs swapped.
//! - `U` (range(ψ).hi ≥ 0): if `ψ(f) > 0`, the `s` after the last `φ ≤ 0`
//!   and the last `ψ > 0` become satisfied, `lo = min(min φ[s, f−1], ψ(f))`;
//!   if `ψ(f) < 0` and `φ(f) < 0`, the `s` after the last `φ < 0` and the
//!   last `ψ ≥ 0` become violated, `lo = max ψ[s, f]`. With
//!   `range(ψ).hi < 0` every time is violated when it opens. (A time not
//!   in the run is either decided already or stays undecided: the monitor's
//!   tests and `tests/early_oracle.rs` check every record against the
//!   window sweep.)
//!
//! So a frame costs O(1) for the spec, and each early verdict O(1) to emit
//! (the until run's values are suffix folds, computed newest first into the
//! interval pass's scratch once per frame, then emitted oldest first).
//! [`Monitor::interval`] folds the window on demand, O(b − a) for such a
//! spec's open times.

use super::Monitor;
use super::closed_kind::ClosedKind;
use super::early::Bound;
use crate::table::{NodeId, Op, SpecId};
use crate::witness::Witnessed;

/// Words of a closed spec's state (word offsets below; a combination of
/// windows and a window over an operand with open times have layouts of
/// their own, [`super::closed_tree`], [`super::closed_nested`]).
pub(crate) const CLOSED_WORDS: usize = {
    let (tree, nested, past) =
        (super::closed_tree::TREE_WORDS, super::closed_nested::NESTED_WORDS, super::closed_past::PAST_WORDS);
    let most = if tree > WINDOW_WORDS { tree } else { WINDOW_WORDS };
    let most = if nested > most { nested } else { most };
    if past > most { past } else { most }
};

/// The root, as the monitor was built: its kind (every layout's first
/// word, [`ClosedKind::word`]: here that of a window's [`Shape`]), its
/// operands (`x`, or `ψ` then `φ`), its window's first offset, its delay,
/// and the range end of its operand that bounds the unseen frames (`F`:
/// `range(x).hi`, `G`: `range(x).lo`, `U`: `range(ψ).hi`) — read every
/// frame, decoded once.
pub(super) const KIND: usize = 0;
const OPERANDS: usize = 1;
const WINDOW_LO: usize = 3;
pub(super) const DELAY: usize = 4;
const RANGE_END: usize = 5;
/// Four last positions, each a `u64` (the position plus one, 0 for none:
/// two words, low first): which sign of which operand each is the last of.
/// `F` and `G` keep the first (`x > 0`, `x < 0`); `U` all four.
const LAST: usize = 6;
const LAST_PSI_POSITIVE: usize = 0;
const LAST_PHI_NOT_POSITIVE: usize = 1;
const LAST_PSI_NOT_NEGATIVE: usize = 2;
const LAST_PHI_NEGATIVE: usize = 3;
/// This frame's run of decided times: its first time and length (`u64`s),
/// and what decided it ([`Run`]).
const RUN_FIRST: usize = 14;
const RUN_LEN: usize = 16;
const RUN_KIND: usize = 18;
/// The run's bounds, the same for each of its times (a run decided by its
/// newest value, or as it opens), or `ψ(f)` and `φ(f)` (until's runs):
/// two bounds of up to three words ([`Witnessed`]).
const RUN_BOUNDS: usize = 19;
/// Words of a single window's state.
pub(super) const WINDOW_WORDS: usize = RUN_BOUNDS + 2 * Witnessed::WORDS;

/// A future window over its operands: what a closed spec's root must be
/// (its operands also of delay 0: [`crate::MonitorTable::closed_specs`]).
pub(crate) struct Window {
    pub(super) shape: Shape,
    /// `x` (`F`, `G`) or `ψ` (`U`).
    pub(crate) psi: NodeId,
    /// `φ` (`U`; `x` again otherwise).
    pub(crate) phi: NodeId,
    pub(super) window: crate::table::Window,
}

impl Window {
    /// `op` as a future window, if it is one (`F`, `G`, `U`).
    pub(crate) fn of(op: Op) -> Option<Window> {
        let (shape, psi, phi, window) = match op {
            Op::Eventually { x, window } => (Shape::Eventually, x, x, window),
            Op::Always { x, window } => (Shape::Always, x, x, window),
            Op::Until { phi, psi, window } => (Shape::Until, psi, phi, window),
            Op::Input { .. }
            | Op::Dist { .. }
            | Op::Const { .. }
            | Op::Cmp { .. }
            | Op::Not { .. }
            | Op::And { .. }
            | Op::Or { .. }
            | Op::Delay { .. }
            | Op::Once { .. }
            | Op::Historically { .. }
            | Op::OnceUnbounded { .. }
            | Op::HistoricallyUnbounded { .. }
            | Op::SinceUnbounded { .. }
            | Op::Since { .. } => return None,
        };
        Some(Window { shape, psi, phi, window })
    }
}

/// A closed window's operator.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Shape {
    Eventually = 1,
    Always = 2,
    Until = 3,
}

impl Shape {
    /// The end of its operand's range that unseen frames may reach: `F`
    /// and `U` can only gain from them (`range(x).hi`, `range(ψ).hi`), `G`
    /// only lose (`range(x).lo`).
    pub(super) fn range_end(self, table: &crate::MonitorTable<'_>, psi: NodeId) -> f32 {
        match self {
            Shape::Eventually | Shape::Until => table.node_range(psi).hi,
            Shape::Always => table.node_range(psi).lo,
        }
    }

    /// An open time's bounds from its window's seen part, when the window
    /// reaches past the newest frame: the seen part's fold `(lo, hi)` (for
    /// `U`, the summary's `u` of each bound, and `m_hi`, `min φ` of the upper
    /// bound), and the unseen frames at their range end — which may also be
    /// absent. The one rule the window sweep and the closed windows share.
    #[inline(always)]
    pub(super) fn with_unseen<B: Bound>(self, lo: B, hi: B, m_hi: B, range_end: f32) -> (B, B) {
        let unseen = B::unseen(range_end);
        match self {
            Shape::Eventually => (lo, hi.max(unseen)),
            Shape::Always => (lo.min(unseen), hi),
            // The best witness past `f` is `f + 1`: φ needs to hold only up to `f`.
            Shape::Until => (lo, hi.max(unseen.min(m_hi))),
        }
    }
}

/// This frame's run of a window of first offset `window_lo` and delay
/// `delay` whose newest value `decides`: the open times `t ∈ (f − delay, f]`
/// whose seen part `[t + a, f]` starts at or after `after` (a last position
/// plus one: no earlier start is still undecided) — whether there is one,
/// its first time and its length (`0, 0` if none), by selects.
#[inline(always)]
pub(super) fn run_after(decides: bool, after: u64, window_lo: u64, delay: u64, f: u64) -> (bool, u64, u64) {
    let first = (f + 1).saturating_sub(delay);
    let from = (first + window_lo).max(after);
    let run = decides & (from <= f);
    let (run_first, run_len) = if run { (from - window_lo, f - from + 1) } else { (0, 0) };
    (run, run_first, run_len)
}

/// A last position after frame `f`: `f + 1` if the operand `moved` there
/// (had the sign it keeps), else `last` — by a mask, not a branch (the sign
/// is the data's; `if moved` compiles to a branch).
#[inline(always)]
pub(super) fn last_moved(last: u64, moved: bool, f: u64) -> u64 {
    last ^ ((last ^ (f + 1)) & u64::from(moved).wrapping_neg())
}

/// What decided this frame's run of times, which says how their bounds are
/// computed.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Run {
    /// The newest time alone, as it opens: a range end's sign decides it (its
    /// window holds at most the newest value).
    Opening = 1,
    /// `F` or `G`: the newest value, the only one of its sign in each window.
    Newest = 2,
    /// `U` satisfied by `ψ(f)`: `lo = min(min φ[s, f − 1], ψ(f))`.
    UntilHolds = 3,
    /// `U` violated by `ψ(f)` and `φ(f)`: `lo = max ψ[s, f]`.
    UntilFails = 4,
}

impl Run {
    fn from_word(w: u32) -> Option<Run> {
        match w {
            1 => Some(Run::Opening),
            2 => Some(Run::Newest),
            3 => Some(Run::UntilHolds),
            4 => Some(Run::UntilFails),
            _ => None,
        }
    }
}

/// The bounds of a time in an until's run from `acc`, the fold of its seen
/// part (`min φ[s, f − 1]` if the run `holds`, `max ψ[s, f]` if it fails),
/// `ψ(f)` and `φ(f)`, and `r`, the unseen frames' `range(ψ).hi` (not a
/// closure: one the inliner may leave out of line).
#[inline(always)]
fn until_run_bounds<B: Bound>(acc: B, holds: bool, (q, p): (B, B), r: B) -> (B, B) {
    if holds {
        let lo = acc.min(q);
        (lo, lo.max(r.min(acc.min(p))))
    } else {
        (acc, acc.max(r.min(p)))
    }
}

/// A closed root's parameters, from its state words.
#[derive(Clone, Copy, Debug)]
pub(super) struct Root {
    pub(super) shape: Shape,
    /// `x` (`F`, `G`) or `ψ` (`U`).
    pub(super) psi: NodeId,
    /// `φ` (`U`; `x` again otherwise).
    pub(super) phi: NodeId,
    pub(super) window_lo: u64,
    pub(super) delay: u64,
    pub(super) range_end: f32,
}

impl Root {
    /// A placeholder (an `F` of nothing).
    pub(super) const NONE: Root =
        Root { shape: Shape::Eventually, psi: NodeId(0), phi: NodeId(0), window_lo: 0, delay: 0, range_end: 0.0 };

    /// Whether it is an `F` (else a `G` or `U`).
    pub(super) fn eventually(self) -> bool {
        self.shape == Shape::Eventually
    }

    /// From a closed spec's state words.
    #[inline]
    fn of(w: &[u32; CLOSED_WORDS]) -> Option<Root> {
        // Another kind's layout, or none.
        let shape = ClosedKind::of_word(w[KIND])?.shape()?;
        Some(Root {
            shape,
            psi: NodeId(w[OPERANDS]),
            phi: NodeId(w[OPERANDS + 1]),
            window_lo: u64::from(w[WINDOW_LO]),
            delay: u64::from(w[DELAY]),
            range_end: f32::from_bits(w[RANGE_END]),
        })
    }
}

impl<'t> Monitor<'t, '_> {
    /// The first word of spec `s`'s closed state, if it has one.
    #[inline]
    pub(super) fn closed_base(&self, s: usize) -> Option<usize> {
        self.plan.table.closed_slot(s).map(|i| self.layout.closed + i * CLOSED_WORDS)
    }

    /// The word and bit marking node `n` as kept by a closed spec.
    fn closed_bit(&self, n: NodeId) -> (usize, u32) {
        (self.layout.closed_marks + n.index() / 32, 1 << (n.index() % 32))
    }

    /// Whether a closed spec keeps node `n`'s open bounds (its root, or a
    /// node of its combination): the window sweep then leaves it alone.
    #[inline]
    pub(super) fn kept_by_closed_spec(&self, n: NodeId) -> bool {
        if self.plan.table.closed_specs() == 0 {
            return false;
        }
        let (at, bit) = self.closed_bit(n);
        self.state.get(at).is_some_and(|w| w & bit != 0)
    }

    /// Sets up the closed specs' states after the state was zeroed: each
    /// root's parameters (a combination's: [`Monitor::init_tree`]), and the
    /// bits of the nodes they keep.
    pub(super) fn init_closed(&mut self) {
        if !self.early {
            return;
        }
        let table = self.plan.table;
        let mut mask = table.closed_specs();
        // Windows over open operands' extrema, in spec order after the marks
        // and the rings list.
        let mut extrema = self.layout.final_rings + super::final_rings::words(&table);
        while mask != 0 {
            let s = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            let (root, delay) = table.spec_slot(SpecId(s as u32));
            let Some(base) = self.closed_base(s) else { continue };
            let mut mark = |m: &mut Self, n: NodeId| {
                let (at, bit) = m.closed_bit(n);
                if let Some(w) = m.state.get_mut(at) {
                    *w |= bit;
                }
            };
            if super::closed_past::past_inner(&table, root).is_some() {
                self.init_past(base, root, delay, extrema, &mut mark);
                extrema += super::closed_past::past_inner_words(&table, root);
                continue;
            }
            let Some(Window { shape, psi, phi, window }) = Window::of(table.node(root)) else {
                self.init_tree(s, base, root, delay, &mut mark);
                continue;
            };
            mark(self, root);
            if super::closed_nested::is_nested(&table, root) {
                self.init_nested(base, root, delay, extrema, &mut mark);
                // Without witnesses a response keeps its operand implicitly.
                if let Some(parts) = super::closed_response::running_response(&table, root, self.witnesses) {
                    mark(self, parts.x);
                    mark(self, parts.window);
                    self.init_response(s, base, parts);
                }
                extrema += super::closed_nested::nested_words(&table, root);
                continue;
            }
            let range_end = shape.range_end(&table, psi);
            let params = [
                (KIND, ClosedKind::window(shape).word()),
                (OPERANDS, psi.0),
                (OPERANDS + 1, phi.0),
                (WINDOW_LO, window.lo),
                (DELAY, delay),
                (RANGE_END, range_end.to_bits()),
            ];
            for (at, word) in params {
                if let Some(w) = self.state.get_mut(base + at) {
                    *w = word;
                }
            }
        }
    }

    /// The parameters of the closed root whose state starts at `base`.
    #[inline]
    fn closed_root(&self, base: usize) -> Option<Root> {
        self.state.get(base..base + CLOSED_WORDS).and_then(|w| w.try_into().ok()).and_then(Root::of)
    }

    /// The `u64` at word `at` of a closed state (two words, low first).
    #[inline]
    pub(super) fn closed_word(&self, at: usize) -> u64 {
        match self.state.get(at..at + 2) {
            Some(&[lo, hi]) => u64::from(lo) | (u64::from(hi) << 32),
            _ => 0,
        }
    }

    /// Writes [`Monitor::closed_word`].
    pub(super) fn set_closed_word(&mut self, at: usize, v: u64) {
        if let Some(w) = self.state.get_mut(at..at + 2) {
            w.copy_from_slice(&[v as u32, (v >> 32) as u32]);
        }
    }

    /// The interval pass of every closed spec after frame `f` (after the
    /// other nodes': an opening time's bounds read its operands' rings at
    /// `f`): whether any of them may have an early verdict this frame (a
    /// single window has one only in its run; a combination's or a nested
    /// window's are found by looking).
    pub(super) fn closed_pass(&mut self, f: u64) -> bool {
        let mut mask = self.plan.table.closed_specs();
        let mut base = self.layout.closed;
        let mut any = false;
        while mask != 0 {
            let s = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            any |= match self.state.get(base + KIND).copied().and_then(ClosedKind::of_word) {
                Some(ClosedKind::Tree | ClosedKind::Pair) => {
                    self.tree_tick(base, f);
                    true
                }
                Some(ClosedKind::Nested) => {
                    self.nested_tick(s, base, f);
                    true
                }
                Some(ClosedKind::Response) => self.response_tick::<false, false>(base, f),
                Some(ClosedKind::DualResponse) => self.response_tick::<true, false>(base, f),
                Some(ClosedKind::LaterResponse) => self.response_tick::<false, true>(base, f),
                Some(ClosedKind::LaterDualResponse) => self.response_tick::<true, true>(base, f),
                Some(ClosedKind::Past) => self.past_tick(base, f),
                Some(ClosedKind::Eventually | ClosedKind::Always | ClosedKind::Until) if self.witnesses => {
                    self.closed_tick::<Witnessed>(base, f)
                }
                Some(ClosedKind::Eventually | ClosedKind::Always | ClosedKind::Until) => {
                    self.closed_tick::<f32>(base, f)
                }
                // A state not set up decides nothing.
                None => false,
            };
            base += CLOSED_WORDS;
        }
        any
    }

    /// The run of times decided at frame `f` of the closed spec whose state
    /// starts at `base`, and what its verdicts' bounds need; then its last
    /// positions moved on to `f`. Whether the run has a time.
    #[inline]
    fn closed_tick<B: Bound>(&mut self, base: usize, f: u64) -> bool {
        let Some(root) = self.closed_root(base) else { return false };
        let value = |x: NodeId| f32::from_bits(self.state.get(x.index()).copied().unwrap_or(0));
        let (q, p) = (value(root.psi), value(root.phi));
        let Some(w) = self.state.get_mut(base..base + CLOSED_WORDS) else { return false };
        let last = |w: &[u32], i: usize| u64::from(w[LAST + 2 * i]) | (u64::from(w[LAST + 2 * i + 1]) << 32);
        let r = root.range_end;
        let (run, after, moved) = match root.shape {
            Shape::Eventually if r < 0.0 => (Some(Run::Opening), 0, [q > 0.0, false, false, false]),
            Shape::Always if r > 0.0 => (Some(Run::Opening), 0, [q < 0.0, false, false, false]),
            // Plain bounds: the same run without a branch on the signs.
            Shape::Eventually | Shape::Always if B::PLAIN => return Self::closed_window_tick(w, root, q, f),
            Shape::Eventually => {
                ((q > 0.0).then_some(Run::Newest), last(w, LAST_PSI_POSITIVE), [q > 0.0, false, false, false])
            }
            Shape::Always => {
                ((q < 0.0).then_some(Run::Newest), last(w, LAST_PSI_POSITIVE), [q < 0.0, false, false, false])
            }
            Shape::Until if r < 0.0 => (Some(Run::Opening), 0, [q > 0.0, p <= 0.0, q >= 0.0, p < 0.0]),
            Shape::Until if B::PLAIN => return Self::until_tick(w, root, (q, p), f),
            Shape::Until => {
                let moved = [q > 0.0, p <= 0.0, q >= 0.0, p < 0.0];
                if q > 0.0 {
                    (Some(Run::UntilHolds), last(w, LAST_PSI_POSITIVE).max(last(w, LAST_PHI_NOT_POSITIVE)), moved)
                } else if q < 0.0 && p < 0.0 {
                    (Some(Run::UntilFails), last(w, LAST_PSI_NOT_NEGATIVE).max(last(w, LAST_PHI_NEGATIVE)), moved)
                } else {
                    (None, 0, moved)
                }
            }
        };
        // Open times are `(f − delay, f]`, their windows' seen parts start at
        // `s = t + a`. The run: `t = f` alone as it opens, or the times whose
        // `s` lies in `[max(first + a, after), f]` (`after` is a last
        // position plus one: no earlier `s` is still undecided).
        let (run_first, run_len) = match run {
            Some(Run::Opening) => (f, 1),
            Some(Run::Newest | Run::UntilHolds | Run::UntilFails) => {
                let (_, first, len) = run_after(true, after, root.window_lo, root.delay, f);
                (first, len)
            }
            None => (0, 0),
        };
        let split = |v: u64| [v as u32, (v >> 32) as u32];
        w[RUN_FIRST..RUN_FIRST + 2].copy_from_slice(&split(run_first));
        w[RUN_LEN..RUN_LEN + 2].copy_from_slice(&split(run_len));
        w[RUN_KIND] = run.map_or(0, |r| r as u32);
        // `F` and `G` keep one last position, until four.
        let kept_lasts = if root.shape == Shape::Until { moved.len() } else { 1 };
        for (i, moved) in moved.into_iter().enumerate().take(kept_lasts) {
            let kept = last_moved(last(w, i), moved, f);
            w[LAST + 2 * i..LAST + 2 * i + 2].copy_from_slice(&split(kept));
        }
        if run_len == 0 {
            return false;
        }
        let bounds: (B, B) = match (run, root.shape) {
            // The newest value decides the run: it is every run time's fold.
            (Some(Run::Newest), shape) => {
                let v = B::current(self, root.psi);
                shape.with_unseen(v, v, B::TOP, r)
            }
            (Some(Run::UntilHolds | Run::UntilFails), _) => (B::current(self, root.psi), B::current(self, root.phi)),
            // As the time opens, its window's seen part is at most the newest value.
            _ => self.closed_fold::<B>(root, f, f),
        };
        if let Some(words) = self.state.get_mut(base + RUN_BOUNDS..base + CLOSED_WORDS) {
            let (lo, hi) = words.split_at_mut(B::WORDS);
            bounds.0.store(lo);
            bounds.1.store(hi);
        }
        true
    }

    /// [`Monitor::closed_tick`] of an `F` (`G`) whose operand may be positive
    /// (negative) unseen, over plain bounds, without a branch on the newest
    /// value's sign (as [`Monitor::until_tick`]): the run is the open times
    /// whose seen part starts after the last hit (`F`: `x > 0`, `G`: `x < 0`)
    /// if `x(f)` is one, and its bounds `x(f)`'s with the unseen range end.
    #[inline]
    fn closed_window_tick(w: &mut [u32], root: Root, x: f32, f: u64) -> bool {
        let Some(w) = w.get_mut(..CLOSED_WORDS) else { return false };
        let at = LAST + 2 * LAST_PSI_POSITIVE;
        let last = u64::from(w[at]) | (u64::from(w[at + 1]) << 32);
        let hit = if root.eventually() { x > 0.0 } else { x < 0.0 };
        let (decided, run_first, run_len) = run_after(hit, last, root.window_lo, root.delay, f);
        let split = |v: u64| [v as u32, (v >> 32) as u32];
        w[RUN_FIRST..RUN_FIRST + 2].copy_from_slice(&split(run_first));
        w[RUN_LEN..RUN_LEN + 2].copy_from_slice(&split(run_len));
        w[RUN_KIND] = u32::from(decided).wrapping_neg() & Run::Newest as u32;
        w[at..at + 2].copy_from_slice(&split(last_moved(last, hit, f)));
        // The newest value decides the run: it is every run time's fold.
        let (lo, hi) = root.shape.with_unseen(x, x, <f32 as Bound>::TOP, root.range_end);
        w[RUN_BOUNDS] = lo.to_bits();
        w[RUN_BOUNDS + 1] = hi.to_bits();
        decided
    }

    /// [`Monitor::closed_tick`] of an until whose `ψ` may be positive unseen
    /// (`range(ψ).hi ≥ 0`), over plain bounds, without a branch on the
    /// values' signs: every word is written either way, from selects (the
    /// signs are the data's; a mispredicted branch costs more than these
    /// writes). The run's bounds are `(ψ(f), φ(f))`, stored whether or not
    /// there is a run (read only if there is). Whether the run has a time.
    #[inline]
    fn until_tick(w: &mut [u32], root: Root, (q, p): (f32, f32), f: u64) -> bool {
        let Some(w) = w.get_mut(..CLOSED_WORDS) else { return false };
        let last = |w: &[u32], i: usize| u64::from(w[LAST + 2 * i]) | (u64::from(w[LAST + 2 * i + 1]) << 32);
        let (holds, fails) = (q > 0.0, (q < 0.0) & (p < 0.0));
        // Satisfied by `ψ(f)`: the `s` after the last `φ ≤ 0` and the last
        // `ψ > 0`; violated: after the last `φ < 0` and the last `ψ ≥ 0`.
        let after = if holds {
            last(w, LAST_PSI_POSITIVE).max(last(w, LAST_PHI_NOT_POSITIVE))
        } else {
            last(w, LAST_PSI_NOT_NEGATIVE).max(last(w, LAST_PHI_NEGATIVE))
        };
        let (decided, run_first, run_len) = run_after(holds | fails, after, root.window_lo, root.delay, f);
        let kind = if holds { Run::UntilHolds as u32 } else { Run::UntilFails as u32 };
        let split = |v: u64| [v as u32, (v >> 32) as u32];
        w[RUN_FIRST..RUN_FIRST + 2].copy_from_slice(&split(run_first));
        w[RUN_LEN..RUN_LEN + 2].copy_from_slice(&split(run_len));
        w[RUN_KIND] = if decided { kind } else { 0 };
        for (i, moved) in [q > 0.0, p <= 0.0, q >= 0.0, p < 0.0].into_iter().enumerate() {
            let kept = last_moved(last(w, i), moved, f);
            w[LAST + 2 * i..LAST + 2 * i + 2].copy_from_slice(&split(kept));
        }
        w[RUN_BOUNDS] = q.to_bits();
        w[RUN_BOUNDS + 1] = p.to_bits();
        decided
    }

    /// The early verdict at `offset` in closed spec `s`'s run of this frame
    /// (its state at `base`) and the offset to go on from, `None` after the
    /// run's last; `None` past its end.
    #[inline]
    pub(super) fn closed_verdict(
        &mut self,
        s: usize,
        base: usize,
        offset: u64,
    ) -> Option<(super::Verdict, Option<u64>)> {
        // A combination's or a nested window's verdicts come one call each,
        // in time order: after one at the newest time there is none (and
        // `Verdicts` sees the end without another call).
        let last_at_newest = |(v, next): (super::Verdict, u64)| (v, (v.t < v.frame).then_some(next));
        match ClosedKind::of_word(*self.state.get(base + KIND)?)? {
            ClosedKind::Eventually | ClosedKind::Always | ClosedKind::Until => self.window_verdict(s, base, offset),
            ClosedKind::Pair if !self.witnesses => self.pair_verdict(s, base, offset).map(last_at_newest),
            ClosedKind::Tree | ClosedKind::Pair => self.tree_verdict(s, base, offset).map(last_at_newest),
            ClosedKind::Nested => self.nested_verdict(s, base, offset).map(last_at_newest),
            ClosedKind::Response
            | ClosedKind::DualResponse
            | ClosedKind::LaterResponse
            | ClosedKind::LaterDualResponse => self.response_verdict(s, base, offset),
            ClosedKind::Past => self.past_verdict(s, base, offset),
        }
    }

    /// [`Monitor::closed_verdict`] of a single window: the `offset`-th time
    /// of this frame's run.
    #[inline(always)]
    fn window_verdict(&mut self, s: usize, base: usize, offset: u64) -> Option<(super::Verdict, Option<u64>)> {
        let len = self.closed_word(base + RUN_LEN);
        if offset >= len {
            return None;
        }
        let f = self.tick.checked_sub(1)?;
        let t = self.closed_word(base + RUN_FIRST) + offset;
        let (lo, hi, witness) = if self.witnesses {
            let (l, h) = self.closed_run_bounds::<Witnessed>(base, t, f, offset, len)?;
            // The bound that decided it: `hi` of a violation, `lo` of a satisfaction.
            (l.rho, h.rho, Some(if h.rho < 0.0 { h.witness } else { l.witness }))
        } else {
            let (l, h) = self.closed_run_bounds::<f32>(base, t, f, offset, len)?;
            (l, h, None)
        };
        let next = (offset + 1 < len).then_some(offset + 1);
        Some((super::Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness }, next))
    }

    /// Bounds of time `t`, the `offset`-th of this frame's run of `len`.
    #[inline(always)]
    fn closed_run_bounds<B: Bound>(&mut self, base: usize, t: u64, f: u64, offset: u64, len: u64) -> Option<(B, B)> {
        let run = Run::from_word(*self.state.get(base + RUN_KIND)?)?;
        let words = |at: usize| self.state.get(base + RUN_BOUNDS + at..).unwrap_or(&[]);
        let (a, b) = (B::load(words(0)), B::load(words(B::WORDS)));
        let holds = match run {
            Run::Opening | Run::Newest => return Some((a, b)),
            Run::UntilHolds => true,
            Run::UntilFails => false,
        };
        let root = self.closed_root(base)?;
        let (q, p) = (a, b);
        let r = B::unseen(root.range_end);
        let bounds = |acc: B| until_run_bounds(acc, holds, (q, p), r);
        if len == 1 {
            // The run is the time whose seen part is `[f, f]`: `min φ[s, f − 1]`
            // has no element, `max ψ[s, f]` one, `ψ(f)` (its ring holds
            // the same bits), without the fold.
            return Some(bounds(if holds { B::TOP } else { B::BOTTOM.max(q) }));
        }
        let scratch = self.layout.scratch;
        if offset == 0 {
            // The run's suffix folds over `[s, f]`, newest first, into the
            // scratch at its first verdict; then read back oldest first.
            let (head, tail) = self.state.split_at_mut(scratch.min(self.state.len()));
            let rings = super::early::Rings { table: &self.plan.table, state: head, layout: self.layout };
            let read = rings.operand(if holds { root.phi } else { root.psi }, f);
            let mut acc = if holds { B::TOP } else { B::BOTTOM };
            // The slots of `k = t + j + a`, stepped back from the run's last.
            let mut slot = read.index(t + len - 1 + root.window_lo);
            for j in (0..len).rev() {
                let k = t + j + root.window_lo;
                acc = match holds {
                    // min φ[s, f − 1]: φ(f) is not in it.
                    true if k < f => acc.min(B::read_at(&rings, &read, slot).0),
                    true => acc,
                    // max ψ[s, f].
                    false => acc.max(B::read_at(&rings, &read, slot).0),
                };
                slot = read.previous(slot);
                if let Some(words) = tail.get_mut(j as usize * B::WORDS..) {
                    acc.store(words);
                }
            }
        }
        let acc = B::load(self.state.get(scratch + offset as usize * B::WORDS..).unwrap_or(&[]));
        Some(bounds(acc))
    }

    /// Bounds of spec `s`'s closed root at open time `t` after frame `f`.
    pub(super) fn closed_interval(&self, s: usize, t: u64, f: u64) -> Option<(f32, f32)> {
        let base = self.closed_base(s)?;
        match ClosedKind::of_word(*self.state.get(base + KIND)?)? {
            ClosedKind::Eventually | ClosedKind::Always | ClosedKind::Until => {
                self.closed_root(base).map(|root| self.closed_fold::<f32>(root, t, f))
            }
            ClosedKind::Tree | ClosedKind::Pair => self.tree_interval(s, base, t, f),
            ClosedKind::Nested => self.nested_interval(s, base, t, f),
            ClosedKind::Response
            | ClosedKind::DualResponse
            | ClosedKind::LaterResponse
            | ClosedKind::LaterDualResponse => self.response_interval(base, t, f),
            ClosedKind::Past => self.past_interval(base, t, f),
        }
    }

    /// Bounds of closed root `root` at open time `t` after frame `f`, by
    /// folding its window's seen part `[t + a, f]`: O(b − a).
    pub(super) fn closed_fold<B: Bound>(&self, root: Root, t: u64, f: u64) -> (B, B) {
        let rings = self.rings();
        let psi = rings.operand(root.psi, f);
        let seen = (t + root.window_lo)..f + 1;
        let read = |c, k| B::read(&rings, c, k).0;
        let (lo, hi, m) = match root.shape {
            Shape::Eventually => {
                let lo = seen.fold(B::BOTTOM, |acc, k| acc.max(read(&psi, k)));
                (lo, lo, B::TOP)
            }
            Shape::Always => {
                let hi = seen.fold(B::TOP, |acc, k| acc.min(read(&psi, k)));
                (hi, hi, B::TOP)
            }
            Shape::Until => {
                let phi = rings.operand(root.phi, f);
                let (u, m) =
                    seen.fold((B::BOTTOM, B::TOP), |(u, m), k| (u.max(m.min(read(&psi, k))), m.min(read(&phi, k))));
                (u, u, m)
            }
        };
        root.shape.with_unseen(lo, hi, m, root.range_end)
    }
}
