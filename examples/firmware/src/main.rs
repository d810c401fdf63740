//! A bare-metal firmware that runs an ETL monitor with no operating system, no
//! standard library and no allocator. Build it with
//!
//! ```text
//! cd examples/firmware && cargo build --release    # target thumbv7em-none-eabihf
//! ```
//!
//! The table is compiled on the host (`etlc compile spec.etl -o spec.etlm`) and
//! embedded; the monitor's state is a stack array of the size the generated
//! module states (`spec_monitor::STATE_WORDS`; `Monitor::new` refuses storage
//! of another size, so a stale module cannot go unnoticed).
//! Its steady pass is compiled to Rust too (`etlc rust spec.etl -o
//! src/spec_monitor.rs --pass-only`): the monitor then runs straight-line code
//! instead of interpreting the table's nodes every frame (the same verdicts).
//! Violations wait in a fixed-capacity queue (`heapless::Deque`) until the
//! link that reports them is free: the monitor never blocks on it, and a full
//! queue drops the newest report and counts it.
#![no_std]
#![no_main]

use core::panic::PanicInfo;
use etl_runtime::{Monitor, MonitorTable};
use heapless::Deque;

mod spec_monitor;

/// The size of a `Monitor` value (its state is the caller's `state` array),
/// as its doc states: this task's stack holds it. A change that grows it
/// fails this build until the doc and the budget are updated.
const MONITOR_BYTES: usize = 1024;
const _: () = assert!(core::mem::size_of::<Monitor<'static, 'static>>() <= MONITOR_BYTES);

/// Tables are loaded from 4-byte-aligned memory.
#[repr(C, align(4))]
struct Aligned<T: ?Sized>(T);

const BYTES: &[u8] = include_bytes!("../spec.etlm");
static TABLE: Aligned<[u8; BYTES.len()]> = Aligned(*include_bytes!("../spec.etlm"));

/// Stands in for the robot's sensors: a base that drives towards a wall.
fn frame(k: u32) -> [f32; 2] {
    let clearance = 3.0 - 0.01 * (k % 300) as f32;
    let speed = if clearance < 1.0 { 0.2 } else { 0.8 };
    [speed, clearance]
}

/// A violation to report: which spec, the time it is about, and the frame
/// that made it final.
#[derive(Clone, Copy, Debug)]
struct Report {
    spec: u32,
    t: u64,
    frame: u64,
}

/// Reports waiting for the link: a fixed capacity, no allocator.
const QUEUE: usize = 16;

/// Stands in for the link that reports violations (a UART, a CAN frame):
/// free on one frame in four here.
fn link_free(k: u32) -> bool {
    k.is_multiple_of(4)
}

/// Stands in for sending a report over the link.
fn send(report: Report, dropped: u32) {
    core::hint::black_box((report.spec, report.t, report.frame, dropped));
}

fn run() -> Option<()> {
    let (table, _) = MonitorTable::from_bytes(&TABLE.0).ok()?;
    let mut state = [0u32; spec_monitor::STATE_WORDS];
    let mut monitor = Monitor::new(table, &mut state).ok()?;
    // Refused (and the table interpreted) if spec.etlm and spec_monitor.rs disagree.
    let _ = monitor.use_compiled(&spec_monitor::PASS);
    let mut queue: Deque<Report, QUEUE> = Deque::new();
    let mut dropped = 0u32;
    let mut k = 0u32;
    loop {
        if let Ok(verdicts) = monitor.step(&frame(k)) {
            for v in verdicts.filter(|v| v.is_violation()) {
                if queue.push_back(Report { spec: v.spec.0, t: v.t, frame: v.frame }).is_err() {
                    dropped = dropped.saturating_add(1);
                }
            }
        }
        if link_free(k)
            && let Some(report) = queue.pop_front()
        {
            send(report, dropped);
        }
        k = k.wrapping_add(1);
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let _ = run();
    loop {
        core::hint::spin_loop();
    }
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
