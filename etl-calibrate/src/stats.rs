//! Binomial intervals: Clopper–Pearson, by bisection on the binomial tail.

/// `ln C(n, k)`.
fn ln_choose(n: u64, k: u64) -> f64 {
    let lg = |x: u64| libm::lgamma(x as f64 + 1.0);
    lg(n) - lg(k) - lg(n - k)
}

/// `P(X ≤ k)` for `X ~ Binomial(n, p)`, summed in log space (exact enough
/// for the sizes calibration sees: tens to a million samples).
pub fn binomial_cdf(k: u64, n: u64, p: f64) -> f64 {
    if k >= n {
        return 1.0;
    }
    if p <= 0.0 {
        return 1.0;
    }
    if p >= 1.0 {
        return 0.0;
    }
    let (lp, lq) = (p.ln(), (-p).ln_1p());
    (0..=k).map(|i| (ln_choose(n, i) + i as f64 * lp + (n - i) as f64 * lq).exp()).sum::<f64>().min(1.0)
}

/// The smallest (`rising = false`: largest) `p` in `[0, 1]` where `f(p)`
/// crosses `target`; `f` is monotone. 60 halvings: below 1e-18.
fn bisect(f: impl Fn(f64) -> f64, target: f64, decreasing: bool) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let above = f(mid) > target;
        if above == decreasing {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The Clopper–Pearson ("exact") interval for a proportion: `k` successes in
/// `n` trials, at `confidence` (e.g. 0.95). It covers the true proportion
/// with probability at least `confidence` whatever it is (conservative).
///
/// ```
/// let (lo, hi) = etl_calibrate::stats::clopper_pearson(0, 10, 0.95);
/// assert_eq!(lo, 0.0);
/// assert!((hi - 0.3085).abs() < 1e-4); // 1 − 0.025^(1/10)
/// ```
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let tail = (1.0 - confidence) / 2.0;
    // lo: P(X ≥ k | lo) = tail, i.e. 1 − cdf(k − 1) = tail; cdf falls as p grows.
    let lo = if k == 0 { 0.0 } else { bisect(|p| 1.0 - binomial_cdf(k - 1, n, p), tail, false) };
    // hi: P(X ≤ k | hi) = tail.
    let hi = if k >= n { 1.0 } else { bisect(|p| binomial_cdf(k, n, p), tail, true) };
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_intervals() {
        // k = n: lower bound (tail)^(1/n).
        let (lo, hi) = clopper_pearson(20, 20, 0.95);
        assert!((lo - 0.025f64.powf(1.0 / 20.0)).abs() < 1e-9, "{lo}");
        assert_eq!(hi, 1.0);
        // 5 of 10 at 95 %: (0.1871, 0.8129), the textbook values.
        let (lo, hi) = clopper_pearson(5, 10, 0.95);
        assert!((lo - 0.187086).abs() < 1e-5 && (hi - 0.812914).abs() < 1e-5, "{lo} {hi}");
    }

    #[test]
    fn the_cdf_sums_to_one() {
        assert!((binomial_cdf(99, 100, 0.3) - 1.0 + 0.3f64.powi(100)).abs() < 1e-12);
        assert!((binomial_cdf(0, 3, 0.5) - 0.125).abs() < 1e-12);
    }
}
