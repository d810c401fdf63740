//! Writing tables (feature `alloc`): the host compiler's half of the format.
//!
//! The builder computes every derived field (delays, state offsets, sizes,
//! target norms) with the same functions the loader checks them with, and
//! validates its own output with [`MonitorTable::from_bytes`].

use super::calibration::Calibration;
use super::op::{self, Kind, Op};
use super::range::{self, InputInfo, Range, SLOT_WORDS, TargetInfo};
use super::{
    ENDIANNESS_CHECK, HEADER_WORDS, InputId, InputKind, LABEL, MonitorTable, NodeId, SpecId, TableError, TargetId,
    VERSION,
};
use alloc::collections::BTreeMap;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// Why a table could not be built.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum BuildError {
    /// The operands of a node do not fit it (a compiler bug: delays not aligned,
    /// a past window over too short a delay, ids out of range, kinds mixed).
    BadNode {
        /// The rejected operation.
        op: Op,
        /// What is wrong.
        reason: &'static str,
    },
    /// A target's data length is not `members × rows × cols`, or is empty.
    BadTarget {
        /// The target's name.
        name: String,
    },
    /// An input's constraints do not fit its kind.
    BadInput {
        /// The input's name.
        name: String,
    },
    /// The monitor state the table needs does not fit the format's 32-bit
    /// sizes; `node` is the node whose region or ring made it overflow.
    TooLarge {
        /// The node.
        node: NodeId,
        /// What overflowed.
        what: &'static str,
    },
    /// The finished table failed validation (a builder bug).
    Invalid(TableError),
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::BadNode { op, reason } => write!(f, "cannot add node {op:?}: {reason}"),
            BuildError::BadTarget { name } => write!(f, "target `{name}` has a bad shape"),
            BuildError::BadInput { name } => write!(f, "input `{name}` has constraints that do not fit it"),
            BuildError::TooLarge { node, what } => write!(f, "{what} overflow 32 bits at node {}", node.0),
            BuildError::Invalid(e) => write!(f, "built table is invalid: {e}"),
        }
    }
}

impl core::error::Error for BuildError {}

struct TargetRecord {
    name: String,
    members: u32,
    rows: u32,
    cols: u32,
    data: Vec<f32>,
}

/// Builds a monitor table node by node; identical nodes are stored once.
///
/// ```
/// use etl_runtime::table::{InputKind, Op, Sense, TableBuilder, Window};
/// use etl_runtime::MonitorTable;
/// let mut b = TableBuilder::new();
/// let speed = b.input("speed", InputKind::Scalar);
/// let s = b.node(Op::Input { input: speed })?;
/// let slow = b.node(Op::Cmp { signal: s, sense: Sense::Below, threshold: 0.5 })?;
/// let g = b.node(Op::Always { x: slow, window: Window { lo: 0, hi: 9 } })?;
/// b.spec("slow", g);
/// let words = b.finish()?;
/// let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
/// assert_eq!(table.max_delay(), 9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Default)]
pub struct TableBuilder {
    inputs: Vec<(String, InputInfo)>,
    targets: Vec<TargetRecord>,
    /// (op, delay, range)
    nodes: Vec<(Op, u32, Range)>,
    interned: BTreeMap<[u32; 5], NodeId>,
    specs: Vec<(String, NodeId)>,
    calibrations: Vec<Calibration>,
    rate_millihz: u32,
}

impl TableBuilder {
    /// An empty builder.
    pub fn new() -> TableBuilder {
        TableBuilder::default()
    }

    /// Declares the next input; frames hold inputs in declaration order.
    pub fn input(&mut self, name: &str, kind: InputKind) -> InputId {
        self.inputs.push((name.into(), InputInfo { kind, normalized: false, bounds: Range::ALL }));
        InputId(self.inputs.len() as u32 - 1)
    }

    /// Declares the next input with its constraints: `normalized` embeddings
    /// (unit norm within [`super::NORM_TOLERANCE`]) or a bounded scalar. The
    /// monitor rejects frames that break them, and early verdicts rely on them.
    ///
    /// # Errors
    /// [`BuildError::BadInput`] for a normalized scalar, bounds on an embedding,
    /// or bounds that are NaN or reversed.
    pub fn constrained_input(
        &mut self,
        name: &str,
        kind: InputKind,
        normalized: bool,
        bounds: Range,
    ) -> Result<InputId, BuildError> {
        let scalar = kind == InputKind::Scalar;
        let unbounded = bounds.lo == f32::NEG_INFINITY && bounds.hi == f32::INFINITY;
        if (normalized && scalar)
            || (!scalar && !unbounded)
            || bounds.lo.is_nan()
            || bounds.hi.is_nan()
            || bounds.lo > bounds.hi
        {
            return Err(BuildError::BadInput { name: name.into() });
        }
        self.inputs.push((name.into(), InputInfo { kind, normalized, bounds }));
        Ok(InputId(self.inputs.len() as u32 - 1))
    }

    /// Adds a target set of `members` members, each `rows × cols` floats
    /// (`rows` is 1 for vector targets), row-major.
    ///
    /// # Errors
    /// [`BuildError::BadTarget`] if the shape is empty or does not match `data`.
    pub fn target(
        &mut self,
        name: &str,
        members: u32,
        rows: u32,
        cols: u32,
        data: Vec<f32>,
    ) -> Result<TargetId, BuildError> {
        let n = (members as usize).checked_mul(rows as usize).and_then(|n| n.checked_mul(cols as usize));
        if n != Some(data.len()) || data.is_empty() {
            return Err(BuildError::BadTarget { name: name.into() });
        }
        self.targets.push(TargetRecord { name: name.into(), members, rows, cols, data });
        Ok(TargetId(self.targets.len() as u32 - 1))
    }

    /// Adds a node (or returns the identical node added before).
    ///
    /// # Errors
    /// [`BuildError::BadNode`] if an operand is unknown, of the wrong kind, or of
    /// the wrong delay, or if a signal node follows a formula node.
    pub fn node(&mut self, op: Op) -> Result<NodeId, BuildError> {
        let key = op.encode();
        if let Some(&id) = self.interned.get(&key) {
            return Ok(id);
        }
        let bad = |reason| BuildError::BadNode { op, reason };
        if op.operands().any(|x| x.index() >= self.nodes.len()) {
            return Err(bad("operand id out of range"));
        }
        if op.kind() == Kind::Signal && self.nodes.iter().any(|(o, _, _)| o.kind() == Kind::Robustness) {
            return Err(bad("signal nodes must all be added before formula nodes"));
        }
        if let Op::Input { input } | Op::Dist { input, .. } = op
            && input.index() >= self.inputs.len()
        {
            return Err(bad("input id out of range"));
        }
        if let Op::Dist { target, .. } = op
            && target.index() >= self.targets.len()
        {
            return Err(bad("target id out of range"));
        }
        let delay = op::delay_of(&op, |x| self.nodes[x.index()].1).ok_or_else(|| bad(op::DELAYS_DO_NOT_FIT))?;
        let norms: Vec<f32> = match op {
            Op::Dist { target, .. } => {
                let t = &self.targets[target.index()];
                t.data.chunks_exact(t.cols as usize).map(crate::distance::norm).collect()
            }
            _ => Vec::new(),
        };
        let rows = match op {
            Op::Dist { target, .. } => self.targets[target.index()].rows,
            _ => 1,
        };
        let range = range::range_of(
            &op,
            |i| self.inputs[i.index()].1,
            |_| TargetInfo { rows, norms: &norms },
            |x| self.nodes[x.index()].2,
        );
        let id = NodeId(self.nodes.len() as u32);
        self.nodes.push((op, delay, range));
        self.interned.insert(key, id);
        Ok(id)
    }

    /// Nodes added so far (ids `0..node_count()`).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Each node's share of the monitor state, in words, as the finished table
    /// will have it: `(its region in the plain state, its interval ring in
    /// the early state)`, besides one value slot per node. In `u64`, so that
    /// a caller can measure a table too large to build.
    pub fn node_state_words(&self) -> Vec<(u64, u64)> {
        self.nodes
            .iter()
            .zip(self.ring_capacities())
            .map(|((op, _, _), cap)| {
                let region = op::state_words_of(op).map_or(u64::MAX, u64::from);
                (region, u64::from(cap) * u64::from(SLOT_WORDS))
            })
            .collect()
    }

    /// The delay of a node added before.
    ///
    /// # Panics
    /// If `id` was not returned by this builder.
    pub fn delay(&self, id: NodeId) -> u32 {
        self.nodes[id.index()].1
    }

    /// Interval-ring capacity of every node: its own delay, and as far back as
    /// any consumer reads it (through delay lines, which share their operand's ring).
    fn ring_capacities(&self) -> Vec<u32> {
        let base = |mut x: NodeId| {
            while let Op::Delay { x: inner, .. } = self.nodes[x.index()].0 {
                x = inner;
            }
            x
        };
        let mut cap: Vec<u32> =
            self.nodes.iter().map(|(op, delay, _)| if range::has_ring(op) { *delay } else { 0 }).collect();
        for (op, delay, _) in &self.nodes {
            if !range::has_ring(op) || matches!(op, Op::Cmp { .. }) {
                continue;
            }
            let need = range::lookback(op, *delay);
            for x in op.operands() {
                let b = base(x).index();
                cap[b] = cap[b].max(need);
            }
        }
        // A spec's root keeps one more slot, so the value that just became final
        // can still be queried (`Monitor::interval`) at the frame that closed it.
        for (_, root) in &self.specs {
            let r = root.index();
            if self.nodes[r].1 > 0 {
                cap[r] = cap[r].max(self.nodes[r].1.saturating_add(1));
            }
        }
        cap
    }

    /// Adds `x` delayed so that its delay becomes `delay` (no node if it already is).
    ///
    /// # Errors
    /// [`BuildError::BadNode`] if `x`'s delay is already larger.
    pub fn align(&mut self, x: NodeId, delay: u32) -> Result<NodeId, BuildError> {
        let have = self.delay(x);
        match delay.checked_sub(have) {
            Some(0) => Ok(x),
            Some(ticks) => self.node(Op::Delay { x, ticks }),
            None => {
                Err(BuildError::BadNode { op: Op::Delay { x, ticks: 0 }, reason: "cannot align to a smaller delay" })
            }
        }
    }

    /// Declares a spec whose robustness is node `root`.
    pub fn spec(&mut self, name: &str, root: NodeId) -> SpecId {
        self.specs.push((name.into(), root));
        SpecId(self.specs.len() as u32 - 1)
    }

    /// Records that comparison node `c.node`'s threshold came from a
    /// calibration file (informational: `etlc dump` prints it). A node may
    /// carry several records (identical predicates are one node).
    pub fn calibration(&mut self, c: Calibration) {
        if !self.calibrations.contains(&c) {
            self.calibrations.push(c);
        }
    }

    /// Records the declared frame rate (informational).
    pub fn rate_millihz(&mut self, rate: u32) {
        self.rate_millihz = rate;
    }

    /// Each comparison's atom rank (0 for other nodes): its place among the
    /// distinct atoms — (signal, threshold), the direction left out — ordered
    /// as docs/LANGUAGE.md says: scalar inputs first, then distances by input,
    /// metric and target, then by threshold. The reference evaluator's
    /// `Program::atoms` orders the same atoms the same way.
    fn atom_ranks(&self) -> Vec<u32> {
        let key = |i: usize| -> Option<((u32, u32, u32, u32), f32)> {
            let Op::Cmp { signal, threshold, .. } = self.nodes[i].0 else { return None };
            let signal = match self.nodes.get(signal.index())?.0 {
                Op::Input { input } => (0, input.0, 0, 0),
                Op::Dist { metric, input, target } => (1, input.0, metric.code(), target.0),
                _ => return None,
            };
            Some((signal, threshold))
        };
        let order =
            |a: &((u32, u32, u32, u32), f32), b: &((u32, u32, u32, u32), f32)| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1));
        let mut atoms: Vec<_> = (0..self.nodes.len()).filter_map(key).collect();
        atoms.sort_by(order);
        atoms.dedup_by(|a, b| order(a, b).is_eq());
        (0..self.nodes.len())
            .map(|i| key(i).map_or(0, |k| atoms.binary_search_by(|a| order(a, &k)).unwrap_or(0) as u32))
            .collect()
    }

    /// Writes the table, validates it, and returns its words.
    ///
    /// # Errors
    /// [`BuildError::TooLarge`] if the state sizes overflow 32 bits;
    /// [`BuildError::Invalid`] if the result fails validation.
    pub fn finish(self) -> Result<Vec<u32>, BuildError> {
        let mut names: Vec<u32> = Vec::new();
        let mut name = |s: &str| -> u32 {
            let offset = names.len() as u32 * 4;
            names.push(s.len() as u32);
            let mut bytes = s.as_bytes().to_vec();
            bytes.resize(s.len().div_ceil(4) * 4, 0);
            names.extend(bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])));
            offset
        };
        let mut w: Vec<u32> = Vec::new();
        w.extend(LABEL.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])));
        // The checksum word is written last, by `seal`.
        w.extend([ENDIANNESS_CHECK, VERSION, 0]);
        let frame_len: usize = self.inputs.iter().map(|(_, i)| i.kind.len()).sum();
        let mut state = self.nodes.len() as u32;
        let mut early = 0u32;
        let mut node_words = Vec::new();
        let ranks = self.atom_ranks();
        for (i, (&(op, delay, range), cap)) in self.nodes.iter().zip(self.ring_capacities()).enumerate() {
            let too_large = |what| BuildError::TooLarge { node: NodeId(i as u32), what };
            node_words.extend(op.encode());
            node_words.extend([state, delay, cap, early, range.lo.to_bits(), range.hi.to_bits(), ranks[i]]);
            let region = op::state_words_of(&op).ok_or(too_large("state words"))?;
            state = state.checked_add(region).ok_or(too_large("state words"))?;
            let ring = cap.checked_mul(SLOT_WORDS).ok_or(too_large("early state words"))?;
            early = early.checked_add(ring).ok_or(too_large("early state words"))?;
        }
        state
            .checked_add(early)
            .ok_or(BuildError::TooLarge { node: NodeId(0), what: "state words with early verdicts" })?;
        let max_delay =
            self.specs.iter().map(|&(_, r)| self.nodes.get(r.index()).map_or(0, |n| n.1)).max().unwrap_or(0);
        let mut data: Vec<f32> = Vec::new();
        let mut target_words = Vec::new();
        for t in &self.targets {
            let data_at = data.len() as u32;
            data.extend_from_slice(&t.data);
            let norms_at = data.len() as u32;
            data.extend(t.data.chunks_exact(t.cols as usize).map(crate::distance::norm));
            target_words.extend([t.members, t.rows, t.cols, data_at, norms_at, name(&t.name)]);
        }
        let mut input_words = Vec::new();
        let mut offset = 0;
        for (n, info) in &self.inputs {
            let kind = &info.kind;
            let (k, rows, cols) = match *kind {
                InputKind::Scalar => (0, 1, 1),
                InputKind::Vector { dims } => (1, 1, dims),
                InputKind::Patches { patches, dims } => (2, patches, dims),
            };
            input_words.extend([
                k,
                rows,
                cols,
                offset,
                name(n),
                u32::from(info.normalized),
                info.bounds.lo.to_bits(),
                info.bounds.hi.to_bits(),
            ]);
            offset += kind.len() as u32;
        }
        let mut spec_words = Vec::new();
        for (n, root) in &self.specs {
            let delay = self.nodes.get(root.index()).map_or(0, |n| n.1);
            spec_words.extend([root.0, delay, name(n)]);
        }
        w.extend([
            self.inputs.len() as u32,
            self.targets.len() as u32,
            self.nodes.len() as u32,
            self.specs.len() as u32,
            frame_len as u32,
            state,
            max_delay,
            data.len() as u32,
            names.len() as u32,
            self.rate_millihz,
            early,
            self.calibrations.len() as u32,
        ]);
        debug_assert_eq!(w.len(), HEADER_WORDS);
        w.extend(input_words);
        w.extend(target_words);
        w.extend(node_words);
        w.extend(spec_words);
        w.extend(data.iter().map(|f| f.to_bits()));
        w.extend(names);
        let mut calibrations = self.calibrations;
        calibrations.sort_by_key(|c| c.node);
        w.extend(calibrations.iter().flat_map(Calibration::encode));
        super::seal(&mut w);
        MonitorTable::from_bytes(bytemuck::cast_slice(&w)).map_err(BuildError::Invalid)?;
        Ok(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{Sense, Window};

    /// The table behind `doc_example_table()`.
    pub(crate) fn slow_table() -> Vec<u32> {
        let mut b = TableBuilder::new();
        let speed = b.input("speed", InputKind::Scalar);
        let s = b.node(Op::Input { input: speed }).unwrap();
        let slow = b.node(Op::Cmp { signal: s, sense: Sense::Below, threshold: 0.5 }).unwrap();
        let g = b.node(Op::Always { x: slow, window: Window { lo: 0, hi: 9 } }).unwrap();
        b.spec("slow", g);
        b.finish().unwrap()
    }

    #[test]
    fn doc_table_is_what_the_builder_writes() {
        assert_eq!(crate::doc_example_table().as_slice(), slow_table().as_slice(), "{:?}", slow_table());
    }

    #[test]
    fn identical_nodes_are_shared() {
        let mut b = TableBuilder::new();
        let speed = b.input("speed", InputKind::Scalar);
        let s1 = b.node(Op::Input { input: speed }).unwrap();
        let s2 = b.node(Op::Input { input: speed }).unwrap();
        assert_eq!(s1, s2);
    }

    #[test]
    fn misaligned_operands_are_refused() {
        let mut b = TableBuilder::new();
        let speed = b.input("speed", InputKind::Scalar);
        let s = b.node(Op::Input { input: speed }).unwrap();
        let p = b.node(Op::Cmp { signal: s, sense: Sense::Below, threshold: 0.5 }).unwrap();
        let f = b.node(Op::Eventually { x: p, window: Window { lo: 0, hi: 3 } }).unwrap();
        assert!(matches!(b.node(Op::And { x: p, y: f }), Err(BuildError::BadNode { .. })));
        let p3 = b.align(p, 3).unwrap();
        assert!(b.node(Op::And { x: p3, y: f }).is_ok());
    }
}
