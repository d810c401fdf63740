//! Early verdicts of a *past window over an implicit inner window*: a spec
//! whose root is `O[a,b] x` or `H[a,b] x` with `x = F[c,d] y` or
//! `G[c,d] y`, `y` of delay 0, `x` read by nothing but the root
//! (`H[0,5] F[0,1000] p`: each of the last five frames saw `p` within the
//! next thousand). The past window sweep ([`super::past_open`]) rewrote the
//! root's `d − a` open times at every frame, and `x`'s own sweep all `d` of
//! its; here neither keeps open bounds, and a frame costs O(1) amortized.
//!
//! At frame `f` the root's open times are `t ∈ (f − D, f]` (`D = d − a`,
//! the spec's delay). Time `t`'s window `[t − b, t − a]` (clipped at 0;
//! empty if `t < a`) has a *final part* `[t − b, f − d]`, among `x`'s final
//! values, and an *open part* `[max(t − b, o), t − a]`, `o = f − d + 1` the
//! first open position of `x`. The root's bounds fold `x`'s bounds over the
//! window (`H`: `min`, `O`: `max`), so:
//!
//! - the final part's fold is the first of `x`'s *extrema* at or after
//!   `t − b` ([`super::extrema`], a bisection), and
//! - the open part's fold is `x`'s bound at one end of it
//!   ([`Inner::fold_end`]: an open `x`'s bounds are monotone in the
//!   position), from `y`'s extrema ([`super::closed_inner`]).
//!
//! Its sign follows from the positions whose sign is certain. Call *D* the
//! set whose meeting decides the root (`H`: `hi_x < 0`, `O`: `lo_x > 0`)
//! and *A* the other (all of the window in it decides the root the other
//! way). Among `x`'s final positions only the last in *D* and the last not
//! in *A* matter (windows end after them); among its open positions each
//! set is a prefix `k < hit − c` (the inner window's meeting rule) or a
//! suffix `k ≥ miss − c` (its range end agreeing) — one of each
//! ([`Inner::member`]). So the times the root has decided are a union of
//! three intervals of `t` (a prefix: `[0, a)`, whose windows are empty, and
//! those met by *D*; a suffix met by *D*; and one interval in *A*),
//! computed from six numbers in O(1) ([`Past::decided`]). A frame's newly
//! decided times are those decided now and not a frame before: at most six
//! runs, kept in the spec's state for its verdicts. Each verdict's bounds cost two bisections.
//! [`Monitor::interval`] answers the same way, O(log w).
//!
//! The window sweep's bounds are folds of the same elements (`min` and
//! `max` over bounds without NaN or `−0.0`, witnesses in one total order), so
//! these are its bounds, bit for bit: `tests/early_oracle.rs` checks every
//! record and query against the old pass.

use super::Monitor;
use super::closed::KIND;
use super::closed_inner::{self, Inner};
use super::closed_kind::ClosedKind;
use super::early::Bound;
use super::extrema::{self, Extrema};
use crate::MonitorTable;
use crate::table::{NodeId, Op, SpecId};
use crate::witness::Witnessed;

/// A past spec's words after [`KIND`]: `x`, whether the root is `O`, its
/// window, its delay (the spec's), `x`'s delay, where its extrema are
/// (`x`'s final values', then the inner window's words), the inner window
/// as decoded once (`y`, its window's start `c`, its extrema's entries,
/// whether it is `F`, the range end of `y` its unseen frames take), the last
/// final position of `x` in *D* and the last not in *A* (`u64`s, `1 +` the
/// position, 0: none), then this frame's newly decided runs: their count,
/// and each run's first time (a `u64`) and length.
const X: usize = 1;
const ROOT_MAX: usize = 2;
const WINDOW_LO: usize = 3;
const WINDOW_HI: usize = 4;
const DELAY: usize = 5;
const X_DELAY: usize = 6;
const REGION: usize = 7;
const Y: usize = 8;
const C: usize = 9;
const WIDTH: usize = 10;
const INNER_EVENTUALLY: usize = 11;
const INNER_RANGE_END: usize = 12;
const LAST_MEETS: usize = 13;
const LAST_NOT_ALL: usize = 15;
const RUN_COUNT: usize = 17;
const RUNS: usize = 18;
const RUN_WORDS: usize = 3;
/// Runs of newly decided times a frame can have: three intervals decided
/// now, less three decided a frame before, each of which splits at most one.
const MAX_RUNS: usize = 6;
/// Words of a past spec's state.
pub(super) const PAST_WORDS: usize = RUNS + RUN_WORDS * MAX_RUNS;

/// Node `x` if spec root `root` is a past window over an implicit inner
/// window: `O[a,b] x` or `H[a,b] x` with a delay, `x = F[c,d] y` or
/// `G[c,d] y` with `y` of delay 0, `x` read by no node but the root and the
/// root of no spec.
pub(crate) fn past_inner(table: &MonitorTable<'_>, root: NodeId) -> Option<NodeId> {
    let (Op::Once { x, .. } | Op::Historically { x, .. }) = table.node(root) else { return None };
    closed_inner::inner_window_of(table, root, x).filter(|_| table.node_delay(root) > 0)
}

/// Words of spec root `root`'s extrema after the closed states if it is a
/// past window over an implicit inner window ([`past_inner`]): `x`'s final
/// values' (`b − a + 1` entries of a position: the final parts an open
/// window sees), then the inner window's ([`closed_inner::inner_words`]).
/// Else 0.
pub(crate) fn past_inner_words(table: &MonitorTable<'_>, root: NodeId) -> usize {
    match (table.node(root), past_inner(table, root)) {
        (Op::Once { window, .. } | Op::Historically { window, .. }, Some(x)) => {
            extrema::words(window.width().max(1) as usize, extrema::POSITION) + closed_inner::inner_words(table, x)
        }
        _ => 0,
    }
}

/// What the root's sign depends on at a frame: the inner window's last hit
/// and miss, and the last final positions of `x` in *D* and not in *A*
/// (each `1 +` a position, 0: none).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Signs {
    hit: u64,
    miss: u64,
    meets: u64,
    not_all: u64,
}

/// A past spec at a frame.
struct Past {
    /// `O` (else `H`).
    root_max: bool,
    a: u64,
    b: u64,
    /// The spec's delay and `x`'s.
    delay: u64,
    x_delay: u64,
    inner: Inner,
    /// `x`'s final values' extrema.
    finals: Extrema,
    f: u64,
}

/// Half-open intervals of times `[first, end)`.
type Span = (u64, u64);

impl Past {
    /// The times the root has decided after frame `f` with signs `s`, as
    /// three intervals (some empty): a prefix (the empty windows `[0, a)`,
    /// then those met by *D* from `a` on), those met by *D* as a suffix, and
    /// those all in *A*.
    fn decided(&self, s: Signs, f: u64) -> [Span; 3] {
        let (a, b, c) = (self.a, self.b, self.inner.a);
        let o = (f + 1).saturating_sub(self.x_delay);
        // `x`'s open positions: the meeting prefix `k < prefix`, and the
        // suffix `k ≥ suffix` (only where its range end agrees).
        let prefix = s.hit.saturating_sub(c);
        let suffix = self.inner.agrees.then(|| s.miss.saturating_sub(c));
        // Whether *D* is the meeting prefix (`O` over `F`, `H` over `G`), or
        // the suffix and *A* the prefix.
        let d_is_prefix = self.root_max == self.inner.eventually;
        let after = |last: u64| if last > 0 { last.saturating_add(b) } else { 0 };
        // *D*: a final one in `[t − b, f − d]`, `t − b < last + 1`.
        let mut meets_end = after(s.meets);
        let mut meets_from = u64::MAX;
        // *A*: no final one outside it in `[t − b, f − d]` (for `t ≥ a`:
        // `[0, a)` is the third interval anyway).
        let mut all = (after(s.not_all), u64::MAX);
        if d_is_prefix {
            // The open part meets the prefix: its first position does.
            if o < prefix {
                meets_end = meets_end.max(prefix.saturating_add(b));
            }
            // The open part in the suffix: its first position is.
            match suffix {
                None => all.1 = 0,
                Some(q) if o < q => all.0 = all.0.max(q.saturating_add(b)),
                Some(_) => {}
            }
        } else {
            // The open part meets the suffix: its last position `t − a` does.
            if let Some(q) = suffix {
                meets_from = q.saturating_add(a);
            }
            // The open part in the prefix: its last position is.
            all.1 = prefix.saturating_add(a);
        }
        [(0, meets_end.max(a)), (meets_from, u64::MAX), all]
    }
}

/// Whether `t` lies in one of `spans`.
fn contains(spans: &[Span; 3], t: u64) -> bool {
    spans.iter().any(|&(first, end)| first <= t && t < end)
}

/// The times in `[first, f]` decided `now` and not `before` (decided a frame
/// before, over `[first, f)`; none at the first frame), as runs in time
/// order: the segments between the intervals' ends, each tested once.
fn new_runs(now: &[Span; 3], before: Option<&[Span; 3]>, first: u64, f: u64) -> ([Span; MAX_RUNS], usize) {
    let mut runs = [(0, 0); MAX_RUNS];
    let mut count = 0usize;
    let mut push = |from: u64, end: u64| match count.checked_sub(1).and_then(|i| runs.get_mut(i)) {
        Some(last) if last.1 == from => last.1 = end,
        _ => {
            if let Some(r) = runs.get_mut(count) {
                *r = (from, end);
                count += 1;
            }
        }
    };
    let was = |t: u64| t < f && before.is_some_and(|b| contains(b, t));
    if before == Some(now) {
        // The same intervals: only the newest time can be new.
        if contains(now, f) {
            push(f, f + 1);
        }
        return (runs, count);
    }
    // The segments' ends: every interval end inside `(first, f + 1)`.
    let mut ends = [0u64; 14];
    let mut n = 0;
    let inner = |v: u64| first < v && v <= f;
    for &(x, y) in now.iter().chain(before.into_iter().flatten()) {
        for v in [x, y] {
            if inner(v)
                && let Some(e) = ends.get_mut(n)
            {
                *e = v;
                n += 1;
            }
        }
    }
    for v in [f, f + 1] {
        if let Some(e) = ends.get_mut(n) {
            *e = v;
            n += 1;
        }
    }
    let ends = &mut ends[..n];
    ends.sort_unstable();
    let mut from = first;
    for &end in ends.iter() {
        if end > from {
            if contains(now, from) && !was(from) {
                push(from, end);
            }
            from = end;
        }
    }
    (runs, count)
}

impl<'t> Monitor<'t, '_> {
    /// Writes a past spec's state at `base` (its words zeroed), its extrema
    /// at `region`; the root and `x` are `mark`ed: the sweep leaves them
    /// alone.
    pub(super) fn init_past(
        &mut self,
        base: usize,
        root: NodeId,
        delay: u32,
        region: usize,
        mark: &mut impl FnMut(&mut Self, NodeId),
    ) {
        let table = self.plan.table;
        let (Some(x), Op::Once { window, .. } | Op::Historically { window, .. }) =
            (past_inner(&table, root), table.node(root))
        else {
            return;
        };
        mark(self, root);
        mark(self, x);
        // The inner window's parameters, decoded here once.
        let Some(inner) = self.inner(x, 0) else { return };
        let params = [
            (KIND, ClosedKind::Past.word()),
            (X, x.0),
            (ROOT_MAX, u32::from(matches!(table.node(root), Op::Once { .. }))),
            (WINDOW_LO, window.lo),
            (WINDOW_HI, window.hi),
            (DELAY, delay),
            (X_DELAY, table.node_delay(x)),
            (REGION, u32::try_from(region).unwrap_or(u32::MAX)),
            (Y, inner.y.0),
            (C, u32::try_from(inner.a).unwrap_or(u32::MAX)),
            (WIDTH, u32::try_from(inner.width).unwrap_or(u32::MAX)),
            (INNER_EVENTUALLY, u32::from(inner.eventually)),
            (INNER_RANGE_END, inner.range_end.to_bits()),
        ];
        for (at, word) in params {
            if let Some(w) = self.state.get_mut(base + at) {
                *w = word;
            }
        }
    }

    /// The past spec whose state is at `base`, after frame `f`.
    fn past(&self, base: usize, f: u64) -> Option<Past> {
        let words = self.state.get(base..base + RUNS)?;
        let w = |at: usize| words[at];
        let x = NodeId(w(X));
        let (a, b) = (u64::from(w(WINDOW_LO)), u64::from(w(WINDOW_HI)));
        let region = w(REGION) as usize;
        let root_max = w(ROOT_MAX) != 0;
        let width = (b.saturating_sub(a) + 1) as usize;
        let inner_region = region + extrema::words(width, extrema::POSITION);
        let (eventually, range_end) = (w(INNER_EVENTUALLY) != 0, f32::from_bits(w(INNER_RANGE_END)));
        let inner = Inner {
            eventually,
            agrees: if eventually { range_end < 0.0 } else { range_end > 0.0 },
            a: u64::from(w(C)),
            hit: self.closed_word(inner_region + closed_inner::HIT),
            miss: self.closed_word(inner_region + closed_inner::MISS),
            region: inner_region,
            y: NodeId(w(Y)),
            width: w(WIDTH) as usize,
            range_end,
        };
        Some(Past {
            root_max,
            a,
            b,
            delay: u64::from(w(DELAY)),
            x_delay: u64::from(w(X_DELAY)),
            inner,
            finals: Extrema {
                region,
                width,
                entry: extrema::POSITION,
                values: self.rings().cursor(x, f),
                max: root_max,
            },
            f,
        })
    }

    /// The signs a past spec's root depends on, from its state.
    fn past_signs(&self, base: usize, p: &Past) -> Signs {
        Signs {
            hit: p.inner.hit,
            miss: p.inner.miss,
            meets: self.closed_word(base + LAST_MEETS),
            not_all: self.closed_word(base + LAST_NOT_ALL),
        }
    }

    /// A past spec's frame `f`: the inner window and `x`'s final values moved
    /// on, then the runs of times decided now and not a frame before.
    /// Whether there is one.
    pub(super) fn past_tick(&mut self, base: usize, f: u64) -> bool {
        let Some(mut p) = self.past(base, f) else { return false };
        let before = self.past_signs(base, &p);
        self.inner_tick(&mut p.inner, f, p.x_delay);
        let first = (f + 1).saturating_sub(p.delay);
        let final_now = f.checked_sub(p.x_delay);
        // The oldest final position an open window sees.
        let lowest = first.saturating_sub(p.b);
        if self.witnesses {
            self.extrema_tick::<Witnessed>(&p.finals, lowest, final_now);
        } else {
            self.extrema_tick::<f32>(&p.finals, lowest, final_now);
        }
        if let Some(k) = final_now {
            let v = <f32 as Bound>::read(&self.rings(), &p.finals.values, k).0;
            // *D* is `x < 0` under `H`, `x > 0` under `O`; *A* the other.
            let (meets, all) = if p.root_max { (v > 0.0, v < 0.0) } else { (v < 0.0, v > 0.0) };
            if meets {
                self.set_closed_word(base + LAST_MEETS, k + 1);
            }
            if !all {
                self.set_closed_word(base + LAST_NOT_ALL, k + 1);
            }
        }
        let now = p.decided(self.past_signs(base, &p), f);
        let before = f.checked_sub(1).map(|e| p.decided(before, e));
        let (runs, count) = new_runs(&now, before.as_ref(), first, f);
        if let Some(w) = self.state.get_mut(base + RUN_COUNT) {
            *w = count as u32;
        }
        for (i, &(from, end)) in runs[..count].iter().enumerate() {
            let at = base + RUNS + RUN_WORDS * i;
            self.set_closed_word(at, from);
            if let Some(w) = self.state.get_mut(at + 2) {
                // A run lies among the open times: its length fits.
                *w = u32::try_from(end - from).unwrap_or(u32::MAX);
            }
        }
        count > 0
    }

    /// The early verdict after the first `offset` of past spec `s`'s this
    /// frame (its state at `base`), and the offset to go on from (`None`
    /// after the last).
    pub(super) fn past_verdict(&self, s: usize, base: usize, offset: u64) -> Option<(super::Verdict, Option<u64>)> {
        let count = self.state.get(base + RUN_COUNT).map_or(0, |&c| (c as usize).min(MAX_RUNS));
        let run = |i: usize| {
            let at = base + RUNS + RUN_WORDS * i;
            let from = self.closed_word(at);
            (from, from + u64::from(self.state.get(at + 2).copied().unwrap_or(0)))
        };
        // The `offset`-th time of the runs, and whether one follows.
        let mut left = offset;
        let mut found = None;
        for i in 0..count {
            let (from, end) = run(i);
            let len = end.saturating_sub(from);
            if left < len {
                found = Some((from + left, left + 1 < len || i + 1 < count));
                break;
            }
            left -= len;
        }
        let (t, more) = found?;
        let f = self.tick.checked_sub(1)?;
        let p = self.past(base, f)?;
        let (lo, hi, witness) = if self.witnesses {
            let (l, h) = self.past_bounds::<Witnessed>(&p, t);
            // The bound that decided it: `hi` of a violation, `lo` of a satisfaction.
            (l.rho, h.rho, Some(if h.rho < 0.0 { h.witness } else { l.witness }))
        } else {
            let (l, h) = self.past_bounds::<f32>(&p, t);
            (l, h, None)
        };
        let v = super::Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness };
        Some((v, more.then_some(offset + 1)))
    }

    /// Bounds of the root at open time `t`: its final part's fold from `x`'s
    /// extrema, combined with its open part's, `x`'s bound at one end.
    fn past_bounds<B: Bound>(&self, p: &Past, t: u64) -> (B, B) {
        let identity = if p.root_max { B::BOTTOM } else { B::TOP };
        let combine = |u: B, v: B| if p.root_max { u.max(v) } else { u.min(v) };
        let Some(last) = t.checked_sub(p.a) else {
            // The window before the trace: empty.
            return (identity, identity);
        };
        let start = t.saturating_sub(p.b);
        let open = (p.f + 1).saturating_sub(p.x_delay);
        let mut acc = (identity, identity);
        if start < open
            && let Some(v) = self.extremum::<B>(&p.finals, start)
        {
            acc = (v, v);
        }
        let from = start.max(open);
        if from <= last {
            let k = p.inner.fold_end(p.root_max, from, last);
            let (l, h) = self.inner_bounds::<B>(&p.inner, k, p.f);
            acc = (combine(acc.0, l), combine(acc.1, h));
        }
        acc
    }

    /// Bounds of the past spec whose state is at `base` at open time `t`
    /// after frame `f`: two bisections.
    pub(super) fn past_interval(&self, base: usize, t: u64, f: u64) -> Option<(f32, f32)> {
        let p = self.past(base, f)?;
        Some(self.past_bounds::<f32>(&p, t))
    }
}

#[cfg(test)]
mod tests {
    use super::{MAX_RUNS, Span, contains, new_runs};

    /// Every set of three intervals against every other over a small range:
    /// the runs are exactly the times decided now and not before, in order
    /// and maximal, and never more than [`MAX_RUNS`].
    #[test]
    fn new_runs_are_the_difference() {
        let mut seed = 7u64;
        let mut next = |m: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % m
        };
        // Miri runs the same cases, fewer (it interprets every step).
        for _ in 0..if cfg!(miri) { 300 } else { 20_000 } {
            let mut spans = || -> [Span; 3] {
                core::array::from_fn(|_| {
                    let x = next(24);
                    (x, if next(5) == 0 { u64::MAX } else { x + next(12) })
                })
            };
            let (now, before) = (spans(), spans());
            let (first, f) = (next(8), 8 + next(12));
            let with_before = next(4) != 0;
            let (runs, count) = new_runs(&now, with_before.then_some(&before), first, f);
            assert!(count <= MAX_RUNS);
            for t in first..=f {
                let expected = contains(&now, t) && !(with_before && t < f && contains(&before, t));
                let got = runs[..count].iter().any(|&(a, b)| a <= t && t < b);
                assert_eq!(got, expected, "t = {t}: now {now:?} before {before:?} on [{first}, {f}]");
            }
            assert!(runs[..count].iter().all(|&(a, b)| first <= a && a < b && b <= f + 1));
            for pair in runs[..count].windows(2) {
                assert!(pair[0].1 < pair[1].0, "runs apart and in order: {:?}", &runs[..count]);
            }
        }
    }
}
