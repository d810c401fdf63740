//! Where a response keeps its state past its words ([`Layout`]): how it
//! keeps its open positions ([`super::OPENS`]: minima, with a long `F`'s
//! maxima of `q`, or a raise tree) and, with a later window, its pending
//! positions and holes; the words of its region.

use super::response_of;
use crate::MonitorTable;
use crate::monitor::{minima, positions, raise_tree};
use crate::table::{NodeId, Op};

/// [`OPENS`](super::OPENS): minima of `lo_x`, a fold walking `q`'s ring for `max q(end, f]`.
pub(super) const SHORT: u32 = 0;
/// [`OPENS`](super::OPENS): `F` is *long*, `d` over twice the root's window (and no tree):
/// it also keeps the maxima of `q` (a fold's `max q(end, f]` by a
/// bisection; a short one walks at most `d` values, as the swept pass).
pub(super) const LONG: u32 = 1;
/// [`OPENS`](super::OPENS): a raise tree of `lo_x` ([`keeps_tree`]).
pub(super) const TREE: u32 = 2;
/// [`OPENS`](super::OPENS): `F` is *short* and starts at once (`F[0,d]`,
/// `d ≤` [`ARRAY_MAX`]): `lo_x` of each open position in a ring of `d`
/// values, all raised to `q(f)` at every frame (no branch: a
/// queue's pops are the data's), a seen part's `min` a fold of its
/// positions' values, whether it ends at the newest frame or before (no
/// walk of `c`'s and `q`'s rings).
pub(super) const ARRAY: u32 = 3;

/// The widest root window whose open times' final values a response with
/// [`ARRAY`] keeps as values too ([`final_values`]).
pub(super) const FINAL_VALUES_MAX: usize = 32;

/// Whether a response keeping its open positions as `opens` says, under
/// a root window of `width` times, keeps its final values as values, a
/// ring of `width` (a verdict's fold at most `width` of them), not minima:
/// with [`ARRAY`] and `width` at most [`FINAL_VALUES_MAX`].
pub(super) fn final_values(width: usize, opens: u32) -> bool {
    opens == ARRAY && width <= FINAL_VALUES_MAX
}

/// The longest `F` whose open positions' `lo_x` are kept as values
/// ([`ARRAY`]): a frame raises `d` of them, a verdict folds at most `d`.
/// Measured against the minima and the tree (callgrind, random frames,
/// instructions a frame): `G[0,30](p → F[0,d] q)` at `d` = 24 1659 against
/// 1819 (a tree), `G[0,1000](p → F[0,32] q)` 1670 / 1784 (a tree),
/// `G[0,5](p → F[0,32] q)` 1571 / 1680 (a long `F`).
pub(super) const ARRAY_MAX: u32 = 32;

/// Positions up to which a response folds a seen part that ends before
/// the newest frame (`min(d, b − a + 1)` of them), keeping its open
/// positions' `lo_x` in minima; past which (`d` and the root's window
/// both) it keeps them in a raise tree. Callgrind, peer frames:
/// `G[0,30](p → F[0,10] q)` 1608 instructions a frame folding, 1695 with
/// the tree; `G[0,W](p → F[0,W] q)` 1620 / 2434 / 10529 at W = 10 / 100 /
/// 1000 folding, 1803 / 2062 / 2262 with the tree.
pub(super) const FOLD_MAX: u64 = 20;

/// Whether a response whose `F` has delay `d`, under a root window of
/// `width` times, keeps a raise tree ([`FOLD_MAX`]).
pub(super) fn keeps_tree(d: u32, width: u64) -> bool {
    u64::from(d) > FOLD_MAX && width > FOLD_MAX
}

/// Whether an `F` of delay `d` under a root window of `width` times is
/// long ([`LONG`]).
fn is_long(d: u32, width: u64) -> bool {
    !keeps_tree(d, width) && u64::from(d) > 2 * width
}

/// The [`OPENS`](super::OPENS) word of a response whose `F` has delay `d` and
/// first offset `e`, under a root window of `width` times.
pub(super) fn opens_of(d: u32, e: u32, width: u64) -> u32 {
    if e == 0 && d <= ARRAY_MAX {
        ARRAY
    } else if keeps_tree(d, width) {
        TREE
    } else if is_long(d, width) {
        LONG
    } else {
        SHORT
    }
}

/// Where a response keeps its queues, in words from its region's start
/// (the spec's extrema word): the minima of `x`'s final values in the open
/// times' seen parts ([`minima`], `b − a + 1` entries) first, then
/// - those of `lo_x` at its open positions (`d + 1`), their raise tree
///   (`d` leaves, [`raise_tree`]) or their values (`d`, [`ARRAY`]): `opens`;
/// - if `F` is long, the minima of `−q` there (`d + 1`): `q_maxima`;
/// - if `F` starts later, `F[e,d]`, the `c` of the positions whose `q`
///   window has not begun: minima (`e + 1`), or a tree without raises (`e`
///   leaves) beside a raise tree, whose ranges may end before the newest
///   frame: `pending`; then the ring of the holes, the positions with `c ≤
///   0` among `[f − d, f]` ([`positions`], `d + 1`): `holes`.
///
/// Saturating: a window no state holds asks for words no state has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Layout {
    pub(super) opens: usize,
    pub(super) q_maxima: Option<usize>,
    pub(super) pending: Option<usize>,
    pub(super) holes: usize,
    pub(super) words: usize,
}

/// The [`Layout`] of a response with a root window of `width` times, `F`'s
/// delay `d` and first offset `e`, keeping its open positions as `opens`
/// says ([`OPENS`](super::OPENS)).
#[inline(always)]
pub(super) fn layout(width: usize, d: usize, e: usize, opens: u32) -> Layout {
    let queue = minima::words;
    let open_words = match opens {
        TREE => raise_tree::words(d),
        ARRAY => d,
        _ => queue(d.saturating_add(1)),
    };
    let after_finals = if final_values(width, opens) { width } else { queue(width) };
    let after_opens = after_finals.saturating_add(open_words);
    let (q_maxima, pending) = match opens {
        LONG => (Some(after_opens), after_opens.saturating_add(open_words)),
        _ => (None, after_opens),
    };
    let pending_words = match (e, opens) {
        (0, _) => 0,
        (_, TREE) => raise_tree::words(e),
        _ => queue(e.saturating_add(1)),
    };
    let holes = pending.saturating_add(pending_words);
    Layout {
        opens: after_finals,
        q_maxima,
        pending: (e > 0).then_some(pending),
        holes,
        words: holes.saturating_add(if e == 0 { 0 } else { positions::words(d.saturating_add(1)) }),
    }
}

/// The width of a response's root window (`G[a,b]`, a dual's `F[a,b]`):
/// `b − a + 1`, the times its final values serve.
pub(super) fn root_width(table: &MonitorTable<'_>, root: NodeId) -> Option<u64> {
    match table.node(root) {
        Op::Always { window, .. } | Op::Eventually { window, .. } => Some(u64::from(window.width())),
        _ => None,
    }
}

/// Words of spec root `root`'s region if it is a response ([`Layout`]),
/// else 0.
pub(crate) fn minima_words(table: &MonitorTable<'_>, root: NodeId) -> usize {
    match (root_width(table, root), response_of(table, root)) {
        (Some(width), Some(parts)) => {
            layout(width as usize, parts.d as usize, parts.e as usize, opens_of(parts.d, parts.e, width)).words
        }
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each way of keeping the open positions where its doc says.
    #[test]
    fn each_layout_takes_its_windows() {
        // Values: `F[0,d]`, `d` up to 32, whatever the root's window.
        for (d, width) in [(1, 1), (10, 31), (32, 3), (32, 1000)] {
            assert_eq!(opens_of(d, 0, width), ARRAY, "F[0,{d}] under {width} times");
        }
        // A later window never: its pending positions are not raised.
        assert_eq!(opens_of(10, 2, 31), SHORT);
        // Past 32: minima and a fold, a long `F`'s maxima, a raise tree.
        assert_eq!(opens_of(36, 0, 20), SHORT);
        assert_eq!(opens_of(41, 0, 20), LONG);
        assert_eq!(opens_of(33, 0, 21), TREE);
        // The values take `d` words, the minima `d + 1` entries; under a
        // window of at most 32 times the final values are values too.
        assert_eq!(layout(31, 10, 0, ARRAY).words, 31 + 10);
        assert_eq!(layout(33, 10, 0, ARRAY).words, minima::words(33) + 10);
        assert_eq!(layout(31, 10, 0, SHORT).words, minima::words(31) + minima::words(11));
        assert!(final_values(32, ARRAY) && !final_values(33, ARRAY) && !final_values(31, SHORT));
    }
}
