//! A monitor's witness state ([`crate::Options::witnesses`]): where it lies,
//! which keys it holds ([`KeyWidth`], the table's), the epoch that
//! [`Narrow`] keys count their frames from, and the passes over it.
//!
//! A narrow key's witness word counts frames from the epoch; before a frame
//! would not fit (`cap` frames past the epoch), every key in the state moves
//! to an epoch `horizon` frames before the newest — no live key is older —
//! which is at least three horizons later than the last: the move is linear
//! in the state, once per three horizons or more (constant amortized time).

use super::Monitor;
use super::pass::Pass;
use super::witness_pass::{region_witness_words, reset_region, run_witnesses_steady};
use crate::table::NodeId;
use crate::witness::{Frames, Key, KeyWidth, Narrow, Wide, Witnessed};

/// Where a monitor's narrow keys count from, and when that must move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Epoch {
    pub(super) frames: Frames,
    /// The tick at which the epoch moves (never, for wide keys).
    pub(super) moves_at: u64,
    /// Frames a witness word counts from its epoch ([`KeyWidth::Narrow`]'s
    /// `cap`; tests lower it to move the epoch often).
    pub(super) cap: u64,
}

impl Epoch {
    /// The epoch of a fresh trace under `keys`.
    pub(super) fn start(keys: KeyWidth) -> Epoch {
        match keys {
            KeyWidth::Wide => Epoch { frames: Wide::FRAMES, moves_at: u64::MAX, cap: u64::MAX },
            KeyWidth::Narrow { rank_bits, cap, .. } => {
                Epoch { frames: Frames { epoch: 0, rank_bits }, moves_at: cap, cap }
            }
        }
    }
}

impl Monitor<'_, '_> {
    /// Words of the witness state per word of the value pass's state.
    pub(super) fn witness_scale(&self) -> usize {
        self.plan.table.witness_keys().words()
    }

    /// The witnessed value at word `at` of the value pass's state (a node's
    /// value slot or its region), read in the witness state.
    #[inline]
    pub(super) fn witnessed_at(&self, at: usize) -> Witnessed {
        let at = self.layout.witness + self.witness_scale() * at;
        let words = self.state.get(at..).unwrap_or(&[]);
        match self.plan.table.witness_keys() {
            KeyWidth::Wide => Wide::load(words).witnessed(self.epoch.frames),
            KeyWidth::Narrow { .. } => Narrow::load(words).witnessed(self.epoch.frames),
        }
    }

    /// Node `root`'s value and witness at the tick just run.
    #[inline]
    pub(super) fn root_witnessed(&self, root: NodeId) -> Witnessed {
        self.witnessed_at(root.index())
    }

    /// A fresh witness state and epoch.
    pub(super) fn reset_witnesses(&mut self) {
        let table = self.plan.table;
        let keys = table.witness_keys();
        self.epoch = Epoch::start(keys);
        let (base, scale) = (self.layout.witness, keys.words());
        for i in 0..table.node_count() {
            let id = NodeId(i as u32);
            let at = base + scale * table.node_state_offset(id);
            let words = scale * table.node_state_words(id);
            if let Some(region) = self.state.get_mut(at..at + words) {
                match keys {
                    KeyWidth::Wide => reset_region::<Wide>(table.node(id), region),
                    KeyWidth::Narrow { .. } => reset_region::<Narrow>(table.node(id), region),
                }
            }
        }
    }

    /// The stamp of this tick's leaves ([`Key::stamp`]), the epoch moved
    /// first if this tick's frame would not fit.
    #[inline(always)]
    fn witness_stamp<K: Key>(&mut self) -> u64 {
        if self.tick >= self.epoch.moves_at {
            self.move_epoch();
        }
        K::stamp(self.tick, self.epoch.frames)
    }

    /// Moves the epoch to `horizon` frames before this tick: every narrow key
    /// of the witness state (value slots and regions) is rewritten.
    #[cold]
    #[inline(never)]
    fn move_epoch(&mut self) {
        let KeyWidth::Narrow { horizon, rank_bits, .. } = self.plan.table.witness_keys() else {
            self.epoch.moves_at = u64::MAX;
            return;
        };
        let epoch = self.tick.saturating_sub(horizon);
        // The epoch only moves forward: `cap` exceeds the horizon (`KeyWidth::of`).
        let delta = epoch.saturating_sub(self.epoch.frames.epoch);
        let table = self.plan.table;
        let (base, scale) = (self.layout.witness, Narrow::WORDS);
        let nodes = table.node_count();
        let slots = self.state.get_mut(base..base + scale * nodes).unwrap_or(&mut []);
        for word in slots.chunks_exact_mut(scale).filter_map(|key| key.first_mut()) {
            Narrow::rebase(word, delta, rank_bits);
        }
        for i in 0..nodes {
            let id = NodeId(i as u32);
            let at = base + scale * table.node_state_offset(id);
            let words = scale * table.node_state_words(id);
            if let Some(region) = self.state.get_mut(at..at + words) {
                region_witness_words(table.node(id), region).for_each(|w| Narrow::rebase(w, delta, rank_bits));
            }
        }
        self.epoch.frames.epoch = epoch;
        self.epoch.moves_at = epoch.saturating_add(self.epoch.cap);
    }

    /// The witness pass of the tick about to be counted (`self.tick`), in
    /// place of the value pass.
    pub(super) fn witness_tick(&mut self, has_frame: bool) {
        match self.plan.table.witness_keys() {
            KeyWidth::Wide => self.witness_tick_with::<Wide>(has_frame),
            KeyWidth::Narrow { .. } => self.witness_tick_with::<Narrow>(has_frame),
        }
    }

    fn witness_tick_with<K: Key>(&mut self, has_frame: bool) {
        let stamp = self.witness_stamp::<K>();
        let base = self.layout.witness;
        let nodes = self.plan.table.node_count();
        let (plain, witness) = self.state.split_at_mut(base);
        let pass = Pass { table: &self.plan.table, tick0: self.tick, end: self.end, count: 1, has_frame, stride: 1 };
        pass.run_witnesses::<K>(&mut plain[..nodes], witness, stamp);
    }

    /// The steady tick of a monitor with witnesses: the witness pass in
    /// place of the value pass (it writes the values too, into the value
    /// slots if `VALUE_SLOTS`: early verdicts read them there). Inlined into
    /// `Monitor::step`: the call's prologue cost more than the plain steady
    /// path's registers did (measured: plain 326 → 328 instructions a step,
    /// with witnesses 476 → 461).
    #[inline(always)]
    pub(super) fn witness_steady_tick<const VALUE_SLOTS: bool>(&mut self) {
        match self.plan.table.witness_keys() {
            KeyWidth::Wide => self.witness_steady_tick_with::<Wide, VALUE_SLOTS>(),
            KeyWidth::Narrow { .. } => self.witness_steady_tick_with::<Narrow, VALUE_SLOTS>(),
        }
    }

    #[inline(always)]
    fn witness_steady_tick_with<K: Key, const VALUE_SLOTS: bool>(&mut self) {
        let stamp = self.witness_stamp::<K>();
        let (signals, base) = (self.plan.signals.len(), self.layout.witness);
        let (plain, witness) = self.state.split_at_mut(base);
        let (formula, comparisons) = (self.plan.formula, self.plan.comparisons);
        run_witnesses_steady::<K, VALUE_SLOTS>(formula, comparisons, signals, stamp, plain, witness);
        self.tick += 1;
    }
}

#[cfg(test)]
impl Monitor<'_, '_> {
    /// Moves the epoch whenever a witness word would count `cap` frames
    /// (at least the horizon and two), not `KeyWidth::Narrow`'s `cap`:
    /// every other frame, at the least.
    pub(super) fn lower_epoch_cap(&mut self, cap: u64) {
        if let KeyWidth::Narrow { horizon, cap: most, .. } = self.plan.table.witness_keys() {
            let cap = cap.clamp(horizon + 2, most);
            self.epoch.cap = cap;
            self.epoch.moves_at = self.epoch.frames.epoch + cap;
        }
    }
}
