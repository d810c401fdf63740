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
use crate::witness::{Witness, Witnessed};

/// Words of a time's witness keys in an early-witness ring: `lo`'s key, then
/// `hi`'s (each low half first).
const WITNESS_SLOT_WORDS: usize = 4;

/// What the interval pass computes with: plain bounds, or bounds with the
/// witness of each end ([`crate::Options::witnesses`]: an early verdict names
/// the comparison and frame its deciding bound comes from). The pass is
/// written once, over this.
trait Bound: Copy {
    const TOP: Self;
    const BOTTOM: Self;
    fn min(self, other: Self) -> Self;
    fn max(self, other: Self) -> Self;
    fn negated(self) -> Self;
    /// A node's range end: what an unseen frame may hold (no witness).
    fn unseen(v: f32) -> Self;
    /// `[lo, hi]` of node `n` (a base, not a delay line) at time `k`.
    fn read(m: &Monitor<'_, '_>, n: NodeId, k: u64) -> (Self, Self);
    /// Writes `[lo, hi]` (the plain ring through [`Monitor::write`]).
    fn write(m: &mut Monitor<'_, '_>, n: NodeId, k: u64, b: (Self, Self), fresh: bool, is_final: bool);
    /// The running aggregate an unbounded past node's main pass keeps.
    fn running(m: &Monitor<'_, '_>, n: NodeId) -> Self;
}

impl Bound for f32 {
    const TOP: f32 = TOP;
    const BOTTOM: f32 = BOTTOM;
    fn min(self, other: f32) -> f32 {
        and(self, other)
    }
    fn max(self, other: f32) -> f32 {
        or(self, other)
    }
    fn negated(self) -> f32 {
        not(self)
    }
    fn unseen(v: f32) -> f32 {
        v
    }
    fn read(m: &Monitor<'_, '_>, n: NodeId, k: u64) -> (f32, f32) {
        let at = m.slot(n, k);
        (f32::from_bits(m.state[at]), f32::from_bits(m.state[at + 1]))
    }
    fn write(m: &mut Monitor<'_, '_>, n: NodeId, k: u64, (lo, hi): (f32, f32), fresh: bool, is_final: bool) {
        m.write(n, k, lo, hi, fresh, is_final);
    }
    fn running(m: &Monitor<'_, '_>, n: NodeId) -> f32 {
        let at = m.plan.table.node_state_offset(n);
        f32::from_bits(m.state.get(at).copied().unwrap_or(0))
    }
}

impl Bound for Witnessed {
    const TOP: Witnessed = Witnessed::TOP;
    const BOTTOM: Witnessed = Witnessed::BOTTOM;
    fn min(self, other: Witnessed) -> Witnessed {
        Witnessed::min(self, other)
    }
    fn max(self, other: Witnessed) -> Witnessed {
        Witnessed::max(self, other)
    }
    fn negated(self) -> Witnessed {
        Witnessed::negated(self)
    }
    fn unseen(v: f32) -> Witnessed {
        Witnessed { rho: v, witness: Witness::HIGH }
    }
    fn read(m: &Monitor<'_, '_>, n: NodeId, k: u64) -> (Witnessed, Witnessed) {
        let (lo, hi) = <f32 as Bound>::read(m, n, k);
        let at = m.witness_slot(n, k);
        let key = |i: usize| {
            let w = |j: usize| u64::from(m.state.get(at + j).copied().unwrap_or(0));
            Witness(w(i) | (w(i + 1) << 32))
        };
        (Witnessed { rho: lo, witness: key(0) }, Witnessed { rho: hi, witness: key(2) })
    }
    fn write(
        m: &mut Monitor<'_, '_>,
        n: NodeId,
        k: u64,
        (lo, hi): (Witnessed, Witnessed),
        fresh: bool,
        is_final: bool,
    ) {
        m.write(n, k, lo.rho, hi.rho, fresh, is_final);
        let at = m.witness_slot(n, k);
        if let Some(words) = m.state.get_mut(at..at + WITNESS_SLOT_WORDS) {
            words.copy_from_slice(&[
                lo.witness.0 as u32,
                (lo.witness.0 >> 32) as u32,
                hi.witness.0 as u32,
                (hi.witness.0 >> 32) as u32,
            ]);
        }
    }
    fn running(m: &Monitor<'_, '_>, n: NodeId) -> Witnessed {
        let at = m.witness_base() + super::witness_pass::SCALE * m.plan.table.node_state_offset(n);
        Witnessed::load(m.state.get(at..).unwrap_or(&[]))
    }
}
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

    /// Index of the witness keys of node `n`'s ring slot for time `k`: the
    /// early-witness rings follow the witness state, four words for every
    /// three-word slot of the interval rings.
    fn witness_slot(&self, n: NodeId, k: u64) -> usize {
        let table = self.plan.table;
        let cap = (table.node_ring_capacity(n) as u64).max(1);
        let rings = self.witness_base() + super::witness_pass::SCALE * table.state_words();
        let first = table.node_ring_offset(n) / SLOT_WORDS as usize;
        rings + (first + (k % cap) as usize) * WITNESS_SLOT_WORDS
    }

    /// `[lo, hi]` of operand `x` at time `k ≤ f` (through delay lines).
    fn bounds(&self, x: NodeId, k: u64) -> (f32, f32) {
        <f32 as Bound>::read(self, self.plan.table.base(x), k)
    }

    /// [`Monitor::bounds`], with or without witnesses.
    fn bounds_of<B: Bound>(&self, x: NodeId, k: u64) -> (B, B) {
        B::read(self, self.plan.table.base(x), k)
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
                if self.witnesses {
                    let at = self.witness_base() + super::witness_pass::SCALE * i;
                    let v = Witnessed::load(self.state.get(at..).unwrap_or(&[]));
                    Bound::write(self, n, t, (v, v), t == f, true);
                } else {
                    let v = f32::from_bits(self.state[i]);
                    self.write(n, t, v, v, t == f, true);
                }
            }
            let first_open = (f + 1).saturating_sub(d);
            if self.witnesses {
                self.open_times::<Witnessed>(n, first_open, f);
            } else {
                self.open_times::<f32>(n, first_open, f);
            }
        }
    }

    /// Recomputes `[lo, hi]` of node `n` for its open times `first..=f`.
    fn open_times<B: Bound>(&mut self, n: NodeId, first: u64, f: u64) {
        let op = self.plan.table.node(n);
        let table = self.plan.table;
        let range = |x: NodeId| table.node_range(x);
        // Running aggregates for the unbounded past operators, from the main
        // pass's state (all final operand values folded in).
        let mut run = (B::running(self, n), B::running(self, n));
        for t in first..=f {
            let (lo, hi): (B, B) = match op {
                Op::Not { x } => {
                    let (l, h) = self.bounds_of::<B>(x, t);
                    (h.negated(), l.negated())
                }
                Op::And { x, y } | Op::Or { x, y } => {
                    let ((a, b), (c, e)) = (self.bounds_of::<B>(x, t), self.bounds_of::<B>(y, t));
                    if matches!(op, Op::And { .. }) { (a.min(c), b.min(e)) } else { (a.max(c), b.max(e)) }
                }
                Op::Eventually { x, window } | Op::Always { x, window } => {
                    let max = matches!(op, Op::Eventually { .. });
                    let (mut lo, mut hi) = if max { (B::BOTTOM, B::BOTTOM) } else { (B::TOP, B::TOP) };
                    let last = (t + window.hi as u64).min(f);
                    for k in t + window.lo as u64..=last {
                        let (l, h) = self.bounds_of::<B>(x, k);
                        (lo, hi) = if max { (lo.max(l), hi.max(h)) } else { (lo.min(l), hi.min(h)) };
                    }
                    // Positions past `f` may be absent, or hold anything in the range.
                    if t + window.hi as u64 > f {
                        if max { hi = hi.max(B::unseen(range(x).hi)) } else { lo = lo.min(B::unseen(range(x).lo)) }
                    }
                    (lo, hi)
                }
                Op::Once { x, window } | Op::Historically { x, window } => {
                    let max = matches!(op, Op::Once { .. });
                    let (mut lo, mut hi) = if max { (B::BOTTOM, B::BOTTOM) } else { (B::TOP, B::TOP) };
                    if t >= window.lo as u64 {
                        for k in t.saturating_sub(window.hi as u64)..=t - window.lo as u64 {
                            let (l, h) = self.bounds_of::<B>(x, k);
                            (lo, hi) = if max { (lo.max(l), hi.max(h)) } else { (lo.min(l), hi.min(h)) };
                        }
                    }
                    (lo, hi)
                }
                Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => {
                    let (l, h) = self.bounds_of::<B>(x, t);
                    run = if matches!(op, Op::OnceUnbounded { .. }) {
                        (run.0.max(l), run.1.max(h))
                    } else {
                        (run.0.min(l), run.1.min(h))
                    };
                    run
                }
                Op::SinceUnbounded { phi, psi } => {
                    let ((pl, ph), (ql, qh)) = (self.bounds_of::<B>(phi, t), self.bounds_of::<B>(psi, t));
                    run = (ql.max(pl.min(run.0)), qh.max(ph.min(run.1)));
                    run
                }
                Op::Until { phi, psi, window } => {
                    // max over witnesses k of min(ψ(k), min φ over [t+lo, k))
                    let (mut lo, mut hi) = (B::BOTTOM, B::BOTTOM);
                    let (mut hold_lo, mut hold_hi) = (B::TOP, B::TOP);
                    let last = (t + window.hi as u64).min(f);
                    for k in t + window.lo as u64..=last {
                        let ((pl, ph), (ql, qh)) = (self.bounds_of::<B>(phi, k), self.bounds_of::<B>(psi, k));
                        lo = lo.max(ql.min(hold_lo));
                        hi = hi.max(qh.min(hold_hi));
                        hold_lo = hold_lo.min(pl);
                        hold_hi = hold_hi.min(ph);
                    }
                    // The best witness past `f` is `f + 1`: φ needs to hold only up to `f`.
                    if t + window.hi as u64 > f {
                        hi = hi.max(B::unseen(range(psi).hi).min(hold_hi));
                    }
                    (lo, hi)
                }
                Op::Since { phi, psi, window } => {
                    // max over witnesses k of min(ψ(k), min φ over (k, t−lo]), newest first
                    let (mut lo, mut hi) = (B::BOTTOM, B::BOTTOM);
                    if t >= window.lo as u64 {
                        let (mut hold_lo, mut hold_hi) = (B::TOP, B::TOP);
                        let newest = t - window.lo as u64;
                        let oldest = t.saturating_sub(window.hi as u64);
                        for k in (oldest..=newest).rev() {
                            let ((pl, ph), (ql, qh)) = (self.bounds_of::<B>(phi, k), self.bounds_of::<B>(psi, k));
                            lo = lo.max(ql.min(hold_lo));
                            hi = hi.max(qh.min(hold_hi));
                            hold_lo = hold_lo.min(pl);
                            hold_hi = hold_hi.min(ph);
                        }
                    }
                    (lo, hi)
                }
                // Delay 0: no open times.
                Op::Const { .. } | Op::Cmp { .. } | Op::Input { .. } | Op::Dist { .. } | Op::Delay { .. } => return,
            };
            B::write(self, n, t, (lo, hi), t == f, false);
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
                // The bound that decided it: `hi` of a violation, `lo` of a satisfaction.
                let witness = self.witnesses.then(|| {
                    let (l, h) = self.bounds_of::<Witnessed>(root, t);
                    if hi < 0.0 { h.witness } else { l.witness }
                });
                return Some(Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness });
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
