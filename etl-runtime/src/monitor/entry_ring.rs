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
/// `cap`: a ring is only ever written by [`write_span`]).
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

/// The ring of `cap` entries (at least 1) in `w`, to change: its span
/// words, exactly `cap` entries, its first kept entry and count (`None` if
/// `w` is short).
#[allow(clippy::type_complexity)]
pub(super) fn open<const E: usize>(w: &mut [u32], cap: usize) -> Option<(&mut [u32], &mut [[u32; E]], usize, usize)> {
    let cap = cap.max(1);
    let (span_words, entries) = w.get_mut(..words(E, cap))?.split_at_mut_checked(SPAN)?;
    let (head, len) = span(span_words, cap);
    Some((span_words, entries.as_chunks_mut::<E>().0, head, len))
}

/// The ring of `cap` entries in `w`, to read: exactly `cap` entries, its
/// first kept entry and count.
pub(super) fn read<const E: usize>(w: &[u32], cap: usize) -> Option<(&[[u32; E]], usize, usize)> {
    let cap = cap.max(1);
    let (span_words, entries) = w.get(..words(E, cap))?.split_at_checked(SPAN)?;
    let (head, len) = span(span_words, cap);
    Some((entries.as_chunks::<E>().0, head, len))
}

/// Writes a ring's first kept entry and count back to its span words.
pub(super) fn write_span(span: &mut [u32], head: usize, len: usize) {
    if let Some(w) = span.get_mut(HEAD..LEN + 1) {
        w.copy_from_slice(&[head as u32, len as u32]);
    }
}
