//! What the monitor reports: [`Verdict`]s, the iterators that deliver them
//! ([`Verdicts`] from a step, [`Finish`] at the end of a trace), and the
//! [`Stats`] a deployment prints.

use super::Monitor;
use crate::table::SpecId;
use crate::witness::Witness;

/// A robustness value that has become final: `ρ(spec, t) = rho`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// The spec.
    pub spec: SpecId,
    /// The time (frame index) the value is about — not the frame it was emitted at.
    pub t: u64,
    /// The newest frame when the verdict was emitted (during [`Monitor::finish`],
    /// the last frame of the trace).
    pub frame: u64,
    /// `lo ≤ ρ(spec, t)`, whatever frames come next (none included).
    pub lo: f32,
    /// `ρ(spec, t) ≤ hi`, whatever frames come next.
    pub hi: f32,
    /// Whether the value is final (`lo == hi == ρ(spec, t)`); otherwise this is
    /// an early verdict: the sign of `ρ(spec, t)` is already certain.
    pub is_final: bool,
    /// For a final verdict of a monitor with [`crate::Options::witnesses`]:
    /// the comparison and frame whose value `ρ` is (a constant's or an empty
    /// window's `±inf` has a witness without a frame); `None` otherwise.
    pub witness: Option<Witness>,
}

impl Verdict {
    /// The robustness, for a final verdict.
    pub fn rho(&self) -> Option<f32> {
        self.is_final.then_some(self.lo)
    }
    /// Whether `ρ(spec, t) < 0` is certain.
    pub fn is_violation(&self) -> bool {
        self.hi < 0.0
    }
    /// Whether `ρ(spec, t) > 0` is certain.
    pub fn is_satisfaction(&self) -> bool {
        self.lo > 0.0
    }
}

/// Counters a deployment reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Frames accepted.
    pub frames: u64,
    /// Frames rejected by [`Monitor::step`].
    pub rejected: u64,
}

/// The verdicts a frame made final (and, with early verdicts on, those whose
/// sign became certain), from [`Monitor::step`]. Most are computed already
/// (a combination's early verdicts are found as they are taken); dropping
/// the iterator discards the ones not yet taken: none of them comes at a
/// later frame.
#[derive(Debug)]
pub struct Verdicts<'m, 't, 's> {
    pub(super) monitor: &'m mut Monitor<'t, 's>,
    pub(super) next: usize,
}

impl Iterator for Verdicts<'_, '_, '_> {
    type Item = Verdict;
    #[inline]
    fn next(&mut self) -> Option<Verdict> {
        while self.next < self.monitor.plan.specs.len() {
            self.next += 1;
            if let Some(v) = self.monitor.verdict(self.next - 1) {
                return Some(v);
            }
        }
        if self.monitor.early_verdicts_left() { self.monitor.next_early_verdict() } else { None }
    }
}

/// The remaining verdicts at the end of a trace, from [`Monitor::finish`]; the
/// monitor runs its flush ticks as this iterator is advanced.
#[derive(Debug)]
pub struct Finish<'m, 't, 's> {
    pub(super) monitor: &'m mut Monitor<'t, 's>,
}

impl Iterator for Finish<'_, '_, '_> {
    type Item = Verdict;
    fn next(&mut self) -> Option<Verdict> {
        let m = &mut *self.monitor;
        let end = m.end? + m.plan.table.max_delay() as u64;
        loop {
            while m.flush_next < m.plan.table.spec_count() {
                m.flush_next += 1;
                if let Some(v) = m.verdict(m.flush_next - 1) {
                    return Some(v);
                }
            }
            if m.tick >= end {
                return None;
            }
            m.run_tick(false);
            m.flush_next = 0;
        }
    }
}
