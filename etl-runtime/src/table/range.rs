//! What early verdicts need from the table, computed in one place for the
//! builder and the loader: each node's *range* (the values it can take at a
//! time none of whose frames has been seen) and how far back its consumers
//! read it (the capacity of its interval ring).

use super::op::{Op, Reach};
use super::{InputKind, Metric, NodeId, Sense};
use crate::robustness::{BOTTOM, TOP, and, not, or, pred};

pub use crate::distance::NORM_TOLERANCE;

/// A closed interval of robustness (or signal) values, `lo ≤ hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower bound (may be `-inf`).
    pub lo: f32,
    /// Upper bound (may be `+inf`).
    pub hi: f32,
}

impl Range {
    /// Every value.
    pub const ALL: Range = Range { lo: BOTTOM, hi: TOP };

    /// Whether `v` lies in the range.
    pub fn contains(&self, v: f32) -> bool {
        self.lo <= v && v <= self.hi
    }
}

/// What the range of a signal depends on: its input's declaration.
#[derive(Clone, Copy, Debug)]
pub(crate) struct InputInfo {
    pub kind: InputKind,
    pub normalized: bool,
    pub bounds: Range,
}

/// What the range of a distance depends on: each target row's norm.
pub(crate) struct TargetInfo<'a> {
    pub rows: u32,
    pub norms: &'a [f32],
}

/// Widens a computed bound a little, so that rounding in the distance kernels
/// can never step outside it.
fn slack_up(x: f32) -> f32 {
    x * (1.0 + 1e-4) + 1e-6
}
fn slack_down(x: f32) -> f32 {
    (x * (1.0 - 1e-4) - 1e-6).max(0.0)
}

fn dist_range(metric: Metric, input: InputInfo, target: &TargetInfo<'_>) -> Range {
    let per_member = |norm: f32| -> Range {
        // ‖z − t‖₂ ∈ [|‖t‖ − ‖z‖|, ‖t‖ + ‖z‖] with ‖z‖ ∈ [1 − tol, 1 + tol].
        let l2 =
            Range { lo: slack_down((norm - 1.0).abs() - NORM_TOLERANCE), hi: slack_up(norm + 1.0 + NORM_TOLERANCE) };
        match (metric, input.kind) {
            (Metric::L2, _) => l2,
            // ‖v‖₂ ≤ ‖v‖₁ ≤ √d ‖v‖₂
            (Metric::L1, InputKind::Vector { dims }) => {
                Range { lo: l2.lo, hi: slack_up(libm::sqrtf(dims as f32) * l2.hi) }
            }
            // Only the cases above are asked for (see the match below).
            (Metric::L1, InputKind::Scalar | InputKind::Patches { .. })
            | (Metric::Cos | Metric::CosSim | Metric::Chamfer, _) => Range { lo: 0.0, hi: TOP },
        }
    };
    match metric {
        Metric::Cos => Range { lo: 0.0, hi: 2.0 },
        Metric::CosSim => Range { lo: -1.0, hi: 1.0 },
        Metric::Chamfer => match input.kind {
            InputKind::Patches { patches, .. } if input.normalized && target.rows > 0 => {
                // Each ‖a − b‖ ≤ ‖a‖ + ‖b‖ ≤ 1 + tol + ‖b‖: a patch's nearest
                // row is no farther than the target's smallest row, and each
                // row's nearest patch no farther than that bound for the row.
                // The distance to a set is the minimum over its members.
                let per_member = |rows: &[f32]| {
                    let far = |n: f32| (1.0 + NORM_TOLERANCE + n) * (1.0 + NORM_TOLERANCE + n);
                    let nearest = rows.iter().copied().fold(TOP, and);
                    let both_ways = patches as f32 * far(nearest) + rows.iter().map(|&n| far(n)).sum::<f32>();
                    slack_up(both_ways)
                };
                let hi = target.norms.chunks(target.rows as usize).map(per_member).fold(TOP, and);
                Range { lo: 0.0, hi }
            }
            InputKind::Scalar | InputKind::Vector { .. } | InputKind::Patches { .. } => Range { lo: 0.0, hi: TOP },
        },
        Metric::L1 | Metric::L2 if input.normalized && target.rows == 1 => {
            // The distance to a set is the minimum over its members.
            target
                .norms
                .iter()
                .map(|&n| per_member(n))
                .fold(Range { lo: TOP, hi: TOP }, |a, b| Range { lo: and(a.lo, b.lo), hi: and(a.hi, b.hi) })
        }
        Metric::L1 | Metric::L2 => Range { lo: 0.0, hi: TOP },
    }
}

/// The range of `op` given its operands' ranges.
pub(crate) fn range_of<'t>(
    op: &Op,
    input: impl Fn(super::InputId) -> InputInfo,
    target: impl Fn(super::TargetId) -> TargetInfo<'t>,
    r: impl Fn(NodeId) -> Range,
) -> Range {
    let lo_if = |cond: bool, v: f32| if cond { v } else { BOTTOM };
    let hi_if = |cond: bool, v: f32| if cond { v } else { TOP };
    match *op {
        Op::Input { input: i } => input(i).bounds,
        Op::Dist { metric, input: i, target: t } => dist_range(metric, input(i), &target(t)),
        Op::Const { value } => Range { lo: value, hi: value },
        Op::Cmp { signal, sense, threshold } => {
            let s = r(signal);
            // `pred` is monotone (rounding to nearest is), so the ends map to the ends.
            match sense {
                Sense::Below => Range { lo: pred(threshold, s.hi), hi: pred(threshold, s.lo) },
                Sense::Above => Range { lo: pred(s.lo, threshold), hi: pred(s.hi, threshold) },
            }
        }
        Op::Not { x } => Range { lo: not(r(x).hi), hi: not(r(x).lo) },
        Op::And { x, y } => Range { lo: and(r(x).lo, r(y).lo), hi: and(r(x).hi, r(y).hi) },
        Op::Or { x, y } => Range { lo: or(r(x).lo, r(y).lo), hi: or(r(x).hi, r(y).hi) },
        Op::Delay { x, .. } | Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => r(x),
        // A window starting at the time itself has at least that frame; any other
        // window may be empty (clipped by the trace), giving the identity.
        Op::Eventually { x, window } | Op::Once { x, window } => {
            Range { lo: lo_if(window.lo == 0, r(x).lo), hi: r(x).hi }
        }
        Op::Always { x, window } | Op::Historically { x, window } => {
            Range { lo: r(x).lo, hi: hi_if(window.lo == 0, r(x).hi) }
        }
        Op::Until { psi, window, .. } | Op::Since { psi, window, .. } => {
            Range { lo: lo_if(window.lo == 0, r(psi).lo), hi: r(psi).hi }
        }
        Op::SinceUnbounded { psi, .. } => r(psi),
    }
}

/// How many of an operand's most recent times (counting the newest frame) the
/// interval pass of a node with delay `delay` reads.
pub(crate) fn lookback(op: &Op, delay: u32) -> u32 {
    match op.bounded_window() {
        Some((Reach::Ahead, window)) => delay - window.lo,
        Some((Reach::Behind, window)) => delay.saturating_add(window.hi),
        None => delay,
    }
}

/// Bounds of scratch the interval pass's sweep over a windowed node's
/// operands takes: a window element for each of the [`lookback`] times it
/// reads — `lo` and `hi` for `F`, `G`, `O`, `H`; the until/since summary of
/// each, two bounds apiece, for `U`, `S` — or none for a node without open
/// times (delay 0) or without a bounded window.
pub(crate) fn sweep_bounds(op: &Op, delay: u32) -> usize {
    let per_time = match op {
        Op::Until { .. } | Op::Since { .. } => 4,
        _ => 2,
    };
    match op.bounded_window() {
        Some(_) if delay > 0 => (lookback(op, delay) as usize).saturating_mul(per_time),
        Some(_) | None => 0,
    }
}

/// Whether a node keeps an interval ring: signals have no robustness, and a
/// delay line has the same values as its operand.
pub(crate) fn has_ring(op: &Op) -> bool {
    !matches!(op, Op::Input { .. } | Op::Dist { .. } | Op::Delay { .. })
}

/// Words per interval-ring slot: lo, hi, flags.
pub const SLOT_WORDS: u32 = 3;
