//! A table's steady pass compiled to Rust (`etlc rust`), and the building
//! blocks that code calls.
//!
//! The table interpreter ([`Monitor::step`](crate::Monitor::step)) reads each
//! node's record every frame and dispatches on its opcode. When the spec is
//! known at build time — firmware, a fixed robot configuration — `etlc rust
//! spec.etl -o spec_monitor.rs` writes the *steady pass* (every node, every
//! frame, once the first `max delay` frames are past) as straight-line Rust: a
//! [`CompiledPass`]. [`Monitor::use_compiled`](crate::Monitor::use_compiled)
//! makes a monitor call it instead of the interpreter's node loop; everything
//! else — the frame checks, signals and distances, the first frames, the flush,
//! early verdicts, [`Monitor::step_batch`](crate::Monitor::step_batch) — stays
//! the interpreter's, so the two agree bit for bit (a test runs both on random
//! formulas and traces).
//!
//! ```
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! # let words = etl_runtime::doc_example_table(); // spec `slow = G[0,9] (speed < 0.5)`
//! use etl_runtime::compiled::{self, CompiledPass};
//! use etl_runtime::{Monitor, MonitorTable};
//! // What `etlc rust --pass-only` writes for `slow = G[0,9] (speed < 0.5)`:
//! use etl_runtime::robustness::pred;
//! fn steady(vals: &mut [u32], regions: &mut [u32]) -> bool {
//!     let (Ok(v), Ok(r)) = (<&mut [u32; 3]>::try_from(vals), <&mut [u32; 14]>::try_from(regions)) else {
//!         return false; // not this table's state: the monitor interprets the frame
//!     };
//!     let n0 = f32::from_bits(v[0]); // input speed
//!     // n1 = 0.5 - n0
//!     let n1 = pred(f32::from_bits(0x3f000000), n0);
//!     v[1] = n1.to_bits();
//!     // n2 = G[0,9] n1
//!     let n2 = compiled::min_window(&mut r[0..14], 10, n1);
//!     v[2] = n2.to_bits();
//!     true
//! }
//! const PASS: CompiledPass = CompiledPass { fingerprint: 0x03f8_1e5f_9a38_2e80, run: steady };
//!
//! let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
//! let (mut a, mut b) = (vec![0u32; table.state_words()], vec![0u32; table.state_words()]);
//! let mut interpreted = Monitor::new(table, &mut a)?;
//! let mut monitor = Monitor::new(table, &mut b)?;
//! monitor.use_compiled(&PASS)?; // refused if the table's nodes differ from the pass's
//! for k in 0..40 {
//!     let speed = [(k % 7) as f32 / 10.0];
//!     let expected: Vec<_> = interpreted.step(&speed)?.collect();
//!     assert_eq!(monitor.step(&speed)?.collect::<Vec<_>>(), expected);
//! }
//! # Ok(()) }
//! ```
//!
//! The per-node steps re-exported here ([`max_window`], [`delay`], ...) are
//! the interpreter's own, so compiled code cannot drift from it; they are
//! public for generated code and keep their names and meaning within a minor
//! version.

pub use crate::monitor::node::{delay, historically, max_window, min_window, once, since, since_window, until_window};
use crate::table::MonitorTable;
use core::fmt;

/// A steady pass: `(vals, regions) -> done`, as [`CompiledPass::run`] describes.
pub type SteadyFn = fn(&mut [u32], &mut [u32]) -> bool;

/// A table's steady pass as a function, and the fingerprint of the table it
/// was generated from ([`fingerprint`]).
///
/// `run(vals, regions)` gets the state's value slots (one per node) and the
/// node state after them; it computes every formula node's value for the
/// frame whose signals are in `vals` and returns `true`, or returns `false`
/// having changed nothing if the two are not as long as its table says (the
/// monitor then interprets the frame).
#[derive(Clone, Copy)]
pub struct CompiledPass {
    /// [`fingerprint`] of the table the pass was generated from.
    pub fingerprint: u64,
    /// The steady pass.
    pub run: SteadyFn,
}

impl fmt::Debug for CompiledPass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "CompiledPass {{ fingerprint: {:#018x} }}", self.fingerprint)
    }
}

/// A [`CompiledPass`] generated from another table than the monitor's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CompiledMismatch {
    /// The monitor's table's [`fingerprint`].
    pub table: u64,
    /// The pass's.
    pub pass: u64,
}

impl fmt::Display for CompiledMismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the compiled pass was generated from another table (fingerprint {:#018x}, the monitor's table has \
             {:#018x}): run `etlc rust` on the spec again",
            self.pass, self.table
        )
    }
}

impl core::error::Error for CompiledMismatch {}

/// FNV-1a (64-bit) over what a steady pass depends on: the node and signal
/// counts, the state size and every node record. Two tables with the same
/// fingerprint run the same steady pass (targets, names and specs may differ).
pub fn fingerprint(table: &MonitorTable<'_>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |w: u32| {
        for b in w.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(table.node_count() as u32);
    eat(table.signal_count() as u32);
    eat(table.state_words() as u32);
    for record in table.node_records() {
        record.iter().for_each(|&w| eat(w));
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fingerprint_covers_the_nodes_and_not_the_names() {
        let words = crate::doc_example_table();
        let bytes: &[u8] = bytemuck::cast_slice(&words);
        let (table, _) = MonitorTable::from_bytes(bytes).unwrap();
        let base = fingerprint(&table);
        // The comparison's threshold is a node word: 0.5 (0x3f000000) in the
        // table's node records, and nowhere else.
        let threshold = words.iter().position(|&w| w == 0x3f00_0000).unwrap();
        let mut other = words;
        other[threshold] = 0.25f32.to_bits();
        crate::table::seal(&mut other);
        let (changed, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&other)).unwrap();
        assert_ne!(fingerprint(&changed), base);
        // A spec renamed (`slow` -> `slew`, in the names section) keeps it.
        let name = words.iter().position(|&w| w == u32::from_le_bytes(*b"slow")).unwrap();
        let mut renamed = words;
        renamed[name] = u32::from_le_bytes(*b"slew");
        crate::table::seal(&mut renamed);
        let (renamed, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&renamed)).unwrap();
        assert_eq!(fingerprint(&renamed), base);
    }
}
