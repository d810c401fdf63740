//! Past windows against the old pass: over operands with open times
//! (`monitor/past_open.rs`) and over implicit inner windows
//! (`monitor/closed_past.rs`).

use super::{events, run_hand_written, run_levels, run_then_reset, two_input_source};
use etl::runtime::MonitorTable;
use etl::runtime::table::SpecId;
use proptest::prelude::*;

/// Past windows over operands with open times (`monitor/past_open.rs` when
/// the window reaches back at least the operand's delay;
/// `monitor/past_part.rs` otherwise) — `O`, `H`, with `a > 0`, over a response, over until, a
/// window shorter than the operand's delay, one inside a combination; since
/// over an open `ψ`, over both open, over an open `φ` (the other aligned by
/// a delay line) — against the old pass.
#[test]
fn past_windows_over_open_operands_are_the_old_passes() {
    let src = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               spec once = O[0, 6] (F[0, 2] (x >= 0.75))\n\
               spec hist = H[0, 5] (G[0, 3] (y > -0.5))\n\
               spec late = O[2, 7] (F[1, 3] (y > 0.5))\n\
               spec response = H[0, 8] ((y > 0) -> F[0, 2] (x >= 0.5))\n\
               spec until = O[0, 4] ((y > 0) U[0, 3] (x >= 0.5))\n\
               spec short = H[0, 1] (F[0, 4] (x > 0.2))\n\
               spec inside = G[0, 3] (x > 0.1) && H[0, 6] (F[0, 2] (y > 0))\n\
               spec since = (y > -0.5) S[0, 6] (F[0, 2] (x >= 0.75))\n\
               spec since_late = (F[0, 1] (y > -0.75)) S[1, 5] (G[0, 1] (x > 0.2))\n\
               spec since_open_phi = (G[0, 2] (y > -0.5)) S[0, 4] (x >= 0.5)\n";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    run_hand_written(&words);
}

/// Past windows over implicit inner windows (`monitor/closed_past.rs`): `O`
/// and `H` over `F` and `G` over values, windows that start late (`a > 0`,
/// `c > 0`), shorter and longer than the inner delay, one time long, and
/// range ends that decide the inner window as it opens (`x ≤ −0.5` never
/// holds, `x ≥ −0.5` always does) — against the old pass, on the
/// hand-written frames and on random ones over unbounded inputs.
const PAST_OVER_INNER: &str = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               spec h_f = H[0, 3] (F[0, 9] (x >= 0.75))\n\
               spec h_g = H[1, 4] (G[2, 8] (y > -0.5))\n\
               spec o_f = O[0, 2] (F[1, 11] (y > 0.6))\n\
               spec o_g = O[2, 5] (G[0, 7] (x > 0.1))\n\
               spec wide_h = H[0, 12] (F[0, 4] (y > 0))\n\
               spec wide_o = O[1, 9] (G[0, 3] (y < 0.5))\n\
               spec late = H[3, 6] (F[0, 8] (x > 0.5))\n\
               spec one = H[2, 2] (F[0, 6] (x > 0.5))\n\
               spec late_inner = O[0, 1] (F[4, 9] (y > 0))\n\
               spec h_f_never = H[0, 2] (F[0, 6] (x <= -0.5))\n\
               spec h_g_always = H[0, 3] (G[1, 6] (x >= -0.5))\n\
               spec o_f_never = O[1, 3] (F[0, 5] (x <= -0.5))\n\
               spec o_g_always = O[0, 2] (G[0, 5] (x >= -0.5))\n\
               spec h_g_never = H[0, 4] (G[0, 6] (x <= -0.5))\n\
               spec o_f_always = O[0, 4] (F[2, 6] (x >= -0.5))\n";

#[test]
fn past_windows_over_implicit_inner_windows_are_the_old_passes() {
    let words =
        etl::compiler::compile_source(PAST_OVER_INNER, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    assert_eq!(table.closed_specs(), (1 << table.spec_count()) - 1, "every spec is closed");
    for s in 0..table.spec_count() {
        assert!(table.is_past_closed(SpecId(s as u32)), "spec {s} keeps its inner window implicitly");
    }
    run_hand_written(&words);
    // Unbounded inputs (no range end decides), random frames.
    let unbounded = PAST_OVER_INNER.replace(" in [0, 1]", "").replace(" in [-1, 1]", "");
    let words = etl::compiler::compile_source(&unbounded, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let frames: Vec<f32> = (0..600)
        .map(|_| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            // Values on both sides of each threshold, a few exactly on one.
            [-0.5f32, 0.0, 0.1, 0.5, 0.6, 0.75][(seed % 6) as usize] + if seed >> 40 & 1 == 0 { 0.0 } else { 0.05 }
        })
        .collect();
    run_then_reset(&words, 2, frames, 40);
}

/// One random past window over a window over a comparison
/// ([`PAST_OVER_INNER`]'s class): `O`/`H`, `F`/`G`, windows with `d > a`,
/// thresholds inside and outside the inputs' declared range `[-1, 1]`.
fn past_over_inner() -> impl Strategy<Value = String> {
    let window = |most: u32| (0..=most, 0..=most).prop_map(|(lo, len)| (lo, lo + len));
    (any::<bool>(), window(6), any::<bool>(), window(8), any::<bool>(), any::<bool>(), 0usize..6).prop_map(
        |(once, (a, b), eventually, (c, d), on_x, above, threshold)| {
            // The inner window reaches past the root's `a`: the spec has a delay.
            let d = d.max(a + 1);
            let root = if once { "O" } else { "H" };
            let inner = if eventually { "F" } else { "G" };
            let signal = if on_x { "x" } else { "y" };
            let sense = if above { ">" } else { "<" };
            let threshold = [-1.5, -0.5, 0.0, 0.25, 0.5, 1.5][threshold];
            format!("{root}[{a}, {b}] ({inner}[{c}, {d}] ({signal} {sense} {threshold}))")
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Random past windows over windows over values (`monitor/closed_past.rs`)
    /// against the old pass, with NaN frames, forks, `finish` and `reset`.
    #[test]
    fn random_past_windows_over_inner_windows_are_the_old_passes(
        specs in proptest::collection::vec(past_over_inner(), 1..4),
        ranged in any::<bool>(),
        values in proptest::collection::vec((0usize..7, 0usize..7), 0..90),
        events in events(),
    ) {
        let src = two_input_source(ranged, &specs, |i, spec| format!("spec s{i} = {spec}\n"));
        let words = etl::compiler::compile_source(&src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        // Alone, a spec is of the class (beside others, a shared inner
        // window makes both swept).
        prop_assert!(specs.len() > 1 || table.is_past_closed(SpecId(0)), "{src}");
        run_levels(&src, &values, &events);
    }
}

/// Past windows shorter than their operands' delay (`monitor/past_part.rs`:
/// only the open times whose windows hold a position an operand changed are
/// swept) — since over a long `φ`, over a long `ψ`, with `a > 0`; `O` and
/// `H` over windows, a boolean, an until; one read by a window, and a past
/// window over one — against the old pass: every record once, every
/// interval. Each is another spec's operand too (a shared node), so that
/// no closed spec keeps it.
#[test]
fn short_past_windows_over_long_operands_are_the_old_passes() {
    let src = "input x: f32 in [-1, 1]\n\
               input z: f32\n\
               spec since_phi = (G[0, 9] (z > -0.5)) S[0, 3] (x > 0)\n\
               spec over_since_phi = F[0, 2] ((G[0, 9] (z > -0.5)) S[0, 3] (x > 0))\n\
               spec since_psi = (x > -0.75) S[0, 2] (F[0, 8] (z > 0.5))\n\
               spec since_late = (F[0, 8] (z > 0.5)) S[1, 4] (G[0, 6] (x > -0.5))\n\
               spec once = O[0, 2] (G[0, 8] (z > 0))\n\
               spec over_once = G[0, 1] (O[0, 2] (G[0, 8] (z > 0)))\n\
               spec hist_late = H[1, 3] (F[0, 7] (z > 0.25))\n\
               spec over_hist = F[0, 3] (H[1, 3] (F[0, 7] (z > 0.25)))\n\
               spec hist_bool = H[0, 2] ((x > 0) || F[0, 6] (z > 0.5))\n\
               spec once_until = O[0, 3] ((z > -0.5) U[0, 7] (x > 0.5))\n\
               spec past_of_past = H[0, 1] (O[0, 2] (G[0, 8] (z > 0)))\n";
    let words = super::with_swept_specs(src, &[0, 2, 4, 6, 8, 9]);
    run_then_reset(&words, 2, super::rising_then_falling(), 15);
}

/// One random past window shorter than its operand's delay: `O`, `H` or a
/// since, over a window (or an until) over a comparison, its end before the
/// operand's delay; a since's other operand a comparison or a window of
/// another delay (its time final now elsewhere).
fn short_past_over_long() -> impl Strategy<Value = String> {
    let value = (any::<bool>(), any::<bool>(), 0usize..6).prop_map(|(on_x, above, threshold)| {
        let signal = if on_x { "x" } else { "y" };
        let sense = if above { ">" } else { "<" };
        format!("({signal} {sense} {})", [-1.5, -0.5, 0.0, 0.25, 0.5, 1.5][threshold])
    });
    let long = (0usize..3, 2u32..12, value.clone(), value.clone()).prop_map(|(kind, d, v, w)| {
        let long = match kind {
            0 => format!("(F[0, {d}] {v})"),
            1 => format!("(G[0, {d}] {v})"),
            _ => format!("({w} U[0, {d}] {v})"),
        };
        (long, d)
    });
    // A since's other operand: a comparison, or a window with a delay of its own.
    let other = (0usize..3, 1u32..5, value.clone()).prop_map(|(kind, c, v)| match kind {
        0 => v,
        1 => format!("(F[0, {c}] {v})"),
        _ => format!("(G[0, {c}] {v})"),
    });
    (0usize..4, long, 0u32..3, 0u32..12, other).prop_map(|(root, (long, d), a, b, other)| {
        // The window ends before the operand's delay.
        let b = a + b % (d - a.min(d - 1)).max(1);
        let (a, b) = (a.min(d - 1), b.min(d - 1));
        match root {
            0 => format!("O[{a}, {b}] {long}"),
            1 => format!("H[{a}, {b}] {long}"),
            2 => format!("{other} S[{a}, {b}] {long}"),
            _ => format!("{long} S[{a}, {b}] {other}"),
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Random past windows shorter than their operands' delay
    /// (`monitor/past_part.rs`), each a spec's root and read by a window of
    /// another spec (so that no closed spec keeps it), against the old pass,
    /// with NaN frames, forks, `finish` and `reset`.
    #[test]
    fn random_short_past_windows_over_long_operands_are_the_old_passes(
        specs in proptest::collection::vec(short_past_over_long(), 1..3),
        ranged in any::<bool>(),
        values in proptest::collection::vec((0usize..7, 0usize..7), 0..90),
        events in events(),
    ) {
        let src = two_input_source(ranged, &specs, |i, spec| format!("spec p{i} = {spec}\nspec over{i} = F[0, 2] ({spec})\n"));
        run_levels(&src, &values, &events);
    }
}
