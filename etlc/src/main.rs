//! `etlc`: check, compile, inspect and run Embedding Temporal Logic specs.
//! Run `etlc --help` for the commands.

use std::process::ExitCode;

fn main() -> ExitCode {
    let code = etlc::cli::run(std::env::args_os(), &mut std::io::stdout(), &mut std::io::stderr());
    ExitCode::from(code)
}
