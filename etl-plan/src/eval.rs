//! The planning evaluation of docs/PLANNING.md: every task in every metric,
//! from the same start positions, for the planners and the baselines.

use super::episode::{Episode, Policy, run_episode};
use super::planner::{Planner, PlannerConfig, Sampler};
use super::rng::Rng;
use super::tasks::{self, TASKS};
use super::world::{GridWorld, Position, WorldModel};
use etl_runtime::MonitorTable;
use etl_runtime::table::{Metric, SpecId};
use std::path::Path;

/// The policies compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicyKind {
    /// The cross-entropy method over the learned model.
    Cem,
    /// Random shooting over the learned model (the paper's planner).
    Shooting,
    /// One step ahead over the learned model, best of the samples.
    Greedy,
    /// Uniformly random actions.
    Random,
}

impl PolicyKind {
    /// All four, in table order.
    pub const ALL: [PolicyKind; 4] = [PolicyKind::Cem, PolicyKind::Shooting, PolicyKind::Greedy, PolicyKind::Random];

    /// The column name.
    pub fn name(self) -> &'static str {
        match self {
            PolicyKind::Cem => "CEM",
            PolicyKind::Shooting => "random shooting",
            PolicyKind::Greedy => "greedy one-step",
            PolicyKind::Random => "random actions",
        }
    }

    /// Its short name on command lines: `cem`, `shooting`, `greedy`, `random`.
    pub fn key(self) -> &'static str {
        match self {
            PolicyKind::Cem => "cem",
            PolicyKind::Shooting => "shooting",
            PolicyKind::Greedy => "greedy",
            PolicyKind::Random => "random",
        }
    }

    /// The policy of short name `key` ([`PolicyKind::key`]).
    pub fn from_key(key: &str) -> Option<PolicyKind> {
        PolicyKind::ALL.into_iter().find(|p| p.key() == key)
    }

    /// The policy for one episode (seeded by `seed`).
    pub fn policy(self, horizon: usize, dims: usize, seed: u64) -> Policy {
        let plan = |config| Policy::Plan(Box::new(Planner::new(config, dims)));
        match self {
            PolicyKind::Cem => plan(PlannerConfig {
                horizon,
                samples: 64,
                sampler: Sampler::Cem { iterations: 4, elites: 8, init_std: 0.7, correlation: 0.9, keep: 4 },
                seed,
            }),
            PolicyKind::Shooting => {
                plan(PlannerConfig { horizon, samples: 256, sampler: Sampler::RandomShooting, seed })
            }
            PolicyKind::Greedy => {
                plan(PlannerConfig { horizon: 1, samples: 64, sampler: Sampler::RandomShooting, seed })
            }
            PolicyKind::Random => Policy::Random(Rng::new(seed)),
        }
    }
}

/// The evaluation's settings.
#[derive(Clone, Debug)]
pub struct EvalConfig {
    /// Start positions (one per seed).
    pub seeds: usize,
    /// Steps per episode (also the specs' window).
    pub steps: usize,
    /// The planners' horizon K.
    pub horizon: usize,
    /// Metrics to run.
    pub metrics: Vec<Metric>,
    /// Tasks to run (indices into [`TASKS`]).
    pub tasks: Vec<usize>,
    /// Policies to run.
    pub policies: Vec<PolicyKind>,
    /// Threads.
    pub threads: usize,
    /// The world model's name, for the table: `""` for the learned model,
    /// else a column of its own (`"oracle model"`).
    pub model: &'static str,
}

/// The start position of seed `s`: the left column of the world.
pub fn start(world: &GridWorld, seed: u64) -> Position {
    let mut rng = Rng::new(1000 + seed);
    let ((xl, yl), (_, yh)) = world.bounds();
    (rng.range(f64::from(xl), f64::from(xl) + 220.0) as f32, rng.range(f64::from(yl), f64::from(yh)) as f32)
}

/// One cell of the results: a task, a metric, a policy, all seeds.
#[derive(Clone, Debug)]
pub struct Cell {
    /// Index into [`TASKS`].
    pub task: usize,
    /// The metric.
    pub metric: Metric,
    /// The policy.
    pub policy: PolicyKind,
    /// The world model's name ([`EvalConfig::model`]).
    pub model: &'static str,
    /// One episode per seed.
    pub episodes: Vec<Episode>,
}

impl Cell {
    /// Mean final ρ.
    pub fn mean_rho(&self) -> f64 {
        self.episodes.iter().map(|e| f64::from(e.final_rho)).sum::<f64>() / self.episodes.len() as f64
    }
    /// Episodes with final ρ > 0, as a fraction.
    pub fn success(&self) -> f64 {
        self.episodes.iter().filter(|e| e.final_rho > 0.0).count() as f64 / self.episodes.len() as f64
    }
}

/// Runs every (task, metric, policy) over all seeds. Spec files are compiled
/// from [`tasks::spec_source`] with targets from `targets_dir`.
///
/// # Errors
/// A message if a spec does not compile or an episode fails.
pub fn evaluate<M: WorldModel + Sync>(
    world: &GridWorld,
    model: &M,
    targets_dir: &Path,
    config: &EvalConfig,
) -> Result<Vec<Cell>, String> {
    let mut compiled = Vec::new();
    for &metric in &config.metrics {
        let src = tasks::spec_source(world, metric, config.steps);
        let words = etl_compiler::compile_source(&src, targets_dir)
            .map_err(|d| format!("the {} task specs do not compile: {}", metric.name(), d[0].message))?;
        compiled.push((metric, words));
    }
    // Each table loaded once, each cell's spec found once; the episodes share them.
    let mut cells = Vec::new();
    for (metric, words) in &compiled {
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).map_err(|e| e.to_string())?;
        for &task in &config.tasks {
            let spec = table.specs().position(|s| s.name == TASKS[task].name).ok_or("missing task spec")?;
            for &policy in &config.policies {
                cells.push((table, SpecId(spec as u32), *metric, task, policy));
            }
        }
    }
    // One job per episode, not per cell: a run of few cells (one task, or
    // the oracle's columns) still keeps every thread busy to the end.
    let seeds = config.seeds;
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..config.threads.max(1) {
            scope.spawn(|| {
                loop {
                    let job = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if job >= cells.len() * seeds {
                        break;
                    }
                    let (table, spec, _, _, policy) = cells[job / seeds];
                    let seed = (job % seeds) as u64;
                    let mut p = policy.policy(config.horizon, world.dims(), seed);
                    let episode = run_episode(world, table, spec, model, &mut p, start(world, seed), config.steps);
                    results.lock().unwrap().push((job, episode));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|(job, _)| *job);
    let mut episodes = results.into_iter().map(|(_, e)| e);
    cells
        .iter()
        .map(|&(_, _, metric, task, policy)| {
            let episodes = episodes.by_ref().take(seeds).collect::<Result<_, _>>()?;
            Ok(Cell { task, metric, policy, model: config.model, episodes })
        })
        .collect()
}

/// The results as a Markdown table: one row per task and metric, one column
/// per policy and world model (in the order the cells come), each `mean ρ
/// (success %)`.
pub fn table(cells: &[Cell]) -> String {
    let mut columns: Vec<(PolicyKind, &str)> = Vec::new();
    for c in cells {
        if !columns.contains(&(c.policy, c.model)) {
            columns.push((c.policy, c.model));
        }
    }
    let mut out = String::from("| task | metric |");
    for (p, model) in &columns {
        match *model {
            "" => out.push_str(&format!(" {} |", p.name())),
            model => out.push_str(&format!(" {}, {model} |", p.name())),
        }
    }
    out.push_str("\n|---|---|");
    out.push_str(&"---|".repeat(columns.len()));
    out.push('\n');
    let mut rows: Vec<(usize, Metric)> = cells.iter().map(|c| (c.task, c.metric)).collect();
    rows.dedup();
    let mut seen = Vec::new();
    for row in rows {
        if seen.contains(&row) {
            continue;
        }
        seen.push(row);
        let t = &TASKS[row.0];
        out.push_str(&format!("| {} {} | {} |", t.name, t.description, row.1.name()));
        for &(p, model) in &columns {
            match cells.iter().find(|c| (c.task, c.metric, c.policy, c.model) == (row.0, row.1, p, model)) {
                Some(c) => out.push_str(&format!(" {:+.3} ({:.0} %) |", c.mean_rho(), 100.0 * c.success())),
                None => out.push_str(" – |"),
            }
        }
        out.push('\n');
    }
    out
}
