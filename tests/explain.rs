//! Witnesses and explanations (`etl_compiler::reference::{witness, explain}`)
//! against the definitions: a naive witnessed evaluator, fold by fold in the
//! witnesses' total order, is the oracle of the linear-time one; every
//! explanation ends at a leaf whose robustness is exactly ρ.

use crate::differential::{formula, program, trace};
use etl::compiler::hir::{Atom, Formula, FormulaKind, Program, Signal, Unary};
use etl::compiler::reference::{self, explain, witness};
use etl::compiler::trace::Trace;
use etl::runtime::robustness::{self, BOTTOM, TOP};
use etl::runtime::table::{Sense, Window};
use proptest::prelude::*;
use witness::{Witness, Witnessed};

const W_TOP: Witnessed = Witnessed { rho: TOP, witness: Witness::HIGH };
const W_BOTTOM: Witnessed = Witnessed { rho: BOTTOM, witness: Witness::LOW };

/// The definitions over witnessed values: O(n · w) per operator.
fn naive(program: &Program, atoms: &[Atom], f: &Formula, trace: &Trace) -> Vec<Witnessed> {
    let n = trace.len();
    let clip = |lo: i64, hi: i64| {
        let (lo, hi) = (lo.max(0), hi.min(n as i64 - 1));
        if lo > hi { 0..0 } else { lo as usize..hi as usize + 1 }
    };
    let ev = |g: &Formula| naive(program, atoms, g, trace);
    match &f.kind {
        FormulaKind::Const(b) => vec![if *b { W_TOP } else { W_BOTTOM }; n],
        FormulaKind::Pred { signal, sense, threshold, .. } => {
            let atom = Atom { signal: *signal, threshold: *threshold };
            let rank = atoms.iter().position(|a| a.order(&atom).is_eq()).unwrap() as u32;
            (0..n)
                .map(|t| {
                    let frame = trace.frame(t);
                    let s = match *signal {
                        Signal::Scalar(i) => frame[program.input_offset(i)],
                        Signal::Dist { metric, input, target } => {
                            let at = program.input_offset(input);
                            let x = &frame[at..at + program.inputs[input.index()].kind.len()];
                            etl::runtime::distance::to_target(metric, x, &program.targets[target.index()].view())
                        }
                    };
                    let rho = match sense {
                        Sense::Below => robustness::pred(*threshold, s),
                        Sense::Above => robustness::pred(s, *threshold),
                    };
                    Witnessed { rho, witness: Witness::at(t as u64, rank) }
                })
                .collect()
        }
        FormulaKind::Not(x) => ev(x).into_iter().map(Witnessed::negated).collect(),
        FormulaKind::And(a, b) => ev(a).into_iter().zip(ev(b)).map(|(a, b)| a.min(b)).collect(),
        FormulaKind::Or(a, b) => ev(a).into_iter().zip(ev(b)).map(|(a, b)| a.max(b)).collect(),
        FormulaKind::Implies(a, b) => ev(a).into_iter().zip(ev(b)).map(|(a, b)| a.negated().max(b)).collect(),
        FormulaKind::Temporal { op, window, body } => {
            let x = ev(body);
            let max = matches!(op, Unary::Eventually | Unary::Once);
            (0..n)
                .map(|t| {
                    let t = t as i64;
                    let range = match (op.is_past(), window) {
                        (false, Some(Window { lo, hi })) => clip(t + *lo as i64, t + *hi as i64),
                        (false, None) => clip(t, n as i64 - 1),
                        (true, Some(Window { lo, hi })) => clip(t - *hi as i64, t - *lo as i64),
                        (true, None) => clip(0, t),
                    };
                    let values = x[range].iter().copied();
                    if max { values.fold(W_BOTTOM, Witnessed::max) } else { values.fold(W_TOP, Witnessed::min) }
                })
                .collect()
        }
        FormulaKind::Until { window, phi, psi } => {
            let (p, q) = (ev(phi), ev(psi));
            (0..n)
                .map(|t| {
                    let (lo, hi) = window.map_or((0, n as i64 - 1 - t as i64), |w| (w.lo as i64, w.hi as i64));
                    clip(t as i64 + lo, t as i64 + hi)
                        .map(|k| p[t..k].iter().copied().fold(q[k], Witnessed::min))
                        .fold(W_BOTTOM, Witnessed::max)
                })
                .collect()
        }
        FormulaKind::Since { window, phi, psi } => {
            let (p, q) = (ev(phi), ev(psi));
            (0..n)
                .map(|t| {
                    let (lo, hi) = window.map_or((0, t as i64), |w| (w.lo as i64, w.hi as i64));
                    clip(t as i64 - hi, t as i64 - lo)
                        .map(|k| p[k + 1..=t].iter().copied().fold(q[k], Witnessed::min))
                        .fold(W_BOTTOM, Witnessed::max)
                })
                .collect()
        }
    }
}

fn show(v: &[Witnessed]) -> Vec<(f32, Option<u64>, Option<u32>)> {
    v.iter().map(|w| (w.rho, w.witness.frame(), w.witness.rank())).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// The linear-time witnesses are the definitions' (ties included: the
    /// traces are on a coarse grid), and their values the reference's bits.
    #[test]
    fn witnesses_are_the_definitions(
        formulas in proptest::collection::vec(formula(false), 1..3),
        trace in trace(),
    ) {
        let program = program(formulas);
        let atoms = program.atoms();
        for spec in &program.specs {
            let fast = witness::evaluate(&program, &spec.formula, &trace);
            let slow = naive(&program, &atoms, &spec.formula, &trace);
            let plain = reference::evaluate(&program, &spec.formula, &trace);
            prop_assert!(fast.iter().zip(&slow).all(|(a, b)| a.same(*b)), "{}\nfast {:?}\nslow {:?}",
                spec.formula.display(&program), show(&fast), show(&slow));
            prop_assert!(fast.iter().zip(&plain).all(|(a, b)| a.rho.to_bits() == b.to_bits()));
        }
    }

    /// Every explanation ends at its witness: the leaf's frame and atom are
    /// the witness's, its robustness is ρ bit for bit, and it is the
    /// predicate's value at that frame with the chain's sign.
    #[test]
    fn an_explanation_ends_at_a_leaf_whose_robustness_is_rho(
        formulas in proptest::collection::vec(formula(false), 1..3),
        trace in trace(),
        at in 0.0f64..1.0,
    ) {
        let program = program(formulas);
        prop_assume!(!trace.is_empty());
        let t = ((trace.len() - 1) as f64 * at) as usize;
        for (spec, e) in program.specs.iter().zip(explain::explain_all(&program, &trace, t).unwrap()) {
            let w = witness::evaluate(&program, &spec.formula, &trace)[t];
            prop_assert_eq!(e.rho.to_bits(), w.rho.to_bits());
            prop_assert_eq!(e.path.first().map_or(e.rho, |s| s.rho).to_bits(), e.rho.to_bits());
            match &e.witness {
                Some(leaf) => {
                    prop_assert_eq!(Some(leaf.frame as u64), w.witness.frame(), "{}", e);
                    prop_assert_eq!(Some(leaf.atom), w.witness.rank());
                    prop_assert_eq!(leaf.robustness.to_bits(), e.rho.to_bits(), "{}", e);
                    let below = leaf.comparison.contains("<=");
                    let value = if below {
                        robustness::pred(leaf.threshold, leaf.signal)
                    } else {
                        robustness::pred(leaf.signal, leaf.threshold)
                    };
                    let signed = if leaf.negated { robustness::not(value) } else { value };
                    prop_assert_eq!(signed.to_bits(), e.rho.to_bits(), "{}", e);
                }
                None => prop_assert!(e.rho.is_infinite() && w.witness.frame().is_none(), "{}", e),
            }
        }
    }
}

/// The example, on the bikes video: `no_pedestrian` is violated at
/// t = 0 because the man in the suit is in view at frame 30.
#[test]
fn the_bikes_violation_is_explained_down_to_the_frame() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bikes");
    let program = etl::compiler::check_source(&std::fs::read_to_string(dir.join("visit.etl")).unwrap(), &dir).unwrap();
    let inputs: Vec<_> = program.inputs.iter().map(|i| (i.name.clone(), i.kind)).collect();
    let trace = etl::compiler::trace::load(&dir.join("trace.npy"), &inputs, None).unwrap();
    let spec = program.specs.iter().position(|s| s.name == "no_pedestrian").unwrap();
    let e = explain::explain(&program, spec, &trace, 0).unwrap();
    let leaf = e.witness.as_ref().unwrap();
    assert_eq!((leaf.predicate.as_str(), leaf.negated), ("!near_man_in_suit", true), "{e}");
    // The least value of the window: the frame where the man looks most like his target.
    assert!((30..=45).contains(&leaf.frame), "{e}");
    assert!(leaf.signal < 0.25 && (e.rho - -0.2097).abs() < 1e-3, "{e}");
    assert_eq!(leaf.robustness, e.rho);
    let line = e.one_line();
    assert!(line.starts_with("`no_pedestrian` violated at t = 0 (ρ = -0.209"), "{line}");
    assert!(line.contains("!near_man_in_suit at frame") && line.contains("cos(z, man_in_suit) = 0.04"), "{line}");
    assert_eq!(e.path[0].formula, "spec `no_pedestrian`");
    assert_eq!(
        e.path[0].reason,
        format!("G[0, 250] (0–10 s): the least value over frames 0..=249 is at frame {}", leaf.frame)
    );
}

/// `threshold − s` of `atom` at `frame` (the `<=` direction; `>=` is its negation).
fn predicate_value(program: &Program, trace: &Trace, atom: Atom, frame: usize) -> f32 {
    let f = trace.frame(frame);
    let s = match atom.signal {
        Signal::Scalar(i) => f[program.input_offset(i)],
        Signal::Dist { metric, input, target } => {
            let at = program.input_offset(input);
            let x = &f[at..at + program.inputs[input.index()].kind.len()];
            etl::runtime::distance::to_target(metric, x, &program.targets[target.index()].view())
        }
    };
    robustness::pred(atom.threshold, s)
}

/// A final verdict with its witness: `(t, ρ, frame, atom rank)`.
type Final = (u64, f32, Option<u64>, Option<u32>);

/// Runs a monitor with witnesses (and, if asked, early verdicts) over the
/// trace; returns each spec's final verdicts `(t, ρ, frame, rank)`.
fn runtime_witnesses(program: &Program, trace: &Trace, early: bool, batch: bool) -> Vec<Vec<Final>> {
    use etl::runtime::{Monitor, MonitorTable, Options};
    let words = etl::compiler::lower::lower(program).unwrap();
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let options = Options { early, witnesses: true };
    let mut state = vec![0u32; table.state_words_for(options)];
    let mut monitor = Monitor::with_options(table, &mut state, options).unwrap();
    let mut out = vec![Vec::new(); table.spec_count()];
    let atoms = program.atoms();
    let mut record = |v: etl::runtime::Verdict| {
        let w = v.witness.expect("a witness with every verdict");
        if v.is_final {
            out[v.spec.index()].push((v.t, v.lo, w.frame(), w.rank()));
        } else if let (Some(frame), Some(rank)) = (w.frame(), w.rank()) {
            // An early verdict names the comparison and frame its deciding
            // bound comes from: a frame already seen, whose predicate value
            // (with the sign of the negations on the way) is that bound.
            assert!(frame <= v.frame, "{v:?}");
            let bound = if v.hi < 0.0 { v.hi } else { v.lo };
            let atom = atoms[rank as usize];
            let value = predicate_value(program, trace, atom, frame as usize);
            assert!(
                value.to_bits() == bound.to_bits() || robustness::not(value).to_bits() == bound.to_bits(),
                "{v:?}: the comparison's value there is {value}"
            );
        }
    };
    // Half a trace, a reset, then the whole trace: the reset forgets the witnesses too.
    for frame in trace.frames().take(trace.len() / 2) {
        monitor.step(frame).unwrap().for_each(drop);
    }
    monitor.reset();
    if batch {
        let frames: Vec<f32> = trace.frames().flatten().copied().collect();
        let mut scratch = vec![0u32; 8 * monitor.batch_words_per_frame()];
        monitor.step_batch(&frames, &mut scratch, &mut record).unwrap();
    } else {
        for frame in trace.frames() {
            monitor.step(frame).unwrap().for_each(&mut record);
        }
    }
    monitor.finish().for_each(&mut record);
    out
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// The streaming monitor's witnesses are the reference's, for every final
    /// verdict (ties included), with or without early verdicts, stepped or in
    /// batches, after a reset; its values stay the plain monitor's bits; and
    /// every early verdict names a comparison and a seen frame whose value is
    /// its deciding bound.
    #[test]
    fn the_runtime_names_the_reference_witness(
        formulas in proptest::collection::vec(formula(true), 1..3),
        trace in trace(),
        early in any::<bool>(),
        batch in any::<bool>(),
    ) {
        let program = program(formulas);
        let streamed = runtime_witnesses(&program, &trace, early, batch);
        for (spec, got) in program.specs.iter().zip(&streamed) {
            let want = witness::evaluate(&program, &spec.formula, &trace);
            prop_assert_eq!(got.len(), want.len());
            for (&(t, rho, frame, rank), w) in got.iter().zip(&want) {
                prop_assert_eq!(
                    (rho.to_bits(), frame, rank),
                    (w.rho.to_bits(), w.witness.frame(), w.witness.rank()),
                    "{} at t = {}", spec.formula.display(&program), t
                );
            }
        }
    }
}
