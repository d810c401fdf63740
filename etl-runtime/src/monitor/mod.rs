//! The streaming monitor: one forward pass over the table per frame.
//!
//! This module holds the monitor's API and its bookkeeping (ticks, verdicts,
//! the flush); [`frame`] checks a frame and computes its signals, [`pass`]
//! runs the formula nodes.

mod early;
mod error;
mod frame;
pub(crate) mod node;
mod pass;
mod plan;
mod verdict;

pub use error::{BatchError, FrameError, StorageError};
pub use frame::check_frame;
pub use verdict::{Finish, Stats, Verdict, Verdicts};

use frame::{accept, all_finite, frame_error};
use pass::{Pass, run_steady};
use plan::Plan;

use crate::compiled::{self, CompiledMismatch, CompiledPass};
use crate::robustness;
use crate::table::{MonitorTable, NodeId, NodeRecord, Op, SpecId, SpecRecord};
use crate::window::{Blocks, Max, Min, Since, Until};
use core::fmt;

/// A streaming monitor over a loaded table and caller-supplied state.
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
    /// During the flush: the next spec whose verdict for the last tick is still
    /// to be returned (kept here so a dropped [`Finish`] loses nothing).
    flush_next: usize,
    /// Where [`Verdicts`] stands in the early verdicts: (spec, time offset).
    early_next: (usize, u64),
    stats: Stats,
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

impl<'t, 's> Monitor<'t, 's> {
    /// A monitor at the start of a trace.
    ///
    /// # Errors
    /// [`StorageError`] unless `state.len() == table.state_words()`.
    pub fn new(table: MonitorTable<'t>, state: &'s mut [u32]) -> Result<Monitor<'t, 's>, StorageError> {
        Monitor::build(table, state, false)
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
        Monitor::build(table, state, true)
    }

    fn build(table: MonitorTable<'t>, state: &'s mut [u32], early: bool) -> Result<Monitor<'t, 's>, StorageError> {
        let needed = if early { table.state_words_with_early() } else { table.state_words() };
        if state.len() != needed {
            return Err(StorageError { needed, found: state.len() });
        }
        let mut m = Monitor {
            plan: Plan::new(table),
            state,
            tick: 0,
            end: None,
            early,
            flush_next: 0,
            early_next: (0, 0),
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
            flush_next: self.flush_next,
            early_next: self.early_next,
            stats: self.stats,
        })
    }

    /// Runs `pass` — this table's steady pass compiled to Rust by `etlc rust`
    /// ([`crate::compiled`]) — instead of the interpreter's node loop, from now
    /// on. The verdicts are the same, bit for bit; the frames' checks and
    /// signals, the first frames, the flush, early verdicts and
    /// [`Monitor::step_batch`] stay the interpreter's.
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
            let region = &mut self.state[at..at + self.plan.table.node_state_words(id)];
            match self.plan.table.node(id) {
                Op::OnceUnbounded { .. } | Op::SinceUnbounded { .. } => region[0] = robustness::BOTTOM.to_bits(),
                Op::HistoricallyUnbounded { .. } => region[0] = robustness::TOP.to_bits(),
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
        self.tick = 0;
        self.end = None;
        self.flush_next = 0;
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
        if !self.early && self.tick >= self.plan.steady_from {
            // The common case, with nothing between the frame and the nodes
            // (`accept` made sure the trace has not ended).
            self.steady_tick();
        } else {
            self.first_or_early_tick();
        }
        self.stats.frames += 1;
        self.early_next = (0, 0);
        Ok(Verdicts { monitor: self, next: 0 })
    }

    /// Words of scratch [`Monitor::step_batch`] uses per frame of a batch: one
    /// value per node. Give it `frames × batch_words_per_frame()` words to take
    /// `frames` frames in one pass.
    pub fn batch_words_per_frame(&self) -> usize {
        self.plan.table.node_count()
    }

    /// Feeds many frames at once (`frames` holds them back to back) and calls
    /// `verdict` with every value that becomes final, in the order
    /// [`Monitor::step`] would return them. The result is bit for bit that of
    /// stepping the frames one by one; the work differs: each node's record is
    /// decoded once per batch and runs over all its frames, with node values
    /// kept in `scratch` — as many frames per pass as `scratch` has room for
    /// (`scratch.len() / batch_words_per_frame()`, at least one). A monitor with
    /// early verdicts steps frame by frame (its interval pass needs every tick).
    ///
    /// ```
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// # let words = etl_runtime::doc_example_table(); // spec `slow = G[0,9] (speed < 0.5)`
    /// use etl_runtime::{Monitor, MonitorTable};
    /// let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
    /// let mut state = vec![0u32; table.state_words()];
    /// let mut monitor = Monitor::new(table, &mut state)?;
    /// let speeds: Vec<f32> = (0..100).map(|i| (i % 7) as f32 / 10.0).collect();
    /// let mut scratch = vec![0u32; 32 * monitor.batch_words_per_frame()]; // 32 frames per pass
    /// let mut finals = 0;
    /// monitor.step_batch(&speeds, &mut scratch, |v| finals += usize::from(v.is_final))?;
    /// assert_eq!(finals, 100 - 9); // ρ(t) for t = 0..90 is final; the rest waits for frames
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// The first frame the monitor rejects, with its position in the batch: the
    /// frames before it are monitored (their verdicts delivered), it and those
    /// after it are not (step or batch them again after fixing or dropping it).
    /// A `scratch` shorter than one frame's words is [`BatchError::Scratch`].
    pub fn step_batch(
        &mut self,
        frames: &[f32],
        scratch: &mut [u32],
        mut verdict: impl FnMut(Verdict),
    ) -> Result<(), BatchError> {
        let frame_len = self.plan.table.frame_len().max(1);
        let nodes = self.plan.table.node_count();
        let per_pass = scratch.len() / nodes.max(1);
        let partial = frames.len() % frame_len;
        if per_pass == 0 {
            return Err(BatchError::Scratch { needed: nodes, found: scratch.len() });
        }
        let total = frames.len() / frame_len;
        let frames = &frames[..total * frame_len];
        if self.early {
            for (index, frame) in frames.chunks_exact(frame_len).enumerate() {
                self.step(frame).map_err(|error| BatchError::Frame { index, error })?.for_each(&mut verdict);
            }
        } else {
            let mut done = 0;
            while done < total {
                let count = per_pass.min(total - done);
                let chunk = &frames[done * frame_len..(done + count) * frame_len];
                let (accepted, rejected) = self.batch_pass(chunk, count, &mut scratch[..count * nodes], &mut verdict);
                if let Some(error) = rejected {
                    self.stats.rejected += 1;
                    return Err(BatchError::Frame { index: done + accepted, error });
                }
                done += count;
            }
        }
        if partial != 0 {
            // A trailing partial frame: everything before it was monitored.
            self.stats.rejected += 1;
            let expected = self.plan.table.frame_len();
            return Err(BatchError::Frame {
                index: total,
                error: FrameError::WrongLength { expected, found: partial },
            });
        }
        Ok(())
    }

    /// One pass over up to `count` frames: checks and signals frame by frame
    /// (stopping at a rejected one), then every formula node over the
    /// accepted frames, then the verdicts in tick order.
    fn batch_pass(
        &mut self,
        chunk: &[f32],
        count: usize,
        vals: &mut [u32],
        verdict: &mut impl FnMut(Verdict),
    ) -> (usize, Option<FrameError>) {
        let frame_len = self.plan.table.frame_len().max(1);
        let (accepted, rejected) = if self.plan.scalar_signals && !self.plan.table.has_declarations() {
            self.accept_scalar_chunk(chunk, count, vals)
        } else {
            let mut accepted = 0;
            let mut rejected = None;
            for (j, frame) in chunk.chunks_exact(frame_len).enumerate() {
                if let Err(e) =
                    self.not_finished().and_then(|()| accept(&self.plan.table, self.plan.finite, frame, vals, count, j))
                {
                    rejected = Some(e);
                    break;
                }
                accepted += 1;
            }
            (accepted, rejected)
        };
        if accepted > 0 {
            let nodes = self.plan.table.node_count();
            let (slots, regions) = self.state.split_at_mut(nodes);
            // Signals of the last accepted frame go to their slots as `step` leaves them.
            for i in 0..self.plan.table.signal_count() {
                slots[i] = vals[i * count + accepted - 1];
            }
            let pass = Pass {
                table: &self.plan.table,
                tick0: self.tick,
                end: None,
                count: accepted,
                has_frame: true,
                stride: count,
            };
            if self.end.is_none() && self.tick >= self.plan.steady_from {
                pass.run_steady_batch(vals, regions, slots);
            } else {
                pass.run::<false>(vals, regions, Some(slots));
            }
            for j in 0..accepted {
                let tick = self.tick + j as u64;
                for s in 0..self.plan.table.spec_count() {
                    let (root, delay) = self.plan.table.spec_slot(SpecId(s as u32));
                    if let Some(t) = tick.checked_sub(delay as u64) {
                        let rho = f32::from_bits(vals[root.index() * count + j]);
                        verdict(Verdict { spec: SpecId(s as u32), t, frame: tick, lo: rho, hi: rho, is_final: true });
                    }
                }
            }
            self.tick += accepted as u64;
            self.stats.frames += accepted as u64;
        }
        (accepted, rejected)
    }

    /// [`Monitor::batch_pass`]'s checks and signals when every signal is an
    /// undeclared scalar input: one finite check over the whole chunk, then
    /// each signal's column copied from the frames. Returns the frames
    /// accepted (those before the first bad one) and why that one was not.
    fn accept_scalar_chunk(&self, chunk: &[f32], count: usize, vals: &mut [u32]) -> (usize, Option<FrameError>) {
        let frame_len = self.plan.table.frame_len();
        if let Err(e) = self.not_finished() {
            return (0, Some(e));
        }
        let (accepted, rejected) = if frame_len == 0 || !all_finite(chunk) {
            // Rare: find the first bad frame the slow way.
            let mut frames = chunk.chunks_exact(frame_len.max(1));
            match frames.position(|f| check_frame(&self.plan.table, f).is_err()) {
                Some(j) => (j, Some(frame_error(&self.plan.table, &chunk[j * frame_len.max(1)..][..frame_len.max(1)]))),
                None => (count, None),
            }
        } else {
            (count, None)
        };
        for i in 0..self.plan.table.signal_count() {
            let offset = self.plan.table.scalar_input_offset(NodeId(i as u32)).unwrap_or(0);
            let column = &mut vals[i * count..i * count + accepted];
            for (v, frame) in column.iter_mut().zip(chunk.chunks_exact(frame_len.max(1))) {
                *v = frame.get(offset).copied().unwrap_or(0.0).to_bits();
            }
        }
        (accepted, rejected)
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
            // `check_frame` made sure the frame has every input.
            let n = self.plan.signals.len();
            if let (Some(slots), Some(values)) = (self.state.get_mut(..n), frame.get(..n)) {
                slots.copy_from_slice(bytemuck::cast_slice(values));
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
        self.run_tick(true);
        if self.early {
            self.interval_pass();
        }
    }

    /// One forward pass over the formula nodes, then the tick advances.
    #[inline]
    fn run_tick(&mut self, has_frame: bool) {
        if has_frame && self.end.is_none() && self.tick >= self.plan.steady_from {
            return self.steady_tick();
        }
        let (vals, regions) = self.state.split_at_mut(self.plan.table.node_count());
        let pass = Pass { table: &self.plan.table, tick0: self.tick, end: self.end, count: 1, has_frame, stride: 1 };
        pass.run::<true>(vals, regions, None);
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
        let rho = f32::from_bits(*self.state.get(root.index())?);
        Some(Verdict { spec: SpecId(s as u32), t, frame, lo: rho, hi: rho, is_final: true })
    }
}

#[cfg(all(test, feature = "alloc"))]
mod tests {
    //! Small end-to-end checks that also run under Miri
    //! (`cargo +nightly miri test -p etl-runtime --features alloc --lib`).
    use super::*;
    use crate::monitor::frame::{FiniteCheck, finite_check};
    use crate::table::{InputKind, Metric, Sense, TableBuilder, Window};
    use alloc::vec;
    use alloc::vec::Vec;

    /// One node of every kind over a scalar and a 2-d input.
    fn every_op_table() -> Vec<u32> {
        let mut b = TableBuilder::new();
        let s = b.input("s", InputKind::Scalar);
        let z = b.input("z", InputKind::Vector { dims: 2 });
        let t = b.target("t", 2, 1, 2, vec![1.0, 0.0, 0.0, 1.0]).unwrap();
        let sig = b.node(Op::Input { input: s }).unwrap();
        let d = b.node(Op::Dist { metric: Metric::Cos, input: z, target: t }).unwrap();
        let p = b.node(Op::Cmp { signal: sig, sense: Sense::Above, threshold: 0.0 }).unwrap();
        let q = b.node(Op::Cmp { signal: d, sense: Sense::Below, threshold: 0.5 }).unwrap();
        let w = Window { lo: 1, hi: 4 };
        let f = b.node(Op::Eventually { x: p, window: w }).unwrap();
        let g = b.node(Op::Always { x: q, window: w }).unwrap();
        let q1 = b.align(q, 1).unwrap();
        let o = b.node(Op::Once { x: q1, window: w }).unwrap();
        let h = b.node(Op::HistoricallyUnbounded { x: p }).unwrap();
        let u = b.node(Op::Until { phi: p, psi: q, window: w }).unwrap();
        let (p1, q1) = (b.align(p, 1).unwrap(), b.align(q, 1).unwrap());
        let si = b.node(Op::Since { phi: p1, psi: q1, window: w }).unwrap();
        let su = b.node(Op::SinceUnbounded { phi: p, psi: q }).unwrap();
        let fg = b.node(Op::Or { x: f, y: g }).unwrap();
        let fgu = b.node(Op::And { x: fg, y: u }).unwrap();
        b.spec("future", fgu);
        let past = b.node(Op::Or { x: o, y: h }).unwrap();
        let past = b.node(Op::And { x: past, y: si }).unwrap();
        let past = b.node(Op::Not { x: past }).unwrap();
        b.spec("past", past);
        b.spec("since", su);
        b.finish().unwrap()
    }

    /// A scalar and a 3-d embedding, read by one distance of `metric` to each
    /// of a single target, a zero target and a set of two.
    fn distance_table(metric: Metric, normalized: bool) -> Vec<u32> {
        let mut b = TableBuilder::new();
        let s =
            b.constrained_input("s", InputKind::Scalar, false, crate::table::Range { lo: -10.0, hi: 10.0 }).unwrap();
        let z = b.constrained_input("z", InputKind::Vector { dims: 3 }, normalized, crate::table::Range::ALL).unwrap();
        let one = b.target("one", 1, 1, 3, vec![0.6, 0.0, 0.8]).unwrap();
        let zero = b.target("zero", 1, 1, 3, vec![0.0; 3]).unwrap();
        let set = b.target("set", 2, 1, 3, vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
        let sig = b.node(Op::Input { input: s }).unwrap();
        let ds = [one, zero, set].map(|t| b.node(Op::Dist { metric, input: z, target: t }).unwrap());
        let mut f = b.node(Op::Cmp { signal: sig, sense: Sense::Above, threshold: 0.0 }).unwrap();
        for d in ds {
            let p = b.node(Op::Cmp { signal: d, sense: Sense::Below, threshold: 0.5 }).unwrap();
            f = b.node(Op::Or { x: f, y: p }).unwrap();
        }
        let g = b.node(Op::Always { x: f, window: Window { lo: 0, hi: 2 } }).unwrap();
        b.spec("g", g);
        b.finish().unwrap()
    }

    /// Where the distances check the embedding's values, a NaN or an infinity
    /// anywhere is rejected exactly as the frame check rejects it, and changes
    /// nothing; finite values that overflow are taken as before.
    #[test]
    fn distances_find_every_non_finite_value_the_frame_check_finds() {
        let finite = [0.6, 0.0, 0.8];
        for metric in [Metric::L1, Metric::L2, Metric::Cos, Metric::CosSim] {
            for normalized in [false, true] {
                let words = distance_table(metric, normalized);
                let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
                assert_eq!(finite_check(&table), FiniteCheck::Distances);
                let mut state = vec![0u32; table.state_words()];
                let mut fused = Monitor::new(table, &mut state).unwrap();
                let mut plain_state = vec![0u32; table.state_words()];
                let mut plain = Monitor::new(table, &mut plain_state).unwrap();
                plain.plan.finite = FiniteCheck::Frame;
                let mut frames: Vec<[f32; 4]> = vec![];
                for i in 0..4 {
                    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 3e38, -3e38, 1e20] {
                        let mut frame = [1.0, finite[0], finite[1], finite[2]];
                        frame[i] = bad;
                        frames.push(frame);
                    }
                    frames.push([0.5, finite[0], finite[1], finite[2]]);
                }
                for frame in &frames {
                    let expected = check_frame(&table, frame);
                    let a: Result<Vec<Verdict>, _> = fused.step(frame).map(Iterator::collect);
                    let b: Result<Vec<Verdict>, _> = plain.step(frame).map(Iterator::collect);
                    assert_eq!(a, b, "{metric:?}, frame {frame:?}");
                    if let Err(e) = expected {
                        assert_eq!(a, Err(e), "{metric:?}, frame {frame:?}");
                    }
                }
                assert_eq!(fused.stats(), plain.stats());
                assert!(fused.stats().rejected >= 4 * 3, "every NaN and infinity is rejected");
                assert_eq!(fused.finish().collect::<Vec<_>>(), plain.finish().collect::<Vec<_>>());
            }
        }
    }

    #[test]
    fn every_op_steps_and_flushes_each_time_once() {
        let words = every_op_table();
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let mut state = vec![0u32; table.state_words()];
        let mut m = Monitor::new(table, &mut state).unwrap();
        let mut seen = [0u64; 3];
        for k in 0..20 {
            let x = (k % 5) as f32 - 2.0;
            for v in m.step(&[x, x, 1.0]).unwrap() {
                assert_eq!(v.t, seen[v.spec.index()]);
                seen[v.spec.index()] += 1;
            }
        }
        assert_eq!(m.step(&[f32::NAN, 0.0, 0.0]).unwrap_err(), FrameError::NonFinite { index: 0 });
        assert!(matches!(m.step(&[0.0]), Err(FrameError::WrongLength { expected: 3, found: 1 })));
        for v in m.finish() {
            assert_eq!(v.t, seen[v.spec.index()]);
            seen[v.spec.index()] += 1;
        }
        assert_eq!(seen, [20; 3]);
        assert_eq!(m.stats(), Stats { frames: 20, rejected: 2 });
        assert_eq!(m.step(&[0.0, 0.0, 0.0]).unwrap_err(), FrameError::Finished);
    }

    #[test]
    fn a_batch_is_the_same_as_single_steps_for_every_op() {
        let words = every_op_table();
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let frames: Vec<f32> = (0..23).flat_map(|k| [(k % 5) as f32 - 2.0, (k % 3) as f32 - 1.0, 1.0]).collect();
        let run = |batch: Option<usize>| {
            let mut state = vec![0u32; table.state_words()];
            let mut m = Monitor::new(table, &mut state).unwrap();
            let mut out = Vec::new();
            match batch {
                None => frames.chunks(3).for_each(|f| out.extend(m.step(f).unwrap())),
                Some(per_pass) => {
                    let mut scratch = vec![0u32; per_pass * m.batch_words_per_frame()];
                    m.step_batch(&frames, &mut scratch, |v| out.push(v)).unwrap();
                }
            }
            out.extend(m.finish());
            out
        };
        let want = run(None);
        assert_eq!(want.len(), 3 * 23);
        for per_pass in [1, 4, 23, 50] {
            assert_eq!(run(Some(per_pass)), want, "{per_pass} frames per pass");
        }
        let mut state = vec![0u32; table.state_words()];
        let mut m = Monitor::new(table, &mut state).unwrap();
        let mut scratch = vec![0u32; 8 * m.batch_words_per_frame()];
        let partial = m.step_batch(&frames[..7], &mut scratch, |_| {});
        assert_eq!(
            partial,
            Err(BatchError::Frame { index: 2, error: FrameError::WrongLength { expected: 3, found: 1 } })
        );
        assert_eq!(m.stats(), Stats { frames: 2, rejected: 1 });
    }

    /// A scalar-only table takes the batch's column path: a bad frame stops
    /// the batch exactly where single steps reject it, and the frames before
    /// it are monitored the same.
    #[test]
    fn a_scalar_batch_stops_at_the_first_bad_frame() {
        let words = crate::doc_example_table();
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        for bad_at in [0, 1, 13, 39] {
            for bad in [f32::NAN, f32::INFINITY] {
                let mut frames: Vec<f32> = (0..40).map(|k| (k % 7) as f32 / 10.0).collect();
                frames[bad_at] = bad;
                let mut state = vec![0u32; table.state_words()];
                let mut stepped = Monitor::new(table, &mut state).unwrap();
                let mut want = Vec::new();
                let mut first_error = None;
                for (k, f) in frames.chunks(1).enumerate() {
                    match stepped.step(f) {
                        Ok(v) => want.extend(v),
                        Err(e) => {
                            first_error = Some(BatchError::Frame { index: k, error: e });
                            break;
                        }
                    }
                }
                for per_pass in [1, 8, 64] {
                    let mut state = vec![0u32; table.state_words()];
                    let mut batched = Monitor::new(table, &mut state).unwrap();
                    let mut scratch = vec![0u32; per_pass * batched.batch_words_per_frame()];
                    let mut got = Vec::new();
                    let result = batched.step_batch(&frames, &mut scratch, |v| got.push(v));
                    assert_eq!(result.err(), first_error, "bad frame {bad_at}, {per_pass} per pass");
                    assert_eq!(got, want);
                    assert_eq!(batched.stats(), stepped.stats());
                    // The rest goes on from the bad frame on, as after single steps.
                    let rest: Vec<f32> = frames[bad_at + 1..].to_vec();
                    batched.step_batch(&rest, &mut scratch, |v| got.push(v)).unwrap();
                    assert_eq!(batched.stats().frames, 39);
                }
            }
        }
    }

    #[test]
    fn a_dropped_flush_resumes_where_it_stopped() {
        let words = every_op_table();
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let mut state = vec![0u32; table.state_words()];
        let mut m = Monitor::new(table, &mut state).unwrap();
        for _ in 0..3 {
            m.step(&[1.0, 1.0, 0.0]).unwrap().for_each(drop);
        }
        let mut got: Vec<(u32, u64)> = m.finish().take(1).map(|v| (v.spec.0, v.t)).collect();
        while let Some(v) = m.finish().next() {
            got.push((v.spec.0, v.t));
        }
        // `past` and `since` (delay 0) were final with each frame; `future` (delay 4) flushes all 3.
        assert_eq!(got, [(0, 0), (0, 1), (0, 2)]);
    }

    #[test]
    fn storage_must_have_the_stated_size() {
        let words = every_op_table();
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let mut state = vec![0u32; table.state_words() + 1];
        assert!(Monitor::new(table, &mut state).is_err());
    }

    #[test]
    fn every_truncation_and_single_word_edit_is_handled() {
        let words = every_op_table();
        let bytes: &[u8] = bytemuck::cast_slice(&words);
        for len in (0..bytes.len()).step_by(4) {
            assert!(MonitorTable::from_bytes(&bytes[..len]).is_err());
        }
        for i in 0..words.len() {
            let mut w = words.clone();
            w[i] = w[i].wrapping_add(1);
            if let Ok((table, _)) = MonitorTable::from_bytes(bytemuck::cast_slice(&w)) {
                // Both modes: final verdicts only, and with the interval pass.
                let mut state = vec![0u32; table.state_words_with_early()];
                let mut m = Monitor::new(table, &mut state[..table.state_words()]).unwrap();
                for _ in 0..6 {
                    let _ = m.step(&[0.5, 0.5, 0.5]).map(Iterator::count);
                }
                let _ = m.finish().count();
                let mut m = Monitor::with_early_verdicts(table, &mut state).unwrap();
                for k in 0..6 {
                    let _ = m.step(&[0.5, 0.5, 0.5]).map(Iterator::count);
                    let _ = m.interval(SpecId(0), k);
                }
                let _ = m.finish().count();
            }
        }
    }
}
