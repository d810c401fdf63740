//! Node opcodes: what each node of a table computes, and the two facts the
//! builder and the validator must agree on (a node's delay and its state size),
//! each computed in exactly one place.

use super::record::Opcode;
use super::{InputId, NodeId, TargetId};
use crate::distance::Metric;

/// The largest delay (in frames) or window width a table may declare. Keeping it
/// far below 2³¹ lets ring indices wrap safely and sizes stay in `u32`.
pub const MAX_FRAMES: u32 = 1 << 28;

/// Which side of the threshold satisfies a comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sense {
    /// `signal <= c` (or `<`): robustness `c − signal`.
    Below,
    /// `signal >= c` (or `>`): robustness `signal − c`.
    Above,
}

/// A bounded window `[lo, hi]` in frames, `lo <= hi`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Window {
    /// First frame offset of the window.
    pub lo: u32,
    /// Last frame offset of the window (inclusive).
    pub hi: u32,
}

impl Window {
    /// Number of frames in the window, `hi − lo + 1`.
    pub fn width(self) -> u32 {
        self.hi - self.lo + 1
    }
}

/// One node of a monitor table.
///
/// Signal nodes ([`Op::Input`], [`Op::Dist`]) produce a frame's raw values;
/// every other node produces robustness. Nodes are stored in evaluation order:
/// operands come before the nodes that use them.
///
/// Each node has a *delay* `D`: its value for time `t` is known once frame
/// `t + D` has been seen. Binary nodes need operands of equal delay; the compiler
/// inserts [`Op::Delay`] nodes to align them.
// Operand fields are named in each variant's doc; documenting each one again adds nothing.
#[allow(missing_docs)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// The value of a scalar input.
    Input { input: InputId },
    /// `metric(input, target)`; for a target set, the minimum over its members
    /// (the maximum for [`Metric::CosSim`]).
    Dist { metric: Metric, input: InputId, target: TargetId },
    /// A constant robustness (`true` is `+inf`, `false` is `-inf`).
    Const { value: f32 },
    /// A predicate comparing a signal node with a threshold.
    Cmp { signal: NodeId, sense: Sense, threshold: f32 },
    /// `¬x`.
    Not { x: NodeId },
    /// `x ∧ y`.
    And { x: NodeId, y: NodeId },
    /// `x ∨ y`.
    Or { x: NodeId, y: NodeId },
    /// `x`, `ticks` frames later (aligns operands of different delays).
    Delay { x: NodeId, ticks: u32 },
    /// `F[lo,hi] x`: the maximum of `x` over `[t+lo, t+hi]`.
    Eventually { x: NodeId, window: Window },
    /// `G[lo,hi] x`: the minimum of `x` over `[t+lo, t+hi]`.
    Always { x: NodeId, window: Window },
    /// `O[lo,hi] x`: the maximum of `x` over `[t−hi, t−lo]`.
    Once { x: NodeId, window: Window },
    /// `H[lo,hi] x`: the minimum of `x` over `[t−hi, t−lo]`.
    Historically { x: NodeId, window: Window },
    /// `O x`: the maximum of `x` over `[0, t]`.
    OnceUnbounded { x: NodeId },
    /// `H x`: the minimum of `x` over `[0, t]`.
    HistoricallyUnbounded { x: NodeId },
    /// The witness part of `φ U[lo,hi] ψ`:
    /// `max_{k∈[t+lo,t+hi]} min(ψ(k), min_{j∈[t+lo,k)} φ(j))`.
    /// For `lo > 0` the compiler conjoins `G[0,lo−1] φ` (see `docs/FORMAT.md`).
    Until { phi: NodeId, psi: NodeId, window: Window },
    /// The witness part of `φ S[lo,hi] ψ`:
    /// `max_{k∈[t−hi,t−lo]} min(ψ(k), min_{j∈(k,t−lo]} φ(j))`.
    /// For `lo > 0` the compiler conjoins `H[0,lo−1] φ`.
    Since { phi: NodeId, psi: NodeId, window: Window },
    /// `φ S ψ` over the whole past.
    SinceUnbounded { phi: NodeId, psi: NodeId },
}

/// Words of one node record: opcode, four operands, state offset, delay,
/// interval-ring capacity, early-state offset, range lo, range hi, reserved.
pub const NODE_WORDS: usize = 12;

/// Which way a bounded window reaches from the time `t` its value is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Reach {
    /// `[t + lo, t + hi]`: `F`, `G`, `U`.
    Ahead,
    /// `[t − hi, t − lo]`: `O`, `H`, `S`.
    Behind,
}

/// Whether a node yields a raw signal or a robustness value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kind {
    Signal,
    Robustness,
}

/// The delay, in frames, of a node with operands' delays `d(x)`; `None` when the
/// operands do not fit the node (misaligned, too short a delay for a past window)
/// or the delay would exceed [`MAX_FRAMES`].
pub(crate) fn delay_of(op: &Op, d: impl Fn(NodeId) -> u32) -> Option<u32> {
    let aligned = |x: NodeId, y: NodeId| (d(x) == d(y)).then(|| d(x));
    let delay = match *op {
        Op::Input { .. } | Op::Dist { .. } | Op::Const { .. } | Op::Cmp { .. } => 0,
        Op::Not { x } | Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => d(x),
        Op::And { x, y } | Op::Or { x, y } => aligned(x, y)?,
        Op::SinceUnbounded { phi, psi } => aligned(phi, psi)?,
        Op::Delay { x, ticks } => d(x).checked_add(ticks)?,
        Op::Eventually { x, window } | Op::Always { x, window } => d(x).checked_add(window.hi)?,
        Op::Until { phi, psi, window } => aligned(phi, psi)?.checked_add(window.hi)?,
        // A past window ending `lo` frames back is known `lo` frames before its operand.
        Op::Once { x, window } | Op::Historically { x, window } => d(x).checked_sub(window.lo)?,
        Op::Since { phi, psi, window } => aligned(phi, psi)?.checked_sub(window.lo)?,
    };
    (delay <= MAX_FRAMES).then_some(delay)
}

/// The builder's reason when a node's delay does not fit (its operands' delays
/// differ, or it would exceed [`MAX_FRAMES`]); compilers match on it.
pub const DELAYS_DO_NOT_FIT: &str = "operand delays do not fit";

/// State words a node needs beyond its value slot; `None` if that overflows.
#[inline]
pub(crate) fn state_words_of(op: &Op) -> Option<u32> {
    match *op {
        Op::Input { .. }
        | Op::Dist { .. }
        | Op::Const { .. }
        | Op::Cmp { .. }
        | Op::Not { .. }
        | Op::And { .. }
        | Op::Or { .. } => Some(0),
        // [head] + ring of `ticks` values.
        Op::Delay { ticks, .. } => ticks.checked_add(1),
        // Sliding-window blocks of one-word values (`max` or `min`).
        Op::Eventually { window, .. }
        | Op::Always { window, .. }
        | Op::Once { window, .. }
        | Op::Historically { window, .. } => crate::window::blocks_words(window.width(), 1),
        // The running aggregate.
        Op::OnceUnbounded { .. } | Op::HistoricallyUnbounded { .. } | Op::SinceUnbounded { .. } => Some(1),
        // Sliding-window blocks of two-word until/since summaries `(u, m)`.
        Op::Until { window, .. } | Op::Since { window, .. } => crate::window::blocks_words(window.width(), 2),
    }
}

impl Op {
    /// The operands of this node (at most two).
    pub fn operands(&self) -> impl Iterator<Item = NodeId> {
        let (a, b) = match *self {
            Op::Input { .. } | Op::Dist { .. } | Op::Const { .. } => (None, None),
            Op::Cmp { signal, .. } => (Some(signal), None),
            Op::Not { x }
            | Op::Delay { x, .. }
            | Op::Eventually { x, .. }
            | Op::Always { x, .. }
            | Op::Once { x, .. }
            | Op::Historically { x, .. }
            | Op::OnceUnbounded { x }
            | Op::HistoricallyUnbounded { x } => (Some(x), None),
            Op::And { x, y } | Op::Or { x, y } => (Some(x), Some(y)),
            Op::Until { phi, psi, .. } | Op::Since { phi, psi, .. } | Op::SinceUnbounded { phi, psi } => {
                (Some(phi), Some(psi))
            }
        };
        a.into_iter().chain(b)
    }

    pub(crate) fn kind(&self) -> Kind {
        match self {
            Op::Input { .. } | Op::Dist { .. } => Kind::Signal,
            Op::Const { .. }
            | Op::Cmp { .. }
            | Op::Not { .. }
            | Op::And { .. }
            | Op::Or { .. }
            | Op::Delay { .. }
            | Op::Eventually { .. }
            | Op::Always { .. }
            | Op::Once { .. }
            | Op::Historically { .. }
            | Op::OnceUnbounded { .. }
            | Op::HistoricallyUnbounded { .. }
            | Op::Until { .. }
            | Op::Since { .. }
            | Op::SinceUnbounded { .. } => Kind::Robustness,
        }
    }

    /// How far back this node looks: its value for time `t` depends on frames
    /// from `t − horizon` on, given each operand's horizon (`u64::MAX`: the
    /// whole past, for the unbounded past operators). A stream that restarts
    /// uses it to tell which values reach back past the restart.
    ///
    /// ```
    /// use etl_runtime::table::{NodeId, Op, Window};
    /// let once = Op::Once { x: NodeId(0), window: Window { lo: 2, hi: 5 } };
    /// assert_eq!(once.past_horizon(|_| 1), 6);
    /// ```
    pub fn past_horizon(&self, horizon: impl Fn(NodeId) -> u64) -> u64 {
        match *self {
            Op::Input { .. } | Op::Dist { .. } | Op::Const { .. } | Op::Cmp { .. } => 0,
            Op::Not { x } | Op::Delay { x, .. } => horizon(x),
            Op::And { x, y } | Op::Or { x, y } => horizon(x).max(horizon(y)),
            Op::Eventually { x, window } | Op::Always { x, window } => horizon(x).saturating_sub(window.lo as u64),
            Op::Until { phi, psi, window } => horizon(phi).max(horizon(psi).saturating_sub(window.lo as u64)),
            Op::Once { x, window } | Op::Historically { x, window } => horizon(x).saturating_add(window.hi as u64),
            Op::Since { phi, psi, window } => horizon(phi).max(horizon(psi)).saturating_add(window.hi as u64),
            Op::OnceUnbounded { .. } | Op::HistoricallyUnbounded { .. } | Op::SinceUnbounded { .. } => u64::MAX,
        }
    }

    /// A bounded temporal node's window and the way it reaches from the time
    /// its value is about; `None` for every other node.
    pub(crate) fn bounded_window(&self) -> Option<(Reach, Window)> {
        match *self {
            Op::Eventually { window, .. } | Op::Always { window, .. } | Op::Until { window, .. } => {
                Some((Reach::Ahead, window))
            }
            Op::Once { window, .. } | Op::Historically { window, .. } | Op::Since { window, .. } => {
                Some((Reach::Behind, window))
            }
            Op::Input { .. }
            | Op::Dist { .. }
            | Op::Const { .. }
            | Op::Cmp { .. }
            | Op::Not { .. }
            | Op::And { .. }
            | Op::Or { .. }
            | Op::Delay { .. }
            | Op::OnceUnbounded { .. }
            | Op::HistoricallyUnbounded { .. }
            | Op::SinceUnbounded { .. } => None,
        }
    }

    /// The window of a bounded temporal node.
    pub fn window(&self) -> Option<Window> {
        self.bounded_window().map(|(_, window)| window)
    }

    /// Encodes the opcode and operands (words 0..5 of a node record).
    pub(crate) fn encode(&self) -> [u32; 5] {
        match *self {
            Op::Input { input } => [Opcode::Input.word(), input.0, 0, 0, 0],
            Op::Dist { metric, input, target } => [Opcode::Dist.word(), metric.code(), input.0, target.0, 0],
            Op::Const { value } => [Opcode::Const.word(), value.to_bits(), 0, 0, 0],
            Op::Cmp { signal, sense, threshold } => {
                let s = match sense {
                    Sense::Below => 0,
                    Sense::Above => 1,
                };
                [Opcode::Cmp.word(), signal.0, s, threshold.to_bits(), 0]
            }
            Op::Not { x } => [Opcode::Not.word(), x.0, 0, 0, 0],
            Op::And { x, y } => [Opcode::And.word(), x.0, y.0, 0, 0],
            Op::Or { x, y } => [Opcode::Or.word(), x.0, y.0, 0, 0],
            Op::Delay { x, ticks } => [Opcode::Delay.word(), x.0, ticks, 0, 0],
            Op::Eventually { x, window } => [Opcode::Eventually.word(), x.0, 0, window.lo, window.hi],
            Op::Always { x, window } => [Opcode::Always.word(), x.0, 0, window.lo, window.hi],
            Op::Once { x, window } => [Opcode::Once.word(), x.0, 0, window.lo, window.hi],
            Op::Historically { x, window } => [Opcode::Historically.word(), x.0, 0, window.lo, window.hi],
            Op::OnceUnbounded { x } => [Opcode::OnceUnbounded.word(), x.0, 0, 0, 0],
            Op::HistoricallyUnbounded { x } => [Opcode::HistoricallyUnbounded.word(), x.0, 0, 0, 0],
            Op::Until { phi, psi, window } => [Opcode::Until.word(), phi.0, psi.0, window.lo, window.hi],
            Op::Since { phi, psi, window } => [Opcode::Since.word(), phi.0, psi.0, window.lo, window.hi],
            Op::SinceUnbounded { phi, psi } => [Opcode::SinceUnbounded.word(), phi.0, psi.0, 0, 0],
        }
    }

    /// Decodes a record the loader has validated, without checking it again:
    /// the stepping loop's decoder (the checks cost a quarter of a scalar
    /// step, measured with `perf`). A record that would not validate still
    /// decodes to some operation — never a panic — but the loader rejects those.
    #[inline(always)]
    pub(crate) fn decode_loaded(w: &[u32; NODE_WORDS]) -> Op {
        let [opcode, p0, p1, p2, p3, ..] = *w;
        let window = Window { lo: p2, hi: p3 };
        let Some(opcode) = Opcode::from_word(opcode) else {
            return Op::Const { value: f32::from_bits(p0) };
        };
        match opcode {
            Opcode::Const => Op::Const { value: f32::from_bits(p0) },
            Opcode::Input => Op::Input { input: InputId(p0) },
            Opcode::Dist => Op::Dist {
                metric: Metric::from_code(p0).unwrap_or(Metric::L2),
                input: InputId(p1),
                target: TargetId(p2),
            },
            Opcode::Cmp => Op::Cmp {
                signal: NodeId(p0),
                sense: if p1 == 0 { Sense::Below } else { Sense::Above },
                threshold: f32::from_bits(p2),
            },
            Opcode::Not => Op::Not { x: NodeId(p0) },
            Opcode::And => Op::And { x: NodeId(p0), y: NodeId(p1) },
            Opcode::Or => Op::Or { x: NodeId(p0), y: NodeId(p1) },
            Opcode::Delay => Op::Delay { x: NodeId(p0), ticks: p1 },
            Opcode::Eventually => Op::Eventually { x: NodeId(p0), window },
            Opcode::Always => Op::Always { x: NodeId(p0), window },
            Opcode::Once => Op::Once { x: NodeId(p0), window },
            Opcode::Historically => Op::Historically { x: NodeId(p0), window },
            Opcode::OnceUnbounded => Op::OnceUnbounded { x: NodeId(p0) },
            Opcode::HistoricallyUnbounded => Op::HistoricallyUnbounded { x: NodeId(p0) },
            Opcode::Until => Op::Until { phi: NodeId(p0), psi: NodeId(p1), window },
            Opcode::Since => Op::Since { phi: NodeId(p0), psi: NodeId(p1), window },
            Opcode::SinceUnbounded => Op::SinceUnbounded { phi: NodeId(p0), psi: NodeId(p1) },
        }
    }

    /// Decodes words 0..5 of a node record; `None` for an unknown opcode, an
    /// unknown metric or sense, or a window with `lo > hi` or wider than
    /// [`MAX_FRAMES`]. Operand ids are not checked here.
    #[inline]
    pub(crate) fn decode(w: &[u32]) -> Option<Op> {
        let [opcode, p0, p1, p2, p3] = *w.first_chunk::<5>()?;
        let window = || (p2 <= p3 && p3 < MAX_FRAMES).then_some(Window { lo: p2, hi: p3 });
        Some(match Opcode::from_word(opcode)? {
            Opcode::Input => Op::Input { input: InputId(p0) },
            Opcode::Dist => Op::Dist { metric: Metric::from_code(p0)?, input: InputId(p1), target: TargetId(p2) },
            Opcode::Const => Op::Const { value: f32::from_bits(p0) },
            Opcode::Cmp => Op::Cmp {
                signal: NodeId(p0),
                sense: match p1 {
                    0 => Sense::Below,
                    1 => Sense::Above,
                    _ => return None,
                },
                threshold: f32::from_bits(p2),
            },
            Opcode::Not => Op::Not { x: NodeId(p0) },
            Opcode::And => Op::And { x: NodeId(p0), y: NodeId(p1) },
            Opcode::Or => Op::Or { x: NodeId(p0), y: NodeId(p1) },
            Opcode::Delay => Op::Delay { x: NodeId(p0), ticks: p1 },
            Opcode::Eventually => Op::Eventually { x: NodeId(p0), window: window()? },
            Opcode::Always => Op::Always { x: NodeId(p0), window: window()? },
            Opcode::Once => Op::Once { x: NodeId(p0), window: window()? },
            Opcode::Historically => Op::Historically { x: NodeId(p0), window: window()? },
            Opcode::OnceUnbounded => Op::OnceUnbounded { x: NodeId(p0) },
            Opcode::HistoricallyUnbounded => Op::HistoricallyUnbounded { x: NodeId(p0) },
            Opcode::Until => Op::Until { phi: NodeId(p0), psi: NodeId(p1), window: window()? },
            Opcode::Since => Op::Since { phi: NodeId(p0), psi: NodeId(p1), window: window()? },
            Opcode::SinceUnbounded => Op::SinceUnbounded { phi: NodeId(p0), psi: NodeId(p1) },
        })
    }
}
