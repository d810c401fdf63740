//! The paper's evaluation tasks on the bundled world (examples/world): where
//! the places and hazards are, the thresholds that make "at a place" mean
//! "within about 50 px of it" in each metric, and the spec text.

use super::world::{GridWorld, Position};
use etl_runtime::distance;
use etl_runtime::table::Metric;

/// The photos' centres, as examples/world/make_world.py places them (its targets/*.npy).
pub const PLACES: [(&str, Position); 6] = [
    ("cat", (160.0, 160.0)),
    ("coffee", (480.0, 160.0)),
    ("rocket", (800.0, 160.0)),
    ("astronaut", (160.0, 480.0)),
    ("retina", (480.0, 480.0)),
    ("galaxies", (800.0, 480.0)),
];

/// The eight hazard views (targets/hazards.npy): the middle column, but for a
/// door at the seam between coffee and retina.
pub const HAZARDS: [Position; 8] = [
    (440.0, 120.0),
    (520.0, 120.0),
    (440.0, 200.0),
    (520.0, 200.0),
    (440.0, 440.0),
    (520.0, 440.0),
    (440.0, 520.0),
    (520.0, 520.0),
];

/// How far from a view "at it" reaches, in pixels.
pub const RADIUS: f32 = 50.0;

/// One task: a spec in the paper's table 1 shapes.
#[derive(Clone, Copy, Debug)]
pub struct Task {
    /// The spec's name (`phi1` …, `psi3`).
    pub name: &'static str,
    /// What it asks, in words.
    pub description: &'static str,
    /// The formula, with `{T}` for the episode's length in steps.
    pub formula: &'static str,
}

/// φ1–φ3 (navigation) and ψ1–ψ3 (reach, avoid, reach-avoid).
pub const TASKS: [Task; 6] = [
    Task { name: "phi1", description: "visit the rocket", formula: "F[0, {T}] at_rocket" },
    Task {
        name: "phi2",
        description: "visit the rocket or the galaxies",
        formula: "F[0, {T}] at_rocket || F[0, {T}] at_galaxies",
    },
    Task {
        name: "phi3",
        description: "visit the galaxies, then the rocket",
        formula: "F[0, {T}] (at_galaxies && F[0, {T}] at_rocket)",
    },
    Task { name: "psi1", description: "reach the galaxies", formula: "F[0, {T}] at_galaxies" },
    Task { name: "psi2", description: "avoid the 8 hazard views", formula: "G[0, {T}] !near_hazard" },
    Task {
        name: "psi3",
        description: "reach the galaxies, avoiding the hazards",
        formula: "F[0, {T}] at_galaxies && G[0, {T}] !near_hazard",
    },
];

/// The metrics the evaluation compares over the world's pooled embeddings
/// (`world.npz`).
pub const METRICS: [Metric; 3] = [Metric::L1, Metric::L2, Metric::Cos];

/// Where the target `name` lives, relative to examples/world: one embedding
/// (`targets/*.npy`), or for chamfer a patch set of the patch world
/// (`targets/patches/*.npz`, with its projection's SHA-256).
pub fn target_path(metric: Metric, name: &str) -> String {
    match metric {
        Metric::Chamfer => format!("targets/patches/{name}.npz"),
        Metric::L1 | Metric::L2 | Metric::Cos | Metric::CosSim => format!("targets/{name}.npy"),
    }
}

/// `metric(a, b)` as the monitor computes it.
pub fn distance(metric: Metric, a: &[f32], b: &[f32]) -> f32 {
    distance_in(metric, a, b, b.len())
}

/// `metric(a, b)` as the monitor computes it, `a` and `b` sets of patches of
/// `patch` floats (chamfer; `b.len()` for one embedding).
pub fn distance_in(metric: Metric, a: &[f32], b: &[f32], patch: usize) -> f32 {
    // One target: every metric, through the monitor's own function.
    let norms: Vec<f32> = b.chunks(patch.max(1)).map(distance::norm).collect();
    let rows = norms.len() as u32;
    let target =
        distance::Embeddings { members: 1, rows, cols: (b.len() as u32) / rows.max(1), data: b, norms: &norms };
    distance::to_target(metric, a, &target)
}

/// The hand-picked threshold the specs used before calibration (kept for
/// comparison in docs/PLANNING.md): the mean distance to the views [`RADIUS`]
/// px away in eight directions from the view at `p`. The specs now use
/// [`crate::calibration`]'s.
pub fn heuristic_threshold(world: &GridWorld, metric: Metric, p: Position) -> f32 {
    let center = world.observe(p);
    let ring: f32 = (0..8)
        .map(|i| {
            let angle = i as f32 * std::f32::consts::FRAC_PI_4;
            let q = (p.0 + RADIUS * angle.cos(), p.1 + RADIUS * angle.sin());
            distance_in(metric, &world.observe(q), &center, world.patch_len())
        })
        .sum();
    ring / 8.0
}

/// The spec file for all six tasks in `metric`, windows of `steps` steps;
/// targets are read from `targets/` beside it (examples/world/targets). A
/// patch world's input is its patch set, declared `normalized`.
pub fn spec_source(world: &GridWorld, metric: Metric, steps: usize) -> String {
    let input = match world.patches() {
        1 => format!("f32[{}]", world.dims()),
        p => format!("f32[{p}][{}] normalized", world.patch_len()),
    };
    let mut s = format!(
        "// The planning tasks on examples/world, metric {m}: \"at a place\" is within\n// {RADIUS} px of it, with thresholds calibrated so that 90 % of the views that\n// near satisfy it (etl_plan::calibration). Made by etl_plan::tasks::spec_source.\nmetric {m}\ninput z: {input}\n\n",
        m = metric.name(),
    );
    // Only the places some task visits: the others would be unused declarations.
    let used: Vec<(&str, Position)> = PLACES
        .into_iter()
        .filter(|(name, _)| TASKS.iter().any(|t| t.formula.contains(&format!("at_{name}"))))
        .collect();
    for (name, _) in &used {
        s.push_str(&format!("target {name} = \"{}\"\n", target_path(metric, name)));
    }
    s.push_str(&format!("target hazards = \"{}\"\n\n", target_path(metric, "hazards")));
    for &(name, _) in &used {
        let file = crate::calibration::path(metric, name);
        s.push_str(&format!("let at_{name} = dist(z, {name}) <= calibrated(\"{file}\")\n"));
    }
    let file = crate::calibration::path(metric, "hazards");
    s.push_str(&format!("let near_hazard = dist(z, hazards) <= calibrated(\"{file}\")\n\n"));
    for t in TASKS {
        s.push_str(&format!(
            "// {}\nspec {} = {}\n",
            t.description,
            t.name,
            t.formula.replace("{T}", &steps.to_string())
        ));
    }
    s
}
