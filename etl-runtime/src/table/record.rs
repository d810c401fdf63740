//! Typed views of a loaded table's node and spec records: every word position
//! of a record is named here once (docs/FORMAT.md gives the same layout), and
//! the monitor reads records only through these accessors. Each accessor is
//! `#[inline(always)]` over the raw words: the per-frame loops compile to the
//! same loads as indexing the words by hand.
//!
//! A node record is twelve words: opcode, four operand words `p0..p3` whose
//! meaning depends on the opcode ([`super::Op::encode`]), then the state
//! offset, the delay, the interval-ring capacity and offset, the range's two
//! ends, and a comparison's atom rank (0 for every other node).

use super::op::NODE_WORDS;
use super::{InputId, NodeId, Range, SPEC_WORDS, TargetId};
use crate::distance::Metric;

/// A node record's opcode word (docs/FORMAT.md), one variant per [`super::Op`]
/// variant. Matching on it is exhaustive, so a new operator fails to compile
/// wherever the monitor dispatches on records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub(crate) enum Opcode {
    Input = 0x01,
    Dist = 0x02,
    Const = 0x10,
    Cmp = 0x11,
    Not = 0x20,
    And = 0x21,
    Or = 0x22,
    Delay = 0x30,
    Eventually = 0x40,
    Always = 0x41,
    Once = 0x42,
    Historically = 0x43,
    OnceUnbounded = 0x44,
    HistoricallyUnbounded = 0x45,
    Until = 0x50,
    Since = 0x51,
    SinceUnbounded = 0x52,
}

impl Opcode {
    /// The opcode of word `w`, if it is one.
    #[inline(always)]
    pub(crate) const fn from_word(w: u32) -> Option<Opcode> {
        Some(match w {
            0x01 => Opcode::Input,
            0x02 => Opcode::Dist,
            0x10 => Opcode::Const,
            0x11 => Opcode::Cmp,
            0x20 => Opcode::Not,
            0x21 => Opcode::And,
            0x22 => Opcode::Or,
            0x30 => Opcode::Delay,
            0x40 => Opcode::Eventually,
            0x41 => Opcode::Always,
            0x42 => Opcode::Once,
            0x43 => Opcode::Historically,
            0x44 => Opcode::OnceUnbounded,
            0x45 => Opcode::HistoricallyUnbounded,
            0x50 => Opcode::Until,
            0x51 => Opcode::Since,
            0x52 => Opcode::SinceUnbounded,
            _ => return None,
        })
    }

    /// The word stored in the table.
    #[inline(always)]
    pub(crate) const fn word(self) -> u32 {
        self as u32
    }
}

/// A node record of a loaded table, read through named accessors.
///
/// The loader validated every record the monitor reads, so the accessors do
/// not check again; a record that would not validate still reads as some
/// value — never a panic.
#[derive(Clone, Copy)]
pub(crate) struct NodeRecord<'a>(&'a [u32; NODE_WORDS]);

impl<'a> NodeRecord<'a> {
    /// A view of `words`.
    #[inline(always)]
    pub(crate) const fn new(words: &'a [u32; NODE_WORDS]) -> NodeRecord<'a> {
        NodeRecord(words)
    }

    /// The operation, decoded without the loader's checks (it made them):
    /// [`crate::table::Op::decode_loaded`].
    #[inline(always)]
    pub(crate) fn op(self) -> crate::table::Op {
        crate::table::Op::decode_loaded(self.0)
    }

    /// The opcode; `None` only for a record the loader would reject.
    #[inline(always)]
    pub(crate) const fn opcode(self) -> Option<Opcode> {
        Opcode::from_word(self.0[0])
    }

    /// The opcode's word, undecoded: [`NodeRecord::opcode`]'s decoding is
    /// a search over the opcodes, where a caller that looks for a few
    /// compares the word with theirs ([`Opcode::word`]).
    #[inline(always)]
    pub(crate) const fn opcode_word(self) -> u32 {
        self.0[0]
    }

    /// Whether the node's opcode is `op` (its word compared, not decoded).
    #[inline(always)]
    pub(crate) const fn is(self, op: Opcode) -> bool {
        self.opcode_word() == op.word()
    }

    /// Whether the node is a comparison ([`super::Op::Cmp`]).
    #[inline(always)]
    pub(crate) const fn is_cmp(self) -> bool {
        self.is(Opcode::Cmp)
    }

    /// Whether the node is a scalar input ([`super::Op::Input`]).
    #[inline(always)]
    pub(crate) const fn is_input(self) -> bool {
        self.is(Opcode::Input)
    }

    /// Whether the node is a delay line ([`super::Op::Delay`]).
    #[inline(always)]
    pub(crate) const fn is_delay(self) -> bool {
        self.is(Opcode::Delay)
    }

    /// Whether the node is a distance ([`super::Op::Dist`]).
    #[inline(always)]
    pub(crate) const fn is_dist(self) -> bool {
        self.is(Opcode::Dist)
    }

    // Operands. `x` is a unary node's operand and a binary node's left one
    // (φ of `U`/`S`), `y` the right one (ψ).

    /// A unary node's operand; `∧`/`∨`'s left operand; `φ` of `U` and `S`.
    #[inline(always)]
    pub(crate) const fn x(self) -> NodeId {
        NodeId(self.0[1])
    }

    /// `∧`/`∨`'s right operand; `ψ` of `U` and `S`.
    #[inline(always)]
    pub(crate) const fn y(self) -> NodeId {
        NodeId(self.0[2])
    }

    /// A comparison's signal node.
    #[inline(always)]
    pub(crate) const fn signal(self) -> NodeId {
        NodeId(self.0[1])
    }

    /// Whether a comparison holds below its threshold ([`super::Sense::Below`]).
    #[inline(always)]
    pub(crate) const fn is_below(self) -> bool {
        self.0[2] == 0
    }

    /// A comparison's threshold.
    #[inline(always)]
    pub(crate) const fn threshold(self) -> f32 {
        f32::from_bits(self.0[3])
    }

    /// A comparison's atom rank (word 11): its place among the table's
    /// comparisons ordered by signal and threshold, which breaks ties
    /// between witnesses ([`crate::witness`]).
    #[inline(always)]
    pub(crate) const fn atom_rank(self) -> u32 {
        self.0[11]
    }

    /// A constant's value, as its bits (the value slot's word).
    #[inline(always)]
    pub(crate) const fn const_bits(self) -> u32 {
        self.0[1]
    }

    /// A delay line's length in frames.
    #[inline(always)]
    pub(crate) const fn ticks(self) -> u32 {
        self.0[2]
    }

    /// A bounded temporal node's window width, `hi − lo + 1` (wrapping: a
    /// record the loader would reject gives some width, not a panic).
    #[inline(always)]
    pub(crate) const fn width(self) -> u32 {
        self.0[4].wrapping_sub(self.0[3]).wrapping_add(1)
    }

    /// A scalar input node's input.
    #[inline(always)]
    pub(crate) const fn scalar_input(self) -> InputId {
        InputId(self.0[1])
    }

    /// A distance node's metric (`None` only for a record the loader would reject).
    #[inline(always)]
    pub(crate) fn metric(self) -> Option<Metric> {
        Metric::from_code(self.0[1])
    }

    /// A distance node's input.
    #[inline(always)]
    pub(crate) const fn dist_input(self) -> InputId {
        InputId(self.0[2])
    }

    /// A distance node's target.
    #[inline(always)]
    pub(crate) const fn target(self) -> TargetId {
        TargetId(self.0[3])
    }

    /// Whether `other` is a distance of the same input under the same metric
    /// (the monitor computes such runs together).
    #[inline(always)]
    pub(crate) fn same_distance(self, other: NodeRecord<'_>) -> bool {
        self.is_dist() && self.0[..3] == other.0[..3]
    }

    // What every node has.

    /// Offset of the node's state region in the monitor state, in words
    /// (past the value slots).
    #[inline(always)]
    pub(crate) const fn state_offset(self) -> usize {
        self.0[5] as usize
    }

    /// The node's delay in frames.
    #[inline(always)]
    pub(crate) const fn delay(self) -> u32 {
        self.0[6]
    }

    /// Slots of the node's interval ring (early verdicts).
    #[inline(always)]
    pub(crate) const fn ring_capacity(self) -> usize {
        self.0[7] as usize
    }

    /// Offset of the node's interval ring in the early state, in words.
    #[inline(always)]
    pub(crate) const fn ring_offset(self) -> usize {
        self.0[8] as usize
    }

    /// The values the node can take at a time none of whose frames has been seen.
    #[inline(always)]
    pub(crate) const fn range(self) -> Range {
        Range { lo: f32::from_bits(self.0[9]), hi: f32::from_bits(self.0[10]) }
    }
}

/// A spec record of a loaded table: root node, delay, name offset.
#[derive(Clone, Copy)]
pub(crate) struct SpecRecord<'a>(&'a [u32; SPEC_WORDS]);

impl<'a> SpecRecord<'a> {
    /// A view of `words`.
    #[inline(always)]
    pub(crate) const fn new(words: &'a [u32; SPEC_WORDS]) -> SpecRecord<'a> {
        SpecRecord(words)
    }

    /// The node whose value is the spec's robustness.
    #[inline(always)]
    pub(crate) const fn root(self) -> NodeId {
        NodeId(self.0[0])
    }

    /// Frames after time `t` at which `ρ(spec, t)` becomes final.
    #[inline(always)]
    pub(crate) const fn delay(self) -> u32 {
        self.0[1]
    }

    /// Byte offset of the spec's name in the names section.
    #[inline(always)]
    pub(crate) const fn name_offset(self) -> u32 {
        self.0[2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{Op, Sense, Window};

    #[test]
    fn every_op_encodes_to_an_opcode_that_names_it() {
        let (x, y) = (NodeId(3), NodeId(4));
        let window = Window { lo: 2, hi: 9 };
        let ops = [
            (Op::Input { input: InputId(1) }, Opcode::Input),
            (Op::Dist { metric: Metric::Cos, input: InputId(1), target: TargetId(2) }, Opcode::Dist),
            (Op::Const { value: 1.5 }, Opcode::Const),
            (Op::Cmp { signal: x, sense: Sense::Above, threshold: 0.25 }, Opcode::Cmp),
            (Op::Not { x }, Opcode::Not),
            (Op::And { x, y }, Opcode::And),
            (Op::Or { x, y }, Opcode::Or),
            (Op::Delay { x, ticks: 7 }, Opcode::Delay),
            (Op::Eventually { x, window }, Opcode::Eventually),
            (Op::Always { x, window }, Opcode::Always),
            (Op::Once { x, window }, Opcode::Once),
            (Op::Historically { x, window }, Opcode::Historically),
            (Op::OnceUnbounded { x }, Opcode::OnceUnbounded),
            (Op::HistoricallyUnbounded { x }, Opcode::HistoricallyUnbounded),
            (Op::Until { phi: x, psi: y, window }, Opcode::Until),
            (Op::Since { phi: x, psi: y, window }, Opcode::Since),
            (Op::SinceUnbounded { phi: x, psi: y }, Opcode::SinceUnbounded),
        ];
        for (op, opcode) in ops {
            let mut words = [0u32; NODE_WORDS];
            words[..5].copy_from_slice(&op.encode());
            let r = NodeRecord::new(&words);
            assert_eq!(r.opcode(), Some(opcode), "{op:?}");
            assert_eq!(Opcode::from_word(opcode.word()), Some(opcode));
            // The accessors read back what `encode` wrote.
            match op {
                Op::Input { input } => assert_eq!(r.scalar_input(), input),
                Op::Dist { metric, input, target } => {
                    assert_eq!((r.metric(), r.dist_input(), r.target()), (Some(metric), input, target));
                }
                Op::Const { value } => assert_eq!(r.const_bits(), value.to_bits()),
                Op::Cmp { signal, sense, threshold } => {
                    assert_eq!((r.signal(), r.is_below(), r.threshold()), (signal, sense == Sense::Below, threshold));
                }
                Op::Not { x } | Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => assert_eq!(r.x(), x),
                Op::And { x, y } | Op::Or { x, y } => assert_eq!((r.x(), r.y()), (x, y)),
                Op::SinceUnbounded { phi, psi } => assert_eq!((r.x(), r.y()), (phi, psi)),
                Op::Delay { x, ticks } => assert_eq!((r.x(), r.ticks()), (x, ticks)),
                Op::Eventually { x, window }
                | Op::Always { x, window }
                | Op::Once { x, window }
                | Op::Historically { x, window } => {
                    assert_eq!((r.x(), r.width()), (x, window.width()));
                }
                Op::Until { phi, psi, window } | Op::Since { phi, psi, window } => {
                    assert_eq!((r.x(), r.y(), r.width()), (phi, psi, window.width()));
                }
            }
        }
        assert_eq!(Opcode::from_word(0), None);
        assert_eq!(Opcode::from_word(0x53), None);
    }
}
