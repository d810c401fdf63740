//! The witness pass ([`crate::Options::witnesses`]): in place of the value
//! pass, every formula node's value with its witness, over a state of its
//! own — three words for every word of the value pass's state: node `i`'s
//! witnessed value at words `3i..3i + 3`, its region at three times its
//! value-pass offset, as a [`Key`] (value and witness in one ordered
//! integer). Verdicts read value and witness there; the value also goes to
//! the node's plain value slot where the interval pass of early verdicts
//! reads it (the steady pass skips that store without early verdicts). The
//! values are the value pass's, bit for bit (the same operations in the same
//! order; the tests compare them), and the witness is the comparison and
//! frame they come from ([`crate::witness`]).

use super::pass::{Pass, general};
use crate::robustness;
use crate::table::{NodeId, Op, Sense};
use crate::window::Blocks;
use crate::witness::{Key, WMax, WMin, WSince, WSummary, WUntil, Witness, Witnessed};

/// Words of the witness state per word of the value pass's state.
pub(super) const SCALE: usize = Witnessed::WORDS;

impl Pass<'_, '_> {
    /// One tick of the witness pass: `plain` are the value slots (signals are
    /// read there, formula values written), `state` the witness state.
    pub(super) fn run_witnesses(&self, plain: &mut [u32], state: &mut [u32]) {
        let table = self.table;
        let nodes = table.node_count();
        let (vals, regions) = state.split_at_mut((SCALE * nodes).min(state.len()));
        for i in table.signal_count()..nodes {
            let id = NodeId(i as u32);
            let (op, delay, at) = table.step_info(id);
            // The loader checked that regions fit; a short one skips the node.
            let Some(region) = regions.get_mut(SCALE * at.saturating_sub(nodes)..) else { continue };
            if let Some(v) = self.witness_tick(id, op, delay, region, plain, vals) {
                if let Some(slot) = vals.get_mut(SCALE * i..) {
                    v.store(slot);
                }
                if let Some(slot) = plain.get_mut(i) {
                    *slot = v.rho().to_bits();
                }
            }
        }
    }

    /// [`Pass::node_tick`]'s step over witnessed values, for one tick.
    fn witness_tick(
        &self,
        id: NodeId,
        op: Op,
        delay: u32,
        region: &mut [u32],
        plain: &[u32],
        vals: &[u32],
    ) -> Option<Key> {
        let table = self.table;
        let tick = self.tick0;
        let own = self.emits(delay, tick);
        let value = |x: NodeId| Key::load(vals.get(SCALE * x.index()..).unwrap_or(&[]));
        let operand = |x: NodeId| self.emits(table.node_delay(x), tick).map(|_| value(x));
        match op {
            Op::Input { .. } | Op::Dist { .. } => None,
            Op::Const { value } => own.map(|_| Key::constant(value)),
            Op::Cmp { signal, sense, threshold } => self.has_frame.then(|| {
                let s = f32::from_bits(plain.get(signal.index()).copied().unwrap_or(0));
                let rho = match sense {
                    Sense::Below => robustness::pred(threshold, s),
                    Sense::Above => robustness::pred(s, threshold),
                };
                Key::leaf(rho, tick, table.atom_rank(id).unwrap_or(0))
            }),
            Op::Not { x } => own.map(|_| value(x).negated()),
            Op::And { x, y } => own.map(|_| value(x).min(value(y))),
            Op::Or { x, y } => own.map(|_| value(x).max(value(y))),
            Op::Delay { x, ticks } => {
                if tick < table.node_delay(x) as u64 {
                    return None;
                }
                let input = operand(x).unwrap_or(Key::of(Witnessed { rho: 0.0, witness: Witness::LOW }));
                let out = delay_line(region, ticks, input);
                own.map(|_| out)
            }
            Op::Eventually { x, window } => {
                general::<WMax>(region, window.width(), operand(x), own.map(|t| self.ahead(t, window)))
            }
            Op::Always { x, window } => {
                general::<WMin>(region, window.width(), operand(x), own.map(|t| self.ahead(t, window)))
            }
            Op::Once { x, window } => general::<WMax>(region, window.width(), operand(x), own.map(|_| window.width())),
            Op::Historically { x, window } => {
                general::<WMin>(region, window.width(), operand(x), own.map(|_| window.width()))
            }
            Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => {
                let once = matches!(op, Op::OnceUnbounded { .. });
                let mut r = Key::load(region);
                if let Some(v) = operand(x) {
                    r = if once { r.max(v) } else { r.min(v) };
                }
                r.store(region);
                own.map(|_| r)
            }
            Op::SinceUnbounded { phi, psi } => {
                let mut r = Key::load(region);
                if let Some(q) = operand(psi) {
                    r = q.max(value(phi).min(r));
                }
                r.store(region);
                own.map(|_| r)
            }
            Op::Until { phi, psi, window } => {
                let input = operand(psi).map(|u| WSummary { u, m: value(phi) });
                general::<WUntil>(region, window.width(), input, own.map(|t| self.ahead(t, window))).map(|s| s.u)
            }
            Op::Since { phi, psi, window } => {
                let input = operand(psi).map(|u| WSummary { u, m: value(phi) });
                general::<WSince>(region, window.width(), input, own.map(|_| window.width())).map(|s| s.u)
            }
        }
    }
}

/// [`Pass::run_witnesses`] for a tick in the steady state (a frame came, the
/// trace goes on, every node emits: [`super::pass::run_steady`]'s case): each
/// record's raw words, no decoding into [`Op`], no time arithmetic. The same
/// witnessed values as the general pass (the proptests run both: a trace's
/// first ticks and its flush take the general one).
#[inline(always)]
pub(super) fn run_witnesses_steady<const VALUE_SLOTS: bool>(
    formula: &[[u32; crate::table::NODE_WORDS]],
    comparisons: usize,
    signals: usize,
    tick: u64,
    plain: &mut [u32],
    state: &mut [u32],
) {
    use crate::table::{NodeRecord, Opcode};
    let nodes = signals + formula.len();
    let (vals, regions) = state.split_at_mut((SCALE * nodes).min(state.len()));
    // The leading run of comparisons, in a loop of their own as in the value
    // pass: no dispatch, and every one a leaf of this frame.
    let (cmps, rest) = formula.split_at(comparisons.min(formula.len()));
    for (k, r) in cmps.iter().map(NodeRecord::new).enumerate() {
        let leaf = comparison(r, plain, tick);
        if let Some(slot) = vals.get_mut(SCALE * (signals + k)..) {
            leaf.store(slot);
        }
        if let (true, Some(slot)) = (VALUE_SLOTS, plain.get_mut(signals + k)) {
            *slot = leaf.rho().to_bits();
        }
    }
    let signals = signals + cmps.len();
    for (k, r) in rest.iter().map(NodeRecord::new).enumerate() {
        let value = |x: NodeId| Key::load(vals.get(SCALE * x.index()..).unwrap_or(&[]));
        macro_rules! region {
            () => {
                match regions.get_mut((SCALE * r.state_offset()).wrapping_sub(SCALE * nodes)..) {
                    Some(region) => region,
                    None => continue,
                }
            };
        }
        let out = match r.opcode() {
            Some(Opcode::Const) => Key::constant(f32::from_bits(r.const_bits())),
            Some(Opcode::Cmp) => comparison(r, plain, tick),
            Some(Opcode::Not) => value(r.x()).negated(),
            Some(Opcode::And) => value(r.x()).min(value(r.y())),
            Some(Opcode::Or) => value(r.x()).max(value(r.y())),
            Some(Opcode::Delay) => delay_line(region!(), r.ticks(), value(r.x())),
            Some(Opcode::Eventually | Opcode::Once) => Blocks::<WMax>::push_full(region!(), r.width(), value(r.x())),
            Some(Opcode::Always | Opcode::Historically) => {
                Blocks::<WMin>::push_full(region!(), r.width(), value(r.x()))
            }
            Some(Opcode::OnceUnbounded | Opcode::HistoricallyUnbounded) => {
                let once = r.opcode() == Some(Opcode::OnceUnbounded);
                let region = region!();
                let v = value(r.x());
                let acc = Key::load(region);
                let acc = if once { acc.max(v) } else { acc.min(v) };
                acc.store(region);
                acc
            }
            Some(Opcode::SinceUnbounded) => {
                let region = region!();
                let acc = value(r.y()).max(value(r.x()).min(Key::load(region)));
                acc.store(region);
                acc
            }
            Some(Opcode::Until) => {
                let e = WSummary { u: value(r.y()), m: value(r.x()) };
                Blocks::<WUntil>::push_full(region!(), r.width(), e).u
            }
            Some(Opcode::Since) => {
                let e = WSummary { u: value(r.y()), m: value(r.x()) };
                Blocks::<WSince>::push_full(region!(), r.width(), e).u
            }
            // Signals come before the formula nodes: no formula work.
            Some(Opcode::Input | Opcode::Dist) | None => continue,
        };
        if let Some(slot) = vals.get_mut(SCALE * (signals + k)..) {
            out.store(slot);
        }
        if let (true, Some(slot)) = (VALUE_SLOTS, plain.get_mut(signals + k)) {
            *slot = out.rho().to_bits();
        }
    }
}

/// A comparison's witnessed value at `tick`: its signal's value slot against
/// its threshold, the comparison itself at this frame the witness.
#[inline(always)]
fn comparison(r: crate::table::NodeRecord<'_>, plain: &[u32], tick: u64) -> Key {
    let s = f32::from_bits(plain.get(r.signal().index()).copied().unwrap_or(0));
    let rho = if r.is_below() { robustness::pred(r.threshold(), s) } else { robustness::pred(s, r.threshold()) };
    Key::leaf(rho, tick, r.atom_rank())
}

/// A delay line of `ticks` witnessed values (the value pass's ring, three
/// words a slot): returns the one pushed `ticks` ticks ago.
#[inline(always)]
fn delay_line(region: &mut [u32], ticks: u32, x: Key) -> Key {
    let head = region.first().copied().unwrap_or(0) as usize;
    let slot = 1 + SCALE * head;
    let out = Key::load(region.get(slot..).unwrap_or(&[]));
    if let Some(words) = region.get_mut(slot..) {
        x.store(words);
    }
    if let Some(h) = region.first_mut() {
        *h = if head + 1 == ticks as usize { 0 } else { head as u32 + 1 };
    }
    out
}

/// A fresh witness state for node `op`'s region (the value pass's reset, over witnessed values).
pub(super) fn reset_region(op: Op, region: &mut [u32]) {
    match op {
        Op::OnceUnbounded { .. } | Op::SinceUnbounded { .. } => Key::BOTTOM.store(region),
        Op::HistoricallyUnbounded { .. } => Key::TOP.store(region),
        Op::Eventually { .. } | Op::Once { .. } => Blocks::<WMax>::reset(region),
        Op::Always { .. } | Op::Historically { .. } => Blocks::<WMin>::reset(region),
        Op::Until { .. } => Blocks::<WUntil>::reset(region),
        Op::Since { .. } => Blocks::<WSince>::reset(region),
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
