//! Frame → verdict latency through shared memory, against a raw iceoryx2 round
//! trip of the same payload measured in the same run, and frames/s sustained.
//!
//! ```text
//! cargo bench --features iceoryx2 --bench transport [-- --quick]
//! ```
//!
//! Both paths wake their receiving thread the same way (an event on a
//! waitset); the measuring thread polls for the answer. Asserts nothing.

use etl::compiler::compile_source;
use etl::etlc::ipc::{MonitorOptions, monitor};
use etl::runtime::MonitorTable;
use etl::runtime::transport::{FrameHeader, VerdictRecord, frames_service, verdicts_service};
use iceoryx2::prelude::*;
use std::time::{Duration, Instant};

const DIMS: usize = 32;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn frames_port(
    node: &Node<ipc::Service>,
    prefix: &str,
) -> iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, [f32], FrameHeader> {
    node.service_builder(&frames_service(prefix).as_str().try_into().unwrap())
        .publish_subscribe::<[f32]>()
        .user_header::<FrameHeader>()
        .enable_safe_overflow(true)
        .subscriber_max_buffer_size(4096)
        .history_size(0)
        .max_publishers(4)
        .open_or_create()
        .unwrap()
}

/// Sends `n` frames one at a time; returns each frame's send → answer time (µs).
/// `answer(k)` polls for the answer to frame `k`.
fn ping(prefix: &str, n: usize, mut answer: impl FnMut(u64) -> bool) -> Vec<f64> {
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let frames = frames_port(&node, prefix);
    let publisher = frames.publisher_builder().initial_max_slice_len(DIMS).create().unwrap();
    let wake =
        node.service_builder(&frames_service(prefix).as_str().try_into().unwrap()).event().open_or_create().unwrap();
    let notifier = wake.notifier_builder().create().unwrap();
    let frame: Vec<f32> = (0..DIMS).map(|i| (i as f32 * 0.37).sin()).collect();
    let mut out = Vec::with_capacity(n);
    for k in 0..n as u64 {
        let start = Instant::now();
        let mut sample = publisher.loan_slice_uninit(DIMS).unwrap();
        *sample.user_header_mut() =
            FrameHeader { sequence: k, publisher: 1, frame_len: DIMS as u32, ..Default::default() };
        sample.write_from_slice(&frame).send().unwrap();
        notifier.notify().unwrap();
        while !answer(k) {
            std::hint::spin_loop();
        }
        out.push(start.elapsed().as_secs_f64() * 1e6);
    }
    out
}

fn report(name: &str, mut us: Vec<f64>) -> (f64, f64) {
    us.sort_by(f64::total_cmp);
    let (p50, p99) = (percentile(&us, 0.5), percentile(&us, 0.99));
    println!("{name:<32} p50 {p50:>8.1} µs   p99 {p99:>8.1} µs   ({} frames)", us.len());
    (p50, p99)
}

fn main() {
    set_log_level(LogLevel::Error);
    let quick = std::env::args().any(|a| a == "--quick");
    let n = if quick { 200 } else { 5000 };
    let pid = std::process::id();
    println!("# Transport benchmark{}", if quick { " (quick mode: noisy)" } else { "" });

    // Raw baseline: an echo thread that waits on a waitset and sends the frame back.
    let raw = format!("etl-bench/{pid}/raw");
    let echo_prefix = raw.clone();
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop_echo = stop.clone();
    let echo = std::thread::spawn(move || {
        let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
        let frames = frames_port(&node, &echo_prefix);
        let subscriber = frames.subscriber_builder().create().unwrap();
        let wake = node
            .service_builder(&frames_service(&echo_prefix).as_str().try_into().unwrap())
            .event()
            .open_or_create()
            .unwrap();
        let listener = wake.listener_builder().create().unwrap();
        let back = node
            .service_builder(&format!("{echo_prefix}/back").as_str().try_into().unwrap())
            .publish_subscribe::<[f32]>()
            .user_header::<FrameHeader>()
            .open_or_create()
            .unwrap();
        let publisher = back.publisher_builder().initial_max_slice_len(DIMS).create().unwrap();
        let waitset = WaitSetBuilder::new().create::<ipc::Service>().unwrap();
        let guard = waitset.attach_notification(&listener).unwrap();
        let _tick = waitset.attach_interval(Duration::from_millis(100)).unwrap();
        waitset
            .wait_and_process(|id| {
                if stop_echo.load(std::sync::atomic::Ordering::Relaxed) {
                    return CallbackProgression::Stop;
                }
                if id.has_event_from(&guard) {
                    let _ = listener.try_wait(|_| {});
                    while let Ok(Some(sample)) = subscriber.receive() {
                        let mut out = publisher.loan_slice_uninit(sample.payload().len()).unwrap();
                        *out.user_header_mut() = *sample.user_header();
                        out.write_from_slice(sample.payload()).send().unwrap();
                    }
                }
                CallbackProgression::Continue
            })
            .unwrap();
    });
    std::thread::sleep(Duration::from_millis(300));
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let back = node
        .service_builder(&format!("{raw}/back").as_str().try_into().unwrap())
        .publish_subscribe::<[f32]>()
        .user_header::<FrameHeader>()
        .open_or_create()
        .unwrap();
    let returns = back.subscriber_builder().create().unwrap();
    let raw_us = ping(&raw, n, |k| matches!(returns.receive(), Ok(Some(s)) if s.user_header().sequence == k));
    stop.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = echo.join();

    // The monitor path: frame → monitor thread (waitset) → step → verdict record.
    let dir = std::env::temp_dir().join(format!("etl-bench-transport-{pid}"));
    std::fs::create_dir_all(&dir).unwrap();
    let target: Vec<f32> = (0..DIMS).map(|i| (i as f32 * 0.11).cos()).collect();
    etl::compiler::npy::write_npy(&dir.join("t.npy"), &[DIMS], &target).unwrap();
    let src = "metric cos\ninput z: f32[32]\ntarget t = \"t.npy\"\nspec near = dist(z, t) < 0.5\nspec held = G[0, 30] (dist(z, t) < 1.5)\n";
    let words = compile_source(src, &dir).unwrap();
    let mon = format!("etl-bench/{pid}/monitor");
    let monitor_prefix = mon.clone();
    let monitor_thread = std::thread::spawn(move || {
        let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
        let opts = MonitorOptions {
            prefix: monitor_prefix,
            early: false,
            witnesses: false,
            buffer: 4096,
            exit_after_idle: Some(Duration::from_millis(1500)),
        };
        monitor(table, &opts, &mut std::io::sink()).unwrap()
    });
    std::thread::sleep(Duration::from_millis(300));
    let verdicts = node
        .service_builder(&verdicts_service(&mon).as_str().try_into().unwrap())
        .publish_subscribe::<VerdictRecord>()
        .enable_safe_overflow(true)
        .open_or_create()
        .unwrap();
    let verdict_sub = verdicts.subscriber_builder().create().unwrap();
    let mut got = 0u64;
    let monitor_us = ping(&mon, n, |k| {
        while let Ok(Some(v)) = verdict_sub.receive() {
            if v.spec == 0 {
                got = got.max(v.t + 1);
            }
        }
        got > k
    });

    // Sustained: as fast as the publisher can go, then count what the monitor stepped.
    let burst = if quick { 2000 } else { 100_000 };
    let node2 = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let frames = frames_port(&node2, &mon);
    let publisher = frames.publisher_builder().initial_max_slice_len(DIMS).create().unwrap();
    let wake =
        node2.service_builder(&frames_service(&mon).as_str().try_into().unwrap()).event().open_or_create().unwrap();
    let notifier = wake.notifier_builder().create().unwrap();
    let frame: Vec<f32> = (0..DIMS).map(|i| (i as f32 * 0.37).sin()).collect();
    let start = Instant::now();
    let before = got;
    for k in 0..burst as u64 {
        let mut sample = publisher.loan_slice_uninit(DIMS).unwrap();
        *sample.user_header_mut() =
            FrameHeader { sequence: n as u64 + k, publisher: 1, frame_len: DIMS as u32, ..Default::default() };
        sample.write_from_slice(&frame).send().unwrap();
        notifier.notify().unwrap();
        // Keep within the monitor's queue: wait when it is 2048 frames behind.
        while n as u64 + k > got + 2048 {
            while let Ok(Some(v)) = verdict_sub.receive() {
                if v.spec == 0 {
                    got = got.max(v.t + 1);
                }
            }
        }
    }
    while got < n as u64 + burst as u64 && start.elapsed() < Duration::from_secs(30) {
        while let Ok(Some(v)) = verdict_sub.receive() {
            if v.spec == 0 {
                got = got.max(v.t + 1);
            }
        }
    }
    let secs = start.elapsed().as_secs_f64();
    let summary = monitor_thread.join().unwrap();
    std::fs::remove_dir_all(&dir).ok();

    println!("\n## Frame → answer latency (d = 32, same process, separate threads)");
    let (raw50, raw99) = report("raw iceoryx2 round trip", raw_us);
    let (m50, m99) = report("frame → monitor → verdict", monitor_us);
    println!("ratio monitor / raw: p50 {:.2}×, p99 {:.2}×", m50 / raw50, m99 / raw99);
    println!("\n## Sustained throughput");
    println!(
        "{:.0} frames/s through the monitor ({} frames in {:.2} s; monitor saw {} frames, {} gaps)",
        (got - before) as f64 / secs,
        got - before,
        secs,
        summary.frames,
        summary.sequence.gaps
    );
}
