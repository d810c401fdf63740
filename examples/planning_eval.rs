//! The planning evaluation of docs/PLANNING.md: φ1–φ3 and ψ1–ψ3 on the bundled
//! world (examples/world), in L1, L2 and cosine over its pooled embeddings and
//! in chamfer over its patch sets (patches.npz), from 20 start positions, for
//! CEM and random shooting over the learned world models and the greedy
//! one-step and random-action baselines. Prints the Markdown table and draws
//! one planned path.
//!
//!     cargo run --release --example planning_eval            # the whole table
//!     cargo run --release --example planning_eval -- --quick  # 2 seeds, L2 and chamfer (CI)
//!     cargo run --release --example planning_eval -- --write-specs   # examples/world/tasks_*.etl and calibrations/
//!     cargo run --release --example planning_eval -- --plot-only     # docs/planning-path.png alone
//!
//! To compare models or look at part of the table: `--model FILE` (the
//! pooled world's MLP, default examples/world/model.npz), `--patch-model FILE`
//! (the patch world's, default model-patches.npz), `--metrics l2,chamfer`,
//! `--policies cem,shooting,greedy,random`, `--tasks phi1,psi3`, `--no-ensemble`
//! (the column of CEM over three MLPs: model.npz, model-2.npz, model-3.npz, and
//! their patch-world twins), `--no-oracle`.

use etl::plan::episode::Episode;
use etl::plan::eval::{EvalConfig, PolicyKind, evaluate, start, table};
use etl::plan::mlp::{MlpEnsemble, MlpModel};
use etl::plan::oracle::OracleModel;
use etl::plan::tasks::{self, METRICS, TASKS};
use etl::plan::world::GridWorld;
use etl::runtime::table::Metric;
use std::path::Path;

fn main() -> Result<(), String> {
    let args = Args::parse(std::env::args().skip(1))?;
    let Some(args) = args else { return Ok(()) };
    let quick = args.quick;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("examples/world");
    let world = GridWorld::load(&dir.join("world.npz"))?;
    let patch_world = GridWorld::load(&dir.join("patches.npz"))?;
    let steps = 40;
    // Each metric's world: chamfer reads the patch sets.
    let world_of = |metric: Metric| if metric == Metric::Chamfer { &patch_world } else { &world };
    let every_metric = || METRICS.into_iter().chain([Metric::Chamfer]);
    if args.write_specs {
        // The thresholds first: the specs name these files.
        for metric in every_metric() {
            let rows = etl::plan::calibration::calibrate_world(world_of(metric), metric, &dir)?;
            for r in &rows {
                let path = dir.join(&r.path);
                std::fs::create_dir_all(path.parent().unwrap_or(&dir)).map_err(|e| e.to_string())?;
                std::fs::write(&path, etl::calibrate::to_json(&r.calibration)).map_err(|e| e.to_string())?;
            }
            println!("{}", etl::plan::calibration::table(metric, &rows));
        }
        for metric in every_metric() {
            let path = dir.join(format!("tasks_{}.etl", metric.name()));
            std::fs::write(&path, tasks::spec_source(world_of(metric), metric, steps)).map_err(|e| e.to_string())?;
            println!("wrote {}", path.display());
        }
        return Ok(());
    }
    let load = |file: &Option<String>, default: &str| {
        let path = file.as_ref().map_or_else(|| dir.join(default), |f| f.into());
        MlpModel::load(&path).map_err(|e| format!("{}: {e}", path.display()))
    };
    let (model, patch_model) = (load(&args.model, "model.npz")?, load(&args.patch_model, "model-patches.npz")?);
    // The ensembles: the model and two more trained the same way from other seeds.
    let ensemble = |first: &MlpModel, stem: &str| -> Result<MlpEnsemble, String> {
        let more = (2..=3).map(|k| load(&None, &format!("{stem}-{k}.npz"))).collect::<Result<Vec<_>, _>>()?;
        MlpEnsemble::new([first.clone()].into_iter().chain(more).collect())
    };
    let (ensemble, patch_ensemble) = (ensemble(&model, "model")?, ensemble(&patch_model, "model-patches")?);
    let config = EvalConfig {
        seeds: if quick { 2 } else { 20 },
        steps: if quick { 20 } else { steps },
        horizon: if quick { 8 } else { 15 },
        metrics: match (&args.metrics, quick) {
            (Some(m), _) => m.iter().copied().filter(|&m| m != Metric::Chamfer).collect(),
            (None, true) => vec![Metric::L2],
            (None, false) => METRICS.to_vec(),
        },
        tasks: args.tasks.clone().unwrap_or_else(|| (0..TASKS.len()).collect()),
        policies: args.policies.clone().unwrap_or_else(|| PolicyKind::ALL.to_vec()),
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        model: "",
    };
    if args.plot_only {
        let config = EvalConfig {
            seeds: 1,
            metrics: vec![Metric::L2],
            tasks: vec![5],
            policies: vec![PolicyKind::Cem],
            ..config
        };
        let cells = evaluate(&world, &model, &dir, &config)?;
        return draw_path(&world, &cells[0].episodes[0], root, &dir);
    }
    let started = std::time::Instant::now();
    let chamfer = args.metrics.as_ref().is_none_or(|m| m.contains(&Metric::Chamfer));
    let mut cells = evaluate(&world, &model, &dir, &config)?;
    let patches = EvalConfig { metrics: vec![Metric::Chamfer], ..config.clone() };
    if chamfer {
        cells.extend(evaluate(&patch_world, &patch_model, &dir, &patches)?);
    }
    // CEM over the ensembles, in L2 and chamfer (not in the quick run).
    if !quick && !args.no_ensemble {
        let over = EvalConfig { policies: vec![PolicyKind::Cem], model: "ensemble of 3", ..config.clone() };
        if config.metrics.contains(&Metric::L2) {
            let l2 = EvalConfig { metrics: vec![Metric::L2], ..over.clone() };
            cells.extend(evaluate(&world, &ensemble, &dir, &l2)?);
        }
        if chamfer {
            cells.extend(evaluate(
                &patch_world,
                &patch_ensemble,
                &dir,
                &EvalConfig { metrics: vec![Metric::Chamfer], ..over },
            )?);
        }
    }
    // The ceiling: CEM over the world itself (not in the quick run).
    if !quick && !args.no_oracle {
        let oracle = EvalConfig { policies: vec![PolicyKind::Cem], model: "oracle model", ..config.clone() };
        cells.extend(evaluate(&world, &OracleModel::new(&world), &dir, &oracle)?);
        if chamfer {
            let oracle = EvalConfig { policies: vec![PolicyKind::Cem], model: "oracle model", ..patches };
            cells.extend(evaluate(&patch_world, &OracleModel::new(&patch_world), &dir, &oracle)?);
        }
    }
    println!(
        "{} seeds, {} steps per episode, horizon {}, {} threads, {:.0} s\n",
        config.seeds,
        config.steps,
        config.horizon,
        config.threads,
        started.elapsed().as_secs_f64()
    );
    println!("{}", table(&cells));
    // One planned path: reach-avoid (psi3) in L2 with CEM, seed 0.
    let cell =
        cells.iter().find(|c| TASKS[c.task].name == "psi3" && c.metric == Metric::L2 && c.policy == PolicyKind::Cem);
    match (cell, quick) {
        (Some(cell), false) => draw_path(&world, &cell.episodes[0], root, &dir),
        _ => Ok(()),
    }
}

/// The command line (see the module docs).
#[derive(Default)]
struct Args {
    quick: bool,
    write_specs: bool,
    plot_only: bool,
    no_oracle: bool,
    model: Option<String>,
    patch_model: Option<String>,
    metrics: Option<Vec<Metric>>,
    policies: Option<Vec<PolicyKind>>,
    tasks: Option<Vec<usize>>,
    no_ensemble: bool,
}

impl Args {
    /// The arguments, or `None` after printing the usage (`--help`).
    fn parse(args: impl Iterator<Item = String>) -> Result<Option<Args>, String> {
        let usage = "usage: planning_eval [--quick | --write-specs | --plot-only] [--model FILE] [--patch-model FILE] \
                     [--metrics l1,l2,cos,chamfer] [--policies cem,shooting,greedy,random] [--tasks phi1,..,psi3] [--no-ensemble] [--no-oracle] \
                     (see docs/PLANNING.md)";
        let mut out = Args::default();
        let mut args = args.peekable();
        while let Some(a) = args.next() {
            let mut value = || args.next().ok_or_else(|| format!("`{a}` needs a value; {usage}"));
            match a.as_str() {
                "--quick" => out.quick = true,
                "--write-specs" => out.write_specs = true,
                "--plot-only" => out.plot_only = true,
                "--no-oracle" => out.no_oracle = true,
                "--model" => out.model = Some(value()?),
                "--no-ensemble" => out.no_ensemble = true,
                "--patch-model" => out.patch_model = Some(value()?),
                "--metrics" => {
                    let list = value()?;
                    let parse = |m: &str| Metric::from_name(m).ok_or_else(|| format!("no metric `{m}`; {usage}"));
                    out.metrics = Some(list.split(',').map(parse).collect::<Result<_, _>>()?);
                }
                "--tasks" => {
                    let list = value()?;
                    let parse = |t: &str| {
                        TASKS.iter().position(|k| k.name == t).ok_or_else(|| format!("no task `{t}`; {usage}"))
                    };
                    out.tasks = Some(list.split(',').map(parse).collect::<Result<_, _>>()?);
                }
                "--policies" => {
                    let list = value()?;
                    let parse = |p: &str| PolicyKind::from_key(p).ok_or_else(|| format!("no policy `{p}`; {usage}"));
                    out.policies = Some(list.split(',').map(parse).collect::<Result<_, _>>()?);
                }
                "--help" | "-h" => {
                    println!("{usage}");
                    return Ok(None);
                }
                other => return Err(format!("unknown argument `{other}`; {usage}")),
            }
        }
        Ok(Some(out))
    }
}

fn draw_path(world: &GridWorld, episode: &Episode, root: &Path, dir: &Path) -> Result<(), String> {
    let out = root.join("docs/planning-path.png");
    let title = format!("psi3 (reach the galaxies, avoid the hazards), L2, CEM, seed 0: ρ = {:+.3}", episode.final_rho);
    etl::etlc::plot::plot_path(world, &episode.path(world), &dir.join("world.jpg"), &out, &title)?;
    println!("start {:?}; wrote {}", start(world, 0), out.display());
    Ok(())
}
