//! Loading and validating a table: everything `Monitor::step` relies on is
//! checked here, and nothing here panics, whatever the bytes.

use super::Metric;
use super::calibration::{CALIBRATION_WORDS, Calibration};
use super::layout::{Layout, Section};
use super::op::{self, Kind, Op};
use super::range::{self, Range, SLOT_WORDS, TargetInfo};
use super::{
    ENDIANNESS_CHECK, HEADER_WORDS, INPUT_WORDS, InputKind, LABEL, MonitorTable, NODE_WORDS, SPEC_WORDS, TARGET_WORDS,
    VERSION,
};
use core::fmt;

/// Why a byte slice is not a valid monitor table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum TableError {
    /// Fewer bytes than the header, or than the sections the header declares.
    TooShort {
        /// Bytes needed.
        needed: usize,
        /// Bytes given.
        found: usize,
    },
    /// The slice does not start at a 4-byte boundary (copy it into a `u32` buffer).
    Misaligned,
    /// The label is not `ETLTABLE`.
    BadLabel,
    /// The endianness check word is wrong: a table written in another byte order.
    BadEndianness,
    /// A format version this crate does not read.
    UnsupportedVersion {
        /// The version in the table.
        found: u32,
        /// The version this crate reads.
        supported: u32,
    },
    /// The checksum in the header is not the table's: it was changed after it
    /// was written (a flipped bit, a truncated or edited file).
    BadChecksum {
        /// The checksum in the header.
        declared: u32,
        /// The checksum of the table's words.
        computed: u32,
    },
    /// A size computed from the header does not fit in memory.
    Overflow {
        /// What was being computed.
        what: &'static str,
    },
    /// A header field disagrees with the sections.
    HeaderMismatch {
        /// The field.
        field: &'static str,
        /// Its value in the header.
        declared: u32,
        /// The value computed from the sections.
        computed: u32,
    },
    /// A record is malformed.
    Invalid {
        /// The section: "input", "target", "node", "spec", "name" or "calibration".
        section: &'static str,
        /// The record's index in its section.
        index: u32,
        /// What is wrong with it.
        reason: &'static str,
    },
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            TableError::TooShort { needed, found } => {
                write!(f, "table truncated: needs {needed} bytes, found {found}")
            }
            TableError::Misaligned => f.write_str("table bytes are not 4-byte aligned"),
            TableError::BadLabel => f.write_str("not a monitor table (bad label)"),
            TableError::BadEndianness => f.write_str("table was written in another byte order"),
            TableError::UnsupportedVersion { found, supported } if found < supported => write!(
                f,
                "table format version {found} is older than this build's ({supported}): compile the spec again with `etlc compile`"
            ),
            TableError::UnsupportedVersion { found, supported } => {
                write!(f, "table format version {found} is newer than this build reads ({supported}): update etl")
            }
            TableError::BadChecksum { declared, computed } => write!(
                f,
                "table checksum mismatch (header {declared:#010x}, contents {computed:#010x}): the file was changed or damaged after it was written"
            ),
            TableError::Overflow { what } => {
                write!(f, "table declares sizes that overflow ({what})")
            }
            TableError::HeaderMismatch { field, declared, computed } => {
                write!(f, "table header declares {field} = {declared}, but the sections give {computed}")
            }
            TableError::Invalid { section, index, reason } => {
                write!(f, "{section} {index} is invalid: {reason}")
            }
        }
    }
}

impl core::error::Error for TableError {}

pub(crate) fn input_kind(kind: u32, rows: u32, cols: u32) -> Option<InputKind> {
    match (kind, rows, cols) {
        (0, 1, 1) => Some(InputKind::Scalar),
        (1, 1, dims) if dims > 0 => Some(InputKind::Vector { dims }),
        (2, patches, dims) if patches > 0 && dims > 0 => Some(InputKind::Patches { patches, dims }),
        _ => None,
    }
}

/// The name stored at byte `offset` of the names section: a `u32` byte length,
/// then UTF-8 bytes. `offset` must be a multiple of 4.
pub(crate) fn name_at(words: &[u32], names: Section, offset: u32) -> Option<&str> {
    if !offset.is_multiple_of(4) {
        return None;
    }
    let section = words.get(names.start..names.end())?;
    let at = (offset / 4) as usize;
    let len = *section.get(at)? as usize;
    let bytes: &[u8] = bytemuck::cast_slice(section.get(at + 1..)?);
    core::str::from_utf8(bytes.get(..len)?).ok()
}

fn mul(a: usize, b: usize, what: &'static str) -> Result<usize, TableError> {
    a.checked_mul(b).ok_or(TableError::Overflow { what })
}

fn add(a: usize, b: usize, what: &'static str) -> Result<usize, TableError> {
    a.checked_add(b).ok_or(TableError::Overflow { what })
}

fn invalid(section: &'static str, index: usize, reason: &'static str) -> TableError {
    TableError::Invalid { section, index: index as u32, reason }
}

fn check_header(field: &'static str, declared: u32, computed: usize) -> Result<(), TableError> {
    if declared as usize == computed {
        Ok(())
    } else {
        Err(TableError::HeaderMismatch { field, declared, computed: computed.min(u32::MAX as usize) as u32 })
    }
}

impl<'a> MonitorTable<'a> {
    /// Loads and validates a table, returning it with the number of bytes it
    /// occupies (a table may be followed by other data).
    ///
    /// Never panics, for any input. The slice must be 4-byte aligned: read files
    /// into a `Vec<u32>` (or an aligned static) rather than a `Vec<u8>`.
    ///
    /// # Errors
    /// A [`TableError`] saying what is wrong: truncation, misalignment, wrong
    /// label, byte order or version, sizes that overflow, or a record that breaks
    /// an invariant (ids out of range, operands after their users, misaligned
    /// delays, state regions that do not tile the declared state, non-finite
    /// thresholds or target values, wrong target norms, dimension mismatches).
    pub fn from_bytes(bytes: &'a [u8]) -> Result<(MonitorTable<'a>, usize), TableError> {
        let header_bytes = HEADER_WORDS * 4;
        if bytes.len() < header_bytes {
            return Err(TableError::TooShort { needed: header_bytes, found: bytes.len() });
        }
        let usable = bytes.len() / 4 * 4;
        let words: &[u32] = bytemuck::try_cast_slice(&bytes[..usable]).map_err(|_| TableError::Misaligned)?;
        let h = &words[..HEADER_WORDS];
        if bytemuck::cast_slice::<u32, u8>(&h[0..2]) != LABEL {
            return Err(TableError::BadLabel);
        }
        if h[2] != ENDIANNESS_CHECK {
            return Err(TableError::BadEndianness);
        }
        if h[3] != VERSION {
            return Err(TableError::UnsupportedVersion { found: h[3], supported: VERSION });
        }
        let count = |i: usize| h[i] as usize;
        let mut at = HEADER_WORDS;
        let mut section = |len: usize, stride: usize, what: &'static str| -> Result<Section, TableError> {
            let s = Section { start: at, len, stride };
            at = add(at, mul(len, stride, what)?, what)?;
            Ok(s)
        };
        let mut layout = Layout {
            inputs: section(count(5), INPUT_WORDS, "input count × input size")?,
            targets: section(count(6), TARGET_WORDS, "target count × target size")?,
            nodes: section(count(7), NODE_WORDS, "node count × node size")?,
            specs: section(count(8), SPEC_WORDS, "spec count × spec size")?,
            target_data: section(count(12), 1, "target data words")?,
            names: section(count(13), 1, "name words")?,
            calibrations: section(count(16), CALIBRATION_WORDS, "calibration count × calibration size")?,
            rate_millihz: h[14],
            ..Layout::default()
        };
        layout.total_words = at;
        let needed = mul(at, 4, "table size in bytes")?;
        if words.len() < at {
            return Err(TableError::TooShort { needed, found: bytes.len() });
        }
        let words = &words[..at];
        // Before any record is read: a flipped bit must not load as another
        // table (a changed threshold, target value or root).
        let computed = super::table_checksum(words);
        if computed != h[super::CHECKSUM_WORD] {
            return Err(TableError::BadChecksum { declared: h[super::CHECKSUM_WORD], computed });
        }
        let table = MonitorTable { words, layout };
        layout.frame_len = table.validate_inputs()?;
        layout.declarations = (0..table.input_count()).any(|i| {
            let info = table.input_info(super::InputId(i as u32));
            info.normalized || info.bounds != Range::ALL
        });
        if layout.frame_len > u32::MAX as usize {
            return Err(TableError::Overflow { what: "frame length" });
        }
        check_header("frame length", h[9], layout.frame_len)?;
        table.validate_targets()?;
        let table = MonitorTable { words, layout };
        let (signals, state_words, early_words, early_scratch) = table.validate_nodes()?;
        layout.signals = signals;
        layout.state_words = state_words;
        layout.early_words = early_words;
        layout.early_scratch_bounds = early_scratch;
        check_header("state words", h[10], state_words)?;
        check_header("early state words", h[15], early_words)?;
        let table = MonitorTable { words, layout };
        layout.max_delay = table.validate_specs()?;
        check_header("max delay", h[11], layout.max_delay as usize)?;
        layout.closed_specs = MonitorTable { words, layout }.find_closed_specs();
        layout.witness_keys = crate::witness::KeyWidth::of(&MonitorTable { words, layout });
        table.validate_calibrations()?;
        Ok((MonitorTable { words, layout }, needed))
    }

    fn checked_name(&self, section: &'static str, index: usize, offset: u32) -> Result<(), TableError> {
        let name = name_at(self.words, self.layout.names, offset)
            .ok_or_else(|| invalid(section, index, "name is out of range or not UTF-8"))?;
        if !super::is_valid_name(name) {
            return Err(invalid(
                section,
                index,
                "name is not an identifier (ASCII letters, digits, `_`; at most 128 bytes)",
            ));
        }
        Ok(())
    }

    fn validate_inputs(&self) -> Result<usize, TableError> {
        let mut frame_len = 0usize;
        for i in 0..self.input_count() {
            let r = self.record(self.layout.inputs, i);
            let kind = input_kind(r[0], r[1], r[2]).ok_or_else(|| invalid("input", i, "bad kind or shape"))?;
            if r[3] as usize != frame_len {
                return Err(invalid("input", i, "frame offset does not follow the previous input"));
            }
            let (lo, hi) = (f32::from_bits(r[6]), f32::from_bits(r[7]));
            let scalar = kind == InputKind::Scalar;
            if r[5] > 1 || (r[5] == 1 && scalar) {
                return Err(invalid("input", i, "bad flags (only embeddings can be normalized)"));
            }
            if lo.is_nan() || hi.is_nan() || lo > hi || (!scalar && (lo, hi) != (f32::NEG_INFINITY, f32::INFINITY)) {
                return Err(invalid("input", i, "bad bounds (only scalars can be bounded, lo <= hi)"));
            }
            self.checked_name("input", i, r[4])?;
            let len = match kind {
                InputKind::Patches { patches, dims } => mul(patches as usize, dims as usize, "patches × dims")?,
                _ => kind.len(),
            };
            frame_len = add(frame_len, len, "frame length")?;
        }
        Ok(frame_len)
    }

    fn validate_targets(&self) -> Result<(), TableError> {
        let data = self.layout.target_data;
        let floats: &[f32] = bytemuck::cast_slice(&self.words[data.start..data.end()]);
        for i in 0..self.target_count() {
            let r = self.record(self.layout.targets, i);
            let (members, rows, cols) = (r[0] as usize, r[1] as usize, r[2] as usize);
            if members == 0 || rows == 0 || cols == 0 {
                return Err(invalid("target", i, "empty shape"));
            }
            let row_count = mul(members, rows, "target rows")?;
            let n = mul(row_count, cols, "target floats")?;
            let values = r[3] as usize;
            let norms = r[4] as usize;
            let values = floats
                .get(values..add(values, n, "target data end")?)
                .ok_or_else(|| invalid("target", i, "data lies outside the target data section"))?;
            let norms = floats
                .get(norms..add(norms, row_count, "target norms end")?)
                .ok_or_else(|| invalid("target", i, "norms lie outside the target data section"))?;
            if values.iter().any(|v| !v.is_finite()) {
                return Err(invalid("target", i, "non-finite value"));
            }
            for (row, norm) in values.chunks_exact(cols).zip(norms) {
                if crate::distance::norm(row).to_bits() != norm.to_bits() {
                    return Err(invalid("target", i, "stored norm does not match the data"));
                }
            }
            self.checked_name("target", i, r[5])?;
        }
        Ok(())
    }

    /// Returns (signal node count, state words, early state words, early scratch bounds).
    fn validate_nodes(&self) -> Result<(usize, usize, usize, usize), TableError> {
        let n = self.node_count();
        let mut state = n; // one value slot per node comes first
        let mut early = 0usize;
        let mut scratch = 0usize;
        let mut signals = 0;
        // The most any interval ring may need: a root's delay + 1, or what a
        // consumer reads back (checked below, so that a crafted capacity
        // cannot make the early state balloon past what the windows explain).
        let mut max_need = 0u32;
        let kind_of = |i: usize| -> Kind {
            // Only called for operands already validated.
            Op::decode(self.record(self.layout.nodes, i)).map_or(Kind::Robustness, |op| op.kind())
        };
        for i in 0..n {
            let r = self.record(self.layout.nodes, i);
            let op = Op::decode(r).ok_or_else(|| invalid("node", i, "unknown opcode or bad window"))?;
            if op.encode() != r[..5] {
                return Err(invalid("node", i, "unused operand words must be zero"));
            }
            match op {
                // Only a tie-breaker between witnesses: any rank in range
                // gives each witness a leaf whose value is the verdict's.
                Op::Cmp { .. } if r[11] > crate::witness::Witness::MAX_RANK => {
                    return Err(invalid("node", i, "atom rank out of range"));
                }
                Op::Cmp { .. } => {}
                _ if r[11] != 0 => return Err(invalid("node", i, "word 11 must be zero but for a comparison")),
                _ => {}
            }
            let mut operands = op.operands();
            if operands.any(|x| x.index() >= i) {
                return Err(invalid("node", i, "operand does not come before the node"));
            }
            match op.kind() {
                Kind::Signal if signals != i => {
                    return Err(invalid("node", i, "signal nodes must come before all others"));
                }
                Kind::Signal => signals += 1,
                Kind::Robustness => {}
            }
            self.validate_op(i, &op, &kind_of)?;
            let delay = op::delay_of(&op, |x| self.node_delay(x))
                .ok_or_else(|| invalid("node", i, "operand delays do not fit the node"))?;
            if delay != r[6] {
                return Err(invalid("node", i, "stored delay is wrong"));
            }
            if r[5] as usize != state {
                return Err(invalid("node", i, "state offset does not follow the previous node's region"));
            }
            let words = op::state_words_of(&op).ok_or(TableError::Overflow { what: "node state words" })?;
            state = add(state, words as usize, "state words")?;
            self.validate_early(i, &op, delay)?;
            if range::has_ring(&op) {
                max_need = max_need.max(delay.saturating_add(1)).max(range::lookback(&op, delay));
                scratch = scratch.max(range::sweep_bounds(&op, delay));
            }
            if r[8] as usize != early {
                return Err(invalid("node", i, "early-state offset does not follow the previous node's ring"));
            }
            early =
                add(early, mul(r[7] as usize, SLOT_WORDS as usize, "ring slots × slot size")?, "early state words")?;
        }
        if state > u32::MAX as usize || early > u32::MAX as usize || scratch > u32::MAX as usize / 3 {
            return Err(TableError::Overflow { what: "state words" });
        }
        for i in 0..n {
            let r = self.record(self.layout.nodes, i);
            if r[7] > max_need {
                return Err(invalid("node", i, "interval ring longer than any window of the table needs"));
            }
        }
        Ok((signals, state, early, scratch))
    }

    /// A node's range is what its operands' ranges give, and its operands'
    /// interval rings reach back as far as its interval pass reads.
    fn validate_early(&self, i: usize, op: &Op, delay: u32) -> Result<(), TableError> {
        let r = self.record(self.layout.nodes, i);
        let stored = Range { lo: f32::from_bits(r[9]), hi: f32::from_bits(r[10]) };
        let range_at = |x: super::NodeId| self.node_range(x);
        let target = |t: super::TargetId| {
            let e = self.embeddings(t);
            TargetInfo { rows: e.rows, norms: e.norms }
        };
        let computed = range::range_of(op, |x| self.input_info(x), target, range_at);
        if computed.lo.to_bits() != stored.lo.to_bits() || computed.hi.to_bits() != stored.hi.to_bits() {
            return Err(invalid("node", i, "stored range differs from the one its operands give"));
        }
        let cap = r[7];
        if !range::has_ring(op) {
            if cap != 0 {
                return Err(invalid("node", i, "signals and delay lines have no interval ring"));
            }
        } else if cap < delay {
            return Err(invalid("node", i, "interval ring shorter than the node's delay"));
        }
        if range::has_ring(op) && !matches!(op, Op::Cmp { .. }) {
            let need = range::lookback(op, delay);
            for x in op.operands() {
                if (self.node_ring_capacity(self.base(x)) as u32) < need {
                    return Err(invalid("node", i, "an operand's interval ring is too short for this node"));
                }
            }
        }
        Ok(())
    }

    fn validate_op(&self, i: usize, op: &Op, kind_of: &dyn Fn(usize) -> Kind) -> Result<(), TableError> {
        let robustness = |x: super::NodeId| kind_of(x.index()) == Kind::Robustness;
        match *op {
            Op::Input { input } => {
                let kind = self.input_kind_checked(i, input)?;
                if kind != InputKind::Scalar {
                    return Err(invalid("node", i, "input node reads a non-scalar input"));
                }
            }
            Op::Dist { metric, input, target } => {
                let kind = self.input_kind_checked(i, input)?;
                if target.index() >= self.target_count() {
                    return Err(invalid("node", i, "target id out of range"));
                }
                let r = self.record(self.layout.targets, target.index());
                let (rows, cols) = (r[1], r[2]);
                let fits = match (metric, kind) {
                    (Metric::Chamfer, InputKind::Patches { dims, .. }) => cols == dims,
                    (Metric::Chamfer, _) => false,
                    (_, InputKind::Vector { dims }) => rows == 1 && cols == dims,
                    (_, _) => false,
                };
                if !fits {
                    return Err(invalid("node", i, "metric, input and target shapes do not fit"));
                }
            }
            // Robustness values are never NaN nor `−0.0` (`crate::robustness`):
            // the witness pass's order keys rely on it.
            Op::Const { value } if value.is_nan() => {
                return Err(invalid("node", i, "NaN constant"));
            }
            Op::Const { value } if value.to_bits() == (-0.0f32).to_bits() => {
                return Err(invalid("node", i, "negative-zero constant"));
            }
            Op::Cmp { signal, threshold, .. } => {
                if kind_of(signal.index()) != Kind::Signal {
                    return Err(invalid("node", i, "comparison operand is not a signal"));
                }
                if !threshold.is_finite() {
                    return Err(invalid("node", i, "non-finite threshold"));
                }
            }
            Op::Delay { ticks: 0, .. } => return Err(invalid("node", i, "zero-tick delay")),
            _ => {
                if !op.operands().all(robustness) {
                    return Err(invalid("node", i, "operand is a signal, not a formula"));
                }
            }
        }
        Ok(())
    }

    fn input_kind_checked(&self, i: usize, input: super::InputId) -> Result<InputKind, TableError> {
        if input.index() >= self.input_count() {
            return Err(invalid("node", i, "input id out of range"));
        }
        let r = self.record(self.layout.inputs, input.index());
        input_kind(r[0], r[1], r[2]).ok_or_else(|| invalid("node", i, "bad input"))
    }

    fn validate_calibrations(&self) -> Result<(), TableError> {
        let mut last = 0;
        for i in 0..self.layout.calibrations.len {
            let r = self.record(self.layout.calibrations, i);
            let c = r
                .first_chunk::<CALIBRATION_WORDS>()
                .and_then(Calibration::decode)
                .ok_or_else(|| invalid("calibration", i, "bad mode, α outside (0, 1), or a family of 0"))?;
            if c.node.index() >= self.node_count() {
                return Err(invalid("calibration", i, "node out of range"));
            }
            if !matches!(self.node(c.node), Op::Cmp { .. }) {
                return Err(invalid("calibration", i, "node is not a comparison"));
            }
            if c.node.0 < last {
                return Err(invalid("calibration", i, "records are not in node order"));
            }
            last = c.node.0;
        }
        Ok(())
    }

    fn validate_specs(&self) -> Result<u32, TableError> {
        let mut max_delay = 0;
        for i in 0..self.spec_count() {
            let r = self.record(self.layout.specs, i);
            let root = r[0] as usize;
            if root >= self.node_count() {
                return Err(invalid("spec", i, "root node out of range"));
            }
            let op = self.node(super::NodeId(r[0]));
            if op.kind() != Kind::Robustness {
                return Err(invalid("spec", i, "root node is a signal, not a formula"));
            }
            if self.node_delay(super::NodeId(r[0])) != r[1] {
                return Err(invalid("spec", i, "stored delay differs from its root node's"));
            }
            // Early verdicts read the root's own interval ring, one slot past its delay.
            if !range::has_ring(&op) {
                return Err(invalid("spec", i, "root node is a delay line"));
            }
            if r[1] > 0 && (self.node_ring_capacity(super::NodeId(r[0])) as u32) <= r[1] {
                return Err(invalid("spec", i, "root node's interval ring is shorter than its delay + 1"));
            }
            self.checked_name("spec", i, r[2])?;
            max_delay = max_delay.max(r[1]);
        }
        Ok(max_delay)
    }
}
