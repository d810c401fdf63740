//! The streaming runtime against the reference evaluator, on random formulas
//! and random traces: every `(spec, t, ρ)` equal, bitwise.

use etl::compiler::hir::{Formula, FormulaKind, Input, Program, Signal, Spec, Target, Unary};
use etl::compiler::trace::Trace;
use etl::compiler::{AlignedBytes, diagnostic::Span, lower, reference};
use etl::runtime::table::{InputId, InputKind, Metric, Range, Sense, TargetId, Window};
use etl::runtime::{FrameError, Monitor, MonitorTable};
use proptest::prelude::*;
use std::rc::Rc;

const DIMS: usize = 3;

/// Inputs `p`, `q` (scalars) and `z: f32[3]`; targets `a` (one vector) and `b` (a set of two).
pub fn program(formulas: Vec<Formula>) -> Program {
    let input = |name: &str, kind| Input {
        name: name.into(),
        kind,
        normalized: false,
        bounds: Range::ALL,
        span: Span::default(),
    };
    let target = |name: &str, members: u32, data: Vec<f32>| Target {
        name: name.into(),
        members,
        rows: 1,
        cols: DIMS as u32,
        norms: data.chunks(DIMS).map(etl::runtime::distance::norm).collect(),
        data,
        path: Default::default(),
        span: Span::default(),
    };
    Program {
        lets: Vec::new(),
        inputs: vec![
            input("p", InputKind::Scalar),
            input("q", InputKind::Scalar),
            input("z", InputKind::Vector { dims: DIMS as u32 }),
        ],
        targets: vec![target("a", 1, vec![1.0, 0.0, 0.5]), target("b", 2, vec![0.0, 1.0, 0.0, -0.5, 0.25, 1.0])],
        specs: formulas
            .into_iter()
            .enumerate()
            .map(|(i, formula)| Spec { name: format!("s{i}"), formula: Rc::new(formula), span: Span::default() })
            .collect(),
        rate_hz: None,
        calibrations: Vec::new(),
    }
}

fn signal() -> impl Strategy<Value = Signal> {
    let dist = |metric, target| Signal::Dist { metric, input: InputId(2), target: TargetId(target) };
    prop_oneof![
        3 => Just(Signal::Scalar(InputId(0))),
        2 => Just(Signal::Scalar(InputId(1))),
        1 => Just(dist(Metric::L2, 0)),
        1 => Just(dist(Metric::L1, 1)),
        1 => Just(dist(Metric::Cos, 1)),
        1 => Just(dist(Metric::CosSim, 0)),
    ]
}

/// Thresholds on a coarse grid, so that ties (equal robustness) are common.
fn threshold() -> impl Strategy<Value = f32> {
    prop_oneof![(-4i32..=4).prop_map(|k| k as f32 * 0.5), -2.0f32..2.0]
}

fn window(max: u32) -> BoxedStrategy<Window> {
    (0..=max).prop_flat_map(move |lo| (Just(lo), lo..=max)).prop_map(|(lo, hi)| Window { lo, hi }).boxed()
}

fn f(kind: FormulaKind) -> Formula {
    Formula::new(kind)
}

/// Random formulas over every operator, depth ≤ 5, windows ≤ 60 frames.
/// `streaming` leaves out unbounded future operators.
pub fn formula(streaming: bool) -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        8 => (signal(), any::<bool>(), threshold()).prop_map(|(signal, below, threshold)| f(FormulaKind::Pred {
            signal,
            sense: if below { Sense::Below } else { Sense::Above },
            threshold,
            calibration: None,
        })),
        1 => any::<bool>().prop_map(|b| f(FormulaKind::Const(b))),
    ];
    leaf.prop_recursive(5, 24, 2, move |inner| {
        let b = |x: Formula| Rc::new(x);
        let future_window = if streaming {
            window(60).prop_map(Some).boxed()
        } else {
            proptest::option::weighted(0.8, window(60)).boxed()
        };
        let past_window = proptest::option::weighted(0.8, window(60));
        prop_oneof![
            inner.clone().prop_map(move |x| f(FormulaKind::Not(b(x)))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| f(FormulaKind::And(b(x), b(y)))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| f(FormulaKind::Or(b(x), b(y)))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| f(FormulaKind::Implies(b(x), b(y)))),
            (prop_oneof![Just(Unary::Eventually), Just(Unary::Always)], future_window.clone(), inner.clone())
                .prop_map(move |(op, window, x)| f(FormulaKind::Temporal { op, window, body: b(x) })),
            (prop_oneof![Just(Unary::Once), Just(Unary::Historically)], past_window.clone(), inner.clone())
                .prop_map(move |(op, window, x)| f(FormulaKind::Temporal { op, window, body: b(x) })),
            (future_window, inner.clone(), inner.clone()).prop_map(move |(window, x, y)| f(FormulaKind::Until {
                window,
                phi: b(x),
                psi: b(y)
            })),
            (past_window, inner.clone(), inner).prop_map(move |(window, x, y)| f(FormulaKind::Since {
                window,
                phi: b(x),
                psi: b(y)
            })),
        ]
    })
}

/// Traces of 0 to 300 frames of (p, q, z), values on a coarse grid (ties) or free.
pub fn trace() -> impl Strategy<Value = Trace> {
    let value = prop_oneof![3 => (-4i32..=4).prop_map(|k| k as f32 * 0.5), 1 => -3.0f32..3.0];
    proptest::collection::vec(proptest::collection::vec(value, 2 + DIMS), 0..300)
        .prop_map(|frames| Trace::from_frames(2 + DIMS, frames.concat()))
}

/// Runs the monitor over `trace`; returns each spec's `(t, ρ)` in emission order.
/// `garbage` frames (rejected: wrong length or NaN) are interleaved to check
/// they change nothing.
pub fn run_monitor(table: MonitorTable<'_>, trace: &Trace, garbage: &[usize]) -> Vec<Vec<(u64, f32)>> {
    let mut state = vec![0u32; table.state_words()];
    let mut monitor = Monitor::new(table, &mut state).expect("storage of the stated size");
    let mut out = vec![Vec::new(); table.spec_count()];
    for (t, frame) in trace.frames().enumerate() {
        if garbage.contains(&t) {
            let mut bad = frame.to_vec();
            let at = t % bad.len();
            bad[at] = f32::NAN;
            assert!(matches!(monitor.step(&bad), Err(FrameError::NonFinite { .. })));
            assert!(matches!(monitor.step(&frame[1..]), Err(FrameError::WrongLength { .. })));
        }
        for v in monitor.step(frame).expect("valid frame") {
            out[v.spec.index()].push((v.t, v.rho().expect("final verdict")));
        }
    }
    for v in monitor.finish() {
        out[v.spec.index()].push((v.t, v.rho().expect("final verdict")));
    }
    assert_eq!(monitor.stats().frames, trace.len() as u64);
    let bad_slots = (0..trace.len()).filter(|t| garbage.contains(t)).count() as u64;
    assert_eq!(monitor.stats().rejected, 2 * bad_slots);
    out
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Compiles, runs, and compares with the reference; the table also goes
/// through a byte copy (as if written to a file and read back).
pub fn assert_runtime_matches_reference(program: &Program, trace: &Trace, garbage: &[usize]) {
    let words = lower::lower(program).unwrap_or_else(|d| panic!("lowering failed: {d:?}"));
    let copy = AlignedBytes::new(bytemuck::cast_slice(&words));
    let (table, used) = MonitorTable::from_bytes(copy.bytes()).expect("compiled table loads");
    assert_eq!(used, copy.bytes().len());
    // Every comparison comes right after the signals, so the monitor runs
    // them as one run of their own.
    let ops: Vec<_> =
        (table.signal_count()..table.node_count()).map(|i| table.node(etl::runtime::table::NodeId(i as u32))).collect();
    let first_other = ops.iter().position(|o| !matches!(o, etl::runtime::table::Op::Cmp { .. }));
    if let Some(first_other) = first_other {
        assert!(
            ops[first_other..].iter().all(|o| !matches!(o, etl::runtime::table::Op::Cmp { .. })),
            "a comparison after the first other formula node: {ops:?}"
        );
    }
    let streamed = run_monitor(table, trace, garbage);
    for (spec, emitted) in program.specs.iter().zip(&streamed) {
        let expected = reference::evaluate(program, &spec.formula, trace);
        let times: Vec<u64> = emitted.iter().map(|v| v.0).collect();
        assert_eq!(
            times,
            (0..trace.len() as u64).collect::<Vec<_>>(),
            "each t once, in order: {}",
            spec.formula.display(program)
        );
        let got: Vec<f32> = emitted.iter().map(|v| v.1).collect();
        assert_eq!(
            bits(&got),
            bits(&expected),
            "spec {}\nruntime   {got:?}\nreference {expected:?}",
            spec.formula.display(program)
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn runtime_equals_reference_bitwise(
        formulas in proptest::collection::vec(formula(true), 1..4),
        trace in trace(),
        garbage in proptest::collection::vec(0usize..300, 0..3),
    ) {
        assert_runtime_matches_reference(&program(formulas), &trace, &garbage);
    }
}

#[test]
fn paper_worked_example() {
    // §3.2: f_u over four frames; ρ(F(f_u > 0), 0) is its maximum.
    let fu = [-0.0461393f32, -0.05276561, 0.08344626, 0.0541718];
    let pred = f(FormulaKind::Pred {
        signal: Signal::Scalar(InputId(0)),
        sense: Sense::Above,
        threshold: 0.0,
        calibration: None,
    });
    let program = program(vec![
        f(FormulaKind::Temporal { op: Unary::Eventually, window: None, body: Rc::new(pred.clone()) }),
        f(FormulaKind::Temporal { op: Unary::Eventually, window: Some(Window { lo: 0, hi: 3 }), body: Rc::new(pred) }),
    ]);
    let trace = Trace::from_frames(5, fu.iter().flat_map(|&u| [u, 0.0, 0.0, 0.0, 0.0]).collect());
    let unbounded = reference::evaluate(&program, &program.specs[0].formula, &trace);
    assert_eq!(unbounded[0], 0.08344626);
    let bounded = program.specs[1..].to_vec();
    let program = Program { specs: bounded, ..program };
    assert_runtime_matches_reference(&program, &trace, &[]);
}

#[test]
fn until_with_a_positive_lower_bound_is_not_the_continuous_rewrite() {
    // φ U[2,3] ψ at t needs a witness k ∈ [t+2, t+3] with ψ(k) and φ on [t, k):
    // φ must hold from t itself, not only from t+2 as `F[2,3]ψ ∧ G[0,2](φ U ψ)` suggests.
    // Here φ = p > 0 holds on frames 0..2 and ψ = q > 0 at frame 2.
    let until = f(FormulaKind::Until {
        window: Some(Window { lo: 2, hi: 3 }),
        phi: Rc::new(f(FormulaKind::Pred {
            signal: Signal::Scalar(InputId(0)),
            sense: Sense::Above,
            threshold: 0.0,
            calibration: None,
        })),
        psi: Rc::new(f(FormulaKind::Pred {
            signal: Signal::Scalar(InputId(1)),
            sense: Sense::Above,
            threshold: 0.0,
            calibration: None,
        })),
    });
    let program = program(vec![until]);
    // frames: (p, q): φ holds at 0 and 1, ψ at 2 → satisfied at t = 0 with ρ = min(1, 1, 1).
    let rows = [[1.0, -1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]];
    let trace = Trace::from_frames(5, rows.iter().flat_map(|r| [r[0], r[1], 0.0, 0.0, 0.0]).collect());
    let rho = reference::evaluate(&program, &program.specs[0].formula, &trace);
    assert_eq!(rho[0], 1.0);
    // t = 1: the only witness in the trace is k = 3: min(ψ(3), φ(1), φ(2)) = -1.
    assert_eq!(rho[1], -1.0);
    assert_runtime_matches_reference(&program, &trace, &[]);
}

#[test]
fn identical_distances_and_subformulas_are_computed_once() {
    let near = || {
        f(FormulaKind::Pred {
            signal: Signal::Dist { metric: Metric::L2, input: InputId(2), target: TargetId(0) },
            sense: Sense::Below,
            threshold: 0.5,
            calibration: None,
        })
    };
    let far = f(FormulaKind::Pred {
        signal: Signal::Dist { metric: Metric::L2, input: InputId(2), target: TargetId(0) },
        sense: Sense::Above,
        threshold: 1.0,
        calibration: None,
    });
    let eventually_near = || {
        f(FormulaKind::Temporal { op: Unary::Eventually, window: Some(Window { lo: 0, hi: 5 }), body: Rc::new(near()) })
    };
    let program = program(vec![eventually_near(), f(FormulaKind::And(Rc::new(eventually_near()), Rc::new(far)))]);
    let words = lower::lower(&program).unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let ops: Vec<_> = (0..table.node_count()).map(|i| table.node(etl::runtime::table::NodeId(i as u32))).collect();
    let count = |pred: fn(&etl::runtime::table::Op) -> bool| ops.iter().filter(|o| pred(o)).count();
    use etl::runtime::table::Op;
    assert_eq!(count(|o| matches!(o, Op::Dist { .. })), 1, "one l2(z, a) per frame: {ops:?}");
    assert_eq!(count(|o| matches!(o, Op::Eventually { .. })), 1, "F[0,5] shared by both specs: {ops:?}");
    assert_eq!(count(|o| matches!(o, Op::Cmp { .. })), 2, "two distinct predicates: {ops:?}");
}

/// Every verdict of a run, in delivery order: `(spec, t, frame, ρ bits)`.
type Delivered = Vec<(u32, u64, u64, u32)>;

fn record(out: &mut Delivered, v: etl::runtime::Verdict) {
    out.push((v.spec.0, v.t, v.frame, v.lo.to_bits()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// `step_batch` delivers exactly what `step` does, in the same order, for
    /// any batch and scratch sizes, with rejected frames in the middle of a
    /// batch (the frames before them monitored, the rest resubmitted), and
    /// single steps, batches and the final flush mixed.
    #[test]
    fn a_batch_of_frames_is_bitwise_the_frames_one_by_one(
        formulas in proptest::collection::vec(formula(true), 1..4),
        trace in trace(),
        batch in 1usize..80,
        per_pass in 1usize..40,
        bad in proptest::collection::vec(0usize..300, 0..3),
    ) {
        let program = program(formulas);
        let words = lower::lower(&program).unwrap_or_else(|d| panic!("lowering failed: {d:?}"));
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let frames: Vec<&[f32]> = trace.frames().collect();

        let mut state = vec![0u32; table.state_words()];
        let mut one = Monitor::new(table, &mut state).unwrap();
        let mut want = Delivered::new();
        for frame in &frames {
            one.step(frame).unwrap().for_each(|v| record(&mut want, v));
        }
        one.finish().for_each(|v| record(&mut want, v));

        let mut state = vec![0u32; table.state_words()];
        let mut many = Monitor::new(table, &mut state).unwrap();
        let mut scratch = vec![0xdead_beefu32; per_pass * many.batch_words_per_frame()];
        let mut got = Delivered::new();
        let mut rejected = 0;
        for (b, group) in frames.chunks(batch).enumerate() {
            if b % 3 == 2 {
                // Every third group frame by frame: the two paths interleave.
                for frame in group {
                    many.step(frame).unwrap().for_each(|v| record(&mut got, v));
                }
                continue;
            }
            let mut flat: Vec<f32> = group.concat();
            let poisoned = bad.iter().map(|&k| k % group.len()).next().filter(|_| !bad.is_empty() && b % 2 == 0);
            if let Some(k) = poisoned {
                flat[k * (2 + 3)] = f32::NAN;
            }
            match many.step_batch(&flat, &mut scratch, |v| record(&mut got, v)) {
                Ok(()) => prop_assert!(poisoned.is_none()),
                Err(etl::runtime::BatchError::Frame { index, error }) => {
                    prop_assert_eq!(Some(index), poisoned);
                    let non_finite = matches!(error, FrameError::NonFinite { .. });
                    prop_assert!(non_finite, "{:?}", error);
                    rejected += 1;
                    // Resubmit the rest with the frame repaired.
                    let rest: Vec<f32> = group[index..].concat();
                    many.step_batch(&rest, &mut scratch, |v| record(&mut got, v)).unwrap();
                }
                Err(other) => prop_assert!(false, "{other:?}"),
            }
        }
        many.finish().for_each(|v| record(&mut got, v));
        prop_assert_eq!(&got, &want);
        prop_assert_eq!(many.stats().frames, frames.len() as u64);
        prop_assert_eq!(many.stats().rejected, rejected);
    }
}

#[test]
fn a_batch_needs_scratch_for_one_frame_and_whole_frames() {
    let src = "input p: f32\nspec s = G[0, 3] (p > 0)";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let mut state = vec![0u32; table.state_words()];
    let mut m = Monitor::new(table, &mut state).unwrap();
    let mut none: [u32; 0] = [];
    assert!(matches!(m.step_batch(&[1.0], &mut none, |_| {}), Err(etl::runtime::BatchError::Scratch { .. })));
    let mut scratch = vec![0u32; 4 * m.batch_words_per_frame()];
    let mut finals = vec![];
    m.step_batch(&[1.0, 2.0, 3.0, 4.0, 5.0], &mut scratch, |v| finals.push(v.t)).unwrap();
    assert_eq!(finals, [0, 1]);
    assert_eq!(m.stats().frames, 5);
}

/// `¬(s > c)` lowers to `s < c`, `¬¬φ` to `φ`, `¬true` to `false` (and the
/// `¬` of an implication's premise the same way): no `Not` node is left, and
/// the values are those of the reference evaluator, which negates literally,
/// bit for bit — on a trace full of zeros and ties.
#[test]
fn negations_fold_into_predicates_with_the_same_bits() {
    let pred = |input: u32, sense, threshold| {
        f(FormulaKind::Pred { signal: Signal::Scalar(InputId(input)), sense, threshold, calibration: None })
    };
    let not = |x: Formula| f(FormulaKind::Not(Rc::new(x)));
    let formulas = vec![
        not(pred(0, Sense::Above, 0.0)),
        not(not(pred(1, Sense::Below, 0.5))),
        f(FormulaKind::Implies(Rc::new(pred(0, Sense::Below, -0.5)), Rc::new(pred(1, Sense::Above, 0.0)))),
        f(FormulaKind::Or(Rc::new(not(f(FormulaKind::Const(true)))), Rc::new(not(pred(1, Sense::Above, 1.0))))),
    ];
    let program = program(formulas);
    let words = lower::lower(&program).unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let ops: Vec<_> = (0..table.node_count()).map(|i| table.node(etl::runtime::table::NodeId(i as u32))).collect();
    assert!(!ops.iter().any(|o| matches!(o, etl::runtime::table::Op::Not { .. })), "{ops:?}");
    let values = [0.0f32, -0.0, 0.5, -0.5, 1.0, -1.0, 0.25];
    let frames: Vec<f32> = (0..49)
        .flat_map(|i| {
            let mut frame = vec![values[i % 7], values[i / 7]];
            frame.extend([0.0; DIMS]);
            frame
        })
        .collect();
    assert_runtime_matches_reference(&program, &Trace::from_frames(2 + DIMS, frames), &[]);
}
