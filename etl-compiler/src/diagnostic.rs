//! Diagnostics as data: collected by every pass, rendered by the CLI.

use codespan_reporting::diagnostic as cs;
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term;
use std::fmt;

/// A byte range in the spec source.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Span {
    /// First byte.
    pub start: u32,
    /// One past the last byte.
    pub end: u32,
}

impl Span {
    /// The span `start..end`.
    pub fn new(start: usize, end: usize) -> Span {
        Span { start: start as u32, end: end as u32 }
    }
    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span { start: self.start.min(other.start), end: self.end.max(other.end) }
    }
    /// As a `Range<usize>`.
    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
}

/// How bad a diagnostic is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    /// Compilation fails.
    Error,
    /// Worth knowing; compilation goes on.
    Warning,
}

/// A labelled span.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    /// Where.
    pub span: Span,
    /// What about it.
    pub message: String,
    /// The main location (rendered with `^`), or secondary context (`-`).
    pub primary: bool,
}

/// One problem with a spec: lower-case message, spans, notes with hints.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// What is wrong, expected versus found.
    pub message: String,
    /// Where.
    pub labels: Vec<Label>,
    /// Hints and explanations.
    pub notes: Vec<String>,
}

impl Diagnostic {
    /// An error with a primary label.
    pub fn error(message: impl Into<String>, span: Span, label: impl Into<String>) -> Diagnostic {
        Diagnostic {
            severity: Severity::Error,
            message: message.into(),
            labels: vec![Label { span, message: label.into(), primary: true }],
            notes: vec![],
        }
    }
    /// A warning with a primary label.
    pub fn warning(message: impl Into<String>, span: Span, label: impl Into<String>) -> Diagnostic {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::error(message, span, label) }
    }
    /// An error about a whole file (no span).
    pub fn file_error(message: impl Into<String>) -> Diagnostic {
        Diagnostic { severity: Severity::Error, message: message.into(), labels: vec![], notes: vec![] }
    }
    /// Adds a secondary label.
    pub fn with_label(mut self, span: Span, message: impl Into<String>) -> Diagnostic {
        self.labels.push(Label { span, message: message.into(), primary: false });
        self
    }
    /// Adds a note (a hint, usually).
    pub fn with_note(mut self, note: impl Into<String>) -> Diagnostic {
        self.notes.push(note.into());
        self
    }
    /// Whether this is an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Keeps the first `max` diagnostics and counts the rest in one more ("and
/// N more"), an error if any of those was: 30,000 bad characters make one
/// screen of errors, not 30,000.
///
/// ```
/// use etl_compiler::diagnostic::{cap, Diagnostic, Span};
/// let mut d = vec![Diagnostic::error("bad", Span::new(0, 1), "here"); 60];
/// cap(&mut d, 50);
/// assert_eq!(d.len(), 51);
/// assert_eq!(d[50].message, "and 10 more errors (only the first 50 diagnostics are shown)");
/// ```
pub fn cap(diagnostics: &mut Vec<Diagnostic>, max: usize) {
    if diagnostics.len() <= max {
        return;
    }
    let rest = diagnostics.split_off(max);
    let errors = rest.iter().filter(|d| d.is_error()).count();
    let warnings = rest.len() - errors;
    let what = match (errors, warnings) {
        (0, w) => format!("{w} more warning{}", plural(w)),
        (e, 0) => format!("{e} more error{}", plural(e)),
        (e, w) => format!("{e} more error{} and {w} warning{}", plural(e), plural(w)),
    };
    let message = format!("and {what} (only the first {max} diagnostics are shown)");
    diagnostics.push(if errors > 0 {
        Diagnostic::file_error(message)
    } else {
        Diagnostic { severity: Severity::Warning, ..Diagnostic::file_error(message) }
    });
}

fn plural(n: usize) -> &'static str {
    if n == 1 { "" } else { "s" }
}

/// Renders diagnostics against their source, as a compiler does (no colour).
/// A quoted line longer than [`crate::limits::MAX_QUOTED_LINE`] characters is
/// cut around the place reported (see [`render_clipped`]).
///
/// ```
/// use etl_compiler::diagnostic::{render, Diagnostic, Span};
/// let text = render("spec.etl", "spec s = F x", &[Diagnostic::error("unknown name `x`", Span::new(11, 12), "not declared")]);
/// assert!(text.contains("error: unknown name `x`"));
/// assert!(text.contains("spec.etl:1:12"));
/// ```
pub fn render(file_name: &str, source: &str, diagnostics: &[Diagnostic]) -> String {
    let file = SimpleFile::new(file_name, source);
    let config = term::Config::default();
    let mut out = String::new();
    for d in diagnostics {
        if d.labels.iter().any(|l| line_of(source, l.span).len() > crate::limits::MAX_QUOTED_LINE) {
            out.push_str(&render_clipped(file_name, source, d));
            continue;
        }
        let severity = match d.severity {
            Severity::Error => cs::Severity::Error,
            Severity::Warning => cs::Severity::Warning,
        };
        let labels = d
            .labels
            .iter()
            .map(|l| {
                let style = if l.primary { cs::LabelStyle::Primary } else { cs::LabelStyle::Secondary };
                // Clamp so that a span past the end (a bug) still renders.
                let end = (l.span.end as usize).min(source.len());
                let start = (l.span.start as usize).min(end);
                cs::Label::new(style, (), start..end).with_message(&l.message)
            })
            .collect();
        let diagnostic =
            cs::Diagnostic::new(severity).with_message(&d.message).with_labels(labels).with_notes(d.notes.clone());
        let mut writer = term::termcolor::NoColor::new(Vec::<u8>::new());
        match term::emit(&mut writer, &config, &file, &diagnostic) {
            Ok(()) => out.push_str(&String::from_utf8_lossy(&writer.into_inner())),
            Err(_) => out.push_str(&format!("{}: {}\n", file_name, d.message)),
        }
    }
    out
}

/// The line holding `span`'s start (without its line break), clamped to the source.
fn line_of(source: &str, span: Span) -> &str {
    let at = floor_char_boundary(source, span.start as usize);
    let start = source[..at].rfind('\n').map_or(0, |i| i + 1);
    let end = source[at..].find('\n').map_or(source.len(), |i| at + i);
    &source[start..end]
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// One diagnostic in the same shape as [`render`]'s, for labels on lines too
/// long to quote: each label's line is cut to
/// [`crate::limits::MAX_QUOTED_LINE`] characters around it, with `…` where
/// text is left out; the location is the true line and column.
pub fn render_clipped(file_name: &str, source: &str, d: &Diagnostic) -> String {
    let half = crate::limits::MAX_QUOTED_LINE / 2;
    let severity = match d.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    };
    let mut out = format!("{severity}: {}\n", d.message);
    for (i, label) in d.labels.iter().enumerate() {
        let at = floor_char_boundary(source, label.span.start as usize);
        let line_start = source[..at].rfind('\n').map_or(0, |i| i + 1);
        let line_no = source[..line_start].matches('\n').count() + 1;
        let line = line_of(source, label.span);
        // Columns and the cut in characters, not bytes.
        let col = source[line_start..at].chars().count();
        let width = source[at..floor_char_boundary(source, label.span.end as usize)].chars().count().max(1);
        let first = col.saturating_sub(half);
        let shown: String = line.chars().skip(first).take(2 * half).collect();
        let (open, close) =
            (if first > 0 { "…" } else { "" }, if first + 2 * half < line.chars().count() { "…" } else { "" });
        let arrow = if i == 0 { "┌─" } else { "·" };
        let mark = if label.primary { '^' } else { '-' };
        out.push_str(&format!("  {arrow} {file_name}:{line_no}:{}\n", col + 1));
        out.push_str(&format!("   │ {open}{shown}{close}\n"));
        let pad = col - first + open.chars().count();
        let marks: String = std::iter::repeat_n(mark, width.min(2 * half)).collect();
        out.push_str(&format!("   │ {}{marks} {}\n", " ".repeat(pad), label.message));
    }
    for note in &d.notes {
        out.push_str(&format!("   = {note}\n"));
    }
    out.push('\n');
    out
}
