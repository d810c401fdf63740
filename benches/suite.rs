//! The benchmark suite: every figure is a ratio measured in this run, on this
//! machine, against a baseline of the same run. It asserts nothing.
//!
//! ```text
//! cargo bench --bench suite             # full
//! cargo bench --bench suite -- --quick  # CI: a few thousand frames each
//! ```

use etl::compiler::{compile_source, npy};
use etl::runtime::table::TargetId;
use etl::runtime::{Monitor, MonitorTable, distance};
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

mod early;
mod specs;
// The specs' steady passes compiled to Rust (kept current by the integration tests).
#[allow(dead_code)]
#[rustfmt::skip]
mod compiled;
use etl::runtime::compiled::CompiledPass;

/// xorshift64*: deterministic inputs.
struct Rng(u64);
impl Rng {
    fn f32(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }
    fn vec(&mut self, n: usize) -> Vec<f32> {
        (0..n).map(|_| self.f32()).collect()
    }
}

/// Seconds of the fastest of `reps` runs of `f`.
fn time(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut runs: Vec<f64> = (0..reps)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    // The best run: on a shared machine noise only ever adds time, and a
    // burst of it can cover half the runs (medians moved by 40 % here).
    runs.sort_by(f64::total_cmp);
    runs[0]
}

/// Seconds of the fastest of `reps` runs of each of `fs`, run in turns: a
/// burst of noise then slows all of them, not one of those a ratio compares.
fn time_turns<const N: usize>(reps: usize, mut fs: [&mut dyn FnMut(); N]) -> [f64; N] {
    let mut best = [f64::INFINITY; N];
    for _ in 0..reps {
        for (b, f) in best.iter_mut().zip(fs.iter_mut()) {
            *b = b.min(time(1, f));
        }
    }
    best
}

/// [`time_turns`] of two.
fn time_pair(reps: usize, mut f: impl FnMut(), mut g: impl FnMut()) -> (f64, f64) {
    let [a, b] = time_turns(reps, [&mut f, &mut g]);
    (a, b)
}

/// Uses every field of a verdict, as a consumer does. (`black_box(verdict)`
/// instead forces the whole struct through a stack copy that reloads fields
/// stored a moment before in wider pieces — a store-forwarding stall that no
/// consumer pays, 3 ns of a 15 ns `G[0,50] p` step here.)
#[inline(always)]
fn consume(sink: &mut u32, v: etl::runtime::Verdict) {
    *sink = sink.wrapping_add(v.spec.0 ^ v.t as u32 ^ v.frame as u32 ^ v.lo.to_bits() ^ v.hi.to_bits())
        ^ u32::from(v.is_final);
}

/// Nanoseconds per frame of a monitor fed through `step_batch`, 256 frames per pass.
fn per_frame_batched(words: &[u32], frames: &[f32], reps: usize) -> f64 {
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let mut state = vec![0u32; t.state_words()];
    let mut scratch = vec![0u32; 256 * t.node_count()];
    let n = frames.len() / t.frame_len();
    let secs = time(reps, || {
        let mut m = Monitor::new(t, &mut state).unwrap();
        let mut sink = 0;
        m.step_batch(frames, &mut scratch, |v| consume(&mut sink, v)).unwrap();
        black_box(sink);
    });
    secs * 1e9 / n as f64
}

fn table(src: &str, dir: &Path) -> Vec<u32> {
    compile_source(src, dir).unwrap_or_else(|d| panic!("{}", d[0].message))
}

/// One run of a monitor over `frames`, `step` by `step`: with `pass`, its
/// steady pass compiled to Rust (benches/compiled.rs).
fn monitor_run(table: MonitorTable<'_>, pass: Option<&CompiledPass>, state: &mut [u32], frames: &[f32]) {
    let mut m = Monitor::new(table, state).unwrap();
    if let Some(pass) = pass {
        m.use_compiled(pass).unwrap();
    }
    let mut sink = 0;
    for frame in frames.chunks_exact(table.frame_len()) {
        for v in m.step(frame).unwrap() {
            consume(&mut sink, v);
        }
    }
    black_box(sink);
}

/// Nanoseconds per frame of a monitor over `frames` (the best of `reps` runs).
fn per_frame(words: &[u32], frames: &[f32], reps: usize) -> f64 {
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let mut state = vec![0u32; t.state_words()];
    time(reps, || monitor_run(t, None, &mut state, frames)) * 1e9 / (frames.len() / t.frame_len()) as f64
}

/// Nanoseconds per frame of a monitor over `frames`, interpreted and with
/// `pass`, measured in turns.
fn per_frame_compiled(words: &[u32], pass: &CompiledPass, frames: &[f32], reps: usize) -> (f64, f64) {
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let mut state = vec![0u32; t.state_words()];
    let n = frames.len() / t.frame_len();
    let mut state2 = state.clone();
    let (interpreted, compiled) = time_pair(
        reps,
        || monitor_run(t, None, &mut state, frames),
        || monitor_run(t, Some(pass), &mut state2, frames),
    );
    (interpreted * 1e9 / n as f64, compiled * 1e9 / n as f64)
}

/// One temporal node over predicates, `W` its window: `(operator, spec)`;
/// then a window `W` over a response of its own (a window over an operand
/// with open times), a window `W` beside a short nested one (a combination
/// with a swept leaf), a past window `W` over a response and a since `W`
/// over an open `ψ` (their final parts from extrema: `monitor/past_open.rs`).
const WINDOW_SHAPES: [(&str, &str); 14] = [
    ("F", "F[0, W] (p > 0)"),
    ("G", "G[0, W] (p > 0)"),
    ("O", "O[0, W] (p > 0)"),
    ("H", "H[0, W] (p > 0)"),
    ("U", "(p > -0.9) U[0, W] (q > 0.9)"),
    ("S", "(p > -0.9) S[0, W] (q > 0.9)"),
    ("G(p→F10q)", "G[0, W] ((p > 0) -> F[0, 10] (q > 0))"),
    ("F∧F10G5", "F[0, W] (p > 0) && F[0, 10] (G[0, 5] (q > 0))"),
    ("H(p→F10q)", "H[0, W] ((p > 0) -> F[0, 10] (q > 0))"),
    ("pS(F5q)", "(p > -0.9) S[0, W] (F[0, 5] (q > 0.9))"),
    ("F10(G p)", "F[0, 10] (G[0, W] (p > 0))"),
    ("G10(F p)", "G[0, 10] (F[0, W] (p > 0))"),
    ("H5(F p)", "H[0, 5] (F[0, W] (p > 0))"),
    ("G10(pU q)", "G[0, 10] ((p > 0) U[0, W] (q > 0))"),
];

/// The window tables' header, and a row of ns per frame at w = 10 … 10000.
fn window_header() -> String {
    format!(
        "{:<12} {:>10} {:>10} {:>10} {:>10} {:>16}",
        "operator", "w=10", "w=100", "w=1000", "w=10000", "w=10000 / w=10"
    )
}
fn window_row(name: &str, ns: [f64; 4]) -> String {
    format!("{:<12} {:>8.1}ns {:>8.1}ns {:>8.1}ns {:>8.1}ns {:>15.2}×", name, ns[0], ns[1], ns[2], ns[3], ns[3] / ns[0])
}

fn window_flatness(quick: bool) {
    println!("\n## Per-frame cost of one temporal node against its window (scalar inputs)");
    println!("{}", window_header());
    let n = if quick { 20_000 } else { 400_000 };
    let mut rng = Rng(1);
    let frames: Vec<f32> = rng.vec(2 * n);
    for (name, shape) in WINDOW_SHAPES {
        let tables: Vec<Vec<u32>> = [10, 100, 1000, 10_000]
            .iter()
            .map(|w| {
                table(
                    &format!("input p: f32\ninput q: f32\nspec s = {}", shape.replace('W', &w.to_string())),
                    ".".as_ref(),
                )
            })
            .collect();
        // The four windows in turns, the best of each: a burst of noise then
        // slows all four, not the one a ratio compares.
        let mut ns = [f64::INFINITY; 4];
        for _ in 0..5 {
            for (best, words) in ns.iter_mut().zip(&tables) {
                *best = best.min(per_frame(words, &frames, 1));
            }
        }
        println!("{}", window_row(name, ns));
    }
}

/// The real patch-set example (examples/bikes/patches: 16 regions × 32
/// dimensions a frame, five chamfer distances to target sets, five specs):
/// the whole monitor step against the distances alone, in turns.
fn patch_frame(quick: bool) {
    println!("\n## The bikes video as patch sets (16 × 32, 5 chamfer targets, 5 specs) against its distances alone");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bikes/patches");
    let words = table(&std::fs::read_to_string(dir.join("patches.etl")).unwrap(), &dir);
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let trace = etl::compiler::npy::load_npy(&dir.join("patches.npy")).unwrap();
    // The 250 frames cycled: one pass over the video is too short to time.
    let frames = trace.data.repeat(if quick { 1 } else { 40 });
    let n = frames.len() / t.frame_len();
    let targets: Vec<_> = (0..t.target_count()).map(|i| t.embeddings(TargetId(i as u32))).collect();
    let mut out = vec![0f32; targets.len()];
    let mut state = vec![0u32; t.state_words()];
    let [monitor_s, distances_s] = time_turns(
        if quick { 3 } else { 15 },
        [&mut || monitor_run(t, None, &mut state, &frames), &mut || {
            for frame in frames.chunks_exact(t.frame_len()) {
                distance::to_targets(etl::runtime::table::Metric::Chamfer, frame, &targets, &mut out);
                black_box(&out);
            }
        }],
    );
    let (monitor_ns, distances_ns) = (monitor_s * 1e9 / n as f64, distances_s * 1e9 / n as f64);
    println!(
        "monitor: {monitor_ns:.0} ns/frame; the {} chamfer distances alone: {distances_ns:.0} ns/frame; ratio {:.3}×",
        targets.len(),
        monitor_ns / distances_ns
    );
}

fn whole_frame(quick: bool, dir: &Path) {
    let mut sink = 0;
    println!("\n## A whole frame (d = 768, 16 targets, 10 formula nodes) against its 16 distances alone");
    let d = specs::FRAME_DIMS;
    let mut rng = Rng(2);
    for i in 0..specs::FRAME_TARGETS {
        npy::write_npy(&dir.join(format!("t{i}.npy")), &[d], &rng.vec(d)).unwrap();
    }
    let src = specs::frame_spec();
    let words = table(&src, dir);
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let formula_nodes = t.node_count() - t.signal_count() - 16;
    let n = if quick { 500 } else { 20_000 };
    let frames = rng.vec(n * d);
    let targets: Vec<_> = (0..16).map(|i| t.embeddings(TargetId(i))).collect();
    let metric = etl::runtime::table::Metric::Cos;
    // The baseline is the fastest way to get the 16 distances: all targets in
    // one call, as the monitor computes them (one-by-one `to_target` is slower).
    let mut out = [0f32; 16];
    let mut state = vec![0u32; t.state_words()];
    let mut state2 = state.clone();
    let [monitor_s, compiled_s, distances_s] = time_turns(
        if quick { 3 } else { 15 },
        [
            &mut || monitor_run(t, None, &mut state, &frames),
            &mut || monitor_run(t, Some(&compiled::frame::PASS), &mut state2, &frames),
            &mut || {
                for frame in frames.chunks_exact(d) {
                    distance::to_targets(metric, frame, &targets, &mut out);
                    black_box(&out);
                }
            },
        ],
    );
    let per = |s: f64| s * 1e9 / n as f64;
    let (monitor_ns, compiled_ns, distances_ns) = (per(monitor_s), per(compiled_s), per(distances_s));
    let one_by_one_ns = time(5, || {
        for frame in frames.chunks_exact(d) {
            for target in &targets {
                black_box(distance::to_target(metric, frame, target));
            }
        }
    }) * 1e9
        / n as f64;
    println!("formula nodes above the predicates: {formula_nodes} (plus 16 predicates, 16 distances)");
    println!(
        "monitor: {monitor_ns:.0} ns/frame; distances alone: {distances_ns:.0} ns/frame (to_targets; one to_target call each: {one_by_one_ns:.0} ns)"
    );
    println!("ratio monitor / distances: {:.3}× (goal ≤ 1.2×)", monitor_ns / distances_ns);
    println!(
        "ratio monitor with its steady pass compiled to Rust / distances: {:.3}× ({compiled_ns:.0} ns/frame)",
        compiled_ns / distances_ns
    );
    // The 16 dot products of a frame through each kernel this CPU runs.
    let rows: Vec<&[f32]> = targets.iter().map(|t| t.data).collect();
    for kernel in ["avx512", "avx2", "single"] {
        if distance::dots4_kernel(kernel, &frames[..d], [rows[0], rows[1], rows[2], rows[3]]).is_none() {
            println!("  16 dot products, kernel {kernel:<6}: not available on this CPU");
            continue;
        }
        let ns = time(5, || {
            for frame in frames.chunks_exact(d) {
                for four in rows.chunks_exact(4) {
                    black_box(distance::dots4_kernel(kernel, frame, [four[0], four[1], four[2], four[3]]));
                }
            }
        }) * 1e9
            / n as f64;
        println!("  16 dot products, kernel {kernel:<6}: {ns:.0} ns/frame");
    }

    // The same with the frame already in cache, as after a transport copies it
    // in: 64 frames (192 KB) cycled through one monitor, which stays in its
    // steady state. Above, every frame comes from memory, which the distances
    // loop overlaps with arithmetic and the monitor's frame check does not.
    let hot = &frames[..64 * d];
    let cycles = if quick { 8 } else { 300 };
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let mut state = vec![0u32; table.state_words()];
    let mut monitor = Monitor::new(table, &mut state).unwrap();
    let mut state2 = vec![0u32; table.state_words()];
    let mut compiled_monitor = Monitor::new(table, &mut state2).unwrap();
    compiled_monitor.use_compiled(&compiled::frame::PASS).unwrap();
    let cycle = |m: &mut Monitor, sink: &mut u32| {
        for _ in 0..cycles {
            for frame in hot.chunks_exact(d) {
                for v in m.step(frame).unwrap() {
                    consume(sink, v);
                }
            }
        }
    };
    let mut sink2 = 0;
    let [hot_monitor_s, hot_compiled_s, hot_distances_s] = time_turns(
        if quick { 3 } else { 15 },
        [&mut || cycle(&mut monitor, &mut sink), &mut || cycle(&mut compiled_monitor, &mut sink2), &mut || {
            for _ in 0..cycles {
                for frame in hot.chunks_exact(d) {
                    distance::to_targets(metric, frame, &targets, &mut out);
                    black_box(&out);
                }
            }
        }],
    );
    let per = |s: f64| s * 1e9 / (cycles * 64) as f64;
    let (hot_monitor_ns, hot_compiled_ns, hot_distances_ns) =
        (per(hot_monitor_s), per(hot_compiled_s), per(hot_distances_s));
    println!(
        "frames in cache: monitor {hot_monitor_ns:.0} ns/frame; distances alone {hot_distances_ns:.0} ns/frame; ratio {:.3}×; compiled pass {hot_compiled_ns:.0} ns/frame, ratio {:.3}×",
        hot_monitor_ns / hot_distances_ns,
        hot_compiled_ns / hot_distances_ns
    );
    black_box(sink ^ sink2);
}

fn chamfer_vs_sgemm(quick: bool) {
    println!("\n## Chamfer 256 × 384 patches (both ways) against a bare sgemm of the same shape");
    let (n, m, d) = (256, 256, 384);
    let mut rng = Rng(3);
    let a = rng.vec(n * d);
    let b = rng.vec(m * d);
    let reps = if quick { 3 } else { 15 };
    let mut c = vec![0f32; n * m];
    let (chamfer, sgemm) = time_pair(
        reps,
        || {
            black_box(distance::chamfer(&a, &b, d));
        },
        || unsafe {
            // SAFETY: a is n×d, b is m×d (read as d×m through its strides), c is n×m;
            // all row-major with the strides given, and no slice aliases another.
            matrixmultiply::sgemm(
                n,
                d,
                m,
                1.0,
                a.as_ptr(),
                d as isize,
                1,
                b.as_ptr(),
                1,
                d as isize,
                0.0,
                c.as_mut_ptr(),
                m as isize,
                1,
            );
            black_box(&c);
        },
    );
    let flops = 2.0 * (n * m * d) as f64;
    println!("chamfer: {:.2} ms ({:.1} GFLOP/s counting one n·m·d product)", chamfer * 1e3, flops / chamfer / 1e9);
    println!("sgemm:   {:.2} ms ({:.1} GFLOP/s)", sgemm * 1e3, flops / sgemm / 1e9);
    println!("chamfer throughput / sgemm throughput: {:.1}% (goal ≥ 50%)", 100.0 * sgemm / chamfer);
    // Each kernel this CPU runs, the one `chamfer` picks among them.
    for kernel in ["avx512", "avx2", "portable"] {
        if distance::chamfer_kernel(kernel, &a, &b, d).is_none() {
            println!("  kernel {kernel:<8}: not available on this CPU");
            continue;
        }
        let secs = time(reps, || {
            black_box(distance::chamfer_kernel(kernel, &a, &b, d));
        });
        println!("  kernel {kernel:<8}: {:.2} ms, {:.1}% of sgemm", secs * 1e3, 100.0 * sgemm / secs);
    }
}

fn offline_scoring(quick: bool, dir: &Path) {
    let mut sink = 0;
    println!("\n## Offline scoring of predicted traces (the planner's workload): 1024 traces × 15 frames, d = 768");
    let d = 768;
    let mut rng = Rng(4);
    npy::write_npy(&dir.join("goal.npy"), &[d], &rng.vec(d)).unwrap();
    npy::write_npy(&dir.join("avoid.npy"), &[8, d], &rng.vec(8 * d)).unwrap();
    let src = "metric cos\ninput z: f32[768]\ntarget goal = \"goal.npy\"\ntarget avoid = \"avoid.npy\"\n\
               spec reach_avoid = F[0, 14] (dist(z, goal) < 0.9) && G[0, 14] (dist(z, avoid) > 0.1)\n";
    let words = table(src, dir);
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let traces = if quick { 64 } else { 1024 };
    let data = rng.vec(traces * 15 * d);
    let mut state = vec![0u32; t.state_words()];
    let mut m = Monitor::new(t, &mut state).unwrap();
    let monitor = time(5, || {
        for trace in data.chunks_exact(15 * d) {
            m.reset();
            for frame in trace.chunks_exact(d) {
                m.step(frame).unwrap().for_each(|v| consume(&mut sink, v));
            }
            let first = m.finish().next();
            black_box(first);
        }
    });
    let program = etl::compiler::check_source(src, dir).unwrap();
    let reference = time(3, || {
        for trace in data.chunks_exact(15 * d) {
            let tr = etl::compiler::trace::Trace::from_frames(d, trace.to_vec());
            black_box(etl::compiler::reference::evaluate(&program, &program.specs[0].formula, &tr)[0]);
        }
    });
    println!(
        "monitor: {:.0} traces/s; reference evaluator: {:.0} traces/s",
        traces as f64 / monitor,
        traces as f64 / reference
    );
    println!("ratio monitor / reference: {:.2}× faster", reference / monitor);
    black_box(sink);
}

/// Samples/s on the scalar formulas the peers are measured on (benches/peers.py).
fn peer_formulas(quick: bool) {
    println!("\n## Scalar formulas the peers run too (samples/s; benches/run_all.sh adds RTAMT and Reelay)");
    let n = if quick { 20_000 } else { 1_000_000 };
    // The same sample values as benches/peers.py.
    let frames: Vec<f32> = (0..n as u64)
        .flat_map(|i| [((i * 7919) % 1000) as f32 / 500.0 - 1.0, ((i * 104_729) % 1000) as f32 / 500.0 - 1.0])
        .collect();
    for ((id, formula), pass) in specs::PEER_FORMULAS.into_iter().zip(&compiled::PEERS) {
        let src = specs::peer_spec(formula);
        let words = table(&src, ".".as_ref());
        let (ns, compiled_ns) = per_frame_compiled(&words, pass, &frames, 5);
        let batched = per_frame_batched(&words, &frames, 5);
        println!("etl {id} {:.0} samples/s  ({formula})", 1e9 / ns);
        println!(
            "etl-compiled {id} {:.0} samples/s  (its steady pass compiled to Rust, `etlc rust`: {:.2}× the interpreter)",
            1e9 / compiled_ns,
            ns / compiled_ns
        );
        println!(
            "etl-batch {id} {:.0} samples/s  (step_batch, 256 frames per pass: {:.2}× step)",
            1e9 / batched,
            ns / batched
        );
    }
}

/// `Monitor::step` under `options` over `frames`, every verdict (and
/// witness) used.
fn run_with(words: &[u32], frames: &[f32], options: etl::runtime::Options) {
    run_compiled_with(words, None, frames, options);
}

/// [`run_with`], with the steady pass compiled to Rust if `pass` is given;
/// a digest of every verdict it saw.
fn run_compiled_with(
    words: &[u32],
    pass: Option<&CompiledPass>,
    frames: &[f32],
    options: etl::runtime::Options,
) -> u32 {
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let mut state = vec![0u32; t.state_words_for(options)];
    let mut m = Monitor::with_options(t, &mut state, options).unwrap();
    if let Some(pass) = pass {
        m.use_compiled(pass).unwrap();
    }
    let mut sink = 0;
    for frame in frames.chunks_exact(t.frame_len()) {
        for v in m.step(frame).unwrap() {
            consume(&mut sink, v);
            sink ^= v.witness.map_or(0, |w| w.0 as u32);
        }
    }
    black_box(sink)
}

/// Two scalar inputs on both sides of 0, `n` frames.
fn peer_frames(n: usize) -> Vec<f32> {
    (0..n as u64)
        .flat_map(|i| [((i * 7919) % 1000) as f32 / 500.0 - 1.0, ((i * 104_729) % 1000) as f32 / 500.0 - 1.0])
        .collect()
}

/// What a monitor option costs on the peers' scalar formulas: the step
/// with `options` against the plain step, in turns.
fn option_cost(quick: bool, what: &str, options: etl::runtime::Options, goal: f64) {
    let n = if quick { 20_000 } else { 200_000 };
    let frames = peer_frames(n);
    let reps = if quick { 2 } else { 5 };
    let plain = etl::runtime::Options::default();
    for (id, formula) in specs::PEER_FORMULAS {
        let words = table(&specs::peer_spec(formula), ".".as_ref());
        let (base, with) = time_pair(reps, || run_with(&words, &frames, plain), || run_with(&words, &frames, options));
        let per = |s: f64| s * 1e9 / n as f64;
        println!(
            "{what} {id} plain {:.1} ns, with {what} {:.1} ns: {:.2}× (goal ≤ {goal}×)",
            per(base),
            per(with),
            with / base
        );
    }
}

/// What witnesses cost: `Monitor::step` with `Options::witnesses` against the
/// plain step, in turns, on the peers' scalar formulas and the bikes spec's
/// 1280-float embeddings.
fn witness_cost(quick: bool, dir: &Path) {
    println!("\n## Witnesses (Options::witnesses) against the plain step, ns/frame, in turns");
    let reps = if quick { 2 } else { 5 };
    let with_witnesses = etl::runtime::Options { early: false, witnesses: true };
    option_cost(quick, "witnesses", with_witnesses, 1.5);
    let run = |words: &[u32], frames: &[f32], witnesses: bool| {
        run_with(words, frames, etl::runtime::Options { early: false, witnesses })
    };
    let bikes = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bikes");
    let program_src = std::fs::read_to_string(bikes.join("visit.etl")).unwrap();
    let words = table(&program_src, &bikes);
    let trace = etl::compiler::npy::load_npy(&bikes.join("trace.npy")).unwrap();
    let frames: Vec<f32> =
        trace.data.iter().copied().cycle().take(trace.data.len() * if quick { 2 } else { 8 }).collect();
    let count = frames.len() / 1280;
    let (plain, witnessed) = time_pair(reps, || run(&words, &frames, false), || run(&words, &frames, true));
    let _ = dir;
    println!(
        "witness bikes plain {:.0} ns, with witnesses {:.0} ns: {:.2}× (5 specs over 1280-float embeddings; the distances dominate)",
        plain * 1e9 / count as f64,
        witnessed * 1e9 / count as f64,
        witnessed / plain
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    // Other arguments name sections to run (`cargo bench --bench suite -- chamfer`); none runs all.
    let only: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let run = |name: &str| only.is_empty() || only.iter().any(|o| name.contains(o.as_str()));
    let dir = std::env::temp_dir().join(format!("etl-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    println!("# etl benchmark suite{}", if quick { " (quick mode: figures are noisy)" } else { "" });
    if run("window") {
        window_flatness(quick);
    }
    if run("early") {
        early::flatness(quick);
        early::swept(quick);
        early::cost(quick);
        early::compiled(quick);
    }
    if run("frame") {
        whole_frame(quick, &dir);
        patch_frame(quick);
    }
    if run("chamfer") {
        chamfer_vs_sgemm(quick);
    }
    if run("offline") {
        offline_scoring(quick, &dir);
    }
    if run("peers") {
        peer_formulas(quick);
    }
    if run("witness") {
        witness_cost(quick, &dir);
    }
    std::fs::remove_dir_all(&dir).ok();
}
