//! etl against the public Rust STL monitors, on the suite's scalar formulas
//! (benches/specs.rs) and the samples RTAMT and Reelay get (benches/peers.py):
//!
//! - **mstlo** 0.2.2 (`StlMonitor`, `Algorithm::Incremental`): its delayed
//!   quantitative semantics against etl's plain step, and its RoSI semantics
//!   (robust satisfaction intervals, every refinement it emits consumed)
//!   against etl's early verdicts (`Monitor::with_early_verdicts`, every
//!   final and early verdict consumed). mstlo has no past operators (`O`,
//!   `H`, `S`: n/a). Its time is dense: sample `i` is at `i` s, windows are
//!   in seconds, each sample is one update per signal the formula reads.
//! - **SENTIL** 0.3.1 (`Monitor::update_packed`, streaming): against etl's
//!   plain step. Its streaming monitor returns one robustness per update,
//!   untagged — "the robustness so far" of the formula at time 0 while the
//!   windows are open, not `ρ(t)` for each `t` — so it computes less than a
//!   monitor that gives every time its verdict; it rejects future operators
//!   under `until`/`since` (n/a).
//!
//! What is compared is checked, not assumed: for each future formula the run
//! counts the times at which etl's early monitor and mstlo's RoSI monitor
//! first know the sign at the same sample, and the times whose final values
//! (etl's plain step, mstlo's delayed quantitative) are equal — f32 samples
//! are exact in f64 and the thresholds are 0, so equal semantics give equal
//! values. They are for `G`, `F` and their nesting; for `p U[0,20] q` most
//! final values differ (mstlo's until takes `φ` over `[t, k]`, the witness
//! included, where etl's — the paper's — takes it over `[t, k)`), while the
//! decisions fall at the same samples on these traces.
//!
//! ```sh
//! cargo run --release --manifest-path benches/rust-peers/Cargo.toml --target-dir target/rust-peers -- 200000 3
//! ```
//!
//! Prints `rust-peer <tool> <formula-id> <samples/s|n/a> <version>` lines,
//! `etl-plain`/`etl-early <formula-id> <samples/s>` lines measured in turns
//! with them, and for each future formula how many times etl's early monitor
//! and mstlo's RoSI monitor decide at the same sample.

#[path = "../../specs.rs"]
#[allow(dead_code)]
mod specs;

use etl_runtime::{Monitor, MonitorTable};
use mstlo::monitor::semantic_markers::SemanticType;
use mstlo::monitor::{Algorithm, DelayedQuantitative, Rosi, StlMonitor};
use std::collections::HashMap;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// `(id, mstlo formula, SENTIL formula)`, ids as in benches/specs.rs.
const FORMULAS: [(&str, Option<&str>, Option<&str>); 8] = [
    ("G50", Some("G[0, 50](p > 0)"), Some("G[0, 50] (p > 0)")),
    ("F20&G50", Some("F[0, 20](p > 0) && G[0, 50](q > 0)"), Some("F[0, 20] (p > 0) and G[0, 50] (q > 0)")),
    ("G30(p->F10q)", Some("G[0, 30]((p > 0) -> F[0, 10](q > 0))"), Some("G[0, 30] ((p > 0) implies F[0, 10] (q > 0))")),
    // SENTIL: "a future-time operator nested inside ... the operand of until".
    ("pU20q", Some("(p > 0) U[0, 20] (q > 0)"), Some("(p > 0) U[0, 20] (q > 0)")),
    ("H50", None, Some("H[0, 50] (p > 0)")),
    ("O20&H50", None, Some("O[0, 20] (p > 0) and H[0, 50] (q > 0)")),
    ("H30(p->O10q)", None, Some("H[0, 30] ((p > 0) implies O[0, 10] (q > 0))")),
    ("pS20q", None, Some("(p > 0) S[0, 20] (q > 0)")),
];

const MSTLO: &str = "0.2.2";
const SENTIL: &str = "0.3.1";

/// The samples of benches/peers.py: `(p, q)` for sample `i`.
fn samples(n: usize) -> Vec<[f32; 2]> {
    (0..n as u64)
        .map(|i| [((i * 7919) % 1000) as f32 / 500.0 - 1.0, ((i * 104_729) % 1000) as f32 / 500.0 - 1.0])
        .collect()
}

/// Seconds of the fastest of `rounds` runs of each of `fs`, in turns.
fn time_turns<const N: usize>(rounds: usize, mut fs: [&mut dyn FnMut(); N]) -> [f64; N] {
    let mut best = [f64::INFINITY; N];
    for _ in 0..rounds {
        for (b, f) in best.iter_mut().zip(fs.iter_mut()) {
            let start = Instant::now();
            f();
            *b = b.min(start.elapsed().as_secs_f64());
        }
    }
    best
}

fn table(formula: &str) -> Vec<u32> {
    etl_compiler::compile_source(&specs::peer_spec(formula), ".".as_ref())
        .unwrap_or_else(|d| panic!("{formula}: {}", d[0].message))
}

/// etl over every sample, every verdict consumed; with `decided`, the sample
/// at which each time's sign became known.
fn etl_run(
    words: &[u32],
    frames: &[[f32; 2]],
    early: bool,
    mut decided: Option<&mut HashMap<u64, usize>>,
    mut values: Option<&mut HashMap<u64, f64>>,
) -> u64 {
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).expect("a table etlc just compiled");
    let mut state = vec![0u32; if early { t.state_words_with_early() } else { t.state_words() }];
    let mut m = if early { Monitor::with_early_verdicts(t, &mut state) } else { Monitor::new(t, &mut state) }
        .expect("storage of the size the table asks");
    let mut sink = 0u64;
    for (i, frame) in frames.iter().enumerate() {
        for v in m.step(frame).expect("finite frames") {
            sink = sink.wrapping_add(v.t ^ u64::from(v.lo.to_bits()) ^ u64::from(v.hi.to_bits()));
            if let Some(d) = decided.as_deref_mut()
                && (v.lo > 0.0 || v.hi < 0.0)
            {
                d.entry(v.t).or_insert(i);
            }
            if let (Some(values), Some(rho)) = (values.as_deref_mut(), v.rho()) {
                values.insert(v.t, f64::from(rho));
            }
        }
    }
    sink
}

/// The signals a formula reads, in the frame's order.
fn signals(formula: &str) -> Vec<(usize, &'static str)> {
    [(0, "p"), (1, "q")].into_iter().filter(|(_, s)| formula.contains(&format!("{s} >"))).collect()
}

/// mstlo over every sample (one update per signal the formula reads),
/// every output it emits given to `each` with the sample's index.
fn mstlo_feed<S: SemanticType>(
    formula: &str,
    semantics: S,
    frames: &[[f32; 2]],
    mut each: impl FnMut(usize, &mstlo::Step<S::Output>),
) where
    S::Output: std::fmt::Debug + Copy,
{
    let mut m = StlMonitor::builder()
        .formula(mstlo::parse_stl(formula).expect("an mstlo formula"))
        .algorithm(Algorithm::Incremental)
        .semantics(semantics)
        // Asked of formulas over two signals; both have a sample at 0 s anyway.
        .initialize_signals_to_zero()
        .build()
        .expect("an mstlo monitor");
    for (i, frame) in frames.iter().enumerate() {
        for (at, name) in signals(formula) {
            let out = m.update(&mstlo::Step::new(name, f64::from(frame[at]), Duration::from_secs(i as u64)));
            for v in out.raw_outputs() {
                each(i, v);
            }
        }
    }
}

fn mstlo_plain(formula: &str, frames: &[[f32; 2]], mut values: Option<&mut HashMap<u64, f64>>) -> f64 {
    let mut sink = 0.0;
    mstlo_feed(formula, DelayedQuantitative, frames, |_, v| {
        sink += v.value;
        if let Some(values) = values.as_deref_mut() {
            values.insert(v.timestamp.as_secs(), v.value);
        }
    });
    sink
}

fn mstlo_rosi(formula: &str, frames: &[[f32; 2]], mut decided: Option<&mut HashMap<u64, usize>>) -> f64 {
    let mut sink = 0.0;
    mstlo_feed(formula, Rosi, frames, |i, v| {
        let mstlo::RobustnessInterval(lo, hi) = v.value;
        sink += lo.max(-1e9) + hi.min(1e9);
        if let Some(d) = decided.as_deref_mut()
            && (lo > 0.0 || hi < 0.0)
        {
            d.entry(v.timestamp.as_secs()).or_insert(i);
        }
    });
    sink
}

fn sentil_run(formula: &str, frames: &[[f32; 2]]) -> Result<f64, sentil::Error> {
    let mut m = sentil::Monitor::new(formula, sentil::MonitorConfig::new())?;
    // Packed in the order SENTIL reports.
    let mut order = Vec::new();
    for (at, name) in [(0, "p"), (1, "q")] {
        if let Some(slot) = m.symbol_index(name)? {
            order.push((slot, at));
        }
    }
    order.sort();
    let mut packed = vec![0.0f64; order.len()];
    let mut sink = 0.0;
    for (i, frame) in frames.iter().enumerate() {
        for (k, &(_, at)) in order.iter().enumerate() {
            packed[k] = f64::from(frame[at]);
        }
        sink += m.update_packed(i as f64, &packed)?.value();
    }
    Ok(sink)
}

/// How many of the times either map has both maps give the same entry.
fn agreement<V: PartialEq>(ours: &HashMap<u64, V>, theirs: &HashMap<u64, V>) -> (usize, usize) {
    let times: std::collections::BTreeSet<u64> = ours.keys().chain(theirs.keys()).copied().collect();
    (times.iter().filter(|t| ours.get(t) == theirs.get(t)).count(), times.len())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n: usize = args.first().map_or(200_000, |s| s.parse().expect("a sample count"));
    let rounds: usize = args.get(1).map_or(3, |s| s.parse().expect("a round count"));
    let frames = samples(n);
    let rate = |secs: f64| format!("{:.0}", n as f64 / secs);
    for (id, mstlo_formula, sentil_formula) in FORMULAS {
        let formula = specs::PEER_FORMULAS.iter().find(|(i, _)| *i == id).map(|(_, f)| *f).expect("a suite formula");
        let words = table(formula);
        let sentil_ok = sentil_formula.is_some_and(|f| sentil_run(f, &frames[..10]).is_ok());
        let [plain, early, sentil, mstlo_q, mstlo_r] = time_turns(
            rounds,
            [
                &mut || {
                    black_box(etl_run(&words, &frames, false, None, None));
                },
                &mut || {
                    black_box(etl_run(&words, &frames, true, None, None));
                },
                &mut || {
                    if let (Some(f), true) = (sentil_formula, sentil_ok) {
                        black_box(sentil_run(f, &frames).ok());
                    }
                },
                &mut || {
                    if let Some(f) = mstlo_formula {
                        black_box(mstlo_plain(f, &frames, None));
                    }
                },
                &mut || {
                    if let Some(f) = mstlo_formula {
                        black_box(mstlo_rosi(f, &frames, None));
                    }
                },
            ],
        );
        println!("etl-plain {id} {}", rate(plain));
        println!("etl-early {id} {}", rate(early));
        let na = |ok: bool, secs: f64| if ok { rate(secs) } else { "n/a".into() };
        println!("rust-peer sentil {id} {} {SENTIL}", na(sentil_ok, sentil));
        println!("rust-peer mstlo {id} {} {MSTLO}", na(mstlo_formula.is_some(), mstlo_q));
        println!("rust-peer mstlo-rosi {id} {} {MSTLO}", na(mstlo_formula.is_some(), mstlo_r));
        if let Some(f) = mstlo_formula {
            // The sample at which each time's sign is first known, by both.
            let check = frames.len().min(20_000);
            let (mut ours, mut theirs) = (HashMap::new(), HashMap::new());
            etl_run(&words, &frames[..check], true, Some(&mut ours), None);
            mstlo_rosi(f, &frames[..check], Some(&mut theirs));
            let (same, all) = agreement(&ours, &theirs);
            println!("decided-at {id} same sample for {same} of {all} times (first {check} samples)");
            // And the final values (f32 samples are exact in f64, thresholds are 0).
            let (mut ours, mut theirs) = (HashMap::new(), HashMap::new());
            etl_run(&words, &frames[..check], false, None, Some(&mut ours));
            mstlo_plain(f, &frames[..check], Some(&mut theirs));
            let (same, all) = agreement(&ours, &theirs);
            println!("final-value {id} equal for {same} of {all} times (first {check} samples)");
        }
    }
}
