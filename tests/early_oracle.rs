//! The interval pass of early verdicts against the one it replaced, kept here
//! as the oracle: every node's bounds at every open time recomputed from its
//! operands' by folding each window whole (O(delay × window) per node and
//! frame), from the same final values the monitor's value pass leaves in its
//! value slots. The monitor's early verdicts — every record, in order — and
//! every `Monitor::interval(spec, t)` answer must be the oracle's, bit for
//! bit, on random formulas over every operator, declared ranges and
//! `normalized` inputs, NaN frames, `finish`, `reset` and forks.

use crate::differential::formula;
use crate::early::{constrained, trace};
use etl::compiler::hir::Formula;
use etl::compiler::lower;
use etl::compiler::trace::Trace;
use etl::runtime::table::{NodeId, Op, SpecId};
use etl::runtime::{Monitor, MonitorTable, Options};
use proptest::prelude::*;
use std::collections::HashSet;

mod combinations;
mod past;
mod responses;
mod until;

/// The old interval pass, over a table and the final node values a monitor
/// produced (its value slots after each frame).
struct OldPass<'t> {
    table: MonitorTable<'t>,
    /// `finals[node][t]`: node values by time, as they became final.
    finals: Vec<Vec<f32>>,
    /// `(spec, t)` already decided early.
    decided: HashSet<(usize, u64)>,
    /// This frame's bounds of open times: `open[node][t - first]`.
    open: Vec<Vec<(f32, f32)>>,
    frame: Option<u64>,
}

/// An early verdict: `(spec, t, frame, lo, hi)`, bits.
type Record = (usize, u64, u64, u32, u32);

impl<'t> OldPass<'t> {
    fn new(table: MonitorTable<'t>) -> Self {
        let n = table.node_count();
        OldPass { table, finals: vec![vec![]; n], decided: HashSet::new(), open: vec![vec![]; n], frame: None }
    }

    fn base(&self, mut x: NodeId) -> NodeId {
        while let Op::Delay { x: inner, .. } = self.table.node(x) {
            x = inner;
        }
        x
    }

    fn first_open(&self, n: NodeId, f: u64) -> u64 {
        (f + 1).saturating_sub(self.table.node_delay(n) as u64)
    }

    /// `[lo, hi]` of operand `x` at time `k ≤ f`.
    fn bounds(&self, x: NodeId, k: u64, f: u64) -> (f32, f32) {
        let x = self.base(x);
        let first = self.first_open(x, f);
        if k < first {
            let v = self.finals[x.index()][k as usize];
            (v, v)
        } else {
            self.open[x.index()][(k - first) as usize]
        }
    }

    /// After frame `f`, with the monitor's value slots: the early verdicts of this frame.
    fn frame(&mut self, f: u64, slots: &[u32]) -> Vec<Record> {
        let table = self.table;
        self.frame = Some(f);
        for (i, &slot) in slots.iter().enumerate().take(table.node_count()).skip(table.signal_count()) {
            let n = NodeId(i as u32);
            let d = table.node_delay(n) as u64;
            if f >= d && !matches!(table.node(n), Op::Delay { .. }) {
                assert_eq!(self.finals[i].len() as u64, f - d, "node {i}: one final value per frame");
                self.finals[i].push(f32::from_bits(slot));
            }
            // Delay lines have no bounds of their own; a node no one reads keeps none.
            if matches!(table.node(n), Op::Delay { .. }) || table.node_ring_capacity(n) == 0 {
                continue;
            }
            let first = self.first_open(n, f);
            let bounds: Vec<(f32, f32)> = (first..=f).map(|t| self.open_bounds(n, t, f)).collect();
            self.open[i] = bounds;
        }
        let mut records = vec![];
        for s in 0..table.spec_count() {
            let spec = table.spec(SpecId(s as u32));
            let first = self.first_open(spec.root, f);
            for t in first..=f {
                let (lo, hi) = self.bounds(spec.root, t, f);
                if (lo > 0.0 || hi < 0.0) && self.decided.insert((s, t)) {
                    records.push((s, t, f, lo.to_bits(), hi.to_bits()));
                }
            }
        }
        records
    }

    /// The old `open_times`, for one time.
    fn open_bounds(&self, n: NodeId, t: u64, f: u64) -> (f32, f32) {
        let range = |x: NodeId| self.table.node_range(x);
        let b = |x: NodeId, k: u64| self.bounds(x, k, f);
        let (min, max) = (|a: f32, b: f32| if b < a { b } else { a }, |a: f32, b: f32| if b > a { b } else { a });
        let (top, bottom) = (f32::INFINITY, f32::NEG_INFINITY);
        match self.table.node(n) {
            Op::Not { x } => {
                let (l, h) = b(x, t);
                (0.0 - h, 0.0 - l)
            }
            Op::And { x, y } => {
                let ((a, bb), (c, e)) = (b(x, t), b(y, t));
                (min(a, c), min(bb, e))
            }
            Op::Or { x, y } => {
                let ((a, bb), (c, e)) = (b(x, t), b(y, t));
                (max(a, c), max(bb, e))
            }
            op @ (Op::Eventually { x, window } | Op::Always { x, window }) => {
                let is_max = matches!(op, Op::Eventually { .. });
                let (mut lo, mut hi) = if is_max { (bottom, bottom) } else { (top, top) };
                let last = (t + window.hi as u64).min(f);
                for k in t + window.lo as u64..=last {
                    let (l, h) = b(x, k);
                    (lo, hi) = if is_max { (max(lo, l), max(hi, h)) } else { (min(lo, l), min(hi, h)) };
                }
                if t + window.hi as u64 > f {
                    if is_max { hi = max(hi, range(x).hi) } else { lo = min(lo, range(x).lo) }
                }
                (lo, hi)
            }
            op @ (Op::Once { x, window } | Op::Historically { x, window }) => {
                let is_max = matches!(op, Op::Once { .. });
                let (mut lo, mut hi) = if is_max { (bottom, bottom) } else { (top, top) };
                if t >= window.lo as u64 {
                    for k in t.saturating_sub(window.hi as u64)..=t - window.lo as u64 {
                        let (l, h) = b(x, k);
                        (lo, hi) = if is_max { (max(lo, l), max(hi, h)) } else { (min(lo, l), min(hi, h)) };
                    }
                }
                (lo, hi)
            }
            op @ (Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x }) => {
                // The running aggregate over every final operand value, then the open ones up to `t`.
                let once = matches!(op, Op::OnceUnbounded { .. });
                let x = self.base(x);
                let fold = |acc: f32, v: f32| if once { max(acc, v) } else { min(acc, v) };
                let start = if once { bottom } else { top };
                let done = self.finals[x.index()].iter().fold(start, |a, &v| fold(a, v));
                let (mut lo, mut hi) = (done, done);
                for k in self.first_open(x, f)..=t {
                    let (l, h) = b(x, k);
                    (lo, hi) = (fold(lo, l), fold(hi, h));
                }
                (lo, hi)
            }
            Op::SinceUnbounded { phi, psi } => {
                let mut run = (bottom, bottom);
                for k in 0..=t {
                    let ((pl, ph), (ql, qh)) = (b(phi, k), b(psi, k));
                    run = (max(ql, min(pl, run.0)), max(qh, min(ph, run.1)));
                }
                run
            }
            Op::Until { phi, psi, window } => {
                let (mut lo, mut hi) = (bottom, bottom);
                let (mut hold_lo, mut hold_hi) = (top, top);
                let last = (t + window.hi as u64).min(f);
                for k in t + window.lo as u64..=last {
                    let ((pl, ph), (ql, qh)) = (b(phi, k), b(psi, k));
                    lo = max(lo, min(ql, hold_lo));
                    hi = max(hi, min(qh, hold_hi));
                    hold_lo = min(hold_lo, pl);
                    hold_hi = min(hold_hi, ph);
                }
                if t + window.hi as u64 > f {
                    hi = max(hi, min(range(psi).hi, hold_hi));
                }
                (lo, hi)
            }
            Op::Since { phi, psi, window } => {
                let (mut lo, mut hi) = (bottom, bottom);
                if t >= window.lo as u64 {
                    let (mut hold_lo, mut hold_hi) = (top, top);
                    let newest = t - window.lo as u64;
                    for k in (t.saturating_sub(window.hi as u64)..=newest).rev() {
                        let ((pl, ph), (ql, qh)) = (b(phi, k), b(psi, k));
                        lo = max(lo, min(ql, hold_lo));
                        hi = max(hi, min(qh, hold_hi));
                        hold_lo = min(hold_lo, pl);
                        hold_hi = min(hold_hi, ph);
                    }
                }
                (lo, hi)
            }
            Op::Const { .. } | Op::Cmp { .. } | Op::Input { .. } | Op::Dist { .. } | Op::Delay { .. } => {
                unreachable!("no open times: delay 0")
            }
        }
    }

    /// The old `Monitor::interval`: the ring's content for `t`.
    fn interval(&self, s: usize, t: u64) -> Option<(u32, u32)> {
        let f = self.frame?;
        let root = self.table.spec(SpecId(s as u32)).root;
        let cap = self.table.node_ring_capacity(root) as u64;
        if t > f || t + cap <= f || cap == 0 {
            return None;
        }
        let (lo, hi) = self.bounds(root, t, f);
        Some((lo.to_bits(), hi.to_bits()))
    }
}

/// What happens to the monitor between frames.
#[derive(Clone, Debug)]
enum Event {
    Frame(usize),
    /// A frame whose `Verdicts` is dropped after its first `k` verdicts
    /// (final and early): those left are discarded, and the next frames'
    /// are the oracle's (which decides each time once, whatever is taken).
    Partly(usize, usize),
    /// A frame with a NaN: rejected, nothing changes.
    Nan,
    /// The monitor continues in a copy of its state.
    Fork,
    /// `finish` (its verdicts final, no early ones, no intervals), then `reset`.
    FinishAndReset,
    /// `reset` in the middle of the trace.
    Reset,
}

fn run(formulas: Vec<Formula>, trace: &Trace, events: &[Event]) {
    let program = constrained(formulas);
    let words = lower::lower(&program).unwrap_or_else(|d| panic!("{d:?}"));
    run_table(&words, trace, events);
}

/// [`run`] over a compiled table.
fn run_table(words: &[u32], trace: &Trace, events: &[Event]) {
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let size = table.state_words_with_early();
    // Each fork takes storage of its own for the rest of the case (leaked:
    // a few small buffers per case).
    let storage = || -> &'static mut [u32] { Box::leak(vec![0u32; size].into_boxed_slice()) };
    let mut snapshot = vec![0u32; size];
    let mut oracle = OldPass::new(table);
    let frames: Vec<&[f32]> = trace.frames().collect();
    let mut m = Monitor::with_early_verdicts(table, storage()).unwrap();
    // With witnesses too: the same records, each naming what decided it
    // (tests/explain.rs checks what the witnesses say).
    let with_witnesses = Options { early: true, witnesses: true };
    let witness_size = table.state_words_for(with_witnesses);
    let witness_storage = || -> &'static mut [u32] { Box::leak(vec![0u32; witness_size].into_boxed_slice()) };
    let mut w = Monitor::with_options(table, witness_storage(), with_witnesses).unwrap();
    let mut f = 0u64;
    for event in events {
        match *event {
            Event::Frame(i) if !frames.is_empty() => {
                let frame = frames[i % frames.len()];
                let got: Vec<Record> = m
                    .step(frame)
                    .expect("a valid frame")
                    .filter(|v| !v.is_final)
                    .map(|v| (v.spec.index(), v.t, v.frame, v.lo.to_bits(), v.hi.to_bits()))
                    .collect();
                m.fork_into(&mut snapshot).unwrap();
                let want = oracle.frame(f, &snapshot[..table.node_count()]);
                assert_eq!(got, want, "early verdicts of frame {f}");
                let witnessed: Vec<Record> = w
                    .step(frame)
                    .expect("a valid frame")
                    .filter(|v| !v.is_final)
                    .inspect(|v| assert!(v.witness.is_some(), "{v:?} names no witness"))
                    .map(|v| (v.spec.index(), v.t, v.frame, v.lo.to_bits(), v.hi.to_bits()))
                    .collect();
                assert_eq!(witnessed, want, "early verdicts with witnesses of frame {f}");
                for s in 0..table.spec_count() {
                    let d = table.spec(SpecId(s as u32)).delay as u64 + 2;
                    for t in f.saturating_sub(d)..=f + 1 {
                        let got = m.interval(SpecId(s as u32), t).map(|r| (r.lo.to_bits(), r.hi.to_bits()));
                        assert_eq!(got, oracle.interval(s, t), "interval(spec {s}, t {t}) after frame {f}");
                    }
                }
                f += 1;
            }
            Event::Partly(i, k) if !frames.is_empty() => {
                let frame = frames[i % frames.len()];
                let early = |v: &etl::runtime::Verdict| !v.is_final;
                let record = |v: etl::runtime::Verdict| (v.spec.index(), v.t, v.frame, v.lo.to_bits(), v.hi.to_bits());
                let got: Vec<Record> =
                    m.step(frame).expect("a valid frame").take(k).filter(early).map(record).collect();
                m.fork_into(&mut snapshot).unwrap();
                let want = oracle.frame(f, &snapshot[..table.node_count()]);
                assert_eq!(got, want[..got.len()], "the early verdicts taken of frame {f}");
                let witnessed: Vec<Record> =
                    w.step(frame).expect("a valid frame").take(k).filter(early).map(record).collect();
                assert_eq!(witnessed, want[..witnessed.len()], "the early verdicts with witnesses taken of frame {f}");
                f += 1;
            }
            Event::Frame(_) | Event::Partly(..) => {}
            Event::Nan => {
                let mut bad = frames.first().map_or(vec![0.0; table.frame_len()], |x| x.to_vec());
                if let Some(x) = bad.first_mut() {
                    *x = f32::NAN;
                }
                assert!(m.step(&bad).is_err(), "a NaN frame is rejected");
                assert!(w.step(&bad).is_err(), "a NaN frame is rejected");
            }
            Event::Fork => {
                m = m.fork_into(storage()).unwrap();
                w = w.fork_into(witness_storage()).unwrap();
            }
            Event::Reset => {
                m.reset();
                w.reset();
                oracle = OldPass::new(table);
                f = 0;
            }
            Event::FinishAndReset => {
                assert!(m.finish().all(|v| v.is_final), "no early verdicts in the flush");
                assert!(m.interval(SpecId(0), f.saturating_sub(1)).is_none(), "no intervals once finished");
                m.reset();
                assert!(w.finish().all(|v| v.is_final), "no early verdicts in the flush");
                w.reset();
                oracle = OldPass::new(table);
                f = 0;
            }
        }
    }
}

fn events() -> impl Strategy<Value = Vec<Event>> {
    let event = prop_oneof![
        40 => any::<usize>().prop_map(Event::Frame),
        2 => (any::<usize>(), 0..3usize).prop_map(|(i, k)| Event::Partly(i, k)),
        1 => Just(Event::Nan),
        1 => Just(Event::Fork),
        1 => Just(Event::FinishAndReset),
        1 => Just(Event::Reset),
    ];
    proptest::collection::vec(event, 0..160)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn early_verdicts_and_intervals_are_the_old_passes(
        formulas in proptest::collection::vec(formula(true), 1..3),
        trace in trace(),
        events in events(),
    ) {
        run(formulas, &trace, &events);
    }
}

/// Windows whose operand ranges end exactly at 0, or on one side of it (the
/// closed windows' "decided as it opens" rule and its boundary), on every
/// operator, against the old pass: random traces rarely land there.
#[test]
fn windows_over_ranges_ending_at_zero_are_the_old_passes() {
    let src = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               spec g_zero = G[0, 3] (x >= 0)\n\
               spec g_above = G[1, 3] (x >= -0.5)\n\
               spec f_zero = F[0, 3] (x <= 0)\n\
               spec f_below = F[1, 4] (x <= -0.5)\n\
               spec u_zero = (y > 0) U[0, 3] (x <= 0)\n\
               spec u_below = (y > 0) U[1, 3] (x <= -0.5)\n\
               spec u_mixed = (x >= 0.5) U[0, 4] (y > 0.25)\n";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let values = [0.0f32, 0.5, 1.0, 0.25, 0.0, 0.75, 1.0, 0.0];
    let frames: Vec<f32> = (0..40).flat_map(|i| [values[i % 8], values[(i * 3 + 1) % 8] * 2.0 - 1.0]).collect();
    run_then_reset(&words, 2, frames, 12);
}

/// Windows over operands with open times (each root a nested closed spec:
/// `monitor/closed_nested.rs`) — a response, `F` over `G`, `G` whose unseen
/// frames hold (with `a > 0` and `a = 0`), windows three deep, `F` over
/// until — on ranges ending at 0 or on one side of it, against the old pass.
#[test]
fn windows_over_open_operands_are_the_old_passes() {
    let src = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               spec response = G[0, 4] ((y > 0) -> F[0, 2] (x >= 0.5))\n\
               spec holds_open = G[1, 3] (F[0, 2] (x >= -0.5))\n\
               spec holds_now = G[0, 3] (F[0, 2] (x >= -0.5))\n\
               spec f_over_g = F[0, 3] (G[0, 2] (x >= 0))\n\
               spec f_over_g_below = F[1, 3] (G[1, 2] (x <= -0.5))\n\
               spec deep = G[0, 2] (F[0, 2] (G[0, 1] (y > 0)))\n\
               spec over_until = F[0, 2] ((y > 0) U[0, 2] (x >= 0.5))\n";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    assert_eq!(table.closed_specs(), 0x7f, "every root is a window over an operand with open times");
    run_hand_written(&words);
}

/// Windows over windows over operands of delay 0, or over combinations of
/// such windows and values (the operand implicit:
/// `monitor/closed_inner.rs`) — `F` over `G`, `G` over `F`, each over its
/// own kind, with `a > 0` inside and out, an inner window longer than the
/// outer, range ends that decide the inner window's open times (`G` over
/// values all above 0, `F` over values all below), a response, windows of
/// different delays side by side (the shorter one final while the
/// combination is open), under `¬` — against the old pass; and with a
/// combination no longer than twice the root's window, the inner window
/// read twice, or a spec's root, the sweep keeps it as before.
#[test]
fn windows_over_implicit_inner_windows_are_the_old_passes() {
    let src = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               spec f_g = F[0, 3] (G[0, 9] (y > -0.25))\n\
               spec g_f = G[0, 2] (F[0, 11] (x >= 0.75))\n\
               spec g_g = G[1, 4] (G[2, 8] (y < 0.9))\n\
               spec f_f = F[2, 5] (F[3, 7] (y > 0.6))\n\
               spec long_inner = F[0, 1] (G[0, 14] (x > 0.05))\n\
               spec g_holds = F[0, 3] (G[1, 6] (x >= -0.5))\n\
               spec f_fails = G[0, 3] (F[1, 6] (x <= -0.5))\n\
               spec f_holds_in = G[2, 4] (F[0, 5] (x >= -0.5))\n\
               spec response = G[0, 2] ((y > 0) -> F[0, 8] (x >= 0.5))\n\
               spec mixed_or = G[0, 1] (F[0, 2] (x >= 0.75) || G[1, 6] (y > -0.5))\n\
               spec mixed_and = F[1, 2] (G[0, 5] (y > 0) && F[1, 2] (x > 0.5))\n\
               spec negated = F[0, 1] (!(F[0, 5] (x > 0.6)) || (y < 0))\n\
               spec three = G[0, 1] (F[0, 1] (x > 0.5) && (G[2, 5] (y > -0.9) || F[0, 3] (y > 0.5)))\n\
               spec short_response = G[0, 5] ((y > 0) -> F[0, 3] (x >= 0.5))\n\
               spec guard = G[0, 1] ((F[1, 6] (x >= 0.9)) -> (y > 0))\n\
               spec guard_late = F[0, 1] ((G[2, 7] (x < 0.8)) && (y > -0.5))\n\
               spec twice_a = F[0, 2] (G[0, 5] (x >= 0.5))\n\
               spec twice_b = G[0, 4] (G[0, 5] (x >= 0.5))\n\
               spec inner_root = G[0, 6] (y > 0)\n\
               spec over_root = F[0, 3] (G[0, 6] (y > 0))\n";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    // `inner_root` is read by `over_root`: not closed.
    assert_eq!(table.closed_specs(), 0b1011_1111_1111_1111_1111, "every root but the shared inner window is closed");
    for s in [14, 15] {
        assert!(!table.is_partly_swept(SpecId(s)), "spec {s}'s operand is implicit");
    }
    for s in 0..13 {
        assert!(!table.is_partly_swept(SpecId(s)), "spec {s}'s operand is implicit");
    }
    // A combination of delay at most twice the root's window is swept
    // (`closed_inner::implicit_inner`), as are inner windows read twice.
    for s in [13, 16, 17, 19] {
        assert!(table.is_partly_swept(SpecId(s)), "spec {s}'s operand is swept");
    }
    run_hand_written(&words);
}

/// [`run_table`] over every frame of `frames` (`width` floats each), then
/// the trace finished and the monitor reset, then its first `again` frames
/// once more.
fn run_then_reset(words: &[u32], width: usize, frames: Vec<f32>, again: usize) {
    let count = frames.len() / width;
    let trace = Trace::from_frames(width, frames);
    let events: Vec<Event> =
        (0..count).map(Event::Frame).chain([Event::FinishAndReset]).chain((0..again).map(Event::Frame)).collect();
    run_table(words, &trace, &events);
}

/// Verdicts left in a dropped `Verdicts` (none taken, or only the first one
/// or two) are discarded: the next frames' early verdicts are the oracle's,
/// which decides each time once whatever was taken. A combination's are
/// found as they are taken (and their times flagged decided then): before
/// the monitor took what was left ahead of the next tick, a time left once
/// was a candidate again at a later frame and came then, with that frame's
/// bounds. Over a pair, a combination of three windows, a response, a
/// nested window, a lone until, a since and windows on the sweep, with and
/// without witnesses; every third frame dropped after 0, 1 or 2 verdicts.
#[test]
fn verdicts_left_in_a_dropped_iterator_are_discarded() {
    let src = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               spec pair = F[0, 5] (x > 0.5) && G[0, 8] (y > -0.5)\n\
               spec tree = G[0, 5] (x > 0.2 || F[0, 3] (y > 0)) && F[0, 4] (y > 0.5)\n\
               spec response = G[0, 6] (x > 0.5 -> F[0, 3] (y > 0))\n\
               spec nested = G[0, 4] (F[0, 3] (y > 0.5))\n\
               spec lone = (F[0, 3] (x > 0.5)) U[0, 4] (y > 0.5)\n\
               spec since = (x > 0.1) S[0, 5] (y > 0.5)\n\
               spec swept = F[0, 4] (y > 0.25)\n\
               spec over_swept = G[0, 3] (F[0, 4] (y > 0.25))\n";
    let words = with_swept_specs(src, &[6]);
    let values = [0.0f32, 0.5, 1.0, 0.25, 0.0, 0.75, 1.0, 0.0, 0.6, 0.1];
    let frames: Vec<f32> = (0..90).flat_map(|i| [values[i % 10], values[(i * 3 + 1) % 10] * 2.0 - 1.0]).collect();
    let events: Vec<Event> =
        (0..90).map(|i| if i % 3 == 1 { Event::Partly(i, i / 3 % 3) } else { Event::Frame(i) }).collect();
    run_table(&words, &Trace::from_frames(2, frames), &events);
}

/// `¬`, `∧`, `∨` that the window sweep keeps (each another spec's operand),
/// over a value and a window swept by the part that changed, or over two
/// windows — they rewrite only the times their operands wrote, and those
/// flagged new a frame before — against the old pass: every record once,
/// every interval. Spec roots on the sweep, so a time flagged new twice
/// would be reported twice.
#[test]
fn booleans_over_swept_windows_are_the_old_passes() {
    let src = "input x: f32 in [-1, 1]\n\
               input z: f32\n\
               spec or_now = (x <= 0) || F[0, 5] (z > 0.5)\n\
               spec over_or = G[0, 3] ((x <= 0) || F[0, 5] (z > 0.5))\n\
               spec and_now = (x > 0.5) && G[0, 4] (z > -0.5)\n\
               spec over_and = F[0, 2] ((x > 0.5) && G[0, 4] (z > -0.5))\n\
               spec not_late = !(F[1, 4] (z > 0.25))\n\
               spec over_not = G[0, 2] (!(F[1, 4] (z > 0.25)))\n\
               spec two = F[0, 3] (z > 0) || G[0, 5] (x > -0.5)\n\
               spec over_two = G[0, 2] (F[0, 3] (z > 0) || G[0, 5] (x > -0.5))\n";
    let words = with_swept_specs(src, &[0, 2, 4, 6]);
    // `z` back and forth (a window's walk stops after a few times while the
    // boolean above it changes elsewhere), rising for a stretch, falling;
    // `x` over its range.
    let frames: Vec<f32> = (0..100)
        .flat_map(|i| {
            let z = match i {
                40..60 => (i - 40) as f32 / 8.0 - 1.0,
                60..70 => 1.5 - (i - 60) as f32 / 4.0,
                _ => [0.75, -0.25, 0.3, 1.5, -1.0, 0.6, 0.0, 0.55][(i * 5) % 8],
            };
            [[0.0f32, 0.75, 1.0, -0.5, -1.0, 0.25, 0.6][(i * 3) % 7], z]
        })
        .collect();
    run_then_reset(&words, 2, frames, 15);
}

/// [`booleans_over_swept_windows_are_the_old_passes`] behind delay lines
/// (a table the loader takes but the compiler does not write): an `∨` of
/// delay 6 over `F[0,3] z` and a comparison, each through a delay line, so
/// that the window's value becomes final at one of the `∨`'s open times —
/// which the `∨` must rewrite although the window's walk did not reach it.
#[test]
fn booleans_over_delayed_windows_are_the_old_passes() {
    use etl::runtime::table::{InputKind, Sense, TableBuilder, Window};
    let mut b = TableBuilder::new();
    let (x, z) = (b.input("x", InputKind::Scalar), b.input("z", InputKind::Scalar));
    let (x, z) = (b.node(Op::Input { input: x }).unwrap(), b.node(Op::Input { input: z }).unwrap());
    let low = b.node(Op::Cmp { signal: x, sense: Sense::Below, threshold: 0.0 }).unwrap();
    let high = b.node(Op::Cmp { signal: z, sense: Sense::Above, threshold: 0.5 }).unwrap();
    let f = b.node(Op::Eventually { x: high, window: Window { lo: 0, hi: 3 } }).unwrap();
    let (f6, low6) = (b.align(f, 6).unwrap(), b.align(low, 6).unwrap());
    let or = b.node(Op::Or { x: low6, y: f6 }).unwrap();
    let not = b.node(Op::Not { x: f6 }).unwrap();
    let over_or = b.node(Op::Always { x: or, window: Window { lo: 0, hi: 2 } }).unwrap();
    let over_not = b.node(Op::Eventually { x: not, window: Window { lo: 0, hi: 2 } }).unwrap();
    b.spec("or_delayed", or);
    b.spec("over_or", over_or);
    b.spec("not_delayed", not);
    b.spec("over_not", over_not);
    let words = b.finish().unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    assert_eq!(table.node_delay(or), 6);
    assert_eq!(table.closed_specs() & 0b101, 0, "the ∨ and the ¬ are read by another spec: swept");
    let frames: Vec<f32> = (0..80)
        .flat_map(|i| {
            [[0.5f32, -0.25, 1.0, -1.0, 0.0, 0.75][(i * 5) % 6], [0.75, -0.5, 0.6, 0.25, 1.5, 0.0, -1.0][(i * 3) % 7]]
        })
        .collect();
    run_then_reset(&words, 2, frames, 15);
}

/// The table of `src`, whose specs `swept` are each read by another spec
/// (so no closed spec keeps them: the window sweep does).
fn with_swept_specs(src: &str, swept: &[usize]) -> Vec<u32> {
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    for s in swept {
        assert_eq!(table.closed_specs() >> s & 1, 0, "spec {s} is read by another: swept");
    }
    words
}

/// [`run_table`] over a hand-written table of inputs `x` in `[0, 1]` and `y`
/// in `[-1, 1]`: 60 frames that touch 0 and both range ends, the trace
/// finished and the monitor reset, then 12 frames more.
fn run_hand_written(words: &[u32]) {
    let values = [0.0f32, 0.5, 1.0, 0.25, 0.0, 0.75, 1.0, 0.0, 0.6, 0.1];
    let frames: Vec<f32> = (0..60).flat_map(|i| [values[i % 10], values[(i * 3 + 1) % 10] * 2.0 - 1.0]).collect();
    run_then_reset(words, 2, frames, 12);
}

/// 90 frames of `(x, z)`: `z` rising for a stretch (every open time of a
/// window over it changes), then falling, then back and forth; `x` over its
/// range `[-1, 1]`.
fn rising_then_falling() -> Vec<f32> {
    (0..90)
        .flat_map(|i| {
            let z = match i {
                0..30 => i as f32 / 10.0 - 1.0,
                30..50 => 3.0 - (i - 30) as f32 / 5.0,
                _ => [0.75, -0.25, 0.25, 1.5, -1.0, 0.6][i % 6],
            };
            [[0.0f32, 0.5, 1.0, -0.5, -1.0, 0.25, 0.75][(i * 3) % 7], z]
        })
        .collect()
}

/// Windows over values that the window sweep keeps (each is another spec's
/// root or operand, so no closed spec keeps it: `monitor/sweep.rs`'s walk
/// back from the newest time, which rewrites only the times whose bounds
/// the newest value changes and those flagged new a frame before) — with
/// `a = 0`, `a = 1` and `a ≥ 2`, over ranges whose end decides a time as it
/// opens, over unbounded and rising inputs — against the old pass: every
/// record once, every interval.
#[test]
fn swept_windows_over_values_are_the_old_passes() {
    let src = "input x: f32 in [-1, 1]\n\
               input z: f32\n\
               spec f_now = F[0, 6] (z > 0.5)\n\
               spec over_f_now = G[0, 3] (F[0, 6] (z > 0.5))\n\
               spec g_late = G[1, 5] (z > -0.5)\n\
               spec over_g_late = F[0, 2] (G[1, 5] (z > -0.5))\n\
               spec f_opens_failed = F[2, 6] (x >= 1.5)\n\
               spec over_f_opens = G[0, 2] (F[2, 6] (x >= 1.5))\n\
               spec g_opens_held = G[3, 7] (x >= -1.5)\n\
               spec over_g_opens = F[0, 3] (G[3, 7] (x >= -1.5))\n";
    let words = with_swept_specs(src, &[0, 2, 4, 6]);
    run_then_reset(&words, 2, rising_then_falling(), 15);
}

/// [`run_table`] over `src` compiled, on two-input frames of `values`
/// (indices into levels from −1 to 1, each a threshold of the generators or
/// between two).
fn run_levels(src: &str, values: &[(usize, usize)], events: &[Event]) {
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let level = [-1.0f32, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0];
    let frames = values.iter().flat_map(|&(i, j)| [level[i], level[j]]).collect();
    run_table(&words, &Trace::from_frames(2, frames), events);
}

/// A source over inputs `x` and `y` (each in `[-1, 1]` if `ranged`) with
/// the specs `each(i, spec)` writes for each of `specs`.
fn two_input_source(ranged: bool, specs: &[String], each: impl Fn(usize, &str) -> String) -> String {
    let range = if ranged { " in [-1, 1]" } else { "" };
    let mut src = format!("input x: f32{range}\ninput y: f32{range}\n");
    for (i, spec) in specs.iter().enumerate() {
        src += &each(i, spec);
    }
    src
}
