//! The specs the benchmark suite runs, in one place: the suite compiles them,
//! and the integration test `compiled::generated_passes_are_up_to_date` keeps
//! their passes compiled to Rust (benches/compiled.rs) in step with them.

/// The scalar formulas RTAMT and Reelay run too (benches/peers.py): `(id, formula)`.
pub const PEER_FORMULAS: [(&str, &str); 8] = [
    ("G50", "G[0, 50] (p > 0)"),
    ("F20&G50", "F[0, 20] (p > 0) && G[0, 50] (q > 0)"),
    ("G30(p->F10q)", "G[0, 30] ((p > 0) -> F[0, 10] (q > 0))"),
    ("pU20q", "(p > 0) U[0, 20] (q > 0)"),
    ("H50", "H[0, 50] (p > 0)"),
    ("O20&H50", "O[0, 20] (p > 0) && H[0, 50] (q > 0)"),
    ("H30(p->O10q)", "H[0, 30] ((p > 0) -> O[0, 10] (q > 0))"),
    ("pS20q", "(p > 0) S[0, 20] (q > 0)"),
];

/// A spec over the scalar inputs `p` and `q` whose one spec `s` is `formula`.
pub fn peer_spec(formula: &str) -> String {
    format!("input p: f32\ninput q: f32\nspec s = {formula}")
}

/// Dimensions and targets of the whole-frame benchmark.
pub const FRAME_DIMS: usize = 768;
pub const FRAME_TARGETS: usize = 16;

/// The whole-frame spec: cosine distances from `z: f32[768]` to the targets
/// `t0.npy` … `t15.npy` (beside the spec), 16 predicates, and the temporal and
/// boolean nodes above them.
pub fn frame_spec() -> String {
    let mut src = format!("metric cos\ninput z: f32[{FRAME_DIMS}]\n");
    for i in 0..FRAME_TARGETS {
        src.push_str(&format!("target t{i} = \"t{i}.npy\"\n"));
    }
    let preds: Vec<String> = (0..16).map(|i| format!("(dist(z, t{i}) < {:.2})", 0.5 + 0.05 * i as f32)).collect();
    src.push_str(&format!(
        "spec s = F[0, 30] ({} && {}) && G[0, 60] ({} || {}) && O[0, 90] ({}) && H[0, 15] ({}) && ({} U[0, 20] {}) && ({} S[0, 40] {})\n",
        preds[0..3].join(" || "),
        preds[3..5].join(" && "),
        preds[5..7].join(" && "),
        preds[7],
        preds[8..10].join(" || "),
        preds[10..12].join(" && "),
        preds[12],
        preds[13],
        preds[14],
        preds[15],
    ));
    src
}
