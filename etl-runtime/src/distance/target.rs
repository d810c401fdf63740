//! Distances to a target or a target set ([`Embeddings`]): the nearest
//! member's value, one member at a time ([`to_target`], which the reference
//! evaluator calls) or several targets per pass over the input
//! ([`to_targets`], which the monitor calls) — the same bits either way.

use super::{Metric, chamfer, cos_from_dot, cos_sim_normed, l1, l2, norm, sqrt};

/// A target's values: `members` embeddings (or patch sets) of `rows × cols` floats.
#[derive(Clone, Copy, Debug)]
pub struct Embeddings<'a> {
    /// Members of the set (1 for a single target).
    pub members: u32,
    /// Rows per member: 1 for a vector target, the patch count for a patch set.
    pub rows: u32,
    /// Floats per row.
    pub cols: u32,
    /// `members × rows × cols` floats, row-major.
    pub data: &'a [f32],
    /// The Euclidean norm of each row (`members × rows`).
    pub norms: &'a [f32],
}

impl<'a> Embeddings<'a> {
    /// The floats of member `m` (`rows × cols`).
    pub fn member(&self, m: usize) -> &'a [f32] {
        let n = self.rows as usize * self.cols as usize;
        &self.data[m * n..(m + 1) * n]
    }
}

/// `metric(x, target)` for a target or target set: the distance to the nearest
/// member (for [`Metric::CosSim`], the largest similarity). The runtime and the
/// reference evaluator both call this, member by member in the same order.
pub fn to_target(metric: Metric, x: &[f32], target: &Embeddings<'_>) -> f32 {
    let x_norm = if metric.needs_norm() { norm(x) } else { 0.0 };
    to_target_normed(metric, x, x_norm, target)
}

/// [`to_target`] given `x_norm = norm(x)` (used by the cosine metrics only).
fn to_target_normed(metric: Metric, x: &[f32], x_norm: f32, target: &Embeddings<'_>) -> f32 {
    let mut best = nearest_of_none(metric);
    for m in 0..target.members as usize {
        // A patch set's member has `rows` norms; only the cosines read one.
        let y_norm = target.norms.get(m).copied().unwrap_or(0.0);
        best = nearer(metric, best, member_distance(metric, x, x_norm, target.member(m), y_norm, target.cols));
    }
    best
}

/// The distance to one member `y` of a target (its norm `y_norm`).
#[inline]
fn member_distance(metric: Metric, x: &[f32], x_norm: f32, y: &[f32], y_norm: f32, cols: u32) -> f32 {
    match metric {
        Metric::L1 => l1(x, y),
        Metric::L2 => l2(x, y),
        Metric::Cos => 1.0 - cos_sim_normed(x, x_norm, y, y_norm),
        Metric::CosSim => cos_sim_normed(x, x_norm, y, y_norm),
        Metric::Chamfer => chamfer(x, y, cols as usize),
    }
}

/// A target set's value is its nearest member's: the minimum distance, or
/// the maximum similarity; of no member, the identity.
#[inline]
fn nearest_of_none(metric: Metric) -> f32 {
    if metric.is_similarity() { f32::NEG_INFINITY } else { f32::INFINITY }
}

/// The nearer of `best` and `d`; a NaN stays (`and`/`or` would drop it, and
/// a set with one unmeasurable member would look far from the frame, which is
/// how an avoid spec came out satisfied on a NaN frame).
#[inline]
fn nearer(metric: Metric, best: f32, d: f32) -> f32 {
    use crate::robustness::{and, or};
    if d.is_nan() {
        d
    } else if metric.is_similarity() {
        or(best, d)
    } else {
        and(best, d)
    }
}

/// [`to_target`] for every target of `targets` into `out` (the shorter of the
/// two decides how many), bit for bit, but with the work shared: `x`'s norm is
/// computed once, and on CPUs with AVX-512F single-embedding targets go four at
/// a time through one pass over `x`. The monitor computes each input's
/// distances with it; the reference evaluator calls [`to_target`].
///
/// ```
/// use etl_runtime::distance::{to_target, to_targets};
/// use etl_runtime::table::{Embeddings, Metric};
/// let rows = [[1.0f32, 0.0], [0.0, 1.0], [0.6, 0.8]];
/// let norms = [1.0f32];
/// let targets = rows.each_ref().map(|r| Embeddings { members: 1, rows: 1, cols: 2, data: r, norms: &norms });
/// let mut out = [0.0; 3];
/// to_targets(Metric::Cos, &[0.0, 2.0], &targets, &mut out);
/// assert_eq!(out, targets.map(|t| to_target(Metric::Cos, &[0.0, 2.0], &t)));
/// ```
pub fn to_targets(metric: Metric, x: &[f32], targets: &[Embeddings<'_>], out: &mut [f32]) {
    let x_norm = if metric.needs_norm() { norm(x) } else { 0.0 };
    let n = targets.len().min(out.len());
    to_targets_with(metric, x, x_norm, |k| targets[k], &mut out[..n]);
}

/// The sums behind `metric(x, t)` for four single-embedding targets in one
/// pass (`l1`, `l2_squared` or `dot`), where this CPU has a kernel for it.
#[cfg_attr(not(all(target_arch = "x86_64", not(miri))), allow(unused_variables))]
#[inline]
fn sums4(metric: Metric, x: &[f32], four: &[Embeddings<'_>; 4]) -> Option<[f32; 4]> {
    if four.iter().any(|t| t.members != 1) {
        return None;
    }
    sums4_rows(metric, x, [four[0].data, four[1].data, four[2].data, four[3].data])
}

/// The sums of [`sums4`] over four rows of `x`'s length.
#[inline]
fn sums4_rows(metric: Metric, x: &[f32], ys: [&[f32]; 4]) -> Option<[f32; 4]> {
    #[cfg(all(target_arch = "x86_64", not(miri)))]
    {
        use super::Term;
        let term = match metric {
            Metric::L1 => Term::AbsDiff,
            Metric::L2 => Term::SqDiff,
            Metric::Cos | Metric::CosSim => Term::Product,
            Metric::Chamfer => return None,
        };
        super::avx512::sums4(x, ys, term).or_else(|| super::avx2::sums4(x, ys, term))
    }
    #[cfg(not(all(target_arch = "x86_64", not(miri))))]
    {
        let _ = (metric, x, ys);
        None
    }
}

/// A distance from a row's sum (the kernels' output) and its norm: what
/// [`to_target`] computes for one member of a vector target, bit for bit.
#[inline]
fn from_sum(metric: Metric, sum: f32, x_norm: f32, y_norm: f32) -> f32 {
    match metric {
        Metric::L1 => sum,
        Metric::L2 => sqrt(sum),
        Metric::Cos => 1.0 - cos_from_dot(sum, x_norm, y_norm),
        Metric::CosSim => cos_from_dot(sum, x_norm, y_norm),
        // Patch sets never take the four-row kernels (`sums4_rows` refuses them).
        Metric::Chamfer => f32::NAN,
    }
}

/// [`to_target_normed`] for a set of vector targets, four members per pass
/// over `x` where the CPU allows; members folded in order, so the same bits.
fn to_set_normed(metric: Metric, x: &[f32], x_norm: f32, target: &Embeddings<'_>) -> f32 {
    let members = target.members as usize;
    if target.rows != 1 || members < 4 || metric.reads_patch_sets() || target.cols as usize != x.len() {
        return to_target_normed(metric, x, x_norm, target);
    }
    let mut best = nearest_of_none(metric);
    let mut m = 0;
    while m < members {
        let four = (m + 4 <= members).then(|| core::array::from_fn(|k| target.member(m + k)));
        if let Some(sums) = four.and_then(|ys| sums4_rows(metric, x, ys)) {
            for (k, sum) in sums.into_iter().enumerate() {
                best = nearer(metric, best, from_sum(metric, sum, x_norm, target.norms[m + k]));
            }
            m += 4;
        } else {
            let d = member_distance(metric, x, x_norm, target.member(m), target.norms[m], target.cols);
            best = nearer(metric, best, d);
            m += 1;
        }
    }
    best
}

/// [`to_targets`] given `x_norm = norm(x)` (used by the cosine metrics only),
/// for `out.len()` targets that `target(k)` gives (the monitor looks them up
/// in its table as it goes, rather than copying them into an array first).
pub(crate) fn to_targets_with<'a>(
    metric: Metric,
    x: &[f32],
    x_norm: f32,
    target: impl Fn(usize) -> Embeddings<'a>,
    out: &mut [f32],
) {
    let n = out.len();
    let mut done = 0;
    while done < n {
        let four = (done + 4 <= n).then(|| [target(done), target(done + 1), target(done + 2), target(done + 3)]);
        if let Some((four, sums)) = four.and_then(|four| Some((four, sums4(metric, x, &four)?))) {
            for (k, (t, sum)) in four.iter().zip(sums).enumerate() {
                out[done + k] = from_sum(metric, sum, x_norm, t.norms[0]);
            }
            done += 4;
        } else {
            out[done] = to_set_normed(metric, x, x_norm, &target(done));
            done += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::tests::data;

    #[test]
    fn to_targets_gives_the_bits_of_to_target_for_every_metric() {
        // 11 targets of width 37 (a tail past the 16-lane chunks), one of them a
        // set of two members (it breaks a group of four), one all zeros.
        let cols = 37;
        let mut values = [0.0f32; 12 * 37];
        for (k, row) in values.chunks_mut(cols).enumerate() {
            row.copy_from_slice(&data(cols, 20 + k as u32)[..cols]);
        }
        values[5 * cols..6 * cols].fill(0.0);
        let norms: [f32; 12] = core::array::from_fn(|k| norm(&values[k * cols..(k + 1) * cols]));
        let target = |k: usize, members: usize| Embeddings {
            members: members as u32,
            rows: 1,
            cols: cols as u32,
            data: &values[k * cols..(k + members) * cols],
            norms: &norms[k..k + members],
        };
        let targets: [Embeddings<'_>; 11] =
            core::array::from_fn(|k| if k == 6 { target(6, 2) } else { target(k + (k > 6) as usize, 1) });
        let x = data(cols, 99);
        for metric in [Metric::L1, Metric::L2, Metric::Cos, Metric::CosSim, Metric::Chamfer] {
            for n in [0, 3, 4, 5, 6, 8, 11] {
                let mut out = [f32::NAN; 11];
                to_targets(metric, &x[..cols], &targets[..n], &mut out);
                for k in 0..n {
                    let want = to_target(metric, &x[..cols], &targets[k]);
                    assert_eq!(out[k].to_bits(), want.to_bits(), "{metric:?}, {n} targets, target {k}");
                }
                assert!(out[n..].iter().all(|v| v.is_nan()), "nothing written past the targets");
            }
        }
    }

    /// A set of vector targets takes its members four at a time, folded in
    /// order: the bits of one member at a time, for every set size.
    #[test]
    fn target_sets_give_the_bits_of_one_member_at_a_time() {
        let cols = 21;
        let mut values = [0.0f32; 10 * 21];
        for (k, row) in values.chunks_mut(cols).enumerate() {
            row.copy_from_slice(&data(cols, 60 + k as u32)[..cols]);
        }
        values[3 * cols..4 * cols].fill(0.0);
        let norms: [f32; 10] = core::array::from_fn(|k| norm(&values[k * cols..(k + 1) * cols]));
        let x = data(cols, 98);
        for members in 1..=10 {
            let set = Embeddings {
                members: members as u32,
                rows: 1,
                cols: cols as u32,
                data: &values[..members * cols],
                norms: &norms[..members],
            };
            for metric in [Metric::L1, Metric::L2, Metric::Cos, Metric::CosSim] {
                let mut out = [f32::NAN; 1];
                to_targets(metric, &x[..cols], &[set], &mut out);
                let one_by_one = to_target_normed(metric, &x[..cols], norm(&x[..cols]), &set);
                assert_eq!(out[0].to_bits(), one_by_one.to_bits(), "{metric:?}, {members} members");
                assert_eq!(out[0].to_bits(), to_target(metric, &x[..cols], &set).to_bits());
            }
        }
    }
}
