//! The layout [`super::minima`] and [`super::positions`] share in the early
//! state: a ring of `cap` entries of `E` words each, after two words — the
//! ring index of the first kept entry and how many are kept — each entry's
//! first two words a position (`u64`, low word first).
//!
//! ```text
//! words: HEAD LEN | entry (E words) | …  (cap entries)
//! ```

const HEAD: usize = 0;
const LEN: usize = 1;
const SPAN: usize = 2;

/// Words of a ring of `cap` entries of `entry` words (saturating: a
/// capacity no state holds asks for words no caller has).
pub(super) const fn words(entry: usize, cap: usize) -> usize {
    SPAN.saturating_add(entry.saturating_mul(cap))
}

/// The first kept entry and the count, from the span words `w` (clamped to
/// `cap`: a ring is only ever written by [`Ring::done`]).
fn span(w: &[u32], cap: usize) -> (usize, usize) {
    let head = w.get(HEAD).map_or(0, |&h| h as usize).min(cap.saturating_sub(1));
    (head, w.get(LEN).map_or(0, |&l| l as usize).min(cap))
}

/// The ring index of entry `i` from `head` (`head < cap`, `i < cap`).
pub(super) fn index(head: usize, i: usize, cap: usize) -> usize {
    let k = head + i;
    if k >= cap { k - cap } else { k }
}

/// The position an entry starts with.
pub(super) fn position(e: &[u32]) -> u64 {
    match e {
        [low, high, ..] => u64::from(*low) | (u64::from(*high) << 32),
        _ => u64::MAX,
    }
}

/// A ring of `cap` entries (at least 1) of `E` words, to change: its span
/// words, exactly `cap` entries, its first kept entry and count. What is
/// kept in it — a value beside each position ([`super::minima`]), or a
/// position alone ([`super::positions`]) — its owner's `impl` says.
pub(super) struct Ring<'w, const E: usize> {
    span: &'w mut [u32],
    pub(super) entries: &'w mut [[u32; E]],
    pub(super) head: usize,
    pub(super) len: usize,
}

impl<'w, const E: usize> Ring<'w, E> {
    /// The ring of `cap` entries in `w` (`None` if `w` is short).
    pub(super) fn open(w: &'w mut [u32], cap: usize) -> Option<Ring<'w, E>> {
        let cap = cap.max(1);
        let (span_words, entries) = w.get_mut(..words(E, cap))?.split_at_mut_checked(SPAN)?;
        let (head, len) = span(span_words, cap);
        Some(Ring { span: span_words, entries: entries.as_chunks_mut::<E>().0, head, len })
    }

    pub(super) fn cap(&self) -> usize {
        self.entries.len()
    }

    /// The ring index after `i`.
    pub(super) fn next(&self, i: usize) -> usize {
        if i + 1 >= self.cap() { 0 } else { i + 1 }
    }

    /// Drops the oldest kept entry (there is one).
    pub(super) fn pop_front(&mut self) {
        self.head = self.next(self.head);
        self.len -= 1;
    }

    /// Drops the kept entries whose position is below `lowest`.
    pub(super) fn drop_below(&mut self, lowest: u64) {
        while self.len > 0 && self.entries.get(self.head).is_some_and(|e| position(e) < lowest) {
            self.pop_front();
        }
    }

    /// Writes the span back.
    pub(super) fn done(self) {
        if let Some(w) = self.span.get_mut(HEAD..LEN + 1) {
            w.copy_from_slice(&[self.head as u32, self.len as u32]);
        }
    }
}

/// The ring of `cap` entries in `w`, to read: exactly `cap` entries, its
/// first kept entry and count.
pub(super) fn read<const E: usize>(w: &[u32], cap: usize) -> Option<(&[[u32; E]], usize, usize)> {
    let cap = cap.max(1);
    let (span_words, entries) = w.get(..words(E, cap))?.split_at_checked(SPAN)?;
    let (head, len) = span(span_words, cap);
    Some((entries.as_chunks::<E>().0, head, len))
}
