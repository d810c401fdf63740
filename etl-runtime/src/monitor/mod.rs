//! The streaming monitor: one forward pass over the table per frame.
//!
//! This module holds the monitor's API and its bookkeeping (ticks, verdicts,
//! the flush); [`plan`] what it derives from the table once, [`frame`] checks
//! a frame and computes its signals, [`pass`] runs the formula nodes (their
//! per-frame steps in [`node`]), [`batch`] many frames per pass, [`early`] the
//! early verdicts (its window sweep in [`sweep`]; closed windows and
//! combinations, kept in constant time, in [`closed`] and [`closed_tree`];
//! windows over open operands in [`closed_nested`], past ones over windows
//! over values in [`closed_past`]);
//! [`verdict`] and [`error`] are what it reports.

mod batch;
mod closed;
mod closed_combination;
mod closed_inner;
mod closed_kind;
mod closed_nested;
mod closed_pair;
mod closed_past;
mod closed_response;
mod closed_tree;
mod early;
mod entry_ring;
mod error;
mod extrema;
mod final_rings;
mod frame;
mod minima;
pub(crate) mod node;
mod pass;
mod past_open;
mod past_part;
mod plan;
mod positions;
mod raise_tree;
mod ring;
mod sweep;
mod swept_parts;
mod tree_walk;
mod until_sweep;
mod verdict;
mod walk_witnessed;
mod witness_pass;
mod witnesses;

pub(crate) use closed::{CLOSED_WORDS, Window as ClosedWindow};
pub(crate) use closed_nested::{implicit_operand, is_nested, nested_words};
pub(crate) use closed_past::{past_inner, past_inner_words};
pub(crate) use closed_response::response_of;
pub(crate) use closed_tree::Tree as ClosedTree;
pub use error::{BatchError, FrameError, StorageError};
pub(crate) use final_rings::words as final_rings_words;
pub use frame::check_frame;
pub(crate) use past_open::past_words;
pub use verdict::{Finish, Stats, Verdict, Verdicts};

use frame::accept;
use pass::{Pass, run_steady};
use plan::Plan;

use crate::compiled::{self, CompiledMismatch, CompiledPass};
use crate::robustness;
use crate::table::{MonitorTable, NodeId, NodeRecord, Op, SpecId, SpecRecord, StateLayout};
use crate::window::{Blocks, Max, Min, Since, Until};
use core::fmt;

/// A streaming monitor over a loaded table and caller-supplied state.
///
/// The state lives in the caller's storage; the `Monitor` value itself holds
/// the table's plan, its position in the trace and the decoded walk of the
/// last closed combination whose verdicts it was asked for (so that a frame
/// decodes nothing). It is at most 1024 bytes on `thumbv7em-none-eabihf`
/// (`examples/firmware` fails to build otherwise) and about 1.3 KB on 64-bit
/// hosts: on firmware, count it in the stack of the task that owns it.
///
/// ```
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let words = etl_runtime::doc_example_table(); // spec `slow = G[0,9] (speed < 0.5)`
/// use etl_runtime::{Monitor, MonitorTable};
/// let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
/// let mut state = vec![0u32; table.state_words()];
/// let mut monitor = Monitor::new(table, &mut state)?;
/// for speed in [0.1, 0.2, 0.3] {
///     for v in monitor.step(&[speed])? {
///         println!("rho({}, {}) = {}", v.spec.0, v.t, v.lo); // final: lo == hi == ρ
///     }
/// }
/// // The trace ends: windows are clipped to it.
/// let last: Vec<_> = monitor.finish().collect();
/// assert_eq!(last.len(), 3);
/// assert_eq!(last[0].rho(), Some(0.5 - 0.3));
/// # Ok(()) }
/// ```
pub struct Monitor<'t, 's> {
    /// What the table says, derived once ([`Plan`]; shared by forks).
    plan: Plan<'t>,
    /// The caller's storage: value slots, node state, then (early verdicts)
    /// the interval rings.
    state: &'s mut [u32],
    /// Ticks run so far: frames, then flush ticks after `finish`.
    tick: u64,
    /// The trace length, once `finish` has been called.
    end: Option<u64>,
    /// Whether the interval pass runs (the storage then includes the rings).
    early: bool,
    /// Whether the witness pass runs (the storage then ends with its state).
    witnesses: bool,
    /// Where the witness state's narrow keys count their frames from.
    epoch: witnesses::Epoch,
    /// What a steady tick of [`Monitor::step`] runs (one test per frame).
    steady: SteadyPath,
    /// Where the parts of the state start (computed once: the witness and
    /// interval passes ask every tick).
    layout: StateLayout,
    /// During the flush: the next spec whose verdict for the last tick is still
    /// to be returned (kept here so a dropped [`Finish`] loses nothing).
    flush_next: usize,
    /// Where [`Verdicts`] stands in the early verdicts.
    early_next: EarlyCursor,
    /// The last closed combination whose early verdicts were asked for, as
    /// their walks read it (built from the table, [`tree_walk`]).
    tree_walk: tree_walk::TreeWalk,
    /// During the interval pass: the nodes last swept by the part that
    /// changed, and the earliest of each one's open times written (its
    /// readers `¬`, `∧`, `∨` rewrite only the times their operands wrote; a
    /// nested window over it looks for newly decided times there alone).
    swept_from: early::SweptParts,
    /// During the interval pass: where the next past window over an open
    /// operand keeps its extrema (a field, not a local of the pass's loop:
    /// the loop over every node then keeps one register less).
    past_next: usize,
    /// Whether the interval pass sweeps some node's open times
    /// ([`Monitor::has_open_sweeps`]; else it writes final values, then runs
    /// the closed specs). Set by `reset`.
    sweeps_open_times: bool,
    stats: Stats,
}

/// Where [`Verdicts`] stands in a frame's early verdicts: the spec, the
/// offset of the next open time to look at, and how many closed specs come
/// before the spec (their states are in spec order: the next one's is at
/// that index, counted as the specs go by rather than from the mask).
#[derive(Clone, Copy, Debug)]
pub(super) struct EarlyCursor {
    pub(super) spec: usize,
    pub(super) offset: u64,
    pub(super) closed_before: usize,
}

impl EarlyCursor {
    const START: EarlyCursor = EarlyCursor { spec: 0, offset: 0, closed_before: 0 };
    /// Past every spec: no early verdict this frame.
    const DONE: EarlyCursor = EarlyCursor { spec: usize::MAX, offset: 0, closed_before: 0 };
}

/// What a steady tick runs, fixed at build from the [`Options`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SteadyPath {
    /// The value pass alone.
    Values,
    /// The witness pass, in place of the value pass.
    Witnesses,
    /// A pass, then the interval pass of early verdicts (out of line).
    WithEarly,
}

impl fmt::Debug for Monitor<'_, '_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Monitor")
            .field("tick", &self.tick)
            .field("end", &self.end)
            .field("stats", &self.stats)
            .field("state_words", &self.state.len())
            .finish()
    }
}

/// What a monitor computes beside the final values ([`Monitor::with_options`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Options {
    /// Early verdicts ([`Monitor::with_early_verdicts`]).
    pub early: bool,
    /// A witness with every final verdict ([`Verdict::witness`]): the
    /// comparison and frame whose value the verdict's is — why it holds or
    /// fails. Runs the witness pass over `(value, witness)` keys in place of
    /// the value pass (docs/PERFORMANCE.md: 1.2–1.4× its time) and takes
    /// two words of state for every word of [`MonitorTable::state_words`]
    /// (three for a table with an unbounded past operator or windows too
    /// long for 32-bit witness keys: docs/FORMAT.md).
    pub witnesses: bool,
}

impl<'t, 's> Monitor<'t, 's> {
    /// A monitor at the start of a trace.
    ///
    /// # Errors
    /// [`StorageError`] unless `state.len() == table.state_words()`.
    pub fn new(table: MonitorTable<'t>, state: &'s mut [u32]) -> Result<Monitor<'t, 's>, StorageError> {
        Monitor::with_options(table, state, Options::default())
    }

    /// A monitor with the [`Options`] asked for.
    ///
    /// ```
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// # let words = etl_runtime::doc_example_table(); // spec `slow = G[0,9] (speed < 0.5)`
    /// use etl_runtime::{Monitor, MonitorTable, Options};
    /// let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
    /// let options = Options { witnesses: true, ..Options::default() };
    /// let mut state = vec![0u32; table.state_words_for(options)];
    /// let mut monitor = Monitor::with_options(table, &mut state, options)?;
    /// for speed in [0.1, 0.7, 0.3] {
    ///     monitor.step(&[speed])?.for_each(drop);
    /// }
    /// let v = monitor.finish().next().unwrap(); // ρ(slow, 0) = 0.5 − 0.7
    /// let w = v.witness.unwrap();
    /// assert_eq!((w.frame(), v.rho()), (Some(1), Some(0.5 - 0.7)));
    /// assert_eq!(table.atom_node(w.rank().unwrap()), Some(etl_runtime::table::NodeId(1))); // `speed < 0.5`
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// [`StorageError`] unless `state.len() == table.state_words_for(options)`.
    pub fn with_options(
        table: MonitorTable<'t>,
        state: &'s mut [u32],
        options: Options,
    ) -> Result<Monitor<'t, 's>, StorageError> {
        Monitor::build(table, state, options)
    }

    /// A monitor that also reports *early verdicts*: as soon as the sign of
    /// `ρ(spec, t)` is certain, whatever frames come next, [`Monitor::step`]
    /// returns a verdict with `is_final == false` and the bounds `[lo, hi]`,
    /// once; [`Monitor::interval`] gives the bounds of any open time. Costs
    /// `O(delay × window)` per frame and per node, on top of [`Monitor::new`]'s.
    ///
    /// # Errors
    /// [`StorageError`] unless `state.len() == table.state_words_with_early()`.
    pub fn with_early_verdicts(table: MonitorTable<'t>, state: &'s mut [u32]) -> Result<Monitor<'t, 's>, StorageError> {
        Monitor::build(table, state, Options { early: true, witnesses: false })
    }

    fn build(table: MonitorTable<'t>, state: &'s mut [u32], options: Options) -> Result<Monitor<'t, 's>, StorageError> {
        let needed = table.state_words_for(options);
        if state.len() != needed {
            return Err(StorageError { needed, found: state.len() });
        }
        let mut m = Monitor {
            plan: Plan::new(table),
            state,
            tick: 0,
            end: None,
            early: options.early,
            witnesses: options.witnesses,
            epoch: witnesses::Epoch::start(table.witness_keys()),
            steady: match options {
                Options { early: false, witnesses: false } => SteadyPath::Values,
                Options { early: false, witnesses: true } => SteadyPath::Witnesses,
                Options { early: true, .. } => SteadyPath::WithEarly,
            },
            layout: table.state_layout(options),
            flush_next: 0,
            early_next: EarlyCursor::START,
            tree_walk: tree_walk::TreeWalk::NONE,
            swept_from: early::SweptParts::NONE,
            past_next: 0,
            sweeps_open_times: false,
            stats: Stats::default(),
        };
        m.reset();
        Ok(m)
    }

    /// A copy of this monitor in other storage: the same trace so far, to be
    /// continued separately — a *what-if*. A planner keeps one monitor over the
    /// frames that happened and forks it for each predicted continuation, so
    /// scoring a candidate costs its own frames, never the history's again.
    ///
    /// ```
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// # let words = etl_runtime::doc_example_table(); // spec `slow = G[0,9] (speed < 0.5)`
    /// use etl_runtime::{Monitor, MonitorTable};
    /// let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
    /// let mut state = vec![0u32; table.state_words()];
    /// let mut history = Monitor::new(table, &mut state)?;
    /// history.step(&[0.1])?.for_each(drop);
    /// let mut scratch = vec![0u32; table.state_words()];
    /// for future in [0.2, 0.9] {
    ///     let mut what_if = history.fork_into(&mut scratch)?;
    ///     what_if.step(&[future])?.for_each(drop);
    ///     let rho0 = what_if.finish().next().and_then(|v| v.rho()).unwrap();
    ///     assert_eq!(rho0, 0.5 - future); // the history itself is untouched
    /// }
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// [`StorageError`] unless `state` has this monitor's storage size.
    pub fn fork_into<'s2>(&self, state: &'s2 mut [u32]) -> Result<Monitor<'t, 's2>, StorageError> {
        if state.len() != self.state.len() {
            return Err(StorageError { needed: self.state.len(), found: state.len() });
        }
        state.copy_from_slice(self.state);
        Ok(Monitor {
            plan: self.plan,
            state,
            tick: self.tick,
            end: self.end,
            early: self.early,
            witnesses: self.witnesses,
            epoch: self.epoch,
            steady: self.steady,
            layout: self.layout,
            flush_next: self.flush_next,
            early_next: self.early_next,
            tree_walk: self.tree_walk,
            swept_from: self.swept_from,
            past_next: self.past_next,
            sweeps_open_times: self.sweeps_open_times,
            stats: self.stats,
        })
    }

    /// Runs `pass` — this table's steady pass compiled to Rust by `etlc rust`
    /// ([`crate::compiled`]) — instead of the interpreter's node loop, from now
    /// on. The verdicts are the same, bit for bit; the frames' checks and
    /// signals, the first frames, the flush, early verdicts and
    /// [`Monitor::step_batch`] stay the interpreter's. A monitor with
    /// [`Options::witnesses`] runs its witness pass instead (a compiled pass
    /// computes no witnesses).
    ///
    /// # Errors
    /// [`CompiledMismatch`] (and the monitor unchanged) if `pass` was generated
    /// from a table whose nodes differ from this one's.
    pub fn use_compiled(&mut self, pass: &CompiledPass) -> Result<(), CompiledMismatch> {
        let table = compiled::fingerprint(&self.plan.table);
        if pass.fingerprint != table {
            return Err(CompiledMismatch { table, pass: pass.fingerprint });
        }
        self.plan.compiled = Some(pass.run);
        Ok(())
    }

    /// Whether [`Monitor::use_compiled`] gave this monitor a compiled pass
    /// (kept by [`Monitor::reset`] and [`Monitor::fork_into`]).
    pub fn uses_compiled(&self) -> bool {
        self.plan.compiled.is_some()
    }

    /// Forgets everything and starts a new trace at time 0 (the statistics too).
    pub fn reset(&mut self) {
        self.state.fill(0);
        for i in 0..self.plan.table.node_count() {
            let id = NodeId(i as u32);
            let at = self.plan.table.node_state_offset(id);
            // In the state (the loader checked every region, and the state's
            // length was checked against the table's).
            let Some(region) = self.state.get_mut(at..at + self.plan.table.node_state_words(id)) else { continue };
            let mut first = |v: f32| {
                if let Some(w) = region.first_mut() {
                    *w = v.to_bits();
                }
            };
            match self.plan.table.node(id) {
                Op::OnceUnbounded { .. } | Op::SinceUnbounded { .. } => first(robustness::BOTTOM),
                Op::HistoricallyUnbounded { .. } => first(robustness::TOP),
                Op::Eventually { .. } | Op::Once { .. } => Blocks::<Max>::reset(region),
                Op::Always { .. } | Op::Historically { .. } => Blocks::<Min>::reset(region),
                Op::Until { .. } => Blocks::<Until>::reset(region),
                Op::Since { .. } => Blocks::<Since>::reset(region),
                // Delay lines start at zero (their first `ticks` values are
                // never read); the rest keep no state.
                Op::Input { .. }
                | Op::Dist { .. }
                | Op::Const { .. }
                | Op::Cmp { .. }
                | Op::Not { .. }
                | Op::And { .. }
                | Op::Or { .. }
                | Op::Delay { .. } => {}
            }
        }
        if self.witnesses {
            self.reset_witnesses();
        }
        self.init_closed();
        if self.early {
            self.init_final_rings();
        }
        self.sweeps_open_times = self.early && self.has_open_sweeps();
        self.tick = 0;
        self.end = None;
        self.flush_next = 0;
        // No frame yet: no early verdicts left to take.
        self.early_next = EarlyCursor::DONE;
        self.stats = Stats::default();
    }

    /// The table this monitor runs.
    pub fn table(&self) -> &MonitorTable<'t> {
        &self.plan.table
    }

    /// Frames accepted and rejected so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Feeds the next frame (all inputs, in declaration order) and returns the
    /// verdicts that became final with it: for each spec with delay `D`, the
    /// value for time `t = frame − D`, once `t ≥ 0`.
    ///
    /// # Errors
    /// A [`FrameError`] for a frame of the wrong length, with a non-finite value,
    /// or whose distances are NaN; the frame is counted as rejected and the
    /// state is left as it was.
    pub fn step(&mut self, frame: &[f32]) -> Result<Verdicts<'_, 't, 's>, FrameError> {
        if let Err(e) = self.accept(frame) {
            self.stats.rejected += 1;
            return Err(e);
        }
        // `accept` made sure the trace has not ended.
        match self.steady {
            // The common case, with nothing between the frame and the nodes.
            SteadyPath::Values if self.tick >= self.plan.steady_from => self.steady_tick(),
            SteadyPath::Witnesses if self.tick >= self.plan.steady_from => self.witness_steady_tick::<false>(),
            SteadyPath::Values | SteadyPath::Witnesses | SteadyPath::WithEarly => self.first_or_early_tick(),
        }
        self.stats.frames += 1;
        // (The interval pass set `early_next` for this frame's early verdicts.)
        Ok(Verdicts { monitor: self, next: 0 })
    }

    /// Ends the trace: returns the remaining verdicts, computed with windows
    /// clipped to the trace (`max ∅ = −inf`, `min ∅ = +inf`), in time order per
    /// spec. The monitor runs its flush lazily, as the iterator is advanced; if
    /// the iterator is dropped early, calling `finish` again resumes where it
    /// stopped. After this, [`Monitor::step`] fails until [`Monitor::reset`].
    pub fn finish(&mut self) -> Finish<'_, 't, 's> {
        if self.end.is_none() {
            self.end = Some(self.tick);
            self.flush_next = self.plan.table.spec_count(); // the last frame's verdicts were returned by `step`
        }
        Finish { monitor: self }
    }

    #[inline]
    fn not_finished(&self) -> Result<(), FrameError> {
        if self.end.is_some() { Err(FrameError::Finished) } else { Ok(()) }
    }

    /// Checks `frame` and computes every signal node's value into its slot.
    /// Only value slots are written, and they are rewritten every frame, so a
    /// rejection leaves the monitor's state as it was.
    #[inline]
    fn accept(&mut self, frame: &[f32]) -> Result<(), FrameError> {
        self.not_finished()?;
        if self.plan.frame_is_signals {
            check_frame(&self.plan.table, frame)?;
            // `check_frame` made sure the frame has every input. One or two
            // scalars are stored by hand: a call to memcpy for four or eight
            // bytes cost 14 instructions a frame (callgrind), more than a
            // window's tick.
            let n = self.plan.signals.len();
            match (self.state.get_mut(..n), frame.get(..n)) {
                (Some([slot]), Some([x])) => *slot = x.to_bits(),
                (Some([a, b]), Some([x, y])) => (*a, *b) = (x.to_bits(), y.to_bits()),
                (Some(slots), Some(values)) => slots.copy_from_slice(bytemuck::cast_slice(values)),
                _ => {}
            }
            return Ok(());
        }
        if self.plan.scalar_signals {
            check_frame(&self.plan.table, frame)?;
            // Every signal is a scalar input: its float, straight from the frame.
            for (slot, r) in self.state.iter_mut().zip(self.plan.signals.iter().map(NodeRecord::new)) {
                let offset = self.plan.table.input_offset(r.scalar_input());
                *slot = frame.get(offset).copied().unwrap_or(0.0).to_bits();
            }
            return Ok(());
        }
        accept(&self.plan.table, self.plan.finite, frame, self.state, 1, 0)
    }

    /// [`Monitor::step`]'s tick before the steady state or with early
    /// verdicts: out of line, so that the steady path keeps its registers.
    #[inline(never)]
    fn first_or_early_tick(&mut self) {
        if self.early_verdicts_left() {
            self.discard_early_verdicts();
        }
        if self.steady == SteadyPath::WithEarly && !self.witnesses && self.tick >= self.plan.steady_from {
            // The steady value pass itself, without `run_tick`'s tests.
            self.steady_tick();
        } else {
            self.run_tick(true);
        }
        if self.early {
            self.interval_pass();
        }
    }

    /// One forward pass over the formula nodes, then the tick advances.
    #[inline]
    fn run_tick(&mut self, has_frame: bool) {
        if has_frame && self.end.is_none() && self.tick >= self.plan.steady_from {
            return match (self.witnesses, self.early) {
                (true, true) => self.witness_steady_tick::<true>(),
                (true, false) => self.witness_steady_tick::<false>(),
                (false, _) => self.steady_tick(),
            };
        }
        if self.witnesses {
            self.witness_tick(has_frame);
        } else {
            let (vals, regions) = self.state.split_at_mut(self.plan.table.node_count());
            let pass =
                Pass { table: &self.plan.table, tick0: self.tick, end: self.end, count: 1, has_frame, stride: 1 };
            pass.run::<true>(vals, regions, None);
        }
        self.tick += 1;
    }

    /// A tick in the steady state (a frame came, the trace goes on, every
    /// node emits): the compiled pass if there is one, else the interpreter's.
    #[inline(always)]
    fn steady_tick(&mut self) {
        let (vals, regions) = self.state.split_at_mut(self.plan.table.node_count());
        match self.plan.compiled {
            // Without the interval rings of early verdicts, which follow: the
            // pass takes exactly the node state.
            Some(run) => {
                let node_state = self.plan.table.state_words().saturating_sub(vals.len());
                if !run(vals, regions.get_mut(..node_state).unwrap_or(&mut [])) {
                    // Not this table's state sizes (`use_compiled` checked the
                    // fingerprint, so this does not happen): interpret.
                    run_steady(self.plan.formula, self.plan.comparisons, self.plan.signals.len(), vals, regions);
                }
            }
            None => run_steady(self.plan.formula, self.plan.comparisons, self.plan.signals.len(), vals, regions),
        }
        self.tick += 1;
    }

    /// The verdict of spec `s` at the tick just run, if it emitted one.
    #[inline]
    fn verdict(&self, s: usize) -> Option<Verdict> {
        let spec = SpecRecord::new(self.plan.specs.get(s)?);
        let (root, delay) = (spec.root(), spec.delay());
        let last = self.tick.wrapping_sub(1);
        let t = last.checked_sub(delay as u64)?;
        let frame = match self.end {
            None => last,
            Some(n) if t < n => n.saturating_sub(1),
            Some(_) => return None,
        };
        let (rho, witness) = if self.witnesses {
            // The witness pass keeps the values in its own state (the value
            // slots of formula nodes only with early verdicts, which read them).
            let v = self.root_witnessed(root);
            (v.rho, Some(v.witness))
        } else {
            (f32::from_bits(*self.state.get(root.index())?), None)
        };
        Some(Verdict { spec: SpecId(s as u32), t, frame, lo: rho, hi: rho, is_final: true, witness })
    }
}

#[cfg(all(test, feature = "alloc"))]
mod tests;
