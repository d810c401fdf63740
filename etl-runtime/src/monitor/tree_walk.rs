//! A closed combination ([`super::closed_tree`]) as its verdict walks read
//! it: each node's kind, children, delay and ring, decoded from the table
//! once, in a flat array the walks index.
//!
//! A frame's verdict calls check several candidate times, each with a walk
//! over the combination's nodes (its sign, then a decided time's bounds).
//! Read from the table, every node of every walk decodes its record, steps
//! through delay lines and looks its window up among the combination's;
//! read from a [`TreeWalk`], it is one array element. The walk depends on
//! the table alone (never on the state), so [`super::Monitor`] keeps the last
//! one it built: a monitor with one combination builds it once, one with
//! several once per combination and frame that has verdicts.

use super::closed::{Root, Shape};
use super::closed_tree::Sign;
use super::closed_tree::{MAX_LEAVES, MAX_NODES, Tree};
use crate::MonitorTable;
use crate::table::{NodeId, NodeRecord, Op};

/// Steps a walk may have: the combination's nodes but its delay lines, its
/// swept leaves, and its leaves of delay 0. The loader checked that the
/// operands of an `∧` or `∨` have one delay, so below a node with a delay a
/// leaf of delay 0 is reached through a delay line only: at most one such
/// leaf per delay line, and at most [`MAX_NODES`] kept nodes and
/// [`MAX_LEAVES`] leaves with a delay in all.
pub(super) const MAX_STEPS: usize = MAX_NODES + MAX_LEAVES;

/// What a step is, with its children's step indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    And(u8, u8),
    Or(u8, u8),
    Not(u8),
    /// `F`/`G` over an operand of delay 0: the combination's window (its
    /// index among [`TreeWalk::windows`], the state's order).
    Window(u8),
    /// A node with open times whose bounds the window sweep keeps in its ring.
    Swept,
    /// A node of delay 0: final at once, its value in its ring.
    Final,
}

/// One node of the combination (through delay lines: the node whose values
/// it has).
#[derive(Clone, Copy, Debug)]
pub(super) struct Step {
    pub(super) kind: Kind,
    /// Its delay: at `t + delay ≤ f` its value is final, in its ring.
    pub(super) delay: u32,
    /// Its ring's offset in the early state and its slots.
    pub(super) ring: u32,
    pub(super) cap: u32,
}

impl Step {
    const NONE: Step = Step { kind: Kind::Final, delay: 0, ring: 0, cap: 0 };
}

/// A swept leaf: its node (for its ring's flags) and delay.
#[derive(Clone, Copy, Debug)]
pub(super) struct SweptLeaf {
    pub(super) node: NodeId,
    pub(super) delay: u64,
}

/// A closed combination, decoded for its walks.
#[derive(Clone, Copy, Debug)]
pub(super) struct TreeWalk {
    /// The spec it is of (`usize::MAX`: none yet).
    pub(super) spec: usize,
    steps: [Step; MAX_STEPS],
    step_count: usize,
    /// The root's step (the last one built).
    pub(super) root: usize,
    /// The spec's delay: its open times are `(f − delay, f]`.
    pub(super) delay: u64,
    /// Its windows, each as a closed window of its own (`ψ = φ = x`, its
    /// operand of delay 0): what their signs and bounds need besides the
    /// state's words (last position, this frame's run).
    windows: [Root; MAX_LEAVES],
    window_count: usize,
    swept: [SweptLeaf; MAX_LEAVES],
    swept_count: usize,
    /// Each window's node, and which turns of its sign can decide the root
    /// ([`TreeWalk::window_need`]).
    window_nodes: [NodeId; MAX_LEAVES],
    window_needs: [Sign; MAX_LEAVES],
}

impl TreeWalk {
    /// No combination.
    pub(super) const NONE: TreeWalk = TreeWalk {
        spec: usize::MAX,
        steps: [Step::NONE; MAX_STEPS],
        step_count: 0,
        root: 0,
        delay: 0,
        windows: [Root::NONE; MAX_LEAVES],
        window_count: 0,
        swept: [SweptLeaf { node: NodeId(0), delay: 0 }; MAX_LEAVES],
        swept_count: 0,
        window_nodes: [NodeId(0); MAX_LEAVES],
        window_needs: [Sign::BOTH; MAX_LEAVES],
    };

    /// Spec `spec`'s combination, rooted at `root`, if it is one
    /// ([`Tree::of`]: its windows and swept leaves in the state's order).
    pub(super) fn of(table: &MonitorTable<'_>, spec: usize, root: NodeId) -> Option<TreeWalk> {
        let tree = Tree::of(table, root)?;
        let delay = u64::from(table.spec_slot(crate::table::SpecId(spec as u32)).1);
        let mut walk = TreeWalk { spec, delay, ..TreeWalk::NONE };
        for &n in tree.windows() {
            let (shape, x, window) = match table.node(n) {
                Op::Eventually { x, window } => (Shape::Eventually, x, window),
                Op::Always { x, window } => (Shape::Always, x, window),
                _ => return None,
            };
            *walk.window_nodes.get_mut(walk.window_count)? = n;
            *walk.windows.get_mut(walk.window_count)? = Root {
                shape,
                psi: x,
                phi: x,
                window_lo: u64::from(window.lo),
                delay: u64::from(table.node_delay(n)),
                range_end: shape.range_end(table, x),
            };
            walk.window_count += 1;
        }
        for &n in tree.swept() {
            *walk.swept.get_mut(walk.swept_count)? = SweptLeaf { node: n, delay: u64::from(table.node_delay(n)) };
            walk.swept_count += 1;
        }
        let mut build = Build { walk, nodes: [NodeId(u32::MAX); MAX_STEPS], table, tree: &tree };
        build.walk.root = build.add(root, 0)?;
        let mut walk = build.walk;
        walk.window_needs = walk.needed();
        Some(walk)
    }

    /// The signs each step may take at the root's open times, children
    /// before parents: a step that may be final there (its delay below the
    /// root's) either; an open window `F` may hold, and fails only if its
    /// range end is below 0 (`G`: may fail, holds only above); `∧`, `∨`, `¬`
    /// from their children's (a superset: their children's signs are taken
    /// as independent).
    fn possible(&self) -> [Sign; MAX_STEPS] {
        let mut signs = [Sign::BOTH; MAX_STEPS];
        for (i, step) in self.steps().iter().enumerate() {
            let of = |signs: &[Sign; MAX_STEPS], c: u8| signs.get(usize::from(c)).copied().unwrap_or(Sign::BOTH);
            let s = if u64::from(step.delay) < self.delay {
                Sign::BOTH
            } else {
                match step.kind {
                    Kind::And(x, y) => of(&signs, x).and(of(&signs, y)),
                    Kind::Or(x, y) => of(&signs, x).or(of(&signs, y)),
                    Kind::Not(x) => of(&signs, x).not(),
                    // Open: a hit (a miss) may lie inside.
                    Kind::Window(l) => match self.windows().get(usize::from(l)) {
                        Some(w) => Sign::open_window(w.eventually(), true, w.range_end),
                        None => Sign::BOTH,
                    },
                    Kind::Swept | Kind::Final => Sign::BOTH,
                }
            };
            if let Some(slot) = signs.get_mut(i) {
                *slot = s;
            }
        }
        signs
    }

    /// Which turns of each window's sign (to `holds`, to `fails`) may decide
    /// the root: the signs the root may take, passed down parents before
    /// children — an `∧`'s child turning to `holds` helps only if the other
    /// child may hold too (an `∨`'s turning to `fails`, if the other may
    /// fail), a `¬` swaps them. The root's sign at a time changes only where
    /// a leaf's does (`min` and `max` are monotone), so a window's run or
    /// newly final time turning its sign a way no path needs decides nothing.
    fn needed(&self) -> [Sign; MAX_LEAVES] {
        let possible = self.possible();
        let of = |c: u8| possible.get(usize::from(c)).copied().unwrap_or(Sign::BOTH);
        let mut need = [Sign::NONE; MAX_STEPS];
        if let Some(root) = need.get_mut(self.root) {
            *root = possible.get(self.root).copied().unwrap_or(Sign::BOTH);
        }
        let mut windows = [Sign::NONE; MAX_LEAVES];
        for (i, step) in self.steps().iter().enumerate().rev() {
            let n = need.get(i).copied().unwrap_or(Sign::BOTH);
            let mut give = |c: u8, s: Sign| {
                if let Some(slot) = need.get_mut(usize::from(c)) {
                    *slot = slot.union(s);
                }
            };
            match step.kind {
                Kind::And(x, y) => {
                    give(x, Sign { holds: n.holds && of(y).holds, fails: n.fails });
                    give(y, Sign { holds: n.holds && of(x).holds, fails: n.fails });
                }
                Kind::Or(x, y) => {
                    give(x, Sign { holds: n.holds, fails: n.fails && of(y).fails });
                    give(y, Sign { holds: n.holds, fails: n.fails && of(x).fails });
                }
                Kind::Not(x) => give(x, n.not()),
                Kind::Window(l) => {
                    if let Some(slot) = windows.get_mut(usize::from(l)) {
                        *slot = slot.union(n);
                    }
                }
                Kind::Swept | Kind::Final => {}
            }
        }
        windows
    }

    /// Which turns of window `i`'s sign may decide the root, and its node.
    #[inline]
    pub(super) fn window_need(&self, i: usize) -> (Sign, NodeId) {
        (
            self.window_needs.get(i).copied().unwrap_or(Sign::BOTH),
            self.window_nodes.get(i).copied().unwrap_or(NodeId(0)),
        )
    }

    /// Step `i`.
    #[inline]
    pub(super) fn step(&self, i: usize) -> Step {
        self.steps.get(i).copied().unwrap_or(Step::NONE)
    }

    /// Its steps, children before parents (the root last).
    #[inline]
    pub(super) fn steps(&self) -> &[Step] {
        self.steps.get(..self.step_count).unwrap_or(&[])
    }

    /// Its windows, in the state's order.
    #[inline]
    pub(super) fn windows(&self) -> &[Root] {
        self.windows.get(..self.window_count).unwrap_or(&[])
    }

    /// Its swept leaves.
    #[inline]
    pub(super) fn swept(&self) -> &[SweptLeaf] {
        self.swept.get(..self.swept_count).unwrap_or(&[])
    }
}

/// A [`TreeWalk`] being built, with each step's node (a node met twice,
/// shared inside the combination, is one step).
struct Build<'a, 't> {
    walk: TreeWalk,
    nodes: [NodeId; MAX_STEPS],
    table: &'a MonitorTable<'t>,
    tree: &'a Tree,
}

impl Build<'_, '_> {
    /// Adds node `n`'s step (and its children's) unless it has one: its index.
    fn add(&mut self, n: NodeId, depth: usize) -> Option<usize> {
        let n = self.table.base(n);
        let built = self.walk.step_count;
        if let Some(i) = self.nodes[..built].iter().position(|&m| m == n) {
            return Some(i);
        }
        // A path down the combination meets each of its nodes once.
        if depth > MAX_STEPS {
            return None;
        }
        let r = NodeRecord::new(self.table.node_records().get(n.index())?);
        let (windows, swept) = (self.tree.windows(), self.tree.swept());
        let kind = if r.delay() == 0 {
            Kind::Final
        } else if let Some(i) = windows.iter().position(|&w| w == n) {
            Kind::Window(i as u8)
        } else if swept.contains(&n) {
            Kind::Swept
        } else {
            match self.table.node(n) {
                Op::And { x, y } => Kind::And(self.child(x, depth)?, self.child(y, depth)?),
                Op::Or { x, y } => Kind::Or(self.child(x, depth)?, self.child(y, depth)?),
                Op::Not { x } => Kind::Not(self.child(x, depth)?),
                // `Tree::of` took every other node with a delay as a leaf.
                _ => return None,
            }
        };
        let i = self.walk.step_count;
        *self.walk.steps.get_mut(i)? =
            Step { kind, delay: r.delay(), ring: r.ring_offset() as u32, cap: r.ring_capacity() as u32 };
        *self.nodes.get_mut(i)? = n;
        self.walk.step_count += 1;
        Some(i)
    }

    fn child(&mut self, x: NodeId, depth: usize) -> Option<u8> {
        u8::try_from(self.add(x, depth + 1)?).ok()
    }
}
