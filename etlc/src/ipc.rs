//! `etlc monitor` and `etlc replay` (feature `iceoryx2`): the monitor beside
//! the perception process, and a recorded trace published as the perception
//! process would.

use etl_compiler::trace::Trace;
use etl_runtime::transport::{
    Continuity, FrameHeader, Sequence, VerdictRecord, flags, frames_service, layout_fingerprint, verdicts_service,
};
use etl_runtime::{Monitor, MonitorTable, Verdict, check_frame};
use iceoryx2::prelude::*;
use std::io::Write;
use std::time::{Duration, Instant};

type Error = Box<dyn std::error::Error>;

/// Verdicts a subscriber of `<prefix>/verdicts` may queue (the service's
/// setting; docs/TRANSPORT.md): a burst of frames makes a burst of verdicts, and
/// a subscriber that reads them a few milliseconds later still gets them all.
pub const VERDICT_BUFFER: usize = 4096;

/// How `etlc monitor` runs.
pub struct MonitorOptions {
    /// Service-name prefix (`etl` → `etl/frames`, `etl/verdicts`).
    pub prefix: String,
    /// Report early verdicts too.
    pub early: bool,
    /// Give every final verdict its witness (the CSV's last two columns, the
    /// records' `witness_frame` and `witness_node`).
    pub witnesses: bool,
    /// Frames the subscriber queues; when the monitor falls behind, the oldest are dropped.
    pub buffer: usize,
    /// Exit after this long without a frame (for tests and batch jobs).
    pub exit_after_idle: Option<Duration>,
}

/// What `etlc monitor` saw, printed when it exits.
#[derive(Debug, Default)]
pub struct Summary {
    /// Frames stepped.
    pub frames: u64,
    /// Verdicts emitted.
    pub verdicts: u64,
    /// Frames refused: wrong length or layout, NaN, broken declarations.
    pub rejected: u64,
    /// Sequence continuity counters.
    pub sequence: Sequence,
    /// Why it stopped.
    pub stopped: &'static str,
    /// Dead iceoryx2 nodes (of crashed monitors or publishers) whose shared
    /// memory this monitor reclaimed when it started.
    pub dead_nodes_cleaned: u64,
    /// The sequence number of the first frame received (frames before it were
    /// published before the monitor joined, or dropped while it started).
    pub joined_at: Option<u64>,
}

/// iceoryx2 logs a warning when it runs on its default configuration; that is
/// the normal case here, so only errors are shown.
fn quiet_logs() {
    set_log_level(LogLevel::Error);
}

/// How far back each spec looks: `ρ(spec, t)` depends on frames from
/// `t − horizon` on (`u64::MAX` for unbounded past operators). After a break in
/// the stream, a value whose window reaches back past the restart is not the
/// value over the whole window, and is flagged as such.
pub fn past_horizons(table: &MonitorTable<'_>) -> Vec<u64> {
    use etl_runtime::table::NodeId;
    let mut p = vec![0u64; table.node_count()];
    for i in 0..table.node_count() {
        p[i] = table.node(NodeId(i as u32)).past_horizon(|x| p[x.index()]);
    }
    table.specs().map(|s| p[s.root.index()]).collect()
}

fn frames_port(
    node: &Node<ipc::Service>,
    prefix: &str,
    buffer: usize,
) -> Result<iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, [f32], FrameHeader>, Error> {
    Ok(node
        .service_builder(&frames_service(prefix).as_str().try_into()?)
        .publish_subscribe::<[f32]>()
        .user_header::<FrameHeader>()
        // A slow monitor loses the oldest frames, never blocks the publisher.
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(buffer)
        .history_size(0)
        .max_publishers(4)
        .open_or_create()?)
}

/// Runs the monitor until interrupted (or idle for `exit_after_idle`); prints
/// each verdict as a CSV row `kind,spec,t,frame,lo,hi` to `out` and publishes it.
///
/// A gap in the sequence numbers, or a new publisher, ends the current segment:
/// the verdicts still pending are flushed with windows clipped at the break and
/// flagged `truncated` (never passed off as values over whole windows), and the
/// monitor restarts with fresh state at the new frame.
///
/// # Errors
/// iceoryx2 failures (creating the node, services or ports).
pub fn monitor(table: MonitorTable<'_>, opts: &MonitorOptions, out: &mut dyn Write) -> Result<Summary, Error> {
    let options = etl_runtime::Options { early: opts.early, witnesses: opts.witnesses };
    let mut state = vec![0u32; table.state_words_for(options)];
    quiet_logs();
    let mut monitor = Monitor::with_options(table, &mut state, options)?;
    let node = NodeBuilder::new().create::<ipc::Service>()?;
    // A monitor that was killed left its shared memory behind; reclaim it.
    let cleaned = node.try_cleanup_dead_nodes().cleanups;
    let frames = frames_port(&node, &opts.prefix, opts.buffer)?;
    let subscriber = frames.subscriber_builder().create()?;
    let wake = node.service_builder(&frames_service(&opts.prefix).as_str().try_into()?).event().open_or_create()?;
    let listener = wake.listener_builder().create()?;
    let verdicts = node
        .service_builder(&verdicts_service(&opts.prefix).as_str().try_into()?)
        .publish_subscribe::<VerdictRecord>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(VERDICT_BUFFER)
        .open_or_create()?;
    let publisher = verdicts.publisher_builder().create()?;
    let waitset = WaitSetBuilder::new().create::<ipc::Service>()?;
    let guard = match opts.exit_after_idle {
        Some(idle) => waitset.attach_deadline(&listener, idle)?,
        None => waitset.attach_notification(&listener)?,
    };
    // A signal may land on another thread than the one blocked in the waitset;
    // a slow tick makes the waitset look at the termination flag anyway.
    let _tick = waitset.attach_interval(Duration::from_millis(250))?;
    let mut stream = Stream::new(table, opts.witnesses, Summary { dead_nodes_cleaned: cleaned, ..Summary::default() });
    let publish = |record: VerdictRecord| {
        if let Ok(sample) = publisher.loan_uninit() {
            let _ = sample.write_payload(record).send();
        }
    };
    let mut failure: Option<Error> = None;
    let _ = writeln!(out, "kind,spec,t,frame,lo,hi{}", if opts.witnesses { ",witness_frame,witness" } else { "" });
    let result = {
        let mut on_event = |id: WaitSetAttachmentId<ipc::Service>| {
            if id.has_missed_deadline(&guard) {
                stream.summary.stopped = "idle";
                return CallbackProgression::Stop;
            }
            if !id.has_event_from(&guard) {
                return CallbackProgression::Continue;
            }
            let _ = listener.try_wait(|_| {});
            loop {
                match subscriber.receive() {
                    Ok(Some(sample)) => {
                        stream.frame(*sample.user_header(), sample.payload(), &mut monitor, out, &publish);
                    }
                    Ok(None) => break,
                    Err(e) => {
                        failure = Some(Box::new(e));
                        return CallbackProgression::Stop;
                    }
                }
            }
            let _ = out.flush();
            CallbackProgression::Continue
        };
        waitset.wait_and_process(&mut on_event)?
    };
    match result {
        iceoryx2::waitset::WaitSetRunResult::Interrupt => stream.summary.stopped = "interrupted",
        iceoryx2::waitset::WaitSetRunResult::TerminationRequest => {
            stream.summary.stopped = "interrupted by a signal";
        }
        _ => {}
    }
    if let Some(e) = failure {
        return Err(e);
    }
    stream.end_segment(&mut monitor, out, &publish);
    let _ = out.flush();
    Ok(stream.summary)
}

/// Where the monitor stands in the stream of frames: the segment it is in
/// (frames since it joined or since the last break), how its times map to
/// stream times, and what it has reported.
struct Stream<'t> {
    /// The table (its comparisons name witnesses).
    table: MonitorTable<'t>,
    /// Whether verdicts carry witnesses (and the CSV their columns).
    witnesses: bool,
    names: Vec<String>,
    /// How far back each spec looks ([`past_horizons`]).
    horizons: Vec<u64>,
    /// The table's frame layout, which a frame's header must match (or be 0).
    fingerprint: u32,
    /// Whether the current segment started with the stream (frame 0 of a publisher).
    whole_past: bool,
    /// Stream time of the monitor's frame 0; reported times are `base + t`.
    base: u64,
    /// Stream time minus the current publisher's sequence number.
    shift: i128,
    /// The last frame was lost after its checks (its distances overflowed):
    /// the next one starts a new segment.
    force_break: bool,
    summary: Summary,
}

impl<'t> Stream<'t> {
    fn new(table: MonitorTable<'t>, witnesses: bool, summary: Summary) -> Stream<'t> {
        Stream {
            table,
            witnesses,
            names: table.specs().map(|s| s.name.to_string()).collect(),
            horizons: past_horizons(&table),
            fingerprint: layout_fingerprint(&table),
            whole_past: true,
            base: 0,
            shift: 0,
            force_break: false,
            summary,
        }
    }

    /// Prints `v` as a CSV row and publishes it; `extra` flags are added, and
    /// `truncated` too when its window reaches back before the segment started.
    fn emit(&mut self, v: &Verdict, extra: u32, out: &mut dyn Write, publish: &dyn Fn(VerdictRecord)) {
        let reaches_before_start = !self.whole_past && v.t < self.horizons[v.spec.index()];
        let extra = if reaches_before_start { extra | flags::TRUNCATED } else { extra };
        let record = VerdictRecord::new(v, &self.table, self.base, extra);
        let kind = match (v.is_final, extra & flags::TRUNCATED != 0) {
            (true, false) => "final",
            (true, true) => "truncated",
            (false, _) => "early",
        };
        // With witnesses: the comparison and frame, empty where there is none.
        let witness = match (self.witnesses, record.flags & flags::WITNESS != 0) {
            (false, _) => String::new(),
            (true, false) => ",,".to_string(),
            // Quoted: the comparison has commas (`cos(z, kitchen) <= 0.1`).
            (true, true) => format!(
                ",{},\"{}\"",
                record.witness_frame,
                etl_compiler::dump::comparison_text(&self.table, etl_runtime::table::NodeId(record.witness_node))
            ),
        };
        let _ = writeln!(
            out,
            "{kind},{},{},{},{},{}{witness}",
            self.names[v.spec.index()],
            record.t,
            record.frame,
            v.lo,
            v.hi
        );
        publish(record);
        self.summary.verdicts += 1;
    }

    /// Ends the current segment: what is pending is flushed, clipped at the
    /// break, and flagged `truncated`.
    fn end_segment(&mut self, monitor: &mut Monitor<'_, '_>, out: &mut dyn Write, publish: &dyn Fn(VerdictRecord)) {
        for v in monitor.finish() {
            self.emit(&v, flags::TRUNCATED, out, publish);
        }
    }

    /// One frame from the subscriber: checked, placed in the stream (a gap or
    /// a new publisher ends the segment), then stepped.
    fn frame(
        &mut self,
        header: FrameHeader,
        frame: &[f32],
        monitor: &mut Monitor<'_, '_>,
        out: &mut dyn Write,
        publish: &dyn Fn(VerdictRecord),
    ) {
        // A rejected frame is a missing frame: it is not observed, so the next
        // accepted one shows the gap and times stay aligned with sequence numbers.
        if (header.layout != 0 && header.layout != self.fingerprint) || check_frame(monitor.table(), frame).is_err() {
            self.summary.rejected += 1;
            return;
        }
        let continuity = if self.force_break {
            self.force_break = false;
            Continuity::Gap { missing: 1 }
        } else {
            self.summary.sequence.observe(&header)
        };
        match continuity {
            Continuity::Stale => return,
            Continuity::First => {
                self.base = header.sequence;
                self.summary.joined_at = Some(header.sequence);
                self.whole_past = header.sequence == 0;
            }
            Continuity::Next => {}
            Continuity::Gap { .. } | Continuity::NewPublisher => {
                let seen = monitor.stats().frames;
                self.end_segment(monitor, out, publish);
                monitor.reset();
                // Stream time follows the publisher's sequence numbers across a
                // gap, and simply goes on after the last frame for a new publisher.
                if matches!(continuity, Continuity::NewPublisher) {
                    self.base += seen;
                    self.shift = self.base as i128 - header.sequence as i128;
                } else {
                    self.base = (header.sequence as i128 + self.shift) as u64;
                }
                self.whole_past = false;
            }
        }
        match monitor.step(frame) {
            Ok(vs) => {
                self.summary.frames += 1;
                for v in vs {
                    self.emit(&v, 0, out, publish);
                }
            }
            Err(_) => {
                // Passed the checks but its distances overflowed: also a missing
                // frame, so the next one starts a new segment.
                self.summary.rejected += 1;
                self.force_break = true;
            }
        }
    }
}

/// How `etlc replay` runs.
pub struct ReplayOptions {
    /// Service-name prefix.
    pub prefix: String,
    /// Frames per second; 0 publishes as fast as possible.
    pub rate: f64,
    /// The spec's layout fingerprint, or 0 when replaying without a spec.
    pub layout: u32,
    /// The queue size the frames service is opened with.
    pub buffer: usize,
    /// How long to keep the publisher alive after the last frame.
    pub linger: Duration,
    /// Show a progress bar on `progress`.
    pub show_progress: bool,
}

/// Publishes `trace` frame by frame, waking subscribers after each; frames
/// missing from a log are skipped (with their sequence numbers). Returns the
/// frames published.
///
/// # Errors
/// iceoryx2 failures.
pub fn replay(trace: &Trace, opts: &ReplayOptions, progress: &mut dyn Write) -> Result<u64, Error> {
    quiet_logs();
    let node = NodeBuilder::new().create::<ipc::Service>()?;
    node.try_cleanup_dead_nodes();
    let frames = frames_port(&node, &opts.prefix, opts.buffer)?;
    let publisher = frames.publisher_builder().initial_max_slice_len(trace.frame_len()).create()?;
    let wake = node.service_builder(&frames_service(&opts.prefix).as_str().try_into()?).event().open_or_create()?;
    let notifier = wake.notifier_builder().create()?;
    // Distinct for every run of every process: pid and start time.
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64);
    let id = (u64::from(std::process::id()) << 40) ^ now;
    let start = Instant::now();
    let clock = std::time::SystemTime::now();
    let mut published = 0;
    for (k, values) in trace.frames().enumerate() {
        if trace.is_missing(k) {
            // Missing from the log: its sequence number is skipped, so the
            // monitor sees the frames as dropped.
            continue;
        }
        published += 1;
        if opts.rate > 0.0 {
            let due = start + Duration::from_secs_f64(k as f64 / opts.rate);
            if let Some(wait) = due.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
        }
        let mut sample = publisher.loan_slice_uninit(values.len())?;
        *sample.user_header_mut() = FrameHeader {
            sequence: k as u64,
            timestamp_ns: clock.elapsed().map_or(0, |d| d.as_nanos() as u64),
            publisher: id,
            frame_len: values.len() as u32,
            layout: opts.layout,
        };
        sample.write_from_slice(values).send()?;
        notifier.notify()?;
        if opts.show_progress && (k % 10 == 0 || k + 1 == trace.len()) {
            let done = (k + 1) * 30 / trace.len().max(1);
            let _ =
                write!(progress, "\r[{}{}] {}/{} frames", "#".repeat(done), " ".repeat(30 - done), k + 1, trace.len());
            let _ = progress.flush();
        }
    }
    if opts.show_progress {
        let _ = writeln!(progress);
    }
    std::thread::sleep(opts.linger);
    Ok(published)
}
