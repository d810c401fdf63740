//! The *implicit combination* of a window over an open operand: in
//! `G[0,10] (p → F[0,w] q)` the operand `x` is a combination (`∧`, `∨`,
//! `¬`, delay lines) of windows over operands of delay 0 and nodes of delay
//! 0 — read by nothing but the root, and long: the window sweep would
//! rewrite all of its nodes' open times at every frame, O(w). Here `x`
//! keeps no open bounds at all: [`super::closed_nested`] asks this module
//! for what it read from `x`'s ring. (A window alone is
//! [`super::closed_inner`]'s, whose rules for a window's signs and bounds
//! this module applies to each of its windows.)
//!
//! A combination's sign at a time is a function of its leaves' signs (`min`
//! and `max` are monotone, `¬` swaps), and a leaf of delay 0 is final from
//! its frame on. So `x`'s open times newly decided at a frame are among a
//! few *candidates*: each window's range newly meeting (`y(f)` a hit: the
//! `k` with `L_before < k + a ≤ f`), the time each window's value became
//! final, and the newest time — each checked, oldest first, against its sign
//! a frame before. The one final now was decided before if its sign a frame
//! before was. Bounds are needed only by a verdict or a query, at the open
//! times in the root's seen part (at most its window): each from the
//! leaves, a window's `S(j)` from the extrema of `y` ([`super::extrema`]),
//! walked forward with the times — the sweep's combines of the same values,
//! so the same bits. The signs and bounds are a small *program* over the
//! combination's nodes, decoded once at load time into its words.

use super::Monitor;
use super::closed_inner::{EXTREMA, HIT, MISS, range_end, window_bounds, window_words};
use super::closed_tree::Sign;
pub(super) use super::closed_tree::{MAX_LEAVES, MAX_NODES};
use super::early::{Bound, Cursor, DECIDED, FLAGS};
use super::extrema::{self, Extrema};
use crate::MonitorTable;
use crate::table::{NodeId, Op, SpecId};

/// Steps of an implicit combination's program (its nodes — at most a
/// closed combination's [`MAX_NODES`] — but delay lines, and the nodes of
/// delay 0 they read), and of those nodes of delay 0.
const MAX_STEPS: usize = 24;
const MAX_VALUES: usize = 8;

/// An implicit combination's words (after its root's extrema), written once:
/// its program — how many steps, the step of `x`, the steps (one word each:
/// [`Step`]), the nodes of delay 0 it reads — its delay, and its windows'
/// parameters; then each window's words.
const STEP_COUNT: usize = 0;
const ROOT: usize = 1;
const DELAY: usize = 2;
const STEPS: usize = 3;
const VALUE_COUNT: usize = STEPS + MAX_STEPS;
const VALUES: usize = VALUE_COUNT + 1;
const LEAF_COUNT: usize = VALUES + MAX_VALUES;
const LEAVES: usize = LEAF_COUNT + 1;
/// A window's parameters: its node, `y`, where its words are (from the
/// first), `a`, its delay `b`, `F` (bit 0) and whether `y`'s range end
/// decides the other way (bit 1), that range end.
const LEAF_PARAMS: usize = 7;
const HEADER: usize = LEAVES + LEAF_PARAMS * MAX_LEAVES;
// Then each window's words, as an inner window's (`closed_inner::HIT` …).

/// Node `x` (spec root `root`'s operand) if it is an implicit combination:
/// of windows over operands of delay 0 and nodes of delay 0, with no other
/// leaves with open times ([`super::closed_tree`]'s shape), its delay over
/// twice the root's window; none of its nodes read from outside it or
/// another spec's root.
///
/// Why the bound on the delay: the sweep rewrites each of its nodes'
/// `D` open times a frame, while kept implicit it computes its bounds for
/// a verdict only — at the root's seen part's open times, at most the
/// root's window `b − a + 1` — but each from its leaves, about as dear as
/// a node's slot in the sweep, with a fixed cost besides. A frame has at
/// most one verdict amortized (each time is decided once), so the sweep is
/// cheaper for short delays: `G[0,30](p → F[0,10] q)` took 4792
/// instructions a frame swept and 8197 implicit (callgrind); at twice the
/// window the implicit one is ahead, and its frame no longer grows with the
/// delay. (A window alone needs its bound at one end only, so
/// [`super::closed_inner`] keeps it implicit whatever its delay.)
pub(crate) fn implicit_combination(table: &MonitorTable<'_>, root: NodeId) -> Option<NodeId> {
    let (Op::Eventually { x, window: outer } | Op::Always { x, window: outer }) = table.node(root) else { return None };
    if u64::from(table.node_delay(x)) <= 2 * u64::from(outer.width()) {
        return None;
    }
    let (nodes, count) = operand_nodes(table, x)?;
    let nodes = &nodes[..count];
    let read_outside = (0..table.node_count())
        .map(|i| NodeId(i as u32))
        .any(|m| m != root && !nodes.contains(&m) && table.node(m).operands().any(|o| nodes.contains(&o)));
    let a_root = (0..table.spec_count()).any(|s| nodes.contains(&table.spec_slot(SpecId(s as u32)).0));
    // A bound folds each window's final value and each value of delay 0 at
    // the root's open times, as old as `f − D_x + 1`: their rings must hold
    // `D_x` times. (A window shorter than `x` may have a ring for its own
    // delay alone, and would read a newer time's slot:
    // `F[0,0] (F[0,1] p → F[0,3] p)` gave `interval(0)` a `lo` of 0 for 0.5.)
    let delay = table.node_delay(x) as usize;
    let holds = |n: &NodeId| table.node_record_of(*n).is_some_and(|r| r.ring_capacity() >= delay);
    let p = program(table, nodes)?;
    let windows_hold = nodes.iter().filter(|&&n| window(table, n).is_some()).all(holds);
    let values_hold = p.values.get(..p.value_count).unwrap_or(&[]).iter().all(holds);
    (!read_outside && !a_root && windows_hold && values_hold).then_some(x)
}

/// The nodes of combination `x` in evaluation order, if its windows are
/// over operands of delay 0 and its program fits.
pub(super) fn operand_nodes(table: &MonitorTable<'_>, x: NodeId) -> Option<([NodeId; MAX_NODES], usize)> {
    let mut nodes = [NodeId(0); MAX_NODES];
    let tree = super::ClosedTree::of(table, x).filter(|t| t.swept_leaves() == 0)?;
    let count = tree.node_count.min(MAX_NODES);
    nodes[..count].copy_from_slice(tree.nodes.get(..count)?);
    // Operands come before their readers in the table.
    nodes[..count].sort_unstable_by_key(|n| n.0);
    program(table, &nodes[..count]).map(|_| (nodes, count))
}

/// `n` as a window over an operand of delay 0: `F` (else `G`), `y`, its window.
fn window(table: &MonitorTable<'_>, n: NodeId) -> Option<(bool, NodeId, crate::table::Window)> {
    match table.node(n) {
        Op::Eventually { x: y, window } if table.node_delay(y) == 0 => Some((true, y, window)),
        Op::Always { x: y, window } if table.node_delay(y) == 0 => Some((false, y, window)),
        _ => None,
    }
}

/// Words of the implicit combination `x` ([`implicit_combination`]).
pub(crate) fn combination_words(table: &MonitorTable<'_>, x: NodeId) -> usize {
    let Some((nodes, count)) = operand_nodes(table, x) else { return 0 };
    nodes[..count]
        .iter()
        .filter_map(|&n| window(table, n))
        .fold(HEADER, |words, (_, _, w)| words.saturating_add(window_words(w)))
}

/// A step of an implicit operand's program, one word: its kind (the top
/// four bits), then two 14-bit operands — earlier steps, or the index of a
/// window leaf or of a node of delay 0.
#[derive(Clone, Copy)]
enum Step {
    Leaf(usize),
    Value(usize),
    And(usize, usize),
    Or(usize, usize),
    Not(usize),
}

impl Step {
    fn word(self) -> u32 {
        let (kind, a, b) = match self {
            Step::Leaf(i) => (1, i, 0),
            Step::Value(i) => (2, i, 0),
            Step::And(a, b) => (3, a, b),
            Step::Or(a, b) => (4, a, b),
            Step::Not(a) => (5, a, 0),
        };
        (kind << 28) | ((a as u32 & 0x3fff) << 14) | (b as u32 & 0x3fff)
    }
    #[inline(always)]
    fn of(w: u32) -> Option<Step> {
        let (a, b) = (((w >> 14) & 0x3fff) as usize, (w & 0x3fff) as usize);
        Some(match w >> 28 {
            1 => Step::Leaf(a),
            2 => Step::Value(a),
            3 => Step::And(a, b),
            4 => Step::Or(a, b),
            5 => Step::Not(a),
            _ => return None,
        })
    }
}

/// An implicit operand's program from its nodes in evaluation order: the
/// steps, the step of `x`, the nodes of delay 0 read (and how many of each),
/// or `None` if it does not fit.
struct Program {
    steps: [Step; MAX_STEPS],
    len: usize,
    root: usize,
    values: [NodeId; MAX_VALUES],
    value_count: usize,
}

fn program(table: &MonitorTable<'_>, nodes: &[NodeId]) -> Option<Program> {
    let mut p =
        Program { steps: [Step::Not(0); MAX_STEPS], len: 0, root: 0, values: [NodeId(0); MAX_VALUES], value_count: 0 };
    // Which step holds each node's value (a delay line's is its operand's).
    let mut of = [(NodeId(0), 0usize); MAX_STEPS + MAX_NODES];
    let (mut known, mut leaves) = (0, 0);
    fn push(p: &mut Program, step: Step) -> Option<usize> {
        *p.steps.get_mut(p.len)? = step;
        p.len += 1;
        Some(p.len - 1)
    }
    for &n in nodes {
        // An operand's step: a node met before, or a node of delay 0 read here.
        let mut operand = |p: &mut Program, of: &mut [(NodeId, usize)], m: NodeId| {
            if let Some(&(_, i)) = of[..known].iter().find(|&&(o, _)| o == m) {
                return Some(i);
            }
            *p.values.get_mut(p.value_count)? = m;
            p.value_count += 1;
            let i = push(p, Step::Value(p.value_count - 1))?;
            *of.get_mut(known)? = (m, i);
            known += 1;
            Some(i)
        };
        let i = if window(table, n).is_some() {
            leaves += 1;
            push(&mut p, Step::Leaf(leaves - 1))?
        } else {
            match table.node(n) {
                Op::And { x, y } => {
                    let (a, b) = (operand(&mut p, &mut of, x)?, operand(&mut p, &mut of, y)?);
                    push(&mut p, Step::And(a, b))?
                }
                Op::Or { x, y } => {
                    let (a, b) = (operand(&mut p, &mut of, x)?, operand(&mut p, &mut of, y)?);
                    push(&mut p, Step::Or(a, b))?
                }
                Op::Not { x } => {
                    let a = operand(&mut p, &mut of, x)?;
                    push(&mut p, Step::Not(a))?
                }
                Op::Delay { x, .. } => operand(&mut p, &mut of, x)?,
                // Not in an implicit operand ([`operand_nodes`]).
                Op::Input { .. }
                | Op::Dist { .. }
                | Op::Const { .. }
                | Op::Cmp { .. }
                | Op::Eventually { .. }
                | Op::Always { .. }
                | Op::Until { .. }
                | Op::Since { .. }
                | Op::Once { .. }
                | Op::Historically { .. }
                | Op::OnceUnbounded { .. }
                | Op::HistoricallyUnbounded { .. }
                | Op::SinceUnbounded { .. } => return None,
            }
        };
        *of.get_mut(known)? = (n, i);
        known += 1;
        p.root = i;
    }
    (leaves <= MAX_LEAVES).then_some(p)
}

/// A window of an implicit combination after a frame `f`.
#[derive(Clone, Copy)]
struct Leaf {
    /// `F` (else `G`).
    eventually: bool,
    /// `y`'s range end its unseen frames take, and whether it alone decides
    /// the other way ([`super::closed::Shape::range_end`]: `G` over values
    /// all above 0, `F` all below).
    range_end: f32,
    agrees: bool,
    a: u64,
    /// The window's delay, `b`.
    delay: u64,
    /// `1 + ` the last hit and the last miss of `y` (0: none), after the
    /// frame and before it.
    hit: u64,
    miss: u64,
    hit_before: u64,
    miss_before: u64,
    /// Its words, its own ring (its final values) and `y`'s extrema.
    region: usize,
    ring: Cursor,
    ys: Extrema,
}

impl Leaf {
    const NONE: Leaf = Leaf {
        eventually: false,
        range_end: 0.0,
        agrees: false,
        a: 0,
        delay: 0,
        hit: 0,
        miss: 0,
        hit_before: 0,
        miss_before: 0,
        region: 0,
        ring: Cursor::NONE,
        ys: Extrema { region: 0, width: 1, entry: extrema::POSITION, values: Cursor::NONE, max: false },
    };

    /// Its sign at open time `k`, after the frame (`now`) or before it.
    fn open_sign(&self, k: u64, now: bool) -> Sign {
        let (hit, miss) = if now { (self.hit, self.miss) } else { (self.hit_before, self.miss_before) };
        let meets = k + self.a < hit;
        let agreed = self.agrees && k + self.a >= miss;
        // Meeting is `P` for `F`, `N` for `G`.
        if self.eventually { Sign { holds: meets, fails: agreed } } else { Sign { holds: agreed, fails: meets } }
    }
}

/// An implicit operand after frame `f`: its program, the rings of the nodes
/// of delay 0 it reads, and its windows. Loaded in place
/// ([`Monitor::load_combination`]): a kilobyte, which moving cost a copy.
pub(super) struct Combination {
    steps: [u32; MAX_STEPS],
    len: usize,
    /// The step of `x`.
    root: usize,
    values: [Cursor; MAX_VALUES],
    value_count: usize,
    leaves: [Leaf; MAX_LEAVES],
    leaf_count: usize,
    /// `x`'s delay, and the frame.
    delay: u64,
    f: u64,
}

impl Combination {
    /// Nothing loaded yet.
    pub(super) const NONE: Combination = Combination {
        steps: [0; MAX_STEPS],
        len: 0,
        root: 0,
        values: [Cursor::NONE; MAX_VALUES],
        value_count: 0,
        leaves: [Leaf::NONE; MAX_LEAVES],
        leaf_count: 0,
        delay: 0,
        f: 0,
    };

    fn leaves(&self) -> &[Leaf] {
        &self.leaves[..self.leaf_count.min(MAX_LEAVES)]
    }

    /// `x`'s open times from `lowest` on that may have become decided at
    /// this frame, oldest first, each once: every window's range newly
    /// meeting and the time its value became final, and the newest time.
    fn candidates(&self, lowest: u64) -> impl Iterator<Item = u64> + use<> {
        let f = self.f;
        let open = (f + 1).saturating_sub(self.delay).max(lowest);
        // Up to two ranges a window, and the newest time.
        let mut ranges = [(0u64, 0u64); 2 * MAX_LEAVES + 1];
        for (i, leaf) in self.leaves().iter().enumerate() {
            if leaf.hit > leaf.hit_before {
                // `y(f)` is a hit: `k + a` in `(L_before, f]`.
                let from = leaf.hit_before.saturating_sub(leaf.a).max(open);
                ranges[2 * i] = (from, f.checked_sub(leaf.a).map_or(0, |k| k + 1));
            }
            if let Some(k) = f.checked_sub(leaf.delay).filter(|&k| k >= open) {
                ranges[2 * i + 1] = (k, k + 1);
            }
        }
        ranges[2 * MAX_LEAVES] = if f >= open { (f, f + 1) } else { (0, 0) };
        let mut next = open;
        core::iter::from_fn(move || {
            // The smallest candidate from `next` on.
            let k =
                ranges.iter().filter(|&&(from, end)| from.max(next) < end).map(|&(from, _)| from.max(next)).min()?;
            next = k + 1;
            Some(k)
        })
    }

    /// `x`'s value over some `V`: the program run, window leaf `i`'s value
    /// from `leaf`, a node of delay 0's from `value` (its ring), `ops` for
    /// `∧` and `∨`, `not` for `¬`.
    #[inline(always)]
    fn run<V: Copy>(
        &self,
        unset: V,
        mut leaf: impl FnMut(usize, &Leaf) -> V,
        mut value: impl FnMut(&Cursor) -> V,
        [and, or]: [fn(V, V) -> V; 2],
        not: fn(V) -> V,
    ) -> V {
        let mut values = [unset; MAX_STEPS];
        for i in 0..self.len.min(MAX_STEPS) {
            let at = |j: usize| values.get(j).copied().unwrap_or(unset);
            values[i] = match Step::of(self.steps[i]) {
                Some(Step::Leaf(j)) => self.leaves().get(j).map_or(unset, |l| leaf(j, l)),
                Some(Step::Value(j)) => {
                    self.values[..self.value_count.min(MAX_VALUES)].get(j).map_or(unset, &mut value)
                }
                Some(Step::And(a, b)) => and(at(a), at(b)),
                Some(Step::Or(a, b)) => or(at(a), at(b)),
                Some(Step::Not(a)) => not(at(a)),
                None => unset,
            };
        }
        values.get(self.root).copied().unwrap_or(unset)
    }
}

impl Monitor<'_, '_> {
    /// Writes implicit operand `x`'s header at `region` (its words zeroed).
    pub(super) fn init_combination(&mut self, x: NodeId, region: usize) {
        let table = self.plan.table;
        let Some((nodes, count)) = operand_nodes(&table, x) else { return };
        let Some(p) = program(&table, &nodes[..count]) else { return };
        let mut words = [0u32; HEADER];
        words[STEP_COUNT] = p.len as u32;
        words[ROOT] = p.root as u32;
        words[DELAY] = table.node_delay(x);
        for (w, step) in words[STEPS..].iter_mut().zip(&p.steps[..p.len]) {
            *w = step.word();
        }
        words[VALUE_COUNT] = p.value_count as u32;
        for (w, n) in words[VALUES..].iter_mut().zip(&p.values[..p.value_count]) {
            *w = n.0;
        }
        let mut offset = HEADER;
        let windows = nodes[..count].iter().filter_map(|&n| Some((n, window(&table, n)?)));
        for (i, (n, (eventually, y, window))) in windows.enumerate().take(MAX_LEAVES) {
            let end = range_end(&table, eventually, y);
            let agrees = if eventually { end < 0.0 } else { end > 0.0 };
            let at = LEAVES + LEAF_PARAMS * i;
            words[at..at + LEAF_PARAMS].copy_from_slice(&[
                n.0,
                y.0,
                offset as u32,
                window.lo,
                table.node_delay(n),
                u32::from(eventually) | (u32::from(agrees) << 1),
                end.to_bits(),
            ]);
            offset += window_words(window);
            words[LEAF_COUNT] = i as u32 + 1;
        }
        if let Some(state) = self.state.get_mut(region..region + HEADER) {
            state.copy_from_slice(&words);
        }
    }

    /// Loads the implicit operand of a nested spec after frame `f`, its
    /// words at `region`, into `inner` (before this frame's tick:
    /// [`Monitor::inner_tick`]); whether there was one.
    pub(super) fn load_combination(&self, region: usize, f: u64, inner: &mut Combination) -> bool {
        let Some(words) = self.state.get(region..region + HEADER) else { return false };
        let rings = self.rings();
        inner.len = (words[STEP_COUNT] as usize).min(MAX_STEPS);
        inner.steps[..inner.len].copy_from_slice(&words[STEPS..STEPS + inner.len]);
        inner.value_count = (words[VALUE_COUNT] as usize).min(MAX_VALUES);
        for (c, &n) in inner.values.iter_mut().zip(&words[VALUES..VALUES + inner.value_count]) {
            *c = rings.operand(NodeId(n), f);
        }
        inner.leaf_count = (words[LEAF_COUNT] as usize).min(MAX_LEAVES);
        for (i, leaf) in inner.leaves.iter_mut().enumerate().take(inner.leaf_count) {
            let w = &words[LEAVES + LEAF_PARAMS * i..LEAVES + LEAF_PARAMS * (i + 1)];
            let (node, y, at) = (NodeId(w[0]), NodeId(w[1]), region + w[2] as usize);
            let (a, delay, eventually) = (u64::from(w[3]), u64::from(w[4]), w[5] & 1 != 0);
            let (hit, miss) = (self.closed_word(at + HIT), self.closed_word(at + MISS));
            leaf.eventually = eventually;
            leaf.range_end = f32::from_bits(w[6]);
            leaf.agrees = w[5] & 2 != 0;
            (leaf.a, leaf.delay) = (a, delay);
            (leaf.hit, leaf.miss, leaf.hit_before, leaf.miss_before) = (hit, miss, hit, miss);
            leaf.region = at;
            leaf.ring = rings.cursor(node, f);
            leaf.ys = Extrema {
                region: at + EXTREMA,
                // `b − a + 1`.
                width: (delay.saturating_sub(a) + 1) as usize,
                entry: extrema::POSITION,
                values: rings.operand(y, f),
                max: eventually,
            };
        }
        (inner.root, inner.delay, inner.f) = (words[ROOT] as usize, u64::from(words[DELAY]), f);
        true
    }

    /// This frame's tick of an implicit operand: each window's `y(f)` a hit
    /// or a miss, and pushed on its extrema (the last hit and miss of the
    /// frame before kept in `inner`).
    pub(super) fn combination_tick(&mut self, inner: &mut Combination) {
        let f = inner.f;
        for leaf in inner.leaves.iter_mut().take(inner.leaf_count) {
            // The suffixes asked for start at the window's open times plus `a`.
            let lowest = (f + 1).saturating_sub(leaf.delay) + leaf.a;
            (leaf.hit, leaf.miss) = self.window_tick(&leaf.ys, leaf.region, lowest, f, (leaf.hit, leaf.miss));
        }
    }

    /// `x`'s sign at its open time `k` after the frame (`now`) or before it.
    fn combination_sign(&self, inner: &Combination, k: u64, now: bool) -> Sign {
        let frame = if now { inner.f } else { inner.f.saturating_sub(1) };
        let rings = self.rings();
        let final_sign = |c: &Cursor| {
            let (lo, hi) = <f32 as Bound>::read(&rings, c, k);
            Sign::of(lo, hi)
        };
        inner.run(
            Sign::default(),
            |_, l| if k + l.delay <= frame { final_sign(&l.ring) } else { l.open_sign(k, now) },
            final_sign,
            [Sign::and, Sign::or],
            Sign::not,
        )
    }

    /// Whether `x`'s open time `k` is in `P` (`holds`: `lo > 0`) or `N`.
    pub(super) fn combination_member(&self, inner: &Combination, k: u64, holds: bool) -> bool {
        let sign = self.combination_sign(inner, k, true);
        if holds { sign.holds } else { sign.fails }
    }

    /// Whether `x`'s position `k`, final at this frame, was decided while
    /// open: flagged in `x`'s ring `xs` when it was
    /// ([`Monitor::combination_new_members`]). Its sign a frame before would
    /// read its values of delay 0 one frame older than their rings keep.
    pub(super) fn combination_was_decided(&self, xs: &Cursor, k: u64) -> bool {
        self.state.get(xs.slot(k) + FLAGS).is_some_and(|w| w & DECIDED != 0)
    }

    /// Calls `decided(k, holds)` for `x`'s open times from `lowest` on newly
    /// decided at this frame, oldest first, each flagged decided in `x`'s
    /// ring `xs` (whose slot for the newest time is cleared first: it last
    /// held a time long final).
    pub(super) fn combination_new_members(
        &mut self,
        inner: &Combination,
        xs: &Cursor,
        lowest: u64,
        mut decided: impl FnMut(&mut Self, u64, bool),
    ) {
        if let Some(w) = self.state.get_mut(xs.slot(inner.f) + FLAGS) {
            *w = 0;
        }
        for k in inner.candidates(lowest) {
            let now = self.combination_sign(inner, k, true);
            if now.decided() && (k == inner.f || !self.combination_sign(inner, k, false).decided()) {
                if let Some(w) = self.state.get_mut(xs.slot(k) + FLAGS) {
                    *w |= DECIDED;
                }
                decided(self, k, now.holds);
            }
        }
    }

    /// The fold (`max` if `outer_max`, else `min`) of `acc` and `x`'s bounds
    /// over its open times `seen`, time by time from its leaves — each
    /// window's extrema walked forward with the times, one bisection each.
    pub(super) fn combination_fold<B: Bound>(
        &self,
        inner: &Combination,
        outer_max: bool,
        seen: core::ops::Range<u64>,
        acc: (B, B),
    ) -> (B, B) {
        let combine = |p: B, q: B| if outer_max { p.max(q) } else { p.min(q) };
        if seen.is_empty() {
            return acc;
        }
        let f = inner.f;
        // Each window's first kept entry at or after `k + a` (its index from
        // the first kept, and how many are kept), found once.
        let mut walk = [None::<(usize, usize, usize)>; MAX_LEAVES];
        let rings = self.rings();
        seen.fold(acc, |acc, k| {
            let read = |c: &Cursor| B::read(&rings, c, k);
            let (l, h) = inner.run(
                (B::BOTTOM, B::TOP),
                |i, leaf| {
                    if k + leaf.delay <= f {
                        return read(&leaf.ring);
                    }
                    let j = k + leaf.a;
                    if j > f {
                        return window_bounds::<B>(leaf.eventually, None, leaf.range_end);
                    }
                    let Some(w) = walk.get_mut(i) else {
                        return window_bounds::<B>(leaf.eventually, None, leaf.range_end);
                    };
                    let (head, len, mut at) = match *w {
                        Some(w) => w,
                        None => {
                            let (head, len) = self.extrema_span(&leaf.ys);
                            (head, len, self.first_kept_at(&leaf.ys, j).unwrap_or(len))
                        }
                    };
                    while at < len && self.kept_position(&leaf.ys, head, at) < j {
                        at += 1;
                    }
                    *w = Some((head, len, at));
                    let s =
                        (at < len).then(|| B::read(&rings, &leaf.ys.values, self.kept_position(&leaf.ys, head, at)).0);
                    window_bounds(leaf.eventually, s, leaf.range_end)
                },
                read,
                [|(a, b), (c, e)| (a.min(c), b.min(e)), |(a, b), (c, e)| (a.max(c), b.max(e))],
                |(l, h)| (h.negated(), l.negated()),
            );
            (combine(acc.0, l), combine(acc.1, h))
        })
    }
}
