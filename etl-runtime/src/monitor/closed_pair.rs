//! Early verdicts of the commonest closed combination: two windows over
//! operands of delay 0 under one `∧` or `∨` — `F[0,20] p ∧ G[0,50] q`,
//! reach-avoid — without witnesses.
//!
//! Its state is a combination's ([`super::closed_tree`]), and its frame
//! (`tree_tick`), witnessed verdicts and `interval` queries are too. Its
//! plain verdicts find the same times with the same bounds, bit for bit,
//! but read them differently. The general walks read the combination from
//! a [`TreeWalk`] at every candidate time (its sign) and recurse over it
//! for a decided one (its bounds). Here everything a verdict needs is in
//! the spec's state words: the windows' own, and what the walk would give
//! (which operand is which window, the range ends, which turns of each
//! window's sign may decide the root, the rings), written at `reset` in
//! the words of the two windows a pair does not have. A call reads one
//! slice, and a time's sign and bounds are two windows' and one `min` or
//! `max`. `cargo bench --bench suite -- early` measured
//! `F[0,20] p ∧ G[0,50] q` at 4.0–4.4× the plain step through the walks,
//! and at 3.1–3.3× here (docs/PERFORMANCE.md).
//!
//! The candidates are the walks' ([`Monitor::tree_verdict`]): each window's
//! run where its turn may decide the root ([`TreeWalk::window_need`]), its
//! time final at this frame where its value's sign may, and the newest
//! time only where the windows' range ends decide it as it opens (no
//! window then has a deciding value inside: one that has is in its run).
//! The decided flags in the root's ring are the walks' too: a time is
//! reported once, whichever path reports it.

use super::Monitor;
use super::closed::{DELAY, KIND, Root, Shape};
use super::closed_kind::ClosedKind;
use super::closed_tree::{
    L_DELAY, L_LAST, L_NODE, L_RUN_FIRST, L_RUN_LEN, L_SHAPE, L_WINDOW_LO, L_X, LEAF_WORDS, LEAVES, Sign, TREE_WORDS,
};
use super::early::{Bound, DECIDED, FLAGS};
use super::tree_walk::{Kind, Step, TreeWalk};
use crate::robustness::{BOTTOM, TOP, and, or};
use crate::table::{NodeId, SpecId};
use core::hint::select_unpredictable as select;

/// A pair's words past its two windows', in the slots of the two it does
/// not have: whether the root is an `∨`, whether the range ends decide a
/// time as it opens, the root's ring (offset, slots: the decided flags),
/// then each operand's (`x`, `y`: the `∧`'s or `∨`'s order).
const P_OR: usize = LEAVES + 2 * LEAF_WORDS;
const P_NEWEST: usize = P_OR + 1;
const P_ROOT_RING: usize = P_OR + 2;
const P_ROOT_CAP: usize = P_OR + 3;
const P_SIDES: usize = P_OR + 4;
/// An operand's words: which window it is (0 or 1, the state's order), its
/// range end, which turns of its sign may decide the root (bit 0: to
/// `holds`, bit 1: to `fails`), its ring (offset, slots: its final values).
const S_LEAF: usize = 0;
const S_RANGE_END: usize = 1;
const S_NEED: usize = 2;
const S_RING: usize = 3;
const S_CAP: usize = 4;
const SIDE_WORDS: usize = 5;
const _: () = assert!(P_SIDES + 2 * SIDE_WORDS <= TREE_WORDS, "a pair's words fit a combination's");

/// A pair's operands in the walk `walk`: whether the root is an `∨`, and
/// each operand's window index and step, if `walk` is two windows under
/// one `∧` or `∨`.
fn pair_of(walk: &TreeWalk) -> Option<(bool, [(usize, Step); 2])> {
    if !walk.swept().is_empty() {
        return None;
    }
    let (or, x, y) = match walk.step(walk.root).kind {
        Kind::And(x, y) => (false, x, y),
        Kind::Or(x, y) => (true, x, y),
        Kind::Not(_) | Kind::Window(_) | Kind::Swept | Kind::Final => return None,
    };
    let side = |c: u8| {
        let step = walk.step(usize::from(c));
        match step.kind {
            Kind::Window(l) => Some((usize::from(l), step)),
            Kind::And(..) | Kind::Or(..) | Kind::Not(_) | Kind::Swept | Kind::Final => None,
        }
    };
    Some((or, [side(x)?, side(y)?]))
}

/// The earlier of two candidate times, by a select ([`Side::candidate`]).
#[inline(always)]
fn earliest(a: u64, b: u64) -> u64 {
    select(a < b, a, b)
}

/// One operand after frame `f`, from the pair's words.
#[derive(Clone, Copy)]
struct Side {
    eventually: bool,
    /// Its operand `x` (of delay 0).
    x: u32,
    window_lo: u64,
    delay: u64,
    range_end: f32,
    ring: u32,
    cap: u32,
    /// The last position (plus one) whose value decides it.
    last: u64,
    /// This frame's run, `[run_first, run_end)`, and where it ends as a
    /// candidate (`run_first` if its turn cannot decide the root).
    run_first: u64,
    run_end: u64,
    candidates_end: u64,
    /// Its time final at this frame, if its value's sign may decide the root
    /// (else `u64::MAX`).
    done: u64,
}

impl Side {
    /// Operand `k` of the pair whose words are `w`, after frame `f`.
    #[inline(always)]
    fn of(m: &Monitor<'_, '_>, w: &[u32; TREE_WORDS], k: usize, f: u64) -> Side {
        let at = P_SIDES + (k & 1) * SIDE_WORDS;
        let leaf = LEAVES + (w[at + S_LEAF] as usize & 1) * LEAF_WORDS;
        let long = |i: usize| u64::from(w[leaf + i]) | (u64::from(w[leaf + i + 1]) << 32);
        let eventually = w[leaf + L_SHAPE] == Shape::Eventually as u32;
        let need = Sign { holds: w[at + S_NEED] & 1 != 0, fails: w[at + S_NEED] & 2 != 0 };
        let (run_first, delay) = (long(L_RUN_FIRST), u64::from(w[leaf + L_DELAY]));
        // A run turns an `F` to `holds`, a `G` to `fails`.
        let run_decides = if eventually { need.holds } else { need.fails };
        let run_end = run_first + long(L_RUN_LEN);
        let candidates_end = if run_decides { run_end } else { run_first };
        let done = match f.checked_sub(delay) {
            Some(done) => {
                // Its own node's newest value: its time final at this frame.
                let v = <f32 as Bound>::current(m, NodeId(w[leaf + L_NODE]));
                if need.has_sign_of(v) { done } else { u64::MAX }
            }
            None => u64::MAX,
        };
        Side {
            eventually,
            x: w[leaf + L_X],
            window_lo: u64::from(w[leaf + L_WINDOW_LO]),
            delay,
            range_end: f32::from_bits(w[at + S_RANGE_END]),
            ring: w[at + S_RING],
            cap: w[at + S_CAP],
            last: long(L_LAST),
            run_first,
            run_end,
            candidates_end,
            done,
        }
    }

    /// As a closed window of its own (for its fold).
    fn root(&self) -> Root {
        let shape = if self.eventually { Shape::Eventually } else { Shape::Always };
        let x = NodeId(self.x);
        Root { shape, psi: x, phi: x, window_lo: self.window_lo, delay: self.delay, range_end: self.range_end }
    }

    /// The first of its candidates at or after `t`, else `u64::MAX`.
    #[inline(always)]
    fn candidate(&self, t: u64) -> u64 {
        // Selects, not branches: which side's candidate comes first is the
        // data's (as branches, a mispredicted one a frame and a half on
        // `F[0,20] p ∧ G[0,50] q` in cachegrind's branch simulation).
        let run = select(t < self.candidates_end, select(t > self.run_first, t, self.run_first), u64::MAX);
        let done = select(self.done >= t, self.done, u64::MAX);
        earliest(run, done)
    }

    /// Its sign at `t` (the walk's window step): a final time's value's; an
    /// open `F` holds with a hit in its seen part and fails only by its range
    /// end (a `G` the other way round).
    #[inline(always)]
    fn sign(&self, m: &Monitor<'_, '_>, t: u64, f: u64) -> Sign {
        if t + self.delay <= f {
            let (v, _) = self.final_value(m, t);
            return Sign { holds: v > 0.0, fails: v < 0.0 };
        }
        Sign::open_window(self.eventually, self.last > t + self.window_lo, self.range_end)
    }

    /// Its bounds at `t` (the walk's window step, `tree_bounds_plain`): those
    /// asked for, placeholders for the others.
    #[inline(always)]
    fn bounds(&self, m: &Monitor<'_, '_>, t: u64, f: u64, need_lo: bool, need_hi: bool) -> (f32, f32) {
        if t + self.delay <= f {
            return self.final_value(m, t);
        }
        let in_run = t >= self.run_first && t < self.run_end;
        m.open_window_bounds(self.root(), in_run, t, f, need_lo, need_hi)
    }

    /// Its final value at `t` (both bounds' words), from its ring.
    #[inline(always)]
    fn final_value(&self, m: &Monitor<'_, '_>, t: u64) -> (f32, f32) {
        let at = m.ring_slot_word(self.ring, self.cap, t);
        match m.state.get(at..at + 2) {
            Some(&[lo, hi]) => (f32::from_bits(lo), f32::from_bits(hi)),
            _ => (0.0, 0.0),
        }
    }
}

impl Monitor<'_, '_> {
    /// Makes the combination spec `s` (state at `base`, written by
    /// `init_tree`) a pair if it is one: its [`KIND`] and its words.
    pub(super) fn init_pair(&mut self, s: usize, base: usize, root: NodeId) {
        let Some(walk) = TreeWalk::of(&self.plan.table, s, root) else { return };
        let Some((or, sides)) = pair_of(&walk) else { return };
        let root = walk.step(walk.root);
        let mut put = |at: usize, v: u32| {
            if let Some(w) = self.state.get_mut(base + at) {
                *w = v;
            }
        };
        let mut opening = [Sign::NONE; 2];
        for (k, (leaf, step)) in sides.into_iter().enumerate() {
            let (need, _) = walk.window_need(leaf);
            let window = walk.windows().get(leaf).copied().unwrap_or(Root::NONE);
            let range_end = window.range_end;
            // A time as it opens: nothing inside.
            opening[k] = Sign::open_window(window.eventually(), false, range_end);
            let at = P_SIDES + k * SIDE_WORDS;
            put(at + S_LEAF, leaf as u32);
            put(at + S_RANGE_END, range_end.to_bits());
            put(at + S_NEED, u32::from(need.holds) | (u32::from(need.fails) << 1));
            put(at + S_RING, step.ring);
            put(at + S_CAP, step.cap);
        }
        let [a, b] = opening;
        put(P_NEWEST, u32::from(if or { a.or(b) } else { a.and(b) }.decided()));
        put(P_OR, u32::from(or));
        put(P_ROOT_RING, root.ring);
        put(P_ROOT_CAP, root.cap);
        put(KIND, ClosedKind::Pair.word());
    }

    /// The next early verdict of pair `s` (state at `base`) from time
    /// `first + offset` on, and the offset to go on from:
    /// [`Monitor::tree_verdict`]'s, without witnesses.
    #[inline]
    pub(super) fn pair_verdict(&mut self, s: usize, base: usize, offset: u64) -> Option<(super::Verdict, u64)> {
        let f = self.tick.checked_sub(1)?;
        let w: &[u32; TREE_WORDS] = self.state.get(base..base + TREE_WORDS)?.try_into().ok()?;
        let (x, y) = (Side::of(self, w, 0, f), Side::of(self, w, 1, f));
        let (is_or, root_ring, root_cap) = (w[P_OR] != 0, w[P_ROOT_RING], w[P_ROOT_CAP]);
        let first = (f + 1).saturating_sub(u64::from(w[DELAY]));
        let combine = |a: Sign, b: Sign| if is_or { a.or(b) } else { a.and(b) };
        // The newest time is a candidate only if the range ends decide it.
        let newest = if w[P_NEWEST] != 0 { f } else { u64::MAX };
        let mut t = first + offset;
        // (`newest` is `f`: a candidate until `t` is past it.)
        while t <= f {
            t = earliest(earliest(x.candidate(t), y.candidate(t)), newest);
            if t > f {
                break;
            }
            let flags = self.ring_slot_word(root_ring, root_cap, t) + FLAGS;
            let decided = self.state.get(flags).is_some_and(|w| w & DECIDED != 0);
            if !decided && combine(x.sign(self, t, f), y.sign(self, t, f)).decided() {
                // `y` first, then of `x` only the bounds `y`'s leave open
                // (`min(a, −∞)` is `−∞`, `max(a, +∞)` is `+∞`: none is NaN).
                let (c, d) = y.bounds(self, t, f, true, true);
                let (lo, hi) = if is_or {
                    let (a, b) = x.bounds(self, t, f, c != TOP, d != TOP);
                    (or(a, c), or(b, d))
                } else {
                    let (a, b) = x.bounds(self, t, f, c != BOTTOM, d != BOTTOM);
                    (and(a, c), and(b, d))
                };
                if let Some(w) = self.state.get_mut(flags) {
                    *w |= DECIDED;
                }
                let v = super::Verdict { spec: SpecId(s as u32), t, frame: f, lo, hi, is_final: false, witness: None };
                return Some((v, t + 1 - first));
            }
            t += 1;
        }
        None
    }
}
