//! The `etlc` command line, as a library function so tests can run it in-process.
//!
//! ```
//! let mut out = Vec::new();
//! let mut err = Vec::new();
//! let code = etlc::cli::run(["etlc", "--version"], &mut out, &mut err);
//! assert_eq!(code, 0);
//! assert!(String::from_utf8(out).unwrap().starts_with("etlc "));
//! ```

mod args;
mod rejected;
mod score;

#[cfg(feature = "plot")]
use args::PlotArgs;
use args::{CheckArgs, Cli, Command, CompileArgs, DumpArgs, RustArgs};
#[cfg(feature = "iceoryx2")]
use args::{MonitorArgs, ReplayArgs};
use clap::Parser;
use etl_compiler::diagnostic::{Diagnostic, render};
use etl_compiler::limits::MAX_DIAGNOSTICS;
use etl_compiler::{AlignedBytes, analyze, codegen, dump, hir, lower, reference, trace};
use etl_runtime::table::InputKind;
use etl_runtime::{MonitorTable, Options};
use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A failure already explained to the user.
struct Reported;

/// Exit status: success.
pub const EXIT_OK: u8 = 0;
/// Exit status: `--fail-on-violation` and a spec's ρ(0) < 0.
pub const EXIT_VIOLATION: u8 = 1;
/// Exit status: bad input (spec, table, trace, arguments) or I/O failure.
pub const EXIT_ERROR: u8 = 2;

/// Runs `etlc` with `args` (the first is the program name), writing results to
/// `stdout` and diagnostics to `stderr`; returns the exit status.
pub fn run<I, T>(args: I, stdout: &mut dyn Write, stderr: &mut dyn Write) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let text = e.render().to_string();
            return if e.use_stderr() {
                let _ = write!(stderr, "{text}");
                EXIT_ERROR
            } else {
                let _ = write!(stdout, "{text}");
                EXIT_OK
            };
        }
    };
    let mut io = Io { out: stdout, err: stderr, max_state: cli.max_state, read: vec![] };
    match io.command(cli.command) {
        Ok(code) => code,
        Err(Reported) => EXIT_ERROR,
    }
}

struct Io<'a> {
    out: &'a mut dyn Write,
    err: &'a mut dyn Write,
    /// `--max-state`, in bytes.
    max_state: u64,
    /// Every file this command has read (spec, targets, table, trace), which
    /// its outputs must not overwrite.
    read: Vec<PathBuf>,
}

fn spec_dir(path: &Path) -> &Path {
    path.parent().unwrap_or(Path::new("."))
}

impl Io<'_> {
    fn fail(&mut self, message: impl std::fmt::Display) -> Reported {
        let _ = writeln!(self.err, "error: {message}");
        Reported
    }

    /// Writes `output` atomically, unless it is a file this command read.
    fn write_output(&mut self, output: &Path, bytes: &[u8]) -> Result<(), Reported> {
        self.check_output(output)?;
        crate::output::write_bytes(output, bytes).map_err(|e| self.fail(e))
    }

    /// Refuses an output that is one of the files this command read.
    fn check_output(&mut self, output: &Path) -> Result<(), Reported> {
        let read = std::mem::take(&mut self.read);
        let verdict = crate::output::refuse_inputs(output, read.iter().map(PathBuf::as_path));
        self.read = read;
        verdict.map_err(|e| self.fail(e))
    }

    fn read_source(&mut self, path: &Path) -> Result<String, Reported> {
        self.read.push(path.to_path_buf());
        let bytes =
            std::fs::read(path).map_err(|e| self.fail(format_args!("cannot read `{}`: {e}", path.display())))?;
        self.source_text(path, bytes)
    }

    /// A spec file's text, or where it stops being UTF-8 text.
    fn source_text(&mut self, path: &Path, bytes: Vec<u8>) -> Result<String, Reported> {
        if bytes.starts_with(&etl_runtime::table::LABEL) {
            return Err(self.fail(format_args!(
                "`{}` is a monitor table, not a spec (`etlc dump` shows what it holds)",
                path.display()
            )));
        }
        String::from_utf8(bytes).map_err(|e| {
            let valid = &e.as_bytes()[..e.utf8_error().valid_up_to()];
            let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
            let start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            let column = String::from_utf8_lossy(&valid[start..]).chars().count() + 1;
            let byte = e.as_bytes()[valid.len()];
            self.fail(format_args!(
                "{}:{line}:{column}: byte {byte:#04x} is not UTF-8: a spec is UTF-8 text",
                path.display()
            ))
        })
    }

    /// Prints the first [`MAX_DIAGNOSTICS`] diagnostics and counts the rest.
    fn report(&mut self, path: &Path, src: &str, diagnostics: &[Diagnostic]) {
        let mut shown = diagnostics.to_vec();
        etl_compiler::diagnostic::cap(&mut shown, MAX_DIAGNOSTICS);
        let _ = write!(self.err, "{}", render(&path.display().to_string(), src, &shown));
    }

    /// Parses and checks a spec; prints every diagnostic on failure.
    fn checked(&mut self, path: &Path) -> Result<(String, hir::Program), Reported> {
        let src = self.read_source(path)?;
        self.checked_source(path, src)
    }

    /// [`Io::checked`] for a spec already read.
    fn checked_source(&mut self, path: &Path, src: String) -> Result<(String, hir::Program), Reported> {
        let (program, diagnostics) = analyze(&src, spec_dir(path));
        self.report(path, &src, &diagnostics);
        if let Some(program) = &program {
            self.read.extend(program.targets.iter().map(|t| t.path.clone()));
        }
        match program {
            Some(program) => Ok((src, program)),
            None => {
                let n = diagnostics.iter().filter(|d| d.is_error()).count();
                Err(self.fail(format_args!("`{}` has {n} error{}", path.display(), if n == 1 { "" } else { "s" })))
            }
        }
    }

    fn compiled(&mut self, path: &Path) -> Result<Vec<u32>, Reported> {
        let src = self.read_source(path)?;
        self.compiled_source(path, src)
    }

    /// [`Io::compiled`] for a spec already read.
    fn compiled_source(&mut self, path: &Path, src: String) -> Result<Vec<u32>, Reported> {
        let (src, program) = self.checked_source(path, src)?;
        lower::lower_with_limit(&program, self.max_state).map_err(|diagnostics| {
            self.report(path, &src, &diagnostics);
            self.fail(format_args!("`{}` cannot be compiled into a streaming monitor", path.display()))
        })
    }

    /// Table bytes from a table file, or from a spec compiled now — told
    /// apart by their content (a table starts with its label), whatever the
    /// file is called (`C.ETL`, `spec.txt`); a `.etlm` file is always taken
    /// for a table, so that a damaged one is reported as such.
    fn table_bytes(&mut self, path: &Path) -> Result<AlignedBytes, Reported> {
        let bytes =
            std::fs::read(path).map_err(|e| self.fail(format_args!("cannot read `{}`: {e}", path.display())))?;
        self.read.push(path.to_path_buf());
        let named_table = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("etlm"));
        if named_table || bytes.starts_with(&etl_runtime::table::LABEL) {
            return Ok(AlignedBytes::new(&bytes));
        }
        let src = self.source_text(path, bytes)?;
        let words = self.compiled_source(path, src)?;
        Ok(AlignedBytes::new(bytemuck::cast_slice(&words)))
    }

    fn load_table<'a>(&mut self, path: &Path, bytes: &'a AlignedBytes) -> Result<MonitorTable<'a>, Reported> {
        MonitorTable::from_bytes(bytes.bytes())
            .map(|(t, _)| t)
            .map_err(|e| self.fail(format_args!("`{}` is not a valid monitor table: {e}", path.display())))
    }

    /// Zeroed monitor state for `table`, unless it needs more than `--max-state`
    /// (a table written with a larger limit, or crafted).
    fn state_for(&mut self, table: &MonitorTable<'_>, options: Options) -> Result<Vec<u32>, Reported> {
        let words = table.state_words_for(options);
        let bytes = words as u64 * 4;
        let limit = self.max_state;
        if bytes > limit {
            let mode = match (options.early, options.witnesses) {
                (false, false) => "",
                (true, false) => " with early verdicts",
                (false, true) => " with witnesses",
                (true, true) => " with early verdicts and witnesses",
            };
            return Err(self.fail(format_args!(
                "the table needs {bytes} bytes of monitor state{mode}, over the limit of {limit} (raise it with --max-state)"
            )));
        }
        Ok(vec![0u32; words])
    }

    /// Runs one command: each is a method of its own below.
    fn command(&mut self, command: Command) -> Result<u8, Reported> {
        match command {
            Command::Check(args) => self.check(args),
            Command::Compile(args) => self.compile(args),
            Command::Rust(args) => self.rust(args),
            Command::Dump(args) => self.dump(args),
            Command::Eval(args) => self.eval(args),
            Command::Run(args) => self.run_trace(args),
            Command::Explain(args) => self.explain(args),
            #[cfg(feature = "plot")]
            Command::Plot(args) => self.plot(args),
            Command::Calibrate(args) => self.calibrate(args),
            Command::TrainWorld(args) => self.train_world(args),
            Command::Plan(args) => self.plan_episode(args),
            #[cfg(feature = "iceoryx2")]
            Command::Monitor(args) => self.shm_monitor(args),
            #[cfg(feature = "iceoryx2")]
            Command::Replay(args) => self.shm_replay(args),
        }
    }

    /// `etlc check`.
    fn check(&mut self, args: CheckArgs) -> Result<u8, Reported> {
        let CheckArgs { spec, offline } = args;
        let (src, program) = self.checked(&spec)?;
        if !offline && let Err(diagnostics) = lower::lower_with_limit(&program, self.max_state) {
            self.report(&spec, &src, &diagnostics);
            return Err(
                self.fail("the spec cannot be monitored on a stream (pass --offline to check it for `etlc eval`)")
            );
        }
        let n = program.specs.len();
        let _ = writeln!(self.out, "{}: ok, {n} spec{}", spec.display(), if n == 1 { "" } else { "s" });
        Ok(EXIT_OK)
    }

    /// `etlc compile`.
    fn compile(&mut self, args: CompileArgs) -> Result<u8, Reported> {
        let CompileArgs { spec, output } = args;
        let words = self.compiled(&spec)?;
        let bytes: &[u8] = bytemuck::cast_slice(&words);
        self.write_output(&output, bytes)?;
        let aligned = AlignedBytes::new(bytes);
        let table = self.load_table(&output, &aligned)?;
        let _ = writeln!(self.out, "wrote {}", output.display());
        let _ = write!(self.out, "{}", dump::memory_report(&table));
        Ok(EXIT_OK)
    }

    /// `etlc rust`.
    fn rust(&mut self, args: RustArgs) -> Result<u8, Reported> {
        let RustArgs { file, output, pass_only } = args;
        let bytes = self.table_bytes(&file)?;
        let table = self.load_table(&file, &bytes)?;
        let origin = file.file_name().map_or_else(|| file.display().to_string(), |n| n.to_string_lossy().into());
        self.write_output(&output, codegen::rust_module(&table, &origin, !pass_only).as_bytes())?;
        let _ = writeln!(self.out, "wrote {}", output.display());
        let _ = writeln!(
            self.out,
            "use it: `mod spec_monitor;` ... `monitor.use_compiled(&spec_monitor::PASS)?` (etl_runtime::compiled)"
        );
        Ok(EXIT_OK)
    }

    /// `etlc dump`.
    fn dump(&mut self, args: DumpArgs) -> Result<u8, Reported> {
        let DumpArgs { file } = args;
        let bytes = self.table_bytes(&file)?;
        let table = self.load_table(&file, &bytes)?;
        let _ = write!(self.out, "{}", dump::dump(&table));
        Ok(EXIT_OK)
    }

    /// `etlc explain`.
    fn explain(&mut self, args: crate::explain_cli::ExplainArgs) -> Result<u8, Reported> {
        let (_, program) = self.checked(&args.file)?;
        let trace = self.checked_trace(&program, &args.trace, "an explanation")?;
        let specs: Vec<usize> = match &args.only {
            None => (0..program.specs.len()).collect(),
            Some(name) => match program.specs.iter().position(|s| &s.name == name) {
                Some(i) => vec![i],
                None => {
                    let names: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
                    return Err(self.fail(format_args!(
                        "there is no spec `{name}` in `{}` (its specs: {})",
                        args.file.display(),
                        names.join(", ")
                    )));
                }
            },
        };
        let all = reference::explain::explain_all(&program, &trace, args.t)
            .map_err(|e| self.fail(format_args!("{}: {e}", args.trace.display())))?;
        let chosen: Vec<_> = specs.into_iter().map(|i| all[i].clone()).collect();
        let _ = write!(self.out, "{}", crate::explain_cli::render(&chosen, args.json));
        Ok(EXIT_OK)
    }

    #[cfg(feature = "plot")]
    /// `etlc plot`.
    fn plot(&mut self, args: PlotArgs) -> Result<u8, Reported> {
        let PlotArgs { spec, trace: trace_path, output, only, width, panel_height } = args;
        crate::plot::check_path(&output).map_err(|e| self.fail(e))?;
        let (_, program) = self.checked(&spec)?;
        let trace = self.checked_trace(&program, &trace_path, "a plot")?;
        if let Some(missing) = only.iter().find(|name| !program.specs.iter().any(|s| &s.name == *name)) {
            let names: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
            return Err(self.fail(format_args!(
                "there is no spec `{missing}` in `{}` (its specs: {})",
                spec.display(),
                names.join(", ")
            )));
        }
        let mut specs = crate::report::report(&program, &trace);
        if !only.is_empty() {
            specs.retain(|s| only.contains(&s.name));
        }
        let title = format!(
            "{} on {} ({} frames)",
            spec.file_name().map_or(String::new(), |f| f.to_string_lossy().into_owned()),
            trace_path.file_name().map_or(String::new(), |f| f.to_string_lossy().into_owned()),
            trace.len()
        );
        let options = crate::plot::PlotOptions { width, panel_height, rate_hz: program.rate_hz, title };
        self.check_output(&output)?;
        crate::output::write_atomically(&output, |tmp| crate::plot::plot(&specs, tmp, &options))
            .map_err(|e| self.fail(e))?;
        let _ = write!(self.out, "{}", crate::report::table(&specs));
        let _ = writeln!(self.err, "wrote {}", output.display());
        Ok(EXIT_OK)
    }

    /// `etlc calibrate`.
    fn calibrate(&mut self, args: crate::calibrate_cli::CalibrateArgs) -> Result<u8, Reported> {
        self.read.extend(crate::calibrate_cli::inputs(&args));
        self.check_output(&args.output)?;
        crate::calibrate_cli::run(&mut *self.out, &args).map_err(|e| self.fail(e))?;
        Ok(EXIT_OK)
    }

    /// `etlc train-world`.
    fn train_world(&mut self, args: crate::plan_cli::TrainArgs) -> Result<u8, Reported> {
        self.read.push(args.world.clone());
        self.check_output(&args.output)?;
        crate::plan_cli::train(&mut *self.out, &args).map_err(|e| self.fail(e))?;
        Ok(EXIT_OK)
    }

    /// `etlc plan`.
    fn plan_episode(&mut self, args: crate::plan_cli::PlanArgs) -> Result<u8, Reported> {
        let words = self.compiled(&args.spec)?;
        self.read.extend([args.world.clone(), args.model.clone()]);
        if let Some(plot) = &args.plot {
            self.check_output(plot)?;
        }
        crate::plan_cli::plan(&mut *self.out, &mut *self.err, &words, &args).map_err(|e| self.fail(e))?;
        Ok(EXIT_OK)
    }

    #[cfg(feature = "iceoryx2")]
    /// `etlc monitor`.
    fn shm_monitor(&mut self, args: MonitorArgs) -> Result<u8, Reported> {
        let MonitorArgs { file, service, early, explain, buffer, exit_after_idle } = args;
        let bytes = self.table_bytes(&file)?;
        let table = self.load_table(&file, &bytes)?;
        // Refused before any shared memory is set up; ipc::monitor allocates it.
        drop(self.state_for(&table, Options { early, witnesses: explain })?);
        let opts = crate::ipc::MonitorOptions {
            prefix: service,
            early,
            witnesses: explain,
            buffer,
            exit_after_idle: exit_after_idle.map(std::time::Duration::from_secs_f64),
        };
        let summary = crate::ipc::monitor(table, &opts, &mut *self.out).map_err(|e| self.fail(e))?;
        let s = &summary.sequence;
        let joined = summary.joined_at.map_or("no frame received".to_string(), |q| format!("joined at frame {q}"));
        let _ = writeln!(
            self.err,
            "monitor stopped ({}, {joined}): {} frames, {} verdicts, {} gaps ({} frames missing), {} publisher restarts, {} rejected, {} stale; {} dead nodes cleaned at start",
            if summary.stopped.is_empty() { "done" } else { summary.stopped },
            summary.frames,
            summary.verdicts,
            s.gaps,
            s.missing,
            s.publishers,
            summary.rejected,
            s.stale,
            summary.dead_nodes_cleaned
        );
        Ok(EXIT_OK)
    }

    #[cfg(feature = "iceoryx2")]
    /// `etlc replay`.
    fn shm_replay(&mut self, args: ReplayArgs) -> Result<u8, Reported> {
        let ReplayArgs { trace: path, spec, rate, service, buffer, linger } = args;
        let (inputs, layout, rate_hz) = match &spec {
            Some(file) => {
                let bytes = self.table_bytes(file)?;
                let table = self.load_table(file, &bytes)?;
                let inputs: Vec<(String, InputKind)> = table.inputs().map(|i| (i.name.to_string(), i.kind)).collect();
                let rate_hz = table.rate_millihz().map(|m| f64::from(m) / 1000.0);
                (inputs, etl_runtime::transport::layout_fingerprint(&table), rate_hz)
            }
            None => (vec![], 0, None),
        };
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if spec.is_none() && ext != "npy" {
            return Err(self.fail(format_args!(
                "replaying a .{ext} trace needs --spec (the spec or table whose inputs give the frame layout)"
            )));
        }
        let trace = if inputs.is_empty() {
            let a =
                etl_compiler::npy::load_npy(&path).map_err(|e| self.fail(format_args!("{}: {e}", path.display())))?;
            let frame_len = a.shape.iter().skip(1).product::<usize>().max(1);
            trace::Trace::from_frames(frame_len, a.data)
        } else {
            self.trace(&path, &inputs, rate_hz)?
        };
        let opts = crate::ipc::ReplayOptions {
            prefix: service,
            rate: rate.or(rate_hz).unwrap_or(30.0),
            layout,
            buffer,
            linger: std::time::Duration::from_secs_f64(linger.max(0.0)),
            show_progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        };
        let n = crate::ipc::replay(&trace, &opts, &mut *self.err).map_err(|e| self.fail(e))?;
        let _ = writeln!(self.err, "published {n} frames");
        Ok(EXIT_OK)
    }

    fn trace(
        &mut self,
        path: &Path,
        inputs: &[(String, InputKind)],
        rate_hz: Option<f64>,
    ) -> Result<trace::Trace, Reported> {
        self.read.push(path.to_path_buf());
        trace::load(path, inputs, rate_hz).map_err(|e| self.fail(format_args!("{}: {e}", path.display())))
    }

    /// A trace for `program`'s inputs whose every frame the monitor accepts
    /// (for `plot`, which draws one unbroken trace).
    #[cfg(feature = "plot")]
    /// The trace for `what` (a plot, an explanation), which needs every frame.
    fn checked_trace(&mut self, program: &hir::Program, path: &Path, what: &str) -> Result<trace::Trace, Reported> {
        let inputs: Vec<(String, InputKind)> = program.inputs.iter().map(|i| (i.name.clone(), i.kind)).collect();
        let trace = self.trace(path, &inputs, program.rate_hz)?;
        for t in 0..trace.len() {
            if let Err(why) = trace::check_trace_frame(program, &trace, t) {
                let line = trace.source_line(t).map_or(String::new(), |l| format!(" (line {l})"));
                return Err(self.fail(format_args!(
                    "{}: frame {t}{line}: {why}; {what} needs every frame (`etlc eval` treats rejected frames as missing)",
                    path.display()
                )));
            }
        }
        Ok(trace)
    }
}
