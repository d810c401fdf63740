//! `etlc calibrate`: a predicate's threshold from labelled embeddings, by
//! split conformal prediction (etl_calibrate), written as JSON and printed
//! as a table.

use etl_calibrate::{Calibration, Holdout, Mode, Rate, Request, Samples, calibrate};
use etl_compiler::npy;
use etl_runtime::table::Metric;
use std::io::Write;
use std::path::{Path, PathBuf};

/// What `etlc calibrate` is asked.
#[derive(clap::Args, Debug)]
pub struct CalibrateArgs {
    /// The target (.npy): one embedding `(d,)`, a set `(m, d)`; for chamfer one
    /// patch set `(m, d)` or a set of them `(k, m, d)`.
    #[arg(long, value_name = "FILE")]
    pub target: PathBuf,
    /// Frames that show the concept (.npy, `(n, d)` or `(n, p, d)`).
    #[arg(long, value_name = "FILE", required_unless_present = "trace")]
    pub positives: Option<PathBuf>,
    /// Frames that do not show it.
    #[arg(long, value_name = "FILE")]
    pub negatives: Option<PathBuf>,
    /// Or a whole labelled trace (.npy): frames inside `--labels`' ranges are
    /// the positives, all others the negatives.
    #[arg(long, value_name = "FILE", requires = "labels", conflicts_with_all = ["positives", "negatives"])]
    pub trace: Option<PathBuf>,
    /// Frame ranges that show the concept, one `first,last` per line (inclusive; `#` comments).
    #[arg(long, value_name = "FILE")]
    pub labels: Option<PathBuf>,
    /// Frame ranges to leave out of both sets, in the same format: ambiguous
    /// frames (a shot's first frames), or the frames the target was made from
    /// (they are not new draws: they would make ε look better than it is).
    #[arg(long, value_name = "FILE", requires = "trace")]
    pub ignore: Option<PathBuf>,
    /// The predicate's metric: l1, l2, cos, cos_sim or chamfer.
    #[arg(long, default_value = "l2")]
    pub metric: String,
    /// The miscoverage α: recall ≥ 1 − α (`recall`), or false accepts ≤ α (`false-accept`).
    #[arg(long, default_value_t = 0.1)]
    pub alpha: f64,
    /// How many calibrated predicates share α: each is calibrated at α / K, so
    /// that all K keep their guarantees together with probability ≥ 1 − α (the
    /// union bound). Give every predicate of the family the same K.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub family: u32,
    /// `recall` (reach predicates) or `false-accept` (avoid predicates, from the negatives).
    #[arg(long, default_value = "recall")]
    pub mode: String,
    /// Hold out this fraction of the positives (and negatives) for the report.
    #[arg(long, value_name = "FRACTION", conflicts_with_all = ["holdout_positives", "holdout_negatives"])]
    pub holdout: Option<f64>,
    /// Held-out positives (.npy) for the report.
    #[arg(long, value_name = "FILE")]
    pub holdout_positives: Option<PathBuf>,
    /// Held-out negatives (.npy) for the report.
    #[arg(long, value_name = "FILE")]
    pub holdout_negatives: Option<PathBuf>,
    /// Seeds the holdout split.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// With `--holdout`: hold out whole blocks of this many consecutive
    /// samples (frames, with `--trace`), so that held-out frames are not the
    /// near-copies of calibration frames that their neighbours in a video are.
    #[arg(long, value_name = "FRAMES", default_value_t = 1, requires = "holdout")]
    pub holdout_block: usize,
    /// Where to write the calibration (.json).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,
}

/// Every input file the command reads (its output may be none of them).
pub fn inputs(args: &CalibrateArgs) -> Vec<PathBuf> {
    [
        &Some(args.target.clone()),
        &args.positives,
        &args.negatives,
        &args.trace,
        &args.labels,
        &args.ignore,
        &args.holdout_positives,
        &args.holdout_negatives,
    ]
    .into_iter()
    .flatten()
    .cloned()
    .collect()
}

/// An `.npy` of samples: its floats and its shape after the first axis.
fn samples(path: &Path) -> Result<(Samples, Vec<usize>), String> {
    let a = npy::load_npy(path)?;
    let [n, rest @ ..] = a.shape.as_slice() else {
        return Err(format!("{}: a 0-d array holds no samples", path.display()));
    };
    if *n == 0 || rest.is_empty() {
        return Err(format!("{}: expected (n, d) or (n, p, d), found {}", path.display(), a.shape_text()));
    }
    let len = rest.iter().product();
    Samples::new(len, a.data).map(|s| (s, rest.to_vec())).map_err(|e| format!("{}: {e}", path.display()))
}

/// Frame ranges from a labels file: `first,last` per line, inclusive.
fn label_ranges(path: &Path, frames: usize) -> Result<Vec<bool>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let mut positive = vec![false; frames];
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() || line.starts_with(|c: char| c.is_ascii_alphabetic()) {
            continue; // blank, a comment, or a header such as `first,last`
        }
        let at = || format!("{}:{}", path.display(), i + 1);
        let (a, b) = line.split_once(',').ok_or_else(|| format!("{}: expected `first,last`, found `{line}`", at()))?;
        let parse =
            |s: &str| s.trim().parse::<usize>().map_err(|_| format!("{}: `{}` is not a frame number", at(), s.trim()));
        let (first, last) = (parse(a)?, parse(b)?);
        if first > last || last >= frames {
            return Err(format!("{}: frames {first}..={last} do not fit the trace's {frames} frames", at()));
        }
        positive[first..=last].iter_mut().for_each(|p| *p = true);
    }
    Ok(positive)
}

/// The trace's frames split by `positive`, leaving out the `ignored` ones.
fn split_trace(trace: &Samples, positive: &[bool], ignored: &[bool]) -> Result<(Samples, Samples), String> {
    let pick = |want: bool| {
        let data: Vec<f32> = (0..trace.count())
            .filter(|&i| positive[i] == want && !ignored[i])
            .flat_map(|i| trace.sample(i).to_vec())
            .collect();
        Samples::new(trace.sample_len(), data).map_err(|e| e.to_string())
    };
    Ok((pick(true)?, pick(false)?))
}

/// `etlc calibrate`: computes, writes `output` (atomically), prints the table.
///
/// # Errors
/// A message for bad arguments, files or data.
pub fn run(out: &mut dyn Write, args: &CalibrateArgs) -> Result<(), String> {
    let metric = Metric::from_name(&args.metric).ok_or_else(|| {
        let names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
        format!("unknown metric `{}` (one of {})", args.metric, names.join(", "))
    })?;
    let mode = match args.mode.as_str() {
        "recall" => Mode::Recall,
        "false-accept" => Mode::FalseAccept,
        other => return Err(format!("unknown mode `{other}` (recall or false-accept)")),
    };
    let target = npy::load_npy(&args.target)?;
    let (positives, negatives) = match (&args.trace, &args.positives) {
        (Some(trace), _) => {
            let (trace, _) = samples(trace)?;
            let labels = args.labels.as_ref().ok_or("--trace needs --labels")?;
            let positive = label_ranges(labels, trace.count())?;
            let ignored = match &args.ignore {
                Some(path) => label_ranges(path, trace.count())?,
                None => vec![false; trace.count()],
            };
            let (p, n) = split_trace(&trace, &positive, &ignored)?;
            // An avoid predicate's concept may never appear in the trace: its
            // negatives alone choose ε. A reach predicate needs positives.
            if p.count() == 0 && mode == Mode::Recall {
                return Err("the labels mark no frame (that is not ignored) as showing the concept".into());
            }
            (p, (n.count() > 0).then_some(n))
        }
        (None, Some(p)) => (samples(p)?.0, args.negatives.as_deref().map(samples).transpose()?.map(|s| s.0)),
        (None, None) => return Err("give --positives, or --trace with --labels".into()),
    };
    // The target's layout as the metric reads it, from its shape.
    let (members, cols) = etl_calibrate::target_layout(metric, &target.shape)?;
    let target = Samples::new(target.data.len() / members.max(1), target.data).map_err(|e| format!("target: {e}"))?;
    let holdout_p = args.holdout_positives.as_deref().map(samples).transpose()?.map(|s| s.0);
    let holdout_n = args.holdout_negatives.as_deref().map(samples).transpose()?.map(|s| s.0);
    let holdout = match args.holdout {
        Some(f) => Holdout::Fraction(f),
        None if holdout_p.is_some() || holdout_n.is_some() => {
            Holdout::Samples { positives: holdout_p.as_ref(), negatives: holdout_n.as_ref() }
        }
        None => Holdout::None,
    };
    let request = Request {
        target: &target,
        target_members: members,
        cols,
        metric,
        alpha: args.alpha,
        family: args.family,
        mode,
        positives: &positives,
        negatives: negatives.as_ref(),
        holdout,
        seed: args.seed,
        block: args.holdout_block,
    };
    let c = calibrate(&request).map_err(|e| e.to_string())?;
    crate::output::write_bytes(&args.output, etl_calibrate::to_json(&c).as_bytes())?;
    let _ = write!(out, "{}", table(&c));
    let _ = writeln!(out, "wrote {}", args.output.display());
    Ok(())
}

fn rate_text(r: &Option<Rate>) -> String {
    match r {
        None => "—".into(),
        Some(r) => format!(
            "{:.3} ({} of {}; 95 % CI {:.3}–{:.3}){}",
            r.rate,
            r.hits,
            r.n,
            r.low,
            r.high,
            if r.in_sample { ", in-sample" } else { "" }
        ),
    }
}

/// The calibration as a Markdown table.
pub fn table(c: &Calibration) -> String {
    let mode = match c.mode {
        Mode::Recall => "recall ≥ 1 − α",
        Mode::FalseAccept => "false accepts ≤ α",
    };
    let margin = c.report.margin.map_or("—".into(), |m| format!("{m:.4}"));
    let alpha = if c.family > 1 {
        format!(
            "{} over a family of {} (each at {:.4})",
            c.alpha,
            c.family,
            c.alpha_per_predicate.unwrap_or(c.alpha / f64::from(c.family))
        )
    } else {
        c.alpha.to_string()
    };
    format!(
        "| | |\n|---|---|\n| ε | {} |\n| predicate | `{}` |\n| guarantee | {mode}, α = {} |\n| calibration samples | {} positives, {} negatives |\n| held-out coverage | {} |\n| false accepts | {} |\n| nearest negative beyond ε | {margin} |\n\n{}\nassuming {}\n",
        c.epsilon,
        c.predicate,
        alpha,
        c.n_positives,
        c.n_negatives,
        rate_text(&c.report.coverage),
        rate_text(&c.report.false_accept),
        c.guarantee,
        c.assumption
    )
}
