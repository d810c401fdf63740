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
    // The last bits of a chamfer distance are the CPU's (the AVX-512F, AVX2
    // and portable kernels round their sums differently): 15 on one machine
    // is 14.999999 on another, so the values are compared within f32 rounding.
    for (spec, want) in [("reach", 15.0), ("no_pedestrian", -15.0)] {
        let rho = rho_at_0(&err, spec).unwrap_or_else(|| panic!("no ρ(0) of `{spec}` in:\n{err}"));
        assert!((rho - want).abs() <= 1e-4, "`{spec}`: ρ(0) = {rho}, not {want}:\n{err}");
        assert_eq!(rho > 0.0, want > 0.0, "`{spec}`: the verdict's sign");
    }
}

/// `ρ(0)` of `spec` in `etlc run`'s summary (`spec `name`: ρ(0) = v (…)`).
fn rho_at_0(summary: &str, spec: &str) -> Option<f64> {
    let line = summary.lines().find(|l| l.contains(&format!("spec `{spec}`: ρ(0) = ")))?;
    line.split("ρ(0) = ").nth(1)?.split_whitespace().next()?.parse().ok()
}

#[test]
fn chamfer_on_the_real_trace_is_the_f64_computation_within_f32_rounding() {
    let dir = crate::scratch_dir("patches", "f64");
    let z = npy::load_npy(Path::new(&patches("patches.npy"))).unwrap();
    assert_eq!(z.shape, [250, 16, 32]);
    for target in ["taxi", "elsewhere"] {
        let file = patches(&format!("{target}.npz"));
        let t = npy::load_npz_arrays(Path::new(&file), &["target"]).unwrap().remove(0).1;
        // One predicate alone: ρ(t) = 30 − chamfer(z_t, target), the set's nearest member.
        let spec = dir.join(format!("{target}.etl"));
        let source = format!(
            "metric chamfer\ninput z: f32[16][32] normalized\ntarget t = \"{file}\"\nspec s = dist(z, t) <= 30\n"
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

#[test]
fn targets_through_another_projection_are_refused_where_they_are_compared() {
    let dir = crate::scratch_dir("patches", "projection");
    let taxi = npy::load_npz_arrays(Path::new(&patches("taxi.npz")), &["target"]).unwrap().remove(0).1;
    let hash = npy::load_npz_bytes(Path::new(&patches("taxi.npz")), "projection_sha256", 32).unwrap().unwrap();
    assert_eq!(hash.len(), 32, "the encoder records the projection's SHA-256");
    let mut other: [u8; 32] = hash.clone().try_into().unwrap();
    other[0] ^= 0xff;
    npy::write_target_npz(&dir.join("same.npz"), &taxi.shape, &taxi.data, Some(&hash.try_into().unwrap())).unwrap();
    npy::write_target_npz(&dir.join("other.npz"), &taxi.shape, &taxi.data, Some(&other)).unwrap();
    npy::write_target_npz(&dir.join("plain.npz"), &taxi.shape, &taxi.data, None).unwrap();
    let spec = |second: &str| {
        let source = format!(
            "metric chamfer\ninput z: f32[16][32] normalized\ntarget a = \"same.npz\"\ntarget b = \"{second}\"\nspec s = dist(z, a) <= 15 && dist(z, b) <= 15\n"
        );
        let path = dir.join("s.etl");
        std::fs::write(&path, source).unwrap();
        etlc(&["check", &path.display().to_string()])
    };
    let (code, _, err) = spec("other.npz");
    assert_eq!(code, 2);
    assert!(err.contains("target `b` was made through projection") && err.contains("target `a` through"), "{err}");
    assert!(err.contains("s.etl:5:"), "located at the distance: {err}");
    // The same projection, or a target that records none, is fine.
    assert_eq!(spec("same.npz").0, 0);
    assert_eq!(spec("plain.npz").0, 0);
}

/// Over `normalized` patch sets, chamfer has a finite range (docs/LANGUAGE.md):
/// `[0, p·(1 + tol + min‖b‖)² + Σ_b (1 + tol + ‖b‖)²]` to a patch set, the
/// least of those over a set's members. The monitor's distances stay inside it
/// on random unit patches, on patches at the norm tolerance's edge and on the
/// worst case (every patch opposite the target's one row), and the bound is
/// what the table states; early verdicts then bound ρ by finite values.
#[test]
fn chamfer_over_normalized_patches_stays_in_its_stated_range() {
    use etl::runtime::table::{NodeId, Op, TargetId};
    use etl::runtime::{Monitor, MonitorTable, distance};
    let dir = crate::scratch_dir("patches", "range");
    let (p, d) = (5usize, 3usize);
    // A target set of two patch sets of 2 rows, and a one-row target.
    let rows: Vec<f32> = vec![0.6, 0.8, 0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.5];
    npy::write_npy(&dir.join("set.npy"), &[2, 2, d], &rows).unwrap();
    npy::write_npy(&dir.join("one.npy"), &[1, d], &[0.0, 0.0, 1.0]).unwrap();
    let source = format!(
        "metric chamfer\ninput z: f32[{p}][{d}] normalized\ntarget set = \"set.npy\"\ntarget one = \"one.npy\"\n\
         spec leaves_set = F[0, 3] (dist(z, set) > 12)\nspec stays_near_one = G[0, 3] (dist(z, one) <= 15)\n"
    );
    let words = etl::compiler::compile_source(&source, &dir).unwrap_or_else(|e| panic!("{}", e[0].message));
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
    let tol = f64::from(etl::runtime::table::NORM_TOLERANCE);
    let far = |n: f64| (1.0 + tol + n).powi(2);
    let bound = |norms: &[f64]| {
        p as f64 * far(norms.iter().copied().fold(f64::INFINITY, f64::min)) + norms.iter().map(|&n| far(n)).sum::<f64>()
    };
    let stated: Vec<(u32, f64)> = (0..table.node_count())
        .filter_map(|i| match table.node(NodeId(i as u32)) {
            Op::Dist { target, .. } => Some((target.0, f64::from(table.node_range(NodeId(i as u32)).hi))),
            _ => None,
        })
        .collect();
    let set_bound = bound(&[1.0, 1.0]).min(bound(&[1.0, 1.5]));
    for &(target, hi) in &stated {
        let exact = if target == 0 { set_bound } else { bound(&[1.0]) };
        assert!(hi >= exact && hi <= exact * 1.001 + 1e-5, "target {target}: stated {hi}, the bound {exact}");
    }
    let targets: Vec<_> = (0..table.target_count()).map(|i| table.embeddings(TargetId(i as u32))).collect();
    let mut out = vec![0f32; targets.len()];
    let mut x = 0x9e37_79b9_u32;
    let mut unit = |scale: f32| -> Vec<f32> {
        let mut v: Vec<f32> = (0..d)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                (x % 2001) as f32 / 1000.0 - 1.0
            })
            .collect();
        let n = v.iter().map(|a| a * a).sum::<f32>().sqrt().max(1e-3);
        v.iter_mut().for_each(|a| *a *= scale / n);
        v
    };
    let mut frames: Vec<Vec<f32>> =
        (0..200).map(|k| (0..p).flat_map(|_| unit(if k % 2 == 0 { 1.0 } else { 1.0009 })).collect()).collect();
    // The worst case for the one-row target: every patch opposite it, at the tolerance's edge.
    frames.push((0..p).flat_map(|_| [0.0, 0.0, -1.0009]).collect());
    for frame in &frames {
        distance::to_targets(etl::runtime::table::Metric::Chamfer, frame, &targets, &mut out);
        for (&(target, hi), &got) in stated.iter().zip(&out) {
            assert!(f64::from(got) <= hi && got >= 0.0, "target {target}: chamfer {got} outside [0, {hi}]");
        }
    }
    // Early verdicts of a monitor over them carry finite bounds (with `[0, ∞)`
    // a satisfied `F (dist > c)` had `hi = ∞`, a violated `G (dist <= c)` `lo = −∞`).
    let mut state = vec![0u32; table.state_words_with_early()];
    let mut m = Monitor::with_early_verdicts(table, &mut state).unwrap();
    let mut early = 0;
    for frame in &frames {
        for v in m.step(frame).unwrap() {
            assert!(v.lo.is_finite() && v.hi.is_finite(), "{v:?}");
            early += usize::from(!v.is_final);
        }
    }
    assert!(early > 0, "some early verdicts");
}
