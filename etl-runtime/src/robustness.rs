//! The quantitative semantics' primitive operations, shared by the runtime and the
//! compiler's reference evaluator so that both produce the same bits.
//!
//! Why not plain `-x` and `f32::max`: IEEE negative zero. `max(-0.0, 0.0)` may
//! return either, so two correct evaluation orders could differ in the sign bit.
//! These primitives never produce `-0.0` from values that are not `-0.0`, and
//! predicates never produce it at all, so every robustness value is free of
//! `-0.0` and min/max ties are between identical bits.

/// Robustness of `true`.
pub const TOP: f32 = f32::INFINITY;
/// Robustness of `false`, and the value of `max ∅`.
pub const BOTTOM: f32 = f32::NEG_INFINITY;

/// Robustness of a predicate `lhs − rhs > 0`: `signal ≤ c` is `pred(c, signal)`,
/// `signal ≥ c` is `pred(signal, c)`.
///
/// ```
/// use etl_runtime::robustness::pred;
/// assert_eq!(pred(0.3, 0.1), 0.3 - 0.1);
/// assert!(pred(-0.0, 0.0).is_sign_positive());
/// ```
#[inline]
pub fn pred(lhs: f32, rhs: f32) -> f32 {
    // `+ 0.0` maps `-0.0` to `+0.0` and leaves every other value unchanged.
    (lhs - rhs) + 0.0
}

/// Negation, `−ρ`, written `0 − ρ` so that `+0.0` stays `+0.0`.
#[inline]
pub fn not(x: f32) -> f32 {
    0.0 - x
}

/// Conjunction: the minimum.
#[inline]
pub fn and(x: f32, y: f32) -> f32 {
    if y < x { y } else { x }
}

/// Disjunction: the maximum.
#[inline]
pub fn or(x: f32, y: f32) -> f32 {
    if y > x { y } else { x }
}
