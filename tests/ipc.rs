//! The shared-memory path with real processes (feature `iceoryx2`): `etlc
//! replay` publishes a recorded trace, `etlc monitor` subscribes. Each test uses
//! its own service prefix.
//!
//! The processes are this test binary re-run as `child` with the etlc
//! arguments in an environment variable, so the tests need no other binary.

use std::path::Path;
use std::process::{Child, Command, Stdio};

use std::time::Duration;

const ARGS_VAR: &str = "ETL_IPC_CHILD_ARGS";
const SEP: char = '\u{1f}';

#[test]
#[ignore = "the entry point of the processes the IPC tests start; does nothing on its own"]
fn child() {
    let Ok(args) = std::env::var(ARGS_VAR) else { return };
    let args = std::iter::once("etlc".to_string()).chain(args.split(SEP).map(String::from));
    let code = etl::etlc::cli::run(args, &mut std::io::stdout(), &mut std::io::stderr());
    std::process::exit(i32::from(code));
}

/// A child process whose output is read as it comes (so a full pipe never
/// blocks it, and a test can wait for what it has printed so far). Dropped
/// while running — a test that failed before it finished — it is killed, so
/// a failure leaves no process behind to disturb the next test.
struct Proc {
    child: Child,
    out: Output,
    err: Output,
}

/// What a child has written to one of its pipes so far, read by a thread.
struct Output {
    text: std::sync::Arc<std::sync::Mutex<String>>,
    reader: Option<std::thread::JoinHandle<()>>,
}

impl Output {
    fn read(mut pipe: impl std::io::Read + Send + 'static) -> Output {
        let text = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
        let sink = std::sync::Arc::clone(&text);
        let reader = std::thread::spawn(move || {
            let mut chunk = [0u8; 4096];
            while let Ok(n @ 1..) = pipe.read(&mut chunk) {
                sink.lock().unwrap().push_str(&String::from_utf8_lossy(&chunk[..n]));
            }
        });
        Output { text, reader: Some(reader) }
    }
    fn so_far(&self) -> String {
        self.text.lock().unwrap().clone()
    }
    /// Everything, once the pipe is closed.
    fn all(&mut self) -> String {
        if let Some(reader) = self.reader.take() {
            reader.join().unwrap();
        }
        self.so_far()
    }
}

impl Proc {
    fn id(&self) -> u32 {
        self.child.id()
    }
    fn kill(&mut self) -> std::io::Result<()> {
        self.child.kill()
    }
    fn wait(&mut self) -> std::io::Result<std::process::ExitStatus> {
        self.child.wait()
    }
    /// Waits (at most 30 s) until the child has printed `count` verdict rows:
    /// a fault injected then hits a process known to be under way, however
    /// loaded the machine (a fixed sleep may kill it before it started).
    fn wait_for_rows(&self, count: usize) {
        let deadline = std::time::Instant::now() + Duration::from_secs(30);
        while rows(&self.out.so_far()).len() < count {
            assert!(
                std::time::Instant::now() < deadline,
                "no {count} verdict rows in 30 s; stderr: {}",
                self.err.so_far()
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if self.child.try_wait().is_ok_and(|status| status.is_none()) {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn spawn(args: &[&str]) -> Proc {
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", "ipc::child", "--nocapture", "--test-threads=1", "-q"])
        .env(ARGS_VAR, args.join(&SEP.to_string()))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start a child process");
    let out = Output::read(child.stdout.take().unwrap());
    let err = Output::read(child.stderr.take().unwrap());
    Proc { child, out, err }
}

/// Waits for a child (at most 30 s: a hung process fails the test, it does not hang it).
fn finish(mut p: Proc) -> (i32, String, String) {
    let deadline = std::time::Instant::now() + Duration::from_secs(30);
    while p.child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            let _ = p.child.kill();
            let _ = p.child.wait();
            panic!("child hung; stderr: {}", p.err.all());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let code = p.child.wait().unwrap().code().unwrap_or(-1);
    (code, p.out.all(), p.err.all())
}

/// Cleans up, when dropped, the shared memory of the processes a test
/// killed — also when the test fails before its own check
/// ([`reclaim_dead_nodes`]), so that one failure's dead nodes do not fail
/// the next run on the same machine.
struct DeadNodesCleaned;

impl Drop for DeadNodesCleaned {
    fn drop(&mut self) {
        use iceoryx2::prelude::*;
        if let Ok(node) = NodeBuilder::new().create::<ipc::Service>() {
            let _ = node.try_cleanup_dead_nodes();
        }
    }
}

/// Reclaims the shared memory of processes a test killed, and checks nothing is left.
fn reclaim_dead_nodes() {
    use iceoryx2::prelude::*;
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let state = node.try_cleanup_dead_nodes();
    assert_eq!(state.failed_cleanups, 0, "stale shared memory could not be removed");
    let mut dead = 0;
    Node::<ipc::Service>::list(Config::global_config(), |n| {
        if matches!(n, NodeState::Dead(_)) {
            dead += 1;
        }
        CallbackProgression::Continue
    })
    .unwrap();
    assert_eq!(dead, 0, "dead nodes left in /dev/shm");
}

fn example(file: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/reach_avoid").join(file).display().to_string()
}

fn prefix(test: &str) -> String {
    format!("etl-test/{}/{test}", std::process::id())
}

/// `(kind, spec, t, lo)` of each verdict row the monitor printed.
fn rows(csv: &str) -> Vec<(String, String, u64, f32)> {
    csv.lines()
        .filter(|l| l.starts_with("final,") || l.starts_with("truncated,") || l.starts_with("early,"))
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[0].to_string(), c[1].to_string(), c[2].parse().unwrap(), c[4].parse().unwrap())
        })
        .collect()
}

/// Starts `etlc monitor` on the bundled example and gives it time to open its services.
fn start_monitor(service: &str, buffer: &str, extra: &[&str]) -> Proc {
    let spec = example("spec.etl");
    let mut args = vec!["monitor", &spec, "--service", service, "--buffer", buffer];
    args.extend_from_slice(extra);
    let p = spawn(&args);
    std::thread::sleep(Duration::from_millis(700));
    p
}

/// Starts `etlc replay` of `trace` (for the bundled spec's layout unless `spec` is `None`).
fn start_replay(trace: &str, spec: Option<&str>, service: &str, rate: &str, buffer: &str) -> Proc {
    let mut args = vec!["replay", trace, "--service", service, "--rate", rate, "--buffer", buffer];
    if let Some(spec) = spec {
        args.extend_from_slice(&["--spec", spec]);
    }
    spawn(&args)
}

/// The reference values: `spec → ρ(t)` for every t.
fn reference() -> std::collections::HashMap<String, Vec<f32>> {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let code = etl::etlc::cli::run(
        ["etlc", "eval", &example("spec.etl"), "--trace", &example("trace.npy"), "--quiet"],
        &mut out,
        &mut err,
    );
    assert_eq!(code, 0);
    let csv = String::from_utf8(out).unwrap();
    let mut lines = csv.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').skip(1).map(String::from).collect();
    let mut values: std::collections::HashMap<String, Vec<f32>> = names.iter().map(|n| (n.clone(), vec![])).collect();
    for line in lines {
        for (name, cell) in names.iter().zip(line.split(',').skip(1)) {
            values.get_mut(name).unwrap().push(cell.parse().unwrap());
        }
    }
    values
}

#[test]
fn replay_to_monitor_equals_eval() {
    let service = prefix("equal");
    let spec = example("spec.etl");
    let monitor = start_monitor(&service, "512", &["--exit-after-idle", "2"]);
    let replay = start_replay(&example("trace.npy"), Some(&spec), &service, "0", "512");
    let (code, _, err) = finish(replay);
    assert_eq!(code, 0, "replay: {err}");
    let (code, out, err) = finish(monitor);
    assert_eq!(code, 0, "monitor: {err}");
    assert!(err.contains("150 frames") && err.contains("0 gaps") && err.contains("joined at frame 0"), "{err}");
    let want = reference();
    let got = rows(&out);
    let finals: Vec<_> = got.iter().filter(|r| r.0 != "early").collect();
    assert_eq!(finals.len(), 3 * 150, "one value per spec and frame:\n{out}");
    for (kind, spec, t, lo) in finals {
        // At the end of the stream the pending values are flushed, clipped like eval's.
        assert_eq!(lo.to_bits(), want[spec][*t as usize].to_bits(), "{kind} {spec} t={t}");
    }
}

#[test]
fn an_mcap_log_replays_with_the_frames_it_dropped_as_gaps() {
    let service = prefix("mcap");
    let spec = example("spec.etl");
    let trace = etl::compiler::npy::load_npy(Path::new(&example("trace.npy"))).unwrap();
    let log = temp_dir("mcap").join("dropped.mcap");
    // 30 Hz, as the spec's rate; frames 60..64 never reached the log.
    crate::mcap::write_log(&log, &trace.data, 32, 60..64, "/etl/z", 33_333_333);
    let log = log.display().to_string();
    let monitor = start_monitor(&service, "512", &["--exit-after-idle", "2"]);
    let replay = start_replay(&log, Some(&spec), &service, "0", "512");
    let (code, _, err) = finish(replay);
    assert_eq!(code, 0, "replay: {err}");
    assert!(err.contains("published 146 frames"), "{err}");
    let (code, out, err) = finish(monitor);
    assert_eq!(code, 0, "monitor: {err}");
    assert!(err.contains("146 frames") && err.contains("1 gaps"), "{err}");
    // What the monitor saw is what `etlc eval` computes on the log: the
    // frames before the gap clipped at it, those after it a segment of their own.
    let (code, eval, _) = crate::cli::etlc(&["eval", &spec, "--trace", &log, "--quiet"]);
    assert_eq!(code, 0);
    let mut lines = eval.lines();
    let names: Vec<&str> = lines.next().unwrap().split(',').skip(1).collect();
    let cells: Vec<Vec<&str>> = lines.map(|l| l.split(',').skip(1).collect()).collect();
    let got = rows(&out);
    let values: Vec<_> = got.iter().filter(|r| r.0 != "early").collect();
    assert_eq!(values.len(), 3 * 146, "one value per spec and frame received:\n{out}");
    for (kind, spec, t, lo) in values {
        assert!(!(60..64).contains(t), "{kind} {spec} t={t}: a dropped frame has no value");
        let s = names.iter().position(|n| n == spec).unwrap();
        assert_eq!(cells[*t as usize][s].parse::<f32>().unwrap().to_bits(), lo.to_bits(), "{kind} {spec} t={t}");
    }
}

/// `etlc monitor --explain`: every final row ends with its witness (frame
/// and comparison), the same frame the reference's explanation ends at.
#[test]
fn the_monitor_gives_each_final_verdict_its_witness() {
    let service = prefix("explain");
    let spec = example("spec.etl");
    let monitor = start_monitor(&service, "512", &["--exit-after-idle", "2", "--explain"]);
    let replay = start_replay(&example("trace.npy"), Some(&spec), &service, "0", "512");
    let (code, _, err) = finish(replay);
    assert_eq!(code, 0, "replay: {err}");
    let (code, out, err) = finish(monitor);
    assert_eq!(code, 0, "monitor: {err}");
    assert!(out.lines().any(|l| l == "kind,spec,t,frame,lo,hi,witness_frame,witness"), "{out}");
    let program =
        etl::compiler::check_source(&std::fs::read_to_string(&spec).unwrap(), Path::new(&example(""))).unwrap();
    let inputs: Vec<_> = program.inputs.iter().map(|i| (i.name.clone(), i.kind)).collect();
    let trace = etl::compiler::trace::load(Path::new(&example("trace.npy")), &inputs, None).unwrap();
    let explained = etl::compiler::reference::explain::explain_all(&program, &trace, 0).unwrap();
    let mut seen = 0;
    for line in out.lines().filter(|l| l.starts_with("final,") || l.starts_with("truncated,")) {
        let c: Vec<&str> = line.splitn(8, ',').collect();
        assert_eq!(c.len(), 8, "{line}");
        assert!(c[7].is_empty() || (c[7].starts_with('"') && c[7].ends_with('"')), "{line}");
        if c[2] == "0" {
            let e = explained.iter().find(|e| e.spec == c[1]).unwrap();
            let frame = e.witness.as_ref().map_or(String::new(), |w| w.frame.to_string());
            assert_eq!(c[6], frame, "{line} vs {e}");
            seen += 1;
        }
    }
    assert_eq!(seen, program.specs.len(), "{out}");
}

#[test]
fn a_slow_monitor_reports_gaps_and_never_passes_off_a_broken_window_as_whole() {
    let service = prefix("gaps");
    let spec = example("spec.etl");
    // A queue of 4 frames and a publisher at full speed: the monitor will lose frames.
    let monitor = start_monitor(&service, "4", &["--exit-after-idle", "2"]);
    let replay = start_replay(&example("trace.npy"), Some(&spec), &service, "0", "4");
    assert_eq!(finish(replay).0, 0);
    let (code, out, err) = finish(monitor);
    assert_eq!(code, 0, "{err}");
    let want = reference();
    let got = rows(&out);
    assert!(got.iter().any(|r| r.0 == "truncated"), "breaks are flushed as truncated:\n{out}\n{err}");
    for (kind, spec, t, lo) in &got {
        if kind == "final" {
            // A final value's window was complete: it is the value over the whole trace.
            assert_eq!(lo.to_bits(), want[spec][*t as usize].to_bits(), "{spec} t={t}: final but not whole\n{err}");
        }
    }
    // The summary says what was lost.
    let gaps: u64 =
        err.split(" gaps").next().and_then(|s| s.rsplit(' ').next()).and_then(|n| n.parse().ok()).unwrap_or(0);
    let joined_late = !err.contains("joined at frame 0");
    assert!(gaps > 0 || joined_late, "frames were dropped, so the summary must say so: {err}");
}

fn temp_dir(name: &str) -> std::path::PathBuf {
    crate::scratch_dir("ipc", name)
}

#[test]
fn a_publisher_that_dies_is_a_gap_and_the_monitor_keeps_running() {
    let _cleanup = DeadNodesCleaned;
    let service = prefix("publisher-dies");
    let spec = example("spec.etl");
    let monitor = start_monitor(&service, "512", &["--exit-after-idle", "2"]);
    let replay = |rate| {
        spawn(&[
            "replay",
            &example("trace.npy"),
            "--spec",
            &spec,
            "--service",
            &service,
            "--rate",
            rate,
            "--buffer",
            "512",
        ])
    };
    // The first publisher dies once the monitor has its frames (its 150
    // frames at 100 a second take 1.5 s: it is killed well before its end).
    let mut first = replay("100");
    monitor.wait_for_rows(10);
    first.kill().unwrap(); // SIGKILL: no goodbye
    let _ = first.wait();
    let second = replay("200");
    assert_eq!(finish(second).0, 0);
    let (code, out, err) = finish(monitor);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("1 publisher restarts"), "{err}");
    let frames: u64 = err.split(" frames,").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    assert!(frames > 150, "frames of both publishers were monitored: {err}");
    // Stream time goes on across the restart: no time is reported twice as final.
    let mut seen = std::collections::HashSet::new();
    for (kind, spec, t, _) in rows(&out) {
        if kind != "early" {
            assert!(seen.insert((spec.clone(), t)), "{spec} t={t} reported twice");
        }
    }
    reclaim_dead_nodes();
}

#[test]
fn a_restarted_monitor_joins_late_with_fresh_state_and_the_publisher_never_blocks() {
    let _cleanup = DeadNodesCleaned;
    let service = prefix("monitor-dies");
    let spec = example("spec.etl");
    let mut first = start_monitor(&service, "512", &[]);
    // 150 frames at 50 a second: 3 s, so that the second monitor joins
    // while the replay runs, whatever the machine's load.
    let replay = start_replay(&example("trace.npy"), Some(&spec), &service, "50", "512");
    // The first monitor dies once it has monitored frames.
    first.wait_for_rows(5);
    first.kill().unwrap();
    let _ = first.wait();
    // No settling pause here: it must join while the replay is still running.
    let second = spawn(&["monitor", &spec, "--service", &service, "--buffer", "512", "--exit-after-idle", "2"]);
    let (code, _, err) = finish(replay);
    assert_eq!(code, 0, "the publisher finished on its own: {err}");
    let (code, out, err) = finish(second);
    assert_eq!(code, 0, "{err}");
    let joined: u64 = err
        .split("joined at frame ")
        .nth(1)
        .and_then(|s| s.split(')').next())
        .and_then(|n| n.parse().ok())
        .expect(&err);
    assert!(joined > 0, "{err}");
    // Its first values' past windows reach before it joined: flagged, not passed off as whole.
    let first_row = rows(&out).into_iter().find(|r| r.1 == "safe_arrival").expect("verdicts after joining");
    assert_eq!(first_row.0, "truncated", "{out}");
    assert!(err.contains("1 dead nodes cleaned at start") || err.contains("dead nodes cleaned"), "{err}");
    reclaim_dead_nodes();
}

#[test]
fn frames_of_another_layout_or_with_nan_are_rejected_and_counted() {
    let service = prefix("bad-frames");
    let dir = temp_dir("bad-frames");
    // Same length (32 floats), another input name: the layout fingerprint differs.
    let other = dir.join("other.etl");
    std::fs::write(&other, "input camera: f32[32]\nspec s = true\n").unwrap();
    let monitor = start_monitor(&service, "512", &["--exit-after-idle", "2"]);
    let wrong = start_replay(&example("trace.npy"), Some(&other.display().to_string()), &service, "0", "512");
    assert_eq!(finish(wrong).0, 0);
    // And a trace with NaN in every other frame, replayed without a spec (layout unchecked).
    let bad = dir.join("nan.npy");
    let mut values = etl::compiler::npy::load_npy(Path::new(&example("trace.npy"))).unwrap();
    for (k, frame) in values.data.chunks_mut(32).enumerate() {
        if k % 2 == 1 {
            frame[5] = f32::NAN;
        }
    }
    etl::compiler::npy::write_npy(&bad, &values.shape, &values.data).unwrap();
    let nan = start_replay(&bad.display().to_string(), None, &service, "0", "512");
    assert_eq!(finish(nan).0, 0);
    // And 10 frames of the wrong length (16 floats instead of 32).
    let short = dir.join("short.npy");
    etl::compiler::npy::write_npy(&short, &[10, 16], &[0.25; 160]).unwrap();
    let short = start_replay(&short.display().to_string(), None, &service, "0", "512");
    assert_eq!(finish(short).0, 0);
    let (code, out, err) = finish(monitor);
    assert_eq!(code, 0, "{err}");
    // 150 frames of the wrong layout + 75 NaN frames + 10 short frames.
    assert!(err.contains("235 rejected"), "{err}");
    // A rejected frame counts as missing: times stay those of the publisher's
    // sequence numbers (the valid frames are the even ones) and each is a gap.
    assert!(err.contains("74 gaps (74 frames missing)"), "{err}");
    let times: Vec<u64> = rows(&out).into_iter().filter(|r| r.1 == "safe_arrival").map(|r| r.2).collect();
    assert_eq!(times, (0..150).step_by(2).collect::<Vec<u64>>(), "{out}");
    assert!(err.contains(" 75 frames,"), "the valid half of the NaN trace was monitored: {err}");
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn ctrl_c_stops_the_monitor_with_a_summary() {
    let service = prefix("ctrl-c");
    let monitor = spawn(&["monitor", &example("spec.etl"), "--service", &service]);
    std::thread::sleep(Duration::from_millis(800));
    let status = Command::new("kill").args(["-INT", &monitor.id().to_string()]).status().unwrap();
    assert!(status.success());
    let (code, _, err) = finish(monitor);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("monitor stopped (interrupted"), "{err}");
    assert!(err.contains("no frame received"), "{err}");
}

#[test]
#[ignore = "needs the perception side's Python venv (ETL_PYTHON); .ci/run runs it with --ignored"]
fn the_python_publisher_reaches_the_rust_monitor() {
    let python = crate::python::require(
        "the_python_publisher_reaches_the_rust_monitor",
        &["iceoryx2", "numpy", "etl"],
        "examples/python/requirements.txt and ./etl-python",
    );
    let service = prefix("python");
    let spec = example("spec.etl");
    let monitor = start_monitor(&service, "512", &["--exit-after-idle", "3"]);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/python/publish_frames.py");
    // The publisher takes the layout fingerprint from the etl package; the
    // monitor would reject (and count) every frame if it differed from its own.
    let out = Command::new(&python)
        .arg(&script)
        .args([&example("trace.npy"), "--service", &service, "--rate", "0", "--buffer", "512", "--spec", &spec])
        .output()
        .unwrap();
    assert!(out.status.success(), "python publisher: {}", String::from_utf8_lossy(&out.stderr));
    let (code, csv, err) = finish(monitor);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("150 frames") && err.contains("0 rejected") && err.contains("0 gaps"), "{err}");
    let want = reference();
    let finals: Vec<_> = rows(&csv).into_iter().filter(|r| r.0 != "early").collect();
    assert_eq!(finals.len(), 450);
    for (kind, spec, t, lo) in finals {
        assert_eq!(lo.to_bits(), want[&spec][t as usize].to_bits(), "{kind} {spec} t={t}");
    }
}

/// The Python side of the verdicts service: examples/python/subscribe_verdicts.py
/// reads the 48-byte records of `etlc monitor --explain`, witnesses included —
/// the same rows the monitor prints.
#[test]
#[ignore = "needs the perception side's Python venv (ETL_PYTHON); .ci/run runs it with --ignored"]
fn the_python_subscriber_reads_verdicts_with_their_witnesses() {
    let python = crate::python::require(
        "the_python_subscriber_reads_verdicts_with_their_witnesses",
        &["iceoryx2", "etl"],
        "examples/python/requirements.txt and ./etl-python",
    );
    let service = prefix("py-verdicts");
    let spec = example("spec.etl");
    // The monitor flushes what is pending when it stops (4 s without a frame,
    // counted from its start until the replay begins: the subscriber starts
    // in between): the subscriber waits longer, so that it gets those too.
    let monitor = start_monitor(&service, "512", &["--exit-after-idle", "4", "--explain"]);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/python/subscribe_verdicts.py");
    let mut subscriber = Command::new(&python)
        .arg(&script)
        .args(["--service", &service, "--exit-after-idle", "7", "--spec", &spec])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until it has subscribed: records sent before are not kept for it.
    let mut err = std::io::BufReader::new(subscriber.stderr.take().unwrap());
    let mut line = String::new();
    std::io::BufRead::read_line(&mut err, &mut line).unwrap();
    assert_eq!(line.trim(), "subscribed", "{line}");
    let replay = start_replay(&example("trace.npy"), Some(&spec), &service, "0", "512");
    assert_eq!(finish(replay).0, 0);
    let (code, csv, merr) = finish(monitor);
    assert_eq!(code, 0, "{merr}");
    let out = subscriber.wait_with_output().unwrap();
    assert!(out.status.success());
    let got = String::from_utf8(out.stdout).unwrap();
    assert_eq!(got.lines().next(), Some("kind,spec,t,frame,lo,hi,witness_frame,witness_node,witness"));
    let mut finals = 0;
    for row in csv.lines().filter(|l| l.starts_with("final,") || l.starts_with("truncated,")) {
        // The monitor's row: kind,spec,t,frame,lo,hi,witness_frame,"comparison".
        // The subscriber has only the record (the spec's index, the node) and
        // names both through the etl package: the same spec, the same text.
        let c: Vec<&str> = row.splitn(8, ',').collect();
        let prefix = format!("{},{},{},{},{},{},{},", c[0], c[1], c[2], c[3], c[4], c[5], c[6]);
        let line = got.lines().find(|l| l.starts_with(&prefix));
        let line = line.unwrap_or_else(|| panic!("no record for {row} ({prefix}) in\n{got}"));
        assert!(line.ends_with(&format!(",{}", c[7])), "{line} vs {row}");
        finals += 1;
    }
    assert_eq!(finals, 3 * 150, "{csv}");
}

/// The live demo (examples/bikes/live.py): the video decoded at its frame rate,
/// each frame encoded by EfficientNet-Lite0 and published; the monitor reports
/// as the video plays. Three seconds of video.
#[test]
#[ignore = "needs the perception side's Python venv (ETL_PYTHON); .ci/run runs it with --ignored"]
fn the_live_bikes_demo_reports_verdicts_as_the_video_plays() {
    let mut modules = crate::python::ENCODER.to_vec();
    modules.extend(["iceoryx2", "etl"]);
    let python = crate::python::require(
        "the_live_bikes_demo_reports_verdicts_as_the_video_plays",
        &modules,
        "tools/encoder/requirements.txt and ./etl-python",
    );
    let bikes = |f: &str| Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bikes").join(f).display().to_string();
    let service = prefix("live");
    let spec = bikes("visit.etl");
    // live.py needs about 3 s to load the network before its first frame (measured
    // 3.1–3.3 s here): the monitor's idle limit must outlast that, or it leaves first.
    let monitor = spawn(&["monitor", &spec, "--service", &service, "--early", "--exit-after-idle", "10"]);
    std::thread::sleep(Duration::from_millis(700));
    let out =
        Command::new(&python).arg(bikes("live.py")).args(["--frames", "75", "--service", &service]).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && stderr.contains("published 75 frames"), "live.py: {stderr}");
    let (code, csv, err) = finish(monitor);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(" 75 frames,") && err.contains(" 0 rejected") && err.contains(" 0 gaps"), "{err}");

    // The man in the suit, 1.2 s in: no_pedestrian is violated for t = 0 early.
    let rows = rows(&csv);
    let early = csv.lines().find(|l| l.starts_with("early,no_pedestrian,0,")).expect("an early verdict");
    let frame: u64 = early.split(',').nth(3).unwrap().parse().unwrap();
    assert!(frame.abs_diff(30) <= 1, "{early}");
    // Final values whose windows closed within the 75 frames equal the committed trace's
    // reference within 1e-3 (the live encoder may run on another CPU than the one that made it).
    let (code, eval, _) = crate::cli::etlc(&["eval", &spec, "--trace", &bikes("trace.npy"), "-q"]);
    assert_eq!(code, 0);
    let column = eval.lines().next().unwrap().split(',').position(|c| c == "taxi_soon").unwrap();
    let want: Vec<f32> = eval.lines().skip(1).map(|l| l.split(',').nth(column).unwrap().parse().unwrap()).collect();
    let finals: Vec<_> = rows.iter().filter(|r| r.0 == "final" && r.1 == "taxi_soon").collect();
    assert_eq!(finals.len(), 25, "taxi_soon (delay 50) is final for t = 0..24 after 75 frames");
    for (_, _, t, rho) in finals {
        assert!((rho - want[*t as usize]).abs() < 1e-3, "taxi_soon t={t}: {rho} live, {} recorded", want[*t as usize]);
    }
}

#[test]
fn the_payloads_register_under_the_names_python_reads() {
    use etl::runtime::transport::{FRAME_HEADER_TYPE_NAME, FrameHeader, VERDICT_TYPE_NAME, VerdictRecord};
    use iceoryx2::prelude::ZeroCopySend;
    // SAFETY: `type_name` returns the derive's `type_name("...")` string; the
    // trait marks it unsafe only because implementers promise more than that.
    let names = unsafe { (<FrameHeader as ZeroCopySend>::type_name(), <VerdictRecord as ZeroCopySend>::type_name()) };
    assert_eq!(names, (FRAME_HEADER_TYPE_NAME, VERDICT_TYPE_NAME));
}
