//! `etlc train-world` and `etlc plan`: the planner from the command line.

use etl_plan::episode::{Policy, run_episode};
use etl_plan::eval::PolicyKind;
use etl_plan::mlp::{MlpModel, MlpTraining, MultiStep};
use etl_plan::model::{RidgeModel, prediction_error, random_rollouts, transitions};
use etl_plan::world::GridWorld;
use etl_runtime::MonitorTable;
use etl_runtime::table::SpecId;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What `etlc train-world` is asked.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// The world (world.npz).
    #[arg(long, value_name = "FILE")]
    pub world: PathBuf,
    /// Where to write the model (.npz).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
    /// Random rollouts to learn from.
    #[arg(long, default_value_t = 1600)]
    pub rollouts: usize,
    /// Steps per rollout.
    #[arg(long, default_value_t = 25)]
    pub steps: usize,
    /// Hidden units.
    #[arg(long, default_value_t = 256)]
    pub hidden: usize,
    /// Passes over the data.
    #[arg(long, default_value_t = 40)]
    pub epochs: usize,
    /// Seeds the rollouts, the weights and the sample order.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Rounds of training on the model's own open-loop predictions after the
    /// one-step training (*data as demonstrator*; 0: one-step training only).
    /// Each round rolls the model out `--own-horizon` steps from every
    /// `--own-stride`-th step of each rollout and trains `--epochs` more.
    #[arg(long, default_value_t = 0)]
    pub own_rounds: usize,
    /// Steps of those open-loop rollouts.
    #[arg(long, default_value_t = 15)]
    pub own_horizon: usize,
    /// One open-loop rollout from every this many steps of a rollout.
    #[arg(long, default_value_t = 5)]
    pub own_stride: usize,
}

/// `etlc train-world`: learns the MLP (and a ridge model to compare), reports both.
///
/// # Errors
/// A message for an unreadable world or an unwritable model.
pub fn train(out: &mut dyn Write, args: &TrainArgs) -> Result<(), String> {
    let TrainArgs { world, output, rollouts, steps, hidden, epochs, seed, own_rounds, own_horizon, own_stride } = args;
    let (rollouts, steps, hidden, epochs, seed) = (*rollouts, *steps, *hidden, *epochs, *seed);
    let own = MultiStep { rounds: *own_rounds, horizon: *own_horizon, stride: *own_stride };
    within("--rollouts", rollouts, 1, 1_000_000)?;
    within("--steps", steps, 1, 10_000)?;
    within("--hidden", hidden, 1, 16_384)?;
    within("--epochs", epochs, 1, 100_000)?;
    within("--rollouts × --steps", rollouts.saturating_mul(steps), 1, 10_000_000)?;
    within("--own-rounds", own.rounds, 0, 100)?;
    within("--own-horizon", own.horizon, 1, 10_000)?;
    within("--own-stride", own.stride, 1, 10_000)?;
    // What the rounds add: a transition per predicted step.
    let added = rollouts.saturating_mul(steps.div_ceil(own.stride)).saturating_mul(own.horizon.min(steps));
    within("--rollouts × the open-loop steps of a round", added, 0, 20_000_000)?;
    let world = GridWorld::load(world).map_err(|e| format!("{}: {e}", world.display()))?;
    let runs = random_rollouts(&world, rollouts, steps, seed);
    let held_out = random_rollouts(&world, (rollouts / 20).max(4), steps, seed ^ 0xdead_beef);
    let data = transitions(&world, &runs);
    let _ = writeln!(out, "{} transitions from {rollouts} random rollouts of {steps} steps", data.len());
    let started = std::time::Instant::now();
    let cfg = MlpTraining { hidden, epochs, seed, patch: world.patch_len(), ..MlpTraining::default() };
    let one_step = MlpModel::train(&data, cfg, |epoch, loss| {
        if epoch % 5 == 4 || epoch + 1 == epochs {
            let _ = writeln!(out, "epoch {:>3}: training loss {loss:.6}", epoch + 1);
        }
    })?;
    let mut model = one_step.clone();
    model.train_on_own_predictions(&world, &runs, cfg, own, |round, epoch, loss| {
        if epoch % 5 == 4 || epoch + 1 == epochs {
            let _ = writeln!(out, "round {}, epoch {:>3}: training loss {loss:.6}", round + 1, epoch + 1);
        }
    });
    let _ = writeln!(out, "trained in {:.1} s", started.elapsed().as_secs_f64());
    crate::output::write_atomically(output, |tmp| {
        model.save(tmp).map_err(|e| format!("cannot write `{}`: {e}", output.display()))
    })?;
    let ridge = RidgeModel::train(&data, 1e-5, world.patch_len())?;
    let k = 10;
    let _ =
        writeln!(out, "\nprediction error on {} held-out rollouts (mean L2 between unit embeddings):", held_out.len());
    let _ = writeln!(out, "| model | 1 step | {k} steps (open loop) |\n|---|---|---|");
    let e = prediction_error(&model, &world, &held_out, k);
    if own.rounds > 0 {
        let _ = writeln!(
            out,
            "| MLP, {hidden} hidden, + {} rounds on its own {}-step predictions (written) | {:.3} | {:.3} |",
            own.rounds, own.horizon, e.one_step, e.k_step
        );
        let o = prediction_error(&one_step, &world, &held_out, k);
        let _ = writeln!(out, "| MLP, {hidden} hidden, one-step training only | {:.3} | {:.3} |", o.one_step, o.k_step);
    } else {
        let _ = writeln!(out, "| MLP, {hidden} hidden (written) | {:.3} | {:.3} |", e.one_step, e.k_step);
    }
    let r = prediction_error(&ridge, &world, &held_out, k);
    let _ = writeln!(out, "| ridge, bilinear features | {:.3} | {:.3} |", r.one_step, r.k_step);
    let _ =
        writeln!(out, "| nothing changes (ẑ = z_t) | {:.3} | {:.3} |", e.one_step_persistence, e.k_step_persistence);
    let _ = writeln!(out, "wrote {}", output.display());
    Ok(())
}

/// What `etlc plan` is asked.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// The spec file (.etl) whose input is the world's embedding.
    pub spec: PathBuf,
    /// The spec to satisfy (default: the first).
    #[arg(long = "for", value_name = "SPEC")]
    pub target_spec: Option<String>,
    /// The world (world.npz).
    #[arg(long, value_name = "FILE")]
    pub world: PathBuf,
    /// The learned model (from `etlc train-world`).
    #[arg(long, value_name = "FILE")]
    pub model: PathBuf,
    /// Start position in pixels, `x,y`.
    #[arg(long, default_value = "160,320")]
    pub start: String,
    /// Steps in the episode (keep the spec's windows at least this long).
    #[arg(long, default_value_t = 40)]
    pub steps: usize,
    /// `cem`, `shooting`, `greedy` (one step ahead) or `random` (actions).
    #[arg(long, default_value = "cem")]
    pub planner: String,
    /// Prediction horizon K.
    #[arg(long, default_value_t = 15)]
    pub horizon: usize,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also draw the path over the world's picture (world.jpg beside world.npz) as a .png.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// `etlc plan`: one episode, printed step by step as CSV.
///
/// # Errors
/// A message for bad arguments or files.
pub fn plan(out: &mut dyn Write, err: &mut dyn Write, words: &[u32], args: &PlanArgs) -> Result<(), String> {
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(words)).map_err(|e| e.to_string())?;
    let world = GridWorld::load(&args.world).map_err(|e| format!("{}: {e}", args.world.display()))?;
    let model = MlpModel::load(&args.model).map_err(|e| format!("{}: {e}", args.model.display()))?;
    if etl_plan::world::WorldModel::dims(&model) != world.dims() {
        return Err("the model was trained on another world (embedding sizes differ)".into());
    }
    let spec = match &args.target_spec {
        None => 0,
        Some(name) => table.specs().position(|s| s.name == name).ok_or_else(|| {
            let names: Vec<&str> = table.specs().map(|s| s.name).collect();
            format!("no spec `{name}` (the file has {})", names.join(", "))
        })?,
    };
    let start = parse_position(&args.start)?;
    let kind = match args.planner.as_str() {
        "cem" => PolicyKind::Cem,
        "shooting" => PolicyKind::Shooting,
        "greedy" => PolicyKind::Greedy,
        "random" => PolicyKind::Random,
        other => return Err(format!("unknown planner `{other}` (cem, shooting, greedy or random)")),
    };
    within("--steps", args.steps, 1, 100_000)?;
    within("--horizon", args.horizon, 1, 1_000)?;
    let mut policy: Policy = kind.policy(args.horizon, world.dims(), args.seed);
    if let Policy::Plan(planner) = &policy {
        let c = planner.config();
        let scorer = etl_plan::scorer::BatchScorer::new(&table, SpecId(spec as u32)).buffer_bytes();
        let _ = writeln!(
            err,
            "{}: {} candidates of {} actions per step; buffers {} bytes + the scorer's monitor state {scorer} bytes, made once",
            kind.name(),
            c.budget(),
            c.horizon,
            planner.buffer_bytes()
        );
    }
    let episode = run_episode(&world, table, SpecId(spec as u32), &model, &mut policy, start, args.steps)?;
    let name = table.spec(SpecId(spec as u32)).name;
    let _ = writeln!(out, "step,x,y,ax,ay,predicted_rho,actual_rho");
    for (i, s) in episode.steps.iter().enumerate() {
        let predicted = s.predicted_rho.map_or(String::new(), |r| r.to_string());
        let _ = writeln!(
            out,
            "{i},{:.1},{:.1},{:.3},{:.3},{predicted},{}",
            s.position.0, s.position.1, s.action[0], s.action[1], s.actual_rho
        );
    }
    let verdict = if episode.final_rho > 0.0 { "satisfied" } else { "violated" };
    let _ = writeln!(
        err,
        "spec `{name}` with {}: ρ(0) = {} after {} steps ({verdict})",
        kind.name(),
        episode.final_rho,
        args.steps
    );
    if let Some(path) = &args.plot {
        let title = format!("{name}, {}: ρ = {:+.3}", kind.name(), episode.final_rho);
        crate::output::write_atomically(path, |tmp| draw(&world, &episode.path(&world), args, tmp, &title))?;
        let _ = writeln!(err, "wrote {}", path.display());
    }
    Ok(())
}

#[cfg(feature = "plot")]
fn draw(world: &GridWorld, path: &[(f32, f32)], args: &PlanArgs, out: &Path, title: &str) -> Result<(), String> {
    crate::plot::plot_path(world, path, &args.world.with_file_name("world.jpg"), out, title)
}

#[cfg(not(feature = "plot"))]
fn draw(_: &GridWorld, _: &[(f32, f32)], _: &PlanArgs, _: &Path, _: &str) -> Result<(), String> {
    Err("this etlc was built without the `plot` feature".into())
}

/// `value` of the argument `name` in `lo..=hi`, or a message saying so (a
/// zero makes an empty network, a huge horizon allocates gigabytes).
pub(crate) fn within(name: &str, value: usize, lo: usize, hi: usize) -> Result<(), String> {
    if (lo..=hi).contains(&value) { Ok(()) } else { Err(format!("{name} is {value}; it must be from {lo} to {hi}")) }
}

fn parse_position(text: &str) -> Result<(f32, f32), String> {
    let bad = || format!("--start `{text}`: expected `x,y` in pixels, e.g. 160,320");
    let (x, y) = text.split_once(',').ok_or_else(bad)?;
    let (x, y): (f32, f32) = (x.trim().parse().map_err(|_| bad())?, y.trim().parse().map_err(|_| bad())?);
    if !(x.is_finite() && y.is_finite()) {
        return Err(bad());
    }
    Ok((x, y))
}
