//! The chamfer kernel in AVX2 with FMA, for x86-64 CPUs without AVX-512F
//! (most desktop and embedded ones before 2022), chosen at run time.
//!
//! The same computation as the AVX-512F kernel (`avx512`) in 8-lane registers:
//! four rows of the larger set meet two patches of the smaller in a 4 × 2
//! tile (8 accumulators, 4 + 2 loaded vectors: 14 of the 16 registers), the
//! eight sums reduced to one register by three rounds of horizontal adds.
//! Measured on this project's machine (which also has AVX-512F) by
//! `cargo bench --bench suite -- chamfer`, which times each kernel it can run.
// The module-level allowance is for the detection macro's expansion (CPUID) and
// the single call of the AVX2 function, explained where it is.
#![allow(unsafe_code)]

use super::Term;
use core::arch::x86_64::{
    __m256, _mm256_add_ps, _mm256_andnot_ps, _mm256_fmadd_ps, _mm256_hadd_ps, _mm256_mul_ps, _mm256_permute2f128_ps,
    _mm256_set1_ps, _mm256_setzero_ps, _mm256_sub_ps,
};

cpufeatures::new!(cpu_avx2_fma, "avx2", "fma");

/// Whether this CPU (and OS, for the ymm state) runs AVX2 and FMA.
pub(super) fn available() -> bool {
    cpu_avx2_fma::get()
}

/// The single-pass chamfer of [`super::chamfer`], as `avx512::chamfer` takes
/// it. `None` when this CPU lacks AVX2 or FMA.
pub(super) fn chamfer(large: &[f32], small: &[f32], cols: usize, norms: &mut [f32], mins: &mut [f32]) -> Option<f32> {
    if !available() {
        return None;
    }
    // SAFETY: `chamfer_avx2` is safe Rust compiled with AVX2 and FMA enabled;
    // calling it only requires that the CPU executes those instructions and the
    // OS preserves the ymm registers, which `available()` has just established
    // (CPUID leaf 1 ECX bit 12, leaf 7 EBX bit 5, and XGETBV), via `cpufeatures`.
    Some(unsafe { chamfer_avx2(large, small, cols, norms, mins) })
}

/// `sum_lanes(x, ys[t], term)` for four vectors in one pass over `x`, bit for
/// bit as `avx512::sums4`: each target's 16 lanes of [`super::LANES`] live in
/// two registers, updated with separate multiplies and adds in the same order.
/// `None` when this CPU lacks AVX2.
pub(super) fn sums4(x: &[f32], ys: [&[f32]; 4], term: Term) -> Option<[f32; 4]> {
    if !available() {
        return None;
    }
    // SAFETY: as in `chamfer`: `available()` has just checked the CPU and OS.
    Some(unsafe { sums4_avx2(x, ys, term) })
}

#[target_feature(enable = "avx2,fma")]
fn sums4_avx2(x: &[f32], ys: [&[f32]; 4], term: Term) -> [f32; 4] {
    let n = ys.iter().fold(x.len(), |n, y| n.min(y.len()));
    let xc = x[..n].as_chunks::<16>().0;
    let yc = ys.map(|y| y[..n].as_chunks::<16>().0);
    let chunks = yc.iter().fold(xc.len(), |m, c| m.min(c.len()));
    // acc[t][h]: target t's lanes 8h..8h + 8.
    let mut acc = [[_mm256_setzero_ps(); 2]; 4];
    for i in 0..chunks {
        let a: [__m256; 2] = bytemuck::cast(xc[i]);
        for t in 0..4 {
            let b: [__m256; 2] = bytemuck::cast(yc[t][i]);
            for h in 0..2 {
                acc[t][h] = _mm256_add_ps(acc[t][h], of(term, a[h], b[h]));
            }
        }
    }
    // The tail, zero-padded: lanes past it add term(0, 0) = +0, which leaves
    // them unchanged (a lane that starts at +0 never becomes −0).
    let k = 16 * chunks;
    if k < n {
        let a: [__m256; 2] = bytemuck::cast(super::first_padded::<16>(&x[k..n]));
        for t in 0..4 {
            let b: [__m256; 2] = bytemuck::cast(super::first_padded::<16>(&ys[t][k..n]));
            for h in 0..2 {
                acc[t][h] = _mm256_add_ps(acc[t][h], of(term, a[h], b[h]));
            }
        }
    }
    acc.map(|v| super::reduce_lanes(bytemuck::cast(v)))
}

/// The term on 8 lanes, with the scalar operations of [`Term::of`].
#[target_feature(enable = "avx2,fma")]
#[inline]
fn of(term: Term, a: __m256, b: __m256) -> __m256 {
    match term {
        // Clearing the sign bit is `f32::abs`.
        Term::AbsDiff => _mm256_andnot_ps(_mm256_set1_ps(-0.0), _mm256_sub_ps(a, b)),
        Term::SqDiff => {
            let d = _mm256_sub_ps(a, b);
            _mm256_mul_ps(d, d)
        }
        Term::Product => _mm256_mul_ps(a, b),
    }
}

#[target_feature(enable = "avx2,fma")]
fn chamfer_avx2(large: &[f32], small: &[f32], cols: usize, norms: &mut [f32], mins: &mut [f32]) -> f32 {
    let s = small.len() / cols;
    let l = large.len() / cols;
    let (norms, mins) = (&mut norms[..s], &mut mins[..s]);
    let patch = |k: usize| &small[k * cols..(k + 1) * cols];
    for first in (0..s).step_by(4) {
        let four = row_norms(core::array::from_fn(|r| patch((first + r).min(s - 1))));
        for (n, v) in norms[first..].iter_mut().zip(four) {
            *n = v;
        }
    }
    mins.fill(f32::INFINITY);
    let mut total = 0.0f32;
    for first in (0..l).step_by(4) {
        // Past the end of the set, the group repeats its last row: the repeats
        // change no column minimum, and their row minima are not added.
        let rows: [&[f32]; 4] = core::array::from_fn(|r| {
            let i = (first + r).min(l - 1);
            &large[i * cols..(i + 1) * cols]
        });
        let real = (l - first).min(4);
        let pp = row_norms(rows);
        let mut row_min = [f32::INFINITY; 4];
        for c0 in (0..s).step_by(2) {
            let c1 = (c0 + 1).min(s - 1);
            let d = dots_4x2(rows, [patch(c0), patch(c1)]);
            for r in 0..4 {
                for (c, k) in [c0, c1].into_iter().enumerate() {
                    let sq = (pp[r] + norms[k] - 2.0 * d[2 * r + c]).max(0.0);
                    row_min[r] = row_min[r].min(sq);
                    mins[k] = mins[k].min(sq);
                }
            }
        }
        total += row_min[..real].iter().sum::<f32>();
    }
    total + mins.iter().sum::<f32>()
}

/// `‖rows[r]‖²` for four rows, from two tiles (their diagonals).
#[target_feature(enable = "avx2,fma")]
#[inline]
fn row_norms(rows: [&[f32]; 4]) -> [f32; 4] {
    let a = dots_4x2(rows, [rows[0], rows[1]]);
    let b = dots_4x2(rows, [rows[2], rows[3]]);
    // Lane 2r + c holds rows[r]·q[c]: the diagonal is at (0,0), (1,1), (2,0), (3,1).
    [a[0], a[3], b[4], b[7]]
}

/// The 8 dot products `p[r]·q[c]`, in lane `2r + c`.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn dots_4x2(p: [&[f32]; 4], q: [&[f32]; 2]) -> [f32; 8] {
    let mut acc = [_mm256_setzero_ps(); 8];
    let (pc, qc) = (p.map(|row| row.as_chunks::<8>().0), q.map(|row| row.as_chunks::<8>().0));
    let n = pc.iter().chain(&qc).map(|c| c.len()).min().unwrap_or(0);
    for i in 0..n {
        let a: [__m256; 4] =
            [bytemuck::cast(pc[0][i]), bytemuck::cast(pc[1][i]), bytemuck::cast(pc[2][i]), bytemuck::cast(pc[3][i])];
        let b: [__m256; 2] = [bytemuck::cast(qc[0][i]), bytemuck::cast(qc[1][i])];
        for r in 0..4 {
            for c in 0..2 {
                acc[2 * r + c] = _mm256_fmadd_ps(a[r], b[c], acc[2 * r + c]);
            }
        }
    }
    let k = 8 * n;
    if k < q[0].len() {
        let a = [load(&p[0][k..]), load(&p[1][k..]), load(&p[2][k..]), load(&p[3][k..])];
        let b = [load(&q[0][k..]), load(&q[1][k..])];
        for r in 0..4 {
            for c in 0..2 {
                acc[2 * r + c] = _mm256_fmadd_ps(a[r], b[c], acc[2 * r + c]);
            }
        }
    }
    bytemuck::cast(sum_each(acc))
}

/// Lane `j` of the result is the sum of the 8 lanes of `v[j]`: horizontal adds
/// pair the registers up within 128-bit halves, then the halves are added.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn sum_each(v: [__m256; 8]) -> __m256 {
    let t = [
        _mm256_hadd_ps(v[0], v[1]),
        _mm256_hadd_ps(v[2], v[3]),
        _mm256_hadd_ps(v[4], v[5]),
        _mm256_hadd_ps(v[6], v[7]),
    ];
    // u[0] = [v0, v1, v2, v3 | v0, v1, v2, v3] (low-half sums | high-half sums).
    let u = [_mm256_hadd_ps(t[0], t[1]), _mm256_hadd_ps(t[2], t[3])];
    _mm256_add_ps(_mm256_permute2f128_ps::<0x20>(u[0], u[1]), _mm256_permute2f128_ps::<0x31>(u[0], u[1]))
}

/// The first 8 floats of `x` (zero-padded when it is shorter) as a register.
#[target_feature(enable = "avx2,fma")]
#[inline]
fn load(x: &[f32]) -> __m256 {
    bytemuck::cast(super::first_padded::<8>(x))
}
