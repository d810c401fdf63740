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

use super::final_rings::has_own_ring;
use super::sweep::{MaxFold, MinFold, SinceFold, UntilFold};
use super::{Monitor, Verdict};
use crate::robustness::{BOTTOM, TOP, and, not, or};
use crate::table::{NodeId, NodeRecord, Op, Range, SpecId};
use crate::witness::{Witness, Witnessed};

pub(super) use super::ring::{Cursor, DECIDED, FLAGS, NEW, Rings, Stepper, WITNESS_SLOT_WORDS, WRITTEN, write_slot};
pub(super) use super::swept_parts::{SweptParts, Written};

/// What the interval pass computes with: plain bounds, or bounds with the
/// witness of each end ([`crate::Options::witnesses`]: an early verdict names
/// the comparison and frame its deciding bound comes from). The pass is
/// written once, over this.
pub(super) trait Bound: Copy {
    /// Whether the bounds are plain floats (no witnesses): a window sweep of
    /// `min` or `max` then takes [`Monitor::lattice_sweep`], over the words.
    const PLAIN: bool;
    const TOP: Self;
    const BOTTOM: Self;
    fn min(self, other: Self) -> Self;
    fn max(self, other: Self) -> Self;
    fn negated(self) -> Self;
    /// Whether two bounds are the same bits (a sweep by the part that
    /// changed stops at a time whose bounds are as before).
    fn same(self, other: Self) -> bool;
    /// A node's range end: what an unseen frame may hold (no witness).
    fn unseen(v: f32) -> Self;
    /// `[lo, hi]` at time `k` of the node whose ring `c` is (a base, not a delay line).
    #[inline]
    fn read(r: &Rings<'_, '_>, c: &Cursor, k: u64) -> (Self, Self) {
        Self::read_at(r, c, c.index(k))
    }
    /// [`Bound::read`] from ring slot `i` ([`Cursor::index`]; a sweep steps it).
    fn read_at(r: &Rings<'_, '_>, c: &Cursor, i: usize) -> (Self, Self);
    /// Writes `[lo, hi]` (the plain ring through [`Monitor::write`]).
    /// `slot` is the ring index ([`Cursor::index`]) of the time written.
    fn write(m: &mut Monitor<'_, '_>, c: &Cursor, slot: usize, b: (Self, Self), fresh: bool, is_final: bool);
    /// The running aggregate an unbounded past node's main pass keeps.
    fn running(m: &Monitor<'_, '_>, n: NodeId) -> Self;
    /// Node `n`'s value at the tick just run (its value slot, or its
    /// witnessed value in the witness state).
    fn current(m: &Monitor<'_, '_>, n: NodeId) -> Self;
    /// Words of one bound in the sweeps' scratch.
    const WORDS: usize;
    fn load(words: &[u32]) -> Self;
    fn store(self, words: &mut [u32]);
}

impl Bound for f32 {
    const PLAIN: bool = true;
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
    fn same(self, other: f32) -> bool {
        self.to_bits() == other.to_bits()
    }
    fn unseen(v: f32) -> f32 {
        v
    }
    #[inline]
    fn read_at(r: &Rings<'_, '_>, c: &Cursor, i: usize) -> (f32, f32) {
        let at = c.slot_at(i);
        match r.state.get(at..at + 2) {
            Some(&[lo, hi]) => (f32::from_bits(lo), f32::from_bits(hi)),
            _ => (0.0, 0.0),
        }
    }
    fn write(m: &mut Monitor<'_, '_>, c: &Cursor, slot: usize, (lo, hi): (f32, f32), fresh: bool, is_final: bool) {
        m.write(c.slot_at(slot), lo, hi, fresh, is_final);
    }
    fn running(m: &Monitor<'_, '_>, n: NodeId) -> f32 {
        let at = m.plan.table.node_state_offset(n);
        f32::from_bits(m.state.get(at).copied().unwrap_or(0))
    }
    #[inline]
    fn current(m: &Monitor<'_, '_>, n: NodeId) -> f32 {
        f32::from_bits(m.state.get(n.index()).copied().unwrap_or(0))
    }
    const WORDS: usize = 1;
    fn load(words: &[u32]) -> f32 {
        f32::from_bits(words.first().copied().unwrap_or(0))
    }
    fn store(self, words: &mut [u32]) {
        if let Some(w) = words.first_mut() {
            *w = self.to_bits();
        }
    }
}

impl Bound for Witnessed {
    const PLAIN: bool = false;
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
    fn same(self, other: Witnessed) -> bool {
        self.rho.to_bits() == other.rho.to_bits() && self.witness == other.witness
    }
    fn unseen(v: f32) -> Witnessed {
        Witnessed { rho: v, witness: Witness::HIGH }
    }
    fn read_at(r: &Rings<'_, '_>, c: &Cursor, i: usize) -> (Witnessed, Witnessed) {
        let (lo, hi) = <f32 as Bound>::read_at(r, c, i);
        let at = c.witness_slot_at(i);
        let key = |i: usize| {
            let w = |j: usize| u64::from(r.state.get(at + j).copied().unwrap_or(0));
            Witness(w(i) | (w(i + 1) << 32))
        };
        (Witnessed { rho: lo, witness: key(0) }, Witnessed { rho: hi, witness: key(2) })
    }
    fn write(
        m: &mut Monitor<'_, '_>,
        c: &Cursor,
        slot: usize,
        (lo, hi): (Witnessed, Witnessed),
        fresh: bool,
        is_final: bool,
    ) {
        m.write(c.slot_at(slot), lo.rho, hi.rho, fresh, is_final);
        let at = c.witness_slot_at(slot);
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
        m.witnessed_at(m.plan.table.node_state_offset(n))
    }
    fn current(m: &Monitor<'_, '_>, n: NodeId) -> Witnessed {
        m.witnessed_at(n.index())
    }
    const WORDS: usize = Witnessed::WORDS;
    fn load(words: &[u32]) -> Witnessed {
        Witnessed::load(words)
    }
    fn store(self, words: &mut [u32]) {
        Witnessed::store(self, words)
    }
}

impl<'t> Monitor<'t, '_> {
    /// The interval rings, to read.
    pub(super) fn rings(&self) -> Rings<'_, 't> {
        Rings { table: &self.plan.table, state: self.state, layout: self.layout }
    }

    /// `[lo, hi]` of operand `x` at time `k ≤ f` (through delay lines).
    fn bounds(&self, x: NodeId, k: u64) -> (f32, f32) {
        let f = self.tick.saturating_sub(1);
        <f32 as Bound>::read(&self.rings(), &self.rings().operand(x, f), k)
    }

    /// [`Monitor::bounds`], with witnesses.
    fn witnessed_bounds(&self, x: NodeId, k: u64) -> (Witnessed, Witnessed) {
        let f = self.tick.saturating_sub(1);
        Witnessed::read(&self.rings(), &self.rings().operand(x, f), k)
    }

    /// Writes `[lo, hi]` into the ring slot at word `at`, with its flags.
    #[inline]
    fn write(&mut self, at: usize, lo: f32, hi: f32, fresh: bool, is_final: bool) {
        if let Some(slot) = self.state.get_mut(at..at + 3).and_then(|s| <&mut [u32; 3]>::try_from(s).ok()) {
            write_slot(slot, lo, hi, fresh, is_final);
        }
    }

    /// The interval pass after frame `f = tick − 1`.
    pub(super) fn interval_pass(&mut self) {
        let f = self.tick - 1;
        self.swept_from.clear();
        if self.sweeps_open_times {
            self.open_sweeps(f);
        } else {
            // Closed specs alone: the final values, then their pass.
            self.write_final_rings(f);
        }
        let closed_may_decide = self.closed_pass(f);
        // Where `Verdicts` starts on this frame's early verdicts: nowhere if
        // only closed specs can have any and none of them may (by a mask, not
        // a branch: whether one may is the data's).
        let any = closed_may_decide | !self.plan.open_specs_closed;
        let spec = super::EarlyCursor::DONE.spec & usize::from(!any).wrapping_neg();
        self.early_next = super::EarlyCursor { spec, ..super::EarlyCursor::START };
    }

    /// Writes the final value of the node whose value is state word `i`
    /// (with a ring at `ring` of `cap` slots, and `delay`), that of
    /// `t = f − delay`, at slot `t mod cap` (no cursor: most nodes need none
    /// after it).
    #[inline(always)]
    pub(super) fn final_value(&mut self, i: usize, ring: usize, cap: u32, delay: u32, f: u64) {
        let Some((slot, fresh)) = super::ring::final_slot(f, cap, delay) else { return };
        self.final_value_at(i, ring, cap, slot, fresh, f);
    }

    /// [`Monitor::final_value`] into slot `slot` of its ring, known to be
    /// `(f − delay) mod cap` (`fresh`: `delay` is 0).
    #[inline(always)]
    pub(super) fn final_value_at(&mut self, i: usize, ring: usize, cap: u32, slot: usize, fresh: bool, f: u64) {
        if self.witnesses {
            let v = self.witnessed_at(i);
            let own = self.rings().cursor_at(ring, u64::from(cap), f);
            Bound::write(self, &own, slot, (v, v), fresh, true);
        } else {
            super::ring::write_final(self.state, self.plan.table.state_words() + ring, i, slot, fresh);
        }
    }

    /// Whether some node's open times are swept by [`Monitor::open_sweeps`]:
    /// a ring, a delay, and no closed spec keeping it (fixed by the table;
    /// computed once the closed specs have marked their nodes).
    pub(super) fn has_open_sweeps(&self) -> bool {
        let signals = self.plan.table.signal_count();
        let mut formula = self.plan.formula.iter().map(NodeRecord::new).enumerate();
        formula.any(|(k, r)| has_own_ring(r) && self.sweeps(NodeId((signals + k) as u32), r))
    }

    /// Whether [`Monitor::open_sweeps`] sweeps node `n` (record `r`, with its
    /// own ring): it has open times (a delay) and no closed spec keeps them.
    #[inline(always)]
    fn sweeps(&self, n: NodeId, r: NodeRecord<'_>) -> bool {
        r.delay() != 0 && !self.kept_by_closed_spec(n)
    }

    /// Each node's final value, and the open times of every node that has
    /// them and no closed spec keeps, in node order (operands before their
    /// readers).
    fn open_sweeps(&mut self, f: u64) {
        let signals = self.plan.table.signal_count();
        // The past windows over open operands' extrema, in node order.
        self.past_next = self.layout.past;
        // Each record's words read once (no table accessor per field).
        for (k, r) in self.plan.formula.iter().map(NodeRecord::new).enumerate() {
            if !has_own_ring(r) {
                continue;
            }
            self.final_value(signals + k, r.ring_offset(), r.ring_capacity() as u32, r.delay(), f);
            let n = NodeId((signals + k) as u32);
            // Delay 0: no open times. A closed spec keeps its nodes' own.
            if !self.sweeps(n, r) {
                continue;
            }
            let (cap, d) = (r.ring_capacity() as u64, r.delay() as u64);
            let own = self.rings().cursor_at(r.ring_offset(), cap, f);
            // Past windows with a delay (and so a ring, and kept by no closed
            // spec) all come this far: their extrema in node order.
            let first_open = (f + 1).saturating_sub(d);
            if self.past_open_times(r, n, &own, first_open, f) {
                continue;
            }
            let op = r.op();
            if self.witnesses {
                self.open_times::<Witnessed>(n, op, &own, first_open, f);
            } else {
                self.open_times::<f32>(n, op, &own, first_open, f);
            }
        }
    }

    /// [`Monitor::open_times`] of node `n` (record `r`) if it is a past
    /// window over an operand with open times ([`super::past_open`]; its
    /// extrema at [`Monitor::past_next`], moved past them): whether it was.
    #[inline]
    fn past_open_times(&mut self, r: NodeRecord<'_>, n: NodeId, own: &Cursor, first: u64, f: u64) -> bool {
        let words = super::past_open::past_words_of(&self.plan.table, r, n);
        if words == 0 {
            return false;
        }
        let region = self.past_next;
        self.past_next += words;
        self.past_sweep(r.op(), own, first, f, region);
        true
    }

    /// The sweep of past window `n` whose extrema start at word `region`.
    #[inline(never)]
    fn past_sweep(&mut self, op: Op, own: &Cursor, first: u64, f: u64, region: usize) {
        use super::past_open::Sweep;
        let (Op::Once { window, .. } | Op::Historically { window, .. } | Op::Since { window, .. }) = op else {
            // `past_words` is 0 for any other node.
            return;
        };
        let s = Sweep { own: *own, window, first, f, region };
        match (op, self.witnesses) {
            (Op::Once { x, .. }, false) => self.past_open_sweep::<f32, true>(x, &s),
            (Op::Once { x, .. }, true) => self.past_open_sweep::<Witnessed, true>(x, &s),
            (Op::Historically { x, .. }, false) => self.past_open_sweep::<f32, false>(x, &s),
            (Op::Historically { x, .. }, true) => self.past_open_sweep::<Witnessed, false>(x, &s),
            (Op::Since { phi, psi, .. }, false) => self.past_since_sweep::<f32>([psi, phi], &s),
            (Op::Since { phi, psi, .. }, true) => self.past_since_sweep::<Witnessed>([psi, phi], &s),
            _ => {}
        }
    }

    /// Recomputes `[lo, hi]` of node `n` (operation `op`, its ring `own`) for its open times
    /// `first..=f`: a windowed node in one sweep ([`Monitor::windowed`]), the
    /// others time by time.
    #[inline(never)]
    fn open_times<B: Bound>(&mut self, n: NodeId, op: Op, own: &Cursor, first: u64, f: u64) {
        if first > f {
            return;
        }
        let written = match op {
            Op::Eventually { x, window } if B::PLAIN => {
                Written::from(self.lattice_sweep::<true, true>(own, op, x, window, first, f, f))
            }
            Op::Always { x, window } if B::PLAIN => {
                Written::from(self.lattice_sweep::<false, true>(own, op, x, window, first, f, f))
            }
            // Witnessed: the walk alone, where it applies.
            Op::Eventually { x, window } => match self.lattice_walk::<B, true>(own, op, x, window, first, f) {
                Some(from) => Written::from(from),
                None => return self.open_times_whole::<B>(n, op, own, first, f),
            },
            Op::Always { x, window } => match self.lattice_walk::<B, false>(own, op, x, window, first, f) {
                Some(from) => Written::from(from),
                None => return self.open_times_whole::<B>(n, op, own, first, f),
            },
            // Past windows: where their operands changed if they can.
            Op::Once { x, window } => match self.past_part_sweep::<B>(n, op, own, first, f) {
                Some(written) => written,
                None if B::PLAIN => Written::from(self.lattice_sweep::<true, false>(own, op, x, window, first, f, f)),
                None => return self.open_times_whole::<B>(n, op, own, first, f),
            },
            Op::Historically { x, window } => match self.past_part_sweep::<B>(n, op, own, first, f) {
                Some(written) => written,
                None if B::PLAIN => Written::from(self.lattice_sweep::<false, false>(own, op, x, window, first, f, f)),
                None => return self.open_times_whole::<B>(n, op, own, first, f),
            },
            Op::Since { .. } => match self.past_part_sweep::<B>(n, op, own, first, f) {
                Some(written) => written,
                None => return self.open_times_whole::<B>(n, op, own, first, f),
            },
            Op::Until { phi, psi, window } => match self.until_sweep::<B>(n, own, [psi, phi], window, first, f) {
                Some(written) => written,
                None => return self.open_times_whole::<B>(n, op, own, first, f),
            },
            _ => return self.open_times_whole::<B>(n, op, own, first, f),
        };
        // Its readers may look at the part written alone.
        self.swept_from.record(n, written);
    }

    /// [`Monitor::open_times`] of the nodes whose every open time is written.
    #[inline(always)]
    fn open_times_whole<B: Bound>(&mut self, n: NodeId, op: Op, own: &Cursor, first: u64, f: u64) {
        match op {
            Op::Eventually { x, window } => self.windowed::<B, MaxFold, true>(own, op, [x, x], window, first, f, f),
            Op::Always { x, window } => self.windowed::<B, MinFold, true>(own, op, [x, x], window, first, f, f),
            Op::Once { x, window } => self.windowed::<B, MaxFold, false>(own, op, [x, x], window, first, f, f),
            Op::Historically { x, window } => self.windowed::<B, MinFold, false>(own, op, [x, x], window, first, f, f),
            Op::Until { phi, psi, window } => {
                self.windowed::<B, UntilFold, true>(own, op, [psi, phi], window, first, f, f)
            }
            Op::Since { phi, psi, window } => {
                self.windowed::<B, SinceFold, false>(own, op, [psi, phi], window, first, f, f)
            }
            Op::Not { .. }
            | Op::And { .. }
            | Op::Or { .. }
            | Op::OnceUnbounded { .. }
            | Op::HistoricallyUnbounded { .. }
            | Op::SinceUnbounded { .. } => self.time_by_time::<B>(n, own, op, first, f),
            // Delay 0 (no open times), or no ring.
            Op::Const { .. } | Op::Cmp { .. } | Op::Input { .. } | Op::Dist { .. } | Op::Delay { .. } => {}
        }
    }

    /// [`Monitor::open_times`] for a node without a bounded window: each open
    /// time from its operands' bounds at that time (and the running aggregate
    /// of the unbounded past operators).
    fn time_by_time<B: Bound>(&mut self, n: NodeId, own: &Cursor, op: Op, first: u64, f: u64) {
        let mut cursors = [*own; 2];
        for (c, x) in cursors.iter_mut().zip(op.operands()) {
            *c = self.rings().operand(x, f);
        }
        // Operands in order: `x`, `y`; φ, then ψ.
        let [cx, cy] = cursors;
        // Running aggregates for the unbounded past operators, from the main
        // pass's state (all final operand values folded in).
        let mut run = (B::running(self, n), B::running(self, n));
        let rings = [cx, cy];
        // One loop per operator (the match outside it). `¬`, `∧`, `∨` are
        // time by time: only the times their operands wrote change.
        let changed = || self.operands_written_from(op, first, f);
        match op {
            Op::Not { .. } => {
                let from = changed();
                self.pointwise::<B>(own, rings, first, from, f, |(l, h), _| (h.negated(), l.negated()));
                // Its readers may look at the part written alone.
                self.swept_from.record(n, Written::from(from));
            }
            Op::And { .. } => {
                let from = changed();
                self.pointwise::<B>(own, rings, first, from, f, |(a, b), (c, e)| (a.min(c), b.min(e)));
                self.swept_from.record(n, Written::from(from));
            }
            Op::Or { .. } => {
                let from = changed();
                self.pointwise::<B>(own, rings, first, from, f, |(a, b), (c, e)| (a.max(c), b.max(e)));
                self.swept_from.record(n, Written::from(from));
            }
            Op::OnceUnbounded { .. } => self.pointwise::<B>(own, rings, first, first, f, |(l, h), _| {
                run = (run.0.max(l), run.1.max(h));
                run
            }),
            Op::HistoricallyUnbounded { .. } => self.pointwise::<B>(own, rings, first, first, f, |(l, h), _| {
                run = (run.0.min(l), run.1.min(h));
                run
            }),
            Op::SinceUnbounded { .. } => self.pointwise::<B>(own, rings, first, first, f, |(pl, ph), (ql, qh)| {
                run = (ql.max(pl.min(run.0)), qh.max(ph.min(run.1)));
                run
            }),
            // Folded in one sweep, or without open times: `open_times` routes them.
            Op::Eventually { .. }
            | Op::Always { .. }
            | Op::Once { .. }
            | Op::Historically { .. }
            | Op::Until { .. }
            | Op::Since { .. }
            | Op::Const { .. }
            | Op::Cmp { .. }
            | Op::Input { .. }
            | Op::Dist { .. }
            | Op::Delay { .. } => {}
        }
    }

    /// The earliest of `first..=f` at which an operand of `op` (`¬`, `∧`,
    /// `∨`) may have bounds other than a frame before: `f` for one of delay
    /// 0 (its value there is new, the others final); for the node swept
    /// last by the part that changed ([`Monitor::lattice_sweep`], or a `¬`,
    /// `∧`, `∨` itself), the earliest time it wrote, or its time final now (`f − delay`) if that
    /// is one of ours (it is behind a delay line: the operands share their
    /// delay, not their bases'); for any other, its open times and the one
    /// final now, `f − delay` on (a short window behind a long delay line
    /// beside a long until: `φ U[a,b] ψ` with `a > 0` compiles to one).
    pub(super) fn operands_written_from(&self, op: Op, first: u64, f: u64) -> u64 {
        let table = &self.plan.table;
        let from = op.operands().map(|x| {
            let (x, delay) = table.base_record(x).map_or((x, 0), |(n, r)| (n, u64::from(r.delay())));
            let final_now = f.checked_sub(delay).filter(|&t| t >= first).unwrap_or(f);
            match self.swept_from.written(x) {
                _ if delay == 0 => f,
                // Its oldest open times too: all of them.
                Some(Written { oldest_to, .. }) if oldest_to > 0 => f.saturating_sub(delay),
                Some(written) => written.from.min(final_now),
                // Any other: its open times, and the one final now.
                None => f.saturating_sub(delay),
            }
        });
        from.min().unwrap_or(first).max(first)
    }

    /// Writes each open time `from..=f` of ring `own` from the bounds of
    /// its operands' rings at that time (`combine`; a single operand's
    /// second is the first's ring again), each ring's slot stepped; and of
    /// `first..from`, where the operands are as a frame before, the times
    /// flagged new then (rewritten, the same bounds, to clear the flag).
    #[inline(always)]
    fn pointwise<B: Bound>(
        &mut self,
        own: &Cursor,
        [cx, cy]: [Cursor; 2],
        first: u64,
        from: u64,
        f: u64,
        mut combine: impl FnMut((B, B), (B, B)) -> (B, B),
    ) {
        // Last frame's newly flagged times lie in the part it wrote, which
        // its newest slot remembers ([`WRITTEN`]; none: every open time).
        let back = f
            .checked_sub(1)
            .filter(|&newest| newest >= first)
            .and_then(|newest| self.state.get(own.slot(newest) + FLAGS))
            .map_or(0, |w| u64::from(w >> WRITTEN));
        let scan = match back {
            0 => first,
            back => (f - 1).saturating_sub(back - 1).clamp(first, from.max(first)),
        };
        let (mut sx, mut sy, mut so) = (cx.index(scan), cy.index(scan), own.index(scan));
        for t in scan..f + 1 {
            let stale = t < from && self.state.get(own.slot_at(so) + FLAGS).is_some_and(|w| w & NEW == 0);
            if !stale {
                let rings = self.rings();
                let (x, y) = (B::read_at(&rings, &cx, sx), B::read_at(&rings, &cy, sy));
                let bounds = combine(x, y);
                B::write(self, own, so, bounds, t == f, false);
            }
            (sx, sy, so) = (cx.next(sx), cy.next(sy), own.next(so));
        }
        // This frame's newly flagged times are in `from..=f` (the earlier
        // ones rewritten only to clear a flag): `1 +` how far back, in the
        // newest slot's flags word (0 if it does not fit).
        let written = f - from.min(f) + 1;
        if let Some(w) = self.state.get_mut(own.slot(f) + FLAGS)
            && written < 1 << (32 - WRITTEN)
        {
            *w |= (written as u32) << WRITTEN;
        }
    }

    /// Whether [`Monitor::next_early_verdict`] may find one more this frame.
    #[inline(always)]
    pub(super) fn early_verdicts_left(&self) -> bool {
        self.early && self.early_next.spec < self.plan.table.spec_count()
    }

    /// Takes the early verdicts of the last frame that its [`crate::Verdicts`] left
    /// (dropped part way), before the next tick: they are discarded, as
    /// [`crate::Verdicts`] says, and not found again at a later frame. (A
    /// combination's are looked for as they are taken, and their times
    /// flagged decided then: one left was a candidate again at a later frame,
    /// and came with that frame's bounds.) Out of line: a monitor whose
    /// verdicts are all taken never calls it.
    #[inline(never)]
    pub(super) fn discard_early_verdicts(&mut self) {
        while self.next_early_verdict().is_some() {}
    }

    /// The next early verdict of this frame, for [`crate::Verdicts`]. Inline:
    /// `Verdicts::next` is, in the caller's crate, and a call here from there
    /// cost a fifth of the early step (its verdict returned through memory;
    /// `cargo bench --bench suite -- early`: `G[0,50] p` 2.9× → 2.6× the
    /// plain step, `G[0,30](p → F[0,10] q)` 12.8× → 9.3×).
    #[inline]
    pub(super) fn next_early_verdict(&mut self) -> Option<Verdict> {
        if self.end.is_some() {
            return None;
        }
        let f = self.tick.checked_sub(1)?;
        while self.early_next.spec < self.plan.table.spec_count() {
            let super::EarlyCursor { spec: s, offset, closed_before } = self.early_next;
            let closed = self.plan.table.is_closed(s);
            let found = if closed {
                // A closed window: this frame's run of decided times.
                let base = self.layout.closed + closed_before * super::closed::CLOSED_WORDS;
                self.closed_verdict(s, base, offset)
            } else {
                // A spec on the window sweep: its flagged open times.
                self.swept_verdict(s, offset, f)
            };
            let closed_before_next = closed_before + usize::from(closed);
            let past = super::EarlyCursor { spec: s + 1, offset: 0, closed_before: closed_before_next };
            match found {
                // More of this spec's times may follow.
                Some((v, Some(next))) => {
                    self.early_next.offset = next;
                    return Some(v);
                }
                // Its last this frame: the next call starts at the next spec
                // (and `Verdicts` sees the end without a call).
                Some((v, None)) => {
                    self.early_next = past;
                    return Some(v);
                }
                None => self.early_next = past,
            }
        }
        None
    }

    /// The next early verdict of spec `s` (on the window sweep) at frame `f`,
    /// from its open time `first + offset` on, and the offset to go on from.
    /// Out of line: a closed spec's verdicts do not pay for its frame.
    #[inline(never)]
    fn swept_verdict(&self, s: usize, offset: u64, f: u64) -> Option<(Verdict, Option<u64>)> {
        let (root, delay) = self.plan.table.spec_slot(SpecId(s as u32));
        let d = delay as u64;
        if d == 0 {
            // Final at once: nothing to decide early.
            return None;
        }
        let first = (f + 1).saturating_sub(d);
        // This spec's open times from `first + offset` on, slot by slot
        // (one division for the spec, none per time: the slots are stepped);
        // if the root was swept by the part that changed, its times flagged
        // new are in the parts written.
        let written = self.swept_from.written(root).unwrap_or(Written::from(0));
        let cursor = self.rings().cursor(root, f);
        let t =
            written.within(first + offset, f + 1).into_iter().filter(|times| !times.is_empty()).find_map(|times| {
                let mut slot = cursor.index(times.start);
                times.into_iter().find(|_| {
                    let flagged = self.state.get(cursor.slot_at(slot) + FLAGS).is_some_and(|w| w & NEW != 0);
                    slot = cursor.next(slot);
                    flagged
                })
            })?;
        let (lo, hi) = self.bounds(root, t);
        // The bound that decided it: `hi` of a violation, `lo` of a satisfaction.
        let witness = self.witnesses.then(|| {
            let (l, h) = self.witnessed_bounds(root, t);
            if hi < 0.0 { h.witness } else { l.witness }
        });
        // After the newest time, none is left this frame.
        let next = (t < f).then_some(t + 1 - first);
        Some((Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness }, next))
    }

    /// Bounds on `ρ(spec, t)` given the frames seen so far, for a time whose
    /// window is still open (or closed so recently that its ring still holds
    /// it, then `lo == hi`); `None` for other times or without early verdicts.
    /// O(1) for most specs: the interval pass keeps every open time's bounds
    /// in the spec root's ring, and this reads its slot. A spec with a closed
    /// window ([`crate::MonitorTable::closed_specs`]) keeps them implicitly:
    /// an open time's bounds are folded from its window then, O(b − a) (a
    /// past window over a window over values,
    /// [`crate::MonitorTable::is_past_closed`]: two bisections, O(log w)).
    /// A spec whose root is an until over operands with open times that
    /// nothing else reads keeps the bounds of a time whose window is wholly
    /// seen (its operands still open) only until the time is decided: such
    /// a time's are folded from its window, O(b − a).
    pub fn interval(&self, spec: SpecId, t: u64) -> Option<Range> {
        if !self.early || spec.index() >= self.plan.table.spec_count() || self.end.is_some() {
            return None;
        }
        let f = self.tick.checked_sub(1)?;
        let (root, delay) = self.plan.table.spec_slot(spec);
        let cap = self.plan.table.node_ring_capacity(root) as u64;
        if t > f || t + cap <= f || cap == 0 {
            // Delay-0 specs keep no ring unless something reads them.
            return None;
        }
        let closed = if t + (delay as u64) > f { self.closed_interval(spec.index(), t, f) } else { None };
        // A lone until's closing times keep their bounds only until decided.
        let lone = match self.plan.table.node(root) {
            Op::Until { window, .. } if t + u64::from(window.hi) <= f && t + (delay as u64) > f => {
                if self.is_lone_until(root) { self.lone_until_interval(root, t, f) } else { None }
            }
            _ => None,
        };
        let (lo, hi) = closed.or(lone).unwrap_or_else(|| self.bounds(root, t));
        Some(Range { lo, hi })
    }
}
