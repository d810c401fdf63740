//! Calibrated thresholds for the bundled world (examples/world): "at the
//! rocket" made to mean "within [`RADIUS`] px of it" with a stated guarantee.
//!
//! The camera's true position labels every view exactly, so the data needs no
//! human: positives are views at positions drawn uniformly from the disc of
//! radius [`RADIUS`] around a place (for the hazard set, around one of its
//! eight views chosen uniformly), negatives views at positions drawn uniformly
//! from the rest of the world. The draws are independent, so the views are
//! exchangeable with a new view drawn the same way and split conformal's
//! guarantee holds exactly for that distribution (etl_calibrate): a new view
//! within [`RADIUS`] px of the place satisfies `dist ≤ ε` with probability
//! ≥ 1 − [`ALPHA`]. A planner's trajectory is not such a draw — its views are
//! correlated and aimed — so in planning the guarantee describes the
//! predicate, not an episode.
//!
//! ```no_run
//! use etl_plan::{calibration, world::GridWorld};
//! use etl_runtime::table::Metric;
//! let dir = std::path::Path::new("examples/world");
//! let world = GridWorld::load(&dir.join("world.npz"))?;
//! for c in calibration::calibrate_world(&world, Metric::L2, dir)? {
//!     println!("{}: ε = {}", c.name, c.calibration.epsilon);
//! }
//! # Ok::<(), String>(())
//! ```

use crate::rng::Rng;
use crate::tasks::{self, HAZARDS, PLACES, RADIUS};
use crate::world::{GridWorld, Position};
use etl_calibrate::{Calibration, Holdout, Mode, Request, Samples};
use etl_runtime::table::Metric;
use std::path::Path;

/// The miscoverage: 90 % of the views within [`RADIUS`] px are "at" the place.
pub const ALPHA: f64 = 0.1;
/// Views drawn near each place (positives), before the holdout.
pub const POSITIVES: usize = 400;
/// Views drawn away from it (negatives), before the holdout.
pub const NEGATIVES: usize = 1200;
/// The share of each set held out for the report.
pub const HOLDOUT: f64 = 0.3;
/// Seeds the draws (and the holdout split).
pub const SEED: u64 = 2026;

/// One calibrated predicate of the world's specs.
#[derive(Clone, Debug)]
pub struct WorldCalibration {
    /// The place (`rocket`, …) or `hazards`.
    pub name: String,
    /// Where the spec file finds it, relative to examples/world.
    pub path: String,
    /// ε, its guarantee and the held-out report.
    pub calibration: Calibration,
    /// `tasks::heuristic_threshold`'s ε (the mean distance at [`RADIUS`] px), for comparison.
    pub heuristic: f32,
    /// The heuristic ε's recall on the same held-out positives.
    pub heuristic_coverage: f64,
    /// Its false accepts on the same held-out negatives.
    pub heuristic_false_accept: f64,
}

/// Where the calibration of `name` under `metric` lives, relative to examples/world.
pub fn path(metric: Metric, name: &str) -> String {
    format!("calibrations/{}/{name}.json", metric.name())
}

/// A position uniformly within [`RADIUS`] of one of `centres` (chosen uniformly).
fn near(rng: &mut Rng, centres: &[Position]) -> Position {
    let c = centres[(rng.next_u64() % centres.len() as u64) as usize];
    let r = f64::from(RADIUS) * rng.uniform().sqrt();
    let a = rng.range(0.0, std::f64::consts::TAU);
    (c.0 + (r * a.cos()) as f32, c.1 + (r * a.sin()) as f32)
}

/// A position uniformly over the camera's range, farther than [`RADIUS`] from every centre.
fn away(rng: &mut Rng, world: &GridWorld, centres: &[Position]) -> Position {
    let ((xl, yl), (xh, yh)) = world.bounds();
    loop {
        let p = (rng.range(f64::from(xl), f64::from(xh)) as f32, rng.range(f64::from(yl), f64::from(yh)) as f32);
        if centres.iter().all(|c| (p.0 - c.0).hypot(p.1 - c.1) > RADIUS) {
            return p;
        }
    }
}

fn views(world: &GridWorld, positions: &[Position]) -> Result<Samples, String> {
    let data = positions.iter().flat_map(|&p| world.observe(p)).collect();
    Samples::new(world.dims(), data).map_err(|e| e.to_string())
}

/// Calibrates "near one of `centres`" against `target` (one view or a set of
/// `members`), with the held-out comparison against the heuristic ε.
fn calibrate_one(
    world: &GridWorld,
    metric: Metric,
    name: &str,
    target: &Samples,
    members: usize,
    centres: &[Position],
    seed: u64,
) -> Result<WorldCalibration, String> {
    let mut rng = Rng::new(seed);
    // Inside the camera's range only: a place's disc may reach past its edge.
    let ((xl, yl), (xh, yh)) = world.bounds();
    let inside = |p: &Position| p.0 >= xl && p.0 <= xh && p.1 >= yl && p.1 <= yh;
    let mut near_positions = Vec::with_capacity(POSITIVES);
    while near_positions.len() < POSITIVES {
        let p = near(&mut rng, centres);
        if inside(&p) {
            near_positions.push(p);
        }
    }
    let away_positions: Vec<Position> = (0..NEGATIVES).map(|_| away(&mut rng, world, centres)).collect();
    let (positives, negatives) = (views(world, &near_positions)?, views(world, &away_positions)?);
    let request = Request {
        target,
        target_members: members,
        // Chamfer's rows are the patches; the other metrics read a view whole.
        cols: if metric == Metric::Chamfer { world.patch_len() } else { 0 },
        metric,
        alpha: ALPHA,
        family: 1,
        mode: Mode::Recall,
        positives: &positives,
        negatives: Some(&negatives),
        holdout: Holdout::Fraction(HOLDOUT),
        seed,
        // Independent draws: single views are the right unit.
        block: 1,
    };
    let calibration = etl_calibrate::calibrate(&request).map_err(|e| format!("{name} under {}: {e}", metric.name()))?;
    let heuristic = if members == 1 {
        PLACES.iter().find(|(n, _)| *n == name).map_or(f32::NAN, |&(_, p)| tasks::heuristic_threshold(world, metric, p))
    } else {
        HAZARDS.iter().map(|&p| tasks::heuristic_threshold(world, metric, p)).sum::<f32>() / HAZARDS.len() as f32
    };
    // The heuristic's rates on the same held-out views.
    let split = etl_calibrate::splits(&request).map_err(|e| e.to_string())?;
    let rate_at = |samples: &Option<Samples>| -> Result<f64, String> {
        let Some(samples) = samples else { return Ok(f64::NAN) };
        Ok(etl_calibrate::rate_at(&request, samples, heuristic).map_err(|e| e.to_string())?.rate)
    };
    Ok(WorldCalibration {
        name: name.to_string(),
        path: path(metric, name),
        heuristic_coverage: rate_at(&split.held_positives)?,
        heuristic_false_accept: rate_at(&split.held_negatives)?,
        calibration,
        heuristic,
    })
}

/// Every place of [`PLACES`] and the hazard set, calibrated under `metric`
/// against the targets in `dir/targets`.
///
/// # Errors
/// A target that cannot be read, or a calibration that cannot be made.
pub fn calibrate_world(world: &GridWorld, metric: Metric, dir: &Path) -> Result<Vec<WorldCalibration>, String> {
    let load = |name: &str| -> Result<(Samples, usize), String> {
        let path = dir.join(tasks::target_path(metric, name));
        let a = if metric == Metric::Chamfer {
            let arrays = etl_compiler::npy::load_npz_arrays(&path, &["target"]);
            arrays.and_then(|a| a.into_iter().next().map(|(_, a)| a).ok_or_else(|| "no array `target`".into()))
        } else {
            etl_compiler::npy::load_npy(&path)
        };
        let a = a.map_err(|e| format!("{}: {e}", path.display()))?;
        // A set of views is one dimension more than one view: (k, d) or (k, p, d).
        let one = if world.patches() == 1 { 1 } else { 2 };
        let members = if a.shape.len() > one { a.shape[0] } else { 1 };
        Ok((Samples::new(world.dims(), a.data).map_err(|e| e.to_string())?, members))
    };
    let mut out = Vec::new();
    for (i, &(name, p)) in PLACES.iter().enumerate() {
        let (target, members) = load(name)?;
        out.push(calibrate_one(world, metric, name, &target, members, &[p], SEED + i as u64)?);
    }
    let (target, members) = load("hazards")?;
    out.push(calibrate_one(world, metric, "hazards", &target, members, &HAZARDS, SEED + PLACES.len() as u64)?);
    Ok(out)
}

/// The calibrations as a Markdown table: ε and its held-out recall and false
/// accepts, beside the heuristic ε's.
pub fn table(metric: Metric, rows: &[WorldCalibration]) -> String {
    let mut s = format!(
        "| {} | calibrated ε | held-out recall (95 % CI) | false accepts (95 % CI) | heuristic ε | its recall | its false accepts |\n|---|---|---|---|---|---|---|\n",
        metric.name()
    );
    for r in rows {
        let c = &r.calibration;
        let rate = |r: &Option<etl_calibrate::Rate>| {
            r.as_ref().map_or("—".into(), |r| format!("{:.3} ({:.3}–{:.3})", r.rate, r.low, r.high))
        };
        s.push_str(&format!(
            "| {} | {:.4} | {} | {} | {:.4} | {:.3} | {:.3} |\n",
            r.name,
            c.epsilon,
            rate(&c.report.coverage),
            rate(&c.report.false_accept),
            r.heuristic,
            r.heuristic_coverage,
            r.heuristic_false_accept
        ));
    }
    s
}
