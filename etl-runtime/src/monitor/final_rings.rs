//! The interval rings whose final values a frame writes when no node's open
//! times are swept (every spec with open times is closed), listed once as
//! the monitor is built: a frame walks the list instead of decoding every
//! formula node's record to find the nodes that have a ring, and leaves
//! out the rings no one reads — a response's operand and its `F` (a
//! dual's `G`) without witnesses ([`super::closed_response`] keeps them
//! implicitly; each is read by the other alone, or by the root), and
//! when it keeps its open positions as values its `c` and `q` too, if
//! nothing else reads them ([`super::closed_response::reads_ring_alone`]:
//! `G[0,30](p → F[0,10] q)` lists one ring of five, 1625 → 1547
//! instructions a frame).
//!
//! ```text
//! words: COUNT | value word, ring offset, capacity, delay, slot | …  (one entry per own ring)
//! ```
//!
//! An entry's `slot` is where the next final value goes, `t mod capacity`
//! for `t = f − delay`, stepped by one a frame rather than divided: the
//! divisions (one a listed ring, four or five a frame) were most of the
//! closed-only frame's — the plain step has none. Callgrind, peer
//! frames: `G[0,30](p → F[0,10] q)` 1621 → 1612 instructions a frame,
//! `F[0,20] p ∧ G[0,50] q` 1574 → 1559 (a division is one instruction
//! though it takes many cycles, which an instruction count does not show).
//!
//! `G[0,30](p → F[0,10] q)` lists three of its five rings. Callgrind, peer
//! frames of the probe: 1917 → 1805 instructions a frame, and
//! `F[0,20] p ∧ G[0,50] q` (all four rings listed) 1612 → 1570, the record
//! decodes and the state's reloaded address gone.

use super::Monitor;
use crate::MonitorTable;
use crate::table::{NodeId, NodeRecord};

const COUNT: usize = 0;
const ENTRIES: usize = 1;
/// Words of an entry: the node's value word in the state, its ring's offset
/// in the early state and capacity, its delay, the slot of its next final
/// value.
const ENTRY: usize = 5;

/// Whether node record `r` has an interval ring of its own (a delay line
/// reads its base's): the interval pass writes its final values.
#[inline(always)]
pub(super) fn has_own_ring(r: NodeRecord<'_>) -> bool {
    r.ring_capacity() != 0 && !r.is_delay()
}

/// Words of the list for `table`: an entry for every formula node with a
/// ring of its own (those left out leave theirs unused).
pub(crate) fn words(table: &MonitorTable<'_>) -> usize {
    let own = (table.signal_count()..table.node_count())
        .filter_map(|n| table.node_record_of(NodeId(n as u32)))
        .filter(|&r| has_own_ring(r))
        .count();
    ENTRIES + ENTRY * own
}

impl Monitor<'_, '_> {
    /// Lists the rings a frame writes, in node order, after the closed
    /// specs' states were set up (a response says whose rings no one reads).
    pub(super) fn init_final_rings(&mut self) {
        let (table, witnesses) = (self.plan.table, self.witnesses);
        let unread = |n: NodeId| {
            (0..table.spec_count().min(64)).filter(|&s| table.is_closed(s)).any(|s| {
                let (root, _) = table.spec_slot(crate::table::SpecId(s as u32));
                super::closed_response::running_response(&table, root, witnesses)
                    .is_some_and(|p| p.x == n || p.window == n)
                    || super::closed_response::reads_ring_alone(&table, root, witnesses, n)
            })
        };
        let at = self.layout.final_rings;
        let signals = table.signal_count();
        let mut count = 0;
        for (k, r) in self.plan.formula.iter().map(NodeRecord::new).enumerate() {
            if !has_own_ring(r) || unread(NodeId((signals + k) as u32)) {
                continue;
            }
            // The first final value is that of `t = 0`, in slot 0.
            let entry = [(signals + k) as u32, r.ring_offset() as u32, r.ring_capacity() as u32, r.delay(), 0];
            if let Some(w) = self.state.get_mut(at + ENTRIES + ENTRY * count..at + ENTRIES + ENTRY * (count + 1)) {
                w.copy_from_slice(&entry);
                count += 1;
            }
        }
        if let Some(w) = self.state.get_mut(at + COUNT) {
            *w = count as u32;
        }
    }

    /// The final values of frame `f` into the listed rings, each at its
    /// entry's slot, which then steps to the next one. Called once a frame,
    /// so the slots stay `(f − delay) mod capacity`.
    pub(super) fn write_final_rings(&mut self, f: u64) {
        let at = self.layout.final_rings;
        let count = self.state.get(at + COUNT).map_or(0, |&c| c as usize);
        if self.witnesses {
            for e in 0..count {
                let words = at + ENTRIES + ENTRY * e;
                let entry = self.state.get_mut(words..words + ENTRY).and_then(|w| w.try_into().ok());
                let Some((value, ring, cap, slot, fresh)) = entry.and_then(|e| next_slot(e, f)) else {
                    continue;
                };
                self.final_value_at(value, ring, cap, slot, fresh, f);
            }
            return;
        }
        // The list lies after the values and rings it names (`StateLayout`):
        // split there once, its entries are whole chunks (no bounds check
        // an entry), and the state's address stays in a register.
        let rings = self.plan.table.state_words();
        let Some((state, list)) = self.state.split_at_mut_checked(at + ENTRIES) else { return };
        for entry in list.as_chunks_mut::<ENTRY>().0.iter_mut().take(count) {
            if let Some((value, ring, _, slot, fresh)) = next_slot(entry, f) {
                super::ring::write_final(state, rings + ring, value, slot, fresh);
            }
        }
    }
}

/// List entry `entry` after frame `f`: its value word, ring offset and
/// capacity, the slot its final value goes into and whether that is the
/// newest frame's; `None` before its first. Its slot steps on.
#[inline(always)]
fn next_slot(entry: &mut [u32; ENTRY], f: u64) -> Option<(usize, usize, u32, usize, bool)> {
    let [value, ring, cap, delay, slot] = *entry;
    if f < u64::from(delay) {
        return None;
    }
    // A select, not a division: the wrap is rare and not mispredicted.
    let next = slot + 1;
    entry[ENTRY - 1] = if next >= cap { 0 } else { next };
    Some((value as usize, ring as usize, cap, slot as usize, delay == 0))
}

#[cfg(all(test, feature = "alloc"))]
mod tests {
    use super::*;
    use crate::Options;
    use crate::table::{InputKind, Op, Sense, TableBuilder, Window};
    use alloc::vec;
    use alloc::vec::Vec;

    /// A response `G[0,4](p ∨ F[0,2] q)` (spec 0) and, if `reach`,
    /// `F[0,3] p` beside it, which reads the response's `c`.
    fn table(reach: bool) -> Vec<u32> {
        let mut b = TableBuilder::new();
        let bounds = crate::table::Range { lo: -1.0, hi: 1.0 };
        let s = b.constrained_input("s", InputKind::Scalar, false, bounds).unwrap();
        let s = b.node(Op::Input { input: s }).unwrap();
        let p = b.node(Op::Cmp { signal: s, sense: Sense::Above, threshold: 0.0 }).unwrap();
        let q = b.node(Op::Cmp { signal: s, sense: Sense::Below, threshold: 0.5 }).unwrap();
        let later = b.node(Op::Eventually { x: q, window: Window { lo: 0, hi: 2 } }).unwrap();
        let now = b.align(p, 2).unwrap();
        let x = b.node(Op::Or { x: now, y: later }).unwrap();
        let response = b.node(Op::Always { x, window: Window { lo: 0, hi: 4 } }).unwrap();
        b.spec("response", response);
        if reach {
            let reach = b.node(Op::Eventually { x: p, window: Window { lo: 0, hi: 3 } }).unwrap();
            b.spec("reach", reach);
        }
        b.finish().unwrap()
    }

    /// The listed nodes: each entry's value word, less the signals.
    fn listed(m: &Monitor<'_, '_>) -> Vec<u32> {
        let at = m.layout.final_rings;
        let count = m.state[at + COUNT] as usize;
        let signals = m.plan.table.signal_count() as u32;
        (0..count).map(|e| m.state[at + ENTRIES + ENTRY * e] - signals).collect()
    }

    /// Every formula node with a ring of its own is listed, but a
    /// response's operand and its `F` without witnesses, and, as it keeps
    /// its open positions as values, its `q` and `c` unless another node
    /// reads them (here `F[0,3] p` reads `c`); with witnesses all are.
    #[test]
    fn the_list_leaves_out_what_no_one_reads() {
        for reach in [true, false] {
            let words = table(reach);
            let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
            let root = table.spec_slot(crate::table::SpecId(0)).0;
            let parts = super::super::closed_response::response_of(&table, root).expect("spec 0 is a response");
            let signals = table.signal_count();
            let own: Vec<u32> = (signals..table.node_count())
                .filter(|&n| table.node_record_of(NodeId(n as u32)).is_some_and(has_own_ring))
                .map(|n| (n - signals) as u32)
                .collect();
            let index = |n: NodeId| (n.index() - signals) as u32;
            assert!([parts.x, parts.window, parts.c, parts.q].iter().all(|&n| own.contains(&index(n))));
            for witnesses in [false, true] {
                let options = Options { early: true, witnesses };
                let mut state = vec![0u32; table.state_words_for(options)];
                let m = Monitor::with_options(table, &mut state, options).unwrap();
                let mut unread = vec![parts.x, parts.window, parts.q];
                if !reach {
                    unread.push(parts.c);
                }
                let unread: Vec<u32> = unread.into_iter().map(index).collect();
                let want: Vec<u32> = own.iter().copied().filter(|n| witnesses || !unread.contains(n)).collect();
                assert_eq!(listed(&m), want, "witnesses: {witnesses}, reach: {reach}");
            }
        }
    }
}
