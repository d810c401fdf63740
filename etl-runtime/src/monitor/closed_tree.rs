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

use super::Monitor;
use super::closed::{DELAY, Root, SHAPE, Shape, TREE};
use super::early::{Bound, DECIDED, FLAGS, NEW};
use crate::MonitorTable;
use crate::robustness::{BOTTOM, TOP, and, not, or};
use crate::table::{NodeId, NodeRecord, Op, Opcode, SpecId};
use crate::witness::Witnessed;

/// Windows a closed combination may have, and nodes (its `∧`, `∨`, `¬`,
/// delay lines and windows; not its leaves of delay 0).
pub(crate) const MAX_LEAVES: usize = 4;
pub(crate) const MAX_NODES: usize = 16;

/// A combination's state: [`TREE`] at [`SHAPE`], its root, how
/// many windows, its delay at [`DELAY`]; then each window's.
const ROOT: usize = 1;
const LEAF_COUNT: usize = 2;
/// How many swept leaves, whose slots follow the windows' (their node and
/// delay words only).
const SWEPT_COUNT: usize = 3;
const LEAVES: usize = 6;
/// A window's words: its node, shape, operand, first window offset, delay,
/// the range end its unseen frames take (`F`: `range(x).hi`, `G`:
/// `range(x).lo`), the last position (plus one) whose value decides it (`F`:
/// `x > 0`, `G`: `x < 0`), and this frame's run (first time, length).
const LEAF_WORDS: usize = 12;
const L_NODE: usize = 0;
const L_SHAPE: usize = 1;
const L_X: usize = 2;
const L_WINDOW_LO: usize = 3;
const L_DELAY: usize = 4;
const L_RANGE_END: usize = 5;
const L_LAST: usize = 6;
const L_RUN_FIRST: usize = 8;
const L_RUN_LEN: usize = 10;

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
}

/// A window of a combination, from its words.
#[derive(Clone, Copy)]
struct Leaf {
    eventually: bool,
    x: NodeId,
    window_lo: u64,
    delay: u64,
    range_end: f32,
    last: u64,
    run_first: u64,
    run_len: u64,
}

impl Leaf {
    /// As a closed window of its own (for its bounds).
    fn as_window(self) -> Root {
        let shape = if self.eventually { Shape::Eventually } else { Shape::Always };
        Root {
            shape,
            psi: self.x,
            phi: self.x,
            window_lo: self.window_lo,
            delay: self.delay,
            range_end: self.range_end,
        }
    }

    fn of(w: &[u32]) -> Option<Leaf> {
        let long = |at: usize| Some(u64::from(*w.get(at)?) | (u64::from(*w.get(at + 1)?) << 32));
        Some(Leaf {
            eventually: *w.get(L_SHAPE)? == Shape::Eventually as u32,
            x: NodeId(*w.get(L_X)?),
            window_lo: u64::from(*w.get(L_WINDOW_LO)?),
            delay: u64::from(*w.get(L_DELAY)?),
            range_end: f32::from_bits(*w.get(L_RANGE_END)?),
            last: long(L_LAST)?,
            run_first: long(L_RUN_FIRST)?,
            run_len: long(L_RUN_LEN)?,
        })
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

/// What the walks over a combination's nodes look up at each node, found
/// once for a verdict call (which checks several candidate times): the
/// table's node records, its root and delay, and which nodes its windows
/// are (a window's other words are read from its state when met).
struct View<'r> {
    records: &'r [[u32; crate::table::NODE_WORDS]],
    root: NodeId,
    delay: u64,
    /// The combination's first state word.
    base: usize,
    windows: [NodeId; MAX_LEAVES],
    window_count: usize,
    swept: usize,
}

impl View<'_> {
    /// The first state word of window `i`.
    fn leaf_at(&self, i: usize) -> usize {
        self.base + LEAVES + i * LEAF_WORDS
    }

    /// Node `n` through delay lines, and its record.
    #[inline]
    fn record(&self, mut n: NodeId) -> Option<(NodeId, NodeRecord<'_>)> {
        // A delay line's operand comes before it: at most one step per node.
        for _ in 0..self.records.len() {
            let r = NodeRecord::new(self.records.get(n.index())?);
            if !r.is_delay() {
                return Some((n, r));
            }
            n = r.x();
        }
        None
    }
}

// Opcode words the sign and bound walks compare with (a record's opcode
// word compared, not decoded: the walks run for every candidate time).
const AND: u32 = Opcode::And.word();
const OR: u32 = Opcode::Or.word();
const NOT: u32 = Opcode::Not.word();

/// A time's sign as far as the frames seen tell: `lo > 0`, `hi < 0` (also
/// an implicit combination's, [`super::closed_combination`]).
#[derive(Clone, Copy, Default)]
pub(super) struct Sign {
    pub(super) holds: bool,
    pub(super) fails: bool,
}

impl Sign {
    pub(super) fn decided(self) -> bool {
        self.holds || self.fails
    }
    /// Of bounds `[lo, hi]`.
    pub(super) fn of(lo: f32, hi: f32) -> Sign {
        Sign { holds: lo > 0.0, fails: hi < 0.0 }
    }
}

impl<'t> Monitor<'t, '_> {
    /// Writes a combination's state at `base` (its words zeroed) and marks
    /// its nodes as kept here.
    pub(super) fn init_tree(
        &mut self,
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
        put(self, SHAPE, TREE);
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
            put(self, at + L_RANGE_END, shape.range_end(&table, x).to_bits());
        }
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
            let Some(leaf) = self.state.get(at..at + LEAF_WORDS).and_then(Leaf::of) else { continue };
            let v = f32::from_bits(self.state.get(leaf.x.index()).copied().unwrap_or(0));
            // The newest value decides the window's open times after the
            // last one of its sign (see `closed`): `x > 0` for `F`, `x < 0` for `G`.
            let decides = if leaf.eventually { v > 0.0 } else { v < 0.0 };
            let first = (f + 1).saturating_sub(leaf.delay);
            let from = (first + leaf.window_lo).max(leaf.last);
            let (run_first, run_len) =
                if decides && from <= f { (from - leaf.window_lo, f - from + 1) } else { (0, 0) };
            let split = |v: u64| [v as u32, (v >> 32) as u32];
            if let Some(w) = self.state.get_mut(at..at + LEAF_WORDS) {
                w[L_RUN_FIRST..L_RUN_FIRST + 2].copy_from_slice(&split(run_first));
                w[L_RUN_LEN..L_RUN_LEN + 2].copy_from_slice(&split(run_len));
                if decides {
                    w[L_LAST..L_LAST + 2].copy_from_slice(&split(f + 1));
                }
            }
        }
        let Some((root, _)) = self.tree_root(base) else { return };
        let at = self.rings().cursor(root, f).slot(f) + FLAGS;
        if let Some(flags) = self.state.get_mut(at) {
            *flags = 0;
        }
    }

    /// The combination at `base`, as the walks look it up.
    #[inline]
    fn tree_view(&self, base: usize) -> Option<View<'t>> {
        let (root, delay) = self.tree_root(base)?;
        let word = |at: usize| self.state.get(base + at).map_or(0, |&c| c as usize);
        let window_count = word(LEAF_COUNT).min(MAX_LEAVES);
        let mut windows = [NodeId(u32::MAX); MAX_LEAVES];
        for (i, n) in windows.iter_mut().enumerate().take(window_count) {
            *n = NodeId(word(LEAVES + i * LEAF_WORDS + L_NODE) as u32);
        }
        let swept = word(SWEPT_COUNT).min(MAX_LEAVES - window_count);
        Some(View { records: self.plan.table.node_records(), root, delay, base, windows, window_count, swept })
    }

    /// Window `n` of `view`, if `n` is one of its windows.
    #[inline]
    fn view_leaf(&self, view: &View<'_>, n: NodeId) -> Option<Leaf> {
        let i = view.windows.iter().take(view.window_count).position(|&w| w == n)?;
        let at = view.leaf_at(i);
        Leaf::of(self.state.get(at..at + LEAF_WORDS)?)
    }

    /// The next early verdict of combination `s` (state at `base`) from time
    /// `first + offset` on, and the offset to go on from (out of line: a
    /// single window's verdicts do not pay for its frame).
    #[inline(never)]
    pub(super) fn tree_verdict(&mut self, s: usize, base: usize, offset: u64) -> Option<(super::Verdict, u64)> {
        let f = self.tick.checked_sub(1)?;
        let view = self.tree_view(base)?;
        let first = (f + 1).saturating_sub(view.delay);
        let flags_of = self.rings().cursor(view.root, f);
        let mut t = first + offset;
        loop {
            t = self.next_candidate(&view, t, f)?;
            let flags = flags_of.slot(t) + FLAGS;
            let decided = self.state.get(flags).is_some_and(|w| w & DECIDED != 0);
            if !decided && self.tree_sign(&view, view.root, t, f).decided() {
                if let Some(w) = self.state.get_mut(flags) {
                    *w |= DECIDED;
                }
                let (lo, hi, witness) = if self.witnesses {
                    let (l, h) = self.tree_bounds::<Witnessed>(&view, view.root, t, f);
                    (l.rho, h.rho, Some(if h.rho < 0.0 { h.witness } else { l.witness }))
                } else {
                    let (l, h) = self.tree_bounds_plain(&view, view.root, t, f, Need::BOTH);
                    (l, h, None)
                };
                let v = super::Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness };
                return Some((v, t + 1 - first));
            }
            t += 1;
        }
    }

    /// The first candidate time `≥ t` (and `≤ f`): in a window's run, a
    /// swept leaf's open time newly decided (flagged new in its ring), a
    /// leaf's newly final time, or `f`.
    #[inline]
    fn next_candidate(&self, view: &View<'_>, t: u64, f: u64) -> Option<u64> {
        if t > f {
            return None;
        }
        let mut next = f;
        for i in 0..view.window_count {
            let at = view.leaf_at(i);
            let Some(w) = self.state.get(at..at + LEAF_WORDS) else { continue };
            let long = |k: usize| u64::from(w[k]) | (u64::from(w[k + 1]) << 32);
            let (run_first, run_len, delay) = (long(L_RUN_FIRST), long(L_RUN_LEN), u64::from(w[L_DELAY]));
            if run_len > 0 && t < run_first + run_len {
                next = next.min(t.max(run_first));
            }
            if let Some(done) = f.checked_sub(delay)
                && done >= t
            {
                next = next.min(done);
            }
        }
        if view.swept > 0 {
            next = self.next_swept_candidate(view, t, next, f);
        }
        Some(next)
    }

    /// [`Monitor::next_candidate`] of the swept leaves: the first time in
    /// `[t, next)` one of them flagged new, or became final at; else `next`
    /// (out of line: combinations of windows alone do not pay for it).
    #[inline(never)]
    fn next_swept_candidate(&self, view: &View<'_>, t: u64, mut next: u64, f: u64) -> u64 {
        for i in view.window_count..view.window_count + view.swept {
            let at = view.leaf_at(i);
            let word = |k: usize| self.state.get(at + k).copied().unwrap_or(0);
            let (node, delay) = (NodeId(word(L_NODE)), u64::from(word(L_DELAY)));
            if let Some(done) = f.checked_sub(delay)
                && done >= t
            {
                next = next.min(done);
            }
            // Its open times from `t` on, up to the best found so far.
            let from = t.max((f + 1).saturating_sub(delay));
            if from < next {
                next = self.first_new(node, from, next, f);
            }
        }
        next
    }

    /// A swept leaf `n`'s bounds at `t` after frame `f`, as the window sweep
    /// keeps them in its ring (out of line: the walks of combinations
    /// without swept leaves stay small).
    #[inline(never)]
    fn swept_bounds<B: Bound>(&self, n: NodeId, t: u64, f: u64) -> (B, B) {
        let rings = self.rings();
        B::read(&rings, &rings.cursor(n, f), t)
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

    /// Node `n`'s bounds at `t` if they are final after frame `f` (from its ring).
    #[inline]
    fn tree_final<B: Bound>(&self, r: NodeRecord<'_>, t: u64, f: u64) -> Option<(B, B)> {
        (t + u64::from(r.delay()) <= f).then(|| {
            let rings = self.rings();
            B::read(&rings, &rings.cursor_at(r.ring_offset(), r.ring_capacity() as u64, f), t)
        })
    }

    /// Node `n`'s sign at time `t` after frame `f`, from its leaves'.
    fn tree_sign(&self, view: &View<'_>, n: NodeId, t: u64, f: u64) -> Sign {
        let unknown = Sign { holds: false, fails: false };
        let Some((n, r)) = view.record(n) else { return unknown };
        if let Some((v, _)) = self.tree_final::<f32>(r, t, f) {
            return Sign { holds: v > 0.0, fails: v < 0.0 };
        }
        match r.opcode_word() {
            AND => {
                let (a, b) = (self.tree_sign(view, r.x(), t, f), self.tree_sign(view, r.y(), t, f));
                Sign { holds: a.holds && b.holds, fails: a.fails || b.fails }
            }
            OR => {
                let (a, b) = (self.tree_sign(view, r.x(), t, f), self.tree_sign(view, r.y(), t, f));
                Sign { holds: a.holds || b.holds, fails: a.fails && b.fails }
            }
            NOT => {
                let a = self.tree_sign(view, r.x(), t, f);
                Sign { holds: a.fails, fails: a.holds }
            }
            _ => match self.view_leaf(view, n) {
                // The last position of the deciding sign inside the seen part `[t + a, f]`.
                Some(leaf) => {
                    let inside = leaf.last > t + leaf.window_lo;
                    if leaf.eventually {
                        Sign { holds: inside, fails: leaf.range_end < 0.0 }
                    } else {
                        Sign { holds: leaf.range_end > 0.0, fails: inside }
                    }
                }
                // A swept leaf (a node with open times, not a window over an
                // operand of delay 0): its bounds as the sweep keeps them.
                None => {
                    let (lo, hi) = self.swept_bounds::<f32>(n, t, f);
                    Sign { holds: lo > 0.0, fails: hi < 0.0 }
                }
            },
        }
    }

    /// Node `n`'s bounds at time `t` after frame `f` (the window sweep's), with
    /// witnesses (plain bounds take [`Monitor::tree_bounds_plain`]: verdicts
    /// and queries alike).
    fn tree_bounds<B: Bound>(&self, view: &View<'_>, n: NodeId, t: u64, f: u64) -> (B, B) {
        let unknown = (B::BOTTOM, B::TOP);
        let Some((n, r)) = view.record(n) else { return unknown };
        if let Some(bounds) = self.tree_final::<B>(r, t, f) {
            return bounds;
        }
        match r.opcode_word() {
            AND => {
                let ((a, b), (c, d)) =
                    (self.tree_bounds::<B>(view, r.x(), t, f), self.tree_bounds::<B>(view, r.y(), t, f));
                (a.min(c), b.min(d))
            }
            OR => {
                let ((a, b), (c, d)) =
                    (self.tree_bounds::<B>(view, r.x(), t, f), self.tree_bounds::<B>(view, r.y(), t, f));
                (a.max(c), b.max(d))
            }
            NOT => {
                let (a, b) = self.tree_bounds::<B>(view, r.x(), t, f);
                (b.negated(), a.negated())
            }
            _ => match self.view_leaf(view, n) {
                // An open window in its run of this frame: the newest value is
                // the only one of its sign in the seen part, so it is the fold.
                Some(leaf) if t >= leaf.run_first && t - leaf.run_first < leaf.run_len => {
                    let v = B::current(self, leaf.x);
                    leaf.as_window().shape.with_unseen(v, v, B::TOP, leaf.range_end)
                }
                // Any other open window: its seen part folded, O(b − a).
                Some(leaf) => self.closed_fold::<B>(leaf.as_window(), t, f),
                // A swept leaf.
                None => self.swept_bounds::<B>(n, t, f),
            },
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
    fn tree_bounds_plain(&self, view: &View<'_>, n: NodeId, t: u64, f: u64, need: Need) -> (f32, f32) {
        let unknown = (BOTTOM, TOP);
        let Some((n, r)) = view.record(n) else { return unknown };
        if let Some(bounds) = self.tree_final::<f32>(r, t, f) {
            return bounds;
        }
        match r.opcode_word() {
            AND => {
                let (c, d) = self.tree_bounds_plain(view, r.y(), t, f, need);
                let need_x = Need { lo: need.lo && c != BOTTOM, hi: need.hi && d != BOTTOM };
                let (a, b) = self.tree_bounds_plain(view, r.x(), t, f, need_x);
                (and(a, c), and(b, d))
            }
            OR => {
                let (c, d) = self.tree_bounds_plain(view, r.y(), t, f, need);
                let need_x = Need { lo: need.lo && c != TOP, hi: need.hi && d != TOP };
                let (a, b) = self.tree_bounds_plain(view, r.x(), t, f, need_x);
                (or(a, c), or(b, d))
            }
            NOT => {
                let (a, b) = self.tree_bounds_plain(view, r.x(), t, f, Need { lo: need.hi, hi: need.lo });
                (not(b), not(a))
            }
            _ => match self.view_leaf(view, n) {
                // In its run of this frame: the newest value is the fold.
                Some(leaf) if t >= leaf.run_first && t - leaf.run_first < leaf.run_len => {
                    let v = <f32 as Bound>::current(self, leaf.x);
                    leaf.as_window().shape.with_unseen(v, v, TOP, leaf.range_end)
                }
                // Open: the fold is `lo` and `hi` both, but the unseen frames
                // make `F`'s `hi` `+∞` (`G`'s `lo` `−∞`) if the range end is.
                Some(leaf) => {
                    let folded = if leaf.eventually {
                        need.lo || (need.hi && leaf.range_end != TOP)
                    } else {
                        need.hi || (need.lo && leaf.range_end != BOTTOM)
                    };
                    if folded { self.closed_fold::<f32>(leaf.as_window(), t, f) } else { unknown }
                }
                None => self.swept_bounds::<f32>(n, t, f),
            },
        }
    }

    /// Bounds of combination `s` (state at `base`) at open time `t`.
    pub(super) fn tree_interval(&self, base: usize, t: u64, f: u64) -> Option<(f32, f32)> {
        let view = self.tree_view(base)?;
        Some(self.tree_bounds_plain(&view, view.root, t, f, Need::BOTH))
    }
}
