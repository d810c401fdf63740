//! Responses, `G[a,b] (c ∨ F[0,d] q)`, and their duals, `F[a,b] (c ∧
//! G[0,d] q)` (`monitor/closed_response.rs`: the operand kept from four
//! positions, not swept; a dual as the response over negated values),
//! against the old pass.

use super::{events, run_levels, run_then_reset, two_input_source};
use etl::runtime::MonitorTable;
use proptest::prelude::*;

/// Responses with and without offsets, `a = b`, `d = 1`, `d` at twice the
/// root's window and past it (with witnesses, swept up to there and an
/// implicit combination past it), `d` up to 32 (the open positions kept
/// as values, `ARRAY_MAX`) and past it, `d` and the window both past the fold's
/// limit (a raise tree of the open positions, `FOLD_MAX` = 20; `d` past
/// twice the window too), the window first or second under `∨`, `q` over a declared
/// range or not, `c` over a declared range or a distance-free input; `F`
/// starting later (`F[e,d]`: `e = d`, `e` past the root's window, a long
/// `F`); duals of the same kinds (offsets, `a = b`, a long `G`, a tree, a
/// later `G`); and beside
/// them windows that are not responses: `x`'s range above 0 (every time
/// holds as it opens), a window read by another spec, an `F` root over `∨`,
/// a dual whose operand is below 0 always or whose `G`'s operand is above 0
/// always. Each with witnesses too (the nested pass) and against every
/// interval query, then `finish`, `reset` and frames again.
#[test]
fn responses_are_the_old_passes() {
    let specs = [
        "G[0, 6] ((x > 0) -> F[0, 3] (z > 0))",
        "G[2, 5] ((z > 0.5) -> F[0, 2] (x > 0.25))",
        "G[0, 4] (F[0, 3] (z > -0.25) || (x < -0.5))",
        "G[3, 3] ((x > -0.5) -> F[0, 1] (z > 0.25))",
        "G[0, 2] ((z > 0) -> F[0, 6] (x > 0.5))",
        "G[1, 3] ((z > -0.5) -> F[0, 20] (x > 0.8))",
        "G[4, 9] ((z > 0.25) -> F[0, 3] (x >= 0))",
        "G[0, 5] ((x >= 0.75) -> F[0, 4] (x > 0.75))",
        "G[1, 4] ((x <= 0.25) || F[0, 2] (y > -0.5))",
        "G[0, 24] ((x > 0) -> F[0, 22] (z > 0))",
        "G[3, 28] ((z > -0.5) -> F[0, 30] (x > 0.8))",
        "G[0, 21] (F[0, 21] (z > -0.25) || (x < -0.5))",
        "G[2, 22] ((x > -0.5) -> F[0, 45] (z > 0.25))",
        // Past the values' limit (`ARRAY_MAX` = 32), within twice a window
        // within the fold's limit: minima and a fold, a response's and a dual's.
        "G[0, 19] ((x > 0) -> F[0, 36] (z > 0))",
        "F[1, 20] ((x > -0.25) && G[0, 35] (z > -0.5))",
        // Later windows, `F[e,d]`: `e = d`, `e` past the root's window, a
        // long `F`, and a dual's `G[e,d]`.
        "G[0, 6] ((x > 0) -> F[2, 4] (z > 0))",
        "G[2, 5] (F[1, 3] (z > 0.25) || (x < -0.25))",
        "G[0, 3] ((x > -0.5) -> F[3, 3] (z > 0))",
        "G[1, 2] ((z > 0) -> F[5, 9] (x > 0.5))",
        "G[0, 2] ((x > 0.25) -> F[4, 20] (z > 0.5))",
        "F[1, 5] ((x > -0.25) && G[2, 6] (z > -0.5))",
        // Later windows past the fold's limit: beside a raise tree (`e`
        // small, past 20, `= d`; a dual), past it without one (the root's
        // window short; a long `F`).
        "G[0, 24] ((x > 0) -> F[3, 22] (z > 0))",
        "G[2, 25] ((z > -0.5) -> F[22, 30] (x > 0.8))",
        "G[1, 22] ((x > -0.5) -> F[21, 21] (z > 0.25))",
        "F[0, 23] ((x > 0) && G[5, 24] (z > 0))",
        "G[0, 4] ((x > 0) -> F[25, 30] (z > 0))",
        "G[0, 3] ((z > 0) -> F[24, 45] (x > 0.5))",
        // Duals.
        "F[0, 6] ((x > 0) && G[0, 3] (z > 0))",
        "F[2, 5] (G[0, 2] (x > 0.25) && (z > 0.5))",
        "F[3, 3] ((x > -0.5) && G[0, 1] (z > 0.25))",
        "F[1, 3] ((z > -0.5) && G[0, 20] (x > -0.8))",
        "F[0, 4] ((y <= -0.5) && G[0, 2] (z > -0.25))",
        "F[0, 24] ((x > 0) && G[0, 22] (z > 0))",
        "F[2, 22] (G[0, 45] (z > -0.25) && (x > -0.5))",
        // Not responses: `x` above 0 always, a shared window, an `F` root
        // over `∨`; duals below 0 always and over a `G` above 0 always.
        "G[0, 3] ((x >= -2) || F[0, 2] (z > 0))",
        "G[0, 3] ((x > 0.1) -> F[0, 2] (z > 0.1))",
        "F[0, 2] (z > 0.1)",
        "F[0, 4] ((x > 0) || F[0, 2] (z > 0.5))",
        "F[0, 3] ((x <= -2) && G[0, 2] (z > 0))",
        "F[0, 3] ((z > 0) && G[0, 2] (x >= -2))",
    ];
    let mut src = String::from("input x: f32 in [-1, 1]\ninput y: f32 in [-1, -0.25]\ninput z: f32\n");
    for (i, spec) in specs.iter().enumerate() {
        src += &format!("spec s{i} = {spec}\n");
    }
    let words = etl::compiler::compile_source(&src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    assert_eq!(table.spec_count(), specs.len());
    // All but the last six are responses (those past the fold's limit
    // among them: the raise tree runs).
    let responses: Vec<bool> =
        (0..specs.len()).map(|s| table.is_response(etl::runtime::table::SpecId(s as u32))).collect();
    assert_eq!(responses, [[true; 34].as_slice(), &[false; 6]].concat());
    // `z` in stretches: long without a hit (violations), alternating, rising.
    let values = [0.0f32, 0.5, 1.0, 0.25, -0.75, 0.75, -1.0, 0.0, 0.6, 0.1, -0.3, 0.3];
    let frames: Vec<f32> = (0..160)
        .flat_map(|i| {
            let at = |k: usize| values[(i * k + k / 2) % values.len()];
            let z = match i {
                30..45 => -0.5,
                70..80 => (i - 70) as f32 / 6.0 - 0.8,
                100..106 => 0.0,
                _ => (at(5) - 0.1) * 3.0,
            };
            [at(1), -0.25 - 0.75 * at(7).abs(), z]
        })
        .collect();
    run_then_reset(&words, 3, frames, 25);
}

/// A random response `G[a,b] (c ∨ F[e,d] q)` (or `p → F[e,d] q`, the window
/// first or second) or dual `F[a,b] (c ∧ G[e,d] q)`, `d` from 1 to past
/// twice the root's window, `e` 0 or up to 4, over `x` and `y` with
/// thresholds on both sides of their levels.
fn response() -> impl Strategy<Value = String> {
    let value = (any::<bool>(), any::<bool>(), 0usize..6).prop_map(|(on_x, above, threshold)| {
        let signal = if on_x { "x" } else { "y" };
        let sense = if above { ">" } else { "<=" };
        format!("({signal} {sense} {})", [-1.5, -0.5, 0.0, 0.25, 0.5, 1.5][threshold])
    });
    (value.clone(), value, 0u32..3, 0u32..6, 1u32..14, 0usize..3, any::<bool>(), 0u32..8).prop_map(
        |(c, q, a, len, d, form, dual, e)| {
            // `F[e,d]` from `e = 0` (half the cases) to `e = d`.
            let e = if e < 4 { 0 } else { (e - 3).min(d) };
            if dual {
                let later = format!("G[{e}, {d}] {q}");
                let now = if form == 2 { format!("{later} && {c}") } else { format!("{c} && {later}") };
                return format!("F[{a}, {}] ({now})", a + len);
            }
            let later = format!("F[{e}, {d}] {q}");
            let now = match form {
                0 => format!("{c} -> {later}"),
                1 => format!("{c} || {later}"),
                _ => format!("{later} || {c}"),
            };
            format!("G[{a}, {}] ({now})", a + len)
        },
    )
}

/// A random response (or dual) whose `d` and window are about the fold's
/// limit (`FOLD_MAX` = 20): below it both, either, or past it both (a raise
/// tree); or `d` past the values' limit (`ARRAY_MAX` = 32) under such a
/// window (minima and a fold, or a long `F`); its `F` starting at 0 or
/// later (`F[e,d]`, `e` up to `d`).
fn wide_response() -> impl Strategy<Value = String> {
    let value = (any::<bool>(), 0usize..4).prop_map(|(on_x, threshold)| {
        let signal = if on_x { "x" } else { "y" };
        format!("({signal} > {})", [-0.5, 0.0, 0.25, 0.5][threshold])
    });
    let d = prop_oneof![17u32..26, 33u32..41];
    (value.clone(), value, 0u32..3, 17u32..24, d, 0usize..3, 0usize..8).prop_map(|(c, q, a, len, d, form, e)| {
        // `F[e,d]`: `e = 0` in three cases of eight, then small, about
        // the limit, and `d`.
        let e = [0, 0, 0, 1, 4, 19, 22, d][e].min(d);
        match form {
            0 => format!("G[{a}, {}] ({c} -> F[{e}, {d}] {q})", a + len),
            1 => format!("G[{a}, {}] ({c} || F[{e}, {d}] {q})", a + len),
            _ => format!("F[{a}, {}] ({c} && G[{e}, {d}] {q})", a + len),
        }
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Random responses about the fold's limit, with and without a raise
    /// tree, against the old pass (frames enough to fill the tree's ring
    /// and wrap it).
    #[test]
    fn random_wide_responses_are_the_old_passes(
        responses in proptest::collection::vec(wide_response(), 1..3),
        ranged in any::<bool>(),
        values in proptest::collection::vec((0usize..7, 0usize..7), 40..140),
        events in events(),
    ) {
        let src = two_input_source(ranged, &responses, |i, spec| format!("spec w{i} = {spec}\n"));
        run_levels(&src, &values, &events);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Random responses (each a closed spec, most of them kept from
    /// positions; those whose ranges rule it out nested), against the old
    /// pass, with NaN frames, forks, `finish` and `reset`.
    #[test]
    fn random_responses_are_the_old_passes(
        responses in proptest::collection::vec(response(), 1..4),
        ranged in any::<bool>(),
        values in proptest::collection::vec((0usize..7, 0usize..7), 0..120),
        events in events(),
    ) {
        let src = two_input_source(ranged, &responses, |i, spec| format!("spec r{i} = {spec}\n"));
        run_levels(&src, &values, &events);
    }
}
