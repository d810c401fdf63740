//! Human-readable listings of a table: `etlc dump` and the memory report of
//! `etlc compile`.

use etl_runtime::MonitorTable;
use etl_runtime::table::{InputKind, NodeId, Op, Sense};
use std::fmt::Write;

fn kind_text(kind: InputKind) -> String {
    match kind {
        InputKind::Scalar => "f32".into(),
        InputKind::Vector { dims } => format!("f32[{dims}]"),
        InputKind::Patches { patches, dims } => format!("f32[{patches}][{dims}]"),
    }
}

/// The memory report: what the monitor needs, per spec delay.
pub fn memory_report(table: &MonitorTable<'_>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "table: {} bytes ({} nodes, {} targets)",
        table.as_bytes().len(),
        table.node_count(),
        table.target_count()
    );
    let _ = writeln!(
        s,
        "state: {} bytes ({} words) — Monitor::new needs exactly this much storage",
        table.state_bytes(),
        table.state_words()
    );
    let _ = writeln!(
        s,
        "early verdicts: {} bytes of state in all ({} words) — Monitor::with_early_verdicts",
        table.state_words_with_early() * 4,
        table.state_words_with_early()
    );
    let _ = writeln!(s, "frame: {} floats ({} bytes)", table.frame_len(), table.frame_len() * 4);
    for (i, spec) in table.specs().enumerate() {
        // How the interval pass keeps this spec's open times (docs/PERFORMANCE.md, "Early verdicts").
        let closed = i < 64 && table.closed_specs() >> i & 1 == 1;
        let id = etl_runtime::table::SpecId(i as u32);
        let (nested, partly) = (table.is_nested_closed(id) || table.is_past_closed(id), table.is_partly_swept(id));
        let early = match (spec.delay, closed, nested, partly) {
            (0, ..) => "",
            (_, true, true, _) if table.is_response(id) => {
                "; early verdicts in constant amortized time a frame (a response or its dual over values: nothing is swept without witnesses)"
            }
            (_, true, true, true) => {
                "; early verdicts from its operand's (a window over an operand with open times: only the operand is swept)"
            }
            (_, true, true, false) => {
                "; early verdicts in constant amortized time a frame (a window over windows over values: nothing is swept)"
            }
            (_, true, false, true) => {
                "; early verdicts from its parts' (a combination over parts with open times: only those parts are swept)"
            }
            (_, true, false, false) => "; early verdicts in constant time a frame (a closed window)",
            (_, false, ..) => "; early verdicts by the window sweep (time linear in the delay a frame)",
        };
        let _ = writeln!(
            s,
            "spec `{}`: delay {} frames (ρ(t) is final after frame t+{}){early}",
            spec.name, spec.delay, spec.delay
        );
    }
    s
}

/// A full listing: header, inputs, targets, nodes in evaluation order with
/// their delay and state, specs.
pub fn dump(table: &MonitorTable<'_>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "monitor table, format version {}", etl_runtime::table::VERSION);
    if let Some(r) = table.rate_millihz() {
        let _ = writeln!(s, "rate: {} Hz", r as f64 / 1000.0);
    }
    s.push_str(&memory_report(table));
    let _ = writeln!(s, "\ninputs (frame order; layout fingerprint {:#010x}):", table.layout_fingerprint());
    for (i, input) in table.inputs().enumerate() {
        let _ = writeln!(s, "  i{i} {}: {} at frame offset {}", input.name, kind_text(input.kind), input.offset);
    }
    let _ = writeln!(s, "\ntargets:");
    for (i, t) in table.targets().enumerate() {
        let e = t.embeddings;
        let _ = writeln!(s, "  t{i} {}: {} member(s) × {} row(s) × {} floats", t.name, e.members, e.rows, e.cols);
    }
    let _ = writeln!(
        s,
        "\nnodes (evaluation order; fingerprint {:#018x}, which a pass from `etlc rust` must match):",
        etl_runtime::compiled::fingerprint(table)
    );
    let _ = writeln!(s, "  {:>5}  {:<40} {:>6} {:>12}", "id", "op", "delay", "state bytes");
    for i in 0..table.node_count() {
        let id = NodeId(i as u32);
        let op = table.node(id);
        let bytes = 4 * (1 + table.node_state_words(id));
        let _ = writeln!(
            s,
            "  {:>5}  {:<40} {:>6} {:>12}",
            format!("n{i}"),
            op_text(table, &op),
            table.node_delay(id),
            bytes
        );
    }
    let _ = writeln!(s, "\nspecs:");
    for spec in table.specs() {
        let _ = writeln!(s, "  {} = n{} (delay {})", spec.name, spec.root.0, spec.delay);
    }
    if table.calibration_count() > 0 {
        let _ = writeln!(s, "\ncalibrated thresholds (from `calibrated(\"...\")`; the file's SHA-256):");
        for c in table.calibrations() {
            let family = if c.family > 1 { format!(" over a family of {}", c.family) } else { String::new() };
            let sha: String = c.file_sha256.iter().map(|b| format!("{b:02x}")).collect();
            let _ = writeln!(
                s,
                "  n{}  {}  {}, α = {}{family}  sha256 {sha}",
                c.node.0,
                op_text(table, &table.node(c.node)),
                c.mode.name(),
                c.alpha
            );
        }
    }
    s
}

/// A comparison node as the spec wrote it: `cos(z, man_in_suit) >= 0.25`
/// (another node: as `etlc dump` lists it).
pub fn comparison_text(table: &MonitorTable<'_>, node: NodeId) -> String {
    match table.node(node) {
        Op::Cmp { signal, sense, threshold } => {
            let signal = match table.node(signal) {
                Op::Input { input } => table.input(input).name.to_string(),
                Op::Dist { metric, input, target } => {
                    format!("{}({}, {})", metric.name(), table.input(input).name, table.target(target).name)
                }
                other => op_text(table, &other),
            };
            let op = if sense == Sense::Below { "<=" } else { ">=" };
            format!("{signal} {op} {threshold}")
        }
        other => op_text(table, &other),
    }
}

/// A node's operation as `etlc dump` lists it (`O[0,10] n3`, `0.5 - n0`).
pub(crate) fn op_text(table: &MonitorTable<'_>, op: &Op) -> String {
    let w = |w: etl_runtime::table::Window| format!("[{},{}]", w.lo, w.hi);
    match *op {
        Op::Input { input } => format!("input {}", table.input(input).name),
        Op::Dist { metric, input, target } => {
            format!("{}({}, {})", metric.name(), table.input(input).name, table.target(target).name)
        }
        Op::Const { value } => format!("const {value}"),
        Op::Cmp { signal, sense, threshold } => match sense {
            Sense::Below => format!("{threshold} - n{}", signal.0),
            Sense::Above => format!("n{} - {threshold}", signal.0),
        },
        Op::Not { x } => format!("!n{}", x.0),
        Op::And { x, y } => format!("n{} && n{}", x.0, y.0),
        Op::Or { x, y } => format!("n{} || n{}", x.0, y.0),
        Op::Delay { x, ticks } => format!("delay n{} by {ticks}", x.0),
        Op::Eventually { x, window } => format!("F{} n{}", w(window), x.0),
        Op::Always { x, window } => format!("G{} n{}", w(window), x.0),
        Op::Once { x, window } => format!("O{} n{}", w(window), x.0),
        Op::Historically { x, window } => format!("H{} n{}", w(window), x.0),
        Op::OnceUnbounded { x } => format!("O n{}", x.0),
        Op::HistoricallyUnbounded { x } => format!("H n{}", x.0),
        Op::Until { phi, psi, window } => format!("n{} U{} n{} (witness part)", phi.0, w(window), psi.0),
        Op::Since { phi, psi, window } => format!("n{} S{} n{} (witness part)", phi.0, w(window), psi.0),
        Op::SinceUnbounded { phi, psi } => format!("n{} S n{}", phi.0, psi.0),
    }
}
