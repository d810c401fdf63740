//! Early verdicts' bounds against the final values, under Miri too: the
//! past windows' extrema, the short past windows' ranges and the untils'
//! walks over operands with open times.
use super::two_predicates;
use crate::monitor::{Monitor, Options};
use crate::table::{MonitorTable, Op, SpecId, TableBuilder, Window};
use alloc::vec;
use alloc::vec::Vec;

/// Past windows over operands with open times (`past_open`: `O`, `H` and
/// `S` whose windows reach back past their operands' delay): every early
/// verdict and interval holds the final value, and intervals only narrow,
/// with and without witnesses (Miri runs this: the extrema's ring
/// arithmetic; `tests/early_oracle.rs` checks the bounds bit for bit).
#[test]
fn past_windows_over_open_operands_bound_their_final_values() {
    let mut b = TableBuilder::new();
    let (p, q) = two_predicates(&mut b);
    let soon = b.node(Op::Eventually { x: p, window: Window { lo: 0, hi: 2 } }).unwrap();
    let held = b.node(Op::Historically { x: soon, window: Window { lo: 0, hi: 4 } }).unwrap();
    let once = b.node(Op::Once { x: soon, window: Window { lo: 1, hi: 5 } }).unwrap();
    let now = b.align(q, 2).unwrap();
    let since = b.node(Op::Since { phi: now, psi: soon, window: Window { lo: 0, hi: 3 } }).unwrap();
    for (name, n) in [("held", held), ("once", once), ("since", since)] {
        b.spec(name, n);
    }
    let words = b.finish().unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    for n in [held, once, since] {
        assert!(crate::monitor::past_words(&table, n) > 0, "{n:?} takes the past sweep");
    }
    early_bounds_hold_their_final_values(table, 3, 14);
}

/// Every early verdict and interval of `table`'s first `specs` specs holds
/// the final value, and intervals only narrow, with and without witnesses,
/// over two scalar inputs (`miri_frames` of them under Miri, 120 else).
fn early_bounds_hold_their_final_values(table: MonitorTable<'_>, specs: usize, miri_frames: usize) {
    let values = [0.0f32, 0.5, -0.75, 1.0, 0.25, -1.0, 0.3, -0.2, 0.0, 0.9, -0.5, 0.25];
    let frames = if cfg!(miri) { miri_frames } else { 120 };
    for witnesses in [false, true] {
        let options = Options { early: true, witnesses };
        let mut state = vec![0u32; table.state_words_for(options)];
        let mut m = Monitor::with_options(table, &mut state, options).unwrap();
        let mut finals = vec![Vec::new(); specs];
        let (mut early, mut seen) = (Vec::new(), Vec::new());
        for i in 0..frames {
            let frame = [values[i % values.len()], values[(i * 5 + 3) % values.len()]];
            for v in m.step(&frame).unwrap() {
                if v.is_final {
                    finals[v.spec.index()].push(v.lo);
                } else {
                    early.push(v);
                }
            }
            for spec in 0..specs {
                for t in (i as u64).saturating_sub(3)..=i as u64 {
                    if let Some(range) = m.interval(SpecId(spec as u32), t) {
                        seen.push((spec, t, range));
                    }
                }
            }
        }
        for v in m.finish() {
            finals[v.spec.index()].push(v.lo);
        }
        let rho = |spec: usize, t: u64| finals[spec][t as usize];
        for v in &early {
            let value = rho(v.spec.index(), v.t);
            assert!(v.lo <= value && value <= v.hi, "{v:?} misses {value}");
            assert!(v.is_violation() || v.is_satisfaction(), "{v:?} decides nothing");
        }
        let mut last: Vec<Option<(u64, crate::table::Range)>> = vec![None; specs];
        for &(spec, t, range) in &seen {
            assert!(range.lo <= rho(spec, t) && rho(spec, t) <= range.hi, "interval({spec}, {t})");
            if let Some((pt, prev)) = last[spec]
                && pt == t
            {
                assert!(prev.lo <= range.lo && range.hi <= prev.hi, "interval({spec}, {t}) widened");
            }
            last[spec] = Some((t, range));
        }
        assert!(!early.is_empty(), "early verdicts, witnesses {witnesses}");
    }
}

/// Past windows shorter than their operands' delay (`past_part`) and an
/// until over an operand with open times (`until_sweep`), each read by
/// another spec's window so that the sweep keeps it: their bounds hold the
/// final values (Miri runs this: the ranges' and the walks' ring
/// arithmetic; `tests/early_oracle.rs` checks the bounds bit for bit).
#[test]
fn short_past_windows_and_untils_over_open_operands_bound_their_final_values() {
    let mut b = TableBuilder::new();
    let (p, q) = two_predicates(&mut b);
    let long = b.node(Op::Always { x: p, window: Window { lo: 0, hi: 12 } }).unwrap();
    let once = b.node(Op::Once { x: long, window: Window { lo: 0, hi: 2 } }).unwrap();
    let held = b.node(Op::Historically { x: long, window: Window { lo: 1, hi: 3 } }).unwrap();
    let now = b.align(q, 12).unwrap();
    let since = b.node(Op::Since { phi: long, psi: now, window: Window { lo: 0, hi: 3 } }).unwrap();
    let soon = b.node(Op::Eventually { x: q, window: Window { lo: 0, hi: 3 } }).unwrap();
    let hold = b.align(p, 3).unwrap();
    let until = b.node(Op::Until { phi: hold, psi: soon, window: Window { lo: 0, hi: 8 } }).unwrap();
    let roots = [once, held, since, until];
    for (i, &n) in roots.iter().enumerate() {
        b.spec(["s0", "s1", "s2", "s3"][i], n);
    }
    for (i, &n) in roots.iter().enumerate() {
        let over = b.node(Op::Eventually { x: n, window: Window { lo: 0, hi: 1 } }).unwrap();
        b.spec(["over0", "over1", "over2", "over3"][i], over);
    }
    let words = b.finish().unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    for n in [once, held, since] {
        assert_eq!(crate::monitor::past_words(&table, n), 0, "{n:?} is shorter than its operand's delay");
    }
    assert_eq!(table.closed_specs() & 0b1111, 0, "every root is read by another spec: swept");
    // Past the operands' delay, the ranges swept are a few of the open times.
    early_bounds_hold_their_final_values(table, 8, 30);
}

/// Untils over operands with open times that nothing else reads (lone: a
/// closing time's bounds kept only until it is decided, runs of decided ones
/// jumped over, `interval` folding such a time's window anew): their bounds
/// hold the final values and only narrow (Miri runs this: the runs' flag
/// words and the on-demand fold; `tests/early_oracle/until.rs` checks them
/// bit for bit).
#[test]
fn lone_untils_over_open_operands_bound_their_final_values() {
    let mut b = TableBuilder::new();
    let (p, q) = two_predicates(&mut b);
    let soon = b.node(Op::Eventually { x: q, window: Window { lo: 0, hi: 3 } }).unwrap();
    let hold = b.align(p, 3).unwrap();
    let until = b.node(Op::Until { phi: hold, psi: soon, window: Window { lo: 0, hi: 8 } }).unwrap();
    let kept = b.node(Op::Always { x: p, window: Window { lo: 0, hi: 4 } }).unwrap();
    let now = b.align(q, 4).unwrap();
    let other = b.node(Op::Until { phi: kept, psi: now, window: Window { lo: 0, hi: 6 } }).unwrap();
    b.spec("until", until);
    b.spec("other", other);
    let words = b.finish().unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let mut state = vec![0u32; table.state_words_with_early()];
    let m = Monitor::with_early_verdicts(table, &mut state).unwrap();
    assert_eq!(m.plan.lone_untils, 0b11, "both untils are lone");
    early_bounds_hold_their_final_values(table, 2, 40);
}

/// Early verdicts left in a dropped `Verdicts` — none taken, or the first
/// one — are discarded: every later frame's verdicts are those of a monitor
/// that took everything. A pair (`F ∧ G`, whose verdicts are found as they
/// are taken) and a combination of three windows (the walks'), with and
/// without witnesses (Miri runs this: `discard_early_verdicts`).
#[test]
fn verdicts_left_in_a_dropped_iterator_are_not_delivered_later() {
    let mut b = TableBuilder::new();
    let (p, q) = two_predicates(&mut b);
    let f = b.node(Op::Eventually { x: p, window: Window { lo: 0, hi: 2 } }).unwrap();
    let g = b.node(Op::Always { x: q, window: Window { lo: 0, hi: 4 } }).unwrap();
    let f = b.align(f, 4).unwrap();
    let pair = b.node(Op::And { x: f, y: g }).unwrap();
    // The tree's windows its own: a closed spec's nodes are read by it alone.
    let h = b.node(Op::Always { x: p, window: Window { lo: 0, hi: 3 } }).unwrap();
    let h = b.align(h, 4).unwrap();
    let g2 = b.node(Op::Always { x: q, window: Window { lo: 1, hi: 4 } }).unwrap();
    let f2 = b.node(Op::Eventually { x: q, window: Window { lo: 0, hi: 1 } }).unwrap();
    let f2 = b.align(f2, 4).unwrap();
    let either = b.node(Op::Or { x: h, y: g2 }).unwrap();
    let tree = b.node(Op::And { x: either, y: f2 }).unwrap();
    b.spec("pair", pair);
    b.spec("tree", tree);
    let words = b.finish().unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    assert!(table.is_closed(0) && table.is_closed(1), "both are closed combinations");
    let values = [0.0f32, 0.5, -0.75, 1.0, 0.25, -1.0, 0.3, -0.2, 0.0, 0.9, -0.5, 0.25];
    let frames = if cfg!(miri) { 16 } else { 60 };
    let frame = |i: usize| [values[i % values.len()], values[(i * 5 + 3) % values.len()]];
    for witnesses in [false, true] {
        let options = Options { early: true, witnesses };
        let mut all_state = vec![0u32; table.state_words_for(options)];
        let mut all = Monitor::with_options(table, &mut all_state, options).unwrap();
        let want: Vec<Vec<_>> = (0..frames).map(|i| all.step(&frame(i)).unwrap().collect()).collect();
        assert!(want.iter().flatten().any(|v| !v.is_final), "early verdicts, witnesses {witnesses}");
        for (dropped, taken) in [(5, 0), (6, 1), (9, 0), (11, 1)] {
            let mut state = vec![0u32; table.state_words_for(options)];
            let mut m = Monitor::with_options(table, &mut state, options).unwrap();
            for (i, want) in want.iter().enumerate() {
                let got: Vec<_> = if i == dropped {
                    m.step(&frame(i)).unwrap().take(taken).collect()
                } else {
                    m.step(&frame(i)).unwrap().collect()
                };
                let want = if i == dropped { &want[..taken.min(want.len())] } else { &want[..] };
                assert_eq!(got, want, "frame {i}, frame {dropped} dropped after {taken}, witnesses {witnesses}");
            }
        }
    }
}
