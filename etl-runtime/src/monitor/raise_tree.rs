//! A *raise tree*: the `min` over any range of a ring of values that a
//! frame may all raise to a floor — a segment tree in the early state whose
//! nodes keep their subtree's `min` and the floor still to pass to their
//! children (a lazy `max`).
//!
//! A response's open positions ([`super::closed_response`]) are its use:
//! each `lo_x(s) = c(s) ∨ max q[s, f]` is set as `s` opens, to
//! `c(s) ∨ q(s)`, and every frame raises all of them to `q(f)`. A raise is
//! O(1) (at the root), a set O(log n) (the floors on its path passed down
//! first), and the `min` over any range O(log n) — where a monotone queue
//! ([`super::minima`]) answers only the ranges that reach the newest
//! position, and a part that ends before it was folded value by value.
//!
//! Only `min` and `max` of the values set: the same bits whatever the order
//! of the combines (robustness values hold no `-0.0` and no NaN).
//!
//! ```text
//! words: node 0 (unused) | node 1 (the root) | …  (2 × leaves nodes: min, floor)
//! ```
//!
//! Node `i`'s children are `2i` and `2i + 1`; leaf `k` is node
//! `leaves + k`, `leaves` the ring's capacity rounded up to a power of two
//! (the leaves past the capacity stay at `+∞`: no range reads them, and
//! the root's `min` is the ring's).

use crate::robustness::{BOTTOM, TOP, and, or};

/// Words of a node: its subtree's `min` (its own floor applied, not its
/// ancestors'), and the floor its children have yet to be raised to.
const NODE: usize = 2;

/// Leaves of the tree of a ring of `cap` values (saturating: a capacity no
/// state holds asks for words no caller has).
const fn leaves(cap: usize) -> usize {
    let cap = if cap == 0 { 1 } else { cap };
    match cap.checked_next_power_of_two() {
        Some(n) => n,
        None => usize::MAX,
    }
}

/// Words of the tree of a ring of `cap` values.
pub(super) const fn words(cap: usize) -> usize {
    leaves(cap).saturating_mul(2 * NODE)
}

/// What a node outside the words reads as (none is: indices stay below
/// `2 × leaves`).
const NONE: [u32; NODE] = [TOP.to_bits(), BOTTOM.to_bits()];

/// A tree over the words `w` ([`words`]`(cap)` of them), to change.
pub(super) struct RaiseTree<'w> {
    nodes: &'w mut [[u32; NODE]],
    leaves: usize,
}

impl<'w> RaiseTree<'w> {
    /// The tree of a ring of `cap` values in `w` (`None` if `w` is short).
    #[inline]
    pub(super) fn open(w: &'w mut [u32], cap: usize) -> Option<RaiseTree<'w>> {
        let nodes = w.get_mut(..words(cap))?.as_chunks_mut::<NODE>().0;
        Some(RaiseTree { nodes, leaves: leaves(cap) })
    }

    /// Every value `+∞` (none set), no floor pending.
    pub(super) fn clear(&mut self) {
        self.nodes.fill(NONE);
    }

    /// Raises every value to at least `floor`: at the root, passed down
    /// by later sets.
    #[inline(always)]
    pub(super) fn raise(&mut self, floor: f32) {
        if let Some(root) = self.nodes.get_mut(1) {
            *root = [or(f32::from_bits(root[0]), floor).to_bits(), or(f32::from_bits(root[1]), floor).to_bits()];
        }
    }

    /// Sets leaf `k` (below the capacity) to `v`: the floors on its path
    /// passed down first (a raise before the set must not reach it), then
    /// the `min`s on the path from the leaf up.
    #[inline(always)]
    pub(super) fn set(&mut self, k: usize, v: f32) {
        let leaf = self.leaves.saturating_add(k);
        let nodes = &mut *self.nodes;
        if leaf >= nodes.len() {
            return;
        }
        // Down the path: each node's floor joins those above it, and goes to
        // the child off the path (the one on it is rewritten from below).
        let mut floor = BOTTOM;
        let mut level = self.leaves.trailing_zeros();
        while level > 0 {
            floor = or(floor, nodes.get(leaf >> level).map_or(BOTTOM, |n| f32::from_bits(n[1])));
            level -= 1;
            if let Some(n) = nodes.get_mut((leaf >> level) ^ 1) {
                *n = [or(f32::from_bits(n[0]), floor).to_bits(), or(f32::from_bits(n[1]), floor).to_bits()];
            }
        }
        // Up the path: its floors passed down, a `min` is its children's.
        let (mut i, mut m) = (leaf, v);
        if let Some(n) = nodes.get_mut(leaf) {
            *n = [v.to_bits(), BOTTOM.to_bits()];
        }
        while i > 1 {
            let sibling = nodes.get(i ^ 1).map_or(TOP, |n| f32::from_bits(n[0]));
            (i, m) = (i >> 1, and(m, sibling));
            if let Some(n) = nodes.get_mut(i) {
                *n = [m.to_bits(), BOTTOM.to_bits()];
            }
        }
    }
}

/// The `min` over every value of the tree in `w`, the root's (`+∞` if none
/// is set).
#[inline]
pub(super) fn minimum_all(w: &[u32]) -> f32 {
    w.get(NODE).map_or(TOP, |&m| f32::from_bits(m))
}

/// The `min` over leaves `l ..= r` (`l ≤ r <` the capacity) of the tree of
/// a ring of `cap` values in `w`; `+∞` for an empty or outside range. Down
/// from the root to the node where the range splits, then along its two
/// edges: O(log n), each node's value raised to its ancestors' floors.
pub(super) fn minimum(w: &[u32], cap: usize, l: usize, r: usize) -> f32 {
    let n = leaves(cap);
    if l > r || r >= n {
        return TOP;
    }
    let Some(nodes) = w.get(..words(cap)).map(|w| w.as_chunks::<NODE>().0) else { return TOP };
    let node = |i: usize| nodes.get(i).copied().unwrap_or(NONE);
    let min = |i: usize, floor: f32| or(f32::from_bits(node(i)[0]), floor);
    let floor_after = |i: usize, floor: f32| or(floor, f32::from_bits(node(i)[1]));
    // Node `i` covers `lo ..= hi`; `floor` is its ancestors'.
    let (mut i, mut lo, mut hi, mut floor) = (1, 0, n - 1, BOTTOM);
    let mid = loop {
        if l == lo && r == hi {
            return min(i, floor);
        }
        let mid = lo + (hi - lo) / 2;
        floor = floor_after(i, floor);
        if r <= mid {
            (i, hi) = (2 * i, mid);
        } else if l > mid {
            (i, lo) = (2 * i + 1, mid + 1);
        } else {
            break mid;
        }
    };
    // The left part, `l ..= mid`, a suffix of child `2i`: where it goes
    // left, the right child is wholly in it.
    let mut acc = TOP;
    let (mut j, mut jlo, mut jhi, mut fl) = (2 * i, lo, mid, floor);
    loop {
        if l == jlo {
            acc = and(acc, min(j, fl));
            break;
        }
        fl = floor_after(j, fl);
        let m = jlo + (jhi - jlo) / 2;
        if l > m {
            (j, jlo) = (2 * j + 1, m + 1);
        } else {
            acc = and(acc, min(2 * j + 1, fl));
            (j, jhi) = (2 * j, m);
        }
    }
    // The right part, `mid + 1 ..= r`, a prefix of child `2i + 1`.
    let (mut j, mut jlo, mut jhi, mut fl) = (2 * i + 1, mid + 1, hi, floor);
    loop {
        if r == jhi {
            acc = and(acc, min(j, fl));
            break;
        }
        fl = floor_after(j, fl);
        let m = jlo + (jhi - jlo) / 2;
        if r <= m {
            (j, jhi) = (2 * j, m);
        } else {
            acc = and(acc, min(2 * j, fl));
            (j, jlo) = (2 * j + 1, m + 1);
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::vec;
    use alloc::vec::Vec;

    /// Against the values kept by hand: rings of 1 to 9 values (powers of
    /// two and not), sets through the wrap with raises between, every range
    /// asked after each step; a raise before a set must not reach it.
    #[test]
    fn ranges_are_the_fold() {
        let values = [0.5f32, -1.0, 2.0, 0.25, 0.25, 3.0, -0.5, 1.0, 1.5, 0.0, -2.0, 0.75];
        let mut seed = 0x9e37_79b9u32;
        for cap in 1..=9usize {
            let mut w = vec![0u32; words(cap)];
            RaiseTree::open(&mut w, cap).unwrap().clear();
            let mut kept: Vec<f32> = vec![TOP; cap];
            for step in 0..60 {
                seed ^= seed << 13;
                seed ^= seed >> 17;
                seed ^= seed << 5;
                let v = values[seed as usize % values.len()];
                let mut tree = RaiseTree::open(&mut w, cap).unwrap();
                if seed & 0x100 != 0 {
                    let floor = values[(seed >> 9) as usize % values.len()];
                    tree.raise(floor);
                    kept.iter_mut().for_each(|k| *k = or(*k, floor));
                }
                let k = step % cap;
                tree.set(k, v);
                kept[k] = v;
                assert_eq!(minimum_all(&w).to_bits(), kept.iter().fold(TOP, |a, &b| and(a, b)).to_bits());
                for l in 0..cap {
                    for r in l..cap {
                        let want = kept[l..=r].iter().fold(TOP, |a, &b| and(a, b));
                        assert_eq!(minimum(&w, cap, l, r).to_bits(), want.to_bits(), "cap {cap} step {step} {l}..={r}");
                    }
                }
            }
        }
    }

    #[test]
    fn outside_ranges_and_short_words_read_as_none() {
        let mut w = vec![0u32; words(3)];
        RaiseTree::open(&mut w, 3).unwrap().clear();
        assert_eq!(minimum(&w, 3, 2, 1), TOP);
        assert_eq!(minimum(&w, 3, 0, 4), TOP);
        assert_eq!(minimum(&w[..5], 3, 0, 1), TOP);
        assert!(RaiseTree::open(&mut w[..5], 3).is_none());
        assert_eq!(words(0), words(1));
        assert_eq!(words(usize::MAX), usize::MAX);
    }
}
