//! Conformal calibration of an ETL predicate's threshold.
//!
//! A spec's predicate `dist(z, kitchen) <= ε` needs an ε that means
//! something. Given embeddings labelled as showing the concept (positives)
//! and, optionally, as not showing it (negatives), split conformal prediction
//! gives one with a guarantee that holds for any distribution, under one
//! assumption — the new frame is exchangeable with the calibration samples:
//!
//! - **recall** (`Mode::Recall`, for reach predicates): with `n` positive
//!   distances, ε is the ⌈(n+1)(1−α)⌉-th smallest, so a new positive
//!   satisfies `dist ≤ ε` with probability ≥ 1 − α. Needs `n ≥ 1/α − 1`.
//! - **false accepts** (`Mode::FalseAccept`, for avoid predicates, where a
//!   false alarm matters): with `n` negative distances, ε is just below the
//!   ⌊(n+1)α⌋-th smallest, so a new negative has `dist ≤ ε` with probability
//!   ≤ α. Needs `n + 1 ≥ 1/α`.
//!
//! Under a similarity (`cos_sim`) "close" is large: the predicate is
//! `cos_sim ≥ ε` and the order statistics are taken from the other end.
//! Held-out samples give the empirical coverage and false-accept rate, each
//! with a Clopper–Pearson interval ([`stats::clopper_pearson`]).
//!
//! ```
//! use etl_calibrate::{Mode, Request, Samples, calibrate};
//! use etl_runtime::table::Metric;
//! // A target at (1, 0); positives around it, at distances 0.1 … 1.9.
//! let target = Samples::new(2, vec![1.0, 0.0]).unwrap();
//! let positives: Vec<f32> = (1..20).flat_map(|k| [1.0 + k as f32 / 10.0, 0.0]).collect();
//! let positives = Samples::new(2, positives).unwrap();
//! let c = calibrate(&Request { metric: Metric::L2, alpha: 0.1, mode: Mode::Recall, ..Request::new(&target, &positives) })?;
//! // n = 19: ε is the ⌈20 · 0.9⌉ = 18th smallest distance.
//! assert!((c.epsilon - 1.8).abs() < 1e-6);
//! # Ok::<(), etl_calibrate::Error>(())
//! ```

pub mod stats;

use etl_runtime::distance;
use etl_runtime::table::{Embeddings, Metric};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fmt;

/// The calibration file format's version (the `format` field).
/// Version 2 added `family` and `alpha_per_predicate`.
pub const FORMAT: u32 = 2;

/// The confidence of the reported intervals.
pub const CONFIDENCE: f64 = 0.95;

/// Which error the threshold bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// A new positive satisfies the predicate with probability ≥ 1 − α.
    Recall,
    /// A new negative satisfies it (a false accept, or alarm) with probability ≤ α.
    FalseAccept,
}

/// `n` samples of `len` floats each: embeddings `(n, d)` or patch sets
/// `(n, p, d)` flattened per sample; a target is one sample (or a set, see
/// [`Request::target_members`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    len: usize,
    data: Vec<f32>,
}

impl Samples {
    /// Samples of `len` floats, concatenated in `data`.
    ///
    /// # Errors
    /// If `len` is 0, `data` is not whole samples, or a value is NaN or infinite.
    pub fn new(len: usize, data: Vec<f32>) -> Result<Samples, Error> {
        if len == 0 || !data.len().is_multiple_of(len) {
            return Err(Error::Shape(format!("{} values are not whole samples of {len}", data.len())));
        }
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(Error::NonFinite { sample: i / len, index: i % len });
        }
        Ok(Samples { len, data })
    }
    /// Floats per sample.
    pub fn sample_len(&self) -> usize {
        self.len
    }
    /// Number of samples.
    pub fn count(&self) -> usize {
        self.data.len() / self.len
    }
    /// Sample `i`.
    pub fn sample(&self, i: usize) -> &[f32] {
        &self.data[i * self.len..(i + 1) * self.len]
    }
    fn bytes(&self) -> impl Iterator<Item = u8> + '_ {
        self.data.iter().flat_map(|v| v.to_le_bytes())
    }
    /// The samples at `indices`, in that order.
    fn pick(&self, indices: &[usize]) -> Samples {
        Samples { len: self.len, data: indices.iter().flat_map(|&i| self.sample(i).iter().copied()).collect() }
    }
}

/// What went wrong, for the user.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// Sizes that do not fit together.
    Shape(String),
    /// A NaN or infinite value.
    NonFinite {
        /// Which sample.
        sample: usize,
        /// Where in it.
        index: usize,
    },
    /// Too few samples for the guarantee asked for.
    TooFew {
        /// What is short.
        what: &'static str,
        /// How many there are.
        have: usize,
        /// How many the guarantee needs.
        need: usize,
        /// The miscoverage asked for.
        alpha: f64,
    },
    /// An argument outside its range.
    Argument(String),
    /// A distance that is not finite (values overflow `f32` arithmetic).
    Distance {
        /// Which sample (of the positives or negatives).
        sample: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Shape(why) => f.write_str(why),
            Error::NonFinite { sample, index } => write!(f, "sample {sample}, value {index} is NaN or infinite"),
            Error::TooFew { what, have, need, alpha } => write!(
                f,
                "{have} {what} are too few for α = {alpha}: the guarantee needs at least {need} (n ≥ 1/α − 1); label more, or ask for a larger α"
            ),
            Error::Argument(why) => f.write_str(why),
            Error::Distance { sample } => {
                write!(f, "the distance of sample {sample} is not finite: its values overflow f32 arithmetic")
            }
        }
    }
}

impl std::error::Error for Error {}

/// Held-out samples, for the report.
#[derive(Clone, Debug)]
pub enum Holdout<'a> {
    /// None: the report says so, and gives the negatives' rate in-sample.
    None,
    /// This fraction of each set, chosen with the request's seed.
    Fraction(f64),
    /// Separate files.
    Samples {
        /// Held-out positives.
        positives: Option<&'a Samples>,
        /// Held-out negatives.
        negatives: Option<&'a Samples>,
    },
}

/// How a target of `shape` is read under `metric`: `(members, cols)` — the
/// members of a target set (1 for one embedding or one patch set) and the
/// floats per row ([`Request::target_members`], [`Request::cols`]). Vectors
/// are `(d,)` or a set `(m, d)`; patch sets `(m, d)` or a set `(k, m, d)`.
///
/// # Errors
/// A message for another shape or an empty target.
pub fn target_layout(metric: Metric, shape: &[usize]) -> Result<(usize, usize), String> {
    let (members, cols) = match (metric.reads_patch_sets(), shape) {
        (false, [d]) => (1, *d),
        (false, [m, d]) => (*m, *d),
        (true, [_, d]) => (1, *d),
        (true, [k, _, d]) => (*k, *d),
        _ => {
            return Err(format!(
                "a target of shape {shape:?} cannot be read under {} (vectors: (d,) or (m, d); patch sets: (m, d) or (k, m, d))",
                metric.name()
            ));
        }
    };
    if cols == 0 || members == 0 {
        return Err("the target is empty".into());
    }
    Ok((members, cols))
}

/// A calibration to run.
#[derive(Clone, Debug)]
pub struct Request<'a> {
    /// The target: one sample, or `target_members` of them (a set).
    pub target: &'a Samples,
    /// Members of the target set (1 for one embedding or one patch set).
    pub target_members: usize,
    /// Floats per row: the embedding's size for vector metrics, a patch's
    /// for chamfer (patch sets of any number of rows, target and samples
    /// alike); 0 for "the whole sample is one row".
    pub cols: usize,
    /// The metric of the predicate.
    pub metric: Metric,
    /// The miscoverage α (recall ≥ 1 − α, or false accepts ≤ α).
    pub alpha: f64,
    /// The number of predicates α is shared by: each is calibrated at
    /// α / `family`, so that by the union bound all of them keep their
    /// guarantee together with probability ≥ 1 − α (1: this predicate alone).
    pub family: u32,
    /// Which error α bounds.
    pub mode: Mode,
    /// Frames that show the concept.
    pub positives: &'a Samples,
    /// Frames that do not.
    pub negatives: Option<&'a Samples>,
    /// Held-out data for the report.
    pub holdout: Holdout<'a>,
    /// Seeds the split of a fractional holdout.
    pub seed: u64,
    /// A fractional holdout takes whole blocks of this many consecutive
    /// samples (1: single samples). Frames of one video are correlated: with
    /// blocks of a second or so, a held-out frame's neighbours are held out
    /// with it, and the report measures ε on frames unlike those that chose
    /// it, instead of on their near-copies.
    pub block: usize,
}

impl<'a> Request<'a> {
    /// Recall at α = 0.1 under `l2`, no negatives, no holdout, seed 1.
    pub fn new(target: &'a Samples, positives: &'a Samples) -> Request<'a> {
        Request {
            target,
            target_members: 1,
            cols: 0,
            metric: Metric::L2,
            alpha: 0.1,
            family: 1,
            mode: Mode::Recall,
            positives,
            negatives: None,
            holdout: Holdout::None,
            seed: 1,
            block: 1,
        }
    }
}

/// A rate measured on held-out (or, where stated, calibration) samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Samples that satisfied the predicate.
    pub hits: u64,
    /// Samples measured.
    pub n: u64,
    /// `hits / n`.
    pub rate: f64,
    /// The Clopper–Pearson interval at [`CONFIDENCE`].
    pub low: f64,
    /// Its upper end.
    pub high: f64,
    /// Whether these samples also chose ε (then the rate is optimistic).
    pub in_sample: bool,
}

/// The held-out report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// The predicate's recall on held-out positives (`dist ≤ ε`).
    pub coverage: Option<Rate>,
    /// Its false accepts on negatives.
    pub false_accept: Option<Rate>,
    /// How far the nearest negative is beyond ε (negative: inside it).
    pub margin: Option<f32>,
}

/// A calibration file (`-o FILE.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// [`FORMAT`].
    pub format: u32,
    /// The threshold.
    pub epsilon: f32,
    /// How to use it: `dist <= ε` (or `cos_sim >= ε`).
    pub predicate: String,
    /// The miscoverage asked for (for the whole family).
    pub alpha: f64,
    /// How many predicates share α (`--family`; 1 for this one alone;
    /// absent in format 1).
    #[serde(default = "one")]
    pub family: u32,
    /// The level ε was chosen at: α / family (absent in format 1: α).
    #[serde(default)]
    pub alpha_per_predicate: Option<f64>,
    /// The metric's name, as in a spec.
    pub metric: String,
    /// Which error α bounds.
    pub mode: Mode,
    /// Positives that chose or checked ε (the calibration split).
    pub n_positives: u64,
    /// Negatives in the calibration split.
    pub n_negatives: u64,
    /// What is guaranteed, in words.
    pub guarantee: String,
    /// Under which assumption.
    pub assumption: String,
    /// SHA-256 of the target (its floats, little-endian): the compiler checks
    /// a spec's target against it.
    pub target_sha256: String,
    /// SHA-256 of everything ε came from: metric, mode, α, target, positives, negatives.
    pub data_sha256: String,
    /// The held-out report.
    pub report: Report,
}

fn hex(digest: impl AsRef<[u8]>) -> String {
    digest.as_ref().iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a file's bytes: what a table records of the calibration file
/// a threshold came from.
pub fn file_sha256(bytes: &[u8]) -> [u8; 32] {
    Sha256::digest(bytes).into()
}

/// SHA-256 of a target's floats, as [`Calibration::target_sha256`] records it.
pub fn target_sha256(target: &[f32]) -> String {
    let mut h = Sha256::new();
    for v in target {
        h.update(v.to_le_bytes());
    }
    hex(h.finalize())
}

/// The largest `f32` below `x` (finite `x`).
fn below(x: f32) -> f32 {
    if x == 0.0 {
        -f32::from_bits(1)
    } else if x > 0.0 {
        f32::from_bits(x.to_bits() - 1)
    } else {
        f32::from_bits(x.to_bits() + 1)
    }
}

/// A splitmix64 stream, for a reproducible holdout split without a dependency.
fn shuffled(n: usize, seed: u64) -> Vec<usize> {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, (next() % (i as u64 + 1)) as usize);
    }
    order
}

/// Splits `s` into (calibration, held out) with `fraction` of its blocks of
/// `block` consecutive samples held out, chosen with `seed`.
fn split(s: &Samples, fraction: f64, seed: u64, block: usize) -> (Samples, Samples) {
    let block = block.max(1);
    let blocks = s.count().div_ceil(block);
    let order = shuffled(blocks, seed);
    let held = ((blocks as f64) * fraction).round() as usize;
    let samples = |blocks: &[usize]| -> Vec<usize> {
        blocks.iter().flat_map(|&b| b * block..((b + 1) * block).min(s.count())).collect()
    };
    (s.pick(&samples(&order[held..])), s.pick(&samples(&order[..held])))
}

/// The request's distances: for each sample, the metric to the target set,
/// as a *score* where smaller is closer (a similarity is negated).
fn scores(req: &Request<'_>, s: &Samples) -> Result<Vec<f32>, Error> {
    let target = req.target;
    let members = req.target_members.max(1);
    if !(target.sample_len() * target.count()).is_multiple_of(members) {
        return Err(Error::Shape("the target's values are not whole members".into()));
    }
    let member_len = target.sample_len() * target.count() / members;
    let cols = if req.cols == 0 { s.sample_len() } else { req.cols };
    let fits = if req.metric.reads_patch_sets() {
        member_len.is_multiple_of(cols) && s.sample_len().is_multiple_of(cols)
    } else {
        s.sample_len() == cols && member_len == cols
    };
    if !fits {
        return Err(Error::Shape(format!(
            "the samples have {} floats, the target's members {member_len}, rows of {cols}: they do not fit under {}",
            s.sample_len(),
            req.metric.name()
        )));
    }
    let norms: Vec<f32> = target.data.chunks(cols).map(distance::norm).collect();
    let view = Embeddings {
        members: members as u32,
        rows: (member_len / cols) as u32,
        cols: cols as u32,
        data: &target.data,
        norms: &norms,
    };
    (0..s.count())
        .map(|i| {
            let d = distance::to_target(req.metric, s.sample(i), &view);
            if !d.is_finite() {
                return Err(Error::Distance { sample: i });
            }
            Ok(if req.metric.is_similarity() { -d } else { d })
        })
        .collect()
}

fn rate(scores: &[f32], epsilon_score: f32, in_sample: bool) -> Rate {
    let hits = scores.iter().filter(|&&s| s <= epsilon_score).count() as u64;
    let n = scores.len() as u64;
    let (low, high) = stats::clopper_pearson(hits, n, CONFIDENCE);
    Rate { hits, n, rate: if n == 0 { 0.0 } else { hits as f64 / n as f64 }, low, high, in_sample }
}

/// The request's samples split into the calibration sets and the held-out ones.
#[derive(Clone, Debug)]
pub struct Splits {
    /// Positives that choose (or, in false-accept mode, check) ε.
    pub positives: Samples,
    /// Negatives of the calibration split.
    pub negatives: Option<Samples>,
    /// Held-out positives, for the report.
    pub held_positives: Option<Samples>,
    /// Held-out negatives.
    pub held_negatives: Option<Samples>,
}

/// How [`calibrate`] splits the request's samples (the same split, for
/// measuring another threshold on the same held-out samples).
///
/// # Errors
/// A holdout fraction outside (0, 1).
pub fn splits(req: &Request<'_>) -> Result<Splits, Error> {
    let (positives, negatives, held_positives, held_negatives) = match &req.holdout {
        Holdout::None => (req.positives.clone(), req.negatives.cloned(), None, None),
        Holdout::Fraction(f) => {
            if !(*f > 0.0 && *f < 1.0) {
                return Err(Error::Argument(format!("--holdout {f} must be strictly between 0 and 1")));
            }
            let (p, hp) = split(req.positives, *f, req.seed, req.block);
            let negs = req.negatives.map(|n| split(n, *f, req.seed ^ 0x5eed, req.block));
            let (n, hn) = negs.map_or((None, None), |(n, hn)| (Some(n), Some(hn)));
            (p, n, Some(hp), hn)
        }
        Holdout::Samples { positives, negatives } => {
            (req.positives.clone(), req.negatives.cloned(), positives.cloned(), negatives.cloned())
        }
    };
    Ok(Splits { positives, negatives, held_positives, held_negatives })
}

/// The share of `samples` that satisfy the request's predicate at
/// `epsilon` (`dist ≤ ε`, or `cos_sim ≥ ε`): a [`Rate`] with its interval.
///
/// # Errors
/// Shapes that do not fit, or a distance that is not finite.
pub fn rate_at(req: &Request<'_>, samples: &Samples, epsilon: f32) -> Result<Rate, Error> {
    let score = if req.metric.is_similarity() { -epsilon } else { epsilon };
    Ok(rate(&scores(req, samples)?, score, false))
}

/// Calibrates: ε, its guarantee, and the report.
///
/// # Errors
/// Too few samples for α, shapes that do not fit, non-finite values or
/// distances, α outside (0, 1).
pub fn calibrate(req: &Request<'_>) -> Result<Calibration, Error> {
    if !(req.alpha > 0.0 && req.alpha < 1.0) {
        return Err(Error::Argument(format!("α = {} must be strictly between 0 and 1", req.alpha)));
    }
    if req.family == 0 {
        return Err(Error::Argument("--family must be at least 1 (the number of calibrated predicates)".into()));
    }
    let Splits { positives, negatives, held_positives: held_pos, held_negatives: held_neg } = splits(req)?;
    let pos = scores(req, &positives)?;
    let neg = negatives.as_ref().map(|n| scores(req, n)).transpose()?;
    // The union bound: each of `family` predicates at α / family.
    let alpha = req.alpha / f64::from(req.family);
    let mut sorted_pos = pos.clone();
    sorted_pos.sort_by(f32::total_cmp);
    let epsilon_score = match req.mode {
        Mode::Recall => {
            let n = sorted_pos.len();
            let k = ((n as f64 + 1.0) * (1.0 - alpha)).ceil() as usize;
            if k > n || n == 0 {
                let need = ((1.0 / alpha) - 1.0).ceil().max(1.0) as usize;
                return Err(Error::TooFew { what: "positives", have: n, need, alpha });
            }
            sorted_pos[k - 1]
        }
        Mode::FalseAccept => {
            let Some(neg) = &neg else {
                return Err(Error::Argument("the false-accept mode needs negatives (--negatives)".into()));
            };
            let mut sorted = neg.clone();
            sorted.sort_by(f32::total_cmp);
            let n = sorted.len();
            let k = ((n as f64 + 1.0) * alpha).floor() as usize;
            if k == 0 {
                let need = ((1.0 / alpha) - 1.0).ceil().max(1.0) as usize;
                return Err(Error::TooFew { what: "negatives", have: n, need, alpha });
            }
            // `score ≤ ε` exactly when `score < k-th smallest negative`.
            below(sorted[k - 1])
        }
    };
    let similarity = req.metric.is_similarity();
    let epsilon = if similarity { -epsilon_score } else { epsilon_score };
    let name = req.metric.name();
    let predicate = if similarity {
        format!("{name}(z, target) >= {epsilon:?}")
    } else {
        format!("{name}(z, target) <= {epsilon:?}")
    };
    // An empty held-out set measures nothing: as if there were none.
    let held_pos_scores = held_pos.as_ref().map(|s| scores(req, s)).transpose()?.filter(|h| !h.is_empty());
    let held_neg_scores = held_neg.as_ref().map(|s| scores(req, s)).transpose()?.filter(|h| !h.is_empty());
    let coverage = match (&held_pos_scores, req.mode) {
        (Some(h), _) => Some(rate(h, epsilon_score, false)),
        // Recall in-sample is the order statistic itself: not worth a number.
        (None, Mode::Recall) => None,
        (None, Mode::FalseAccept) => (!pos.is_empty()).then(|| rate(&pos, epsilon_score, true)),
    };
    let false_accept = match (&held_neg_scores, &neg) {
        (Some(h), _) => Some(rate(h, epsilon_score, false)),
        (None, Some(n)) => Some(rate(n, epsilon_score, req.mode == Mode::FalseAccept)),
        (None, None) => None,
    };
    let nearest_negative = held_neg_scores.iter().chain(neg.iter()).flatten().copied().fold(f32::INFINITY, f32::min);
    let margin = nearest_negative.is_finite().then_some(nearest_negative - epsilon_score);
    let (cmp, fail) = if similarity { ("≥", "<") } else { ("≤", ">") };
    let guarantee = match req.mode {
        Mode::Recall => format!(
            "a new frame that shows the concept satisfies {name} {cmp} ε with probability at least {:.3} (1 − α), over the draw of the {} calibration positives and the new frame",
            1.0 - alpha,
            positives.count()
        ),
        Mode::FalseAccept => format!(
            "a new frame that does not show the concept has {name} {cmp} ε (a false accept; an avoid predicate `{name} {fail} ε` then fires) with probability at most {alpha:.3} (α), over the draw of the {} calibration negatives and the new frame",
            negatives.as_ref().map_or(0, Samples::count)
        ),
    };
    let guarantee = if req.family > 1 {
        format!(
            "{guarantee}; calibrated at α/{k} = {alpha:.4} so that, by the union bound, all {k} predicates of its family keep their guarantees together with probability at least {:.3} (1 − α = 1 − {})",
            1.0 - req.alpha,
            req.alpha,
            k = req.family
        )
    } else {
        guarantee
    };
    let assumption = "the new frame and the calibration samples are exchangeable (e.g. drawn independently from the same distribution); frames of one video are correlated, so calibrate on samples from separate episodes, or thin the frames, for the guarantee to mean what it says".to_string();
    let mut h = Sha256::new();
    h.update(format!("etl-calibrate/{FORMAT};{name};{:?};{};{};", req.mode, req.alpha, req.family).as_bytes());
    h.update(req.target.bytes().collect::<Vec<u8>>());
    h.update(positives.bytes().collect::<Vec<u8>>());
    if let Some(n) = &negatives {
        h.update(n.bytes().collect::<Vec<u8>>());
    }
    Ok(Calibration {
        format: FORMAT,
        epsilon,
        predicate,
        alpha: req.alpha,
        family: req.family,
        alpha_per_predicate: Some(alpha),
        metric: name.to_string(),
        mode: req.mode,
        n_positives: positives.count() as u64,
        n_negatives: negatives.as_ref().map_or(0, |n| n.count() as u64),
        guarantee,
        assumption,
        target_sha256: target_sha256(&req.target.data),
        data_sha256: hex(h.finalize()),
        report: Report { coverage, false_accept, margin },
    })
}

/// The calibration as JSON (pretty, as written to `-o FILE.json`).
pub fn to_json(c: &Calibration) -> String {
    serde_json::to_string_pretty(c).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
}

fn one() -> u32 {
    1
}

/// Reads a calibration file's JSON (formats 1 and 2; a format-1 file is a
/// family of 1).
///
/// # Errors
/// A message for malformed JSON, a missing field or another format version.
pub fn from_json(text: &str) -> Result<Calibration, String> {
    let c: Calibration = serde_json::from_str(text).map_err(|e| format!("not a calibration file: {e}"))?;
    if !(1..=FORMAT).contains(&c.format) {
        return Err(format!("calibration format {} is not one this build reads (1 to {FORMAT})", c.format));
    }
    if c.family == 0 {
        return Err("its family is 0 (it must count the predicates that share α)".into());
    }
    let mut c = c;
    c.alpha_per_predicate.get_or_insert(c.alpha / f64::from(c.family));
    if !c.epsilon.is_finite() {
        return Err("its epsilon is not finite".into());
    }
    Ok(c)
}
