//! A loop of `Monitor::step` over one of the suite's scalar formulas, for
//! instruction counts that do not drift with the machine:
//!
//! ```sh
//! cargo build --release --example step_loop
//! valgrind --tool=callgrind target/release/examples/step_loop G50 100000
//! ```
//!
//! The formula is one of `benches/specs.rs`'s ids (`G50`, `H30(p->O10q)`, ...);
//! `--early` runs the early-verdict monitor, `--witnesses` the monitor with
//! witnesses (`Options::witnesses`), `--compiled` its steady pass compiled
//! to Rust (`Monitor::use_compiled`, benches/compiled.rs). It prints how many verdicts it saw
//! and their sum, so nothing is optimised away. Divide the instructions callgrind
//! reports by the frame count for a per-step figure.

// Generated (benches/compiled.rs): kept out of rustfmt.
#[path = "../benches/compiled.rs"]
#[allow(dead_code)]
#[rustfmt::skip]
mod compiled;
#[path = "../benches/specs.rs"]
#[allow(dead_code)]
mod specs;

use etl::runtime::{Monitor, MonitorTable, Options};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let id = args.first().map_or("G50", String::as_str);
    let frames: u64 = args.get(1).map_or(Ok(100_000), |s| s.parse())?;
    let early = args.iter().any(|a| a == "--early");
    let witnesses = args.iter().any(|a| a == "--witnesses");
    let compiled = args.iter().any(|a| a == "--compiled");
    let index = specs::PEER_FORMULAS
        .iter()
        .position(|(name, _)| *name == id)
        .ok_or_else(|| format!("no formula `{id}` in benches/specs.rs"))?;
    let formula = specs::PEER_FORMULAS[index].1;
    let words =
        etl::compiler::compile_source(&specs::peer_spec(formula), ".".as_ref()).map_err(|d| d[0].message.clone())?;
    let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
    let options = Options { early, witnesses };
    let mut state = vec![0u32; table.state_words_for(options)];
    let mut monitor = Monitor::with_options(table, &mut state, options)?;
    if compiled {
        monitor.use_compiled(&compiled::PEERS[index])?;
    }
    let (mut count, mut sum) = (0u64, 0.0f64);
    let mut x = 0x2545_f491_u32;
    for _ in 0..frames {
        // xorshift: values on both sides of 0 so every branch of the formula runs.
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        let p = (x & 0xffff) as f32 / 32768.0 - 0.9;
        let q = (x >> 16) as f32 / 32768.0 - 0.9;
        for v in monitor.step(&[p, q])? {
            count += 1;
            sum += f64::from(v.lo) + f64::from(v.hi) + v.witness.map_or(0.0, |w| (w.0 & 1) as f64);
        }
    }
    println!("{id}: {frames} frames, {count} verdicts, sum {sum}");
    Ok(())
}
