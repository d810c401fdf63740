//! The ETL compiler: parses Embedding Temporal Logic specs, checks them with
//! spanned diagnostics, evaluates them on finite traces (the reference
//! semantics), and lowers them into monitor tables for [`etl_runtime`].
//!
//! The passes, one module each: [`lexer`] → [`parser`] ([`ast`]) → [`check`]
//! ([`hir`]) → [`lower`] (table words) — plus [`reference`](mod@reference), the evaluator
//! written straight from the definitions.
//!
//! ```
//! use etl_compiler::{compile_source, trace::Trace};
//! use etl_runtime::{Monitor, MonitorTable};
//! let src = "input speed: f32\nspec slow = G[0, 2] (speed < 0.5)";
//! let words = compile_source(src, ".".as_ref()).map_err(|d| d[0].message.clone())?;
//! let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words))?;
//! let mut state = vec![0; table.state_words()];
//! let mut monitor = Monitor::new(table, &mut state)?;
//! let mut rho = vec![];
//! for speed in [0.1, 0.2, 0.3, 0.9] {
//!     rho.extend(monitor.step(&[speed])?.filter_map(|v| v.rho()));
//! }
//! rho.extend(monitor.finish().filter_map(|v| v.rho()));
//! assert_eq!(rho.len(), 4);
//! assert_eq!(rho[0], 0.5 - 0.3); // G[0,2] at t = 0 sees 0.1, 0.2, 0.3
//! assert!(rho[1] < 0.0); // at t = 1 the window reaches 0.9
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod ast;
pub mod check;
pub mod codegen;
pub mod diagnostic;
pub mod dump;
pub mod hir;
pub mod lexer;
pub mod limits;
pub mod lower;
pub mod npy;
pub mod parser;
pub mod reference;
pub mod trace;

use diagnostic::Diagnostic;
use std::path::Path;

/// Parses and checks `src` (target paths relative to `dir`): the program, if
/// there was no error, and every diagnostic (warnings too), in source order.
pub fn analyze(src: &str, dir: &Path) -> (Option<hir::Program>, Vec<Diagnostic>) {
    let (file, mut diagnostics) = parser::parse(src);
    let (program, more) = check::check(&file, &check::Context::new(dir));
    diagnostics.extend(more);
    // Only when nothing else failed: a spec that did not parse or check is
    // reported already, and "no spec" would only mislead.
    if program.specs.is_empty() && !diagnostics.iter().any(Diagnostic::is_error) {
        diagnostics.push(
            Diagnostic::file_error("the file declares no spec")
                .with_note("hint: add one, e.g. `spec reach = F[0, 30] (dist(z, goal) <= 0.3)`"),
        );
    }
    // Report in source order, file-level problems last.
    diagnostics.sort_by_key(|d| d.labels.first().map_or(u32::MAX, |l| l.span.start));
    let ok = !diagnostics.iter().any(Diagnostic::is_error);
    (ok.then_some(program), diagnostics)
}

/// Parses and checks `src` (target paths relative to `dir`); warnings are dropped.
///
/// # Errors
/// All diagnostics, if any is an error.
pub fn check_source(src: &str, dir: &Path) -> Result<hir::Program, Vec<Diagnostic>> {
    match analyze(src, dir) {
        (Some(program), _) => Ok(program),
        (None, diagnostics) => Err(diagnostics),
    }
}

/// Parses, checks and lowers `src` into table words (see [`etl_runtime::MonitorTable`]).
///
/// # Errors
/// All diagnostics, if any is an error.
pub fn compile_source(src: &str, dir: &Path) -> Result<Vec<u32>, Vec<Diagnostic>> {
    lower::lower(&check_source(src, dir)?)
}

/// Table bytes copied into an aligned buffer, for
/// [`etl_runtime::MonitorTable::from_bytes`] whatever buffer they came from.
pub struct AlignedBytes {
    words: Vec<u32>,
    len: usize,
}

impl AlignedBytes {
    /// Copies `bytes`.
    pub fn new(bytes: &[u8]) -> AlignedBytes {
        let mut words = vec![0u32; bytes.len().div_ceil(4)];
        bytemuck::cast_slice_mut::<u32, u8>(&mut words)[..bytes.len()].copy_from_slice(bytes);
        AlignedBytes { words, len: bytes.len() }
    }
    /// The bytes, 4-byte aligned, exactly as given.
    pub fn bytes(&self) -> &[u8] {
        &bytemuck::cast_slice(&self.words)[..self.len]
    }
}
