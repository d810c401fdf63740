//! The patch-set example (examples/bikes/patches): the bikes video as
//! EfficientNet-Lite0 feature-map regions, scored with the chamfer metric.

use crate::cli::etlc;
use etl::compiler::npy;
use std::path::Path;

fn patches(file: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bikes/patches").join(file).display().to_string()
}

/// Chamfer between two row sets, in f64: Σ_a min_b ‖a−b‖² + Σ_b min_a ‖a−b‖².
fn chamfer(a: &[f32], b: &[f32], dims: usize) -> f64 {
    let d2 = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(p, q)| (f64::from(*p) - f64::from(*q)).powi(2)).sum::<f64>();
    let one_way = |from: &[f32], to: &[f32]| {
        from.chunks(dims).map(|x| to.chunks(dims).map(|y| d2(x, y)).fold(f64::INFINITY, f64::min)).sum::<f64>()
    };
    one_way(a, b) + one_way(b, a)
}

#[test]
fn the_monitor_and_the_reference_agree_on_the_real_patch_trace() {
    let spec = patches("patches.etl");
    let trace = patches("patches.npy");
    let (code, run, err) = etlc(&["run", &spec, "--trace", &trace]);
    assert_eq!(code, 0, "{err}");
    let (code, eval, _) = etlc(&["eval", &spec, "--trace", &trace]);
    assert_eq!((code, &eval), (0, &run), "etlc run == etlc eval, bit for bit");
    assert!(
        err.contains("spec `reach`: ρ(0) = 15 (satisfied)") && err.contains("`no_pedestrian`: ρ(0) = -15"),
        "{err}"
    );
}

#[test]
fn chamfer_on_the_real_trace_is_the_f64_computation_within_f32_rounding() {
    let dir = crate::scratch_dir("patches", "f64");
    let z = npy::load_npy(Path::new(&patches("patches.npy"))).unwrap();
    assert_eq!(z.shape, [250, 16, 32]);
    for target in ["taxi", "elsewhere"] {
        let t = npy::load_npy(Path::new(&patches(&format!("{target}.npy")))).unwrap();
        // One predicate alone: ρ(t) = 30 − chamfer(z_t, target), the set's nearest member.
        let spec = dir.join(format!("{target}.etl"));
        let source = format!(
            "metric chamfer\ninput z: f32[16][32] normalized\ntarget t = \"{}\"\nspec s = dist(z, t) <= 30\n",
            patches(&format!("{target}.npy"))
        );
        std::fs::write(&spec, source).unwrap();
        let (code, csv, err) =
            etlc(&["eval", &spec.display().to_string(), "--trace", &patches("patches.npy"), "--quiet"]);
        assert_eq!(code, 0, "{err}");
        let member = 16 * 32;
        for (k, line) in csv.lines().skip(1).enumerate() {
            let rho: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
            let frame = &z.data[k * member..(k + 1) * member];
            let nearest = t.data.chunks(member).map(|m| chamfer(frame, m, 32)).fold(f64::INFINITY, f64::min);
            // 32 terms of 32-float sums, each |term| ≤ 4: f32 rounding stays far below 1e-3.
            assert!((rho - (30.0 - nearest)).abs() < 1e-3, "{target} t={k}: ρ {rho} vs 30 − {nearest}");
        }
    }
}
