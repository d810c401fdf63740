//! The L1, L2 and dot-product kernels in SSE2, the x86-64 baseline.
//!
//! Why this exists: written in plain Rust (`portable_sum_lanes`), the kernels
//! leave the vectoriser room to regroup the 16 lanes, and it does so badly —
//! 240 ns for a 768-float dot product against 64 ns here, same machine, same
//! bits (`cargo bench --bench suite -- frame`). With the four registers spelled
//! out, each holds four of the 16 lanes and the sums follow [`super::LANES`]'s
//! order exactly.
//!
//! The intrinsics are safe inside a function with SSE2 enabled; calling such a
//! function from one without the attribute is `unsafe` even though every x86-64
//! CPU has SSE2 — hence the one block in [`sum_lanes`].
#![allow(unsafe_code)]

use super::Term;
use core::arch::x86_64::{
    __m128, _mm_add_ps, _mm_andnot_ps, _mm_cvtss_f32, _mm_mul_ps, _mm_set_ss, _mm_set1_ps, _mm_setzero_ps, _mm_sqrt_ss,
    _mm_sub_ps,
};

/// [`super::sum_lanes`] in four SSE2 registers.
#[inline(always)]
pub(super) fn sum_lanes(x: &[f32], y: &[f32], term: Term) -> f32 {
    // SAFETY: the function only requires SSE2, which this module is compiled for
    // only when the target has it statically (`cfg(target_feature = "sse2")`,
    // true of every x86-64 target): the CPU running this code executes it.
    unsafe { sum_lanes_sse2(x, y, term) }
}

#[target_feature(enable = "sse2")]
#[inline]
fn sum_lanes_sse2(x: &[f32], y: &[f32], term: Term) -> f32 {
    let n = x.len().min(y.len());
    let (xc, xr) = x[..n].as_chunks::<16>();
    let (yc, yr) = y[..n].as_chunks::<16>();
    let mut acc = [_mm_setzero_ps(); 4];
    for (a, b) in xc.iter().zip(yc) {
        let a: [__m128; 4] = bytemuck::cast(*a);
        let b: [__m128; 4] = bytemuck::cast(*b);
        for k in 0..4 {
            acc[k] = _mm_add_ps(acc[k], of(term, a[k], b[k]));
        }
    }
    let mut acc: [[f32; 4]; 4] = bytemuck::cast(acc);
    for (j, (a, b)) in xr.iter().zip(yr).enumerate() {
        acc[j / 4][j % 4] += term.of(*a, *b);
    }
    super::reduce_lanes(acc)
}

/// The term on four lanes, with the scalar operations of [`Term::of`].
#[target_feature(enable = "sse2")]
#[inline]
fn of(term: Term, a: __m128, b: __m128) -> __m128 {
    match term {
        // Clearing the sign bit is `f32::abs`.
        Term::AbsDiff => _mm_andnot_ps(_mm_set1_ps(-0.0), _mm_sub_ps(a, b)),
        Term::SqDiff => {
            let d = _mm_sub_ps(a, b);
            _mm_mul_ps(d, d)
        }
        Term::Product => _mm_mul_ps(a, b),
    }
}

/// `sqrtss`: the correctly rounded square root (what `f32::sqrt` compiles to).
#[inline(always)]
pub(super) fn sqrt(x: f32) -> f32 {
    // SAFETY: as in `sum_lanes`: SSE2 is statically enabled for this target.
    unsafe { sqrt_sse2(x) }
}

#[target_feature(enable = "sse2")]
#[inline]
fn sqrt_sse2(x: f32) -> f32 {
    _mm_cvtss_f32(_mm_sqrt_ss(_mm_set_ss(x)))
}
