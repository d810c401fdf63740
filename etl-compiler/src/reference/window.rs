//! Folds over sliding windows in linear time, for the reference evaluator.
//!
//! Every window operator folds an associative operation (`min`, `max`, or the
//! until/since summary) over `[s, s + w − 1] ∩ [0, n − 1]` for each time,
//! with `s` moving one frame per time. van Herk / Gil-Werman: cut the
//! sequence, padded with the identity where a window leaves the trace, into
//! blocks of `w`; every full window is a block's suffix followed by the next
//! block's prefix, both precomputed — 3 operations per element whatever `w`.
//! Since `min` and `max` are exact (and the values carry no `−0.0` or NaN),
//! any order of folding gives the same bits as the definitions' left-to-right
//! fold.

/// An associative operation with an identity.
pub(super) trait Fold: Copy {
    /// `x ⊕ identity = identity ⊕ x = x`.
    const IDENTITY: Self;
    /// `self` (earlier frames) then `later`.
    fn then(self, later: Self) -> Self;
}

/// `fold(x[k] for k in [s_t, s_t + w − 1] ∩ [0, n − 1])` for each `t` in
/// `0..n`, where `start(t) = s_t` grows by one per `t`. `w ≥ 1`.
pub(super) fn sliding<T: Fold>(x: &[T], w: usize, start: impl Fn(usize) -> i64) -> Vec<T> {
    let n = x.len();
    if n == 0 {
        return vec![];
    }
    if w >= n {
        // Every window that meets the trace covers its start or its end.
        let mut prefix = x.to_vec();
        for i in 1..n {
            prefix[i] = prefix[i - 1].then(x[i]);
        }
        let mut suffix = x.to_vec();
        for i in (0..n - 1).rev() {
            suffix[i] = x[i].then(suffix[i + 1]);
        }
        return (0..n)
            .map(|t| {
                let s = start(t);
                let e = s + w as i64 - 1;
                if e < 0 || s > n as i64 - 1 {
                    T::IDENTITY
                } else if s <= 0 {
                    prefix[e.min(n as i64 - 1) as usize]
                } else {
                    suffix[s as usize]
                }
            })
            .collect();
    }
    // Padded: index 0 of `y` is trace index `base`.
    let base = start(0).min(0);
    let last = (start(n - 1) + w as i64 - 1).max(n as i64 - 1);
    let len = (last - base + 1) as usize;
    let y = |i: usize| {
        let k = i as i64 + base;
        if (0..n as i64).contains(&k) { x[k as usize] } else { T::IDENTITY }
    };
    let mut prefix: Vec<T> = Vec::with_capacity(len);
    for i in 0..len {
        let v = if i.is_multiple_of(w) { y(i) } else { prefix[i - 1].then(y(i)) };
        prefix.push(v);
    }
    let mut suffix = vec![T::IDENTITY; len];
    for i in (0..len).rev() {
        suffix[i] = if i % w == w - 1 || i == len - 1 { y(i) } else { y(i).then(suffix[i + 1]) };
    }
    (0..n)
        .map(|t| {
            let s = (start(t) - base) as usize;
            let e = s + w - 1;
            if s.is_multiple_of(w) { prefix[e] } else { suffix[s].then(prefix[e]) }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sums of distinct powers of two: any element missed or counted twice shows.
    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Sum(i64);
    impl Fold for Sum {
        const IDENTITY: Sum = Sum(0);
        fn then(self, later: Sum) -> Sum {
            Sum(self.0 + later.0)
        }
    }

    /// The first and last index folded: folding out of order panics.
    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Run(i64, i64);
    impl Fold for Run {
        const IDENTITY: Run = Run(i64::MAX, i64::MIN);
        fn then(self, later: Run) -> Run {
            if self == Run::IDENTITY {
                return later;
            }
            if later == Run::IDENTITY {
                return self;
            }
            assert_eq!(self.1 + 1, later.0, "folded out of order");
            Run(self.0, later.1)
        }
    }

    #[test]
    fn every_window_of_every_width_and_offset_is_the_plain_fold_in_order() {
        for n in 0..12usize {
            let x: Vec<Sum> = (0..n as i64).map(|k| Sum(1 << k)).collect();
            let runs: Vec<Run> = (0..n as i64).map(|k| Run(k, k)).collect();
            for w in 1..15usize {
                for offset in -16i64..16 {
                    let got = sliding(&x, w, |t| t as i64 + offset);
                    let order = sliding(&runs, w, |t| t as i64 + offset);
                    for t in 0..n {
                        let s = t as i64 + offset;
                        let inside = (s..s + w as i64).filter(|k| (0..n as i64).contains(k));
                        assert_eq!(
                            got[t],
                            Sum(inside.clone().map(|k| 1 << k).sum()),
                            "n {n} w {w} offset {offset} t {t}"
                        );
                        let want = inside
                            .clone()
                            .next()
                            .map_or(Run::IDENTITY, |a| Run(a, inside.clone().next_back().unwrap()));
                        assert_eq!(order[t], want, "n {n} w {w} offset {offset} t {t}");
                    }
                }
            }
        }
    }
}
