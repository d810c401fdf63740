//! Distance kernels shared by the runtime and the compiler's reference evaluator.
//!
//! Both sides call exactly these functions, so their results are bitwise equal.
//! All kernels take finite inputs; they may overflow to `inf` for huge values,
//! and the monitor rejects a frame whose distance comes out NaN.

mod metric;
mod target;
pub use metric::Metric;
pub(crate) use target::to_targets_with;
pub use target::{Embeddings, to_target, to_targets};

#[cfg(all(target_arch = "x86_64", not(miri)))]
mod avx2;
#[cfg(all(target_arch = "x86_64", not(miri)))]
mod avx512;
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
mod sse2;

/// Lanes of the accumulators: independent partial sums that the compiler keeps
/// in SIMD registers. The lanes are added in a fixed order at the end, so a
/// kernel gives the same bits on every call (and in the reference evaluator),
/// though not the bits of a left-to-right sum.
///
/// Lane `j` accumulates the terms of elements `j, j + 16, j + 32, …` in order;
/// then lanes `j` and `j + 8` are added, then `j` and `j + 4`, then `j` and
/// `j + 2`, then lanes 0 and 1. Every implementation of a kernel (portable, SSE2,
/// AVX-512F over several targets) follows exactly this order, so all of them
/// give the same bits — which the table's stored target norms rely on.
pub(crate) const LANES: usize = 16;

/// The term a kernel sums: `|x − y|`, `(x − y)²` or `x·y`.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Term {
    AbsDiff,
    SqDiff,
    Product,
}

impl Term {
    #[inline(always)]
    fn of(self, a: f32, b: f32) -> f32 {
        match self {
            Term::AbsDiff => (a - b).abs(),
            Term::SqDiff => (a - b) * (a - b),
            Term::Product => a * b,
        }
    }
}

/// `Σ term(xᵢ, yᵢ)` in [`LANES`] lanes, in the order [`LANES`] describes.
#[inline(always)]
fn sum_lanes(x: &[f32], y: &[f32], term: Term) -> f32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        sse2::sum_lanes(x, y, term)
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        portable_sum_lanes(x, y, term)
    }
}

/// [`sum_lanes`] in plain Rust, four lanes per array so the compiler maps each
/// to a SIMD register.
#[cfg_attr(all(target_arch = "x86_64", target_feature = "sse2"), allow(dead_code))]
#[inline(always)]
fn portable_sum_lanes(x: &[f32], y: &[f32], term: Term) -> f32 {
    let n = x.len().min(y.len());
    let (xc, xr) = x[..n].as_chunks::<LANES>();
    let (yc, yr) = y[..n].as_chunks::<LANES>();
    let mut acc = [[0.0f32; 4]; 4];
    for (a, b) in xc.iter().zip(yc) {
        for (k, lanes) in acc.iter_mut().enumerate() {
            for (i, lane) in lanes.iter_mut().enumerate() {
                *lane += term.of(a[4 * k + i], b[4 * k + i]);
            }
        }
    }
    let mut tail = [[0.0f32; 4]; 4];
    for (j, (a, b)) in xr.iter().zip(yr).enumerate() {
        tail[j / 4][j % 4] = term.of(*a, *b);
    }
    for (lanes, extra) in acc.iter_mut().zip(tail) {
        for (lane, e) in lanes.iter_mut().zip(extra) {
            *lane += e; // + 0.0 for lanes past the tail: exact, as a lane is never −0.
        }
    }
    reduce_lanes(acc)
}

/// Adds the 16 lanes (as four groups of four) in the order of [`LANES`].
/// Kept out of line: inlined, it leads the vectoriser to shuffle the loop's
/// lanes into the order of the additions here (2.5× slower, measured).
#[inline(never)]
pub(crate) fn reduce_lanes(v: [[f32; 4]; 4]) -> f32 {
    let add = |a: [f32; 4], b: [f32; 4]| [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]];
    let s = add(add(v[0], v[2]), add(v[1], v[3]));
    (s[0] + s[2]) + (s[1] + s[3])
}

/// The correctly rounded square root: one `sqrtss` on x86-64 (libm's portable
/// version took 5 % of a 16-target frame, measured with `perf`), libm's
/// elsewhere — the same bits, as IEEE 754 fixes the square root exactly.
#[inline]
fn sqrt(x: f32) -> f32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        sse2::sqrt(x)
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        libm::sqrtf(x)
    }
}

/// The first `N` floats of `x`, zero-padded when it is shorter: how the SIMD
/// kernels load a register's worth (a whole chunk, or the tail).
#[cfg_attr(not(all(target_arch = "x86_64", not(miri))), allow(dead_code))]
#[inline(always)]
fn first_padded<const N: usize>(x: &[f32]) -> [f32; N] {
    match x.first_chunk::<N>() {
        Some(chunk) => *chunk,
        None => {
            let mut padded = [0.0f32; N];
            padded[..x.len()].copy_from_slice(x);
            padded
        }
    }
}

/// Sum of absolute differences, `Σ |xᵢ − yᵢ|`.
///
/// ```
/// assert_eq!(etl_runtime::distance::l1(&[1.0, 2.0], &[0.0, 4.0]), 3.0);
/// ```
pub fn l1(x: &[f32], y: &[f32]) -> f32 {
    sum_lanes(x, y, Term::AbsDiff)
}

/// Squared Euclidean distance, `Σ (xᵢ − yᵢ)²`.
pub fn l2_squared(x: &[f32], y: &[f32]) -> f32 {
    sum_lanes(x, y, Term::SqDiff)
}

/// Euclidean distance, `sqrt(Σ (xᵢ − yᵢ)²)`.
///
/// ```
/// assert_eq!(etl_runtime::distance::l2(&[0.0, 0.0], &[3.0, 4.0]), 5.0);
/// ```
pub fn l2(x: &[f32], y: &[f32]) -> f32 {
    sqrt(l2_squared(x, y))
}

/// The dot product `Σ xᵢ yᵢ`.
pub fn dot(x: &[f32], y: &[f32]) -> f32 {
    sum_lanes(x, y, Term::Product)
}

/// Euclidean norm of one vector. The compiler stores each target row's norm in
/// the table with this function, and the loader checks it bit for bit.
pub fn norm(x: &[f32]) -> f32 {
    sqrt(dot(x, x))
}

/// How far the norm of a frame's `normalized` input may be from 1.
pub const NORM_TOLERANCE: f32 = 1e-3;

/// Whether `x` has norm 1 within [`NORM_TOLERANCE`]: the check
/// for inputs declared `normalized`.
pub fn is_unit(x: &[f32]) -> bool {
    (norm(x) - 1.0).abs() <= NORM_TOLERANCE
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
    cos_from_dot(dot(x, y), x_norm, y_norm)
}

/// `x·y / (‖x‖ ‖y‖)` from the three, clamped; 0 when a norm is 0.
#[inline]
fn cos_from_dot(dot: f32, x_norm: f32, y_norm: f32) -> f32 {
    let denom = x_norm * y_norm;
    if !(denom.is_finite() && dot.is_finite()) {
        // The norms or the dot product overflowed (or a value is NaN): the
        // cosine is not known, and NaN says so (the monitor refuses the
        // frame) where `dot / inf` would claim 0.
        return f32::NAN;
    }
    if denom == 0.0 {
        return 0.0;
    }
    (dot / denom).clamp(-1.0, 1.0)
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
/// On x86-64 CPUs with AVX-512F (detected at run time, once) the single pass
/// runs in 16-lane registers with fused multiply-adds, 4 rows × 4 patches at a
/// time: about 7× the portable kernel (docs/PERFORMANCE.md). Its sums round
/// differently, so the last bits of a chamfer distance depend on the CPU; on
/// one machine the runtime and the reference evaluator still agree bit for bit,
/// since both call this function.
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
    if !(rows_bounded(a, cols) && rows_bounded(b, cols)) {
        // ‖p‖² + ‖q‖² − 2p·q could overflow, and inf − inf is a NaN that the
        // clamp at 0 would turn into a distance of 0: no distance instead.
        return f32::NAN;
    }
    // The formula is symmetric: let `small` be the set whose minima fit the stack.
    let (large, small) = if b.len() <= a.len() { (a, b) } else { (b, a) };
    let s = small.len() / cols;
    if s > CHAMFER_SINGLE_PASS {
        return nearest_sum(a, b, cols) + nearest_sum(b, a, cols);
    }
    let mut norms = [0.0f32; CHAMFER_SINGLE_PASS];
    let mut mins = [f32::INFINITY; CHAMFER_SINGLE_PASS];
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    if let Some(sum) = avx512::chamfer(large, small, cols, &mut norms, &mut mins) {
        return sum;
    }
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    if let Some(sum) = avx2::chamfer(large, small, cols, &mut norms, &mut mins) {
        return sum;
    }
    single_pass(large, small, cols, &mut norms, &mut mins)
}

/// Whether every row's squared norm is at most `f32::MAX / 8`, so that no sum
/// of [`chamfer`] (`‖p‖² + ‖q‖² − 2p·q`, at most 4 × the larger) can overflow.
/// One pass over each set: a small share of the `rows × rows` pairs'
/// work. NaN fails the comparison.
fn rows_bounded(set: &[f32], cols: usize) -> bool {
    set.chunks(cols).all(|row| dot(row, row) <= f32::MAX / 8.0)
}

/// Four dot products `x·ys[t]` through one named kernel — `"avx512"` or
/// `"avx2"` (four targets per pass), `"single"` (one at a time, as the
/// reference evaluator) — for the benchmark suite; `None` when this CPU cannot
/// run it. All give the same bits.
#[doc(hidden)]
pub fn dots4_kernel(kernel: &str, x: &[f32], ys: [&[f32]; 4]) -> Option<[f32; 4]> {
    match kernel {
        #[cfg(all(target_arch = "x86_64", not(miri)))]
        "avx512" => avx512::sums4(x, ys, Term::Product),
        #[cfg(all(target_arch = "x86_64", not(miri)))]
        "avx2" => avx2::sums4(x, ys, Term::Product),
        "single" => Some(ys.map(|y| dot(x, y))),
        _ => None,
    }
}

/// [`chamfer`] through one named kernel — `"avx512"`, `"avx2"` or
/// `"portable"` — instead of the best this CPU has; `None` when this CPU cannot
/// run it or the sets take the two-pass path. For the benchmark suite, which
/// times each kernel the machine runs.
#[doc(hidden)]
pub fn chamfer_kernel(kernel: &str, a: &[f32], b: &[f32], cols: usize) -> Option<f32> {
    let (large, small) = if b.len() <= a.len() { (a, b) } else { (b, a) };
    if cols == 0 || small.is_empty() || small.len() / cols > CHAMFER_SINGLE_PASS {
        return None;
    }
    let mut norms = [0.0f32; CHAMFER_SINGLE_PASS];
    let mut mins = [f32::INFINITY; CHAMFER_SINGLE_PASS];
    match kernel {
        #[cfg(all(target_arch = "x86_64", not(miri)))]
        "avx512" => avx512::chamfer(large, small, cols, &mut norms, &mut mins),
        #[cfg(all(target_arch = "x86_64", not(miri)))]
        "avx2" => avx2::chamfer(large, small, cols, &mut norms, &mut mins),
        "portable" => Some(single_pass(large, small, cols, &mut norms, &mut mins)),
        _ => None,
    }
}

/// The portable single pass of [`chamfer`]: `small` has at most `norms.len()`
/// patches, `large` at least as many as `small`.
fn single_pass(large: &[f32], small: &[f32], cols: usize, norms: &mut [f32], mins: &mut [f32]) -> f32 {
    let s = small.len() / cols;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn naive_l2sq(x: &[f32], y: &[f32]) -> f64 {
        x.iter().zip(y).map(|(a, b)| ((*a as f64) - (*b as f64)).powi(2)).sum()
    }

    pub(super) fn data(n: usize, seed: u32) -> [f32; 97] {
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

    /// The order [`LANES`] states, written the plainest way: the bits every
    /// implementation must give (the table's stored norms depend on them).
    fn lanes_in_stated_order(x: &[f32], y: &[f32], term: Term) -> f32 {
        let mut acc = [0.0f32; LANES];
        for (j, (a, b)) in x.iter().zip(y).enumerate() {
            acc[j % LANES] += term.of(*a, *b);
        }
        let mut width = LANES;
        while width > 1 {
            width /= 2;
            for i in 0..width {
                acc[i] += acc[i + width];
            }
        }
        acc[0]
    }

    #[test]
    fn the_square_root_is_libms_bit_for_bit() {
        let step = if cfg!(miri) { 16_777_259 } else { 65_537 }; // a few hundred values under the interpreter
        for bits in (0..u32::MAX).step_by(step).chain([0, 0x8000_0000, 0x7f80_0000, 0xff80_0000, 0x7fc0_0000, 1]) {
            let x = f32::from_bits(bits);
            let (got, want) = (sqrt(x), libm::sqrtf(x));
            assert!(
                got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
                "sqrt({x:e}): {got:e} vs {want:e}"
            );
        }
    }

    #[test]
    fn every_kernel_sums_in_the_stated_order_bit_for_bit() {
        for n in [0, 1, 3, 4, 15, 16, 17, 31, 32, 33, 64, 97] {
            let (x, y) = (data(n, 5), data(n, 6));
            let (x, y) = (&x[..n], &y[..n]);
            for term in [Term::AbsDiff, Term::SqDiff, Term::Product] {
                let want = lanes_in_stated_order(x, y, term).to_bits();
                assert_eq!(sum_lanes(x, y, term).to_bits(), want, "n = {n}, {term:?}");
                assert_eq!(portable_sum_lanes(x, y, term).to_bits(), want, "portable, n = {n}, {term:?}");
            }
        }
    }

    /// Both four-target kernels, where this CPU runs them, give each target's
    /// bits of the one-target kernel (the table's norms and the reference
    /// evaluator's values depend on it).
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    #[test]
    fn four_target_kernels_give_the_one_target_bits() {
        type Kernel = fn(&[f32], [&[f32]; 4], Term) -> Option<[f32; 4]>;
        let kernels: [(&str, bool, Kernel); 2] =
            [("AVX-512F", avx512::available(), avx512::sums4), ("AVX2", avx2::available(), avx2::sums4)];
        for n in [0, 1, 7, 8, 9, 15, 16, 17, 33, 64, 97] {
            let x = data(n, 40);
            let ys: [[f32; 97]; 4] = core::array::from_fn(|t| data(n, 41 + t as u32));
            let ys4 = [&ys[0][..n], &ys[1][..n], &ys[2][..n], &ys[3][..n]];
            for term in [Term::AbsDiff, Term::SqDiff, Term::Product] {
                let want = ys4.map(|y| sum_lanes(&x[..n], y, term).to_bits());
                for (name, available, kernel) in kernels {
                    if available {
                        let got = kernel(&x[..n], ys4, term).unwrap().map(f32::to_bits);
                        assert_eq!(got, want, "{name}, n = {n}, {term:?}");
                    }
                }
            }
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

    /// The SIMD kernels (AVX-512F, AVX2 + FMA), where this CPU has them,
    /// against the portable one and the plain definition, on shapes that
    /// exercise every remainder: widths around multiples of 8 and 16, row counts
    /// around multiples of 2, 4 and 16, a single patch on either side.
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    #[test]
    fn simd_chamfer_kernels_agree_with_the_portable_kernel() {
        type Kernel = fn(&[f32], &[f32], usize, &mut [f32], &mut [f32]) -> Option<f32>;
        let kernels: [(&str, bool, Kernel); 2] =
            [("AVX-512F", avx512::available(), avx512::chamfer), ("AVX2", avx2::available(), avx2::chamfer)];
        let side = |from: &[f32], to: &[f32], cols: usize| -> f64 {
            from.chunks(cols).map(|p| to.chunks(cols).map(|q| naive_l2sq(p, q)).fold(f64::INFINITY, f64::min)).sum()
        };
        let mut seed = 10;
        for cols in [1, 3, 7, 8, 9, 15, 16, 17, 31, 33] {
            for (l, s) in [(1, 1), (2, 1), (5, 3), (16, 4), (17, 5), (33, 16), (21, 20), (7, 7)] {
                let (mut a, mut b) = ([0.0f32; 33 * 33], [0.0f32; 33 * 33]);
                for (dst, n) in [(&mut a, l), (&mut b, s)] {
                    for chunk in dst[..n * cols].chunks_mut(97) {
                        seed += 1;
                        chunk.copy_from_slice(&data(chunk.len(), seed)[..chunk.len()]);
                    }
                }
                let (large, small) = (&a[..l * cols], &b[..s * cols]);
                let (mut norms, mut mins) = ([0.0f32; 33], [f32::INFINITY; 33]);
                let portable = single_pass(large, small, cols, &mut norms, &mut mins);
                let naive = side(large, small, cols) + side(small, large, cols);
                for (name, available, kernel) in kernels {
                    if !available {
                        continue; // this CPU cannot run it; the others are still compared
                    }
                    let (mut norms, mut mins) = ([0.0f32; 33], [f32::INFINITY; 33]);
                    let fast = kernel(large, small, cols, &mut norms, &mut mins).unwrap();
                    let what =
                        format_args!("{name}, cols {cols}, {l} × {s}: {fast} vs portable {portable}, plain {naive}");
                    assert!((fast as f64 - naive).abs() <= 1e-4 * (1.0 + naive), "{what}");
                    assert!((fast - portable).abs() <= 1e-4 * (1.0 + portable), "{what}");
                }
                if avx512::available() {
                    let (mut norms, mut mins) = ([0.0f32; 33], [f32::INFINITY; 33]);
                    let fast = avx512::chamfer(large, small, cols, &mut norms, &mut mins);
                    assert_eq!(fast, Some(chamfer(large, small, cols)), "chamfer takes the AVX-512F path first");
                }
            }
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
