//! `etlc explain`: why ρ(spec, t) has its value, from the spec down to one
//! predicate at one frame (etl_compiler::reference::explain), as text or as
//! JSON lines.

use etl_compiler::reference::explain::Explanation;
use std::path::PathBuf;

/// What `etlc explain` is asked.
#[derive(clap::Args, Debug)]
pub struct ExplainArgs {
    /// The spec file (.etl).
    pub file: PathBuf,
    /// The trace (.npy, .npz or .csv, as for `eval`).
    #[arg(long, value_name = "FILE")]
    pub trace: PathBuf,
    /// Explain only this spec (default: every spec).
    #[arg(long = "spec", value_name = "NAME")]
    pub only: Option<String>,
    /// The time t of ρ(spec, t).
    #[arg(long = "t", value_name = "T", default_value_t = 0)]
    pub t: usize,
    /// Print one JSON object per spec and line (`spec`, `t`, `rho`, `verdict`,
    /// `path`, `witness`) instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The explanations as the command prints them.
pub fn render(explanations: &[Explanation], json: bool) -> String {
    let mut s = String::new();
    for e in explanations {
        if json {
            s.push_str(&serde_json::to_string(e).unwrap_or_else(|err| format!("{{\"error\": \"{err}\"}}")));
            s.push('\n');
        } else {
            s.push_str(&e.to_string());
        }
    }
    s
}
