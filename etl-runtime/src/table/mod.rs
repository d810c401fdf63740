//! The monitor table: a flat, versioned, validated binary artifact.
//!
//! The byte layout is described in `docs/FORMAT.md`. [`MonitorTable::from_bytes`]
//! checks every invariant the stepping code relies on, so [`crate::Monitor`] can
//! trust a loaded table and still never panics.

#[cfg(feature = "alloc")]
mod builder;
mod calibration;
mod checksum;
mod closed;
mod layout;
mod op;
mod range;
mod record;
mod validate;

#[cfg(feature = "alloc")]
pub use builder::{BuildError, TableBuilder};
pub use calibration::{CALIBRATION_WORDS, Calibration, CalibrationMode};
pub use checksum::{CHECKSUM_WORD, crc32, seal, table_checksum};
pub use op::{DELAYS_DO_NOT_FIT, MAX_FRAMES, NODE_WORDS, Op, Sense, Window};
pub(crate) use record::{NodeRecord, Opcode, SpecRecord};
// Facts about a distance live with the distances; a table names them.
pub use crate::distance::{Embeddings, Metric};
pub(crate) use range::InputInfo;
pub use range::{NORM_TOLERANCE, Range, SLOT_WORDS};
pub use validate::TableError;

/// The label at the start of every table.
pub const LABEL: [u8; 8] = *b"ETLTABLE";
/// Written as a native `u32`; reads back as this value only in little-endian order.
pub const ENDIANNESS_CHECK: u32 = 0x0000_FEFF;
/// The format version this crate reads and writes. Bumped on every format change.
pub const VERSION: u32 = 6;
/// The longest name (input, target, spec) a table may hold, in bytes.
pub const MAX_NAME_BYTES: usize = 128;

/// Whether `name` may name an input, a target or a spec: what the spec
/// language's identifiers allow — an ASCII letter or `_`, then letters,
/// digits and `_`, at most [`MAX_NAME_BYTES`] — so that a name printed in a CSV
/// header, a dump or generated Rust can never be more than a name.
///
/// ```
/// use etl_runtime::table::is_valid_name;
/// assert!(is_valid_name("reach_avoid") && is_valid_name("_z2"));
/// assert!(!is_valid_name("") && !is_valid_name("2z") && !is_valid_name("a,b") && !is_valid_name("x\n}"));
/// ```
pub fn is_valid_name(name: &str) -> bool {
    let mut bytes = name.bytes();
    name.len() <= MAX_NAME_BYTES
        && bytes.next().is_some_and(|b| b.is_ascii_alphabetic() || b == b'_')
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'_')
}
/// Words in the fixed header.
pub const HEADER_WORDS: usize = 17;
/// Words per input record: kind, rows, cols, frame offset, name, flags
/// (bit 0: normalized), lower bound, upper bound.
pub const INPUT_WORDS: usize = 8;
/// Words per target record: members, rows, cols, data offset, norms offset, name.
pub const TARGET_WORDS: usize = 6;
/// Words per spec record: root node, delay, name.
pub const SPEC_WORDS: usize = 3;

macro_rules! id {
    ($(#[$m:meta])* $name:ident) => {
        $(#[$m])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub u32);
        impl $name {
            /// The id as an index.
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}
id!(
    /// Index of a node in evaluation order.
    NodeId
);
id!(
    /// Index of an input, in declaration order.
    InputId
);
id!(
    /// Index of a target embedding (or target set).
    TargetId
);
id!(
    /// Index of a spec.
    SpecId
);

/// The shape of one input's per-frame value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InputKind {
    /// One `f32`.
    Scalar,
    /// An embedding of `dims` floats.
    Vector {
        /// Number of floats.
        dims: u32,
    },
    /// A set of `patches` embeddings of `dims` floats each, row-major.
    Patches {
        /// Number of patches.
        patches: u32,
        /// Floats per patch.
        dims: u32,
    },
}

impl InputKind {
    /// Number of floats this input occupies in a frame.
    pub fn len(self) -> usize {
        match self {
            InputKind::Scalar => 1,
            InputKind::Vector { dims } => dims as usize,
            // Saturating: on 32-bit targets the product can exceed usize; the
            // loader rejects such inputs before anything indexes with it.
            InputKind::Patches { patches, dims } => (patches as usize).saturating_mul(dims as usize),
        }
    }
    /// Whether the input occupies no floats (never true in a valid table).
    pub fn is_empty(self) -> bool {
        self.len() == 0
    }
}

/// An input of a loaded table.
#[derive(Clone, Copy, Debug)]
pub struct Input<'a> {
    /// Its name in the spec.
    pub name: &'a str,
    /// Its shape.
    pub kind: InputKind,
    /// Offset of its first float in a frame.
    pub offset: usize,
    /// Declared `normalized`: each embedding (each patch) has norm 1 within
    /// [`NORM_TOLERANCE`]; frames that do not are rejected.
    pub normalized: bool,
    /// Declared bounds of a scalar (`in [lo, hi]`; unbounded otherwise);
    /// frames outside them are rejected.
    pub bounds: Range,
}

/// A target (or target set) of a loaded table.
#[derive(Clone, Copy, Debug)]
pub struct Target<'a> {
    /// Its name in the spec.
    pub name: &'a str,
    /// Its values.
    pub embeddings: Embeddings<'a>,
}

/// The target of record `r` over the target data section `floats` (the
/// loader checked that its data and norms lie inside; if not, empty).
#[inline]
pub(crate) fn target_embeddings<'a>(r: &[u32; TARGET_WORDS], floats: &'a [f32]) -> Embeddings<'a> {
    let &[members, rows, cols, data, norms, _] = r;
    let n = members as usize * rows as usize;
    let (data, norms) = (data as usize, norms as usize);
    Embeddings {
        members,
        rows,
        cols,
        data: floats.get(data..data + n * cols as usize).unwrap_or(&[]),
        norms: floats.get(norms..norms + n).unwrap_or(&[]),
    }
}

/// A spec of a loaded table.
#[derive(Clone, Copy, Debug)]
pub struct Spec<'a> {
    /// Its name.
    pub name: &'a str,
    /// The node whose value is the spec's robustness.
    pub root: NodeId,
    /// Frames after time `t` at which `ρ(spec, t)` becomes final.
    pub delay: u32,
}

/// Word offsets of the parts of a monitor's state ([`MonitorTable::state_layout`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct StateLayout {
    /// The witness state (with witnesses), after the node state and the interval rings.
    pub witness: usize,
    /// The early-witness rings (with both), after the witness state.
    pub early_witness: usize,
    /// The interval pass's scratch (with early verdicts).
    pub scratch: usize,
    /// The closed windows' states (early verdicts, if any spec has one):
    /// [`crate::monitor::CLOSED_WORDS`] a closed spec, then (`closed_marks`)
    /// a bit per node marking the nodes they keep.
    pub closed: usize,
    pub closed_marks: usize,
    /// After the marks, the rings whose final values a frame writes
    /// ([`crate::monitor::final_rings_words`]), then each window over an
    /// open operand's extrema of its operand's final values
    /// ([`crate::monitor::nested_words`]), in spec order.
    pub final_rings: usize,
    /// After those, each past window over an open operand's extrema
    /// ([`crate::monitor::past_words`]), in node order.
    pub past: usize,
    /// The whole state.
    pub total: usize,
}

/// A validated monitor table, borrowing the bytes it was loaded from.
///
/// ```
/// # fn main() -> Result<(), etl_runtime::table::TableError> {
/// # let words = etl_runtime::doc_example_table();
/// # let bytes: &[u8] = bytemuck::cast_slice(&words);
/// use etl_runtime::MonitorTable;
/// let (table, used) = MonitorTable::from_bytes(bytes)?;
/// assert_eq!(used, bytes.len());
/// println!("{} specs, {} bytes of state", table.specs().count(), table.state_bytes());
/// # Ok(()) }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct MonitorTable<'a> {
    pub(crate) words: &'a [u32],
    pub(crate) layout: layout::Layout,
}

impl<'a> MonitorTable<'a> {
    /// Number of inputs.
    pub fn input_count(&self) -> usize {
        self.layout.inputs.len
    }
    /// Number of targets.
    pub fn target_count(&self) -> usize {
        self.layout.targets.len
    }
    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.layout.nodes.len
    }
    /// Number of specs.
    pub fn spec_count(&self) -> usize {
        self.layout.specs.len
    }
    /// Floats in one frame: all inputs in declaration order.
    pub fn frame_len(&self) -> usize {
        self.layout.frame_len
    }
    /// Words of caller-supplied state [`crate::Monitor::new`] needs.
    pub fn state_words(&self) -> usize {
        self.layout.state_words
    }
    /// Words of caller-supplied state [`crate::Monitor::with_early_verdicts`]
    /// needs: [`MonitorTable::state_words`], the interval rings, and the
    /// scratch of the interval pass (its window sweeps: a window element for
    /// each time the widest node reads).
    pub fn state_words_with_early(&self) -> usize {
        self.state_words_for(crate::Options { early: true, witnesses: false })
    }
    /// Words of caller-supplied state [`crate::Monitor::with_options`] needs:
    /// [`MonitorTable::state_words`], plus the interval rings for early
    /// verdicts, plus two or three words for every state word for witnesses
    /// (each value becomes a value and its witness: a 32-bit one counted from
    /// a moving epoch where the table's windows leave room, else 64 bits).
    ///
    /// With both, each interval-ring slot (three words) also gets the witness
    /// keys of its two ends (four words), so that an early verdict names the
    /// comparison and frame that decided it.
    pub fn state_words_for(&self, options: crate::Options) -> usize {
        self.state_layout(options).total
    }
    /// Where each part of a monitor's state starts under `options`
    /// (docs/FORMAT.md): the node state, the interval rings, the witness
    /// state, the early-witness rings, the interval pass's scratch. Sizes
    /// saturate: on a 32-bit target a table too big for memory asks for
    /// storage no caller has, rather than overflowing.
    pub(crate) fn state_layout(&self, options: crate::Options) -> StateLayout {
        let (early, witnesses) = (options.early, options.witnesses);
        let words = crate::witness::Witnessed::WORDS;
        let rings = if early { self.layout.early_words } else { 0 };
        let witness = self.layout.state_words.saturating_add(rings);
        let key_words = self.layout.witness_keys.words();
        let witness_words = if witnesses { self.layout.state_words.saturating_mul(key_words) } else { 0 };
        let early_witness = witness.saturating_add(witness_words);
        let early_witness_words =
            if early && witnesses { self.layout.early_words / SLOT_WORDS as usize * 4 } else { 0 };
        let scratch = early_witness.saturating_add(early_witness_words);
        // A bound is one word, or three with witnesses (a `Witnessed`).
        let scratch_words =
            if early { self.layout.early_scratch_bounds.saturating_mul(if witnesses { words } else { 1 }) } else { 0 };
        let closed = scratch.saturating_add(scratch_words);
        let closed_count = self.layout.closed_specs.count_ones() as usize;
        let closed_marks = closed.saturating_add(closed_count.saturating_mul(crate::monitor::CLOSED_WORDS));
        let marks = if early && closed_count > 0 { self.node_count().div_ceil(32) } else { 0 };
        let final_rings = closed_marks.saturating_add(marks);
        let nested_words = if early { crate::monitor::final_rings_words(self) + self.nested_words() } else { 0 };
        let past = final_rings.saturating_add(nested_words);
        let past_words = if early { self.past_words() } else { 0 };
        let total = if early { past.saturating_add(past_words) } else { closed };
        StateLayout { witness, early_witness, scratch, closed, closed_marks, final_rings, past, total }
    }
    /// This table with other witness keys (tests compare the two widths).
    #[cfg(test)]
    pub(crate) fn with_witness_keys(mut self, keys: crate::witness::KeyWidth) -> Self {
        self.layout.witness_keys = keys;
        self
    }
    /// The keys of this table's witness state, two or three words for every
    /// word of the value pass's state (computed at load time).
    pub(crate) fn witness_keys(&self) -> crate::witness::KeyWidth {
        self.layout.witness_keys
    }
    /// Bytes of caller-supplied state, `4 × state_words()`.
    pub fn state_bytes(&self) -> usize {
        self.layout.state_words * 4
    }
    /// The largest spec delay: frames the monitor runs behind the newest frame.
    pub fn max_delay(&self) -> u32 {
        self.layout.max_delay
    }
    /// The declared frame rate in millihertz, if the spec declared one.
    pub fn rate_millihz(&self) -> Option<u32> {
        (self.layout.rate_millihz != 0).then_some(self.layout.rate_millihz)
    }
    /// Whether any input is declared `normalized` or bounded.
    pub fn has_declarations(&self) -> bool {
        self.layout.declarations
    }

    /// Number of signal nodes (they come first in evaluation order).
    pub fn signal_count(&self) -> usize {
        self.layout.signals
    }

    #[inline]
    fn record(&self, section: layout::Section, i: usize) -> &'a [u32] {
        let start = section.start + i * section.stride;
        &self.words[start..start + section.stride]
    }

    /// Input `i`.
    ///
    /// # Panics
    /// If `i >= self.input_count()`.
    pub fn input(&self, i: InputId) -> Input<'a> {
        let r = self.record(self.layout.inputs, i.index());
        let (kind, offset) = self.input_slot(i);
        let info = self.input_info(i);
        Input { name: self.name(r[4]), kind, offset, normalized: info.normalized, bounds: info.bounds }
    }

    pub(crate) fn input_info(&self, i: InputId) -> InputInfo {
        let r = self.record(self.layout.inputs, i.index());
        let kind = validate::input_kind(r[0], r[1], r[2]).unwrap_or(InputKind::Scalar);
        InputInfo {
            kind,
            normalized: r[5] & 1 != 0,
            bounds: Range { lo: f32::from_bits(r[6]), hi: f32::from_bits(r[7]) },
        }
    }

    /// Input `i`'s shape and frame offset, without decoding its name (the per-frame path).
    #[inline]
    pub(crate) fn input_slot(&self, i: InputId) -> (InputKind, usize) {
        let r = self.record(self.layout.inputs, i.index());
        (validate::input_kind(r[0], r[1], r[2]).unwrap_or(InputKind::Scalar), r[3] as usize)
    }

    /// Where input `i` starts in a frame (its first float), without decoding
    /// its kind: the per-frame path for scalar inputs.
    #[inline]
    pub(crate) fn input_offset(&self, i: InputId) -> usize {
        let start = self.layout.inputs.start + i.index() * self.layout.inputs.stride;
        self.words.get(start + 3).map_or(0, |&w| w as usize)
    }

    /// All inputs, in declaration order (frame order).
    pub fn inputs(&self) -> impl Iterator<Item = Input<'a>> + '_ {
        (0..self.input_count()).map(|i| self.input(InputId(i as u32)))
    }

    /// Target `i`.
    ///
    /// # Panics
    /// If `i >= self.target_count()`.
    pub fn target(&self, i: TargetId) -> Target<'a> {
        let r = self.record(self.layout.targets, i.index());
        Target { name: self.name(r[5]), embeddings: self.embeddings(i) }
    }

    /// Target `i`'s values, without decoding its name (the per-frame path).
    ///
    /// # Panics
    /// If `i >= self.target_count()`.
    #[inline]
    pub fn embeddings(&self, i: TargetId) -> Embeddings<'a> {
        let r = self.record(self.layout.targets, i.index());
        target_embeddings(r.first_chunk().unwrap_or(&[0; TARGET_WORDS]), self.target_floats())
    }

    /// The target data section as floats ([`target_embeddings`]).
    #[inline]
    pub(crate) fn target_floats(&self) -> &'a [f32] {
        let data = self.layout.target_data;
        bytemuck::cast_slice(self.words.get(data.start..data.start + data.len).unwrap_or(&[]))
    }

    /// Every target record (`[members, rows, cols, data, norms, name]`).
    #[inline]
    pub(crate) fn target_records(&self) -> &'a [[u32; TARGET_WORDS]] {
        let targets = self.layout.targets;
        let words = self.words.get(targets.start..targets.start + targets.len * TARGET_WORDS).unwrap_or(&[]);
        words.as_chunks::<TARGET_WORDS>().0
    }

    /// All targets.
    pub fn targets(&self) -> impl Iterator<Item = Target<'a>> + '_ {
        (0..self.target_count()).map(|i| self.target(TargetId(i as u32)))
    }

    /// Node `i`'s operation.
    ///
    /// # Panics
    /// If `i >= self.node_count()`.
    pub fn node(&self, i: NodeId) -> Op {
        // Validated at load time: every record decodes.
        Op::decode(self.record(self.layout.nodes, i.index())).unwrap_or(Op::Const { value: 0.0 })
    }

    /// Where in a frame signal node `i` reads its float, if it is a scalar
    /// input: the per-frame path's shortcut past decoding the record.
    #[inline]
    pub(crate) fn scalar_input_offset(&self, i: NodeId) -> Option<usize> {
        let r = self.node_record(i)?;
        let r = NodeRecord::new(r);
        r.is_input().then(|| self.input_offset(r.scalar_input()))
    }

    /// Everything the stepping loop needs of node `i`, decoded once: its
    /// operation, delay and state offset (its state words follow from the
    /// operation: [`MonitorTable::node_state_words`]).
    #[inline]
    pub(crate) fn step_info(&self, i: NodeId) -> (Op, u32, usize) {
        match self.node_record(i) {
            Some(words) => {
                let r = NodeRecord::new(words);
                (Op::decode_loaded(words), r.delay(), r.state_offset())
            }
            None => (Op::Const { value: 0.0 }, 0, 0),
        }
    }

    /// Every node record, in evaluation order.
    #[inline]
    pub(crate) fn node_records(&self) -> &'a [[u32; op::NODE_WORDS]] {
        let nodes = self.layout.nodes;
        let words = self.words.get(nodes.start..nodes.start + nodes.len * op::NODE_WORDS).unwrap_or(&[]);
        words.as_chunks::<{ op::NODE_WORDS }>().0
    }

    /// Every spec record (`[root, delay, name]`), in spec order.
    #[inline]
    pub(crate) fn spec_records(&self) -> &'a [[u32; SPEC_WORDS]] {
        let specs = self.layout.specs;
        let words = self.words.get(specs.start..specs.start + specs.len * SPEC_WORDS).unwrap_or(&[]);
        words.as_chunks::<SPEC_WORDS>().0
    }

    /// Node `i`'s record as an array: one bounds check for all its words.
    #[inline]
    fn node_record(&self, i: NodeId) -> Option<&'a [u32; op::NODE_WORDS]> {
        let start = self.layout.nodes.start + i.index() * op::NODE_WORDS;
        self.words.get(start..)?.first_chunk::<{ op::NODE_WORDS }>()
    }

    /// Node `i`'s delay in frames.
    #[inline]
    pub fn node_delay(&self, i: NodeId) -> u32 {
        self.node_record(i).map_or(0, |r| NodeRecord::new(r).delay())
    }

    /// Offset of node `i`'s state region (beyond the value slots), in words.
    pub fn node_state_offset(&self, i: NodeId) -> usize {
        self.node_record(i).map_or(0, |r| NodeRecord::new(r).state_offset())
    }

    /// Words of node `i`'s state region (beyond its value slot).
    pub fn node_state_words(&self, i: NodeId) -> usize {
        op::state_words_of(&self.node(i)).unwrap_or(0) as usize
    }

    /// The values node `i` can take at a time none of whose frames has been seen.
    pub fn node_range(&self, i: NodeId) -> Range {
        self.node_record(i).map_or(Range::ALL, |r| NodeRecord::new(r).range())
    }

    /// Slots of node `i`'s interval ring (early verdicts): how many recent
    /// times it keeps `[lo, hi]` for.
    pub fn node_ring_capacity(&self, i: NodeId) -> usize {
        self.node_record(i).map_or(0, |r| NodeRecord::new(r).ring_capacity())
    }

    /// The node whose values node `i` has: `i` itself, or for a delay line, its operand's.
    /// The interval pass asks this for every operand bound it reads, so it
    /// reads the opcode word rather than decoding the whole record.
    #[inline]
    pub(crate) fn base(&self, mut i: NodeId) -> NodeId {
        while let Some(r) = self.node_record(i).map(NodeRecord::new)
            && r.is_delay()
        {
            i = r.x();
        }
        i
    }

    /// Node `i`'s record, `None` for a node the table does not have.
    #[inline]
    pub(crate) fn node_record_of(&self, i: NodeId) -> Option<NodeRecord<'a>> {
        self.node_record(i).map(NodeRecord::new)
    }

    /// [`MonitorTable::base`]`(i)` — the node whose values (and interval
    /// ring) node `i` has — and its record. `None` only for a node the
    /// table does not have.
    #[inline]
    pub(crate) fn base_record(&self, mut i: NodeId) -> Option<(NodeId, NodeRecord<'a>)> {
        loop {
            let r = NodeRecord::new(self.node_record(i)?);
            if !r.is_delay() {
                return Some((i, r));
            }
            // The loader checked that every operand comes before its reader.
            i = r.x();
        }
    }

    /// Spec `i`.
    ///
    /// # Panics
    /// If `i >= self.spec_count()`.
    pub fn spec(&self, i: SpecId) -> Spec<'a> {
        let r = SpecRecord::new(&self.spec_records()[i.index()]);
        Spec { name: self.name(r.name_offset()), root: r.root(), delay: r.delay() }
    }

    /// Spec `i`'s root node and delay, without decoding its name (the per-frame path).
    #[inline]
    pub(crate) fn spec_slot(&self, i: SpecId) -> (NodeId, u32) {
        self.spec_records().get(i.index()).map_or((NodeId(0), 0), |r| {
            let r = SpecRecord::new(r);
            (r.root(), r.delay())
        })
    }

    /// All specs.
    pub fn specs(&self) -> impl Iterator<Item = Spec<'a>> + '_ {
        (0..self.spec_count()).map(|i| self.spec(SpecId(i as u32)))
    }

    /// The spec called `name`.
    pub fn spec_by_name(&self, name: &str) -> Option<SpecId> {
        (0..self.spec_count()).map(|i| SpecId(i as u32)).find(|&i| self.spec(i).name == name)
    }

    fn name(&self, offset: u32) -> &'a str {
        validate::name_at(self.words, self.layout.names, offset).unwrap_or("")
    }

    /// FNV-1a (32-bit) over the text `name:kind:rows:cols;` of every input in
    /// order (kind `scalar`, `vector` or `patches`), 0 mapped to 1: a publisher
    /// and a monitor agree on it exactly when they agree on the frame layout.
    pub fn layout_fingerprint(&self) -> u32 {
        let mut h: u32 = 0x811c_9dc5;
        let mut eat = |bytes: &[u8]| {
            for b in bytes {
                h ^= u32::from(*b);
                h = h.wrapping_mul(0x0100_0193);
            }
        };
        let decimal = |mut n: u32, eat: &mut dyn FnMut(&[u8])| {
            let mut digits = [0u8; 10];
            let mut i = digits.len();
            loop {
                i -= 1;
                digits[i] = b'0' + (n % 10) as u8;
                n /= 10;
                if n == 0 {
                    break;
                }
            }
            eat(&digits[i..]);
        };
        for input in self.inputs() {
            let (kind, rows, cols): (&[u8], u32, u32) = match input.kind {
                InputKind::Scalar => (b"scalar", 1, 1),
                InputKind::Vector { dims } => (b"vector", 1, dims),
                InputKind::Patches { patches, dims } => (b"patches", patches, dims),
            };
            eat(input.name.as_bytes());
            eat(b":");
            eat(kind);
            eat(b":");
            decimal(rows, &mut eat);
            eat(b":");
            decimal(cols, &mut eat);
            eat(b";");
        }
        h.max(1)
    }

    /// Comparison node `i`'s atom rank, which orders witnesses that tie
    /// ([`crate::witness`]); `None` if `i` is not a comparison.
    pub fn atom_rank(&self, i: NodeId) -> Option<u32> {
        let r = NodeRecord::new(self.node_record(i)?);
        r.is_cmp().then(|| r.atom_rank())
    }

    /// The first comparison node of atom rank `rank` (what a witness names).
    pub fn atom_node(&self, rank: u32) -> Option<NodeId> {
        (0..self.node_count()).map(|i| NodeId(i as u32)).find(|&i| self.atom_rank(i) == Some(rank))
    }

    /// The frame and comparison node a witness names (`None` for a value that
    /// comes from a constant or an empty window).
    pub fn witness_comparison(&self, w: crate::witness::Witness) -> Option<(u64, NodeId)> {
        Some((w.frame()?, self.atom_node(w.rank()?)?))
    }

    /// Number of calibration records.
    pub fn calibration_count(&self) -> usize {
        self.layout.calibrations.len
    }

    /// The calibrated thresholds, in node order: which comparison node's
    /// threshold came from which calibration file (its SHA-256) under which
    /// guarantee.
    pub fn calibrations(&self) -> impl Iterator<Item = Calibration> + '_ {
        let c = self.layout.calibrations;
        let words = self.words.get(c.start..c.end()).unwrap_or(&[]);
        // Validated at load time: every record decodes.
        words.as_chunks::<CALIBRATION_WORDS>().0.iter().filter_map(Calibration::decode)
    }

    /// The words this table was loaded from (header through calibrations).
    pub fn as_words(&self) -> &'a [u32] {
        &self.words[..self.layout.total_words]
    }

    /// The table's bytes, ready to write to a file.
    pub fn as_bytes(&self) -> &'a [u8] {
        bytemuck::cast_slice(self.as_words())
    }
}
