//! Small end-to-end checks of the monitor that also run under Miri
//! (`cargo +nightly miri test -p etl-runtime --features alloc --lib`).
use super::*;
use crate::monitor::frame::{FiniteCheck, finite_check};
use crate::table::{InputKind, Metric, Sense, TableBuilder, Window};
use alloc::vec;
use alloc::vec::Vec;

mod early;

/// One node of every kind over a scalar and a 2-d input.
fn every_op_table() -> Vec<u32> {
    let mut b = TableBuilder::new();
    let s = b.input("s", InputKind::Scalar);
    let z = b.input("z", InputKind::Vector { dims: 2 });
    let t = b.target("t", 2, 1, 2, vec![1.0, 0.0, 0.0, 1.0]).unwrap();
    let sig = b.node(Op::Input { input: s }).unwrap();
    let d = b.node(Op::Dist { metric: Metric::Cos, input: z, target: t }).unwrap();
    let p = b.node(Op::Cmp { signal: sig, sense: Sense::Above, threshold: 0.0 }).unwrap();
    let q = b.node(Op::Cmp { signal: d, sense: Sense::Below, threshold: 0.5 }).unwrap();
    let w = Window { lo: 1, hi: 4 };
    let f = b.node(Op::Eventually { x: p, window: w }).unwrap();
    let g = b.node(Op::Always { x: q, window: w }).unwrap();
    let q1 = b.align(q, 1).unwrap();
    let o = b.node(Op::Once { x: q1, window: w }).unwrap();
    let h = b.node(Op::HistoricallyUnbounded { x: p }).unwrap();
    let u = b.node(Op::Until { phi: p, psi: q, window: w }).unwrap();
    let (p1, q1) = (b.align(p, 1).unwrap(), b.align(q, 1).unwrap());
    let si = b.node(Op::Since { phi: p1, psi: q1, window: w }).unwrap();
    let su = b.node(Op::SinceUnbounded { phi: p, psi: q }).unwrap();
    let fg = b.node(Op::Or { x: f, y: g }).unwrap();
    let fgu = b.node(Op::And { x: fg, y: u }).unwrap();
    b.spec("future", fgu);
    let past = b.node(Op::Or { x: o, y: h }).unwrap();
    let past = b.node(Op::And { x: past, y: si }).unwrap();
    let past = b.node(Op::Not { x: past }).unwrap();
    b.spec("past", past);
    b.spec("since", su);
    b.finish().unwrap()
}

/// A scalar and a 3-d embedding, read by one distance of `metric` to each
/// of a single target, a zero target and a set of two.
fn distance_table(metric: Metric, normalized: bool) -> Vec<u32> {
    let mut b = TableBuilder::new();
    let s = b.constrained_input("s", InputKind::Scalar, false, crate::table::Range { lo: -10.0, hi: 10.0 }).unwrap();
    let z = b.constrained_input("z", InputKind::Vector { dims: 3 }, normalized, crate::table::Range::ALL).unwrap();
    let one = b.target("one", 1, 1, 3, vec![0.6, 0.0, 0.8]).unwrap();
    let zero = b.target("zero", 1, 1, 3, vec![0.0; 3]).unwrap();
    let set = b.target("set", 2, 1, 3, vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
    let sig = b.node(Op::Input { input: s }).unwrap();
    let ds = [one, zero, set].map(|t| b.node(Op::Dist { metric, input: z, target: t }).unwrap());
    let mut f = b.node(Op::Cmp { signal: sig, sense: Sense::Above, threshold: 0.0 }).unwrap();
    for d in ds {
        let p = b.node(Op::Cmp { signal: d, sense: Sense::Below, threshold: 0.5 }).unwrap();
        f = b.node(Op::Or { x: f, y: p }).unwrap();
    }
    let g = b.node(Op::Always { x: f, window: Window { lo: 0, hi: 2 } }).unwrap();
    b.spec("g", g);
    b.finish().unwrap()
}

/// Where the distances check the embedding's values, a NaN or an infinity
/// anywhere is rejected exactly as the frame check rejects it, and changes
/// nothing; finite values that overflow are taken as before.
#[test]
fn distances_find_every_non_finite_value_the_frame_check_finds() {
    let finite = [0.6, 0.0, 0.8];
    for metric in [Metric::L1, Metric::L2, Metric::Cos, Metric::CosSim] {
        for normalized in [false, true] {
            let words = distance_table(metric, normalized);
            let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
            assert_eq!(finite_check(&table), FiniteCheck::Distances);
            let mut state = vec![0u32; table.state_words()];
            let mut fused = Monitor::new(table, &mut state).unwrap();
            let mut plain_state = vec![0u32; table.state_words()];
            let mut plain = Monitor::new(table, &mut plain_state).unwrap();
            plain.plan.finite = FiniteCheck::Frame;
            let mut frames: Vec<[f32; 4]> = vec![];
            for i in 0..4 {
                for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 3e38, -3e38, 1e20] {
                    let mut frame = [1.0, finite[0], finite[1], finite[2]];
                    frame[i] = bad;
                    frames.push(frame);
                }
                frames.push([0.5, finite[0], finite[1], finite[2]]);
            }
            for frame in &frames {
                let expected = check_frame(&table, frame);
                let a: Result<Vec<Verdict>, _> = fused.step(frame).map(Iterator::collect);
                let b: Result<Vec<Verdict>, _> = plain.step(frame).map(Iterator::collect);
                assert_eq!(a, b, "{metric:?}, frame {frame:?}");
                if let Err(e) = expected {
                    assert_eq!(a, Err(e), "{metric:?}, frame {frame:?}");
                }
            }
            assert_eq!(fused.stats(), plain.stats());
            assert!(fused.stats().rejected >= 4 * 3, "every NaN and infinity is rejected");
            assert_eq!(fused.finish().collect::<Vec<_>>(), plain.finish().collect::<Vec<_>>());
        }
    }
}

#[test]
fn every_op_steps_and_flushes_each_time_once() {
    let words = every_op_table();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let mut state = vec![0u32; table.state_words()];
    let mut m = Monitor::new(table, &mut state).unwrap();
    let mut seen = [0u64; 3];
    for k in 0..20 {
        let x = (k % 5) as f32 - 2.0;
        for v in m.step(&[x, x, 1.0]).unwrap() {
            assert_eq!(v.t, seen[v.spec.index()]);
            seen[v.spec.index()] += 1;
        }
    }
    assert_eq!(m.step(&[f32::NAN, 0.0, 0.0]).unwrap_err(), FrameError::NonFinite { index: 0 });
    assert!(matches!(m.step(&[0.0]), Err(FrameError::WrongLength { expected: 3, found: 1 })));
    for v in m.finish() {
        assert_eq!(v.t, seen[v.spec.index()]);
        seen[v.spec.index()] += 1;
    }
    assert_eq!(seen, [20; 3]);
    assert_eq!(m.stats(), Stats { frames: 20, rejected: 2 });
    assert_eq!(m.step(&[0.0, 0.0, 0.0]).unwrap_err(), FrameError::Finished);
}

#[test]
fn a_batch_is_the_same_as_single_steps_for_every_op() {
    let words = every_op_table();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let frames: Vec<f32> = (0..23).flat_map(|k| [(k % 5) as f32 - 2.0, (k % 3) as f32 - 1.0, 1.0]).collect();
    let run = |batch: Option<usize>| {
        let mut state = vec![0u32; table.state_words()];
        let mut m = Monitor::new(table, &mut state).unwrap();
        let mut out = Vec::new();
        match batch {
            None => frames.chunks(3).for_each(|f| out.extend(m.step(f).unwrap())),
            Some(per_pass) => {
                let mut scratch = vec![0u32; per_pass * m.batch_words_per_frame()];
                m.step_batch(&frames, &mut scratch, |v| out.push(v)).unwrap();
            }
        }
        out.extend(m.finish());
        out
    };
    let want = run(None);
    assert_eq!(want.len(), 3 * 23);
    for per_pass in [1, 4, 23, 50] {
        assert_eq!(run(Some(per_pass)), want, "{per_pass} frames per pass");
    }
    let mut state = vec![0u32; table.state_words()];
    let mut m = Monitor::new(table, &mut state).unwrap();
    let mut scratch = vec![0u32; 8 * m.batch_words_per_frame()];
    let partial = m.step_batch(&frames[..7], &mut scratch, |_| {});
    assert_eq!(partial, Err(BatchError::Frame { index: 2, error: FrameError::WrongLength { expected: 3, found: 1 } }));
    assert_eq!(m.stats(), Stats { frames: 2, rejected: 1 });
}

/// A scalar-only table takes the batch's column path: a bad frame stops
/// the batch exactly where single steps reject it, and the frames before
/// it are monitored the same.
#[test]
fn a_scalar_batch_stops_at_the_first_bad_frame() {
    let words = crate::doc_example_table();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    for bad_at in [0, 1, 13, 39] {
        for bad in [f32::NAN, f32::INFINITY] {
            let mut frames: Vec<f32> = (0..40).map(|k| (k % 7) as f32 / 10.0).collect();
            frames[bad_at] = bad;
            let mut state = vec![0u32; table.state_words()];
            let mut stepped = Monitor::new(table, &mut state).unwrap();
            let mut want = Vec::new();
            let mut first_error = None;
            for (k, f) in frames.chunks(1).enumerate() {
                match stepped.step(f) {
                    Ok(v) => want.extend(v),
                    Err(e) => {
                        first_error = Some(BatchError::Frame { index: k, error: e });
                        break;
                    }
                }
            }
            for per_pass in [1, 8, 64] {
                let mut state = vec![0u32; table.state_words()];
                let mut batched = Monitor::new(table, &mut state).unwrap();
                let mut scratch = vec![0u32; per_pass * batched.batch_words_per_frame()];
                let mut got = Vec::new();
                let result = batched.step_batch(&frames, &mut scratch, |v| got.push(v));
                assert_eq!(result.err(), first_error, "bad frame {bad_at}, {per_pass} per pass");
                assert_eq!(got, want);
                assert_eq!(batched.stats(), stepped.stats());
                // The rest goes on from the bad frame on, as after single steps.
                let rest: Vec<f32> = frames[bad_at + 1..].to_vec();
                batched.step_batch(&rest, &mut scratch, |v| got.push(v)).unwrap();
                assert_eq!(batched.stats().frames, 39);
            }
        }
    }
}

#[test]
fn a_dropped_flush_resumes_where_it_stopped() {
    let words = every_op_table();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let mut state = vec![0u32; table.state_words()];
    let mut m = Monitor::new(table, &mut state).unwrap();
    for _ in 0..3 {
        m.step(&[1.0, 1.0, 0.0]).unwrap().for_each(drop);
    }
    let mut got: Vec<(u32, u64)> = m.finish().take(1).map(|v| (v.spec.0, v.t)).collect();
    while let Some(v) = m.finish().next() {
        got.push((v.spec.0, v.t));
    }
    // `past` and `since` (delay 0) were final with each frame; `future` (delay 4) flushes all 3.
    assert_eq!(got, [(0, 0), (0, 1), (0, 2)]);
}

#[test]
fn storage_must_have_the_stated_size() {
    let words = every_op_table();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let mut state = vec![0u32; table.state_words() + 1];
    assert!(Monitor::new(table, &mut state).is_err());
}

#[test]
fn every_truncation_and_single_word_edit_is_handled() {
    // Every operator; and closed windows and combinations, whose state the
    // monitor derives from the table when it is built.
    // Under Miri every word's edit costs a checksum of the whole table,
    // interpreted: a sample of the words there, all of them natively.
    for (words, miri_step) in [(every_op_table(), 7), (window_table(true), 61)] {
        let step = if cfg!(miri) { miri_step } else { 1 };
        let frame_len = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap().0.frame_len();
        let frame = vec![0.5f32; frame_len];
        let bytes: &[u8] = bytemuck::cast_slice(&words);
        for len in (0..bytes.len()).step_by(4 * step) {
            assert!(MonitorTable::from_bytes(&bytes[..len]).is_err());
        }
        for i in (0..words.len()).step_by(step) {
            let mut w = words.clone();
            w[i] = w[i].wrapping_add(1);
            // The checksum refuses every edit; resealed, the edit must meet the
            // checks behind it (or step without panicking).
            assert!(MonitorTable::from_bytes(bytemuck::cast_slice(&w)).is_err(), "word {i} edited, checksum unchanged");
            crate::table::seal(&mut w);
            if let Ok((table, _)) = MonitorTable::from_bytes(bytemuck::cast_slice(&w)) {
                // Both modes: final verdicts only, and with the interval pass.
                let mut state = vec![0u32; table.state_words_with_early()];
                let mut m = Monitor::new(table, &mut state[..table.state_words()]).unwrap();
                for _ in 0..6 {
                    let _ = m.step(&frame).map(Iterator::count);
                }
                let _ = m.finish().count();
                let mut m = Monitor::with_early_verdicts(table, &mut state).unwrap();
                for k in 0..6 {
                    let _ = m.step(&frame).map(Iterator::count);
                    let _ = m.interval(SpecId(0), k);
                }
                let _ = m.finish().count();
            }
        }
    }
}

/// Every operator with witnesses (Miri runs this over the witness pass):
/// the values are the plain monitor's, and every final verdict's witness is
/// a comparison at a frame whose value, with the sign of the spec's one
/// negation, is the verdict's.
#[test]
fn witnesses_name_a_comparison_whose_value_is_the_verdicts() {
    let words = every_op_table();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let options = Options { early: false, witnesses: true };
    let mut state = vec![0u32; table.state_words_for(options)];
    let mut m = Monitor::with_options(table, &mut state, options).unwrap();
    let mut plain_state = vec![0u32; table.state_words()];
    let mut plain = Monitor::new(table, &mut plain_state).unwrap();
    let frames: Vec<[f32; 3]> = (0..24).map(|k| [(k % 5) as f32 - 2.0, (k % 3) as f32, 1.0]).collect();
    let (mut got, mut want) = (Vec::new(), Vec::new());
    for frame in &frames {
        got.extend(m.step(frame).unwrap());
        want.extend(plain.step(frame).unwrap());
    }
    got.extend(m.finish());
    want.extend(plain.finish());
    assert_eq!(got.len(), want.len());
    let mut leaves = 0;
    for (g, w) in got.iter().zip(&want) {
        assert_eq!((g.spec, g.t, g.lo.to_bits()), (w.spec, w.t, w.lo.to_bits()));
        let witness = g.witness.expect("a witness with every final verdict");
        let (Some(frame), Some(rank)) = (witness.frame(), witness.rank()) else { continue };
        let node = table.atom_node(rank).unwrap();
        let Op::Cmp { signal, sense, threshold } = table.node(node) else { panic!("{node:?}") };
        let f = frames[frame as usize];
        let s = match table.node(signal) {
            Op::Input { .. } => f[0],
            _ => crate::distance::to_target(Metric::Cos, &f[1..], &table.embeddings(crate::table::TargetId(0))),
        };
        let v = if sense == Sense::Below { robustness::pred(threshold, s) } else { robustness::pred(s, threshold) };
        assert!(v.to_bits() == g.lo.to_bits() || robustness::not(v).to_bits() == g.lo.to_bits(), "{g:?}: {v}");
        leaves += 1;
    }
    assert!(leaves > got.len() / 2, "{leaves} of {} verdicts come from a comparison", got.len());
}

/// Future windows over comparisons and combinations of them, as closed
/// specs (`closed`) or with each root also read by a node of its own (so
/// the window sweep keeps their bounds): ranges on both sides of 0 and at
/// it, so that every closed rule runs.
fn window_table(closed: bool) -> Vec<u32> {
    let mut b = TableBuilder::new();
    let bounds = crate::table::Range { lo: -1.0, hi: 1.0 };
    let s = b.constrained_input("s", InputKind::Scalar, false, bounds).unwrap();
    let r = b.constrained_input("r", InputKind::Scalar, false, bounds).unwrap();
    let (s, r) = (b.node(Op::Input { input: s }).unwrap(), b.node(Op::Input { input: r }).unwrap());
    let mut cmp = |signal, sense, threshold| b.node(Op::Cmp { signal, sense, threshold }).unwrap();
    let p = cmp(s, Sense::Above, 0.0);
    let q = cmp(r, Sense::Above, 0.25);
    let always_true = cmp(s, Sense::Above, -2.0);
    let never_true = cmp(r, Sense::Below, -2.0);
    let at_zero = cmp(s, Sense::Above, -1.0);
    let roots = [
        Op::Eventually { x: p, window: Window { lo: 0, hi: 3 } },
        Op::Always { x: q, window: Window { lo: 1, hi: 4 } },
        Op::Until { phi: p, psi: q, window: Window { lo: 0, hi: 3 } },
        Op::Until { phi: q, psi: p, window: Window { lo: 2, hi: 5 } },
        Op::Always { x: always_true, window: Window { lo: 0, hi: 2 } },
        Op::Eventually { x: never_true, window: Window { lo: 1, hi: 3 } },
        Op::Until { phi: p, psi: never_true, window: Window { lo: 0, hi: 2 } },
        Op::Always { x: at_zero, window: Window { lo: 0, hi: 3 } },
    ];
    let mut roots: Vec<NodeId> = roots.into_iter().map(|op| b.node(op).unwrap()).collect();
    // Combinations of windows (`closed_tree`), built over windows of their own.
    let f = b.node(Op::Eventually { x: p, window: Window { lo: 0, hi: 2 } }).unwrap();
    let g = b.node(Op::Always { x: q, window: Window { lo: 1, hi: 5 } }).unwrap();
    let f = b.align(f, 5).unwrap();
    let reach_avoid = b.node(Op::And { x: f, y: g }).unwrap();
    let g2 = b.node(Op::Always { x: at_zero, window: Window { lo: 1, hi: 3 } }).unwrap();
    let now = b.align(q, 3).unwrap();
    let either = b.node(Op::Or { x: g2, y: now }).unwrap();
    let f2 = b.node(Op::Eventually { x: never_true, window: Window { lo: 0, hi: 3 } }).unwrap();
    let neither = b.node(Op::Or { x: f2, y: either }).unwrap();
    let neither = b.node(Op::Not { x: neither }).unwrap();
    roots.extend([reach_avoid, neither]);
    // Windows over operands with open times (`closed_nested`): a response,
    // `F` over `G` on a range ending at zero, `G` whose unseen frames hold,
    // `F` over until.
    let later = b.node(Op::Eventually { x: q, window: Window { lo: 0, hi: 2 } }).unwrap();
    let now = b.align(p, 2).unwrap();
    let response = b.node(Op::Or { x: now, y: later }).unwrap();
    let at_zero_always = b.node(Op::Always { x: at_zero, window: Window { lo: 0, hi: 2 } }).unwrap();
    let holds_later = b.node(Op::Eventually { x: always_true, window: Window { lo: 0, hi: 2 } }).unwrap();
    let until = b.node(Op::Until { phi: p, psi: q, window: Window { lo: 0, hi: 2 } }).unwrap();
    let nested = [
        Op::Always { x: response, window: Window { lo: 0, hi: 4 } },
        Op::Eventually { x: at_zero_always, window: Window { lo: 1, hi: 3 } },
        Op::Always { x: holds_later, window: Window { lo: 1, hi: 3 } },
        Op::Always { x: holds_later, window: Window { lo: 0, hi: 3 } },
        Op::Eventually { x: until, window: Window { lo: 0, hi: 2 } },
    ];
    roots.extend(nested.into_iter().map(|op| b.node(op).unwrap()));
    // Combinations with swept leaves (`closed_tree`): a reach beside a
    // settle (`F` over `G`), a window or an until.
    let far = b.node(Op::Eventually { x: p, window: Window { lo: 0, hi: 4 } }).unwrap();
    let stays = b.node(Op::Always { x: q, window: Window { lo: 0, hi: 1 } }).unwrap();
    let settle = b.node(Op::Eventually { x: stays, window: Window { lo: 0, hi: 2 } }).unwrap();
    let settle = b.align(settle, 4).unwrap();
    let reach_settle = b.node(Op::And { x: far, y: settle }).unwrap();
    let g3 = b.node(Op::Always { x: at_zero, window: Window { lo: 0, hi: 4 } }).unwrap();
    let until2 = b.node(Op::Until { phi: q, psi: p, window: Window { lo: 0, hi: 2 } }).unwrap();
    let until2 = b.align(until2, 4).unwrap();
    let or_until = b.node(Op::Or { x: g3, y: until2 }).unwrap();
    roots.extend([reach_settle, or_until]);
    // Windows over windows over values, the inner one implicit
    // (`closed_inner`; `at_zero_always` above is one too): `G` over `G`,
    // `F` over `F` with `a > 0`.
    let inner_g = b.node(Op::Always { x: q, window: Window { lo: 1, hi: 3 } }).unwrap();
    let inner_f = b.node(Op::Eventually { x: p, window: Window { lo: 2, hi: 4 } }).unwrap();
    let g_g = b.node(Op::Always { x: inner_g, window: Window { lo: 0, hi: 2 } }).unwrap();
    let f_f = b.node(Op::Eventually { x: inner_f, window: Window { lo: 1, hi: 2 } }).unwrap();
    // A window over a combination of windows of two delays (the shorter
    // final while the combination is open; the response above is one of a
    // window and a value).
    let short = b.node(Op::Eventually { x: p, window: Window { lo: 0, hi: 1 } }).unwrap();
    let short = b.align(short, 3).unwrap();
    let long = b.node(Op::Always { x: q, window: Window { lo: 2, hi: 3 } }).unwrap();
    let both = b.node(Op::And { x: short, y: long }).unwrap();
    let g_both = b.node(Op::Always { x: both, window: Window { lo: 1, hi: 1 } }).unwrap();
    roots.extend([g_g, f_f, g_both]);
    // Past windows over windows over values, the inner one implicit
    // (`closed_past`): `O` over `F`, `H` over `G` with `a > 0`, `H` over an
    // `F` its range end decides.
    let inner_f2 = b.node(Op::Eventually { x: p, window: Window { lo: 1, hi: 4 } }).unwrap();
    let inner_g2 = b.node(Op::Always { x: q, window: Window { lo: 2, hi: 4 } }).unwrap();
    let inner_never = b.node(Op::Eventually { x: never_true, window: Window { lo: 0, hi: 4 } }).unwrap();
    let o_f = b.node(Op::Once { x: inner_f2, window: Window { lo: 0, hi: 2 } }).unwrap();
    let h_g = b.node(Op::Historically { x: inner_g2, window: Window { lo: 1, hi: 3 } }).unwrap();
    let h_never = b.node(Op::Historically { x: inner_never, window: Window { lo: 0, hi: 1 } }).unwrap();
    roots.extend([o_f, h_g, h_never]);
    for (i, &root) in roots.iter().enumerate() {
        if !closed {
            b.node(Op::Not { x: root }).unwrap();
        }
        b.spec(&alloc::format!("w{i}"), root);
    }
    b.finish().unwrap()
}

/// A closed spec's early verdicts (values, frames, witnesses) and intervals
/// are the window sweep's, bit for bit (Miri runs this over both).
#[test]
fn closed_windows_decide_as_the_window_sweep_does() {
    let (closed, swept) = (window_table(true), window_table(false));
    let (closed, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&closed)).unwrap();
    let (swept, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&swept)).unwrap();
    assert_eq!(closed.closed_specs(), 0x7f_ffff, "every spec's root is a closed window, combination or nested window");
    for s in [20, 21, 22] {
        assert!(closed.is_past_closed(SpecId(s)), "spec {s} is a past window over an implicit inner window");
    }
    // (The response's delay, 2, is within twice its root's window: kept
    // from positions, `closed_response`, and swept with witnesses.)
    for s in [11, 17, 18, 19] {
        assert!(!closed.is_partly_swept(SpecId(s)), "spec {s}'s operand is implicit");
    }
    assert_eq!(swept.closed_specs(), 0, "a root read by another node is not closed");
    let values = [0.0f32, 0.5, -0.75, 1.0, 0.25, -1.0, 0.3, -0.2, 0.0, 0.9, -0.5, 0.25];
    let frames = if cfg!(miri) { 16 } else { 200 };
    for witnesses in [false, true] {
        let options = Options { early: true, witnesses };
        let mut a_state = vec![0u32; closed.state_words_for(options)];
        let mut b_state = vec![0u32; swept.state_words_for(options)];
        let mut a = Monitor::with_options(closed, &mut a_state, options).unwrap();
        let mut b = Monitor::with_options(swept, &mut b_state, options).unwrap();
        let mut early = 0;
        for i in 0..frames {
            // Stretches of equal values too: ties, whose witness the order of
            // the witnesses picks (the oldest for a minimum).
            let frame =
                if i % 24 >= 16 { [0.25, 0.5] } else { [values[i % values.len()], values[(i * 5 + 3) % values.len()]] };
            let got: Vec<Verdict> = a.step(&frame).unwrap().collect();
            let want: Vec<Verdict> = b.step(&frame).unwrap().collect();
            assert_eq!(got, want, "frame {i}, witnesses {witnesses}");
            early += got.iter().filter(|v| !v.is_final).count();
            for s in 0..closed.spec_count() {
                for t in (i as u64).saturating_sub(7)..=i as u64 + 1 {
                    let spec = SpecId(s as u32);
                    assert_eq!(a.interval(spec, t), b.interval(spec, t), "interval({s}, {t}) after frame {i}");
                }
            }
        }
        assert!(early > frames / 2, "{early} early verdicts");
        assert_eq!(a.finish().collect::<Vec<_>>(), b.finish().collect::<Vec<_>>());
    }
}

/// Small windows of every bounded kind, aligned by delays: a table whose
/// witness state holds narrow keys with a short horizon.
fn bounded_table() -> Vec<u32> {
    let mut b = TableBuilder::new();
    let (p, q) = two_predicates(&mut b);
    let w = |lo, hi| Window { lo, hi };
    let f = b.node(Op::Eventually { x: p, window: w(0, 2) }).unwrap();
    let g = b.node(Op::Always { x: q, window: w(1, 3) }).unwrap();
    let u = b.node(Op::Until { phi: p, psi: q, window: w(0, 2) }).unwrap();
    let o = b.node(Op::Once { x: p, window: w(0, 2) }).unwrap();
    let h = b.node(Op::Historically { x: q, window: w(0, 2) }).unwrap();
    let si = b.node(Op::Since { phi: q, psi: p, window: w(0, 3) }).unwrap();
    let f = b.align(f, 3).unwrap();
    let fg = b.node(Op::And { x: f, y: g }).unwrap();
    let past = b.node(Op::Or { x: o, y: h }).unwrap();
    let past = b.node(Op::Not { x: past }).unwrap();
    let past = b.node(Op::And { x: past, y: si }).unwrap();
    let nested = b.node(Op::Always { x: past, window: w(0, 2) }).unwrap();
    b.spec("fg", fg);
    b.spec("u", u);
    b.spec("nested", nested);
    b.finish().unwrap()
}

/// The witness state's two key widths, and narrow keys whose epoch moves
/// every other frame or at other phases, give the same verdicts, witnesses
/// and intervals (Miri runs this over both widths and the epoch's moves).
#[test]
fn narrow_keys_at_any_epoch_witness_as_wide_keys_do() {
    use crate::witness::KeyWidth;
    let every = every_op_table();
    let (every, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&every)).unwrap();
    assert_eq!(every.witness_keys(), KeyWidth::Wide, "unbounded past operators keep witnesses for ever");
    let words = bounded_table();
    let (narrow, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let KeyWidth::Narrow { horizon, .. } = narrow.witness_keys() else { panic!("{:?}", narrow.witness_keys()) };
    let wide = narrow.with_witness_keys(KeyWidth::Wide);
    // A window of 2²⁷ frames leaves no room for four horizons in 31 bits.
    let mut b = TableBuilder::new();
    let s = b.input("s", InputKind::Scalar);
    let s = b.node(Op::Input { input: s }).unwrap();
    let p = b.node(Op::Cmp { signal: s, sense: Sense::Above, threshold: 0.0 }).unwrap();
    let q = b.node(Op::Cmp { signal: s, sense: Sense::Below, threshold: 0.5 }).unwrap();
    let g = b.node(Op::Always { x: p, window: Window { lo: 0, hi: 1 << 27 } }).unwrap();
    let q = b.align(q, 1 << 27).unwrap();
    let g = b.node(Op::And { x: g, y: q }).unwrap();
    b.spec("long", g);
    let long = b.finish().unwrap();
    let (long, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&long)).unwrap();
    assert_eq!(long.witness_keys(), KeyWidth::Wide);
    let values = [0.0f32, 0.5, -0.75, 1.0, 0.25, -1.0, 0.3, -0.2, 0.0, 0.9, -0.5, 0.25, 0.25];
    let frames = horizon as usize + if cfg!(miri) { 12 } else { 400 };
    let caps: &[u64] = if cfg!(miri) { &[horizon + 2] } else { &[horizon + 2, horizon + 7, 3 * horizon + 1] };
    for early in [false, true] {
        let options = Options { early, witnesses: true };
        assert!(narrow.state_words_for(options) < wide.state_words_for(options));
        let mut wide_state = vec![0u32; wide.state_words_for(options)];
        let mut want = Monitor::with_options(wide, &mut wide_state, options).unwrap();
        let mut states: Vec<Vec<u32>> = (0..=caps.len()).map(|_| vec![0u32; narrow.state_words_for(options)]).collect();
        let mut monitors: Vec<Monitor<'_, '_>> =
            states.iter_mut().map(|state| Monitor::with_options(narrow, state, options).unwrap()).collect();
        for (m, &cap) in monitors.iter_mut().skip(1).zip(caps) {
            m.lower_epoch_cap(cap);
        }
        let mut seen = 0;
        for i in 0..frames {
            let frame = [values[i % values.len()], values[(i * 5 + 3) % values.len()]];
            let expected: Vec<Verdict> = want.step(&frame).unwrap().collect();
            seen += expected.iter().filter(|v| v.witness.and_then(|w| w.frame()).is_some()).count();
            for (k, m) in monitors.iter_mut().enumerate() {
                let got: Vec<Verdict> = m.step(&frame).unwrap().collect();
                assert_eq!(got, expected, "frame {i}, early {early}, monitor {k} at epoch {}", m.epoch.frames.epoch);
                if early {
                    for s in 0..narrow.spec_count() {
                        let (spec, t) = (SpecId(s as u32), i as u64);
                        assert_eq!(m.interval(spec, t), want.interval(spec, t), "interval({s}, {t}), monitor {k}");
                    }
                }
            }
        }
        assert!(seen > frames, "{seen} verdicts name a frame");
        let tail: Vec<Verdict> = want.finish().collect();
        for (k, m) in monitors.iter_mut().enumerate() {
            assert!(k == 0 || m.epoch.frames.epoch > 0, "monitor {k}'s epoch moved");
            let mut fork_state = vec![0u32; narrow.state_words_for(options)];
            let mut fork = m.fork_into(&mut fork_state).unwrap();
            assert_eq!(fork.finish().collect::<Vec<_>>(), tail, "a fork of monitor {k}");
            assert_eq!(m.finish().collect::<Vec<_>>(), tail, "monitor {k}");
        }
    }
}

/// Scalar inputs `s` and `r`, and the predicates `p = s > 0`, `q = r > 0.25`.
fn two_predicates(b: &mut TableBuilder) -> (NodeId, NodeId) {
    let s = b.input("s", InputKind::Scalar);
    let r = b.input("r", InputKind::Scalar);
    let (s, r) = (b.node(Op::Input { input: s }).unwrap(), b.node(Op::Input { input: r }).unwrap());
    let p = b.node(Op::Cmp { signal: s, sense: Sense::Above, threshold: 0.0 }).unwrap();
    let q = b.node(Op::Cmp { signal: r, sense: Sense::Above, threshold: 0.25 }).unwrap();
    (p, q)
}

/// A closed combination of the most nodes and leaves [`ClosedTree::of`]
/// takes — four untils (swept leaves), six comparisons through delay lines,
/// nine `∧`/`∨` and a `¬` — has a walk with a step for each
/// ([`tree_walk::MAX_STEPS`]): a combination whose walk could not be built
/// would have no early verdicts. One node more is no combination.
#[test]
fn the_largest_combination_has_a_walk() {
    let mut b = TableBuilder::new();
    let s = b.input("s", InputKind::Scalar);
    let s = b.node(Op::Input { input: s }).unwrap();
    let cmp = |b: &mut TableBuilder, i: usize| {
        b.node(Op::Cmp { signal: s, sense: Sense::Above, threshold: i as f32 / 10.0 }).unwrap()
    };
    let window = Window { lo: 0, hi: 3 };
    let mut leaves = Vec::new();
    for i in 0..4 {
        let (phi, psi) = (cmp(&mut b, 2 * i), cmp(&mut b, 2 * i + 1));
        leaves.push(b.node(Op::Until { phi, psi, window }).unwrap());
    }
    for i in 8..14 {
        let c = cmp(&mut b, i);
        leaves.push(b.align(c, 3).unwrap());
    }
    let mut n = leaves[0];
    for (i, &y) in leaves.iter().enumerate().skip(1) {
        n = b.node(if i % 2 == 0 { Op::And { x: n, y } } else { Op::Or { x: n, y } }).unwrap();
    }
    let root = b.node(Op::Not { x: n }).unwrap();
    let c = cmp(&mut b, 14);
    let y = b.align(c, 3).unwrap();
    let over = b.node(Op::And { x: root, y }).unwrap();
    b.spec("largest", root);
    b.spec("over", over);
    let words = b.finish().unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let tree = ClosedTree::of(&table, root).expect("a closed combination");
    assert_eq!((tree.node_count, tree.swept_leaves()), (closed_tree::MAX_NODES, closed_tree::MAX_LEAVES));
    assert!(ClosedTree::of(&table, over).is_none());
    let walk = tree_walk::TreeWalk::of(&table, 0, root).expect("a walk of the largest combination");
    // The untils, the comparisons (a delay line is its operand's step), the
    // `∧`/`∨` and the `¬`.
    assert_eq!(walk.steps().len(), tree_walk::MAX_STEPS);
    assert_eq!(walk.steps().last().map(|s| s.kind), Some(tree_walk::Kind::Not(18)));
    assert_eq!((walk.windows().len(), walk.swept().len(), walk.delay), (0, 4, 3));
}
