//! Scoring a trace: `etlc eval` (the reference evaluator over the whole
//! trace) and `etlc run` (the streaming monitor, a frame at a time), which
//! print the same CSV and the same summary, and treat a rejected or missing
//! frame the same way.

use super::args::{EvalArgs, Output, RunArgs};
use super::rejected::{Rejections, bad_frame};
use super::{EXIT_OK, EXIT_VIOLATION, Io, Reported};
use crate::scores::ScoreCsv;
use crate::verdict_log;
use etl_compiler::{dump, reference, trace};
use etl_runtime::table::InputKind;
use etl_runtime::{Monitor, MonitorTable, Options};
use std::io::Write;

impl Io<'_> {
    /// `etlc eval`.
    pub(super) fn eval(&mut self, args: EvalArgs) -> Result<u8, Reported> {
        let EvalArgs { spec, out } = args;
        let (_, program) = self.checked(&spec)?;
        let inputs: Vec<(String, InputKind)> = program.inputs.iter().map(|i| (i.name.clone(), i.kind)).collect();
        let trace = self.trace(&out.trace, &inputs, program.rate_hz)?;
        let mut rejected = Rejections::default();
        let mut accepted = Vec::with_capacity(trace.len());
        for t in 0..trace.len() {
            let verdict = trace::check_trace_frame(&program, &trace, t);
            if let Err(why) = &verdict {
                rejected.note(&mut *self.err, trace.source_line(t), t, why, &out).map_err(|e| self.fail(e))?;
            }
            accepted.push(verdict.is_ok());
        }
        let values = reference::evaluate_segments(&program, &trace, &accepted);
        let names: Vec<&str> = program.specs.iter().map(|s| s.name.as_str()).collect();
        let (rows, first) = self.emit(&names, &values)?;
        rejected.summary(&mut *self.err, rows);
        Ok(self.verdict_summary(&names, rows, first.as_deref(), &out))
    }

    /// `etlc run`.
    pub(super) fn run_trace(&mut self, args: RunArgs) -> Result<u8, Reported> {
        let RunArgs { file, early, explain, mcap_out, out } = args;
        let bytes = self.table_bytes(&file)?;
        let table = self.load_table(&file, &bytes)?;
        let inputs: Vec<(String, InputKind)> = table.inputs().map(|i| (i.name.to_string(), i.kind)).collect();
        self.read.push(out.trace.clone());
        let rate_hz = table.rate_millihz().map(|m| f64::from(m) / 1000.0);
        let mut frames = trace::Frames::open(&out.trace, &inputs, rate_hz)
            .map_err(|e| self.fail(format_args!("{}: {e}", out.trace.display())))?;
        let log = match &mcap_out {
            None => None,
            Some(path) => {
                self.check_output(path)?;
                let is_log = out.trace.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
                let clock = match (is_log, table.rate_millihz()) {
                    (true, _) => verdict_log::Clock::Log,
                    (false, Some(millihz)) => verdict_log::Clock::RateMillihz(millihz),
                    (false, None) => {
                        return Err(self.fail(format_args!(
                            "--mcap-out needs frame times: an .mcap trace, or a `rate` in the spec (`{}` has none)",
                            file.display()
                        )));
                    }
                };
                let names: Vec<&str> = table.specs().map(|s| s.name).collect();
                let max_delay = table.max_delay() as usize;
                Some(verdict_log::VerdictLog::create(path, &names, clock, max_delay).map_err(|e| self.fail(e))?)
            }
        };
        self.stream(table, &mut frames, Options { early, witnesses: explain }, &out, log)
    }

    /// Runs the monitor over the trace's frames as they are read, writing
    /// each CSV row when it is final: memory independent of the trace's
    /// length. With `early`, early verdicts go to stderr as they happen.
    fn stream(
        &mut self,
        table: MonitorTable<'_>,
        frames: &mut trace::Frames,
        options: Options,
        out: &Output,
        log: Option<verdict_log::VerdictLog>,
    ) -> Result<u8, Reported> {
        // The values' MCAP log (`--mcap-out`), and its first failure.
        let log = std::cell::RefCell::new(log);
        let log_failure = std::cell::RefCell::new(None::<String>);
        let mut state = self.state_for(&table, options)?;
        let mut monitor = Monitor::with_options(table, &mut state, options).map_err(|e| self.fail(e))?;
        let names: Vec<&str> = table.specs().map(|s| s.name).collect();
        if options.early {
            let columns = if options.witnesses { ",witness_frame,witness" } else { "" };
            let _ = writeln!(self.err, "early verdicts (frame,spec,t,lo,hi,verdict{columns}):");
        }
        // Whether each spec's last final value was a violation: `--explain`
        // speaks at the first time of each violation.
        let violated = std::cell::RefCell::new(vec![false; names.len()]);
        // Times in the monitor count from its last restart, at frame `base`.
        let put = |csv: &mut ScoreCsv<'_>, err: &mut dyn Write, base: usize, v: etl_runtime::Verdict| {
            let t = base + v.t as usize;
            match v.rho() {
                Some(rho) => {
                    let mut violated = violated.borrow_mut();
                    let was = std::mem::replace(&mut violated[v.spec.index()], rho < 0.0);
                    if rho < 0.0
                        && !was
                        && let Some(w) = v.witness
                    {
                        let why = match table.witness_comparison(w) {
                            Some((f, node)) => {
                                format!(
                                    "decided by `{}` at frame {}",
                                    dump::comparison_text(&table, node),
                                    base as u64 + f
                                )
                            }
                            None => "a constant or an empty window decides it".to_string(),
                        };
                        let _ = writeln!(
                            err,
                            "explain: `{}` violated at t = {t} (ρ = {rho}): {why}",
                            names[v.spec.index()]
                        );
                    }
                    if let Some(log) = log.borrow_mut().as_mut()
                        && let Err(e) = log.value(v.spec.index(), t, rho)
                    {
                        log_failure.borrow_mut().get_or_insert(e);
                    }
                    csv.set(v.spec.index(), t, rho)
                }
                None => {
                    let verdict = if v.is_violation() { "violated" } else { "satisfied" };
                    let frame = base as u64 + v.frame;
                    // With --explain: the comparison and frame that decided it (quoted: it has commas).
                    let why = match v.witness.and_then(|w| table.witness_comparison(w)) {
                        Some((f, node)) => {
                            format!(",{},\"{}\"", base as u64 + f, dump::comparison_text(&table, node))
                        }
                        None if options.witnesses => ",,".to_string(),
                        None => String::new(),
                    };
                    let _ = writeln!(err, "{frame},{},{t},{},{},{verdict}{why}", names[v.spec.index()], v.lo, v.hi);
                }
            }
        };
        let (stdout, err) = (&mut *self.out, &mut *self.err);
        let mut csv = ScoreCsv::new(stdout, &names);
        let mut rejected = Rejections::default();
        let mut base = 0;
        let mut frame = vec![0.0f32; frames.frame_len()];
        let mut failure = None;
        loop {
            match frames.next_frame(&mut frame) {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    failure = Some(format!("{}: {e}", out.trace.display()));
                    break;
                }
            }
            let missing = frames.missing_before();
            if missing > 0 {
                // Frames an MCAP log skipped: missing, as rejected frames are.
                let t = csv.rows();
                let noted = (0..missing as usize)
                    .try_for_each(|i| rejected.note(err, None, t + i, &trace::BadFrame::Missing, out));
                if let Err(message) = noted {
                    failure = Some(message);
                    break;
                }
                base = end_segment(&mut monitor, &mut csv, err, base, missing as usize, &put);
            }
            let t = csv.rows();
            if let Some(log) = log.borrow_mut().as_mut() {
                log.frame(t, frames.time_ns());
            }
            match monitor.step(&frame) {
                Ok(verdicts) => {
                    csv.open_row();
                    verdicts.for_each(|v| put(&mut csv, err, base, v));
                }
                Err(e) => {
                    // A missing frame, as `etlc monitor` treats one: the
                    // segment before it ends, and the monitor starts afresh.
                    let why = bad_frame(&table, &frame, e);
                    if let Err(message) = rejected.note(err, frames.line(), t, &why, out) {
                        failure = Some(message);
                        break;
                    }
                    base = end_segment(&mut monitor, &mut csv, err, base, 1, &put);
                }
            }
        }
        if failure.is_none() {
            // The trace's end: the last windows close there. (After a failure
            // the rows still open stay unwritten: they never became final.)
            monitor.finish().for_each(|v| put(&mut csv, err, base, v));
        }
        let written = csv.finish();
        let failure = failure.or(log_failure.into_inner());
        let log = log.into_inner();
        if let Some(message) = failure {
            if let Some(log) = log {
                log.abandon();
            }
            return Err(self.fail(message));
        }
        if let Some(log) = log {
            log.finish().map_err(|e| self.fail(e))?;
        }
        let (rows, first) = written.map_err(|e| self.fail(format_args!("cannot write the output: {e}")))?;
        rejected.summary(&mut *self.err, rows);
        Ok(self.verdict_summary(&names, rows, first.as_deref(), out))
    }

    /// Prints the CSV of `values[spec][t]` (NaN: a rejected frame).
    fn emit(&mut self, names: &[&str], values: &[Vec<f32>]) -> Result<(usize, Option<Vec<f32>>), Reported> {
        let n = values.first().map_or(0, Vec::len);
        let mut csv = ScoreCsv::new(&mut *self.out, names);
        for t in 0..n {
            if values.iter().all(|spec| spec[t].is_nan()) {
                csv.missing_row();
                continue;
            }
            csv.open_row();
            for (s, spec) in values.iter().enumerate() {
                csv.set(s, t, spec[t]);
            }
        }
        csv.finish().map_err(|e| self.fail(format_args!("cannot write the output: {e}")))
    }

    /// Each spec's ρ(0) on stderr (unless `--quiet`); the exit status follows
    /// `--fail-on-violation`.
    fn verdict_summary(&mut self, names: &[&str], rows: usize, first: Option<&[f32]>, out: &Output) -> u8 {
        let mut violated = false;
        for (s, name) in names.iter().enumerate() {
            let Some(rho0) = first.and_then(|f| f.get(s)).copied() else { continue };
            if rho0.is_nan() {
                // Frame 0 was rejected: no verdict, which is not a pass.
                violated = true;
                if !out.quiet {
                    let _ = writeln!(self.err, "spec `{name}`: ρ(0) unknown (frame 0 was rejected)");
                }
                continue;
            }
            violated |= rho0 < 0.0;
            if !out.quiet {
                let verdict = if rho0 > 0.0 {
                    "satisfied"
                } else if rho0 < 0.0 {
                    "violated"
                } else {
                    "on the boundary"
                };
                let _ = writeln!(self.err, "spec `{name}`: ρ(0) = {rho0} ({verdict})");
            }
        }
        if rows == 0 && !out.quiet {
            let _ = writeln!(self.err, "the trace has no frames: no scores");
        }
        if violated && out.fail_on_violation { EXIT_VIOLATION } else { EXIT_OK }
    }
}

/// Ends the monitor's segment before `rows` missing rows (a rejected frame,
/// or frames a log skipped), as `etlc monitor` does at a gap: the values still
/// pending are flushed with their windows clipped there, the monitor starts
/// afresh, and the rows stay empty. Returns the frame the next segment starts at.
fn end_segment<'o>(
    monitor: &mut Monitor<'_, '_>,
    csv: &mut ScoreCsv<'o>,
    err: &mut dyn Write,
    base: usize,
    rows: usize,
    put: &impl Fn(&mut ScoreCsv<'o>, &mut dyn Write, usize, etl_runtime::Verdict),
) -> usize {
    monitor.finish().for_each(|v| put(csv, err, base, v));
    monitor.reset();
    (0..rows).for_each(|_| csv.missing_row());
    csv.rows()
}
