//! The guarantees hold on exchangeable data, ε is the order statistic, and
//! bad input is refused with a reason.

use etl_calibrate::{Error, Holdout, Mode, Request, Samples, calibrate};
use etl_runtime::table::Metric;

/// A splitmix64 stream of uniforms in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// 2-d samples at distance `r` from the target (1, 0), at a random angle.
fn around(rng: &mut Rng, n: usize, radius: impl Fn(&mut Rng) -> f32) -> Samples {
    let mut data = Vec::new();
    for _ in 0..n {
        let r = radius(rng);
        let a = rng.next() * std::f32::consts::TAU;
        data.extend([1.0 + r * a.cos(), r * a.sin()]);
    }
    Samples::new(2, data).unwrap()
}

fn target() -> Samples {
    Samples::new(2, vec![1.0, 0.0]).unwrap()
}

#[test]
fn epsilon_is_the_order_statistic() {
    let t = target();
    // Distances 0.05, 0.10, … 0.95 (19 positives), shuffled.
    let mut radii: Vec<f32> = (1..20).map(|k| k as f32 * 0.05).collect();
    radii.reverse();
    radii.swap(3, 11);
    let data: Vec<f32> = radii.iter().flat_map(|&r| [1.0 + r, 0.0]).collect();
    let p = Samples::new(2, data).unwrap();
    for (alpha, k) in [(0.1, 18), (0.2, 16), (0.5, 10), (0.05, 19)] {
        let c = calibrate(&Request { alpha, ..Request::new(&t, &p) }).unwrap();
        let want = (1.0f32 + k as f32 * 0.05) - 1.0;
        assert_eq!(c.epsilon, want, "α {alpha}: the ⌈20(1−α)⌉ = {k}th smallest");
    }
    // The false-accept side: just below the ⌊20α⌋-th smallest negative.
    let c = calibrate(&Request { alpha: 0.1, mode: Mode::FalseAccept, negatives: Some(&p), ..Request::new(&t, &p) })
        .unwrap();
    let second = (1.0f32 + 2.0 * 0.05) - 1.0;
    assert!(c.epsilon < second && f32::from_bits(c.epsilon.to_bits() + 1) == second, "{}", c.epsilon);
}

/// `family: K` calibrates at α / K: the order statistic of α / K, recorded
/// with the family's α and the per-predicate level.
#[test]
fn a_family_shares_alpha_by_the_union_bound() {
    let t = target();
    let radii: Vec<f32> = (1..40).map(|k| k as f32 * 0.025).collect();
    let p = Samples::new(2, radii.iter().flat_map(|&r| [1.0 + r, 0.0]).collect()).unwrap();
    let alone = calibrate(&Request { alpha: 0.05, ..Request::new(&t, &p) }).unwrap();
    let shared = calibrate(&Request { alpha: 0.1, family: 2, ..Request::new(&t, &p) }).unwrap();
    assert_eq!(shared.epsilon, alone.epsilon, "α 0.1 over 2 predicates is α 0.05 each");
    assert_eq!((shared.alpha, shared.family, shared.alpha_per_predicate), (0.1, 2, Some(0.05)));
    assert!(shared.guarantee.contains("union bound"), "{}", shared.guarantee);
    assert_ne!(shared.data_sha256, alone.data_sha256, "the family is part of what ε came from");
    let e = calibrate(&Request { family: 0, ..Request::new(&t, &p) }).unwrap_err();
    assert!(matches!(e, Error::Argument(_)), "{e:?}");
}

/// Over many draws of 49 calibration positives and one new positive, the
/// new one is covered in 45/50 = 90 % of the draws (the guarantee is ≥ 1 − α
/// = 0.9, and exact for continuous scores). 4000 draws: standard error
/// 0.0047; the test allows 4 of them below.
#[test]
fn recall_holds_over_random_splits() {
    let t = target();
    let mut rng = Rng(7);
    let trials = 4000;
    let mut covered = 0;
    for _ in 0..trials {
        let p = around(&mut rng, 49, |r| r.next().powi(2));
        let c = calibrate(&Request { alpha: 0.1, ..Request::new(&t, &p) }).unwrap();
        let new = around(&mut rng, 1, |r| r.next().powi(2));
        let d = ((new.sample(0)[0] - 1.0).powi(2) + new.sample(0)[1].powi(2)).sqrt();
        covered += usize::from(d <= c.epsilon);
    }
    let rate = covered as f64 / trials as f64;
    assert!(rate >= 0.9 - 4.0 * 0.0047, "coverage {rate} over {trials} draws");
    assert!(rate <= 0.9 + 4.0 * 0.0047, "coverage {rate}: far above 0.9 means ε is too loose");
}

/// False accepts of new negatives stay at most α = 0.1: a new negative is
/// below the ⌊50 · 0.1⌋ = 5th smallest of 49 when its rank among all 50 is
/// at most 5, so exactly 10 % for continuous scores; same tolerance.
#[test]
fn false_accepts_hold_over_random_splits() {
    let t = target();
    let mut rng = Rng(11);
    let trials = 4000;
    let mut accepted = 0;
    for _ in 0..trials {
        let p = around(&mut rng, 5, |r| r.next() * 0.1);
        let n = around(&mut rng, 49, |r| 0.2 + r.next());
        let c =
            calibrate(&Request { alpha: 0.1, mode: Mode::FalseAccept, negatives: Some(&n), ..Request::new(&t, &p) })
                .unwrap();
        let new = around(&mut rng, 1, |r| 0.2 + r.next());
        let d = ((new.sample(0)[0] - 1.0).powi(2) + new.sample(0)[1].powi(2)).sqrt();
        accepted += usize::from(d <= c.epsilon);
    }
    let rate = accepted as f64 / trials as f64;
    assert!(rate <= 0.1 + 4.0 * 0.0047, "false accepts {rate}");
    assert!((rate - 0.1).abs() < 4.0 * 0.0047, "false accepts {rate}, expected 5/50");
}

#[test]
fn a_holdout_reports_coverage_with_an_interval() {
    let t = target();
    let mut rng = Rng(3);
    let p = around(&mut rng, 400, |r| r.next());
    let n = around(&mut rng, 400, |r| 0.8 + r.next());
    let c = calibrate(&Request {
        alpha: 0.1,
        negatives: Some(&n),
        holdout: Holdout::Fraction(0.25),
        ..Request::new(&t, &p)
    })
    .unwrap();
    assert_eq!((c.n_positives, c.n_negatives), (300, 300));
    let cov = c.report.coverage.as_ref().unwrap();
    assert_eq!(cov.n, 100);
    assert!(!cov.in_sample && cov.low <= cov.rate && cov.rate <= cov.high);
    assert!(cov.low < 0.9 && 0.9 < cov.high + 0.05, "{cov:?}");
    let fa = c.report.false_accept.as_ref().unwrap();
    assert_eq!(fa.n, 100);
    assert!(c.report.margin.is_some());
    // The file round-trips.
    let back = etl_calibrate::from_json(&etl_calibrate::to_json(&c)).unwrap();
    assert_eq!(back, c);
}

#[test]
fn bad_input_is_refused_with_a_reason() {
    let t = target();
    let few = Samples::new(2, vec![1.0, 0.1, 1.0, 0.2, 1.0, 0.3]).unwrap();
    let e = calibrate(&Request { alpha: 0.1, ..Request::new(&t, &few) }).unwrap_err();
    assert_eq!(e, Error::TooFew { what: "positives", have: 3, need: 9, alpha: 0.1 });
    assert!(e.to_string().contains("3 positives are too few for α = 0.1: the guarantee needs at least 9"), "{e}");
    let wide = Samples::new(3, vec![1.0; 30]).unwrap();
    assert!(matches!(calibrate(&Request::new(&t, &wide)), Err(Error::Shape(_))));
    assert_eq!(Samples::new(2, vec![1.0, f32::NAN]).unwrap_err(), Error::NonFinite { sample: 0, index: 1 });
    let p = Samples::new(2, [1.0, 0.0].repeat(20)).unwrap();
    assert!(matches!(calibrate(&Request { alpha: 1.5, ..Request::new(&t, &p) }), Err(Error::Argument(_))));
    assert!(matches!(
        calibrate(&Request { holdout: Holdout::Fraction(1.0), ..Request::new(&t, &p) }),
        Err(Error::Argument(_))
    ));
    assert!(matches!(calibrate(&Request { mode: Mode::FalseAccept, ..Request::new(&t, &p) }), Err(Error::Argument(_))));
    let huge = Samples::new(2, [3e38, 3e38].repeat(20)).unwrap();
    assert_eq!(calibrate(&Request::new(&t, &huge)).unwrap_err(), Error::Distance { sample: 0 });
}

#[test]
fn similarity_thresholds_bound_from_above() {
    let t = target();
    let mut rng = Rng(5);
    let p = around(&mut rng, 99, |r| r.next() * 0.5);
    let c = calibrate(&Request { metric: Metric::CosSim, alpha: 0.1, ..Request::new(&t, &p) }).unwrap();
    assert!(c.predicate.starts_with("cos_sim(z, target) >= "), "{}", c.predicate);
    // 90 of the 99 have a similarity ≥ ε (the ⌈100 · 0.9⌉ = 90th largest).
    let sims: Vec<f32> = (0..p.count())
        .map(|i| {
            let x = p.sample(i);
            x[0] / (x[0] * x[0] + x[1] * x[1]).sqrt()
        })
        .collect();
    let at_least = sims.iter().filter(|&&s| s >= c.epsilon - 1e-6).count();
    assert!((90..=91).contains(&at_least), "{at_least}");
}

/// `block: B` holds out whole runs of `B` consecutive samples: a held-out
/// sample's neighbours are held out with it (frames of a video are
/// correlated), the shares stay the fraction asked for, and block 1 is the
/// single-sample split.
#[test]
fn a_block_holdout_keeps_neighbours_together() {
    let t = target();
    // Sample i lies at distance i / 100: its index is readable from its distance.
    let p = Samples::new(2, (0..100).flat_map(|i| [1.0 + i as f32 / 100.0, 0.0]).collect()).unwrap();
    let req = Request { holdout: Holdout::Fraction(0.3), block: 10, ..Request::new(&t, &p) };
    let split = etl_calibrate::splits(&req).unwrap();
    let held = split.held_positives.unwrap();
    assert_eq!((held.count(), split.positives.count()), (30, 70));
    let index = |s: &[f32]| ((s[0] - 1.0) * 100.0).round() as usize;
    let mut blocks: Vec<usize> = (0..held.count()).map(|i| index(held.sample(i)) / 10).collect();
    blocks.dedup();
    assert_eq!(blocks.len(), 3, "three whole blocks of ten: {blocks:?}");
    let single = etl_calibrate::splits(&Request { block: 1, ..req.clone() }).unwrap();
    let one = etl_calibrate::splits(&Request { block: 1, holdout: Holdout::Fraction(0.3), ..Request::new(&t, &p) });
    assert_eq!(single.held_positives, one.unwrap().held_positives);
}
