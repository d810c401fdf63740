//! Episodes: a policy acting in the real world, step by step, with the spec's
//! robustness over what really happened measured as it goes.

use super::planner::Planner;
use super::rng::Rng;
use super::scorer::BatchScorer;
use super::world::{Action, GridWorld, Position, WorldModel};
use etl_runtime::table::SpecId;
use etl_runtime::{Monitor, MonitorTable};

/// Who chooses the actions.
#[derive(Debug)]
pub enum Policy {
    /// A planner (random shooting, CEM, or horizon 1: the greedy one-step baseline).
    Plan(Box<Planner>),
    /// Uniformly random actions (the random baseline), from this generator.
    Random(Rng),
}

/// One step of an episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// Where the camera was when the action was chosen.
    pub position: Position,
    /// The action applied.
    pub action: Action,
    /// What the planner predicted `ρ(spec, 0)` would be (none for random actions).
    pub predicted_rho: Option<f32>,
    /// `ρ(spec, 0)` of the real trace so far, after the action.
    pub actual_rho: f32,
}

/// A finished episode.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// The start position.
    pub start: Position,
    /// Each step.
    pub steps: Vec<StepRecord>,
    /// `ρ(spec, 0)` of the whole real trace: the satisfaction score reached.
    pub final_rho: f32,
}

impl Episode {
    /// The camera's path, start included.
    pub fn path(&self, world: &GridWorld) -> Vec<Position> {
        let mut p = vec![self.start];
        for s in &self.steps {
            p.push(world.step(s.position, s.action));
        }
        p
    }
}

/// Runs `steps` steps of `policy` from `start`, scoring `spec` of `table` on the
/// real observations. Keep `steps` within the spec's delay (windows as long as
/// the episode), so `ρ(spec, 0)` is still open while the planner works.
///
/// # Errors
/// A message if the world's observations do not fit the table's frame.
pub fn run_episode<M: WorldModel>(
    world: &GridWorld,
    table: MonitorTable<'_>,
    spec: SpecId,
    model: &M,
    policy: &mut Policy,
    start: Position,
    steps: usize,
) -> Result<Episode, String> {
    let d = world.dims();
    if table.frame_len() != d {
        return Err(format!("the spec's frame has {} floats, the world's views {d}", table.frame_len()));
    }
    let mut state = vec![0u32; table.state_words()];
    let mut history = Monitor::new(table, &mut state).map_err(|e| e.to_string())?;
    let mut frames = Vec::with_capacity((steps + 1) * d);
    frames.extend(world.observe(start));
    history.step(&frames).map_err(|e| e.to_string())?.for_each(drop);
    let mut scorer = BatchScorer::new(&table, spec);
    if let Policy::Plan(planner) = policy {
        planner.reset();
    }
    let mut p = start;
    let mut records = Vec::with_capacity(steps);
    let mut z = vec![0.0; d];
    let mut actual = scorer.score(&history, &[]);
    for _ in 0..steps {
        let (action, predicted_rho) = match policy {
            Policy::Plan(planner) => {
                let decision = planner.plan(model, &frames, &history, &mut scorer);
                (decision.action, Some(decision.predicted_rho))
            }
            Policy::Random(rng) => ([rng.range(-1.0, 1.0) as f32, rng.range(-1.0, 1.0) as f32], None),
        };
        let here = p;
        p = world.step(p, action);
        world.observe_into(p, &mut z);
        // ρ(spec, 0) becomes final in the history itself once the episode
        // reaches the spec's delay; before that, the trace so far is scored.
        let mut closed = None;
        for v in history.step(&z).map_err(|e| e.to_string())? {
            if v.spec == spec && v.t == 0 {
                closed = v.rho();
            }
        }
        frames.extend_from_slice(&z);
        actual = closed.unwrap_or_else(|| scorer.score(&history, &[]));
        records.push(StepRecord { position: here, action, predicted_rho, actual_rho: actual });
    }
    Ok(Episode { start, steps: records, final_rho: actual })
}
