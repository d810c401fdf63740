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
