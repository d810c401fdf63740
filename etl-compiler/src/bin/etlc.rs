//! `etlc`: check, compile, inspect and run Embedding Temporal Logic specs.

use clap::{Parser, Subcommand};
use etl_compiler::diagnostic::{Diagnostic, render};
use etl_compiler::{AlignedBytes, check_source, dump, hir, lower, reference, trace};
use etl_runtime::table::InputKind;
use etl_runtime::{Monitor, MonitorTable};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "etlc", version, about = "Embedding Temporal Logic: check, compile and monitor specs", long_about = None)]
#[command(after_help = "Examples:\n  etlc check examples/reach_avoid/spec.etl\n  etlc compile examples/reach_avoid/spec.etl -o spec.etlm\n  etlc run spec.etlm --trace examples/reach_avoid/trace.npy\n  etlc eval examples/reach_avoid/spec.etl --trace examples/reach_avoid/trace.npy")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Parse and check a spec; report every problem with its location.
    Check {
        /// The spec file (.etl).
        spec: PathBuf,
        /// Accept unbounded future operators (for `eval` on finite traces).
        #[arg(long)]
        offline: bool,
    },
    /// Compile a spec into a monitor table and print the memory it needs.
    Compile {
        /// The spec file (.etl).
        spec: PathBuf,
        /// Where to write the table.
        #[arg(short, long, value_name = "FILE")]
        output: PathBuf,
    },
    /// List a table's inputs, targets, nodes (with delays and state) and specs.
    Dump {
        /// A spec (.etl, compiled first) or a table (.etlm).
        file: PathBuf,
    },
    /// Score a recorded trace with the reference evaluator (unbounded operators allowed).
    Eval {
        /// The spec file (.etl).
        spec: PathBuf,
        #[command(flatten)]
        out: Output,
    },
    /// Run the streaming monitor over a recorded trace, frame by frame.
    Run {
        /// A spec (.etl, compiled first) or a table (.etlm).
        file: PathBuf,
        #[command(flatten)]
        out: Output,
    },
}

#[derive(clap::Args)]
struct Output {
    /// The trace: .npy (one input, n × dims), .npz (one array per input name) or .csv (scalar inputs by column).
    #[arg(long, value_name = "FILE")]
    trace: PathBuf,
    /// Exit with status 1 if any spec's satisfaction score ρ(0) is negative.
    #[arg(long)]
    fail_on_violation: bool,
    /// Do not print the per-spec summary on stderr.
    #[arg(short, long)]
    quiet: bool,
}

/// A failure already explained to the user.
struct Reported;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(code) => code,
        Err(Reported) => ExitCode::from(2),
    }
}

fn fail(message: impl std::fmt::Display) -> Reported {
    eprintln!("error: {message}");
    Reported
}

fn read_source(path: &Path) -> Result<String, Reported> {
    std::fs::read_to_string(path).map_err(|e| fail(format_args!("cannot read `{}`: {e}", path.display())))
}

fn report(path: &Path, src: &str, diagnostics: &[Diagnostic]) {
    eprint!("{}", render(&path.display().to_string(), src, diagnostics));
}

fn spec_dir(path: &Path) -> &Path {
    path.parent().unwrap_or(Path::new("."))
}

/// Parses and checks a spec, printing warnings, or every diagnostic on failure.
fn checked(path: &Path) -> Result<(String, hir::Program), Reported> {
    let src = read_source(path)?;
    match check_source(&src, spec_dir(path)) {
        Ok(program) => Ok((src, program)),
        Err(diagnostics) => {
            report(path, &src, &diagnostics);
            let n = diagnostics.iter().filter(|d| d.is_error()).count();
            Err(fail(format_args!("`{}` has {n} error{}", path.display(), if n == 1 { "" } else { "s" })))
        }
    }
}

fn compiled(path: &Path) -> Result<Vec<u32>, Reported> {
    let (src, program) = checked(path)?;
    lower::lower(&program).map_err(|diagnostics| {
        report(path, &src, &diagnostics);
        fail(format_args!("`{}` cannot be compiled into a streaming monitor", path.display()))
    })
}

/// Table bytes from a spec (compiled now) or a table file.
fn table_bytes(path: &Path) -> Result<AlignedBytes, Reported> {
    if path.extension().is_some_and(|e| e == "etl") {
        let words = compiled(path)?;
        return Ok(AlignedBytes::new(bytemuck::cast_slice(&words)));
    }
    let bytes = std::fs::read(path).map_err(|e| fail(format_args!("cannot read `{}`: {e}", path.display())))?;
    Ok(AlignedBytes::new(&bytes))
}

fn load_table<'a>(path: &Path, bytes: &'a AlignedBytes) -> Result<MonitorTable<'a>, Reported> {
    MonitorTable::from_bytes(bytes.bytes())
        .map(|(t, _)| t)
        .map_err(|e| fail(format_args!("`{}` is not a valid monitor table: {e}", path.display())))
}

fn run(command: Command) -> Result<ExitCode, Reported> {
    match command {
        Command::Check { spec, offline } => {
            let (src, program) = checked(&spec)?;
            if !offline {
                if let Err(diagnostics) = lower::lower(&program) {
                    report(&spec, &src, &diagnostics);
                    return Err(fail("the spec cannot be monitored on a stream (pass --offline to check it for `etlc eval`)"));
                }
            }
            println!("{}: ok, {} spec{}", spec.display(), program.specs.len(), if program.specs.len() == 1 { "" } else { "s" });
            Ok(ExitCode::SUCCESS)
        }
        Command::Compile { spec, output } => {
            let words = compiled(&spec)?;
            let bytes: &[u8] = bytemuck::cast_slice(&words);
            std::fs::write(&output, bytes).map_err(|e| fail(format_args!("cannot write `{}`: {e}", output.display())))?;
            let aligned = AlignedBytes::new(bytes);
            let table = load_table(&output, &aligned)?;
            println!("wrote {}", output.display());
            print!("{}", dump::memory_report(&table));
            Ok(ExitCode::SUCCESS)
        }
        Command::Dump { file } => {
            let bytes = table_bytes(&file)?;
            let table = load_table(&file, &bytes)?;
            print!("{}", dump::dump(&table));
            Ok(ExitCode::SUCCESS)
        }
        Command::Eval { spec, out } => {
            let (_, program) = checked(&spec)?;
            let inputs: Vec<(String, InputKind)> = program.inputs.iter().map(|i| (i.name.clone(), i.kind)).collect();
            let trace = trace::load(&out.trace, &inputs).map_err(|e| fail(format_args!("{}: {e}", out.trace.display())))?;
            let values = reference::evaluate_all(&program, &trace);
            let names: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
            emit(&names, &values, &out)
        }
        Command::Run { file, out } => {
            let bytes = table_bytes(&file)?;
            let table = load_table(&file, &bytes)?;
            let inputs: Vec<(String, InputKind)> = table.inputs().map(|i| (i.name.to_string(), i.kind)).collect();
            let trace = trace::load(&out.trace, &inputs).map_err(|e| fail(format_args!("{}: {e}", out.trace.display())))?;
            let values = stream(table, &trace)?;
            let names: Vec<&str> = table.specs().map(|s| s.name).collect();
            emit(&names, &values, &out)
        }
    }
}

/// Runs the monitor over the trace; `result[spec][t]`.
fn stream(table: MonitorTable<'_>, trace: &trace::Trace) -> Result<Vec<Vec<f32>>, Reported> {
    let mut state = vec![0u32; table.state_words()];
    let mut monitor = Monitor::new(table, &mut state).map_err(fail)?;
    let mut values = vec![vec![f32::NAN; trace.len()]; table.spec_count()];
    let mut put = |v: etl_runtime::Verdict| values[v.spec.index()][v.t as usize] = v.rho;
    for (t, frame) in trace.frames().enumerate() {
        match monitor.step(frame) {
            Ok(verdicts) => verdicts.for_each(&mut put),
            Err(e) => return Err(fail(format_args!("frame {t}: {e}"))),
        }
    }
    monitor.finish().for_each(&mut put);
    Ok(values)
}

/// Prints the CSV (and a summary on stderr); the exit status follows `--fail-on-violation`.
fn emit(names: &[&str], values: &[Vec<f32>], out: &Output) -> Result<ExitCode, Reported> {
    let n = values.first().map_or(0, Vec::len);
    let stdout = io::stdout();
    let mut w = io::BufWriter::new(stdout.lock());
    let mut write = || -> io::Result<()> {
        writeln!(w, "t,{}", names.join(","))?;
        for t in 0..n {
            write!(w, "{t}")?;
            for spec in values {
                write!(w, ",{}", spec[t])?;
            }
            writeln!(w)?;
        }
        w.flush()
    };
    if let Err(e) = write() {
        if e.kind() != io::ErrorKind::BrokenPipe {
            return Err(fail(format_args!("cannot write the output: {e}")));
        }
    }
    let mut violated = false;
    for (name, spec) in names.iter().zip(values) {
        let Some(&rho0) = spec.first() else { continue };
        violated |= rho0 < 0.0;
        if !out.quiet {
            let verdict = if rho0 > 0.0 {
                "satisfied"
            } else if rho0 < 0.0 {
                "violated"
            } else {
                "on the boundary"
            };
            eprintln!("spec `{name}`: ρ(0) = {rho0} ({verdict})");
        }
    }
    if n == 0 && !out.quiet {
        eprintln!("the trace has no frames: no scores");
    }
    Ok(if violated && out.fail_on_violation { ExitCode::from(1) } else { ExitCode::SUCCESS })
}
