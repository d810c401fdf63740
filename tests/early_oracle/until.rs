//! Untils that the window sweep keeps (`monitor/until_sweep.rs`)
//! against the old pass: over values and over operands with open times.

use super::{events, rising_then_falling, run_levels, run_then_reset, two_input_source, with_swept_specs};
use proptest::prelude::*;

/// Untils over values that the window sweep keeps (each another spec's root
/// and operand: `monitor/until_sweep.rs`, the recurrence walked
/// back from the newest time while bounds change or a time is flagged new a
/// frame before) — `a = 0`, `1` and `≥ 2`, a `ψ` whose range end decides
/// each time as it opens, `φ` that mostly holds (long runs), unbounded
/// inputs — against the old pass: every record once, every interval.
#[test]
fn swept_untils_over_values_are_the_old_passes() {
    let src = "input x: f32 in [-1, 1]\n\
               input z: f32\n\
               spec u_now = (x > -0.75) U[0, 6] (z > 0.5)\n\
               spec over_u_now = G[0, 3] ((x > -0.75) U[0, 6] (z > 0.5))\n\
               spec u_late = (z > -0.5) U[1, 5] (x > 0.25)\n\
               spec over_u_late = F[0, 2] ((z > -0.5) U[1, 5] (x > 0.25))\n\
               spec u_opens_failed = (z > 0) U[2, 6] (x >= 1.5)\n\
               spec over_u_opens = G[0, 2] ((z > 0) U[2, 6] (x >= 1.5))\n\
               spec u_long = (z > -2) U[0, 12] (x > 0.6)\n\
               spec over_u_long = F[0, 4] ((z > -2) U[0, 12] (x > 0.6))\n";
    let words = with_swept_specs(src, &[0, 2, 4, 6]);
    run_then_reset(&words, 2, rising_then_falling(), 15);
}

/// Untils over operands with open times that the window sweep keeps (each
/// another spec's root and operand: `monitor/until_sweep.rs`, the
/// times whose windows are wholly seen from the value pass's own window and
/// the operands' open bounds, the others walked back while bounds or
/// operands change or a time was written a frame before) — `ψ` or `φ` a
/// window, both windows, behind delay lines, `a = 0`, `1` and `≥ 2`, windows
/// as wide as the operands' delay and narrower (the old sweep), ranges whose
/// end decides a time as it opens — against the old pass: every record once,
/// every interval.
#[test]
fn swept_untils_over_open_operands_are_the_old_passes() {
    let src = "input x: f32 in [-1, 1]\n\
               input z: f32\n\
               spec u_psi = (x > -0.75) U[0, 8] (F[0, 3] (z > 0.5))\n\
               spec over_u_psi = G[0, 3] ((x > -0.75) U[0, 8] (F[0, 3] (z > 0.5)))\n\
               spec u_phi = (F[0, 4] (x > 0.25)) U[0, 9] (z > 0.9)\n\
               spec over_u_phi = F[0, 2] ((F[0, 4] (x > 0.25)) U[0, 9] (z > 0.9))\n\
               spec u_both = (G[0, 2] (z > -1)) U[1, 7] (F[0, 3] (x > 0.5))\n\
               spec over_u_both = G[0, 2] ((G[0, 2] (z > -1)) U[1, 7] (F[0, 3] (x > 0.5)))\n\
               spec u_late = (F[0, 2] (z > 0)) U[2, 9] (x >= 1.5)\n\
               spec over_u_late = G[0, 2] ((F[0, 2] (z > 0)) U[2, 9] (x >= 1.5))\n\
               spec u_narrow = (z > -0.5) U[0, 2] (F[0, 4] (x > 0.6))\n\
               spec over_u_narrow = F[0, 3] ((z > -0.5) U[0, 2] (F[0, 4] (x > 0.6)))\n";
    let words = with_swept_specs(src, &[0, 2, 4, 6, 8]);
    run_then_reset(&words, 2, rising_then_falling(), 15);
}

/// Untils over operands with open times that no other spec reads (lone:
/// the sweep keeps a closing time's bounds — its window wholly seen, its
/// operands open — only until it is decided, and `interval` folds that
/// window anew) — `ψ` or `φ` a window, both, behind delay lines, windows
/// as wide as the operands' delay and wider (`a > 0` compiles to a
/// combination around an until with `a = 0`), a `ψ` that mostly
/// holds and one that seldom does (times left undecided as their windows
/// close), a range end that decides each time as it opens — against the old
/// pass: every record once, every interval.
#[test]
fn lone_untils_over_open_operands_are_the_old_passes() {
    let src = "input x: f32 in [-1, 1]\n\
               input z: f32\n\
               spec u_psi = (x > -0.75) U[0, 8] (F[0, 3] (z > 0.5))\n\
               spec u_phi = (F[0, 4] (x > 0.25)) U[0, 9] (z > 0.9)\n\
               spec u_both = (G[0, 2] (z > -1)) U[0, 7] (F[0, 3] (x > 0.5))\n\
               spec u_late = (F[0, 2] (z > 0)) U[0, 9] (x >= 1.5)\n\
               spec u_wide = (F[0, 3] (x > -0.5)) U[0, 12] (G[0, 5] (z > 0.25))\n\
               spec u_seldom = (G[0, 3] (x > -0.9)) U[0, 10] (F[0, 2] (z > 1.5))\n\
               spec u_delayed = (x > 0) U[0, 6] (G[0, 4] (z > -0.5))\n";
    let words = with_swept_specs(src, &[0, 1, 2, 3, 4, 5, 6]);
    run_then_reset(&words, 2, rising_then_falling(), 15);
}

/// Lone untils on both sides of the 32 specs the plan looks at for them
/// (`Plan::lone_untils`, a `u32`): specs 30 and 31 are kept as lone untils,
/// 32 and 33 swept as any until — the same records and intervals either
/// way, against the old pass.
#[test]
fn lone_untils_past_the_first_32_specs_are_the_old_passes() {
    let mut src = String::from("input x: f32 in [-1, 1]\ninput z: f32\n");
    for k in 0..30 {
        src += &format!("spec filler_{k} = G[0, 2] (x > {})\n", k as f32 / 40.0 - 0.5);
    }
    for k in 30..34 {
        src += &format!("spec u_{k} = (F[0, 4] (x > 0.25)) U[0, 9] (z > {})\n", 0.5 + k as f32 / 100.0);
    }
    let words = with_swept_specs(&src, &[30, 31, 32, 33]);
    run_then_reset(&words, 2, rising_then_falling(), 15);
}

/// One random until over operands with open times, or values: `φ` and `ψ`
/// each a comparison or a window over one, windows as wide as the operands'
/// delay, wider and narrower, thresholds inside and outside the inputs'
/// declared range `[-1, 1]`.
fn until_over_open_operands() -> impl Strategy<Value = String> {
    let operand = (0usize..3, 0u32..5, any::<bool>(), any::<bool>(), 0usize..6).prop_map(
        |(kind, width, on_x, above, threshold)| {
            let signal = if on_x { "x" } else { "y" };
            let sense = if above { ">" } else { "<" };
            let threshold = [-1.5, -0.5, 0.0, 0.25, 0.5, 1.5][threshold];
            let value = format!("({signal} {sense} {threshold})");
            match kind {
                0 => value,
                1 => format!("(F[0, {width}] {value})"),
                _ => format!("(G[0, {width}] {value})"),
            }
        },
    );
    (operand.clone(), 0u32..3, 0u32..10, operand)
        .prop_map(|(phi, a, len, psi)| format!("{phi} U[{a}, {}] {psi}", a + len))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Random untils over operands with open times, each a spec's root and
    /// read by a window of another spec (so that the window sweep keeps it:
    /// `monitor/until_sweep.rs`), against the old pass, with NaN
    /// frames, forks, `finish` and `reset`.
    #[test]
    fn random_untils_over_open_operands_are_the_old_passes(
        untils in proptest::collection::vec(until_over_open_operands(), 1..3),
        ranged in any::<bool>(),
        values in proptest::collection::vec((0usize..7, 0usize..7), 0..90),
        events in events(),
    ) {
        let src = two_input_source(ranged, &untils, |i, until| format!("spec u{i} = {until}\nspec over{i} = G[0, 2] ({until})\n"));
        run_levels(&src, &values, &events);
    }

    /// The same untils read by nothing else (lone: a closing time's bounds
    /// kept only until it is decided, `interval` folding its window anew).
    #[test]
    fn random_lone_untils_over_open_operands_are_the_old_passes(
        untils in proptest::collection::vec(until_over_open_operands(), 1..3),
        ranged in any::<bool>(),
        values in proptest::collection::vec((0usize..7, 0usize..7), 0..90),
        events in events(),
    ) {
        let src = two_input_source(ranged, &untils, |i, until| format!("spec u{i} = {until}\n"));
        run_levels(&src, &values, &events);
    }
}
