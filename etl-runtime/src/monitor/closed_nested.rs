//! Early verdicts of a *window over an open operand*: a spec whose root is
//! `F[a,b] x` or `G[a,b] x` where `x` has open times itself —
//! `G[0,30](p → F[0,10] q)`, a response pattern, or any nesting — and no
//! other node reads the root ([`crate::MonitorTable::closed_specs`]).
//!
//! The window sweep keeps `x`'s bounds at its open times as before (its ring
//! holds them, and flags each time whose sign became certain this frame); it
//! no longer sweeps the root's window over them at every frame. Only the
//! root's signs decide anything, and those follow from two sets of `x`'s
//! positions that only grow: `N`, where `hi_x < 0`, and `P`, where
//! `lo_x > 0` (bounds only narrow as frames come). For `G`, an open time `t`
//! with seen part `S(t) = [t + a, min(t + b, f)]` is violated once `S(t)`
//! meets `N` (its `hi` is the minimum of `hi_x` over `S(t)`), satisfied once
//! `S(t) ⊆ P` and either its window is wholly seen (`t + b ≤ f`) or
//! `range(x).lo > 0` (its `lo` takes that range end for the unseen part).
//! `F` is the same with `N` and `P` swapped and `range(x).hi`. Call the set
//! that decides by meeting `D` and the other `A`.
//!
//! A frame's new members are `x`'s positions flagged new in its ring, and
//! the position that became final with a sign it had not had before. Taken
//! oldest first, a new member `k` of `D` decides every open `t` whose seen
//! part holds it and no older member of `D` (found by looking back from `k`,
//! at most the window); one of `A` decides the `t` whose seen part holds it,
//! no older new member, and lies in the run of `A` around it. (The time
//! whose window became wholly seen this frame has `f` in it, which is new
//! wherever it is decided: it is one of those.) The newest time is checked
//! as it opens, with nothing of its window seen. Those decided get a flag
//! in the root's ring slot (decided, new this frame), and the span of them
//! is kept: the frame's verdicts are read from it, and its flags cleared at
//! the next frame. Only a verdict computes its bounds — the sweep's, bit
//! for bit: `min` or `max` of `x`'s bounds over `S(t)`, then the unseen
//! frames' range end.
//!
//! A frame costs a look at each of `x`'s open times (as `x`'s own sweep
//! does), the look back from each new member of `D` to the one before (in
//! total the positions between, when members come in time order, as they
//! do for a response), and the runs of `A` around new members: a look back
//! jumps over the two runs of `A` kept from before (a run's positions stay
//! in `A`), so in time order it is constant amortized too; each is bounded
//! by the window. A verdict's bounds fold the final part of its seen part
//! from the *extrema* (the final positions that beat all after them: a
//! bisection; with witnesses they are kept in the witnesses' order) and the
//! open part, at most `x`'s delay, from `x`'s ring, as does a
//! [`Monitor::interval`] query. `cargo bench --bench suite -- early` times a
//! window over a response at w = 10 … 10000.
//!
//! Without witnesses, a response over values, `G[a,b] (c ∨ F[0,d] q)`, or
//! its dual, `F[a,b] (c ∧ G[0,d] q)`, keeps this state but neither the
//! sweep of `x` nor this tick: its times follow from four positions
//! ([`super::closed_response`]).

use super::Monitor;
use super::closed::{KIND, Shape};
use super::closed_combination::Combination;
use super::closed_inner::Inner;
use super::closed_kind::ClosedKind;
use super::early::{Bound, Cursor, DECIDED, FLAGS, NEW, Written};
use super::extrema::{self, Extrema};
use crate::table::{NodeId, Op, SLOT_WORDS, SpecId};
use crate::witness::Witnessed;

/// A nested spec's words after [`KIND`]: the operand `x` (its base, not a
/// delay line), whether the root is `F`, its window, its delay (the
/// spec's), the range end of `x` its unseen frames take (`F`:
/// `range(x).hi`, `G`: `range(x).lo`), the span of times this frame
/// decided (first, end; `u64`s), where its extrema are (a `u64`), and two
/// runs of `A` it found (first, end each: positions all in `A`, which stay
/// there — a later look back through them jumps over them).
pub(super) const X: usize = 1;
const EVENTUALLY: usize = 2;
pub(super) const WINDOW_LO: usize = 3;
pub(super) const WINDOW_HI: usize = 4;
pub(super) const DELAY: usize = 5;
pub(super) const RANGE_END: usize = 6;
pub(super) const SPAN_FIRST: usize = 7;
pub(super) const SPAN_END: usize = 9;
pub(super) const EXTREMA: usize = 11;
const RUNS: usize = 13;
/// How `x` is kept implicitly ([`Implicit`], its words after the extrema),
/// or 0: in its ring by the sweep.
const INNER: usize = RUNS + 8;
/// Words of a nested spec's state.
pub(super) const NESTED_WORDS: usize = INNER + 1;

/// How a nested spec keeps its operand `x` without the sweep.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Implicit {
    /// A window over an operand of delay 0 ([`super::closed_inner`]).
    Window = 1,
    /// A combination of such windows and values ([`super::closed_combination`]).
    Combination = 2,
}

/// How the nested spec at `root` keeps its operand `x` implicitly, if it
/// does (else the sweep keeps it in its ring).
pub(crate) fn implicit_operand(table: &crate::MonitorTable<'_>, root: NodeId) -> Option<(Implicit, NodeId)> {
    if let Some(x) = super::closed_inner::implicit_inner(table, root) {
        return Some((Implicit::Window, x));
    }
    super::closed_combination::implicit_combination(table, root).map(|x| (Implicit::Combination, x))
}

/// Words of the extrema of spec root `root` (after the closed states), if it
/// is a window over an operand with open times ([`is_nested`]), and of its
/// implicit operand after them ([`implicit_operand`]); else 0. The extrema
/// ([`super::extrema`]) are the final positions of `x` inside the open
/// times' seen parts whose value is below (`G`; above for `F`) every final
/// value after it, `b − a + 1` entries of a position: the fold of `x`'s
/// final values over `[j, f − D_x]` is the value of the first kept position
/// `≥ j`.
pub(crate) fn nested_words(table: &crate::MonitorTable<'_>, root: NodeId) -> usize {
    match table.node(root) {
        Op::Eventually { window, .. } | Op::Always { window, .. } if is_nested(table, root) => {
            let inner = match implicit_operand(table, root) {
                Some((Implicit::Window, x)) => super::closed_inner::inner_words(table, x),
                Some((Implicit::Combination, x)) => super::closed_combination::combination_words(table, x),
                None => 0,
            };
            // A response keeps its minima there instead (more words: its
            // entries hold their values; with witnesses it is nested).
            let extrema = extrema::words(window.width() as usize, extrema::POSITION) + inner;
            extrema.max(super::closed_response::minima_words(table, root))
        }
        _ => 0,
    }
}

/// A nested spec's window, at a frame.
struct Outer {
    /// `F` (else `G`).
    eventually: bool,
    a: u64,
    b: u64,
    delay: u64,
    range_end: f32,
    /// `x`'s delay.
    x_delay: u64,
    /// The frame, and the rings of the root and of `x` around it.
    f: u64,
    own: Cursor,
    xs: Cursor,
    /// The extrema's first word, and the spec's state's.
    extrema: usize,
    base: usize,
    /// `x` (a base, not a delay line).
    x: NodeId,
    /// `x`'s signs if it is an implicit inner window
    /// ([`super::closed_inner`]; its open bounds are not in its ring).
    inner: Option<Inner>,
    /// Where `x`'s words are if it is an implicit combination
    /// ([`super::closed_combination`]; loaded where asked: a kilobyte).
    combination: Option<usize>,
}

impl Outer {
    /// Whether the unseen frames' range end alone puts them on `A`'s side
    /// (`G`: `range(x).lo > 0`, `F`: `range(x).hi < 0`).
    fn unseen_agrees(&self) -> bool {
        if self.eventually { self.range_end < 0.0 } else { self.range_end > 0.0 }
    }

    /// The window's width, `b − a + 1` (`a ≤ b`: the loader checked it).
    fn width(&self) -> usize {
        (self.b.saturating_sub(self.a) + 1) as usize
    }

    /// Time `t`'s bounds from its seen part's fold: the unseen frames'
    /// range end added if its window reaches past the newest frame (the
    /// sweep's rule, [`Shape::with_unseen`]).
    fn with_unseen<B: Bound>(&self, t: u64, lo: B, hi: B) -> (B, B) {
        let shape = if self.eventually { Shape::Eventually } else { Shape::Always };
        if t + self.b > self.f { shape.with_unseen(lo, hi, B::TOP, self.range_end) } else { (lo, hi) }
    }

    /// Where `x`'s final values' extrema are.
    fn extrema(&self) -> Extrema {
        let (region, width, values) = (self.extrema, self.width(), self.xs);
        Extrema { region, width, entry: extrema::POSITION, values, max: self.eventually }
    }

    /// Whether position `k` of `x` is open (its bounds not final).
    fn is_open(&self, k: u64) -> bool {
        k + self.x_delay > self.f
    }

    /// The window's fold: its identity and combine (`max` for `F`, `min` for `G`).
    fn fold<B: Bound>(&self) -> (B, impl Fn(B, B) -> B + use<B>) {
        let eventually = self.eventually;
        (if eventually { B::BOTTOM } else { B::TOP }, move |p: B, q: B| if eventually { p.max(q) } else { p.min(q) })
    }
}

/// Whether `root` is a window over an operand with open times (its own
/// delay then > 0).
pub(crate) fn is_nested(table: &crate::MonitorTable<'_>, root: NodeId) -> bool {
    match table.node(root) {
        Op::Eventually { x, .. } | Op::Always { x, .. } => table.node_delay(table.base(x)) > 0,
        _ => false,
    }
}

impl<'t> Monitor<'t, '_> {
    /// Writes a nested spec's state at `base` (its words zeroed), its
    /// extrema at `extrema`.
    /// An implicit operand's nodes are `mark`ed: the sweep leaves them alone.
    pub(super) fn init_nested(
        &mut self,
        base: usize,
        root: NodeId,
        delay: u32,
        extrema: usize,
        mark: &mut impl FnMut(&mut Self, NodeId),
    ) {
        let table = self.plan.table;
        let Some(super::closed::Window { shape, psi: x, window, .. }) = super::closed::Window::of(table.node(root))
        else {
            return;
        };
        let implicit = implicit_operand(&table, root);
        let region = extrema + extrema::words(window.width() as usize, extrema::POSITION);
        match implicit {
            Some((Implicit::Window, x)) => mark(self, x),
            Some((Implicit::Combination, x)) => {
                let (nodes, count) = super::closed_combination::operand_nodes(&table, x)
                    .unwrap_or(([x; super::closed_combination::MAX_NODES], 0));
                for &n in &nodes[..count] {
                    mark(self, n);
                }
                self.init_combination(x, region);
            }
            None => {}
        }
        let params = [
            (KIND, ClosedKind::Nested.word()),
            (X, table.base(x).0),
            (EVENTUALLY, u32::from(shape == Shape::Eventually)),
            (WINDOW_LO, window.lo),
            (WINDOW_HI, window.hi),
            (DELAY, delay),
            (RANGE_END, shape.range_end(&table, x).to_bits()),
            (INNER, implicit.map_or(0, |(kind, _)| kind as u32)),
        ];
        for (at, word) in params {
            if let Some(w) = self.state.get_mut(base + at) {
                *w = word;
            }
        }
        self.set_closed_word(base + EXTREMA, extrema as u64);
    }

    /// The window of the nested spec `s` (state at `base`) after frame `f`.
    #[inline(always)]
    fn outer(&self, s: usize, base: usize, f: u64) -> Option<Outer> {
        let w = |at: usize| self.state.get(base + at).copied();
        let x = NodeId(w(X)?);
        let (root, _) = self.plan.table.spec_slot(SpecId(s as u32));
        let rings = self.rings();
        let (a, b) = (u64::from(w(WINDOW_LO)?), u64::from(w(WINDOW_HI)?));
        let extrema = usize::try_from(self.closed_word(base + EXTREMA)).ok()?;
        // After the extrema of `b − a + 1` entries.
        let region = extrema + extrema::words((b.saturating_sub(a) + 1) as usize, extrema::POSITION);
        let kind = w(INNER)?;
        let inner = if kind == Implicit::Window as u32 { self.inner(x, region) } else { None };
        let combination = (kind == Implicit::Combination as u32).then_some(region);
        Some(Outer {
            eventually: w(EVENTUALLY)? != 0,
            a,
            b,
            delay: u64::from(w(DELAY)?),
            range_end: f32::from_bits(w(RANGE_END)?),
            x_delay: u64::from(self.plan.table.node_delay(x)),
            f,
            own: rings.cursor(root, f),
            xs: rings.cursor(x, f),
            extrema,
            base,
            x,
            inner,
            combination,
        })
    }

    /// Whether `x`'s position `k` (in ring slot `i`) is in `P` (`holds`) or
    /// `N`: from its bounds, or an implicit operand's rule (`comb`: the
    /// implicit combination, loaded).
    #[inline(always)]
    fn member(&self, o: &Outer, comb: Option<&Combination>, k: u64, i: usize, holds: bool) -> bool {
        if o.is_open(k) {
            if let Some(inner) = &o.inner {
                return inner.member(k, holds);
            }
            if let Some(c) = comb {
                return self.combination_member(c, k, holds);
            }
        }
        let (lo, hi) = <f32 as Bound>::read_at(&self.rings(), &o.xs, i);
        if holds { lo > 0.0 } else { hi < 0.0 }
    }

    /// A nested spec's frame `f` (after the sweep wrote `x`'s bounds): the
    /// open times it decides, flagged in the root's ring.
    pub(super) fn nested_tick(&mut self, s: usize, base: usize, f: u64) {
        let Some(mut o) = self.outer(s, base, f) else { return };
        let before = match &mut o.inner {
            Some(inner) => Some(self.inner_tick(inner, f, o.x_delay)),
            None => None,
        };
        let first = (f + 1).saturating_sub(o.delay);
        let span = (self.closed_word(base + SPAN_FIRST), self.closed_word(base + SPAN_END));
        self.open_root_frame(&o.own, first, span, f);
        let mut span = (u64::MAX, 0);
        let final_now = f.checked_sub(o.x_delay);
        if self.witnesses {
            self.extrema_tick::<Witnessed>(&o.extrema(), first + o.a, final_now);
        } else {
            self.extrema_tick::<f32>(&o.extrema(), first + o.a, final_now);
        }
        // `x`'s new members in the open times' seen parts, oldest first: its
        // open times flagged new, and the one final now with a sign.
        let lowest = (first + o.a).max(final_now.unwrap_or(0));
        if let Some(region) = o.combination {
            let mut c = Combination::NONE;
            if self.load_combination(region, f, &mut c) {
                self.combination_tick(&mut c);
                self.combination_members(&o, &c, lowest, first, &mut span);
            }
            return self.nested_span(&o, f, span);
        }
        if let (Some(inner), Some(before)) = (o.inner, before) {
            self.inner_members(&o, inner, before, lowest, first, &mut span);
            return self.nested_span(&o, f, span);
        }
        let mut previous_a = None;
        // If the interval pass swept `x` last, by the part that changed, its
        // open times flagged new are in the parts written: the scan looks
        // there (and at the time final now, below them, first).
        let parts = self.swept_from.written(o.x).unwrap_or(Written::from(0)).within(lowest, f + 1);
        let final_first = final_now.filter(|&k| k >= lowest && !parts.iter().any(|p| p.contains(&k)));
        let segments = [final_first.map_or(0..0, |k| k..k + 1), parts[0].clone(), parts[1].clone()];
        for segment in segments.into_iter().filter(|s| !s.is_empty()) {
            // One division a segment; the slots are stepped.
            let mut slot = o.xs.index(segment.start);
            for k in segment {
                let at = o.xs.slot_at(slot);
                slot = o.xs.next(slot);
                let Some(&[lo, hi, flags]) = self.state.get(at..at + 3) else { continue };
                let (lo, hi) = (f32::from_bits(lo), f32::from_bits(hi));
                let new = if Some(k) == final_now { flags & DECIDED == 0 } else { flags & NEW != 0 };
                if !new || !(lo > 0.0 || hi < 0.0) {
                    continue;
                }
                // `D` is `P` for `F`, `N` for `G`.
                if (lo > 0.0) == o.eventually {
                    self.nested_meets(&o, None, k, first, &mut span);
                } else {
                    self.nested_run(&o, None, k, first, &mut previous_a, &mut span);
                }
            }
        }
        self.nested_span(&o, f, span);
    }

    /// The root's flags at frame `f` (its ring `own`, its open times from
    /// `first`): last frame's verdicts (`span`, first and end) are no longer
    /// new — the one of them now final was rewritten by the interval pass —
    /// and the newest time opens undecided. Shared with
    /// [`super::closed_response`].
    #[inline(always)]
    pub(super) fn open_root_frame(&mut self, own: &Cursor, first: u64, (span_first, span_end): (u64, u64), f: u64) {
        let (from, end) = (span_first.max(first), span_end.min(f));
        if from < end {
            // Consecutive slots: one index, then a step each.
            let mut i = own.index(from);
            for _ in from..end {
                if let Some(w) = self.state.get_mut(own.slot_at(i) + FLAGS) {
                    *w &= !NEW;
                }
                i = own.next(i);
            }
        }
        if let Some(w) = self.state.get_mut(own.slot(f) + FLAGS) {
            *w = 0;
        }
    }

    /// [`Monitor::nested_tick`]'s new members of an implicit inner window
    /// ([`Inner::new_members`]; the one final now, as the ring scan's).
    fn inner_members(
        &mut self,
        o: &Outer,
        inner: Inner,
        before: super::closed_inner::Before,
        lowest: u64,
        first: u64,
        span: &mut (u64, u64),
    ) {
        let mut previous_a = None;
        let final_now = o.f.checked_sub(o.x_delay).filter(|&k| k >= lowest && !inner.was_decided(before, k));
        let final_member = final_now.and_then(|k| {
            let (lo, hi) = <f32 as Bound>::read(&self.rings(), &o.xs, k);
            (lo > 0.0 || hi < 0.0).then_some((k, lo > 0.0))
        });
        for (k, holds) in final_member.into_iter().chain(inner.new_members(before, lowest, o.f, o.x_delay)) {
            // `D` is `P` for `F`, `N` for `G`.
            if holds == o.eventually {
                self.nested_meets(o, None, k, first, span);
            } else {
                self.nested_run(o, None, k, first, &mut previous_a, span);
            }
        }
    }

    /// [`Monitor::nested_tick`]'s new members of an implicit combination
    /// ([`Monitor::combination_new_members`]; the one final now, as the
    /// ring scan's).
    fn combination_members(&mut self, o: &Outer, c: &Combination, lowest: u64, first: u64, span: &mut (u64, u64)) {
        let mut previous_a = None;
        let mut member = |m: &mut Self, k: u64, holds: bool| {
            // `D` is `P` for `F`, `N` for `G`.
            if holds == o.eventually {
                m.nested_meets(o, Some(c), k, first, span);
            } else {
                m.nested_run(o, Some(c), k, first, &mut previous_a, span);
            }
        };
        let final_now = o.f.checked_sub(o.x_delay).filter(|&k| k >= lowest && !self.combination_was_decided(&o.xs, k));
        if let Some(k) = final_now {
            let (lo, hi) = <f32 as Bound>::read(&self.rings(), &o.xs, k);
            if lo > 0.0 || hi < 0.0 {
                member(self, k, lo > 0.0);
            }
        }
        self.combination_new_members(c, &o.xs, lowest, member);
    }

    /// The end of [`Monitor::nested_tick`]: the newest time as it opens with
    /// nothing of its window seen, and the span of this frame's decisions kept.
    fn nested_span(&mut self, o: &Outer, f: u64, mut span: (u64, u64)) {
        if o.a > 0 && o.unseen_agrees() {
            self.nested_decide(o, f, &mut span);
        }
        let (span_first, span_end) = if span.0 < span.1 { span } else { (0, 0) };
        self.set_closed_word(o.base + SPAN_FIRST, span_first);
        self.set_closed_word(o.base + SPAN_END, span_end);
    }

    /// `k` new in `D`: every open `t` (from `first` on) whose seen part holds
    /// it is decided; those whose window also holds an older member of `D`
    /// already were, or are by that member this frame.
    fn nested_meets(&mut self, o: &Outer, comb: Option<&Combination>, k: u64, first: u64, span: &mut (u64, u64)) {
        let Some(last) = k.checked_sub(o.a).map(|t| t.min(o.f)) else { return };
        let mut from = k.saturating_sub(o.b).max(first);
        let (mut j, mut i) = (k, o.xs.index(k));
        while j > from + o.a {
            j -= 1;
            i = o.xs.previous(i);
            if self.member(o, comb, j, i, o.eventually) {
                from = j - o.a + 1;
                break;
            }
        }
        for t in from..last + 1 {
            self.nested_decide(o, t, span);
        }
    }

    /// `k` new in `A`: the open `t` (from `first` on) whose seen part holds
    /// it and not `previous`, this frame's new member of `A` before it, and
    /// lies in `A`'s run around `k`, are decided.
    fn nested_run(
        &mut self,
        o: &Outer,
        comb: Option<&Combination>,
        k: u64,
        first: u64,
        previous: &mut Option<u64>,
        span: &mut (u64, u64),
    ) {
        let f = o.f;
        let below = previous.replace(k).map_or(0, |p| p + 1);
        let Some(last) = k.checked_sub(o.a).map(|t| t.min(f)) else { return };
        let from = k.saturating_sub(o.b).max(first).max(below.saturating_sub(o.a));
        if from > last {
            return;
        }
        let a_side = !o.eventually;
        // The run `[l, r]` of `A` around `k`, as far as those seen parts reach.
        let at = o.xs.index(k);
        let (mut l, mut i) = (k, o.xs.previous(at));
        let known = self.nested_runs(o);
        while l > from + o.a && self.member(o, comb, l - 1, i, a_side) {
            l -= 1;
            if let Some(&(first, _)) = known.iter().find(|&&(first, end)| first < l && l < end) {
                // Inside a run found before: all of it is in `A` still.
                l = first.max(from + o.a);
                i = o.xs.index(l);
            }
            i = o.xs.previous(i);
        }
        let reach = (k + o.width() as u64 - 1).min(f);
        let (mut r, mut i) = (k, o.xs.next(at));
        while r < reach && self.member(o, comb, r + 1, i, a_side) {
            r += 1;
            i = o.xs.next(i);
        }
        self.nested_keep_run(o, known, (l, r + 1));
        let from = from.max(l - o.a);
        // Windows wholly seen inside the run, then those still reaching past
        // `f` if the unseen frames agree.
        if let Some(complete) = r.checked_sub(o.b) {
            for t in from..last.min(complete) + 1 {
                self.nested_decide(o, t, span);
            }
        }
        if r == f && o.unseen_agrees() {
            for t in from.max((f + 1).saturating_sub(o.b))..last + 1 {
                self.nested_decide(o, t, span);
            }
        }
    }

    /// The two runs of `A` kept (first, end; empty if `first ≥ end`).
    fn nested_runs(&self, o: &Outer) -> [(u64, u64); 2] {
        let at = |i: usize| self.closed_word(o.base + RUNS + 2 * i);
        [(at(0), at(1)), (at(2), at(3))]
    }

    /// Keeps `run` (all in `A`): joined to the kept runs it touches, else in
    /// place of an empty one or of the older.
    fn nested_keep_run(&mut self, o: &Outer, mut kept: [(u64, u64); 2], mut run: (u64, u64)) {
        let touches = |(first, end): (u64, u64), run: (u64, u64)| first < end && run.0 <= end && first <= run.1;
        let [t0, t1] = [touches(kept[0], run), touches(kept[1], run)];
        for (k, t) in kept.iter().zip([t0, t1]) {
            if t {
                run = (run.0.min(k.0), run.1.max(k.1));
            }
        }
        let empty = |(first, end): (u64, u64)| first >= end;
        let slot = match (t0, t1) {
            (true, _) => 0,
            (false, true) => 1,
            (false, false) if empty(kept[0]) => 0,
            (false, false) if empty(kept[1]) => 1,
            (false, false) => usize::from(kept[1].1 < kept[0].1),
        };
        kept[slot] = run;
        if t0 && t1 {
            kept[1] = (0, 0);
        }
        for (i, (first, end)) in kept.into_iter().enumerate() {
            self.set_closed_word(o.base + RUNS + 4 * i, first);
            self.set_closed_word(o.base + RUNS + 4 * i + 2, end);
        }
    }

    /// Open time `t` is decided: flagged, unless it was before.
    fn nested_decide(&mut self, o: &Outer, t: u64, span: &mut (u64, u64)) {
        if let Some(w) = self.state.get_mut(o.own.slot(t) + FLAGS)
            && *w & DECIDED == 0
        {
            *w = DECIDED | NEW;
            *span = (span.0.min(t), span.1.max(t + 1));
        }
    }

    /// The next early verdict of nested spec `s` (state at `base`) from the
    /// `offset`-th time of this frame's span on, and the offset to go on from.
    #[inline(never)]
    pub(super) fn nested_verdict(&self, s: usize, base: usize, offset: u64) -> Option<(super::Verdict, u64)> {
        let (first, end) = (self.closed_word(base + SPAN_FIRST), self.closed_word(base + SPAN_END));
        if first + offset >= end {
            return None;
        }
        let f = self.tick.checked_sub(1)?;
        let o = self.outer(s, base, f)?;
        let t = (first + offset..end).find(|&t| self.state.get(o.own.slot(t) + FLAGS).is_some_and(|w| w & NEW != 0))?;
        let (lo, hi, witness) = if self.witnesses {
            let (l, h) = self.nested_bounds::<Witnessed>(&o, t);
            // The bound that decided it: `hi` of a violation, `lo` of a satisfaction.
            (l.rho, h.rho, Some(if h.rho < 0.0 { h.witness } else { l.witness }))
        } else {
            let (l, h) = self.nested_bounds_plain(&o, t);
            (l, h, None)
        };
        let v = super::Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness };
        Some((v, t + 1 - first))
    }

    /// Bounds of the root at open time `t` with witnesses: its seen part's
    /// fold of `x`'s bounds — the final part from the extrema, the open part
    /// from `x`'s ring — then the unseen frames' range end.
    fn nested_bounds<B: Bound>(&self, o: &Outer, t: u64) -> (B, B) {
        let (identity, combine) = o.fold::<B>();
        let rings = self.rings();
        // The final part from the extrema (kept in the witnesses' order), the
        // open part folded.
        let open = (o.f + 1).saturating_sub(o.x_delay);
        let start = (identity, identity);
        let start = match self.extremum::<B>(&o.extrema(), t + o.a) {
            Some(v) if t + o.a < open => (v, v),
            _ => start,
        };
        let seen = (t + o.a).max(open)..(t + o.b).min(o.f) + 1;
        if let Some((lo, hi)) = self.implicit_fold(o, seen.clone(), start) {
            return o.with_unseen(t, lo, hi);
        }
        let mut i = o.xs.index(seen.start);
        let (lo, hi) = seen.fold(start, |(lo, hi), _| {
            let (l, h) = B::read_at(&rings, &o.xs, i);
            i = o.xs.next(i);
            (combine(lo, l), combine(hi, h))
        });
        o.with_unseen(t, lo, hi)
    }

    /// `acc` folded with an implicit operand's bounds over its open times
    /// `seen` (a window's from its end, a combination's from its leaves), or
    /// `None` if `x` is in its ring.
    fn implicit_fold<B: Bound>(&self, o: &Outer, seen: core::ops::Range<u64>, acc: (B, B)) -> Option<(B, B)> {
        if let Some(inner) = &o.inner {
            return Some(self.inner_fold(o, inner, seen, acc));
        }
        let region = o.combination?;
        let mut c = Combination::NONE;
        Some(if self.load_combination(region, o.f, &mut c) {
            self.combination_fold(&c, o.eventually, seen, acc)
        } else {
            acc
        })
    }

    /// [`Monitor::nested_bounds`] over plain bounds: the seen part's ring
    /// slots read as at most two runs of words (it may wrap), the same
    /// combines in the same order.
    fn nested_bounds_plain(&self, o: &Outer, t: u64) -> (f32, f32) {
        let (identity, combine) = o.fold::<f32>();
        // The final part of the seen part from the extrema, the open part
        // (at most `x`'s delay) folded.
        let open = (o.f + 1).saturating_sub(o.x_delay);
        let mut acc = (identity, identity);
        if t + o.a < open
            && let Some(v) = self.extremum::<f32>(&o.extrema(), t + o.a)
        {
            acc = (v, v);
        }
        let seen = (t + o.a).max(open)..(t + o.b).min(o.f) + 1;
        if let Some((lo, hi)) = self.implicit_fold(o, seen.clone(), acc) {
            return o.with_unseen(t, lo, hi);
        }
        let len = seen.end.saturating_sub(seen.start) as usize;
        if len > 0 {
            let start = o.xs.index(seen.start);
            let before_wrap = len.min(o.xs.capacity().saturating_sub(start));
            for (from, n) in [(start, before_wrap), (0, len - before_wrap)] {
                let at = o.xs.slot_at(from);
                for slot in self.state.get(at..at + SLOT_WORDS as usize * n).unwrap_or(&[]).chunks_exact(3) {
                    acc = (combine(acc.0, f32::from_bits(slot[0])), combine(acc.1, f32::from_bits(slot[1])));
                }
            }
        }
        o.with_unseen(t, acc.0, acc.1)
    }

    /// `acc` combined with the fold of an implicit inner window's bounds over
    /// its open times `seen`: its bound at one end ([`Inner::fold_end`]).
    fn inner_fold<B: Bound>(&self, o: &Outer, inner: &Inner, seen: core::ops::Range<u64>, acc: (B, B)) -> (B, B) {
        if seen.is_empty() {
            return acc;
        }
        let (_, combine) = o.fold::<B>();
        let k = inner.fold_end(o.eventually, seen.start, seen.end - 1);
        let (l, h) = self.inner_bounds::<B>(inner, k, o.f);
        (combine(acc.0, l), combine(acc.1, h))
    }

    /// Bounds of nested spec `s` (state at `base`) at open time `t`: a
    /// bisection of the extrema, and the open part of its seen part folded.
    pub(super) fn nested_interval(&self, s: usize, base: usize, t: u64, f: u64) -> Option<(f32, f32)> {
        let o = self.outer(s, base, f)?;
        Some(self.nested_bounds_plain(&o, t))
    }
}
