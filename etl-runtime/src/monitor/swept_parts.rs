//! What the interval pass swept this frame by the part that changed: each
//! node's open times written ([`Written`]), kept for the few nodes swept last
//! ([`SweptParts`]), so that a reader of one rewrites or scans those times
//! alone (`monitor/early.rs` records them, `monitor/sweep.rs`,
//! `monitor/past_part.rs` and `monitor/closed_nested.rs` read them).

use crate::table::NodeId;

/// The open times of a node the interval pass wrote this frame: its newest
/// from `from` on and, for an until over operands with open times
/// ([`super::Monitor::until_sweep`]), its oldest too — from its first open time up
/// to `oldest_to` (not included; 0: none), the times whose windows are
/// wholly seen. A reader looking for the times flagged new looks at both.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) struct Written {
    pub(super) from: u64,
    pub(super) oldest_to: u64,
}

impl Written {
    /// The times from `from` on alone.
    pub(super) const fn from(from: u64) -> Written {
        Written { from, oldest_to: 0 }
    }

    /// The times of `first..to` written, in time order, as at most two
    /// ranges: the oldest part, then the newest.
    pub(super) fn within(self, first: u64, to: u64) -> [core::ops::Range<u64>; 2] {
        let oldest = first..self.oldest_to.min(self.from).min(to);
        [oldest.clone(), self.from.max(first).max(oldest.end)..to]
    }
}

/// The nodes the interval pass swept last by the part that changed this
/// frame (a window over values, an until, a `¬`/`∧`/`∨`), each with the
/// open times it wrote ([`Written`]): its readers look at those alone. The
/// last few: a reader's operands are swept shortly before it
/// (`φ U[2,b] ψ` compiles to an `∧` of the until and a short window swept
/// after it).
#[derive(Clone, Copy, Debug)]
pub(super) struct SweptParts {
    nodes: [(NodeId, Written); SweptParts::KEPT],
    /// Where the next goes (the oldest is written over), and how many of
    /// `nodes` are this frame's.
    next: usize,
    len: usize,
}

impl SweptParts {
    const KEPT: usize = 4;
    pub(super) const NONE: SweptParts =
        SweptParts { nodes: [(NodeId(u32::MAX), Written::from(0)); SweptParts::KEPT], next: 0, len: 0 };

    /// A new frame: none yet (the entries stay, unread).
    #[inline]
    pub(super) fn clear(&mut self) {
        (self.next, self.len) = (0, 0);
    }

    /// Node `n` was swept, its open times `written`.
    pub(super) fn record(&mut self, n: NodeId, written: Written) {
        if let Some(slot) = self.nodes.get_mut(self.next) {
            *slot = (n, written);
        }
        self.next = if self.next + 1 >= Self::KEPT { 0 } else { self.next + 1 };
        self.len = (self.len + 1).min(Self::KEPT);
    }

    /// The open times of `n` written this frame, if it is one of them.
    #[inline]
    pub(super) fn written(&self, n: NodeId) -> Option<Written> {
        self.nodes.get(..self.len)?.iter().find(|&&(m, _)| m == n).map(|&(_, written)| written)
    }
}
