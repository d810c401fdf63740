//! Frames the monitor rejects during `etlc run` and `etlc eval`: their
//! warnings, the count, and the runtime's reasons in the words both use.

use super::args::Output;
use etl_compiler::trace;
use etl_runtime::{FrameError, MonitorTable};
use std::io::Write;

/// Frames rejected so far in a run, for its report.
#[derive(Default)]
pub(super) struct Rejections {
    pub(super) count: usize,
}

impl Rejections {
    /// Rejected frames reported one by one; the rest are counted.
    pub(super) const SHOWN: usize = 20;

    /// Frame `t` (of CSV line `line`) was rejected: a warning on `err` (the
    /// first [`Rejections::SHOWN`]), or the run's end with `--fail-on-bad-frame`.
    pub(super) fn note(
        &mut self,
        err: &mut dyn Write,
        line: Option<usize>,
        t: usize,
        why: &trace::BadFrame,
        out: &Output,
    ) -> Result<(), String> {
        let line = line.map_or(String::new(), |l| format!(" (line {l})"));
        if out.fail_on_bad_frame {
            return Err(format!("{}: frame {t}{line}: {why}", out.trace.display()));
        }
        self.count += 1;
        if self.count <= Rejections::SHOWN {
            let _ = writeln!(err, "warning: frame {t}{line} rejected: {why}; treated as missing");
        }
        Ok(())
    }

    /// The line that says how many of `frames` were rejected, if any were.
    pub(super) fn summary(&self, err: &mut dyn Write, frames: usize) {
        if self.count == 0 {
            return;
        }
        let more = self.count.saturating_sub(Rejections::SHOWN);
        let unshown = if more > 0 { format!(" ({more} not shown)") } else { String::new() };
        let _ = writeln!(
            err,
            "warning: {} of {frames} frames rejected{unshown}: their rows are empty, and the monitor restarted after each (--fail-on-bad-frame makes the first one an error)",
            self.count
        );
    }
}

/// The runtime's reason for refusing `frame`, in the words `etlc eval` uses
/// ([`trace::BadFrame`]), with the table's names.
pub(super) fn bad_frame(table: &MonitorTable<'_>, frame: &[f32], e: FrameError) -> trace::BadFrame {
    let name = |i: etl_runtime::table::InputId| table.input(i).name.to_string();
    match e {
        FrameError::NonFinite { index } => trace::BadFrame::non_finite(table.inputs().map(|i| (i.name, i.kind)), index),
        FrameError::NotNormalized { input } => trace::BadFrame::NotNormalized { input: name(input) },
        FrameError::OutOfBounds { input } => {
            let info = table.input(input);
            let value = frame.get(info.offset).copied().unwrap_or(f32::NAN);
            trace::BadFrame::OutOfBounds { input: name(input), value, bounds: info.bounds }
        }
        FrameError::BadDistance { node } => match table.node(node) {
            etl_runtime::table::Op::Dist { metric, input, target } => trace::BadFrame::Overflow {
                distance: format!("{}({}, {})", metric.name(), name(input), table.target(target).name),
            },
            _ => trace::BadFrame::Other(e.to_string()),
        },
        other => trace::BadFrame::Other(other.to_string()),
    }
}
