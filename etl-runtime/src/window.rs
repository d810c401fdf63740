//! Sliding-window aggregation over caller-supplied words: constant memory and
//! constant amortized time per frame, whatever the window length.
//!
//! One algorithm serves every bounded temporal operator: van Herk and
//! Gil-Werman's *blocks* (van Herk 1992; Gil & Werman 1993; the streaming form
//! is the two-stacks idea with the stacks cut at fixed points). The pushed
//! values are cut into blocks of `width` consecutive frames. The block being
//! filled keeps its raw values and their running aggregate (the *prefix*); the
//! block before it is kept as *suffix* aggregates, `S[j] = a[j] ⊗ … ⊗ a[width−1]`.
//! A full window is one suffix of the old block and the prefix of the new one,
//! so a frame costs one store and two combines, without data-dependent
//! branches; when a block is full its `width` suffix aggregates are computed
//! in place, one combine per frame amortized. The monoid needs associativity
//! only, not commutativity: the same code runs `max`/`min` (F, G, O, H) and
//! the until/since monoid (U, S).
//!
//! Every value is exact: the monoids are built from `min` and `max` over values
//! without NaN or `−0.0` ([`crate::robustness`]), so any bracketing gives the
//! same bits as the reference evaluator's left-to-right folds.

use crate::robustness::{and, or};
use core::marker::PhantomData;

/// An associative operation with an identity, over values of `WORDS` words.
pub(crate) trait Monoid {
    /// A value.
    type E: Copy;
    /// Words per value in the state.
    const WORDS: usize;
    /// `e` with `combine(e, x) == combine(x, e) == x`, bit for bit.
    const IDENTITY: Self::E;
    /// `older ⊗ newer`.
    fn combine(older: Self::E, newer: Self::E) -> Self::E;
    fn load(words: &[u32]) -> Self::E;
    fn store(words: &mut [u32], e: Self::E);
}

/// `max` (F, O): the identity is `−inf`, `max ∅`.
pub(crate) struct Max;
/// `min` (G, H): the identity is `+inf`, `min ∅`.
pub(crate) struct Min;

macro_rules! lattice_monoid {
    ($name:ident, $identity:expr, $combine:path) => {
        impl Monoid for $name {
            type E = f32;
            const WORDS: usize = 1;
            const IDENTITY: f32 = $identity;
            #[inline]
            fn combine(older: f32, newer: f32) -> f32 {
                $combine(older, newer)
            }
            #[inline]
            fn load(words: &[u32]) -> f32 {
                f32::from_bits(words[0])
            }
            #[inline]
            fn store(words: &mut [u32], e: f32) {
                words[0] = e.to_bits();
            }
        }
    };
}
lattice_monoid!(Max, f32::NEG_INFINITY, or);
lattice_monoid!(Min, f32::INFINITY, and);

/// Segment summary `(u, m)` of the until/since monoid: `u` the best witness
/// found so far, `m` the minimum of φ over the segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Summary {
    pub u: f32,
    pub m: f32,
}

/// Until: a witness in the newer segment needs φ over the whole older one,
/// `(u₁,m₁)·(u₂,m₂) = (max(u₁, min(m₁,u₂)), min(m₁,m₂))`.
pub(crate) struct Until;
/// Since: a witness in the older segment needs φ over the whole newer one,
/// `(u₁,m₁)·(u₂,m₂) = (max(min(u₁,m₂), u₂), min(m₁,m₂))`.
pub(crate) struct Since;

macro_rules! summary_monoid {
    ($name:ident, |$o:ident, $n:ident| $u:expr) => {
        impl Monoid for $name {
            type E = Summary;
            const WORDS: usize = 2;
            const IDENTITY: Summary = Summary { u: f32::NEG_INFINITY, m: f32::INFINITY };
            #[inline]
            fn combine($o: Summary, $n: Summary) -> Summary {
                Summary { u: $u, m: and($o.m, $n.m) }
            }
            #[inline]
            fn load(words: &[u32]) -> Summary {
                Summary { u: f32::from_bits(words[0]), m: f32::from_bits(words[1]) }
            }
            #[inline]
            fn store(words: &mut [u32], e: Summary) {
                words[0] = e.u.to_bits();
                words[1] = e.m.to_bits();
            }
        }
    };
}
summary_monoid!(Until, |o, n| or(o.u, and(o.m, n.u)));
summary_monoid!(Since, |o, n| or(and(o.u, n.m), n.u));

/// Header words: `[pos, sealed]`, then the prefix (`WORDS`) and the slots —
/// every word after the header holds values.
pub(crate) const HEADER: usize = 2;

/// State words of a [`Blocks`] over `width` frames: the header, the prefix,
/// and `width + 1` slots — the last holds the identity for ever, so a full
/// window needs no branch at the block's end.
pub(crate) const fn blocks_words(width: u32, value_words: u32) -> Option<u32> {
    match (width.checked_add(2), value_words) {
        (Some(slots), w) => match slots.checked_mul(w) {
            Some(v) => v.checked_add(HEADER as u32),
            None => None,
        },
        (None, _) => None,
    }
}

/// Turns slots `0..len` (of `M::WORDS` words each) into suffix aggregates, in
/// place: slot `j` becomes `a[j] ⊗ … ⊗ a[len − 1]`. Slots `0..sealed` already
/// hold suffixes up to `sealed`; they take the rest on their right. Out of
/// line: it runs once per `width` frames, and inlined it would keep the
/// per-frame code from being inlined into the node loop.
#[inline(never)]
fn seal<M: Monoid>(slots: &mut [u32], sealed: usize, len: usize) {
    if len <= sealed {
        return;
    }
    let Some(slots) = slots.get_mut(..len * M::WORDS) else { return };
    // From the newest raw value back to the sealed part: running suffixes.
    let (done, raw) = slots.split_at_mut(sealed * M::WORDS);
    let mut newest_first = raw.rchunks_exact_mut(M::WORDS);
    let Some(last) = newest_first.next() else { return };
    let mut acc = M::load(last);
    for e in newest_first {
        acc = M::combine(M::load(e), acc);
        M::store(e, acc);
    }
    // The sealed part held suffixes up to `sealed`: each takes the rest.
    for e in done.chunks_exact_mut(M::WORDS) {
        let v = M::combine(M::load(e), acc);
        M::store(e, v);
    }
}

/// A sliding window over the last `width` pushed values (see the module docs).
///
/// Layout: `[pos, sealed, prefix]`, then slots `0..=width`. Slots
/// `0..pos` hold the new block's values, slots `pos..width` the old block's
/// suffix aggregates (the identity for frames before the first). The new
/// block's first `sealed` slots hold its suffix aggregates up to `sealed`,
/// the rest raw values: `sealed` is 0 until a window shrinks into the new
/// block (after the trace ends).
pub(crate) struct Blocks<'a, M> {
    words: &'a mut [u32],
    width: usize,
    monoid: PhantomData<M>,
}

impl<'a, M: Monoid> Blocks<'a, M> {
    /// `words` must hold [`blocks_words`]`(width, M::WORDS)` words, set up
    /// once by [`Blocks::reset`].
    #[inline]
    pub fn new(words: &'a mut [u32], width: u32) -> Blocks<'a, M> {
        Blocks { words, width: width as usize, monoid: PhantomData }
    }

    /// An empty window: every slot and the prefix the identity.
    pub fn reset(words: &mut [u32]) {
        words[..HEADER].fill(0);
        for e in words[HEADER..].chunks_exact_mut(M::WORDS) {
            M::store(e, M::IDENTITY);
        }
    }

    #[inline]
    fn at(&self, slot: usize) -> M::E {
        let i = HEADER + M::WORDS * (1 + slot);
        M::load(&self.words[i..i + M::WORDS])
    }

    #[inline]
    fn set(&mut self, slot: usize, e: M::E) {
        let i = HEADER + M::WORDS * (1 + slot);
        M::store(&mut self.words[i..i + M::WORDS], e);
    }

    #[inline]
    fn prefix(&self) -> M::E {
        M::load(&self.words[HEADER..HEADER + M::WORDS])
    }

    /// Turns the new block's slots `0..len` into suffix aggregates, in place:
    /// slot `j` becomes `a[j] ⊗ … ⊗ a[len − 1]`. Slots `0..sealed` already
    /// hold suffixes up to `sealed`; they take the rest on their right.
    fn seal(&mut self, len: usize) {
        let sealed = self.words[1] as usize;
        if let Some(slots) = self.words.get_mut(HEADER + M::WORDS..) {
            seal::<M>(slots, sealed, len);
        }
        self.words[1] = len as u32;
    }

    /// Appends `e`, the newest value.
    #[inline(always)]
    pub fn push(&mut self, e: M::E) {
        Self::push_full(&mut *self.words, self.width as u32, e);
    }

    /// [`Blocks::push`] then [`Blocks::full`], on the words directly: the
    /// per-frame path of the steady state. The header, prefix and slots are
    /// split apart once, so each access is one bounds check at most and
    /// nothing round-trips through a `Blocks` kept in memory.
    #[inline(always)]
    pub fn push_full(words: &mut [u32], width: u32, e: M::E) -> M::E {
        // No overflow: widths are below 2²⁸ (`MAX_FRAMES`).
        let width = width as usize;
        let Some(words) = words.get_mut(..HEADER + M::WORDS * (width + 2)) else { return M::IDENTITY };
        let (header, rest) = words.split_at_mut(HEADER);
        let (prefix, slots) = rest.split_at_mut(M::WORDS);
        let mut pos = header[0] as usize;
        let mut p = M::load(prefix);
        if pos >= width {
            // The new block is full: it becomes the old one.
            seal::<M>(slots, header[1] as usize, width);
            header[1] = 0;
            p = M::IDENTITY;
            pos = 0;
        }
        let at = |pos: usize| M::WORDS * pos..M::WORDS * (pos + 1);
        M::store(&mut slots[at(pos)], e);
        p = M::combine(p, e);
        M::store(prefix, p);
        header[0] = pos as u32 + 1;
        M::combine(M::load(&slots[at(pos + 1)]), p)
    }

    /// Pushes `n` values, `input(j)` for `j` in `0..n`, and gives the full
    /// window after each to `output(j, ·)`: [`Blocks::push`] and
    /// [`Blocks::full`] in turn, with the position and the prefix kept in
    /// registers (a batch of steady frames).
    #[inline]
    pub fn run(&mut self, n: usize, input: impl Fn(usize) -> M::E, mut output: impl FnMut(usize, M::E)) {
        let mut pos = self.words[0] as usize;
        let mut prefix = self.prefix();
        for j in 0..n {
            if pos >= self.width {
                self.seal(self.width);
                self.words[1] = 0;
                prefix = M::IDENTITY;
                pos = 0;
            }
            let e = input(j);
            self.set(pos, e);
            prefix = M::combine(prefix, e);
            pos += 1;
            output(j, M::combine(self.at(pos), prefix));
        }
        self.words[0] = pos as u32;
        M::store(&mut self.words[HEADER..HEADER + M::WORDS], prefix);
    }

    /// The aggregate of the last `width` values, oldest first.
    #[inline]
    pub fn full(&self) -> M::E {
        M::combine(self.at(self.words[0] as usize), self.prefix())
    }

    /// The aggregate of the last `count` values (at most `width`), or the
    /// identity for none.
    #[inline]
    pub fn last(&mut self, count: u32) -> M::E {
        let count = count as usize;
        if count == 0 {
            return M::IDENTITY;
        }
        if count >= self.width {
            return self.full();
        }
        let pos = self.words[0] as usize;
        if count > pos {
            // Some of the old block: one of its suffixes, then the new block.
            return M::combine(self.at(self.width - (count - pos)), self.prefix());
        }
        // Inside the new block: the monitor asks this only once the trace has
        // ended, with windows shrinking towards its last frame, so the block's
        // suffixes are computed once (again only if values came since).
        if self.words[1] as usize != pos {
            self.seal(pos);
        }
        self.at(pos - count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check<M: Monoid>(width: u32, values: &[M::E], plain: impl Fn(&[M::E]) -> M::E)
    where
        M::E: PartialEq + core::fmt::Debug,
    {
        let mut words = [0u32; 64];
        let n = blocks_words(width, M::WORDS as u32).unwrap() as usize;
        Blocks::<M>::reset(&mut words[..n]);
        let mut b = Blocks::<M>::new(&mut words[..n], width);
        for (i, &e) in values.iter().enumerate() {
            b.push(e);
            let lo = (i + 1).saturating_sub(width as usize);
            assert_eq!(b.full(), plain(&values[lo..=i]), "full window at {i}, width {width}");
            assert_eq!(b.last(width), plain(&values[lo..=i]));
            // Any shorter window too, even between pushes (the monitor shrinks
            // windows only after the last push).
            let count = ((i * 7 + width as usize) % (width as usize + 1)) as u32;
            let from = (i + 1).saturating_sub(count as usize);
            assert_eq!(b.last(count), plain(&values[from..=i]), "last {count} at {i}, width {width}");
            assert_eq!(b.full(), plain(&values[lo..=i]), "full window at {i} after a shorter one");
        }
        // The same pushes in runs of a few at a time give the same windows.
        let mut run_words = [0u32; 64];
        Blocks::<M>::reset(&mut run_words[..n]);
        let mut r = Blocks::<M>::new(&mut run_words[..n], width);
        let mut start = 0;
        while start < values.len() {
            let len = (start % 4 + 1).min(values.len() - start);
            r.run(
                len,
                |j| values[start + j],
                |j, got| {
                    let i = start + j;
                    assert_eq!(got, plain(&values[(i + 1).saturating_sub(width as usize)..=i]), "run at {i}");
                },
            );
            start += len;
        }
        // The trace ends: windows shrink towards the last value.
        for count in (0..=width).rev() {
            let from = values.len().saturating_sub(count as usize);
            assert_eq!(b.last(count), plain(&values[from..]), "last {count}, width {width}");
        }
    }

    fn values(seed: u32) -> [f32; 30] {
        core::array::from_fn(|i| (((i as u32).wrapping_mul(2_654_435_761) ^ seed) % 97) as f32 - 48.0)
    }

    #[test]
    fn max_and_min_match_the_plain_fold() {
        for width in 1..12 {
            for n in [1, 2, 5, 11, 12, 13, 30] {
                let v = &values(width)[..n];
                check::<Max>(width, v, |s| s.iter().copied().fold(f32::NEG_INFINITY, or));
                check::<Min>(width, v, |s| s.iter().copied().fold(f32::INFINITY, and));
            }
        }
    }

    #[test]
    fn until_and_since_match_the_plain_fold() {
        for width in 1..9 {
            for n in [1, 3, 8, 9, 10, 25] {
                let (us, ms) = (values(7), values(3 * width));
                let v: [Summary; 30] = core::array::from_fn(|i| Summary { u: us[i], m: ms[i] });
                let v = &v[..n];
                check::<Until>(width, v, |s| s.iter().copied().fold(Until::IDENTITY, Until::combine));
                check::<Since>(width, v, |s| s.iter().copied().fold(Since::IDENTITY, Since::combine));
            }
        }
    }
}
