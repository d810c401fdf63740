//! Where a loaded table's sections lie in its words, computed once by the
//! loader ([`super::validate`]) and read by every accessor of
//! [`super::MonitorTable`].

/// A run of fixed-size records in the word array.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Section {
    pub start: usize,
    pub len: usize,
    pub stride: usize,
}

impl Section {
    pub(crate) fn end(&self) -> usize {
        self.start + self.len * self.stride
    }
}

/// Where everything is, computed once at load time.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Layout {
    pub inputs: Section,
    pub targets: Section,
    pub nodes: Section,
    pub specs: Section,
    pub target_data: Section,
    pub names: Section,
    pub calibrations: Section,
    pub signals: usize,
    pub frame_len: usize,
    pub state_words: usize,
    pub early_words: usize,
    /// Bounds the interval pass's window sweeps need as scratch, at most
    /// (the node that reads the most, [`super::range::sweep_bounds`]).
    pub early_scratch_bounds: usize,
    pub max_delay: u32,
    /// The specs (of the first 64) whose early verdicts come from their
    /// root's closed window ([`super::MonitorTable::closed_specs`]), a bit each.
    pub closed_specs: u64,
    /// The witness state's keys ([`crate::witness::KeyWidth::of`]).
    pub witness_keys: crate::witness::KeyWidth,
    pub rate_millihz: u32,
    pub total_words: usize,
    /// Whether any input is declared normalized or bounded (frames then need checking).
    pub declarations: bool,
}
