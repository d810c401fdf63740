//! Early verdicts: bounds on the robustness of every time whose window is still
//! open, and the verdicts whose sign is already certain.
//!
//! Each node with robustness keeps an *interval ring*: `[lo, hi]` for its most
//! recent times (capacity stated in the table). After the main pass of a frame
//! `f`, the interval pass writes each node's final value for `t = f − D` and
//! recomputes `[lo, hi]` for its open times `t ∈ (f − D, f]` from its operands'
//! rings. A frame after `f` may not exist (the trace may end), so a window
//! position past `f` counts as possibly absent, or present with any value in
//! the operand's range. Every operator is monotone in its operands (negation
//! swaps the bounds), so bounds of the result come from bounds of the operands.

use super::{Monitor, Verdict};
use crate::robustness::{BOTTOM, TOP, and, not, or};
use crate::table::{NodeId, Op, Opcode, Range, SLOT_WORDS, SpecId};

/// Slot flag: an early verdict was emitted for this time.
const DECIDED: u32 = 1;
/// Slot flag: ... at this frame.
const NEW: u32 = 2;

impl Monitor<'_, '_> {
    /// Index of the slot of node `n` (its base's ring) for time `k`.
    fn slot(&self, n: NodeId, k: u64) -> usize {
        // Validated tables give every ring read here a capacity ≥ 1; `max`
        // keeps even a broken invariant from dividing by zero.
        let cap = (self.plan.table.node_ring_capacity(n) as u64).max(1);
        self.plan.table.state_words() + self.plan.table.node_ring_offset(n) + (k % cap) as usize * SLOT_WORDS as usize
    }

    /// `[lo, hi]` of operand `x` at time `k ≤ f` (through delay lines).
    fn bounds(&self, x: NodeId, k: u64) -> (f32, f32) {
        let at = self.slot(self.plan.table.base(x), k);
        (f32::from_bits(self.state[at]), f32::from_bits(self.state[at + 1]))
    }

    fn write(&mut self, n: NodeId, k: u64, lo: f32, hi: f32, fresh: bool, is_final: bool) {
        let at = self.slot(n, k);
        let mut flags = if fresh { 0 } else { self.state[at + 2] & DECIDED };
        let decided = lo > 0.0 || hi < 0.0;
        if decided && flags & DECIDED == 0 && !is_final {
            flags = DECIDED | NEW;
        }
        self.state[at] = lo.to_bits();
        self.state[at + 1] = hi.to_bits();
        self.state[at + 2] = flags;
    }

    /// The interval pass after frame `f = tick − 1`.
    pub(super) fn interval_pass(&mut self) {
        let f = self.tick - 1;
        let table = self.plan.table;
        for i in table.signal_count()..table.node_count() {
            let n = NodeId(i as u32);
            if table.node_ring_capacity(n) == 0 || table.node_opcode(n) == Some(Opcode::Delay) {
                continue;
            }
            let d = table.node_delay(n) as u64;
            if let Some(t) = f.checked_sub(d) {
                let v = f32::from_bits(self.state[i]);
                self.write(n, t, v, v, t == f, true);
            }
            let first_open = (f + 1).saturating_sub(d);
            self.open_times(n, first_open, f);
        }
    }

    /// Recomputes `[lo, hi]` of node `n` for its open times `first..=f`.
    fn open_times(&mut self, n: NodeId, first: u64, f: u64) {
        let op = self.plan.table.node(n);
        let table = self.plan.table;
        let range = |x: NodeId| table.node_range(x);
        // Running aggregates for the unbounded past operators, from the main
        // pass's state (all final operand values folded in).
        let at = self.plan.table.node_state_offset(n);
        let mut run = (f32::from_bits(self.state.get(at).copied().unwrap_or(0)), 0.0f32);
        run.1 = run.0;
        for t in first..=f {
            let (lo, hi) = match op {
                Op::Not { x } => {
                    let (l, h) = self.bounds(x, t);
                    (not(h), not(l))
                }
                Op::And { x, y } | Op::Or { x, y } => {
                    let ((a, b), (c, e)) = (self.bounds(x, t), self.bounds(y, t));
                    if matches!(op, Op::And { .. }) { (and(a, c), and(b, e)) } else { (or(a, c), or(b, e)) }
                }
                Op::Eventually { x, window } | Op::Always { x, window } => {
                    let max = matches!(op, Op::Eventually { .. });
                    let (mut lo, mut hi) = if max { (BOTTOM, BOTTOM) } else { (TOP, TOP) };
                    let last = (t + window.hi as u64).min(f);
                    for k in t + window.lo as u64..=last {
                        let (l, h) = self.bounds(x, k);
                        (lo, hi) = if max { (or(lo, l), or(hi, h)) } else { (and(lo, l), and(hi, h)) };
                    }
                    // Positions past `f` may be absent, or hold anything in the range.
                    if t + window.hi as u64 > f {
                        if max { hi = or(hi, range(x).hi) } else { lo = and(lo, range(x).lo) }
                    }
                    (lo, hi)
                }
                Op::Once { x, window } | Op::Historically { x, window } => {
                    let max = matches!(op, Op::Once { .. });
                    let (mut lo, mut hi) = if max { (BOTTOM, BOTTOM) } else { (TOP, TOP) };
                    if t >= window.lo as u64 {
                        for k in t.saturating_sub(window.hi as u64)..=t - window.lo as u64 {
                            let (l, h) = self.bounds(x, k);
                            (lo, hi) = if max { (or(lo, l), or(hi, h)) } else { (and(lo, l), and(hi, h)) };
                        }
                    }
                    (lo, hi)
                }
                Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => {
                    let (l, h) = self.bounds(x, t);
                    run = if matches!(op, Op::OnceUnbounded { .. }) {
                        (or(run.0, l), or(run.1, h))
                    } else {
                        (and(run.0, l), and(run.1, h))
                    };
                    run
                }
                Op::SinceUnbounded { phi, psi } => {
                    let ((pl, ph), (ql, qh)) = (self.bounds(phi, t), self.bounds(psi, t));
                    run = (or(ql, and(pl, run.0)), or(qh, and(ph, run.1)));
                    run
                }
                Op::Until { phi, psi, window } => {
                    // max over witnesses k of min(ψ(k), min φ over [t+lo, k))
                    let (mut lo, mut hi) = (BOTTOM, BOTTOM);
                    let (mut hold_lo, mut hold_hi) = (TOP, TOP);
                    let last = (t + window.hi as u64).min(f);
                    for k in t + window.lo as u64..=last {
                        let ((pl, ph), (ql, qh)) = (self.bounds(phi, k), self.bounds(psi, k));
                        lo = or(lo, and(ql, hold_lo));
                        hi = or(hi, and(qh, hold_hi));
                        hold_lo = and(hold_lo, pl);
                        hold_hi = and(hold_hi, ph);
                    }
                    // The best witness past `f` is `f + 1`: φ needs to hold only up to `f`.
                    if t + window.hi as u64 > f {
                        hi = or(hi, and(range(psi).hi, hold_hi));
                    }
                    (lo, hi)
                }
                Op::Since { phi, psi, window } => {
                    // max over witnesses k of min(ψ(k), min φ over (k, t−lo]), newest first
                    let (mut lo, mut hi) = (BOTTOM, BOTTOM);
                    if t >= window.lo as u64 {
                        let (mut hold_lo, mut hold_hi) = (TOP, TOP);
                        let newest = t - window.lo as u64;
                        let oldest = t.saturating_sub(window.hi as u64);
                        for k in (oldest..=newest).rev() {
                            let ((pl, ph), (ql, qh)) = (self.bounds(phi, k), self.bounds(psi, k));
                            lo = or(lo, and(ql, hold_lo));
                            hi = or(hi, and(qh, hold_hi));
                            hold_lo = and(hold_lo, pl);
                            hold_hi = and(hold_hi, ph);
                        }
                    }
                    (lo, hi)
                }
                // Delay 0: no open times.
                Op::Const { .. } | Op::Cmp { .. } | Op::Input { .. } | Op::Dist { .. } | Op::Delay { .. } => return,
            };
            self.write(n, t, lo, hi, t == f, false);
        }
    }

    /// The next early verdict of this frame, for [`crate::Verdicts`].
    pub(super) fn next_early_verdict(&mut self) -> Option<Verdict> {
        if self.end.is_some() {
            return None;
        }
        let f = self.tick.checked_sub(1)?;
        while self.early_next.0 < self.plan.table.spec_count() {
            let (s, offset) = self.early_next;
            let (root, delay) = self.plan.table.spec_slot(SpecId(s as u32));
            let d = delay as u64;
            let first = (f + 1).saturating_sub(d);
            let t = first + offset;
            if d == 0 || t > f {
                self.early_next = (s + 1, 0);
                continue;
            }
            self.early_next.1 += 1;
            let at = self.slot(root, t);
            if self.state[at + 2] & NEW != 0 {
                let (lo, hi) = self.bounds(root, t);
                return Some(Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness: None });
            }
        }
        None
    }

    /// Bounds on `ρ(spec, t)` given the frames seen so far, for a time whose
    /// window is still open (or closed so recently that its ring still holds
    /// it, then `lo == hi`); `None` for other times or without early verdicts.
    pub fn interval(&self, spec: SpecId, t: u64) -> Option<Range> {
        if !self.early || spec.index() >= self.plan.table.spec_count() || self.end.is_some() {
            return None;
        }
        let f = self.tick.checked_sub(1)?;
        let (root, _) = self.plan.table.spec_slot(spec);
        let cap = self.plan.table.node_ring_capacity(root) as u64;
        if t > f || t + cap <= f || cap == 0 {
            // Delay-0 specs keep no ring unless something reads them.
            return None;
        }
        let (lo, hi) = self.bounds(root, t);
        Some(Range { lo, hi })
    }
}
