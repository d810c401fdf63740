//! Early verdicts of a *closed combination*: a spec whose root combines,
//! with `∧`, `∨` and `¬` (through delay lines), up to [`MAX_LEAVES`] future
//! windows `F[a,b] x` / `G[a,b] x` over operands of delay 0, and any nodes of
//! delay 0 — `F[0,20] p ∧ G[0,50] q`, reach-avoid — none of its nodes read
//! from outside it ([`crate::MonitorTable::closed_specs`]). Other leaves with
//! open times (a window over an open operand, until, a past window over a
//! future one: `F[0,50] p ∧ F[0,10] G[0,5] q`) are *swept*: the window sweep
//! keeps their open bounds in their rings, with a flag on each time it newly
//! decided, and the combination reads them there — its own nodes and its
//! windows over operands of delay 0 are not swept, so a long window beside
//! a short nested one costs the short one's sweep only.
//!
//! As for a single window ([`super::closed`]), the windows' open bounds are
//! not kept: each window keeps the last position its operand had the sign
//! that decides it, and the run of times a frame decides for it. The
//! combination's sign at a time is a function of its leaves' signs (`min`
//! and `max` are monotone), so a time can become decided at frame `f` only
//! where a leaf's sign changed: in a window's run, at the time a window's
//! value becomes final (`f − delay`), or at the newest time `f`. Those
//! *candidates* (and a swept leaf's newly decided times) are visited in
//! time order and each is checked once, from
//! the leaves' signs; one found decided gets its bounds — the window sweep's,
//! bit for bit — from its leaves (a window's open bound folds its seen part,
//! O(b − a), only for a verdict, and only if the verdict needs it: beside
//! an infinite bound, or made infinite by its range end, it does not), and
//! a flag in the root's ring slot so that no later frame reports it again. A frame costs O(leaves) plus its runs,
//! which each window's times enter once: constant amortized time per frame.
//! The walks read the combination's nodes from a [`TreeWalk`]
//! ([`super::tree_walk`]), decoded from the table once.

use super::Monitor;
use super::closed::{DELAY, KIND, Shape};
use super::closed_kind::ClosedKind;
use super::early::{Bound, DECIDED, FLAGS, NEW};
use super::tree_walk::{Kind, MAX_STEPS, Step, TreeWalk};
use crate::MonitorTable;
use crate::robustness::{BOTTOM, TOP, and, not, or};
use crate::table::{NodeId, Op, SLOT_WORDS, SpecId};
use crate::witness::Witnessed;

/// Windows a closed combination may have, and nodes (its `∧`, `∨`, `¬`,
/// delay lines and windows; not its leaves of delay 0).
pub(crate) const MAX_LEAVES: usize = 4;
pub(crate) const MAX_NODES: usize = 16;

/// A combination's state: [`ClosedKind::Tree`] at [`KIND`], its root, how
/// many windows, its delay at [`DELAY`]; then each window's.
const ROOT: usize = 1;
const LEAF_COUNT: usize = 2;
/// How many swept leaves, whose slots follow the windows' (their node and
/// delay words only).
const SWEPT_COUNT: usize = 3;
pub(super) const LEAVES: usize = 6;
/// A window's words: its node, shape, operand, first window offset, delay,
/// the last position (plus one) whose value decides it (`F`: `x > 0`, `G`:
/// `x < 0`), and this frame's run (first time, length). (What else its walks
/// need, its range end, is the walk's: [`TreeWalk`].)
pub(super) const LEAF_WORDS: usize = 11;
pub(super) const L_NODE: usize = 0;
pub(super) const L_SHAPE: usize = 1;
pub(super) const L_X: usize = 2;
pub(super) const L_WINDOW_LO: usize = 3;
pub(super) const L_DELAY: usize = 4;
pub(super) const L_LAST: usize = 5;
pub(super) const L_RUN_FIRST: usize = 7;
pub(super) const L_RUN_LEN: usize = 9;

/// Words of a closed spec's state: a combination's, the larger layout.
pub(crate) const TREE_WORDS: usize = {
    let tree = LEAVES + MAX_LEAVES * LEAF_WORDS;
    if tree > super::closed::WINDOW_WORDS { tree } else { super::closed::WINDOW_WORDS }
};

/// A closed combination's nodes, found from its root.
pub(crate) struct Tree {
    /// Its `∧`, `∨`, `¬`, delay lines and windows (not its leaves of delay 0).
    pub(crate) nodes: [NodeId; MAX_NODES],
    pub(crate) node_count: usize,
    /// Its windows, then its swept leaves (`swept` of them).
    leaves: [NodeId; MAX_LEAVES],
    leaf_count: usize,
    swept: usize,
}

impl Tree {
    /// The combination rooted at `root`, if it is one: `∧`, `∨`, `¬` (and
    /// delay lines) down to windows over operands of delay 0, nodes of delay
    /// 0 and other temporal nodes (swept leaves); at most [`MAX_LEAVES`]
    /// leaves with a delay and [`MAX_NODES`] nodes.
    pub(crate) fn of(table: &MonitorTable<'_>, root: NodeId) -> Option<Tree> {
        if !matches!(table.node(root), Op::And { .. } | Op::Or { .. } | Op::Not { .. }) || table.node_delay(root) == 0 {
            return None;
        }
        let mut tree = Tree {
            nodes: [NodeId(0); MAX_NODES],
            node_count: 0,
            leaves: [NodeId(0); MAX_LEAVES],
            leaf_count: 0,
            swept: 0,
        };
        let mut stack = [NodeId(0); MAX_NODES];
        let mut depth = 1;
        stack[0] = root;
        while depth > 0 {
            depth -= 1;
            let n = stack[depth];
            if table.node_delay(n) == 0
                || tree.nodes[..tree.node_count].contains(&n)
                || tree.leaves[..tree.leaf_count].contains(&n)
            {
                // A leaf of delay 0, or a node met before (shared inside).
                continue;
            }
            // The nodes kept here: all but the swept leaves.
            let keep = |tree: &mut Tree| {
                *tree.nodes.get_mut(tree.node_count)? = n;
                tree.node_count += 1;
                Some(())
            };
            let op = table.node(n);
            match op {
                Op::And { x, y } | Op::Or { x, y } => {
                    keep(&mut tree)?;
                    *stack.get_mut(depth)? = x;
                    *stack.get_mut(depth + 1)? = y;
                    depth += 2;
                }
                Op::Not { x } | Op::Delay { x, .. } => {
                    keep(&mut tree)?;
                    *stack.get_mut(depth)? = x;
                    depth += 1;
                }
                Op::Eventually { x, .. } | Op::Always { x, .. } if table.node_delay(x) == 0 => {
                    keep(&mut tree)?;
                    *tree.leaves.get_mut(tree.leaf_count)? = n;
                    tree.leaf_count += 1;
                }
                // Windows over open operands, until, past windows over open
                // operands: *swept* leaves, whose open bounds (and flags) the
                // window sweep keeps in their rings. Not kept here.
                Op::Eventually { .. }
                | Op::Always { .. }
                | Op::Until { .. }
                | Op::Since { .. }
                | Op::Once { .. }
                | Op::Historically { .. }
                | Op::OnceUnbounded { .. }
                | Op::HistoricallyUnbounded { .. }
                | Op::SinceUnbounded { .. } => {
                    *tree.leaves.get_mut(tree.leaf_count)? = n;
                    tree.leaf_count += 1;
                    tree.swept += 1;
                }
                // Of delay 0, met above.
                Op::Input { .. } | Op::Dist { .. } | Op::Const { .. } | Op::Cmp { .. } => return None,
            }
        }
        // Windows first, swept leaves after them (the state's order).
        let leaves = tree.leaves;
        let in_order = [false, true].into_iter().flat_map(|swept| {
            leaves[..tree.leaf_count].iter().copied().filter(move |&n| Tree::is_swept(table, n) == swept)
        });
        for (slot, n) in tree.leaves.iter_mut().zip(in_order) {
            *slot = n;
        }
        Some(tree)
    }

    /// Whether leaf `n` is swept: all but `F` and `G` over operands of delay 0.
    fn is_swept(table: &MonitorTable<'_>, n: NodeId) -> bool {
        !matches!(table.node(n), Op::Eventually { x, .. } | Op::Always { x, .. } if table.node_delay(x) == 0)
    }

    /// Leaves whose open bounds the window sweep keeps (windows over open
    /// operands, until, past windows): their delays a frame, not constant time.
    pub(crate) fn swept_leaves(&self) -> usize {
        self.swept
    }

    /// Its windows over operands of delay 0, in the state's order.
    pub(super) fn windows(&self) -> &[NodeId] {
        self.leaves.get(..self.leaf_count - self.swept).unwrap_or(&[])
    }

    /// Its swept leaves, in the state's order (after the windows).
    pub(super) fn swept(&self) -> &[NodeId] {
        self.leaves.get(self.leaf_count - self.swept..self.leaf_count).unwrap_or(&[])
    }
}

/// Which of a node's bounds a walk needs.
#[derive(Clone, Copy)]
struct Need {
    lo: bool,
    hi: bool,
}

impl Need {
    const BOTH: Need = Need { lo: true, hi: true };
}

/// A time's sign as far as the frames seen tell: `lo > 0`, `hi < 0` (also
/// an implicit combination's, [`super::closed_combination`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct Sign {
    pub(super) holds: bool,
    pub(super) fails: bool,
}

impl Sign {
    /// Both signs: a set of signs that leaves either possible.
    pub(super) const BOTH: Sign = Sign { holds: true, fails: true };
    pub(super) const NONE: Sign = Sign { holds: false, fails: false };

    pub(super) fn decided(self) -> bool {
        self.holds || self.fails
    }
    /// `∧`'s sign from its operands' (`min` is monotone).
    pub(super) fn and(self, other: Sign) -> Sign {
        Sign { holds: self.holds && other.holds, fails: self.fails || other.fails }
    }
    /// `∨`'s.
    pub(super) fn or(self, other: Sign) -> Sign {
        Sign { holds: self.holds || other.holds, fails: self.fails && other.fails }
    }
    /// `¬`'s.
    pub(super) fn not(self) -> Sign {
        Sign { holds: self.fails, fails: self.holds }
    }
    /// Both sets of signs together (of a step reached twice).
    pub(super) fn union(self, other: Sign) -> Sign {
        Sign { holds: self.holds || other.holds, fails: self.fails || other.fails }
    }
    /// Whether a final value `v`'s sign is one of these (0 is neither: it
    /// decides nothing).
    pub(super) fn has_sign_of(self, v: f32) -> bool {
        (self.holds && v > 0.0) || (self.fails && v < 0.0)
    }
    /// An open `F`/`G` window's (over an operand of delay 0): an `F` holds
    /// with a hit `inside` its seen part and fails only by its range end
    /// below 0; a `G` fails with a miss inside and holds only by its range
    /// end above 0.
    #[inline(always)]
    pub(super) fn open_window(eventually: bool, inside: bool, range_end: f32) -> Sign {
        if eventually {
            Sign { holds: inside, fails: range_end < 0.0 }
        } else {
            Sign { holds: range_end > 0.0, fails: inside }
        }
    }
    /// Of bounds `[lo, hi]`.
    pub(super) fn of(lo: f32, hi: f32) -> Sign {
        Sign { holds: lo > 0.0, fails: hi < 0.0 }
    }
}

/// A combination's window `w` (its words) at frame `f`, its operand's
/// newest value `v`: this frame's run and the last position moved on.
#[inline(always)]
pub(super) fn leaf_tick(w: &mut [u32; LEAF_WORDS], v: f32, f: u64) {
    let long = |w: &[u32; LEAF_WORDS], k: usize| u64::from(w[k]) | (u64::from(w[k + 1]) << 32);
    // The newest value decides the window's open times after the last one
    // of its sign (see `closed`): `x > 0` for `F`, `x < 0` for `G`.
    let decides = if w[L_SHAPE] == Shape::Eventually as u32 { v > 0.0 } else { v < 0.0 };
    // Selects and a mask, not branches: the sign is the data's.
    let last = long(w, L_LAST);
    let (_, run_first, run_len) =
        super::closed::run_after(decides, last, u64::from(w[L_WINDOW_LO]), u64::from(w[L_DELAY]), f);
    let last = super::closed::last_moved(last, decides, f);
    let split = |v: u64| [v as u32, (v >> 32) as u32];
    w[L_RUN_FIRST..L_RUN_FIRST + 2].copy_from_slice(&split(run_first));
    w[L_RUN_LEN..L_RUN_LEN + 2].copy_from_slice(&split(run_len));
    w[L_LAST..L_LAST + 2].copy_from_slice(&split(last));
}

impl<'t> Monitor<'t, '_> {
    /// Writes a combination's state at `base` (its words zeroed) and marks
    /// its nodes as kept here.
    pub(super) fn init_tree(
        &mut self,
        s: usize,
        base: usize,
        root: NodeId,
        delay: u32,
        mark: &mut impl FnMut(&mut Self, NodeId),
    ) {
        let table = self.plan.table;
        let Some(tree) = Tree::of(&table, root) else { return };
        for &n in &tree.nodes[..tree.node_count] {
            mark(self, n);
        }
        let put = |m: &mut Self, at: usize, v: u32| {
            if let Some(w) = m.state.get_mut(base + at) {
                *w = v;
            }
        };
        put(self, KIND, ClosedKind::Tree.word());
        put(self, ROOT, root.0);
        put(self, LEAF_COUNT, (tree.leaf_count - tree.swept) as u32);
        put(self, SWEPT_COUNT, tree.swept as u32);
        put(self, DELAY, delay);
        for (i, &n) in tree.leaves[..tree.leaf_count].iter().enumerate() {
            let at = LEAVES + i * LEAF_WORDS;
            // `Tree::of` puts the windows over operands of delay 0 first; any
            // other leaf is swept.
            let window = super::closed::Window::of(table.node(n)).filter(|_| !Tree::is_swept(&table, n));
            let Some(super::closed::Window { shape, psi: x, window, .. }) = window else {
                put(self, at + L_NODE, n.0);
                put(self, at + L_DELAY, table.node_delay(n));
                continue;
            };
            put(self, at + L_NODE, n.0);
            put(self, at + L_SHAPE, shape as u32);
            put(self, at + L_X, x.0);
            put(self, at + L_WINDOW_LO, window.lo);
            put(self, at + L_DELAY, table.node_delay(n));
        }
        // Two windows under one `∧` or `∨`: a pair ([`super::closed_pair`]).
        self.init_pair(s, base, root);
    }

    fn tree_root(&self, base: usize) -> Option<(NodeId, u64)> {
        Some((NodeId(*self.state.get(base + ROOT)?), u64::from(*self.state.get(base + DELAY)?)))
    }

    /// A combination's frame `f`: each window's run and last position, and
    /// the newest time's flag cleared in the root's ring.
    pub(super) fn tree_tick(&mut self, base: usize, f: u64) {
        let count = self.state.get(base + LEAF_COUNT).map_or(0, |&c| (c as usize).min(MAX_LEAVES));
        for i in 0..count {
            let at = base + LEAVES + i * LEAF_WORDS;
            let Some(&x) = self.state.get(at + L_X) else { continue };
            let v = f32::from_bits(self.state.get(x as usize).copied().unwrap_or(0));
            if let Some(w) = self.state.get_mut(at..at + LEAF_WORDS).and_then(|w| w.try_into().ok()) {
                leaf_tick(w, v, f);
            }
        }
        let Some((root, _)) = self.tree_root(base) else { return };
        let at = self.rings().cursor(root, f).slot(f) + FLAGS;
        if let Some(flags) = self.state.get_mut(at) {
            *flags = 0;
        }
    }

    /// The next early verdict of combination `s` (state at `base`) from time
    /// `first + offset` on, and the offset to go on from (out of line: a
    /// single window's verdicts do not pay for its frame).
    #[inline(never)]
    pub(super) fn tree_verdict(&mut self, s: usize, base: usize, offset: u64) -> Option<(super::Verdict, u64)> {
        let f = self.tick.checked_sub(1)?;
        if self.tree_walk.spec != s {
            let (root, _) = self.plan.table.spec_slot(SpecId(s as u32));
            self.tree_walk = TreeWalk::of(&self.plan.table, s, root)?;
        }
        let w = Walk { plan: &self.tree_walk, base };
        let root = w.plan.step(w.plan.root);
        let first = (f + 1).saturating_sub(w.plan.delay);
        let mut t = first + offset;
        loop {
            t = self.next_candidate(w, t, f)?;
            let flags = self.slot_word(root, t) + FLAGS;
            let decided = self.state.get(flags).is_some_and(|w| w & DECIDED != 0);
            if !decided && self.tree_sign(w, t, f).decided() {
                let (lo, hi, witness) = if self.witnesses {
                    let (l, h) = self.tree_bounds::<Witnessed>(w, w.plan.root, t, f);
                    (l.rho, h.rho, Some(if h.rho < 0.0 { h.witness } else { l.witness }))
                } else {
                    let (l, h) = self.tree_bounds_plain(w, w.plan.root, t, f, Need::BOTH);
                    (l, h, None)
                };
                if let Some(w) = self.state.get_mut(flags) {
                    *w |= DECIDED;
                }
                let v = super::Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness };
                return Some((v, t + 1 - first));
            }
            t += 1;
        }
    }

    /// The first word of `step`'s ring slot for time `t`.
    #[inline]
    fn slot_word(&self, step: Step, t: u64) -> usize {
        self.ring_slot_word(step.ring, step.cap, t)
    }

    /// The first word of the slot for time `t` of the ring at offset `ring`
    /// (in the early state) with `cap` slots.
    #[inline(always)]
    pub(super) fn ring_slot_word(&self, ring: u32, cap: u32, t: u64) -> usize {
        let cap = u64::from(cap).max(1);
        self.plan.table.state_words() + ring as usize + (t % cap) as usize * SLOT_WORDS as usize
    }

    /// `step`'s bounds at `t` in its ring: its final value, or a swept
    /// leaf's open bounds.
    #[inline]
    fn step_bounds<B: Bound>(&self, step: Step, t: u64, f: u64) -> (B, B) {
        if B::PLAIN {
            // Plain bounds: the slot's two words, without a cursor.
            let at = self.slot_word(step, t);
            let (lo, hi) = match self.state.get(at..at + 2) {
                Some(&[lo, hi]) => (f32::from_bits(lo), f32::from_bits(hi)),
                _ => (0.0, 0.0),
            };
            (B::unseen(lo), B::unseen(hi))
        } else {
            let rings = self.rings();
            B::read(&rings, &rings.cursor_at(step.ring as usize, u64::from(step.cap), f), t)
        }
    }

    /// The `u64` at word `k` of window `i`'s state.
    #[inline]
    fn leaf_word(&self, w: Walk<'_>, i: usize, k: usize) -> u64 {
        self.closed_word(w.base + LEAVES + i * LEAF_WORDS + k)
    }

    /// The first candidate time `≥ t` (and `≤ f`): in a window's run, a
    /// swept leaf's open time newly decided (flagged new in its ring), a
    /// leaf's newly final time, or `f`.
    #[inline]
    fn next_candidate(&self, w: Walk<'_>, t: u64, f: u64) -> Option<u64> {
        if t > f {
            return None;
        }
        let mut next = f;
        for (i, leaf) in w.plan.windows().iter().enumerate() {
            // Only the turns of its sign that may decide the root
            // ([`TreeWalk::window_need`]): a run turns an `F` to `holds`, a
            // `G` to `fails`; its time final now to its value's sign.
            let (need, node) = w.plan.window_need(i);
            if if leaf.eventually() { need.holds } else { need.fails } {
                let (run_first, run_len) = (self.leaf_word(w, i, L_RUN_FIRST), self.leaf_word(w, i, L_RUN_LEN));
                if run_len > 0 && t < run_first + run_len {
                    next = next.min(t.max(run_first));
                }
            }
            if let Some(done) = f.checked_sub(leaf.delay)
                && done >= t
                && need.has_sign_of(<f32 as Bound>::current(self, node))
            {
                next = next.min(done);
            }
        }
        if !w.plan.swept().is_empty() {
            next = self.next_swept_candidate(w, t, next, f);
        }
        Some(next)
    }

    /// [`Monitor::next_candidate`] of the swept leaves: the first time in
    /// `[t, next)` one of them flagged new, or became final at; else `next`
    /// (out of line: combinations of windows alone do not pay for it).
    #[inline(never)]
    fn next_swept_candidate(&self, w: Walk<'_>, t: u64, mut next: u64, f: u64) -> u64 {
        for leaf in w.plan.swept() {
            if let Some(done) = f.checked_sub(leaf.delay)
                && done >= t
            {
                next = next.min(done);
            }
            // Its open times from `t` on, up to the best found so far.
            let from = t.max((f + 1).saturating_sub(leaf.delay));
            if from < next {
                next = self.first_new(leaf.node, from, next, f);
            }
        }
        next
    }

    /// The first time in `[from, to)` flagged new in node `n`'s ring after
    /// frame `f` (an open time of a swept leaf newly decided), else `to`.
    #[inline(never)]
    fn first_new(&self, n: NodeId, from: u64, to: u64, f: u64) -> u64 {
        let ring = self.rings().cursor(n, f);
        let mut slot = ring.index(from);
        for k in from..to {
            if self.state.get(ring.slot_at(slot) + FLAGS).is_some_and(|w| w & NEW != 0) {
                return k;
            }
            slot = ring.next(slot);
        }
        to
    }

    /// The combination's sign at time `t` after frame `f`, from its leaves':
    /// every step's in turn (children before parents), without recursion — a
    /// final step's children are looked at too, for a loop without calls.
    fn tree_sign(&self, w: Walk<'_>, t: u64, f: u64) -> Sign {
        let mut signs = [Sign::default(); MAX_STEPS];
        let sign = |signs: &[Sign; MAX_STEPS], i: u8| signs.get(usize::from(i)).copied().unwrap_or_default();
        for (i, &step) in w.plan.steps().iter().enumerate() {
            let s = if t + u64::from(step.delay) <= f {
                let (v, _) = self.step_bounds::<f32>(step, t, f);
                Sign { holds: v > 0.0, fails: v < 0.0 }
            } else {
                match step.kind {
                    Kind::And(x, y) => sign(&signs, x).and(sign(&signs, y)),
                    Kind::Or(x, y) => sign(&signs, x).or(sign(&signs, y)),
                    Kind::Not(x) => sign(&signs, x).not(),
                    Kind::Window(l) => match w.plan.windows().get(usize::from(l)) {
                        // The last position of the deciding sign inside the seen part `[t + a, f]`.
                        Some(leaf) => {
                            let inside = self.leaf_word(w, l.into(), L_LAST) > t + leaf.window_lo;
                            Sign::open_window(leaf.eventually(), inside, leaf.range_end)
                        }
                        None => Sign::default(),
                    },
                    // A node with open times: its bounds as the sweep keeps them.
                    Kind::Swept => {
                        let (lo, hi) = self.step_bounds::<f32>(step, t, f);
                        Sign::of(lo, hi)
                    }
                    // Of delay 0: final above.
                    Kind::Final => Sign::default(),
                }
            };
            if let Some(slot) = signs.get_mut(i) {
                *slot = s;
            }
        }
        sign(&signs, w.plan.root as u8)
    }

    /// Whether window `l` of `w` has time `t` in this frame's run (then the
    /// newest value, the only one of its sign in its seen part, is its fold).
    #[inline]
    fn in_run(&self, w: Walk<'_>, l: usize, t: u64) -> bool {
        let (run_first, run_len) = (self.leaf_word(w, l, L_RUN_FIRST), self.leaf_word(w, l, L_RUN_LEN));
        t >= run_first && t - run_first < run_len
    }

    /// Step `i`'s bounds at time `t` after frame `f` (the window sweep's), with
    /// witnesses (plain bounds take [`Monitor::tree_bounds_plain`]: verdicts
    /// and queries alike).
    fn tree_bounds<B: Bound>(&self, w: Walk<'_>, i: usize, t: u64, f: u64) -> (B, B) {
        let step = w.plan.step(i);
        if t + u64::from(step.delay) <= f {
            return self.step_bounds::<B>(step, t, f);
        }
        match step.kind {
            Kind::And(x, y) => {
                let ((a, b), (c, d)) =
                    (self.tree_bounds::<B>(w, x.into(), t, f), self.tree_bounds::<B>(w, y.into(), t, f));
                (a.min(c), b.min(d))
            }
            Kind::Or(x, y) => {
                let ((a, b), (c, d)) =
                    (self.tree_bounds::<B>(w, x.into(), t, f), self.tree_bounds::<B>(w, y.into(), t, f));
                (a.max(c), b.max(d))
            }
            Kind::Not(x) => {
                let (a, b) = self.tree_bounds::<B>(w, x.into(), t, f);
                (b.negated(), a.negated())
            }
            Kind::Window(l) => {
                let Some(&leaf) = w.plan.windows().get(usize::from(l)) else { return (B::BOTTOM, B::TOP) };
                if self.in_run(w, l.into(), t) {
                    let v = B::current(self, leaf.psi);
                    leaf.shape.with_unseen(v, v, B::TOP, leaf.range_end)
                } else {
                    // Any other open window: its seen part folded, O(b − a).
                    self.closed_fold::<B>(leaf, t, f)
                }
            }
            Kind::Swept => self.step_bounds::<B>(step, t, f),
            Kind::Final => (B::BOTTOM, B::TOP),
        }
    }

    /// [`Monitor::tree_bounds`] over plain bounds, computing only the
    /// bounds `need` asks for (the others are placeholders): `min(x, −∞)` is
    /// `−∞` and `max(x, +∞)` is `+∞` for every bound (none is NaN), so an
    /// operand's bound beside an infinite one is not needed, and an open
    /// window's bound that its range end makes infinite needs no fold. In
    /// `F[0,20] p ∧ G[0,50] q` over unbounded inputs, `G`'s `lo` is `−∞` and
    /// `F`'s `hi` `+∞` while they are open: no verdict folds `F`'s window.
    /// The same bits as [`Monitor::tree_bounds`] in every needed bound.
    fn tree_bounds_plain(&self, w: Walk<'_>, i: usize, t: u64, f: u64, need: Need) -> (f32, f32) {
        let unknown = (BOTTOM, TOP);
        let step = w.plan.step(i);
        if t + u64::from(step.delay) <= f {
            return self.step_bounds::<f32>(step, t, f);
        }
        match step.kind {
            Kind::And(x, y) => {
                let (c, d) = self.tree_bounds_plain(w, y.into(), t, f, need);
                let need_x = Need { lo: need.lo && c != BOTTOM, hi: need.hi && d != BOTTOM };
                let (a, b) = self.tree_bounds_plain(w, x.into(), t, f, need_x);
                (and(a, c), and(b, d))
            }
            Kind::Or(x, y) => {
                let (c, d) = self.tree_bounds_plain(w, y.into(), t, f, need);
                let need_x = Need { lo: need.lo && c != TOP, hi: need.hi && d != TOP };
                let (a, b) = self.tree_bounds_plain(w, x.into(), t, f, need_x);
                (or(a, c), or(b, d))
            }
            Kind::Not(x) => {
                let (a, b) = self.tree_bounds_plain(w, x.into(), t, f, Need { lo: need.hi, hi: need.lo });
                (not(b), not(a))
            }
            Kind::Window(l) => {
                let Some(&leaf) = w.plan.windows().get(usize::from(l)) else { return unknown };
                self.open_window_bounds(leaf, self.in_run(w, l.into(), t), t, f, need.lo, need.hi)
            }
            Kind::Swept => self.step_bounds::<f32>(step, t, f),
            Kind::Final => unknown,
        }
    }

    /// An open window's plain bounds at `t` after frame `f` (`leaf`, a
    /// window over an operand of delay 0; `in_run`: `t` is in its run of
    /// this frame), those asked for (`need_lo`, `need_hi`), placeholders for
    /// the others. In its run the newest value is the fold. Otherwise the
    /// fold is `lo` and `hi` both, O(b − a), but the unseen frames make `F`'s
    /// `hi` `+∞` (`G`'s `lo` `−∞`) if the range end is: then no fold.
    #[inline(always)]
    pub(super) fn open_window_bounds(
        &self,
        leaf: super::closed::Root,
        in_run: bool,
        t: u64,
        f: u64,
        need_lo: bool,
        need_hi: bool,
    ) -> (f32, f32) {
        if in_run {
            let v = <f32 as Bound>::current(self, leaf.psi);
            return leaf.shape.with_unseen(v, v, TOP, leaf.range_end);
        }
        let folded = if leaf.eventually() {
            need_lo || (need_hi && leaf.range_end != TOP)
        } else {
            need_hi || (need_lo && leaf.range_end != BOTTOM)
        };
        if folded { self.closed_fold::<f32>(leaf, t, f) } else { (BOTTOM, TOP) }
    }

    /// Bounds of combination `s` (state at `base`) at open time `t`.
    pub(super) fn tree_interval(&self, s: usize, base: usize, t: u64, f: u64) -> Option<(f32, f32)> {
        // The kept walk if it is this spec's, else one built for the query.
        let built;
        let plan = if self.tree_walk.spec == s {
            &self.tree_walk
        } else {
            let (root, _) = self.plan.table.spec_slot(SpecId(s as u32));
            built = TreeWalk::of(&self.plan.table, s, root)?;
            &built
        };
        let w = Walk { plan, base };
        Some(self.tree_bounds_plain(w, plan.root, t, f, Need::BOTH))
    }
}

/// A combination's walk and where its state starts: what each walk passes down.
#[derive(Clone, Copy)]
struct Walk<'w> {
    plan: &'w TreeWalk,
    base: usize,
}
