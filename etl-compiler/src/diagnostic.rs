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

/// Renders diagnostics against their source, as a compiler does (no colour).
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
