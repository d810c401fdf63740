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
    let code = etl::compiler::cli::run(args, &mut std::io::stdout(), &mut std::io::stderr());
    std::process::exit(i32::from(code));
}

fn spawn(args: &[&str]) -> Child {
    Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", "ipc::child", "--nocapture", "--test-threads=1", "-q"])
        .env(ARGS_VAR, args.join(&SEP.to_string()))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start a child process")
}

fn finish(child: Child) -> (i32, String, String) {
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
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

/// The reference values: `spec → ρ(t)` for every t.
fn reference() -> std::collections::HashMap<String, Vec<f32>> {
    let mut out = Vec::new();
    let mut err = Vec::new();
    let code = etl::compiler::cli::run(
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
    let monitor = spawn(&["monitor", &spec, "--service", &service, "--buffer", "512", "--exit-after-idle", "2"]);
    std::thread::sleep(Duration::from_millis(700));
    let replay = spawn(&[
        "replay",
        &example("trace.npy"),
        "--spec",
        &spec,
        "--service",
        &service,
        "--rate",
        "0",
        "--buffer",
        "512",
    ]);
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
fn a_slow_monitor_reports_gaps_and_never_passes_off_a_broken_window_as_whole() {
    let service = prefix("gaps");
    let spec = example("spec.etl");
    // A queue of 4 frames and a publisher at full speed: the monitor will lose frames.
    let monitor = spawn(&["monitor", &spec, "--service", &service, "--buffer", "4", "--exit-after-idle", "2"]);
    std::thread::sleep(Duration::from_millis(700));
    let replay = spawn(&[
        "replay",
        &example("trace.npy"),
        "--spec",
        &spec,
        "--service",
        &service,
        "--rate",
        "0",
        "--buffer",
        "4",
    ]);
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
