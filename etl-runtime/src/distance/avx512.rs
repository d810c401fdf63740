//! The chamfer kernel in AVX-512F, chosen at run time on x86-64 CPUs that have it.
//!
//! Why this exists: the portable kernel reaches 7.5 % of a tuned `sgemm` on the
//! same shape (`cargo bench --bench suite`, docs/PERFORMANCE.md), because the
//! crate is built for baseline x86-64 — four lanes and no fused multiply-add.
//! Sixteen lanes with FMA are the difference, and they need a function compiled
//! with `#[target_feature(enable = "avx512f")]`, which can only be called after
//! checking the CPU. That call is this file's `unsafe`, in [`chamfer`] and
//! [`sums4`] below; the runtime has six such calls in all, each a
//! `#[target_feature]` function called after the check that makes it sound
//! (two here, two in `avx2.rs`, two in `sse2.rs`), and no other `unsafe`.
//!
//! Everything else is safe code: the intrinsics used take and return registers
//! (safe inside a function with the feature enabled), and vectors are loaded
//! from `&[f32; 16]` by value through `bytemuck` (a checked, safe cast).
//!
//! The shape of the computation is that of the portable kernel — every norm
//! once, every pair's dot product once, row and column minima in the same pass —
//! but four rows of the larger set meet four patches of the smaller in a 4 × 4
//! tile of 16-lane accumulators (16 registers, and 8 loaded vectors per 16
//! FMAs), reduced to one register of 16 dot products by a transposing tree
//! ([`sum_each`]). The larger set is walked in chunks of 16 rows, which stay in
//! the L1 cache while the smaller set streams past them.
// The module-level allowance is for the detection macro's expansion (CPUID) and
// the single call of the AVX-512F function; each is explained where it is.
#![allow(unsafe_code)]

use super::Term;
use core::arch::x86_64::{
    __m128, __m512, __m512i, _mm512_abs_ps, _mm512_add_ps, _mm512_broadcast_f32x4, _mm512_castps512_ps128,
    _mm512_fmadd_ps, _mm512_fnmadd_ps, _mm512_max_ps, _mm512_min_ps, _mm512_mul_ps, _mm512_permute_ps,
    _mm512_permutex2var_ps, _mm512_permutexvar_ps, _mm512_set1_ps, _mm512_setzero_ps, _mm512_shuffle_f32x4,
    _mm512_sub_ps,
};

cpufeatures::new!(cpu_avx512f, "avx512f");

/// Whether this CPU (and its operating system, which must save the wider
/// registers) runs AVX-512F. Detected with CPUID once, then cached.
pub(super) fn available() -> bool {
    cpu_avx512f::get()
}

/// Rows of the larger set that one chunk keeps in the L1 cache.
const CHUNK: usize = 16;

/// The single-pass chamfer of [`super::chamfer`]: `large` and `small` are patch
/// sets of `cols` floats each, `small` has at most `norms.len()` patches and
/// `large` at least one. `None` when this CPU lacks AVX-512F.
pub(super) fn chamfer(large: &[f32], small: &[f32], cols: usize, norms: &mut [f32], mins: &mut [f32]) -> Option<f32> {
    if !available() {
        return None;
    }
    // SAFETY: `chamfer_avx512` is safe Rust compiled with AVX-512F enabled; the
    // only requirement for calling it is that the CPU executes AVX-512F
    // instructions and the OS preserves the zmm registers, which `available()`
    // has just established through CPUID (leaf 7, EBX bit 16) and XGETBV (the
    // XCR0 bits for opmask and zmm state), via the `cpufeatures` crate.
    Some(unsafe { chamfer_avx512(large, small, cols, norms, mins) })
}

/// `sum_lanes(x, ys[t], term)` for four vectors `ys[t]` in one pass over `x`,
/// bit for bit: one register per target holds the 16 lanes of
/// [`super::LANES`], updated with the same operations in the same order (no
/// fused multiply-add), and reduced in the same order. `None` when this CPU
/// lacks AVX-512F.
///
/// A single sum is bound by the latency of its additions (one register, one
/// chain); four targets give four independent chains, which is where the gain
/// is: the frame is loaded once for the four and the adds overlap.
pub(super) fn sums4(x: &[f32], ys: [&[f32]; 4], term: Term) -> Option<[f32; 4]> {
    if !available() {
        return None;
    }
    // SAFETY: as in `chamfer`: `available()` has just checked the CPU and OS.
    Some(unsafe { sums4_avx512(x, ys, term) })
}

#[target_feature(enable = "avx512f")]
fn sums4_avx512(x: &[f32], ys: [&[f32]; 4], term: Term) -> [f32; 4] {
    let n = ys.iter().fold(x.len(), |n, y| n.min(y.len()));
    let xc = x[..n].as_chunks::<16>().0;
    let yc = ys.map(|y| y[..n].as_chunks::<16>().0);
    let chunks = yc.iter().fold(xc.len(), |m, c| m.min(c.len()));
    let mut acc = [_mm512_setzero_ps(); 4];
    for i in 0..chunks {
        let a: __m512 = bytemuck::cast(xc[i]);
        for t in 0..4 {
            acc[t] = _mm512_add_ps(acc[t], of(term, a, bytemuck::cast(yc[t][i])));
        }
    }
    // The tail, zero-padded: the lanes past it add term(0, 0) = +0, which
    // leaves them unchanged (a lane that starts at +0 never becomes −0).
    let k = 16 * chunks;
    if k < n {
        let a = load(&x[k..n]);
        for t in 0..4 {
            acc[t] = _mm512_add_ps(acc[t], of(term, a, load(&ys[t][k..n])));
        }
    }
    acc.map(|v| super::reduce_lanes(bytemuck::cast(v)))
}

/// The term on 16 lanes, with the scalar operations of [`Term::of`].
#[target_feature(enable = "avx512f")]
#[inline]
fn of(term: Term, a: __m512, b: __m512) -> __m512 {
    match term {
        Term::AbsDiff => _mm512_abs_ps(_mm512_sub_ps(a, b)),
        Term::SqDiff => {
            let d = _mm512_sub_ps(a, b);
            _mm512_mul_ps(d, d)
        }
        Term::Product => _mm512_mul_ps(a, b),
    }
}

#[target_feature(enable = "avx512f")]
fn chamfer_avx512(large: &[f32], small: &[f32], cols: usize, norms: &mut [f32], mins: &mut [f32]) -> f32 {
    let s = small.len() / cols;
    let l = large.len() / cols;
    let (norms, mins) = (&mut norms[..s], &mut mins[..s]);
    for (k, n) in norms.iter_mut().enumerate() {
        *n = self_dot(&small[k * cols..(k + 1) * cols]);
    }
    mins.fill(f32::INFINITY);
    let patch = |k: usize| &small[k * cols..(k + 1) * cols];
    let mut total = 0.0f32;
    let mut start = 0;
    while start < l {
        let n = CHUNK.min(l - start);
        // Past the end of the set, a chunk repeats its last row: the repeats
        // change no column minimum, and their row minima are not added.
        let rows: [&[f32]; CHUNK] = core::array::from_fn(|i| {
            let r = start + i.min(n - 1);
            &large[r * cols..(r + 1) * cols]
        });
        let groups = n.div_ceil(4);
        let mut row_norms = [_mm512_setzero_ps(); CHUNK / 4];
        let mut row_mins = [_mm512_set1_ps(f32::INFINITY); CHUNK / 4];
        for g in 0..groups {
            let pp = [
                self_dot(rows[4 * g]),
                self_dot(rows[4 * g + 1]),
                self_dot(rows[4 * g + 2]),
                self_dot(rows[4 * g + 3]),
            ];
            // Lane 4r + c holds row r's norm.
            row_norms[g] =
                _mm512_permutexvar_ps(lanes_i32([0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3]), widen(pp));
        }
        for first in (0..s).step_by(4) {
            // Past the end of the smaller set, the group repeats its last patch.
            let idx = [first, (first + 1).min(s - 1), (first + 2).min(s - 1), (first + 3).min(s - 1)];
            let q = [patch(idx[0]), patch(idx[1]), patch(idx[2]), patch(idx[3])];
            // Lane 4r + c holds patch c's norm.
            let qq = _mm512_broadcast_f32x4(bytemuck::cast::<[f32; 4], __m128>(idx.map(|k| norms[k])));
            let mut col_min = _mm512_set1_ps(f32::INFINITY);
            for g in 0..groups {
                let p = [rows[4 * g], rows[4 * g + 1], rows[4 * g + 2], rows[4 * g + 3]];
                let dots = dots_4x4(p, q);
                // ‖a‖² + ‖b‖² − 2 a·b, clamped at 0 (rounding can take it below).
                let sq = _mm512_max_ps(
                    _mm512_fnmadd_ps(_mm512_set1_ps(2.0), dots, _mm512_add_ps(row_norms[g], qq)),
                    _mm512_setzero_ps(),
                );
                row_mins[g] = _mm512_min_ps(row_mins[g], sq);
                col_min = _mm512_min_ps(col_min, sq);
            }
            // Minimum over the four rows of each group: across the 128-bit lanes.
            let m = _mm512_min_ps(col_min, _mm512_shuffle_f32x4::<0b01_00_11_10>(col_min, col_min));
            let m = _mm512_min_ps(m, _mm512_shuffle_f32x4::<0b10_11_00_01>(m, m));
            let m: [f32; 4] = bytemuck::cast(_mm512_castps512_ps128(m));
            for c in 0..4 {
                if first + c < s {
                    mins[first + c] = mins[first + c].min(m[c]);
                }
            }
        }
        for (g, row_min) in row_mins.iter().enumerate().take(groups) {
            // Minimum over the four patch lanes of each row: within 128-bit lanes.
            let m = _mm512_min_ps(*row_min, _mm512_permute_ps::<0b10_11_00_01>(*row_min));
            let m = _mm512_min_ps(m, _mm512_permute_ps::<0b01_00_11_10>(m));
            let m: [f32; 16] = bytemuck::cast(m);
            for r in 0..4 {
                if 4 * g + r < n {
                    total += m[4 * r];
                }
            }
        }
        start += n;
    }
    total + mins.iter().sum::<f32>()
}

/// The 16 dot products `p[r]·q[c]`, in lane `4r + c`.
#[target_feature(enable = "avx512f")]
#[inline]
fn dots_4x4(p: [&[f32]; 4], q: [&[f32]; 4]) -> __m512 {
    let mut acc = [_mm512_setzero_ps(); 16];
    // Whole 16-float chunks; the common length lets the compiler drop the
    // bounds checks in the loop.
    let (pc, qc) = (p.map(|row| row.as_chunks::<16>().0), q.map(|row| row.as_chunks::<16>().0));
    let n = pc.iter().chain(&qc).map(|c| c.len()).min().unwrap_or(0);
    for i in 0..n {
        let a: [__m512; 4] =
            [bytemuck::cast(pc[0][i]), bytemuck::cast(pc[1][i]), bytemuck::cast(pc[2][i]), bytemuck::cast(pc[3][i])];
        let b: [__m512; 4] =
            [bytemuck::cast(qc[0][i]), bytemuck::cast(qc[1][i]), bytemuck::cast(qc[2][i]), bytemuck::cast(qc[3][i])];
        for r in 0..4 {
            for c in 0..4 {
                acc[4 * r + c] = _mm512_fmadd_ps(a[r], b[c], acc[4 * r + c]);
            }
        }
    }
    let k = 16 * n;
    if k < q[0].len() {
        let a = [load(&p[0][k..]), load(&p[1][k..]), load(&p[2][k..]), load(&p[3][k..])];
        let b = [load(&q[0][k..]), load(&q[1][k..]), load(&q[2][k..]), load(&q[3][k..])];
        for r in 0..4 {
            for c in 0..4 {
                acc[4 * r + c] = _mm512_fmadd_ps(a[r], b[c], acc[4 * r + c]);
            }
        }
    }
    sum_each(acc)
}

/// `x·x` in 16 lanes.
#[target_feature(enable = "avx512f")]
#[inline]
fn self_dot(x: &[f32]) -> f32 {
    let mut acc = _mm512_setzero_ps();
    let mut k = 0;
    while k < x.len() {
        let v = load(&x[k..]);
        acc = _mm512_fmadd_ps(v, v, acc);
        k += 16;
    }
    let lanes: [f32; 16] = bytemuck::cast(acc);
    pairwise(lanes)
}

/// Lane `j` of the result is the sum of the 16 lanes of `v[j]`.
///
/// A tree of 15 steps, each adding the even and odd lanes of two registers side
/// by side (two permutes and an add), instead of 16 separate horizontal sums.
#[target_feature(enable = "avx512f")]
#[inline]
fn sum_each(v: [__m512; 16]) -> __m512 {
    let even = lanes_i32([0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30]);
    let odd = lanes_i32([1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31]);
    // Lanes 0–7 of the result: x's lanes summed in pairs; lanes 8–15: y's.
    // Repeated four times this keeps the registers' order, halving their lanes.
    let step = |x: __m512, y: __m512| -> __m512 {
        _mm512_add_ps(_mm512_permutex2var_ps(x, even, y), _mm512_permutex2var_ps(x, odd, y))
    };
    let w: [__m512; 8] = core::array::from_fn(|i| step(v[2 * i], v[2 * i + 1]));
    let u: [__m512; 4] = core::array::from_fn(|i| step(w[2 * i], w[2 * i + 1]));
    let t = [step(u[0], u[1]), step(u[2], u[3])];
    step(t[0], t[1])
}

/// The first 16 floats of `x` (zero-padded when it is shorter) as a register.
#[target_feature(enable = "avx512f")]
#[inline]
fn load(x: &[f32]) -> __m512 {
    bytemuck::cast(super::first_padded::<16>(x))
}

fn lanes_i32(lanes: [i32; 16]) -> __m512i {
    bytemuck::cast(lanes)
}

/// Four floats in the low lanes of a register (the rest zero).
fn widen(x: [f32; 4]) -> __m512 {
    bytemuck::cast([x[0], x[1], x[2], x[3], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
}

/// Sum of 16 lanes in a fixed pairwise order.
fn pairwise(mut lanes: [f32; 16]) -> f32 {
    let mut width = 16;
    while width > 1 {
        width /= 2;
        for i in 0..width {
            lanes[i] += lanes[i + width];
        }
    }
    lanes[0]
}
