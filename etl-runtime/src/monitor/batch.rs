//! [`Monitor::step_batch`]: many frames per pass, each node run over a column
//! of frames (the same bits as stepping them one by one).

use super::frame::{accept, all_finite, frame_error};
use super::{BatchError, FrameError, Monitor, Pass, Verdict, check_frame};
use crate::table::{NodeId, SpecId};

impl Monitor<'_, '_> {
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
        if self.early || self.witnesses {
            // The interval pass and the witness pass need every tick.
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
                        verdict(Verdict {
                            spec: SpecId(s as u32),
                            t,
                            frame: tick,
                            lo: rho,
                            hi: rho,
                            is_final: true,
                            witness: None,
                        });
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
}
