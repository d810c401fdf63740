//! What a user types: `etlc`'s commands, their arguments and flags (clap).
//! What each command does is in the parent module, one method each.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "etlc", version, about = "Embedding Temporal Logic: check, compile and monitor specs", long_about = None)]
#[command(
    after_help = "Examples:\n  etlc check examples/reach_avoid/spec.etl\n  etlc compile examples/reach_avoid/spec.etl -o spec.etlm\n  etlc rust examples/reach_avoid/spec.etl -o spec_monitor.rs\n  etlc run spec.etlm --trace examples/reach_avoid/trace.npy\n  etlc eval examples/reach_avoid/spec.etl --trace examples/reach_avoid/trace.npy\n  etlc plot examples/bikes/visit.etl --trace examples/bikes/trace.npy -o bikes.png"
)]
pub(super) struct Cli {
    #[command(subcommand)]
    pub(super) command: Command,
    /// The most monitor state a spec may need (with early verdicts, the larger
    /// mode): `compile` refuses a spec over it at the operator responsible,
    /// `run` and `monitor` a table over it before allocating. Bytes, or with
    /// KiB, MiB or GiB.
    #[arg(long, global = true, value_name = "SIZE", default_value = "64MiB", value_parser = parse_size)]
    pub(super) max_state: u64,
}

/// `64MiB`, `1GiB`, `512KiB` or a number of bytes.
pub(super) fn parse_size(text: &str) -> Result<u64, String> {
    let split = text.find(|c: char| !c.is_ascii_digit()).unwrap_or(text.len());
    let (digits, unit) = text.split_at(split);
    let n: u64 = digits.parse().map_err(|_| format!("`{text}` is not a size (e.g. 64MiB, 1GiB, 4096)"))?;
    let scale: u64 = match unit.trim() {
        "" | "B" => 1,
        "KiB" | "K" | "KB" => 1 << 10,
        "MiB" | "M" | "MB" => 1 << 20,
        "GiB" | "G" | "GB" => 1 << 30,
        other => return Err(format!("unknown unit `{other}` in `{text}` (KiB, MiB or GiB)")),
    };
    n.checked_mul(scale).ok_or_else(|| format!("`{text}` is too large"))
}

#[derive(Subcommand)]
pub(super) enum Command {
    /// Parse and check a spec; report every problem with its location.
    Check(CheckArgs),
    /// Compile a spec into a monitor table and print the memory it needs.
    Compile(CompileArgs),
    /// Write a spec's table and its steady pass as a Rust module (for firmware: no
    /// table file, no per-node dispatch; see etl_runtime::compiled).
    Rust(RustArgs),
    /// List a table's inputs, targets, nodes (with delays and state) and specs.
    Dump(DumpArgs),
    /// Score a recorded trace with the reference evaluator (unbounded operators allowed).
    Eval(EvalArgs),
    /// Run the streaming monitor over a recorded trace, frame by frame.
    Run(RunArgs),
    /// Say why ρ(spec, t) has its value: the chain from the spec down to one
    /// predicate at one frame (the operand or frame that decides at each step).
    Explain(crate::explain_cli::ExplainArgs),
    /// Plot ρ(t) of each spec and of its predicates over a recorded trace (PNG or SVG),
    /// and print each spec's score with the frames where its goals are first reached.
    #[cfg(feature = "plot")]
    Plot(PlotArgs),
    /// Choose a predicate's threshold from labelled embeddings (split conformal
    /// prediction): ε with a recall (or false-accept) guarantee, its held-out
    /// coverage and false accepts, as JSON and as a table.
    Calibrate(crate::calibrate_cli::CalibrateArgs),
    /// Learn a world model (a small MLP, and a ridge model to compare) from random
    /// rollouts in a world like examples/world; print its one- and k-step prediction error.
    TrainWorld(crate::plan_cli::TrainArgs),
    /// Plan an episode in a world with a learned model (receding horizon): print each
    /// step's action, the predicted and the actual robustness.
    Plan(crate::plan_cli::PlanArgs),
    /// Monitor frames arriving over iceoryx2 shared memory (service `<prefix>/frames`);
    /// print verdicts as CSV and publish them on `<prefix>/verdicts`. Ctrl-C stops it
    /// with a summary.
    #[cfg(feature = "iceoryx2")]
    Monitor(MonitorArgs),
    /// Publish a recorded trace over iceoryx2 as the perception process would.
    #[cfg(feature = "iceoryx2")]
    Replay(ReplayArgs),
}

#[derive(clap::Args)]
pub(super) struct CheckArgs {
    /// The spec file (.etl).
    pub(super) spec: PathBuf,
    /// Accept unbounded future operators (for `eval` on finite traces).
    #[arg(long)]
    pub(super) offline: bool,
}

#[derive(clap::Args)]
pub(super) struct CompileArgs {
    /// The spec file (.etl).
    pub(super) spec: PathBuf,
    /// Where to write the table.
    #[arg(short, long, value_name = "FILE")]
    pub(super) output: PathBuf,
}

#[derive(clap::Args)]
pub(super) struct RustArgs {
    /// A spec (.etl, compiled first) or a table (.etlm).
    pub(super) file: PathBuf,
    /// Where to write the module (.rs).
    #[arg(short, long, value_name = "FILE")]
    pub(super) output: PathBuf,
    /// Leave the table out (`PASS` only): the firmware loads the .etlm file, whose
    /// targets may then change without generating code again.
    #[arg(long)]
    pub(super) pass_only: bool,
}

#[derive(clap::Args)]
pub(super) struct DumpArgs {
    /// A spec (.etl, compiled first) or a table (.etlm).
    pub(super) file: PathBuf,
}

#[derive(clap::Args)]
pub(super) struct EvalArgs {
    /// The spec file (.etl).
    pub(super) spec: PathBuf,
    #[command(flatten)]
    pub(super) out: Output,
}

#[derive(clap::Args)]
pub(super) struct RunArgs {
    /// A spec (.etl, compiled first) or a table (.etlm).
    pub(super) file: PathBuf,
    /// Also print early verdicts on stderr, as they happen: for each spec and
    /// time t, the first frame at which the sign of ρ(t) is certain, with its
    /// bounds (`frame,spec,t,lo,hi,verdict`). The CSV on stdout is unchanged.
    #[arg(long)]
    pub(super) early: bool,
    /// Also print on stderr, for each violation — each run of times t with
    /// ρ(t) < 0, at its first t — the comparison and the frame that decide it
    /// (the monitor's witness; `etlc explain` gives the whole chain); with
    /// `--early`, each early verdict's line ends with the frame and comparison
    /// that decided it.
    #[arg(long)]
    pub(super) explain: bool,
    /// Also write each spec's final ρ(t) as an MCAP log (`std_msgs/msg/Float32`
    /// on `/etl/rho/<spec>`, at frame t's time: an MCAP trace's log time, else
    /// t / rate), to open beside the robot's own log.
    #[arg(long, value_name = "FILE.mcap")]
    pub(super) mcap_out: Option<PathBuf>,
    #[command(flatten)]
    pub(super) out: Output,
}

#[cfg(feature = "plot")]
#[derive(clap::Args)]
pub(super) struct PlotArgs {
    /// The spec file (.etl).
    pub(super) spec: PathBuf,
    /// The trace (.npy, .npz or .csv, as for `eval`).
    #[arg(long, value_name = "FILE")]
    pub(super) trace: PathBuf,
    /// The picture: `.png` or `.svg`.
    #[arg(short, long, value_name = "FILE")]
    pub(super) output: PathBuf,
    /// Plot only these specs (repeatable; default: all).
    #[arg(long = "only", value_name = "SPEC")]
    pub(super) only: Vec<String>,
    /// Width in pixels.
    #[arg(long, default_value_t = 1000)]
    pub(super) width: u32,
    /// Height of each spec's panel in pixels.
    #[arg(long, default_value_t = 260)]
    pub(super) panel_height: u32,
}

#[cfg(feature = "iceoryx2")]
#[derive(clap::Args)]
pub(super) struct MonitorArgs {
    /// A spec (.etl, compiled first) or a table (.etlm).
    pub(super) file: PathBuf,
    /// Service-name prefix.
    #[arg(long, default_value = etl_runtime::transport::DEFAULT_PREFIX)]
    pub(super) service: String,
    /// Also report early verdicts.
    #[arg(long)]
    pub(super) early: bool,
    /// Give every final verdict its witness: the comparison and frame its
    /// value comes from (two more CSV columns; the records' witness fields).
    #[arg(long)]
    pub(super) explain: bool,
    /// Frames queued for the monitor; when it falls behind, the oldest are dropped
    /// (and reported as a gap).
    #[arg(long, default_value_t = 64)]
    pub(super) buffer: usize,
    /// Exit after this many seconds without a frame.
    #[arg(long, value_name = "SECONDS")]
    pub(super) exit_after_idle: Option<f64>,
}

#[cfg(feature = "iceoryx2")]
#[derive(clap::Args)]
pub(super) struct ReplayArgs {
    /// The trace (.npy, .npz, .csv or .mcap).
    pub(super) trace: PathBuf,
    /// The spec or table the frames are for (their layout; required for .npz, .csv and .mcap).
    #[arg(long)]
    pub(super) spec: Option<PathBuf>,
    /// Frames per second (0: as fast as possible). Default: the spec's `rate`
    /// (so an MCAP log plays at its own pace, its dropped frames as gaps), else 30.
    #[arg(long)]
    pub(super) rate: Option<f64>,
    /// Service-name prefix.
    #[arg(long, default_value = etl_runtime::transport::DEFAULT_PREFIX)]
    pub(super) service: String,
    /// The frames service's queue size (must match the monitor's).
    #[arg(long, default_value_t = 64)]
    pub(super) buffer: usize,
    /// Seconds to keep publishing resources alive after the last frame.
    #[arg(long, default_value_t = 0.5)]
    pub(super) linger: f64,
}

#[derive(clap::Args)]
pub(super) struct Output {
    /// The trace: .npy (one input, n × dims), .npz (one array per input name), .csv (scalar inputs by column)
    /// or .mcap (a robot log: one topic per input, named like it).
    #[arg(long, value_name = "FILE")]
    pub(super) trace: PathBuf,
    /// Exit with status 1 if any spec's satisfaction score ρ(0) is negative
    /// (or unknown, because frame 0 was rejected).
    #[arg(long)]
    pub(super) fail_on_violation: bool,
    /// Stop with an error (status 2) at the first frame the monitor rejects
    /// (NaN or infinite values, a broken declaration, a distance that
    /// overflows) instead of treating it as missing and going on.
    #[arg(long)]
    pub(super) fail_on_bad_frame: bool,
    /// Do not print the per-spec summary on stderr.
    #[arg(short, long)]
    pub(super) quiet: bool,
}
