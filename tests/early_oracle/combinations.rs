//! Closed combinations against the old pass: over parts with open times
//! of their own (`monitor/closed_tree.rs`'s swept leaves), needing only
//! some bounds of a part (its plain walk), and pairs of windows
//! (`monitor/closed_pair.rs`).

use super::{run_hand_written, run_then_reset};
use etl::runtime::MonitorTable;
use etl::runtime::table::SpecId;

/// Combinations over parts with open times of their own (each root a closed
/// combination with swept leaves: `monitor/closed_tree.rs`) — a reach with a
/// settle, a window or an until, a negated response, a combination of
/// windows and a past window over a future one, `U[a, a]` (lowered with a
/// witness part) — against the old pass, with and without a second reader
/// of a swept part (another spec's root, which stays swept).
#[test]
fn combinations_over_swept_parts_are_the_old_passes() {
    let src = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               spec reach_settle = F[0, 6] (x >= 0.5) && F[0, 3] (G[0, 2] (y > 0))\n\
               spec or_until = G[0, 5] (y > -0.5) || ((y > 0) U[0, 3] (x >= 0.5))\n\
               spec not_response = !(G[0, 3] ((y > 0) -> F[0, 2] (x >= 0.5)))\n\
               spec mixed = (F[0, 4] (x > 0.2) && G[1, 3] (y < 0.8)) || O[0, 3] (F[1, 2] (y > 0.5))\n\
               spec until_at = (x >= 0.25) U[2, 2] (y >= 0)\n\
               spec shared = F[0, 3] (G[0, 2] (y > 0))\n\
               spec reads_shared = G[0, 4] (x >= 0.5) && F[0, 3] (G[0, 2] (y > 0))\n";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    // `shared` is read by `reads_shared`: swept; the others closed.
    assert_eq!(table.closed_specs(), 0b101_1111, "the combinations are closed, the shared root is not");
    for s in [0, 1, 2, 3, 4, 6] {
        assert!(table.is_partly_swept(SpecId(s)), "spec {s} keeps its combination, its parts with open times swept");
    }
    run_hand_written(&words);
}

/// Combinations of windows whose verdicts need only some bounds of a part
/// (`monitor/closed_tree.rs`'s plain walk: beside `G`'s `lo` of `−∞` over
/// an unbounded input, `F`'s `lo` is not needed; an open `F` over an
/// unbounded input has `hi = +∞` without its fold) — parts over declared
/// ranges, whose range ends are finite (and may decide a window as it
/// opens, or while it is open: the turns of a window's sign that may decide
/// the root, `TreeWalk::window_need`), beside parts over unbounded inputs,
/// under `∧`, `∨` and `¬` — against the old pass.
#[test]
fn combinations_needing_some_bounds_are_the_old_passes() {
    let src = "input x: f32 in [0, 1]\n\
               input y: f32 in [-1, 1]\n\
               input z: f32\n\
               input w: f32\n\
               spec reach_ranged = F[0, 4] (x >= 0.5) && G[0, 6] (z > 0)\n\
               spec reach_free = F[0, 4] (z > 0) && G[0, 6] (y > 0)\n\
               spec avoid_negated = G[0, 5] (w > 0) && !(F[0, 3] (z > 0.5))\n\
               spec negated_ranged = G[0, 5] (w > 0.2) && !(F[1, 3] (x > 0.6))\n\
               spec either = F[0, 5] (z > 0) || G[0, 4] (x >= 0.5)\n\
               spec nested_or = F[0, 3] (w > 0) || (G[0, 5] (z > -0.5) && F[1, 4] (y > 0.25))\n\
               spec negated_or = !(G[0, 4] (w > 0)) || G[1, 5] (y > -0.5)\n\
               spec negated_first = !(F[0, 3] (z > 0.25)) && G[0, 5] (w > -0.25)\n\
               spec negated_under_or = (!(F[0, 3] (z > 0.75)) && G[0, 5] (w > -0.5)) || F[0, 2] (x >= 0.9)\n\
               spec fails_by_range = F[0, 4] (x >= 1.5) && G[0, 6] (w > 0.1)\n\
               spec holds_by_range = G[0, 4] (x >= -0.5) || F[0, 6] (z > 0.1)\n\
               spec open_fails_by_range = F[0, 8] (x >= 1.5) || G[0, 5] (w > 0.1)\n\
               spec open_holds_by_range = G[0, 8] (x >= -0.5) && F[0, 5] (z > 0.1)\n";
    let words = etl::compiler::compile_source(src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    assert_eq!(
        table.closed_specs(),
        0b1_1111_1111_1111,
        "every spec is a closed combination: {:b}",
        table.closed_specs()
    );
    let values = [0.0f32, 0.5, 1.0, 0.25, 0.0, 0.75, 1.0, 0.0, 0.6, 0.1, 0.9, 0.3];
    let frames: Vec<f32> = (0..80)
        .flat_map(|i| {
            let at = |k: usize| values[(i * k + k / 2) % values.len()];
            [at(1), at(3) * 2.0 - 1.0, (at(5) - 0.45) * 8.0, (at(7) - 0.2) * 3.0]
        })
        .collect();
    run_then_reset(&words, 4, frames, 12);
}

/// Two windows under one `∧` or `∨` (`monitor/closed_pair.rs`: the
/// commonest combination, its plain verdicts read from its state words
/// alone) — every pairing of `F` and `G` in both orders, under both, with
/// windows of one delay and of two (a delay line), offset windows, an
/// operand shared by both windows, operands over a declared range (whose
/// range ends may decide a time as it opens, or while it is open) and over
/// an unbounded one — beside a combination that is not a pair and a single
/// window (each closed spec's state after the one before) — against the old
/// pass, with witnesses (the general walks) and without.
#[test]
fn pairs_of_windows_are_the_old_passes() {
    // A window read by two specs keeps its open times on the sweep: each
    // spec's thresholds are its own (`+ k / 128`, exact in `f32`).
    let windows = [
        ("F", "[0, 4]", "x >", 0.2),
        ("G", "[0, 6]", "z >", -0.5),
        ("F", "[2, 5]", "z >", 0.25),
        ("G", "[1, 3]", "x >=", -0.5),
        ("G", "[0, 4]", "x >=", -1.5),
        ("F", "[0, 3]", "x >=", 1.5),
    ];
    // Every ordered pairing, one table for each of `∧` and `∨`.
    for op in ["&&", "||"] {
        let mut specs = Vec::new();
        for a in &windows {
            for b in &windows {
                let k = specs.len() as f32 / 128.0;
                specs.push(format!("{}{} ({} {}) {op} {}{} ({} {})", a.0, a.1, a.2, a.3 + k, b.0, b.1, b.2, b.3 - k));
            }
        }
        // One operand under both windows.
        specs.push(format!("F[0, 3] (x > 0.05) {op} G[0, 5] (x > 0.05)"));
        specs.push("(F[0, 4] (x > 0) && G[0, 4] (z > 0)) || G[0, 2] (x > 0.5)".to_string());
        specs.push("G[0, 5] (z > 0)".to_string());
        let mut src = String::from("input x: f32 in [-1, 1]\ninput z: f32\n");
        for (i, spec) in specs.iter().enumerate() {
            src += &format!("spec s{i} = {spec}\n");
        }
        let words = etl::compiler::compile_source(&src, ".".as_ref()).unwrap_or_else(|d| panic!("{}", d[0].message));
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let closed = table.closed_specs();
        assert_eq!(closed, (1u64 << specs.len()) - 1, "every spec is closed: {closed:b}");
        let values = [0.0f32, 0.5, 1.0, 0.25, -0.75, 0.75, -1.0, 0.0, 0.6, 0.1, -0.3, 0.3];
        let frames: Vec<f32> = (0..90)
            .flat_map(|i| {
                let at = |k: usize| values[(i * k + k / 2) % values.len()];
                [at(1), (at(5) - 0.1) * 3.0]
            })
            .collect();
        run_then_reset(&words, 2, frames, 20);
    }
}
