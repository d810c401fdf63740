//! The bodies of the fuzz targets (`fuzz/`), as plain functions so that an
//! ordinary `cargo test` replays the saved inputs in `tests/fuzz-inputs/`.

use crate::compiler::{AlignedBytes, check_source, lower};
use crate::runtime::table::seal;
use crate::runtime::{Monitor, MonitorTable, TableError};

/// Loads `bytes` as a table; if valid, steps a monitor over a few dozen frames
/// (with and without early verdicts, one by one and in a batch, asking for
/// bounds at open times) and finishes it.
/// Then the same with the checksum rewritten ([`seal`]), so that a mutated
/// table reaches the checks behind it. Must never panic, whatever the bytes.
///
/// # Errors
/// The loader's error for the bytes as given.
pub fn table(bytes: &[u8]) -> Result<(), TableError> {
    let mut words: Vec<u32> = bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    seal(&mut words);
    let _ = load_and_step(bytemuck::cast_slice(&words));
    load_and_step(bytes)
}

fn load_and_step(bytes: &[u8]) -> Result<(), TableError> {
    let aligned = AlignedBytes::new(bytes);
    let (table, _) = MonitorTable::from_bytes(aligned.bytes())?;
    step_some_frames(table);
    Ok(())
}

fn step_some_frames(table: MonitorTable<'_>) {
    if table.state_words() > 1 << 20 || table.frame_len() > 1 << 16 {
        return; // valid, but too large to exercise cheaply
    }
    // Enough frames for windows to slide and early verdicts to come (fewer
    // for a large state, which each frame may sweep whole).
    let count = if table.state_words_with_early() > 1 << 16 { 8 } else { 48 };
    let frames = fuzz_frames(fingerprint(&table), table.frame_len(), count);
    let specs = table.spec_count() as u32;
    for early in [false, true] {
        let words = if early { table.state_words_with_early() } else { table.state_words() };
        if words > 1 << 21 {
            continue;
        }
        let mut state = vec![0u32; words];
        let monitor =
            if early { Monitor::with_early_verdicts(table, &mut state) } else { Monitor::new(table, &mut state) };
        let Ok(mut monitor) = monitor else { return };
        let len = table.frame_len();
        let frame = |k: usize| frames.get(k * len..(k + 1) * len).unwrap_or(&[]);
        for k in 0..count / 2 {
            let _ = monitor.step(frame(k)).map(Iterator::count);
            // Every spec's bounds at a few of the open times (and some that are not).
            for s in 0..specs.min(4) {
                for t in [0, k as u64 / 2, k as u64] {
                    let _ = monitor.interval(etl_runtime_spec(s), t);
                }
            }
        }
        // The rest of the frames batched three per pass, after a fork; the
        // monitor one by one.
        let rest = frames.get(len * (count / 2)..).unwrap_or(&[]);
        let mut fork_state = vec![0u32; words];
        if let Ok(mut fork) = monitor.fork_into(&mut fork_state) {
            let mut scratch = vec![0u32; 3 * fork.batch_words_per_frame()];
            let _ = fork.step_batch(rest, &mut scratch, |_| {});
            let _ = fork.finish().take(100_000).count();
        }
        for k in count / 2..count {
            let _ = monitor.step(frame(k)).map(Iterator::count);
        }
        let _ = monitor.finish().take(100_000).count();
    }
}

/// A hash of the table's words (FNV-1a), so that each table is stepped over
/// frames of its own and a saved input replays the same frames.
fn fingerprint(table: &MonitorTable<'_>) -> u64 {
    table.as_words().iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &w| (h ^ u64::from(w)).wrapping_mul(0x0100_0000_01b3))
}

/// `count` frames of `len` values from a xorshift seeded by `seed`: most in
/// `[−1, 1]` (where the grammar's thresholds and declared ranges lie, so
/// that the values cross them), some exactly `0` or `±1` (range ends), a few
/// huge (`±3e38`: a distance that overflows) or NaN (the frame is rejected,
/// the run goes on).
fn fuzz_frames(seed: u64, len: usize, count: usize) -> Vec<f32> {
    let mut x = seed | 1;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    };
    (0..len * count)
        .map(|_| {
            let r = next();
            match r % 64 {
                0 => f32::NAN,
                1 => 3e38,
                2 => -3e38,
                3..=6 => 0.0,
                7..=9 => 1.0,
                10..=12 => -1.0,
                _ => (r >> 40) as f32 / (1u64 << 23) as f32 - 1.0,
            }
        })
        .collect()
}

fn etl_runtime_spec(i: u32) -> crate::runtime::table::SpecId {
    crate::runtime::table::SpecId(i)
}

/// Parses, checks and lowers `bytes` as a spec (targets resolved against a
/// folder that does not exist); if it compiles, runs it. Must never panic.
pub fn spec(bytes: &[u8]) {
    spec_in(bytes, "/nonexistent-etl-fuzz-dir".as_ref());
}

/// [`spec`] with target paths resolved in `dir`.
pub fn spec_in(bytes: &[u8], dir: &std::path::Path) {
    let Ok(src) = std::str::from_utf8(bytes) else { return };
    let Ok(program) = check_source(src, dir) else { return };
    let Ok(words) = lower::lower(&program) else { return };
    if let Ok((table, _)) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)) {
        step_some_frames(table);
    }
}

/// A spec file generated from `bytes` by the language's grammar, each byte a
/// choice: declarations (inputs of every shape, targets, metrics, rates,
/// lets that name earlier lets, specs), formulas nested up to 300 levels (past
/// the 256 limit, so both sides of it are reached) and chains of `&&`/`||`
/// of up to 600 operands, windows in frames and seconds (negative, huge,
/// fractional), names that are keywords, very long or repeated, thresholds
/// from 0 to 1e40. Three files in four are valid throughout. Fed to [`spec`] by the `spec_grammar` fuzz target and by
/// a proptest, so that random bytes reach the checker and the lowering, not
/// only the lexer. Its targets are the compatibility fixtures' (run it with
/// [`spec_in`] and [`FIXTURES`]).
pub fn grammar_spec(bytes: &[u8]) -> String {
    let mut g = Grammar { bytes, at: 0, out: String::new(), lets: 0, budget: 20_000, deep: false, hostile_file: false };
    g.file();
    g.out
}

/// The folder of the targets [`grammar_spec`] names (`tests/fixtures`).
pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

struct Grammar<'a> {
    bytes: &'a [u8],
    at: usize,
    out: String,
    /// Lets declared so far (`l0`, `l1`, …).
    lets: usize,
    /// Formula nodes left to write: bounds the text, not the depth.
    budget: usize,
    /// Whether the formula being written may nest past the limit.
    deep: bool,
    /// Whether this file takes hostile variants at all.
    hostile_file: bool,
}

impl Grammar<'_> {
    /// The next choice in `0..n` (0 once the bytes run out).
    fn pick(&mut self, n: usize) -> usize {
        let b = self.bytes.get(self.at).copied().unwrap_or(0) as usize;
        self.at += 1;
        b % n.max(1)
    }

    /// In one file of four, one choice in 16 takes the hostile variant; the
    /// other files are valid, so that they get past the checker to the
    /// lowering and the monitor.
    fn hostile(&mut self) -> bool {
        self.hostile_file && self.pick(16) == 0
    }

    fn more(&self) -> bool {
        self.at < self.bytes.len()
    }

    fn file(&mut self) {
        self.hostile_file = self.pick(4) == 0;
        if !self.hostile() {
            self.out.push_str("rate 30 Hz\n");
        }
        self.out.push_str("input x: f32\ninput y: f32 in [-10, 10]\ninput z: f32[4]\ninput p: f32[2][3]\n");
        self.out.push_str(
            "target t = \"kitchen.npy\"\ntarget f = \"fire.npy\"\ntarget m = \"mug.npy\"\ntarget k = \"tools.npy\"\n",
        );
        let mut specs = 0;
        while self.more() {
            match self.pick(10) {
                0 if self.hostile() => {
                    let line = [
                        "metric l1\n",
                        "metric cos\n",
                        "metric chamfer\n",
                        "rate 0 Hz\n",
                        "target t = \"missing.npy\"\n",
                    ][self.pick(5)];
                    self.out.push_str(line);
                }
                1..=3 => {
                    self.out.push_str(&format!("let l{} = ", self.lets));
                    self.formula(0);
                    self.out.push('\n');
                    self.lets += 1;
                }
                _ => {
                    specs += 1;
                    let name = if self.hostile() { self.odd_name() } else { format!("s{specs}") };
                    self.out.push_str(&format!("spec {name} = "));
                    self.formula(0);
                    self.out.push('\n');
                }
            }
        }
    }

    fn odd_name(&mut self) -> String {
        match self.pick(4) {
            0 => ["F", "spec", "inf", "true", "U"][self.pick(5)].to_string(),
            1 => "n".repeat(100 + self.pick(4) * 20),
            _ => "s1".to_string(),
        }
    }

    fn window(&mut self) -> String {
        if self.hostile() {
            let odd = ["[-1, 3]", "[2.5, 4]", "[0, 268435455]", "[0, 1e9]", "[5, 2]", "[0, 3s]", "[0, 90ms]"];
            return odd[self.pick(odd.len())].to_string();
        }
        let lo = self.pick(6) * self.pick(4);
        let hi = lo + self.pick(8) * self.pick(8);
        if self.pick(5) == 0 { format!("[{}ms, {}ms]", lo * 100, hi * 100) } else { format!("[{lo}, {hi}]") }
    }

    fn threshold(&mut self) -> String {
        if self.hostile() {
            return ["1e40", "1e-40", "1e38", "-1e38"][self.pick(4)].to_string();
        }
        ["0", "0.5", "-3", "0.3", "2", "1", "0.25"][self.pick(7)].to_string()
    }

    fn atom(&mut self) {
        let cmp = ["<=", ">", "<", ">="][self.pick(4)];
        match self.pick(9) {
            0 => {
                let b = ["true", "false"][self.pick(2)];
                self.out.push_str(b);
            }
            1 | 2 if self.lets > 0 => {
                let l = self.pick(self.lets);
                self.out.push_str(&format!("l{l}"));
            }
            3 | 4 => {
                // Mostly the metric that fits the input; sometimes one that does not.
                let (input, metric, target) = match self.pick(2) {
                    0 => ("z", ["dist", "l2", "l1", "cos", "cos_sim"][self.pick(5)], ["t", "f"][self.pick(2)]),
                    _ => ("p", "chamfer", ["m", "k"][self.pick(2)]),
                };
                let (metric, target) = if self.hostile() { ("chamfer", "t") } else { (metric, target) };
                let t = self.threshold();
                self.out.push_str(&format!("{metric}({input}, {target}) {cmp} {t}"));
            }
            _ => {
                let input = if self.hostile() { "q" } else { ["x", "y"][self.pick(2)] };
                let t = self.threshold();
                self.out.push_str(&format!("{input} {cmp} {t}"));
            }
        }
    }

    fn formula(&mut self, depth: usize) {
        if self.budget == 0 || depth >= 300 || !self.more() {
            self.atom();
            return;
        }
        self.budget -= 1;
        // Shallow mostly; a hostile byte makes this formula a deep one, whose
        // every level nests (to 300 levels, past the limit of 256).
        if depth == 0 {
            self.deep = self.hostile();
        }
        let choice = if self.deep { 2 + self.pick(10) } else { self.pick(12) };
        let leaf = if depth > 6 && !self.deep { 8 } else { 2 };
        match choice {
            k if k < leaf => self.atom(),
            2 => {
                self.out.push('!');
                self.formula(depth + 1);
            }
            3 | 4 => {
                let op = ["F", "G", "O", "H"][self.pick(4)];
                // Unbounded past operators stream; unbounded future ones only in `eval`.
                let unbounded = if op == "O" || op == "H" { self.pick(4) == 0 } else { self.hostile() };
                let window = if unbounded { String::new() } else { self.window() };
                self.out.push_str(&format!("{op}{window} "));
                self.formula(depth + 1);
            }
            5 => {
                self.out.push('(');
                self.formula(depth + 1);
                self.out.push_str(") ");
                let op = ["U", "S"][self.pick(2)];
                let unbounded = if op == "S" { self.pick(3) == 0 } else { self.hostile() };
                let window = if unbounded { String::new() } else { self.window() };
                self.out.push_str(&format!("{op}{window} ("));
                self.formula(depth + 1);
                self.out.push(')');
            }
            6 => {
                // A chain: wide, not deep (now and then very wide).
                let n = if self.hostile() { 2 + self.pick(600) } else { 2 + self.pick(4) };
                let join = [" && ", " || "][self.pick(2)];
                for i in 0..n {
                    if i > 0 {
                        self.out.push_str(join);
                    }
                    self.out.push('(');
                    self.formula(depth + 1);
                    self.out.push(')');
                }
            }
            7 => {
                self.out.push('(');
                self.formula(depth + 1);
                self.out.push_str(") -> (");
                self.formula(depth + 1);
                self.out.push(')');
            }
            _ => {
                self.out.push('(');
                self.formula(depth + 1);
                self.out.push(')');
            }
        }
    }
}

/// Reads `bytes` as an MCAP robot log (`etlc run --trace log.mcap`) for a
/// vector input and a scalar one, with and without a `rate`, frame by frame
/// to the end or the first error. Must never panic, whatever the bytes.
pub fn mcap_trace(bytes: &[u8]) {
    use crate::compiler::trace::mcap::McapFrames;
    use crate::runtime::table::InputKind;
    let inputs = [("z".to_string(), InputKind::Vector { dims: 2 }), ("x".to_string(), InputKind::Scalar)];
    for (inputs, rate) in [(&inputs[..1], None), (&inputs[..], Some(10.0))] {
        let mut log = McapFrames::from_reader(Box::new(std::io::Cursor::new(bytes.to_vec())), inputs, rate);
        let mut frame = [0.0f32; 3];
        let frame = &mut frame[..inputs.iter().map(|(_, k)| k.len()).sum::<usize>()];
        // A log of n messages is at most n frames; the cap only bounds a bug.
        for _ in 0..100_000 {
            match log.next_frame(frame) {
                Ok(true) => {
                    let _ = (log.missing_before(), log.time_ns());
                }
                Ok(false) | Err(_) => break,
            }
        }
    }
}
