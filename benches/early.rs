//! The early-verdict tables of the suite (`cargo bench --bench suite -- early`):
//! flatness against the window, the shapes still linear in a window, and the
//! early step against the plain one (issue 15).

use super::*;

/// Nanoseconds per frame of an early-verdict monitor over the frames after
/// the first `skip` (its interval pass grows with the frames until the
/// windows are full), every verdict used (the best of `reps` runs).
fn per_frame_early(words: &[u32], frames: &[f32], skip: usize, reps: usize) -> f64 {
    let (t, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).unwrap();
    let mut state = vec![0u32; t.state_words_with_early()];
    let (warm, timed) = frames.split_at((skip * t.frame_len()).min(frames.len()));
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let mut m = Monitor::with_early_verdicts(t, &mut state).unwrap();
        let mut sink = 0;
        for frame in warm.chunks_exact(t.frame_len()) {
            m.step(frame).unwrap().for_each(|v| consume(&mut sink, v));
        }
        let start = Instant::now();
        for frame in timed.chunks_exact(t.frame_len()) {
            m.step(frame).unwrap().for_each(|v| consume(&mut sink, v));
        }
        best = best.min(start.elapsed().as_secs_f64());
        black_box(sink);
    }
    best * 1e9 / (timed.len() / t.frame_len()).max(1) as f64
}

/// [`window_flatness`] with early verdicts (issue 15's goal: w = 10000
/// within 1.5× of w = 10). Each row's window `w` is kept implicitly (a
/// closed spec, monitor/closed*.rs, an inner window of one in
/// monitor/closed_inner.rs, or of a past window in monitor/closed_past.rs)
/// or swept from extrema (a past window over an open operand,
/// monitor/past_open.rs); only parts of bounded delay are swept.
pub fn flatness(quick: bool) {
    println!("\n## Early verdicts: per-frame cost of one temporal node against its window (scalar inputs)");
    println!("{}", window_header());
    let mut rng = Rng(1);
    for (name, shape) in WINDOW_SHAPES {
        // Past the first `w` frames (the windows full), then 20 000 more.
        let ns = windows_in_turns(
            &mut rng,
            shape,
            [10, 100, 1000, 10_000],
            |w| {
                if quick { (0, 2_000) } else { (w, w + 20_000) }
            },
            if quick { 1 } else { 3 },
        );
        println!("{}", window_row(name, ns));
    }
}

/// [`per_frame_early`] of `shape` at each window `w` (for `W`), the windows
/// timed in turns — each round times every window once, and each keeps its
/// best — so that the VM's drift during a row moves all of its columns
/// alike. `frames(w)` is `(skip, n)`: frames before the timing, and in all.
fn windows_in_turns<const N: usize>(
    rng: &mut Rng,
    shape: &str,
    windows: [usize; N],
    frames: impl Fn(usize) -> (usize, usize),
    rounds: usize,
) -> [f64; N] {
    let runs = windows.map(|w| {
        let words = table(
            &format!(
                "input p: f32\ninput q: f32\nspec s = {}",
                shape.replace("W/2", &(w / 2).to_string()).replace('W', &w.to_string())
            ),
            ".".as_ref(),
        );
        let (skip, n) = frames(w);
        (words, rng.vec(2 * n), skip)
    });
    let mut best = [f64::INFINITY; N];
    for _ in 0..rounds {
        for (b, (words, frames, skip)) in best.iter_mut().zip(&runs) {
            *b = b.min(per_frame_early(words, frames, *skip, 1));
        }
    }
    best
}

/// Wider shapes (issue 15): a window over a long combination, flat once the
/// combination is kept implicitly (`F10(F∧G)`: its delay over twice the
/// root's window, `monitor/closed_combination.rs`; at w = 10 it is swept,
/// cheaper there; `G10(p→Fq)` is a response at every w,
/// `monitor/closed_response.rs`, and `Gw(p→Fw q)` too, past w = 20 with a
/// raise tree, monitor/raise_tree.rs; `Fw(p∧Gw q)` is its dual, run as it
/// over negated values; `G10(p→F2,w q)` one with a later window, and
/// `Gw(p→Fw/2,w q)` one whose later window grows with the root's, past
/// w = 20 beside a raise tree; `W/2` is half of w), and shapes whose long node the sweep keeps by the part that changed: an
/// until over an operand with open times (`until_sweep`, monitor/sweep.rs),
/// a short since over a long window (monitor/past_part.rs; at w = 10 the
/// window is as long as the operand's delay and monitor/past_open.rs takes
/// it). Such a sweep costs what its operands change a frame, which grows
/// slowly with the window on random inputs (the records of a running `min`
/// or `max`). (A short past window over a long window over values is flat
/// since monitor/closed_past.rs, a window over a long until over values
/// since the until's sweep by the part that changed: flatness rows.)
/// Then both windows of an until over a window growing (`(Fw p)U w q`: a
/// lone until, its closing times kept until decided, monitor/until_sweep.rs),
/// and the shapes still linear in `w`: the same until read by another node
/// (its closing times folded every frame), and a past window as long as its
/// operand's delay, under a since or another window (monitor/past_open.rs
/// rewrites every open time every frame).
/// w = 10, 100, 1000.
const SWEPT_SHAPES: [(&str, &str); 13] = [
    ("G10(p→Fq)", "G[0, 10] ((p > 0) -> F[0, W] (q > 0))"),
    ("Gw(p→Fw q)", "G[0, W] ((p > 0) -> F[0, W] (q > 0))"),
    ("Fw(p∧Gw q)", "F[0, W] ((p > 0) && G[0, W] (q > 0))"),
    ("G10(p→F2,w q)", "G[0, 10] ((p > 0) -> F[2, W] (q > 0))"),
    ("Gw(p→Fw/2,w q)", "G[0, W] ((p > 0) -> F[W/2, W] (q > 0))"),
    ("F10(F∧G)", "F[0, 10] (F[0, W] (p > 0) && G[0, W] (q > 0))"),
    ("(F10p)U q", "(F[0, 10] (p > 0)) U[0, W] (q > 0.9)"),
    ("pU(F5q)", "(p > -0.9) U[0, W] (F[0, 5] (q > 0.9))"),
    ("(G p)S10 q", "(G[0, W] (p > 0)) S[0, 10] (q > 0)"),
    ("(Fw p)U w q", "(F[0, W] (p > 0)) U[0, W] (q > 0.9)"),
    ("G10((Fw p)U w q)", "G[0, 10] ((F[0, W] (p > 0)) U[0, W] (q > 0.9))"),
    ("(Gw p)S w q", "(G[0, W] (p > 0)) S[0, W] (q > 0)"),
    ("G10(Ow Gw p)", "G[0, 10] (O[0, W] (G[0, W] (p > 0)))"),
];

/// [`flatness`] for [`SWEPT_SHAPES`]: the wider shapes, and what is left to make flat.
pub fn swept(quick: bool) {
    println!("\n## Early verdicts: wider shapes, and those still swept in time linear in a window (scalar inputs)");
    println!("{:<18} {:>10} {:>10} {:>10} {:>16}", "shape", "w=10", "w=100", "w=1000", "w=1000 / w=10");
    let mut rng = Rng(1);
    for (name, shape) in SWEPT_SHAPES {
        let ns =
            windows_in_turns(&mut rng, shape, [10, 100, 1000], |w| if quick { (0, 1_000) } else { (w, w + 10_000) }, 1);
        println!("{:<18} {:>8.1}ns {:>8.1}ns {:>8.1}ns {:>15.2}×", name, ns[0], ns[1], ns[2], ns[2] / ns[0]);
    }
}

/// What early verdicts cost: `Monitor::step` with `Options::early` against
/// the plain step, in turns (issue 15's goal: ≤ 3×).
pub fn cost(quick: bool) {
    println!("\n## Early verdicts (Options::early) against the plain step, ns/frame, in turns");
    option_cost(quick, "early", etl::runtime::Options { early: true, witnesses: false }, 3.0);
}

/// The compiled pass (`Monitor::use_compiled`) under early verdicts: what it
/// saves on the early step against what it saves on the plain one, all four
/// in turns (issue 15: early monitors take the compiled pass "as fast as
/// without"; the interval pass after it stays interpreted).
pub fn compiled(quick: bool) {
    println!("\n## Early verdicts with the compiled pass (Monitor::use_compiled), ns/frame, in turns");
    let n = if quick { 20_000 } else { 200_000 };
    let frames = peer_frames(n);
    let reps = if quick { 2 } else { 5 };
    let (plain, early) = (etl::runtime::Options::default(), etl::runtime::Options { early: true, witnesses: false });
    for ((id, formula), pass) in specs::PEER_FORMULAS.into_iter().zip(&compiled::PEERS) {
        let words = table(&specs::peer_spec(formula), ".".as_ref());
        let run = |pass: Option<&CompiledPass>, options| run_compiled_with(&words, pass, &frames, options);
        // The same verdicts, or the comparison means nothing.
        assert_eq!(run(None, early), run(Some(pass), early), "{id}: early verdicts with the compiled pass");
        let [p, pc, e, ec] = time_turns(
            reps,
            [
                &mut || {
                    run(None, plain);
                },
                &mut || {
                    run(Some(pass), plain);
                },
                &mut || {
                    run(None, early);
                },
                &mut || {
                    run(Some(pass), early);
                },
            ],
        );
        let per = |s: f64| s * 1e9 / n as f64;
        println!(
            "early-compiled {id} plain {:.1} -> {:.1} ns compiled (saves {:.1}); early {:.1} -> {:.1} ns compiled (saves {:.1})",
            per(p),
            per(pc),
            per(p - pc),
            per(e),
            per(ec),
            per(e - ec)
        );
    }
}
