//! The per-table plan of a monitor: what the per-frame path derives from the
//! table once — the records sliced out of it, the counts and the shortcuts
//! that apply — so that no frame repeats the layout arithmetic. A monitor is
//! a plan plus its position in a trace; forks share the plan (it is `Copy`:
//! references into the table and a few words).

use super::frame::{FiniteCheck, finite_check};
use crate::compiled;
use crate::table::{MonitorTable, NODE_WORDS, NodeId, NodeRecord, Op, SPEC_WORDS, SpecId};

/// What [`super::Monitor`] knows of its table before the first frame.
#[derive(Clone, Copy)]
pub(super) struct Plan<'t> {
    pub(super) table: MonitorTable<'t>,
    /// The largest delay of any node: from this tick on, while frames come,
    /// every node and operand emits at every tick (the steady pass).
    pub(super) steady_from: u64,
    /// Whether every signal node is a scalar input (no distances): signals are
    /// then copied from the frame without looking at what each node is.
    pub(super) scalar_signals: bool,
    /// Whether, moreover, signal `i` is the frame's float `i` (scalar inputs,
    /// each read once, in order; unread ones at the end): the signals are
    /// then a copy of the frame's first floats.
    pub(super) frame_is_signals: bool,
    /// Whether the distances check the embeddings' values ([`FiniteCheck`]).
    pub(super) finite: FiniteCheck,
    /// The signal nodes' records, the formula nodes' (after the signals) and
    /// the spec records, sliced once out of the table for the per-frame path.
    pub(super) signals: &'t [[u32; NODE_WORDS]],
    pub(super) formula: &'t [[u32; NODE_WORDS]],
    pub(super) specs: &'t [[u32; SPEC_WORDS]],
    /// How many formula nodes, from the first, are comparisons (the steady
    /// pass runs them in a loop of their own).
    pub(super) comparisons: usize,
    /// Whether every spec that can have early verdicts (a delay) is closed
    /// ([`MonitorTable::closed_specs`]): a frame in which no closed spec
    /// may have one then has none, and `Verdicts` needs no look for them.
    pub(super) open_specs_closed: bool,
    /// The specs (of the first 32) whose root is an until over operands with
    /// open times that no other node or spec reads ([`lone_until`]): the
    /// sweep keeps the bounds of their closing times (windows wholly seen,
    /// operands open) only until each is decided, and
    /// [`super::Monitor::interval`] folds a closing time's window anew.
    pub(super) lone_untils: u32,
    /// The steady pass compiled to Rust, if one was given
    /// ([`super::Monitor::use_compiled`]); else the interpreter's.
    pub(super) compiled: Option<compiled::SteadyFn>,
}

impl<'t> Plan<'t> {
    /// The plan of `table`.
    pub(super) fn new(table: MonitorTable<'t>) -> Plan<'t> {
        let records = table.node_records();
        let (signals, formula) = records.split_at(table.signal_count().min(records.len()));
        Plan {
            table,
            steady_from: (0..table.node_count()).map(|i| table.node_delay(NodeId(i as u32)) as u64).max().unwrap_or(0),
            scalar_signals: signals.iter().all(|r| NodeRecord::new(r).is_input()),
            frame_is_signals: (0..table.signal_count()).all(|i| table.scalar_input_offset(NodeId(i as u32)) == Some(i)),
            finite: finite_check(&table),
            signals,
            formula,
            specs: table.spec_records(),
            comparisons: formula.iter().take_while(|r| NodeRecord::new(r).is_cmp()).count(),
            open_specs_closed: (0..table.spec_count())
                .all(|s| table.spec_slot(SpecId(s as u32)).1 == 0 || table.is_closed(s)),
            lone_untils: (0..table.spec_count().min(32))
                .filter(|&s| lone_until(&table, SpecId(s as u32)))
                .fold(0, |mask, s| mask | 1 << s),
            compiled: None,
        }
    }
}

/// Whether spec `s`'s root is an until over operands with open times (a
/// delay beyond its window's) that no other node reads and no other spec
/// has as its root: its open bounds are read by its own early verdicts and
/// [`super::Monitor::interval`] alone.
fn lone_until(table: &MonitorTable<'_>, s: SpecId) -> bool {
    let (root, _) = table.spec_slot(s);
    let Op::Until { window, .. } = table.node(root) else { return false };
    let opens = table.node_delay(root) > window.hi;
    let read = (0..table.node_count()).any(|m| table.node(NodeId(m as u32)).operands().any(|x| x == root));
    let shared = (0..table.spec_count()).any(|o| o != s.index() && table.spec_slot(SpecId(o as u32)).0 == root);
    opens && !read && !shared
}
