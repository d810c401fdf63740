//! Distance kernels shared by the runtime and the compiler's reference evaluator.
//!
//! Both sides call exactly these functions, so their results are bitwise equal.
//! All kernels take finite inputs; they may overflow to `inf` for huge values,
//! and the monitor rejects a frame whose distance comes out NaN.

use crate::table::{Embeddings, Metric};

/// Sum of absolute differences, `Σ |xᵢ − yᵢ|`.
///
/// ```
/// assert_eq!(etl_runtime::distance::l1(&[1.0, 2.0], &[0.0, 4.0]), 3.0);
/// ```
pub fn l1(x: &[f32], y: &[f32]) -> f32 {
    x.iter().zip(y).map(|(a, b)| (a - b).abs()).sum()
}

/// Squared Euclidean distance, `Σ (xᵢ − yᵢ)²`.
pub fn l2_squared(x: &[f32], y: &[f32]) -> f32 {
    x.iter()
        .zip(y)
        .map(|(a, b)| {
            let d = a - b;
            d * d
        })
        .sum()
}

/// Euclidean distance, `sqrt(Σ (xᵢ − yᵢ)²)`.
///
/// ```
/// assert_eq!(etl_runtime::distance::l2(&[0.0, 0.0], &[3.0, 4.0]), 5.0);
/// ```
pub fn l2(x: &[f32], y: &[f32]) -> f32 {
    libm::sqrtf(l2_squared(x, y))
}

/// Euclidean norm of one vector. The compiler stores each target row's norm in
/// the table with this function, and the loader checks it bit for bit.
pub fn norm(x: &[f32]) -> f32 {
    libm::sqrtf(x.iter().map(|a| a * a).sum())
}

/// Whether `x` has norm 1 within [`crate::table::NORM_TOLERANCE`]: the check
/// for inputs declared `normalized`.
pub fn is_unit(x: &[f32]) -> bool {
    (norm(x) - 1.0).abs() <= crate::table::NORM_TOLERANCE
}

/// Cosine similarity `x·y / (‖x‖ ‖y‖)`, given `‖y‖` precomputed, clamped to
/// `[−1, 1]`. A zero vector has similarity 0 with everything (it has no direction).
///
/// ```
/// use etl_runtime::distance::{cos_sim, norm};
/// let y = [0.0, 2.0];
/// assert_eq!(cos_sim(&[0.0, 5.0], &y, norm(&y)), 1.0);
/// assert_eq!(cos_sim(&[1.0, 0.0], &y, norm(&y)), 0.0);
/// ```
pub fn cos_sim(x: &[f32], y: &[f32], y_norm: f32) -> f32 {
    let dot: f32 = x.iter().zip(y).map(|(a, b)| a * b).sum();
    let denom = norm(x) * y_norm;
    if denom == 0.0 {
        return 0.0;
    }
    (dot / denom).clamp(-1.0, 1.0)
}

/// Cosine distance `1 − cos_sim(x, y)`, in `[0, 2]`.
pub fn cos(x: &[f32], y: &[f32], y_norm: f32) -> f32 {
    1.0 - cos_sim(x, y, y_norm)
}

/// Chamfer distance between two patch sets (row-major, `cols` floats per patch):
/// `Σ_{a∈A} min_{b∈B} ‖a−b‖² + Σ_{b∈B} min_{a∈A} ‖a−b‖²` (the paper's appendix).
///
/// An empty set on either side gives 0 (there is nothing to match).
///
/// ```
/// use etl_runtime::distance::chamfer;
/// // A = {(0,0), (1,0)}, B = {(0,0)}: 0 + 1 from A's side, 0 from B's side.
/// assert_eq!(chamfer(&[0.0, 0.0, 1.0, 0.0], &[0.0, 0.0], 2), 1.0);
/// ```
pub fn chamfer(a: &[f32], b: &[f32], cols: usize) -> f32 {
    if cols == 0 || a.is_empty() || b.is_empty() {
        return 0.0;
    }
    let nearest_sum = |from: &[f32], to: &[f32]| -> f32 {
        from.chunks_exact(cols)
            .map(|p| to.chunks_exact(cols).map(|q| l2_squared(p, q)).fold(f32::INFINITY, f32::min))
            .sum()
    };
    nearest_sum(a, b) + nearest_sum(b, a)
}

/// `metric(x, target)` for a target or target set: the distance to the nearest
/// member (for [`Metric::CosSim`], the largest similarity). The runtime and the
/// reference evaluator both call this, member by member in the same order.
pub fn to_target(metric: Metric, x: &[f32], target: &Embeddings<'_>) -> f32 {
    use crate::robustness::{and, or};
    let cols = target.cols as usize;
    let similarity = metric == Metric::CosSim;
    let mut best = if similarity { f32::NEG_INFINITY } else { f32::INFINITY };
    for m in 0..target.members as usize {
        let y = target.member(m);
        let d = match metric {
            Metric::L1 => l1(x, y),
            Metric::L2 => l2(x, y),
            Metric::Cos => cos(x, y, target.norms[m]),
            Metric::CosSim => cos_sim(x, y, target.norms[m]),
            Metric::Chamfer => chamfer(x, y, cols),
        };
        best = if similarity { or(best, d) } else { and(best, d) };
    }
    best
}
