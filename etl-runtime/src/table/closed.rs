//! Which specs are *closed* (their early verdicts kept without a sweep of
//! their own: `monitor::closed`, `closed_tree`, `closed_nested`, `closed_past`), found once
//! at load time, and what their state needs.

use super::{MonitorTable, NodeId, SpecId};

impl MonitorTable<'_> {
    /// The specs, of the first 64, whose early verdicts come from a *closed
    /// window* (a bit each; see `monitor::closed`): the root is `F`, `G` or
    /// `U` with a delay over operands of delay 0 (final when their frame
    /// comes), or combines with `∧`, `∨`, `¬` up to four leaves with a
    /// delay — `F`/`G` windows over such operands, or other temporal nodes,
    /// which the sweep keeps ([`MonitorTable::is_partly_swept`]) — and nodes
    /// of delay 0 (`monitor::closed_tree`), or
    /// is `F` or `G` over an operand with open times of its own
    /// (`monitor::closed_nested`: [`MonitorTable::is_nested_closed`]), or
    /// `O` or `H` over an `F`/`G` window over such operands read by it alone
    /// (`monitor::closed_past`: [`MonitorTable::is_past_closed`]); and
    /// no node outside reads the root or the combination's nodes, and no
    /// other spec's root is among them — their open times' bounds are then
    /// needed by nobody but the spec itself, so the interval pass keeps them
    /// implicitly: in constant amortized time per frame, or (a window over an
    /// open operand) from the operand's, which the sweep keeps.
    pub fn closed_specs(&self) -> u64 {
        self.layout.closed_specs
    }
    /// Whether spec `s` is closed ([`MonitorTable::closed_specs`]) with a
    /// root `F` or `G` over an operand that has open times itself
    /// (`G[0,30](p → F[0,10] q)`): the window sweep keeps the operand's
    /// bounds, and the root's decisions follow from the operand's
    /// (`monitor::closed_nested`) instead of a sweep of its own.
    pub fn is_nested_closed(&self, s: SpecId) -> bool {
        self.is_closed(s.index()) && crate::monitor::is_nested(self, self.spec_slot(s).0)
    }
    /// Whether spec `s` is a nested closed spec that is a *response*,
    /// `G[a,b] (c ∨ F[e,d] q)` over values, or its dual, `F[a,b] (c ∧
    /// G[e,d] q)` (`monitor::closed_response`; any `e ≤ d`):
    /// without witnesses its operand keeps no open bounds either, and a
    /// frame costs constant amortized time; with witnesses it is nested as
    /// before (a short operand swept: [`MonitorTable::is_partly_swept`]).
    pub fn is_response(&self, s: SpecId) -> bool {
        self.is_closed(s.index()) && crate::monitor::response_of(self, self.spec_slot(s).0).is_some()
    }
    /// Whether spec `s` is closed ([`MonitorTable::closed_specs`]) with parts
    /// the window sweep still keeps, in time linear in their delays a frame:
    /// a nested window's operand ([`MonitorTable::is_nested_closed`]) unless
    /// it is kept implicitly (a window over values, or a combination of such
    /// windows and values longer than twice the root's window:
    /// `monitor::closed_inner`, `monitor::closed_combination`), or
    /// the leaves of a combination that are not windows over operands of
    /// delay 0 (`F[0,50] p ∧ F[0,10] G[0,5] q`: its `G[0,5] q` and the `F`
    /// over it; the `∧` and `F[0,50] p` are kept implicitly).
    pub fn is_partly_swept(&self, s: SpecId) -> bool {
        let root = self.spec_slot(s).0;
        self.is_closed(s.index())
            && ((crate::monitor::is_nested(self, root) && crate::monitor::implicit_operand(self, root).is_none())
                || crate::monitor::ClosedTree::of(self, root).is_some_and(|t| t.swept_leaves() > 0))
    }
    /// Whether spec `s` is closed ([`MonitorTable::closed_specs`]) with a
    /// root `O` or `H` over a window over values (`H[0,5] F[0,1000] p`):
    /// neither keeps open bounds, and the root's decisions follow from the
    /// last positions of each sign (`monitor::closed_past`).
    pub fn is_past_closed(&self, s: SpecId) -> bool {
        self.is_closed(s.index()) && crate::monitor::past_inner(self, self.spec_slot(s).0).is_some()
    }
    /// Words of the closed specs' extrema after their states, in spec order:
    /// a window over an open operand's ([`crate::monitor::nested_words`]), a
    /// past window over an implicit inner window's
    /// ([`crate::monitor::past_inner_words`]).
    pub(super) fn nested_words(&self) -> usize {
        let mut mask = self.layout.closed_specs;
        let mut words = 0usize;
        while mask != 0 {
            let s = mask.trailing_zeros();
            mask &= mask - 1;
            let root = self.spec_slot(SpecId(s)).0;
            let own = crate::monitor::nested_words(self, root) + crate::monitor::past_inner_words(self, root);
            words = words.saturating_add(own);
        }
        words
    }
    /// Words of the past windows over open operands' extrema
    /// ([`crate::monitor::past_words`] each), but for the closed specs' roots
    /// (which keep their own, [`MonitorTable::is_past_closed`]).
    pub(super) fn past_words(&self) -> usize {
        let closed_root = |n: NodeId| {
            (0..self.spec_count().min(64)).any(|s| self.is_closed(s) && self.spec_slot(SpecId(s as u32)).0 == n)
        };
        (0..self.node_count())
            .map(|n| NodeId(n as u32))
            .filter(|&n| !closed_root(n))
            .fold(0usize, |words, n| words.saturating_add(crate::monitor::past_words(self, n)))
    }
    /// The index of spec `s`'s closed-window state, if it has one.
    pub(crate) fn closed_slot(&self, s: usize) -> Option<usize> {
        let mask = self.layout.closed_specs;
        self.is_closed(s).then(|| (mask & ((1u64 << s) - 1)).count_ones() as usize)
    }
    /// Whether spec `s` is closed ([`MonitorTable::closed_specs`]).
    #[inline]
    pub(crate) fn is_closed(&self, s: usize) -> bool {
        s < 64 && self.layout.closed_specs >> s & 1 == 1
    }
    /// Computes [`MonitorTable::closed_specs`] (at load time, once).
    pub(crate) fn find_closed_specs(&self) -> u64 {
        let mut mask = 0u64;
        for s in 0..self.spec_count().min(64) {
            let (root, delay) = self.spec_slot(SpecId(s as u32));
            let closed_window = crate::monitor::ClosedWindow::of(self.node(root))
                .is_some_and(|w| delay > 0 && self.node_delay(w.psi) == 0 && self.node_delay(w.phi) == 0);
            // The nodes whose open bounds the spec keeps itself: the root, or
            // a combination's (their other readers would need them).
            let tree = if closed_window { None } else { crate::monitor::ClosedTree::of(self, root) };
            // A window over an operand with open times keeps its own only; a
            // past window over an implicit inner window, its own and the inner
            // one's (which nothing else reads).
            let nested = crate::monitor::is_nested(self, root);
            let past = crate::monitor::past_inner(self, root).is_some();
            let kept: &[NodeId] = match &tree {
                Some(tree) => &tree.nodes[..tree.node_count],
                None if closed_window || nested || past => core::slice::from_ref(&root),
                None => continue,
            };
            let read_outside = (0..self.node_count())
                .map(|i| NodeId(i as u32))
                .any(|m| !kept.contains(&m) && self.node(m).operands().any(|x| kept.contains(&x)));
            let shared = (0..self.spec_count()).any(|o| o != s && kept.contains(&self.spec_slot(SpecId(o as u32)).0));
            if !read_outside && !shared {
                mask |= 1 << s;
            }
        }
        mask
    }
}
