//! The witness pass ([`crate::Options::witnesses`]): in place of the value
//! pass, every formula node's value with its witness, over a state of its
//! own — `K::WORDS` words (two or three, [`crate::witness::KeyWidth`]) for
//! every word of the value pass's state: node `i`'s witnessed value at words
//! `W·i..W·i + W`, its region at `W` times its value-pass offset, as a
//! [`Key`] (value and witness in one ordered integer). Verdicts read value
//! and witness there; the value also goes to
//! the node's plain value slot where the interval pass of early verdicts
//! reads it (the steady pass skips that store without early verdicts). The
//! values are the value pass's, bit for bit (the same operations in the same
//! order; the tests compare them), and the witness is the comparison and
//! frame they come from ([`crate::witness`]).

use super::pass::{Pass, general};
use crate::robustness;
use crate::table::{NodeId, Op, Sense};
use crate::window::Blocks;
use crate::witness::{Key, Narrow, WMax, WMin, WSince, WSummary, WUntil};

impl Pass<'_, '_> {
    /// One tick of the witness pass: `plain` are the value slots (signals are
    /// read there, formula values written), `state` the witness state, `stamp`
    /// the witness of this tick's leaves ([`Key::stamp`]).
    pub(super) fn run_witnesses<K: Key>(&self, plain: &mut [u32], state: &mut [u32], stamp: u64) {
        let table = self.table;
        let nodes = table.node_count();
        let (vals, regions) = state.split_at_mut((K::WORDS * nodes).min(state.len()));
        for i in table.signal_count()..nodes {
            let id = NodeId(i as u32);
            let (op, delay, at) = table.step_info(id);
            // The loader checked that regions fit; a short one skips the node.
            let Some(region) = regions.get_mut(K::WORDS * at.saturating_sub(nodes)..) else { continue };
            if let Some(v) = self.witness_tick::<K>(id, op, delay, region, plain, vals, stamp) {
                if let Some(slot) = vals.get_mut(K::WORDS * i..) {
                    v.store(slot);
                }
                if let Some(slot) = plain.get_mut(i) {
                    *slot = v.rho().to_bits();
                }
            }
        }
    }

    /// [`Pass::node_tick`]'s step over witnessed values, for one tick.
    #[allow(clippy::too_many_arguments)] // the pass's parts, as `node_tick` takes them
    fn witness_tick<K: Key>(
        &self,
        id: NodeId,
        op: Op,
        delay: u32,
        region: &mut [u32],
        plain: &[u32],
        vals: &[u32],
        stamp: u64,
    ) -> Option<K> {
        let table = self.table;
        let tick = self.tick0;
        let own = self.emits(delay, tick);
        let value = |x: NodeId| K::load(vals.get(K::WORDS * x.index()..).unwrap_or(&[]));
        let operand = |x: NodeId| self.emits(table.node_delay(x), tick).map(|_| value(x));
        match op {
            Op::Input { .. } | Op::Dist { .. } => None,
            Op::Const { value } => own.map(|_| K::constant(value)),
            Op::Cmp { signal, sense, threshold } => self.has_frame.then(|| {
                let s = f32::from_bits(plain.get(signal.index()).copied().unwrap_or(0));
                let rho = match sense {
                    Sense::Below => robustness::pred(threshold, s),
                    Sense::Above => robustness::pred(s, threshold),
                };
                K::leaf(rho, stamp, table.atom_rank(id).unwrap_or(0))
            }),
            Op::Not { x } => own.map(|_| value(x).negated()),
            Op::And { x, y } => own.map(|_| value(x).and(value(y))),
            Op::Or { x, y } => own.map(|_| value(x).or(value(y))),
            Op::Delay { x, ticks } => {
                if tick < table.node_delay(x) as u64 {
                    return None;
                }
                let input = operand(x).unwrap_or(K::zero());
                let out = delay_line(region, ticks, input);
                own.map(|_| out)
            }
            Op::Eventually { x, window } => {
                general::<WMax<K>>(region, window.width(), operand(x), own.map(|t| self.ahead(t, window)))
            }
            Op::Always { x, window } => {
                general::<WMin<K>>(region, window.width(), operand(x), own.map(|t| self.ahead(t, window)))
            }
            Op::Once { x, window } => {
                general::<WMax<K>>(region, window.width(), operand(x), own.map(|_| window.width()))
            }
            Op::Historically { x, window } => {
                general::<WMin<K>>(region, window.width(), operand(x), own.map(|_| window.width()))
            }
            Op::OnceUnbounded { x } | Op::HistoricallyUnbounded { x } => {
                let once = matches!(op, Op::OnceUnbounded { .. });
                let mut r = K::load(region);
                if let Some(v) = operand(x) {
                    r = if once { r.or(v) } else { r.and(v) };
                }
                r.store(region);
                own.map(|_| r)
            }
            Op::SinceUnbounded { phi, psi } => {
                let mut r = K::load(region);
                if let Some(q) = operand(psi) {
                    r = q.or(value(phi).and(r));
                }
                r.store(region);
                own.map(|_| r)
            }
            Op::Until { phi, psi, window } => {
                let input = operand(psi).map(|u| WSummary { u, m: value(phi) });
                general::<WUntil<K>>(region, window.width(), input, own.map(|t| self.ahead(t, window))).map(|s| s.u)
            }
            Op::Since { phi, psi, window } => {
                let input = operand(psi).map(|u| WSummary { u, m: value(phi) });
                general::<WSince<K>>(region, window.width(), input, own.map(|_| window.width())).map(|s| s.u)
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
pub(super) fn run_witnesses_steady<K: Key, const VALUE_SLOTS: bool>(
    formula: &[[u32; crate::table::NODE_WORDS]],
    comparisons: usize,
    signals: usize,
    stamp: u64,
    plain: &mut [u32],
    state: &mut [u32],
) {
    use crate::table::{NodeRecord, Opcode};
    let nodes = signals + formula.len();
    let (vals, regions) = state.split_at_mut((K::WORDS * nodes).min(state.len()));
    // The leading run of comparisons, in a loop of their own as in the value
    // pass: no dispatch, and every one a leaf of this frame.
    let (cmps, rest) = formula.split_at(comparisons.min(formula.len()));
    for (k, r) in cmps.iter().map(NodeRecord::new).enumerate() {
        let leaf = comparison::<K>(r, plain, stamp);
        if let Some(slot) = vals.get_mut(K::WORDS * (signals + k)..) {
            leaf.store(slot);
        }
        if let (true, Some(slot)) = (VALUE_SLOTS, plain.get_mut(signals + k)) {
            *slot = leaf.rho().to_bits();
        }
    }
    let signals = signals + cmps.len();
    for (k, r) in rest.iter().map(NodeRecord::new).enumerate() {
        let value = |x: NodeId| K::load(vals.get(K::WORDS * x.index()..).unwrap_or(&[]));
        macro_rules! region {
            () => {
                match regions.get_mut((K::WORDS * r.state_offset()).wrapping_sub(K::WORDS * nodes)..) {
                    Some(region) => region,
                    None => continue,
                }
            };
        }
        let out = match r.opcode() {
            Some(Opcode::Const) => K::constant(f32::from_bits(r.const_bits())),
            Some(Opcode::Cmp) => comparison::<K>(r, plain, stamp),
            Some(Opcode::Not) => value(r.x()).negated(),
            Some(Opcode::And) => value(r.x()).and(value(r.y())),
            Some(Opcode::Or) => value(r.x()).or(value(r.y())),
            Some(Opcode::Delay) => delay_line(region!(), r.ticks(), value(r.x())),
            Some(Opcode::Eventually | Opcode::Once) => Blocks::<WMax<K>>::push_full(region!(), r.width(), value(r.x())),
            Some(Opcode::Always | Opcode::Historically) => {
                Blocks::<WMin<K>>::push_full(region!(), r.width(), value(r.x()))
            }
            Some(Opcode::OnceUnbounded | Opcode::HistoricallyUnbounded) => {
                let once = r.opcode() == Some(Opcode::OnceUnbounded);
                let region = region!();
                let v = value(r.x());
                let acc = K::load(region);
                let acc = if once { acc.or(v) } else { acc.and(v) };
                acc.store(region);
                acc
            }
            Some(Opcode::SinceUnbounded) => {
                let region = region!();
                let acc = value(r.y()).or(value(r.x()).and(K::load(region)));
                acc.store(region);
                acc
            }
            Some(Opcode::Until) => {
                let e = WSummary { u: value(r.y()), m: value(r.x()) };
                Blocks::<WUntil<K>>::push_full(region!(), r.width(), e).u
            }
            Some(Opcode::Since) => {
                let e = WSummary { u: value(r.y()), m: value(r.x()) };
                Blocks::<WSince<K>>::push_full(region!(), r.width(), e).u
            }
            // Signals come before the formula nodes: no formula work.
            Some(Opcode::Input | Opcode::Dist) | None => continue,
        };
        if let Some(slot) = vals.get_mut(K::WORDS * (signals + k)..) {
            out.store(slot);
        }
        if let (true, Some(slot)) = (VALUE_SLOTS, plain.get_mut(signals + k)) {
            *slot = out.rho().to_bits();
        }
    }
}

/// A comparison's witnessed value at the tick of `stamp`: its signal's value
/// slot against its threshold, the comparison itself at this frame the witness.
#[inline(always)]
fn comparison<K: Key>(r: crate::table::NodeRecord<'_>, plain: &[u32], stamp: u64) -> K {
    let s = f32::from_bits(plain.get(r.signal().index()).copied().unwrap_or(0));
    let rho = if r.is_below() { robustness::pred(r.threshold(), s) } else { robustness::pred(s, r.threshold()) };
    K::leaf(rho, stamp, r.atom_rank())
}

/// Where a delay line's slots start in its region: after the head.
const DELAY_HEAD: usize = 1;

/// A delay line of `ticks` witnessed values (the value pass's ring, `K::WORDS`
/// words a slot): returns the one pushed `ticks` ticks ago.
#[inline(always)]
fn delay_line<K: Key>(region: &mut [u32], ticks: u32, x: K) -> K {
    let head = region.first().copied().unwrap_or(0) as usize;
    let slot = DELAY_HEAD + K::WORDS * head;
    let out = K::load(region.get(slot..).unwrap_or(&[]));
    if let Some(words) = region.get_mut(slot..) {
        x.store(words);
    }
    if let Some(h) = region.first_mut() {
        *h = if head + 1 == ticks as usize { 0 } else { head as u32 + 1 };
    }
    out
}

/// A fresh witness state for node `op`'s region (the value pass's reset, over witnessed values).
pub(super) fn reset_region<K: Key>(op: Op, region: &mut [u32]) {
    match op {
        Op::OnceUnbounded { .. } | Op::SinceUnbounded { .. } => K::BOTTOM.store(region),
        Op::HistoricallyUnbounded { .. } => K::TOP.store(region),
        Op::Eventually { .. } | Op::Once { .. } => Blocks::<WMax<K>>::reset(region),
        Op::Always { .. } | Op::Historically { .. } => Blocks::<WMin<K>>::reset(region),
        Op::Until { .. } => Blocks::<WUntil<K>>::reset(region),
        Op::Since { .. } => Blocks::<WSince<K>>::reset(region),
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

/// The keys of node `op`'s region of [`Narrow`] keys, as their witness words
/// (the first of each key's two): for [`Narrow::rebase`], which moves them
/// to a new epoch.
pub(super) fn region_witness_words(op: Op, region: &mut [u32]) -> impl Iterator<Item = &mut u32> {
    let keys = match op {
        Op::Delay { .. } => region.get_mut(DELAY_HEAD..),
        Op::Eventually { .. }
        | Op::Once { .. }
        | Op::Always { .. }
        | Op::Historically { .. }
        | Op::Until { .. }
        | Op::Since { .. } => region.get_mut(crate::window::HEADER..),
        // Narrow tables have no unbounded operator (`KeyWidth::of`); their
        // region would be one key.
        Op::OnceUnbounded { .. } | Op::HistoricallyUnbounded { .. } | Op::SinceUnbounded { .. } => Some(region),
        Op::Input { .. }
        | Op::Dist { .. }
        | Op::Const { .. }
        | Op::Cmp { .. }
        | Op::Not { .. }
        | Op::And { .. }
        | Op::Or { .. } => None,
    };
    keys.unwrap_or(&mut []).chunks_exact_mut(Narrow::WORDS).filter_map(|key| key.first_mut())
}
