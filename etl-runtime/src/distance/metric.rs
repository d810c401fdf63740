//! [`Metric`]: the distances a predicate can measure, and every fact about
//! each — its name in specs, its code in tables, what it reads — in one place.
//! A new metric is a new variant here; every `match` over `Metric` in the
//! workspace is exhaustive, so the compiler lists the places that must handle it.

/// A distance (or similarity) between an input and a target.
///
/// ```
/// use etl_runtime::table::Metric;
/// for m in Metric::ALL {
///     assert_eq!(Metric::from_name(m.name()), Some(m));
/// }
/// assert!(Metric::CosSim.is_similarity() && !Metric::Cos.is_similarity());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Metric {
    /// `Σ|xᵢ−yᵢ|`.
    L1,
    /// `sqrt(Σ(xᵢ−yᵢ)²)`.
    L2,
    /// Cosine distance, `1 − cos_sim`.
    Cos,
    /// Cosine similarity (larger is closer).
    CosSim,
    /// Chamfer distance between patch sets.
    Chamfer,
}

impl Metric {
    /// Every metric, in table-code order.
    pub const ALL: [Metric; 5] = [Metric::L1, Metric::L2, Metric::Cos, Metric::CosSim, Metric::Chamfer];

    /// The name used in specs (`l1`, `l2`, `cos`, `cos_sim`, `chamfer`).
    pub const fn name(self) -> &'static str {
        match self {
            Metric::L1 => "l1",
            Metric::L2 => "l2",
            Metric::Cos => "cos",
            Metric::CosSim => "cos_sim",
            Metric::Chamfer => "chamfer",
        }
    }

    /// The metric a spec calls `name`, if any.
    pub fn from_name(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }

    /// Whether larger values are closer (a similarity): a target set then
    /// takes the largest value over its members, and a predicate that means
    /// "near" is `>=`. Every other metric is a distance: the smallest counts.
    pub const fn is_similarity(self) -> bool {
        match self {
            Metric::CosSim => true,
            Metric::L1 | Metric::L2 | Metric::Cos | Metric::Chamfer => false,
        }
    }

    /// Whether the distance needs the input embedding's Euclidean norm (the
    /// monitor computes it once per frame and input, for all targets).
    pub const fn needs_norm(self) -> bool {
        match self {
            Metric::Cos | Metric::CosSim => true,
            Metric::L1 | Metric::L2 | Metric::Chamfer => false,
        }
    }

    /// Whether the metric compares patch sets (inputs `f32[p][d]`, targets
    /// `(m, d)`), rather than single embeddings.
    pub const fn reads_patch_sets(self) -> bool {
        match self {
            Metric::Chamfer => true,
            Metric::L1 | Metric::L2 | Metric::Cos | Metric::CosSim => false,
        }
    }

    /// Whether any NaN or infinity in the input embedding makes the distance
    /// non-finite (every value goes into one sum, or into the norm): the
    /// monitor then leaves the embedding's finite check to the distance.
    /// Chamfer takes minima over patches, which may skip a bad one.
    pub const fn propagates_non_finite(self) -> bool {
        match self {
            Metric::L1 | Metric::L2 | Metric::Cos | Metric::CosSim => true,
            Metric::Chamfer => false,
        }
    }

    /// The metric's code in a table's distance records (docs/FORMAT.md).
    pub const fn code(self) -> u32 {
        match self {
            Metric::L1 => 0,
            Metric::L2 => 1,
            Metric::Cos => 2,
            Metric::CosSim => 3,
            Metric::Chamfer => 4,
        }
    }

    /// The metric of table code `c`, if any.
    pub(crate) fn from_code(c: u32) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.code() == c)
    }
}

#[cfg(test)]
mod tests {
    use super::Metric;

    #[test]
    fn names_and_codes_are_distinct_and_round_trip() {
        for (i, m) in Metric::ALL.into_iter().enumerate() {
            assert_eq!(m.code() as usize, i, "ALL is in code order");
            assert_eq!(Metric::from_code(m.code()), Some(m));
            assert_eq!(Metric::from_name(m.name()), Some(m));
        }
        assert_eq!(Metric::from_code(Metric::ALL.len() as u32), None);
        assert_eq!(Metric::from_name("dist"), None);
    }
}
