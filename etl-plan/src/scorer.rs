//! Batch scoring of predicted traces through the compiled monitor.
//!
//! The history — the frames that really happened — runs once, in a monitor the
//! caller keeps. Each candidate continuation is scored on a fork of it
//! ([`Monitor::fork_into`]): its predicted frames are stepped, the trace ends
//! ([`Monitor::finish`], windows clipped to the trace as in the reference
//! evaluator), and `ρ(spec, 0)` is read off. No allocation per candidate: the
//! fork lives in one scratch buffer made at setup.

use etl_runtime::table::SpecId;
use etl_runtime::{Monitor, MonitorTable};

/// Scores `history + prediction` traces for one spec.
#[derive(Debug)]
pub struct BatchScorer {
    spec: SpecId,
    frame_len: usize,
    scratch: Vec<u32>,
}

impl BatchScorer {
    /// A scorer for `spec` of `table` (for monitors made with [`Monitor::new`]).
    pub fn new(table: &MonitorTable<'_>, spec: SpecId) -> BatchScorer {
        BatchScorer { spec, frame_len: table.frame_len(), scratch: vec![0; table.state_words()] }
    }

    /// Bytes of its scratch monitor state.
    pub fn buffer_bytes(&self) -> usize {
        self.scratch.len() * 4
    }

    /// The spec scored.
    pub fn spec(&self) -> SpecId {
        self.spec
    }

    /// `ρ(spec, 0)` over the history's frames followed by `predicted`
    /// (`frames × frame_len`). A prediction the monitor rejects (NaN, wrong
    /// size) scores −inf: never chosen. The history must not have passed the
    /// spec's delay (then `ρ(spec, 0)` is already final and nothing can change it);
    /// if it has, the result is −inf as well.
    pub fn score(&mut self, history: &Monitor<'_, '_>, predicted: &[f32]) -> f32 {
        let Ok(mut what_if) = history.fork_into(&mut self.scratch) else { return f32::NEG_INFINITY };
        let spec = self.spec;
        let mut found = None;
        for frame in predicted.chunks_exact(self.frame_len) {
            match what_if.step(frame) {
                Ok(verdicts) => {
                    for v in verdicts {
                        if v.spec == spec && v.t == 0 {
                            found = v.rho();
                        }
                    }
                }
                Err(_) => return f32::NEG_INFINITY,
            }
        }
        if found.is_none() {
            found = what_if.finish().find(|v| v.spec == spec).filter(|v| v.t == 0).and_then(|v| v.rho());
        }
        found.unwrap_or(f32::NEG_INFINITY)
    }

    /// Scores `candidates` predictions of `horizon` frames each (`predictions`
    /// is `candidates × horizon × frame_len`) into `out`.
    pub fn score_all(&mut self, history: &Monitor<'_, '_>, predictions: &[f32], horizon: usize, out: &mut [f32]) {
        for (o, p) in out.iter_mut().zip(predictions.chunks_exact(horizon * self.frame_len)) {
            *o = self.score(history, p);
        }
    }
}
