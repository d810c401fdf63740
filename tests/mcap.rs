//! Robot logs in: the bikes trace as an MCAP file (ROS 2's bag format) beside
//! an image topic, read by `etlc run`/`eval` as the `.npy` is, and a log that
//! dropped frames at the spec's rate.

use crate::cli::etlc;
use etl::compiler::npy;
use etl::compiler::trace::ros2::float32_multi_array;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

fn bikes(file: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/bikes").join(file).display().to_string()
}

/// A camera log: `frames` (of `frame_len` floats) on `topic`, frames `drop`
/// left out, `period_ns` apart with a little jitter, after a fake camera
/// topic: the log `tools/encoder` writes, at the frames' times.
pub fn write_log(path: &Path, frames: &[f32], frame_len: usize, drop: Range<usize>, topic: &str, period_ns: u64) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let image = w.add_schema("sensor_msgs/msg/Image", "ros2msg", b"uint32 height").unwrap();
    let camera = w.add_channel(image, "/camera/image_raw", "cdr", &BTreeMap::new()).unwrap();
    let array = w.add_schema("std_msgs/msg/Float32MultiArray", "ros2msg", b"float32[] data").unwrap();
    let z = w.add_channel(array, topic, "cdr", &BTreeMap::new()).unwrap();
    for (t, frame) in frames.chunks_exact(frame_len).enumerate() {
        // From 12 s on, with up to 2 ms of jitter.
        let time = 12_000_000_000 + t as u64 * period_ns + (t as u64 % 3) * 1_000_000;
        let header = |channel_id| mcap::records::MessageHeader {
            channel_id,
            sequence: t as u32,
            log_time: time,
            publish_time: time,
        };
        w.write_to_known_channel(&header(camera), &[0, 1, 0, 0, 1, 2, 3, 4]).unwrap();
        if !drop.contains(&t) {
            w.write_to_known_channel(&header(z), &float32_multi_array(&[frame_len as u32], frame)).unwrap();
        }
    }
    w.finish().unwrap();
}

/// The bikes frames at the spec's 25 Hz.
fn bikes_log(path: &Path, frames: &[f32], drop: Range<usize>, topic: &str) {
    write_log(path, frames, 1280, drop, topic, 40_000_000);
}

fn dir() -> PathBuf {
    crate::scratch_dir("mcap", "bikes")
}

#[test]
fn an_mcap_log_is_scored_as_its_npy_trace_is() {
    let trace = npy::load_npy(Path::new(&bikes("trace.npy"))).unwrap();
    let dir = dir();
    let log = dir.join("bikes.mcap").display().to_string();
    bikes_log(Path::new(&log), &trace.data, 0..0, "/etl/z");
    let spec = bikes("visit.etl");
    let (code, from_npy, _) = etlc(&["run", &spec, "--trace", &bikes("trace.npy")]);
    assert_eq!(code, 0);
    let (code, from_log, err) = etlc(&["run", &spec, "--trace", &log]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(from_log, from_npy, "the same frames give the same scores, bit for bit");
    let (code, eval, err) = etlc(&["eval", &spec, "--trace", &log]);
    assert_eq!((code, eval), (0, from_npy), "{err}");
}

#[test]
fn frames_a_log_dropped_are_missing_as_rejected_frames_are() {
    let mut trace = npy::load_npy(Path::new(&bikes("trace.npy"))).unwrap();
    let dir = dir();
    let log = dir.join("dropped.mcap").display().to_string();
    bikes_log(Path::new(&log), &trace.data, 100..103, "/etl/z");
    let spec = bikes("visit.etl");
    let (code, run, err) = etlc(&["run", &spec, "--trace", &log]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning: frame 101 rejected: missing from the log"), "{err}");
    assert!(err.contains("3 of 250 frames rejected"), "{err}");
    let (code, eval, _) = etlc(&["eval", &spec, "--trace", &log]);
    assert_eq!((code, &eval), (0, &run), "the reference evaluator treats the gap as the monitor does");
    // The same as the .npy whose frames 100..103 the monitor rejects (NaN).
    trace.data[100 * 1280..103 * 1280].fill(f32::NAN);
    let holes = dir.join("holes.npy");
    npy::write_npy(&holes, &trace.shape, &trace.data).unwrap();
    let (_, with_holes, _) = etlc(&["run", &spec, "--trace", &holes.display().to_string()]);
    assert_eq!(run, with_holes);
    let row = |t: usize| run.lines().nth(1 + t).unwrap().to_string();
    assert_eq!(row(101), "101,,,,,");
    // A plot or an explanation needs every frame, and says which one is missing.
    let (code, _, err) = etlc(&["explain", &spec, "--trace", &log]);
    assert_eq!(code, 2);
    assert!(err.contains("frame 100: missing from the log"), "{err}");
    // --fail-on-bad-frame stops at the first.
    let (code, _, err) = etlc(&["run", &spec, "--trace", &log, "--fail-on-bad-frame"]);
    assert_eq!(code, 2);
    assert!(err.contains("frame 100: missing from the log"), "{err}");
}

#[test]
fn a_log_without_the_inputs_topic_says_what_it_has() {
    let dir = dir();
    let log = dir.join("other.mcap");
    let trace = npy::load_npy(Path::new(&bikes("trace.npy"))).unwrap();
    bikes_log(&log, &trace.data[..1280 * 3], 0..0, "/etl/embedding");
    let (code, _, err) = etlc(&["run", &bikes("visit.etl"), "--trace", &log.display().to_string()]);
    assert_eq!(code, 2);
    assert!(err.contains("no topic for input `z`") && err.contains("/camera/image_raw"), "{err}");
}

/// `(topic, log time, value)` of every message of an MCAP file of Float32s.
fn float32_messages(path: &Path) -> Vec<(String, u64, f32)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            assert_eq!(m.channel.schema.as_ref().unwrap().name, "std_msgs/msg/Float32");
            assert_eq!(&m.data[..4], &[0, 1, 0, 0], "little-endian CDR");
            (m.channel.topic.clone(), m.log_time, f32::from_le_bytes(m.data[4..8].try_into().unwrap()))
        })
        .collect()
}

#[test]
fn the_values_go_out_as_a_log_of_their_own_at_the_frames_times() {
    let trace = npy::load_npy(Path::new(&bikes("trace.npy"))).unwrap();
    let dir = dir();
    let log = dir.join("values-in.mcap");
    bikes_log(&log, &trace.data, 100..103, "/etl/z");
    let values = dir.join("values.mcap");
    let spec = bikes("visit.etl");
    let (code, csv, err) =
        etlc(&["run", &spec, "--trace", &log.display().to_string(), "--mcap-out", &values.display().to_string()]);
    assert_eq!(code, 0, "{err}");
    let messages = float32_messages(&values);
    let mut lines = csv.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').skip(1).map(String::from).collect();
    let mut expected = vec![];
    for (t, line) in lines.enumerate() {
        for (name, cell) in names.iter().zip(line.split(',').skip(1)) {
            if !cell.is_empty() {
                // The frame's log time, as bikes_log wrote it.
                let time = 12_000_000_000 + t as u64 * 40_000_000 + (t as u64 % 3) * 1_000_000;
                expected.push((format!("/etl/rho/{name}"), time, cell.parse::<f32>().unwrap()));
            }
        }
    }
    let mut got = messages.clone();
    got.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    expected.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    assert_eq!(got.len(), 5 * 247, "five specs, every frame but the three dropped");
    assert!(got.iter().zip(&expected).all(|(g, e)| g.0 == e.0 && g.1 == e.1 && g.2.to_bits() == e.2.to_bits()));

    // From a .npy the times come from the spec's rate (25 Hz: 40 ms a frame).
    let from_npy = dir.join("values-npy.mcap");
    let (code, _, err) =
        etlc(&["run", &spec, "--trace", &bikes("trace.npy"), "--mcap-out", &from_npy.display().to_string()]);
    assert_eq!(code, 0, "{err}");
    let times: Vec<u64> = float32_messages(&from_npy).iter().filter(|m| m.0 == "/etl/rho/visit").map(|m| m.1).collect();
    assert_eq!(times, (0..250).map(|t| t * 40_000_000).collect::<Vec<u64>>());

    // Without times there is no log to write; nor over the trace it reads.
    let rateless = dir.join("rateless.etl");
    std::fs::write(&rateless, "input x: f32\nspec s = x > 0\n").unwrap();
    let scalars = dir.join("x.csv");
    std::fs::write(&scalars, "x\n1\n2\n").unwrap();
    let (code, _, err) = etlc(&[
        "run",
        &rateless.display().to_string(),
        "--trace",
        &scalars.display().to_string(),
        "--mcap-out",
        &dir.join("no.mcap").display().to_string(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--mcap-out needs frame times"), "{err}");
    assert!(!dir.join("no.mcap").exists());
    let (code, _, err) =
        etlc(&["run", &spec, "--trace", &log.display().to_string(), "--mcap-out", &log.display().to_string()]);
    assert_eq!(code, 2);
    assert!(err.contains("would destroy the input"), "{err}");
}
