//! The planner (etl_plan): it reaches what it can reach and keeps out
//! of what it must avoid on a small world, its batch scorer is the reference
//! evaluator, a seed gives the same plan twice, and a planning step allocates
//! nothing.

use crate::cli::etlc;
use crate::differential;
use etl::compiler::reference;
use etl::plan::episode::run_episode;
use etl::plan::eval::PolicyKind;
use etl::plan::mlp::{MlpModel, MlpTraining};
use etl::plan::model::{RidgeModel, prediction_error, random_rollouts, transitions};
use etl::plan::planner::{Planner, PlannerConfig, Sampler};
use etl::plan::scorer::BatchScorer;
use etl::plan::tasks;
use etl::plan::world::GridWorld;
use etl::runtime::table::{Metric, SpecId};
use etl::runtime::{Monitor, MonitorTable};
use proptest::prelude::*;
use std::path::Path;

/// A 200 × 200 px world, views on a 9 × 9 grid: 3-d unit vectors that turn
/// smoothly with the position (so every place looks different).
fn small_world() -> GridWorld {
    let mut grid = Vec::new();
    for r in 0..9 {
        for c in 0..9 {
            let (u, v) = (c as f32 / 8.0, r as f32 / 8.0);
            let z = [(1.2 * u).cos() * (0.9 * v).cos(), (1.2 * u).sin() * (0.9 * v).cos(), (0.9 * v).sin()];
            grid.extend(z);
        }
    }
    GridWorld::new(grid, 9, 9, (20.0, 20.0), 20.0, 20.0).unwrap()
}

/// The same world's views as sets of two unit patches of 3 floats: the
/// small world's vector, and the one at the mirrored position.
fn small_patch_world() -> GridWorld {
    let plain = small_world();
    let mut grid = Vec::new();
    for r in 0..9 {
        for c in 0..9 {
            let at = |r: usize, c: usize| plain.observe((20.0 + 20.0 * c as f32, 20.0 + 20.0 * r as f32));
            grid.extend(at(r, c));
            grid.extend(at(c, 8 - r));
        }
    }
    GridWorld::new(grid, 9, 9, (20.0, 20.0), 20.0, 20.0).unwrap().with_patch_len(3).unwrap()
}

fn target_file(dir: &Path, name: &str, z: &[f32]) {
    etl::compiler::npy::write_npy(&dir.join(format!("{name}.npy")), &[z.len()], z).unwrap();
}

fn compile(src: &str, dir: &Path) -> Vec<u32> {
    etl::compiler::compile_source(src, dir).unwrap_or_else(|d| panic!("{}", d[0].message))
}

#[test]
fn on_a_small_world_the_planner_reaches_the_goal_and_keeps_out_of_the_avoid_set() {
    let world = small_world();
    let dir = crate::scratch_dir("planning", "small");
    target_file(&dir, "goal", &world.observe((170.0, 170.0)));
    target_file(&dir, "pit", &world.observe((100.0, 100.0)));
    let src = "metric l2\ninput z: f32[3]\ntarget goal = \"goal.npy\"\ntarget pit = \"pit.npy\"\n\
               spec reach_avoid = F[0, 20] (dist(z, goal) <= 0.08) && G[0, 20] (dist(z, pit) > 0.12)\n";
    let words = compile(src, &dir);
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let runs = random_rollouts(&world, 200, 15, 7);
    let data = transitions(&world, &runs);
    let cfg = MlpTraining { hidden: 32, epochs: 15, batch: 16, learning_rate: 3e-3, seed: 7, patch: 0 };
    let model = MlpModel::train(&data, cfg, |_, _| {}).unwrap();
    let held_out = random_rollouts(&world, 20, 15, 8);
    let e = prediction_error(&model, &world, &held_out, 5);
    assert!(e.one_step < 0.5 * e.one_step_persistence, "the model learned the dynamics: {e:?}");

    let mut reached = 0;
    for seed in 0..4 {
        let mut policy = PolicyKind::Cem.policy(8, 3, seed);
        let ep =
            run_episode(&world, table, SpecId(0), &model, &mut policy, (25.0, 170.0 - 30.0 * seed as f32), 20).unwrap();
        let path = ep.path(&world);
        let pit = (100.0f32, 100.0f32);
        let closest =
            path.iter().map(|p| ((p.0 - pit.0).powi(2) + (p.1 - pit.1).powi(2)).sqrt()).fold(f32::MAX, f32::min);
        assert!(closest > 10.0, "seed {seed}: the path went through the pit: {path:?}");
        reached += usize::from(ep.final_rho > 0.0);
    }
    assert!(reached >= 3, "CEM satisfied reach-avoid from {reached} of 4 starts");
    // Random actions, for contrast, rarely do.
    let mut random = 0;
    for seed in 0..4 {
        let mut policy = PolicyKind::Random.policy(8, 3, seed);
        let ep =
            run_episode(&world, table, SpecId(0), &model, &mut policy, (25.0, 170.0 - 30.0 * seed as f32), 20).unwrap();
        random += usize::from(ep.final_rho > 0.0);
    }
    assert!(random < reached, "random {random}, planned {reached}");
    std::fs::remove_dir_all(dir).ok();
}

/// The same task in chamfer over patch sets (the paper's manipulation
/// metric): a world model that predicts patch sets, CEM over it.
#[test]
fn on_a_patch_world_the_planner_reaches_and_avoids_in_chamfer() {
    let world = small_patch_world();
    assert_eq!((world.dims(), world.patch_len(), world.patches()), (6, 3, 2));
    let dir = crate::scratch_dir("planning", "chamfer");
    let patches = |p| world.observe(p);
    etl::compiler::npy::write_npy(&dir.join("goal.npy"), &[2, 3], &patches((170.0, 170.0))).unwrap();
    etl::compiler::npy::write_npy(&dir.join("pit.npy"), &[2, 3], &patches((100.0, 100.0))).unwrap();
    let goal = tasks::distance_in(Metric::Chamfer, &patches((150.0, 170.0)), &patches((170.0, 170.0)), 3);
    let src = format!(
        "metric chamfer\ninput z: f32[2][3] normalized\ntarget goal = \"goal.npy\"\ntarget pit = \"pit.npy\"\n\
         spec reach_avoid = F[0, 20] (dist(z, goal) <= {goal}) && G[0, 20] (dist(z, pit) > {goal})\n"
    );
    let words = compile(&src, &dir);
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let data = transitions(&world, &random_rollouts(&world, 200, 15, 7));
    let cfg = MlpTraining { hidden: 32, epochs: 15, batch: 16, learning_rate: 3e-3, seed: 7, patch: world.patch_len() };
    let model = MlpModel::train(&data, cfg, |_, _| {}).unwrap();
    let e = prediction_error(&model, &world, &random_rollouts(&world, 20, 15, 8), 5);
    assert!(e.one_step < 0.5 * e.one_step_persistence, "the model learned the dynamics: {e:?}");
    let mut reached = 0;
    for seed in 0..4 {
        let mut policy = PolicyKind::Cem.policy(8, world.dims(), seed);
        let ep =
            run_episode(&world, table, SpecId(0), &model, &mut policy, (25.0, 170.0 - 30.0 * seed as f32), 20).unwrap();
        reached += usize::from(ep.final_rho > 0.0);
    }
    assert!(reached >= 3, "CEM satisfied reach-avoid in chamfer from {reached} of 4 starts");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_seed_gives_the_same_plan_twice_and_another_seed_another() {
    let world = small_world();
    let dir = crate::scratch_dir("planning", "seed");
    target_file(&dir, "goal", &world.observe((170.0, 30.0)));
    let words =
        compile("input z: f32[3]\ntarget goal = \"goal.npy\"\nspec reach = F[0, 12] (l2(z, goal) <= 0.05)", &dir);
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let model =
        RidgeModel::train(&transitions(&world, &random_rollouts(&world, 50, 10, 1)), 1e-4, world.patch_len()).unwrap();
    let episode = |seed| {
        let mut policy = PolicyKind::Shooting.policy(6, 3, seed);
        run_episode(&world, table, SpecId(0), &model, &mut policy, (30.0, 170.0), 12).unwrap()
    };
    assert_eq!(episode(5), episode(5));
    assert_ne!(episode(5).steps, episode(6).steps);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_planning_step_allocates_nothing() {
    let world = small_world();
    let dir = crate::scratch_dir("planning", "alloc");
    target_file(&dir, "goal", &world.observe((170.0, 30.0)));
    let words = compile(
        "input z: f32[3]\ntarget goal = \"goal.npy\"\nspec s = F[0, 30] (l2(z, goal) <= 0.05) && G[0, 30] (l1(z, goal) > 0.01)",
        &dir,
    );
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let data = transitions(&world, &random_rollouts(&world, 20, 10, 1));
    let model = MlpModel::train(&data, MlpTraining { hidden: 16, epochs: 1, ..Default::default() }, |_, _| {}).unwrap();
    let mut state = vec![0; table.state_words()];
    let mut history = Monitor::new(table, &mut state).unwrap();
    let frames = world.observe((30.0, 170.0));
    history.step(&frames).unwrap().for_each(drop);
    let mut scorer = BatchScorer::new(&table, SpecId(0));
    for sampler in
        [Sampler::RandomShooting, Sampler::Cem { iterations: 3, elites: 4, init_std: 0.5, correlation: 0.9, keep: 2 }]
    {
        let mut planner = Planner::new(PlannerConfig { horizon: 10, samples: 32, sampler, seed: 1 }, 3);
        planner.plan(&model, &frames, &history, &mut scorer); // warm
        let before = crate::allocations();
        let decision = planner.plan(&model, &frames, &history, &mut scorer);
        assert_eq!(crate::allocations(), before, "{sampler:?} allocated during a planning step");
        assert!(decision.predicted_rho.is_finite());
    }
    std::fs::remove_dir_all(dir).ok();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Scoring history + prediction on a fork of the history's monitor gives the
    /// reference evaluator's ρ(0) on the joined trace, bit for bit.
    #[test]
    fn the_batch_scorer_is_the_reference_evaluator(f in differential::formula(true), trace in differential::trace(), split in 0usize..400) {
        let program = differential::program(vec![f.clone()]);
        let Ok(words) = etl::compiler::lower::lower(&program) else { return Ok(()) };
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        if trace.is_empty() {
            return Ok(());
        }
        let k = split % (trace.len() + 1);
        let frames: Vec<&[f32]> = trace.frames().collect();
        let mut state = vec![0; table.state_words()];
        let mut history = Monitor::new(table, &mut state).unwrap();
        let mut closed = false;
        for frame in &frames[..k] {
            closed |= history.step(frame).unwrap().any(|v| v.spec == SpecId(0) && v.t == 0);
        }
        let predicted: Vec<f32> = frames[k..].concat();
        let got = BatchScorer::new(&table, SpecId(0)).score(&history, &predicted);
        if closed {
            prop_assert_eq!(got, f32::NEG_INFINITY, "ρ(0) was final in the history");
        } else if k == 0 && predicted.is_empty() {
            prop_assert_eq!(got, f32::NEG_INFINITY);
        } else {
            let want = reference::evaluate(&program, &program.specs[0].formula, &trace)[0];
            prop_assert_eq!(got.to_bits(), want.to_bits(), "k = {}, n = {}: {} vs {}", k, trace.len(), got, want);
        }
    }
}

#[test]
fn the_committed_world_files_are_what_the_generators_make() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/world");
    let world = GridWorld::load(&dir.join("world.npz")).unwrap();
    assert_eq!(world.dims(), 64);
    for metric in tasks::METRICS {
        let committed = std::fs::read_to_string(dir.join(format!("tasks_{}.etl", metric.name()))).unwrap();
        assert_eq!(committed, tasks::spec_source(&world, metric, 40), "regenerate with planning_eval --write-specs");
        // The calibrations the specs name: the same draws give the same files,
        // and none is significantly below its guarantee on its held-out views
        // (recall ≥ 1 − α = 0.9: the Clopper–Pearson interval reaches 0.9).
        for c in etl::plan::calibration::calibrate_world(&world, metric, &dir).unwrap() {
            let file = std::fs::read_to_string(dir.join(&c.path)).unwrap();
            assert_eq!(file, etl::calibrate::to_json(&c.calibration), "{}: regenerate with --write-specs", c.path);
            let recall = c.calibration.report.coverage.as_ref().unwrap();
            assert!(recall.high >= 0.9, "{}: {recall:?}", c.path);
            assert!(c.calibration.report.false_accept.as_ref().unwrap().rate < 0.1, "{}", c.path);
        }
    }
    for (name, p) in tasks::PLACES {
        let target = etl::compiler::npy::load_npy(&dir.join(format!("targets/{name}.npy"))).unwrap();
        let view = world.observe(p);
        assert!(target.data.iter().zip(&view).all(|(a, b)| (a - b).abs() < 1e-5), "{name} is the view at {p:?}");
    }
    let model = MlpModel::load(&dir.join("model.npz")).unwrap();
    let held_out = random_rollouts(&world, 10, 12, 99);
    let e = prediction_error(&model, &world, &held_out, 10);
    assert!(e.one_step < 0.6 * e.one_step_persistence && e.k_step < 0.75 * e.k_step_persistence, "{e:?}");
    // Distances at RADIUS px from a place are, on average, the place's threshold.
    let eps = tasks::heuristic_threshold(&world, Metric::L2, tasks::PLACES[0].1);
    assert!(eps > 0.0 && eps < 2.0);
}

#[test]
fn etlc_plan_prints_each_step_and_etlc_train_world_writes_a_model_it_loads() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/world");
    let file = |f: &str| dir.join(f).display().to_string();
    let (code, csv, err) = etlc(&[
        "plan",
        &file("tasks_l2.etl"),
        "--for",
        "psi1",
        "--world",
        &file("world.npz"),
        "--model",
        &file("model.npz"),
        "--steps",
        "6",
        "--horizon",
        "4",
        "--start",
        "700,450",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "step,x,y,ax,ay,predicted_rho,actual_rho");
    assert_eq!(lines.len(), 7);
    assert!(err.contains("spec `psi1` with CEM: ρ(0) = "), "{err}");
    let refused = |extra: &[&str]| {
        let (world, model, spec) = (file("world.npz"), file("model.npz"), file("tasks_l2.etl"));
        let mut args = vec!["plan", &spec, "--world", &world, "--model", &model];
        args.extend_from_slice(extra);
        let (code, _, err) = etlc(&args);
        assert_eq!(code, 2, "{extra:?} was accepted");
        err
    };
    assert!(refused(&["--planner", "magic"]).contains("unknown planner `magic`"));
    assert!(refused(&["--start", "here"]).contains("expected `x,y`"));
    assert!(refused(&["--for", "nope"]).contains("no spec `nope`"));

    let out = crate::scratch_dir("planning", "train").join("model.npz");
    let (code, report, err) = etlc(&[
        "train-world",
        "--world",
        &file("world.npz"),
        "-o",
        out.to_str().unwrap(),
        "--rollouts",
        "20",
        "--steps",
        "5",
        "--hidden",
        "8",
        "--epochs",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(report.contains("| nothing changes (ẑ = z_t) |") && report.contains("100 transitions"), "{report}");
    assert_eq!(MlpModel::load(&out).unwrap().predict(&vec![0.125; 64], [0.0, 0.0]).len(), 64);
}

/// World and model files with bad numbers are refused with a message naming
/// the field, not a panic or a plan over NaN.
#[test]
fn bad_world_and_model_files_are_refused() {
    use etl::compiler::npy::write_npz;
    let dir = crate::scratch_dir("planning", "bad-files");
    let grid = vec![0.5f32; 2 * 2 * 3];
    for (meta, why) in [
        ([f32::NAN, 0.0, 10.0, 0.0, 30.0, 30.0], "`meta` x0 = NaN must be a finite number ≥ 0"),
        ([0.0, 0.0, -10.0, 0.0, 30.0, 30.0], "`meta` step = -10 must be a finite number ≥ 0"),
        ([0.0, 0.0, 0.0, 0.0, 30.0, 30.0], "`meta` step = 0"),
    ] {
        let path = dir.join("world.npz");
        write_npz(&path, &[("grid", &[2, 2, 3], &grid), ("meta", &[6], &meta)]).unwrap();
        let e = GridWorld::load(&path).unwrap_err();
        assert!(e.contains(why), "{e}");
    }
    let path = dir.join("model.npz");
    write_npz(&path, &[("w1", &[0, 5], &[]), ("b1", &[0], &[]), ("w2", &[3, 0], &[]), ("b2", &[3], &[0.0; 3])])
        .unwrap();
    let e = MlpModel::load(&path).unwrap_err();
    assert!(e.contains("the model needs hidden units and dimensions"), "{e}");
    write_npz(
        &path,
        &[("w1", &[1, 5], &[f32::NAN; 5]), ("b1", &[1], &[0.0]), ("w2", &[3, 1], &[0.0; 3]), ("b2", &[3], &[0.0; 3])],
    )
    .unwrap();
    let e = MlpModel::load(&path).unwrap_err();
    assert!(e.contains("`w1` value 0 is NaN or infinite"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}
