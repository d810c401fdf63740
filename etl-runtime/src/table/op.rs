//! Node opcodes: what each node of a table computes, and the two facts the
//! builder and the validator must agree on (a node's delay and its state size),
//! each computed in exactly one place.

use super::{InputId, NodeId, TargetId};

/// Opcode words as stored in the table (see `docs/FORMAT.md`).
pub(crate) mod code {
    pub const INPUT: u32 = 0x01;
    pub const DIST: u32 = 0x02;
    pub const CONST: u32 = 0x10;
    pub const CMP: u32 = 0x11;
    pub const NOT: u32 = 0x20;
    pub const AND: u32 = 0x21;
    pub const OR: u32 = 0x22;
    pub const DELAY: u32 = 0x30;
    pub const EVENTUALLY: u32 = 0x40;
    pub const ALWAYS: u32 = 0x41;
    pub const ONCE: u32 = 0x42;
    pub const HISTORICALLY: u32 = 0x43;
    pub const ONCE_UNBOUNDED: u32 = 0x44;
    pub const HISTORICALLY_UNBOUNDED: u32 = 0x45;
    pub const UNTIL: u32 = 0x50;
    pub const SINCE: u32 = 0x51;
    pub const SINCE_UNBOUNDED: u32 = 0x52;
}

/// The largest delay (in frames) or window width a table may declare. Keeping it
/// far below 2³¹ lets ring indices wrap safely and sizes stay in `u32`.
pub const MAX_FRAMES: u32 = 1 << 28;

/// A distance (or similarity) between an input and a target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Metric {
    /// `Σ|xᵢ−yᵢ|`.
    L1,
    /// `sqrt(Σ(xᵢ−yᵢ)²)`.
    L2,
    /// Cosine distance, `1 − cos_sim`.
    Cos,
    /// Cosine similarity (larger is closer).
    CosSim,
    /// Chamfer distance between patch sets.
    Chamfer,
}

impl Metric {
    pub(crate) fn code(self) -> u32 {
        match self {
            Metric::L1 => 0,
            Metric::L2 => 1,
            Metric::Cos => 2,
            Metric::CosSim => 3,
            Metric::Chamfer => 4,
        }
    }
    pub(crate) fn from_code(c: u32) -> Option<Metric> {
        Some(match c {
            0 => Metric::L1,
            1 => Metric::L2,
            2 => Metric::Cos,
            3 => Metric::CosSim,
            4 => Metric::Chamfer,
            _ => return None,
        })
    }
    /// The name used in specs (`l1`, `l2`, `cos`, `cos_sim`, `chamfer`).
    pub fn name(self) -> &'static str {
        match self {
            Metric::L1 => "l1",
            Metric::L2 => "l2",
            Metric::Cos => "cos",
            Metric::CosSim => "cos_sim",
            Metric::Chamfer => "chamfer",
        }
    }
}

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
            _ => Kind::Robustness,
        }
    }

    /// The window of a bounded temporal node.
    pub fn window(&self) -> Option<Window> {
        match *self {
            Op::Eventually { window, .. }
            | Op::Always { window, .. }
            | Op::Once { window, .. }
            | Op::Historically { window, .. }
            | Op::Until { window, .. }
            | Op::Since { window, .. } => Some(window),
            _ => None,
        }
    }

    /// Encodes the opcode and operands (words 0..5 of a node record).
    pub(crate) fn encode(&self) -> [u32; 5] {
        match *self {
            Op::Input { input } => [code::INPUT, input.0, 0, 0, 0],
            Op::Dist { metric, input, target } => [code::DIST, metric.code(), input.0, target.0, 0],
            Op::Const { value } => [code::CONST, value.to_bits(), 0, 0, 0],
            Op::Cmp { signal, sense, threshold } => {
                let s = match sense {
                    Sense::Below => 0,
                    Sense::Above => 1,
                };
                [code::CMP, signal.0, s, threshold.to_bits(), 0]
            }
            Op::Not { x } => [code::NOT, x.0, 0, 0, 0],
            Op::And { x, y } => [code::AND, x.0, y.0, 0, 0],
            Op::Or { x, y } => [code::OR, x.0, y.0, 0, 0],
            Op::Delay { x, ticks } => [code::DELAY, x.0, ticks, 0, 0],
            Op::Eventually { x, window } => [code::EVENTUALLY, x.0, 0, window.lo, window.hi],
            Op::Always { x, window } => [code::ALWAYS, x.0, 0, window.lo, window.hi],
            Op::Once { x, window } => [code::ONCE, x.0, 0, window.lo, window.hi],
            Op::Historically { x, window } => [code::HISTORICALLY, x.0, 0, window.lo, window.hi],
            Op::OnceUnbounded { x } => [code::ONCE_UNBOUNDED, x.0, 0, 0, 0],
            Op::HistoricallyUnbounded { x } => [code::HISTORICALLY_UNBOUNDED, x.0, 0, 0, 0],
            Op::Until { phi, psi, window } => [code::UNTIL, phi.0, psi.0, window.lo, window.hi],
            Op::Since { phi, psi, window } => [code::SINCE, phi.0, psi.0, window.lo, window.hi],
            Op::SinceUnbounded { phi, psi } => [code::SINCE_UNBOUNDED, phi.0, psi.0, 0, 0],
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
        match opcode {
            code::INPUT => Op::Input { input: InputId(p0) },
            code::DIST => Op::Dist {
                metric: Metric::from_code(p0).unwrap_or(Metric::L2),
                input: InputId(p1),
                target: TargetId(p2),
            },
            code::CMP => Op::Cmp {
                signal: NodeId(p0),
                sense: if p1 == 0 { Sense::Below } else { Sense::Above },
                threshold: f32::from_bits(p2),
            },
            code::NOT => Op::Not { x: NodeId(p0) },
            code::AND => Op::And { x: NodeId(p0), y: NodeId(p1) },
            code::OR => Op::Or { x: NodeId(p0), y: NodeId(p1) },
            code::DELAY => Op::Delay { x: NodeId(p0), ticks: p1 },
            code::EVENTUALLY => Op::Eventually { x: NodeId(p0), window },
            code::ALWAYS => Op::Always { x: NodeId(p0), window },
            code::ONCE => Op::Once { x: NodeId(p0), window },
            code::HISTORICALLY => Op::Historically { x: NodeId(p0), window },
            code::ONCE_UNBOUNDED => Op::OnceUnbounded { x: NodeId(p0) },
            code::HISTORICALLY_UNBOUNDED => Op::HistoricallyUnbounded { x: NodeId(p0) },
            code::UNTIL => Op::Until { phi: NodeId(p0), psi: NodeId(p1), window },
            code::SINCE => Op::Since { phi: NodeId(p0), psi: NodeId(p1), window },
            code::SINCE_UNBOUNDED => Op::SinceUnbounded { phi: NodeId(p0), psi: NodeId(p1) },
            _ => Op::Const { value: f32::from_bits(p0) },
        }
    }

    /// Decodes words 0..5 of a node record; `None` for an unknown opcode, an
    /// unknown metric or sense, or a window with `lo > hi` or wider than
    /// [`MAX_FRAMES`]. Operand ids are not checked here.
    #[inline]
    pub(crate) fn decode(w: &[u32]) -> Option<Op> {
        let [opcode, p0, p1, p2, p3] = *w.first_chunk::<5>()?;
        let window = || (p2 <= p3 && p3 < MAX_FRAMES).then_some(Window { lo: p2, hi: p3 });
        Some(match opcode {
            code::INPUT => Op::Input { input: InputId(p0) },
            code::DIST => Op::Dist { metric: Metric::from_code(p0)?, input: InputId(p1), target: TargetId(p2) },
            code::CONST => Op::Const { value: f32::from_bits(p0) },
            code::CMP => Op::Cmp {
                signal: NodeId(p0),
                sense: match p1 {
                    0 => Sense::Below,
                    1 => Sense::Above,
                    _ => return None,
                },
                threshold: f32::from_bits(p2),
            },
            code::NOT => Op::Not { x: NodeId(p0) },
            code::AND => Op::And { x: NodeId(p0), y: NodeId(p1) },
            code::OR => Op::Or { x: NodeId(p0), y: NodeId(p1) },
            code::DELAY => Op::Delay { x: NodeId(p0), ticks: p1 },
            code::EVENTUALLY => Op::Eventually { x: NodeId(p0), window: window()? },
            code::ALWAYS => Op::Always { x: NodeId(p0), window: window()? },
            code::ONCE => Op::Once { x: NodeId(p0), window: window()? },
            code::HISTORICALLY => Op::Historically { x: NodeId(p0), window: window()? },
            code::ONCE_UNBOUNDED => Op::OnceUnbounded { x: NodeId(p0) },
            code::HISTORICALLY_UNBOUNDED => Op::HistoricallyUnbounded { x: NodeId(p0) },
            code::UNTIL => Op::Until { phi: NodeId(p0), psi: NodeId(p1), window: window()? },
            code::SINCE => Op::Since { phi: NodeId(p0), psi: NodeId(p1), window: window()? },
            code::SINCE_UNBOUNDED => Op::SinceUnbounded { phi: NodeId(p0), psi: NodeId(p1) },
            _ => return None,
        })
    }
}
