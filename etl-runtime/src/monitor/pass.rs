//! The formula nodes' passes: the steady one (every node emits at every
//! tick: [`run_steady`], and over columns of frames: [`Pass::run_steady_batch`])
//! and the general one ([`Pass::run`]: the first ticks, the flush, batches
//! that start before the steady state).

use super::node;
use crate::robustness::{self, and, not, or};
use crate::table::{MonitorTable, NODE_WORDS, NodeId, NodeRecord, Op, Opcode, Sense};
use crate::window::{Blocks, Max, Min, Monoid, Since, Summary, Until};

/// [`Pass::run`] for one tick in the steady state — a frame came, the trace
/// has not ended and the tick is past every node's delay — where every node
/// and every operand emits. The per-node questions of the general pass
/// (does it emit? for which time? which operand time?) have fixed answers
/// then: a window is its operand's last `width` values. So this loop reads
/// each record's raw words and does nothing else — no decoding into
/// [`Op`], no operand record, no time arithmetic. Same values, bit for bit:
/// the proptests compare it with the reference evaluator and with
/// `step_batch`, which takes the general pass.
#[inline(always)]
pub(super) fn run_steady(
    formula: &[[u32; NODE_WORDS]],
    comparisons: usize,
    signals: usize,
    vals: &mut [u32],
    regions: &mut [u32],
) {
    // The state's value slots, one per node: its regions start after them.
    let base = vals.len();
    // The leading run of comparisons (the compiler puts every predicate
    // there): a loop of their own, without the dispatch below.
    let (cmps, rest) = formula.split_at(comparisons.min(formula.len()));
    for (k, r) in cmps.iter().map(NodeRecord::new).enumerate() {
        let s = f32::from_bits(vals.get(r.signal().index()).copied().unwrap_or(0));
        let c = r.threshold();
        let out = if r.is_below() { robustness::pred(c, s) } else { robustness::pred(s, c) };
        if let Some(slot) = vals.get_mut(signals + k) {
            *slot = out.to_bits();
        }
    }
    let signals = signals + cmps.len();
    for (k, r) in rest.iter().map(NodeRecord::new).enumerate() {
        let value = |x: NodeId| f32::from_bits(vals.get(x.index()).copied().unwrap_or(0));
        // The node's state words. The loader checked that each region
        // fits; `get_mut` keeps a corrupted one from panicking all the same.
        macro_rules! region {
            () => {
                match regions.get_mut(r.state_offset().wrapping_sub(base)..) {
                    Some(region) => region,
                    None => continue,
                }
            };
        }
        // One match on the decoded word: `None` (a record the loader rejects)
        // shares the signals' arm, and the whole is one jump table.
        let out = match r.opcode() {
            Some(Opcode::Const) => f32::from_bits(r.const_bits()),
            Some(Opcode::Cmp) if r.is_below() => robustness::pred(r.threshold(), value(r.signal())),
            Some(Opcode::Cmp) => robustness::pred(value(r.signal()), r.threshold()),
            Some(Opcode::Not) => not(value(r.x())),
            Some(Opcode::And) => and(value(r.x()), value(r.y())),
            Some(Opcode::Or) => or(value(r.x()), value(r.y())),
            Some(Opcode::Delay) => node::delay(region!(), r.ticks(), value(r.x())),
            Some(Opcode::Eventually | Opcode::Once) => node::max_window(region!(), r.width(), value(r.x())),
            Some(Opcode::Always | Opcode::Historically) => node::min_window(region!(), r.width(), value(r.x())),
            Some(Opcode::OnceUnbounded) => node::once(region!(), value(r.x())),
            Some(Opcode::HistoricallyUnbounded) => node::historically(region!(), value(r.x())),
            Some(Opcode::SinceUnbounded) => node::since(region!(), value(r.x()), value(r.y())),
            Some(Opcode::Until) => node::until_window(region!(), r.width(), value(r.x()), value(r.y())),
            Some(Opcode::Since) => node::since_window(region!(), r.width(), value(r.x()), value(r.y())),
            // Signals come before the formula nodes: no formula work.
            Some(Opcode::Input | Opcode::Dist) | None => continue,
        };
        if let Some(slot) = vals.get_mut(signals + k) {
            *slot = out.to_bits();
        }
    }
}

/// A bounded temporal node's step in any tick: its operand's value, if it
/// emits one, comes in; if the node emits, it is the aggregate of the last
/// `count` values — its window clipped to the frames that exist.
#[inline]
pub(super) fn general<M: Monoid>(
    region: &mut [u32],
    width: u32,
    input: Option<M::E>,
    count: Option<u32>,
) -> Option<M::E> {
    let mut w = Blocks::<M>::new(region, width);
    if let Some(e) = input {
        w.push(e);
    }
    count.map(|c| w.last(c))
}

/// One forward pass over the formula nodes for `count` consecutive ticks,
/// node by node: each node's record is decoded once, then run over the ticks.
/// Node `i`'s value at tick `tick0 + j` lives in `vals[i * stride + j]` (for a
/// single tick, `vals` are the state's value slots themselves); node state
/// regions are `regions`, which start right after the value slots.
pub(super) struct Pass<'p, 't> {
    // By reference: the table is some 200 bytes, and a copy per tick showed.
    pub(super) table: &'p MonitorTable<'t>,
    pub(super) tick0: u64,
    pub(super) end: Option<u64>,
    pub(super) count: usize,
    pub(super) has_frame: bool,
    pub(super) stride: usize,
}

impl Pass<'_, '_> {
    /// How many of the last `width` operand values a window ahead holds at
    /// time `t`: all, unless the trace ended inside it (a window behind
    /// always holds all; those before 0 are identities).
    #[inline]
    pub(super) fn ahead(&self, t: u64, w: crate::table::Window) -> u32 {
        match self.end {
            Some(n) if t + w.hi as u64 >= n => n.saturating_sub(t + w.lo as u64) as u32,
            _ => w.width(),
        }
    }

    /// The time a node of `delay` is about at `tick`, if it emits a value then.
    #[inline]
    pub(super) fn emits(&self, delay: u32, tick: u64) -> Option<u64> {
        let t = tick.checked_sub(delay as u64)?;
        match self.end {
            Some(n) if t >= n => None,
            _ => Some(t),
        }
    }

    /// [`run_steady`] over `count` ticks, node by node: each node's
    /// operands are columns of `count` values, so the boolean nodes are loops
    /// the compiler vectorises and a window keeps its position and prefix in
    /// registers ([`Blocks::run`]). Each node's last value also goes to its
    /// slot in `slots`. Same values, bit for bit (the proptests compare
    /// `step_batch` with `step` and with the reference evaluator).
    pub(super) fn run_steady_batch(&self, vals: &mut [u32], regions: &mut [u32], slots: &mut [u32]) {
        let table = self.table;
        let base = table.node_count();
        let (count, stride) = (self.count, self.stride);
        let signals = table.signal_count();
        let f = f32::from_bits;
        for (k, r) in table.node_records().get(signals..).unwrap_or(&[]).iter().map(NodeRecord::new).enumerate() {
            let i = signals + k;
            // Operands come before the node: their columns lie in `before`.
            let Some((before, rest)) = vals.split_at_mut_checked(i * stride) else { continue };
            let Some(out) = rest.get_mut(..count) else { continue };
            let column = |x: NodeId| before.get(x.index() * stride..).and_then(|c| c.get(..count));
            // The loader checked all of these; a corrupted table skips the node
            // rather than panic.
            macro_rules! get {
                ($e:expr) => {
                    match $e {
                        Some(v) => v,
                        None => continue,
                    }
                };
            }
            macro_rules! region {
                () => {
                    get!(regions.get_mut(r.state_offset().wrapping_sub(base)..))
                };
            }
            let width = r.width();
            let mut map1 = |x: NodeId, op: &dyn Fn(f32) -> f32| -> Option<()> {
                for (o, &a) in out.iter_mut().zip(column(x)?) {
                    *o = op(f(a)).to_bits();
                }
                Some(())
            };
            let opcode = get!(r.opcode());
            match opcode {
                Opcode::Const => {
                    out.fill(r.const_bits());
                }
                Opcode::Cmp if r.is_below() => get!(map1(r.signal(), &|s| robustness::pred(r.threshold(), s))),
                Opcode::Cmp => get!(map1(r.signal(), &|s| robustness::pred(s, r.threshold()))),
                Opcode::Not => get!(map1(r.x(), &not)),
                Opcode::And | Opcode::Or => {
                    let (x, y) = (get!(column(r.x())), get!(column(r.y())));
                    let op = if opcode == Opcode::And { and } else { or };
                    for ((o, &a), &b) in out.iter_mut().zip(x).zip(y) {
                        *o = op(f(a), f(b)).to_bits();
                    }
                }
                Opcode::Delay => {
                    let (x, region) = (get!(column(r.x())), region!());
                    for (o, &a) in out.iter_mut().zip(x) {
                        *o = node::delay(region, r.ticks(), f(a)).to_bits();
                    }
                }
                Opcode::Eventually | Opcode::Once => {
                    let (x, region) = (get!(column(r.x())), region!());
                    Blocks::<Max>::new(region, width).run(count, |j| f(x[j]), |j, e| out[j] = e.to_bits());
                }
                Opcode::Always | Opcode::Historically => {
                    let (x, region) = (get!(column(r.x())), region!());
                    Blocks::<Min>::new(region, width).run(count, |j| f(x[j]), |j, e| out[j] = e.to_bits());
                }
                Opcode::Until | Opcode::Since => {
                    let (phi, psi, region) = (get!(column(r.x())), get!(column(r.y())), region!());
                    let e = |j: usize| Summary { u: f(psi[j]), m: f(phi[j]) };
                    if opcode == Opcode::Until {
                        Blocks::<Until>::new(region, width).run(count, e, |j, s| out[j] = s.u.to_bits());
                    } else {
                        Blocks::<Since>::new(region, width).run(count, e, |j, s| out[j] = s.u.to_bits());
                    }
                }
                Opcode::OnceUnbounded | Opcode::HistoricallyUnbounded => {
                    let (x, region) = (get!(column(r.x())), region!());
                    let op = if opcode == Opcode::OnceUnbounded { node::once } else { node::historically };
                    for (o, &a) in out.iter_mut().zip(x) {
                        *o = op(region, f(a)).to_bits();
                    }
                }
                Opcode::SinceUnbounded => {
                    let (phi, psi, region) = (get!(column(r.x())), get!(column(r.y())), region!());
                    for ((o, &p), &q) in out.iter_mut().zip(phi).zip(psi) {
                        *o = node::since(region, f(p), f(q)).to_bits();
                    }
                }
                // Signals come before the formula nodes: no formula work.
                Opcode::Input | Opcode::Dist => continue,
            }
            if let (Some(slot), Some(&last)) = (slots.get_mut(i), out.last()) {
                *slot = last;
            }
        }
    }

    /// Node `op`'s value at tick `tick0 + j` (column `j`), if it emits one then;
    /// its state region is updated with the operand values that arrive.
    #[inline]
    fn node_tick(&self, op: Op, delay: u32, region: &mut [u32], vals: &[u32], stride: usize, j: usize) -> Option<f32> {
        let table = self.table;
        let tick = self.tick0 + j as u64;
        let own = self.emits(delay, tick);
        let value = |x: NodeId| f32::from_bits(vals[x.index() * stride + j]);
        // The value of operand `x` for time `k`, if `x` emits one at this tick.
        let operand = |x: NodeId| self.emits(table.node_delay(x), tick).map(|k| (k, value(x)));
        let ahead = |t: u64, w: crate::table::Window| self.ahead(t, w);
        match op {
            Op::Input { .. } | Op::Dist { .. } => None,
            Op::Const { value } => own.map(|_| value),
            Op::Cmp { signal, sense, threshold } => self.has_frame.then(|| {
                let s = value(signal);
                match sense {
                    Sense::Below => robustness::pred(threshold, s),
                    Sense::Above => robustness::pred(s, threshold),
                }
            }),
            Op::Not { x } => own.map(|_| not(value(x))),
            Op::And { x, y } => own.map(|_| and(value(x), value(y))),
            Op::Or { x, y } => own.map(|_| or(value(x), value(y))),
            Op::Delay { x, ticks } => {
                let input = operand(x);
                if tick >= table.node_delay(x) as u64 {
                    // The ring advances every tick once the operand has started,
                    // so the slot read now was written exactly `ticks` ticks ago.
                    let head = region[0] as usize;
                    let out = f32::from_bits(region[1 + head]);
                    region[1 + head] = input.map_or(0, |(_, v)| v.to_bits());
                    region[0] = if head + 1 == ticks as usize { 0 } else { head as u32 + 1 };
                    own.map(|_| out)
                } else {
                    None
                }
            }
            Op::Eventually { x, window } => {
                general::<Max>(region, window.width(), operand(x).map(|(_, v)| v), own.map(|t| ahead(t, window)))
            }
            Op::Always { x, window } => {
                general::<Min>(region, window.width(), operand(x).map(|(_, v)| v), own.map(|t| ahead(t, window)))
            }
            Op::Once { x, window } => {
                general::<Max>(region, window.width(), operand(x).map(|(_, v)| v), own.map(|_| window.width()))
            }
            Op::Historically { x, window } => {
                general::<Min>(region, window.width(), operand(x).map(|(_, v)| v), own.map(|_| window.width()))
            }
            Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => {
                let input = operand(x);
                let once = matches!(op, Op::OnceUnbounded { .. });
                let r = f32::from_bits(region[0]);
                let r = match input {
                    Some((_, v)) if once => or(r, v),
                    Some((_, v)) => and(r, v),
                    None => r,
                };
                region[0] = r.to_bits();
                own.map(|_| r)
            }
            Op::SinceUnbounded { phi, psi } => {
                let input = operand(psi).map(|(_, v)| (value(phi), v));
                let mut r = f32::from_bits(region[0]);
                if let Some((p, q)) = input {
                    r = or(q, and(p, r));
                }
                region[0] = r.to_bits();
                own.map(|_| r)
            }
            Op::Until { phi, psi, window } => {
                let input = operand(psi).map(|(_, v)| Summary { u: v, m: value(phi) });
                general::<Until>(region, window.width(), input, own.map(|t| ahead(t, window))).map(|s| s.u)
            }
            Op::Since { phi, psi, window } => {
                let input = operand(psi).map(|(_, v)| Summary { u: v, m: value(phi) });
                general::<Since>(region, window.width(), input, own.map(|_| window.width())).map(|s| s.u)
            }
        }
    }

    /// Runs every formula node; with `slots`, also leaves each node's last
    /// value in its state value slot (batches: so single steps can follow).
    ///
    /// `ONE` is the single-tick case of [`Monitor::step`](super::Monitor::step), compiled separately so
    /// the tick loop and the column arithmetic fold away there.
    #[inline]
    pub(super) fn run<const ONE: bool>(&self, vals: &mut [u32], regions: &mut [u32], mut slots: Option<&mut [u32]>) {
        let table = self.table;
        let base = table.node_count();
        let (count, stride) = if ONE { (1, 1) } else { (self.count, self.stride) };
        for i in table.signal_count()..table.node_count() {
            let id = NodeId(i as u32);
            let (op, delay, at) = table.step_info(id);
            // The node's state starts here; each operation's state keeps to its
            // own words (the loader checked that they fit).
            let region = &mut regions[at - base..];
            let mut last = None;
            for j in 0..count {
                if let Some(v) = self.node_tick(op, delay, region, vals, stride, j) {
                    vals[i * stride + j] = v.to_bits();
                    if !ONE {
                        last = Some(v.to_bits());
                    }
                }
            }
            if let (Some(slots), Some(v)) = (slots.as_deref_mut(), last) {
                slots[i] = v;
            }
        }
    }
}
