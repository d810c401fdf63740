//! Distance kernels shared by the runtime and the compiler's reference evaluator.
//!
//! Both sides call exactly these functions, so their results are bitwise equal.
//! All kernels take finite inputs; they may overflow to `inf` for huge values,
//! and the monitor rejects a frame whose distance comes out NaN.

use crate::table::{Embeddings, Metric};

/// Lanes of the accumulators: independent partial sums that the compiler keeps
/// in SIMD registers. The lanes are added in a fixed order at the end, so a
/// kernel gives the same bits on every call (and in the reference evaluator),
/// though not the bits of a left-to-right sum.
const LANES: usize = 16;

/// `Σ term(xᵢ, yᵢ)` with [`LANES`] accumulators.
#[inline(always)]
fn sum_lanes(x: &[f32], y: &[f32], term: impl Fn(f32, f32) -> f32) -> f32 {
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let mut acc = [0.0f32; LANES];
    let mut xs = x.chunks_exact(LANES);
    let mut ys = y.chunks_exact(LANES);
    for (a, b) in (&mut xs).zip(&mut ys) {
        for i in 0..LANES {
            acc[i] += term(a[i], b[i]);
        }
    }
    for (i, (a, b)) in xs.remainder().iter().zip(ys.remainder()).enumerate() {
        acc[i] += term(*a, *b);
    }
    // Pairwise, in a fixed order.
    let mut width = LANES;
    while width > 1 {
        width /= 2;
        for i in 0..width {
            acc[i] += acc[i + width];
        }
    }
    acc[0]
}

/// Sum of absolute differences, `Σ |xᵢ − yᵢ|`.
///
/// ```
/// assert_eq!(etl_runtime::distance::l1(&[1.0, 2.0], &[0.0, 4.0]), 3.0);
/// ```
pub fn l1(x: &[f32], y: &[f32]) -> f32 {
    sum_lanes(x, y, |a, b| (a - b).abs())
}

/// Squared Euclidean distance, `Σ (xᵢ − yᵢ)²`.
pub fn l2_squared(x: &[f32], y: &[f32]) -> f32 {
    sum_lanes(x, y, |a, b| (a - b) * (a - b))
}

/// Euclidean distance, `sqrt(Σ (xᵢ − yᵢ)²)`.
///
/// ```
/// assert_eq!(etl_runtime::distance::l2(&[0.0, 0.0], &[3.0, 4.0]), 5.0);
/// ```
pub fn l2(x: &[f32], y: &[f32]) -> f32 {
    libm::sqrtf(l2_squared(x, y))
}

/// The dot product `Σ xᵢ yᵢ`.
pub fn dot(x: &[f32], y: &[f32]) -> f32 {
    sum_lanes(x, y, |a, b| a * b)
}

/// Euclidean norm of one vector. The compiler stores each target row's norm in
/// the table with this function, and the loader checks it bit for bit.
pub fn norm(x: &[f32]) -> f32 {
    libm::sqrtf(dot(x, x))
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
    cos_sim_normed(x, norm(x), y, y_norm)
}

/// [`cos_sim`] with both norms given (the frame's computed once for all targets).
pub fn cos_sim_normed(x: &[f32], x_norm: f32, y: &[f32], y_norm: f32) -> f32 {
    let denom = x_norm * y_norm;
    if denom == 0.0 {
        return 0.0;
    }
    (dot(x, y) / denom).clamp(-1.0, 1.0)
}

/// Cosine distance `1 − cos_sim(x, y)`, in `[0, 2]`.
pub fn cos(x: &[f32], y: &[f32], y_norm: f32) -> f32 {
    1.0 - cos_sim(x, y, y_norm)
}

/// Patches of the smaller set that [`chamfer`] keeps on the stack (their norms
/// and nearest distances: 2 KB) to compute every pair's distance once.
pub const CHAMFER_SINGLE_PASS: usize = 256;

/// Chamfer distance between two patch sets (row-major, `cols` floats per patch):
/// `Σ_{a∈A} min_{b∈B} ‖a−b‖² + Σ_{b∈B} min_{a∈A} ‖a−b‖²` (the paper's appendix).
///
/// Squared distances are computed as `‖a‖² + ‖b‖² − 2 a·b` (clamped at 0), the
/// GEMM formulation: every norm once, every pair's dot product once, four rows
/// of the larger set against each patch of the smaller one (so each patch is
/// loaded once per four rows). When the smaller set has more than
/// [`CHAMFER_SINGLE_PASS`] patches, the two directions are computed
/// separately. They match the plain definition within a relative `1e-4` of the
/// norms involved. An empty set on either side gives 0.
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
    // The formula is symmetric: let `small` be the set whose minima fit the stack.
    let (large, small) = if b.len() <= a.len() { (a, b) } else { (b, a) };
    let s = small.len() / cols;
    if s > CHAMFER_SINGLE_PASS {
        return nearest_sum(a, b, cols) + nearest_sum(b, a, cols);
    }
    let mut norms = [0.0f32; CHAMFER_SINGLE_PASS];
    let mut mins = [f32::INFINITY; CHAMFER_SINGLE_PASS];
    for (n, q) in norms.iter_mut().zip(small.chunks_exact(cols)) {
        *n = dot(q, q);
    }
    let mut total = 0.0f32;
    let mut rows = large.chunks_exact(4 * cols);
    for block in &mut rows {
        let p: [&[f32]; 4] = core::array::from_fn(|r| &block[r * cols..(r + 1) * cols]);
        let pp = p.map(|row| dot(row, row));
        let mut row_min = [f32::INFINITY; 4];
        let mut update = |k: usize, d: [f32; 4]| {
            for r in 0..4 {
                let sq = (pp[r] + norms[k] - 2.0 * d[r]).max(0.0);
                row_min[r] = row_min[r].min(sq);
                mins[k] = mins[k].min(sq);
            }
        };
        // Two patches of the smaller set at a time against the four rows: each
        // loaded value feeds four or two multiply-adds (a 4 × 2 register tile).
        let mut pairs = small.chunks_exact(2 * cols);
        for (b, q) in (&mut pairs).enumerate() {
            let [d0, d1] = dot_tile(p, [&q[..cols], &q[cols..]]);
            update(2 * b, d0);
            update(2 * b + 1, d1);
        }
        if !pairs.remainder().is_empty() {
            update(s - 1, dot4(p, pairs.remainder()));
        }
        total += (row_min[0] + row_min[1]) + (row_min[2] + row_min[3]);
    }
    for p in rows.remainder().chunks_exact(cols) {
        let pp = dot(p, p);
        let mut row_min = f32::INFINITY;
        for (k, q) in small.chunks_exact(cols).enumerate() {
            let sq = (pp + norms[k] - 2.0 * dot(p, q)).max(0.0);
            row_min = row_min.min(sq);
            mins[k] = mins[k].min(sq);
        }
        total += row_min;
    }
    total + mins[..s].iter().sum::<f32>()
}

/// `Σ_{p∈from} min_{q∈to} ‖p−q‖²`, the norms of `to` recomputed per row (no scratch).
fn nearest_sum(from: &[f32], to: &[f32], cols: usize) -> f32 {
    from.chunks_exact(cols)
        .map(|p| {
            let pp = dot(p, p);
            to.chunks_exact(cols).map(|q| (pp + dot(q, q) - 2.0 * dot(p, q)).max(0.0)).fold(f32::INFINITY, f32::min)
        })
        .sum()
}

/// The eight dot products `p[r]·q[c]` in one pass, 4 lanes each: 8
/// accumulators and 6 loaded vectors fit the 16 SIMD registers of baseline x86-64.
#[inline(always)]
fn dot_tile(p: [&[f32]; 4], q: [&[f32]; 2]) -> [[f32; 4]; 2] {
    const W: usize = 4;
    let n = q[0].len();
    let mut acc = [[[0.0f32; W]; 4]; 2];
    let chunks = n / W;
    for c in 0..chunks {
        let qs = [&q[0][c * W..(c + 1) * W], &q[1][c * W..(c + 1) * W]];
        for r in 0..4 {
            let ps = &p[r][c * W..(c + 1) * W];
            for (a, qc) in acc.iter_mut().zip(qs) {
                for i in 0..W {
                    a[r][i] += ps[i] * qc[i];
                }
            }
        }
    }
    for i in chunks * W..n {
        for r in 0..4 {
            for (a, qc) in acc.iter_mut().zip(q) {
                a[r][i - chunks * W] += p[r][i] * qc[i];
            }
        }
    }
    acc.map(|rows| rows.map(|l| (l[0] + l[2]) + (l[1] + l[3])))
}

/// Four dot products `p[r]·q` in one pass over `q`, 8 lanes each.
#[inline(always)]
fn dot4(p: [&[f32]; 4], q: &[f32]) -> [f32; 4] {
    const W: usize = 8;
    let mut acc = [[0.0f32; W]; 4];
    let chunks = q.len() / W;
    for c in 0..chunks {
        let qs = &q[c * W..(c + 1) * W];
        for r in 0..4 {
            let ps = &p[r][c * W..(c + 1) * W];
            for i in 0..W {
                acc[r][i] += ps[i] * qs[i];
            }
        }
    }
    let tail = chunks * W;
    for (i, qv) in q[tail..].iter().enumerate() {
        for r in 0..4 {
            acc[r][i] += p[r][tail + i] * qv;
        }
    }
    acc.map(|lanes| ((lanes[0] + lanes[4]) + (lanes[1] + lanes[5])) + ((lanes[2] + lanes[6]) + (lanes[3] + lanes[7])))
}

/// `metric(x, target)` for a target or target set: the distance to the nearest
/// member (for [`Metric::CosSim`], the largest similarity). The runtime and the
/// reference evaluator both call this, member by member in the same order.
pub fn to_target(metric: Metric, x: &[f32], target: &Embeddings<'_>) -> f32 {
    use crate::robustness::{and, or};
    let cols = target.cols as usize;
    let similarity = metric == Metric::CosSim;
    let mut best = if similarity { f32::NEG_INFINITY } else { f32::INFINITY };
    let x_norm = if matches!(metric, Metric::Cos | Metric::CosSim) { norm(x) } else { 0.0 };
    for m in 0..target.members as usize {
        let y = target.member(m);
        let d = match metric {
            Metric::L1 => l1(x, y),
            Metric::L2 => l2(x, y),
            Metric::Cos => 1.0 - cos_sim_normed(x, x_norm, y, target.norms[m]),
            Metric::CosSim => cos_sim_normed(x, x_norm, y, target.norms[m]),
            Metric::Chamfer => chamfer(x, y, cols),
        };
        best = if similarity { or(best, d) } else { and(best, d) };
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive_l2sq(x: &[f32], y: &[f32]) -> f64 {
        x.iter().zip(y).map(|(a, b)| ((*a as f64) - (*b as f64)).powi(2)).sum()
    }

    fn data(n: usize, seed: u32) -> [f32; 97] {
        let mut out = [0.0; 97];
        let mut s = seed;
        for v in out.iter_mut().take(n) {
            s = s.wrapping_mul(1_103_515_245).wrapping_add(12345);
            *v = ((s >> 8) as f32 / (1u32 << 24) as f32) * 2.0 - 1.0;
        }
        out
    }

    #[test]
    fn kernels_match_the_plain_definitions() {
        for n in [0, 1, 7, 16, 17, 33, 97] {
            let (x, y) = (data(n, 1), data(n, 2));
            let (x, y) = (&x[..n], &y[..n]);
            let l1_naive: f64 = x.iter().zip(y).map(|(a, b)| ((*a as f64) - (*b as f64)).abs()).sum();
            assert!((l1(x, y) as f64 - l1_naive).abs() <= 1e-5 * (1.0 + l1_naive), "n = {n}");
            let l2_naive = naive_l2sq(x, y).sqrt();
            assert!((l2(x, y) as f64 - l2_naive).abs() <= 1e-5 * (1.0 + l2_naive), "n = {n}");
            let dot_naive: f64 = x.iter().zip(y).map(|(a, b)| (*a as f64) * (*b as f64)).sum();
            assert!((dot(x, y) as f64 - dot_naive).abs() <= 1e-5 * (1.0 + norm(x) as f64 * norm(y) as f64));
        }
    }

    #[test]
    fn chamfer_matches_the_plain_definition() {
        let side = |from: &[f32], to: &[f32], cols: usize| -> f64 {
            from.chunks(cols).map(|p| to.chunks(cols).map(|q| naive_l2sq(p, q)).fold(f64::INFINITY, f64::min)).sum()
        };
        // Both shapes of the single pass (rows in blocks of four and a remainder),
        // each side the larger, odd widths for the dot-product tails.
        for (cols, na, nb) in [(8, 96, 56), (8, 56, 96), (3, 21, 96), (11, 88, 11), (1, 7, 5)] {
            let (a, b) = (data(na, 3), data(nb, 4));
            let (a, b) = (&a[..na], &b[..nb]);
            let naive = side(a, b, cols) + side(b, a, cols);
            let got = chamfer(a, b, cols);
            assert!((got as f64 - naive).abs() <= 1e-4 * (1.0 + naive), "{cols} {na} {nb}: {got} vs {naive}");
            assert_eq!(got, chamfer(b, a, cols), "symmetric, bit for bit");
        }
    }

    #[cfg(feature = "alloc")]
    #[test]
    #[cfg_attr(miri, ignore = "260 × 260 pairs twice: minutes under the interpreter, and no unsafe code to check")]
    fn chamfer_of_large_sets_takes_the_two_pass_path_and_agrees() {
        extern crate alloc;
        let cols = 2;
        let n = CHAMFER_SINGLE_PASS + 3;
        let a: alloc::vec::Vec<f32> = (0..n * cols).map(|i| ((i * 37) % 101) as f32 / 101.0).collect();
        let b: alloc::vec::Vec<f32> = (0..n * cols).map(|i| ((i * 53) % 97) as f32 / 97.0).collect();
        let side = |from: &[f32], to: &[f32]| -> f64 {
            from.chunks(cols).map(|p| to.chunks(cols).map(|q| naive_l2sq(p, q)).fold(f64::INFINITY, f64::min)).sum()
        };
        let naive = side(&a, &b) + side(&b, &a);
        assert!((chamfer(&a, &b, cols) as f64 - naive).abs() <= 1e-4 * (1.0 + naive));
    }
}
