//! `calibrated("file.json")` thresholds: the file read once, its metric and
//! target checked against the predicate, and the union bound of `--family`
//! calibrations kept honest across the spec file.

use super::{Checker, display_dir};
use crate::diagnostic::{Diagnostic, Span};
use crate::hir::{CalibrationId, CalibrationUse, Signal};
use etl_runtime::table::CalibrationMode;

impl Checker<'_> {
    /// The calibration file for a predicate on `signal` (written at
    /// `signal_span`), read once: the file's metric and target must be the predicate's.
    pub(super) fn calibrated(
        &mut self,
        path: &str,
        path_span: Span,
        signal: Signal,
        signal_span: Span,
    ) -> Option<CalibrationId> {
        let full = self.ctx.base_dir.join(path);
        let loaded =
            std::fs::read(&full).map_err(|e| format!("cannot read `{}`: {e}", full.display())).and_then(|bytes| {
                let text = std::str::from_utf8(&bytes).map_err(|_| "not a calibration file: not UTF-8".to_string())?;
                Ok((etl_calibrate::from_json(text)?, etl_calibrate::file_sha256(&bytes)))
            });
        let (c, file_sha256) = match loaded {
            Ok(c) => c,
            Err(e) => {
                self.error(Diagnostic::error("cannot use this calibration file", path_span, e).with_note(format!(
                    "paths are relative to the spec file's directory ({})",
                    display_dir(&self.ctx.base_dir)
                )));
                return None;
            }
        };
        let Signal::Dist { metric, target, .. } = signal else {
            self.error(Diagnostic::error(
                "a calibrated threshold is for a distance to a target",
                signal_span,
                "a scalar input",
            ));
            return None;
        };
        if c.metric != metric.name() {
            self.error(
                Diagnostic::error(
                    format!("the calibration is for `{}`, this predicate measures `{}`", c.metric, metric.name()),
                    signal_span,
                    format!("{} here", metric.name()),
                )
                .with_label(path_span, format!("calibrated under {}", c.metric)),
            );
            return None;
        }
        let slot = &self.targets[target.index()];
        if etl_calibrate::target_sha256(&slot.array.data) != c.target_sha256 {
            let name = slot.name.clone();
            self.error(
                Diagnostic::error(
                    format!("the calibration was made for another target than `{name}`"),
                    signal_span,
                    format!("`{name}` here"),
                )
                .with_label(path_span, "its target's SHA-256 differs")
                .with_note("hint: calibrate again with this target file (`etlc calibrate --target ...`)"),
            );
            return None;
        }
        if let Some(i) = self.calibrations.iter().position(|u| u.file_sha256 == file_sha256) {
            return Some(CalibrationId(i as u32));
        }
        let mode = match c.mode {
            etl_calibrate::Mode::Recall => CalibrationMode::Recall,
            etl_calibrate::Mode::FalseAccept => CalibrationMode::FalseAccept,
        };
        self.calibrations.push(CalibrationUse {
            path: path.to_string(),
            span: path_span,
            file_sha256,
            epsilon: c.epsilon,
            mode,
            alpha: c.alpha,
            family: c.family,
        });
        Some(CalibrationId(self.calibrations.len() as u32 - 1))
    }

    /// A calibration made with `--family K` shares its α with K − 1 others by
    /// the union bound; a file that uses more than K such calibrations would
    /// claim a guarantee the bound does not give.
    pub(super) fn check_families(&mut self) {
        let mut errors = Vec::new();
        for (i, u) in self.calibrations.iter().enumerate().filter(|(_, u)| u.family > 1) {
            let members: Vec<&CalibrationUse> =
                self.calibrations[..=i].iter().filter(|v| v.family == u.family).collect();
            if members.len() == u.family as usize + 1 {
                let first = members[0];
                errors.push(
                    Diagnostic::error(
                        format!("{} calibrations were made for a family of {}", members.len(), u.family),
                        u.span,
                        format!("calibration {} of a family of {}", members.len(), u.family),
                    )
                    .with_label(first.span, "the family's first")
                    .with_note(format!(
                        "each was calibrated at α/{k}, so the union bound covers {k} predicates, not {}; calibrate them again with `--family {}`",
                        members.len(),
                        members.len(),
                        k = u.family
                    )),
                );
            }
        }
        for e in errors {
            self.error(e);
        }
    }
}
