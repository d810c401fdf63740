//! The planning evaluation of docs/PLANNING.md: φ1–φ3 and ψ1–ψ3 on the bundled
//! world (examples/world), in L1, L2 and cosine, from 20 start positions, for CEM
//! and random shooting over the learned world model and the greedy one-step and
//! random-action baselines. Prints the Markdown table and draws one planned path.
//!
//!     cargo run --release --example planning_eval            # the whole table (≈ 15 min on 2 cores)
//!     cargo run --release --example planning_eval -- --quick  # 2 seeds, L2 only (CI)
//!     cargo run --release --example planning_eval -- --write-specs   # examples/world/tasks_*.etl and calibrations/
//!     cargo run --release --example planning_eval -- --plot-only     # docs/planning-path.png alone

use etl::plan::episode::Episode;
use etl::plan::eval::{EvalConfig, PolicyKind, evaluate, start, table};
use etl::plan::mlp::MlpModel;
use etl::plan::tasks::{self, METRICS, TASKS};
use etl::plan::world::GridWorld;
use etl::runtime::table::Metric;
use std::path::Path;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    const FLAGS: [&str; 3] = ["--quick", "--write-specs", "--plot-only"];
    if let Some(bad) = args.iter().find(|a| !FLAGS.contains(&a.as_str())) {
        let usage = "usage: planning_eval [--quick | --write-specs | --plot-only] (see docs/PLANNING.md)";
        if bad == "--help" || bad == "-h" {
            println!("{usage}");
            return Ok(());
        }
        return Err(format!("unknown argument `{bad}`; {usage}"));
    }
    let quick = args.iter().any(|a| a == "--quick");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("examples/world");
    let world = GridWorld::load(&dir.join("world.npz"))?;
    let steps = 40;
    if args.iter().any(|a| a == "--write-specs") {
        // The thresholds first: the specs name these files.
        for metric in METRICS {
            let rows = etl::plan::calibration::calibrate_world(&world, metric, &dir)?;
            for r in &rows {
                let path = dir.join(&r.path);
                std::fs::create_dir_all(path.parent().unwrap_or(&dir)).map_err(|e| e.to_string())?;
                std::fs::write(&path, etl::calibrate::to_json(&r.calibration)).map_err(|e| e.to_string())?;
            }
            println!("{}", etl::plan::calibration::table(metric, &rows));
        }
        for metric in METRICS {
            let path = dir.join(format!("tasks_{}.etl", metric.name()));
            std::fs::write(&path, tasks::spec_source(&world, metric, steps)).map_err(|e| e.to_string())?;
            println!("wrote {}", path.display());
        }
        return Ok(());
    }
    let model = MlpModel::load(&dir.join("model.npz"))?;
    let config = EvalConfig {
        seeds: if quick { 2 } else { 20 },
        steps: if quick { 20 } else { steps },
        horizon: if quick { 8 } else { 15 },
        metrics: if quick { vec![Metric::L2] } else { METRICS.to_vec() },
        tasks: (0..TASKS.len()).collect(),
        policies: PolicyKind::ALL.to_vec(),
        threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    if args.iter().any(|a| a == "--plot-only") {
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
    let cells = evaluate(&world, &model, &dir, &config)?;
    println!(
        "{} seeds, {} steps per episode, horizon {}, {} threads, {:.0} s\n",
        config.seeds,
        config.steps,
        config.horizon,
        config.threads,
        started.elapsed().as_secs_f64()
    );
    println!("{}", table(&cells, &config.policies));
    // One planned path: reach-avoid (psi3) in L2 with CEM, seed 0.
    let cell =
        cells.iter().find(|c| TASKS[c.task].name == "psi3" && c.metric == Metric::L2 && c.policy == PolicyKind::Cem);
    match (cell, quick) {
        (Some(cell), false) => draw_path(&world, &cell.episodes[0], root, &dir),
        _ => Ok(()),
    }
}

fn draw_path(world: &GridWorld, episode: &Episode, root: &Path, dir: &Path) -> Result<(), String> {
    let out = root.join("docs/planning-path.png");
    let title = format!("psi3 (reach the galaxies, avoid the hazards), L2, CEM, seed 0: ρ = {:+.3}", episode.final_rho);
    etl::etlc::plot::plot_path(world, &episode.path(world), &dir.join("world.jpg"), &out, &title)?;
    println!("start {:?}; wrote {}", start(world, 0), out.display());
    Ok(())
}
