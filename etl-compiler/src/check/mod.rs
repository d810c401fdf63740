//! Name resolution and checking: [`crate::ast::File`] → [`crate::hir::Program`].
//!
//! Every problem is collected; a declaration that fails is left out and the
//! rest are still checked, so one run reports everything.

mod calibrated;
mod distance;

use distance::one_of;

use crate::ast::{self, BinaryTemporal, CmpOp, Expr, ExprKind, Ident, Item, Operand, UnaryTemporal};
use crate::diagnostic::{Diagnostic, Span};
use crate::hir::{CalibrationUse, Formula, FormulaKind, Input, Let, Program, Signal, Spec, Target, Unary};
use crate::lexer::Unit;
use crate::limits::MAX_NESTING;
use crate::npy;
use etl_runtime::table::{InputId, InputKind, MAX_FRAMES, Metric, Range, Sense, TargetId, Window};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Where target paths are resolved from, and how files are read.
pub struct Context {
    /// The spec file's directory: target paths are relative to it.
    pub base_dir: PathBuf,
}

impl Context {
    /// Resolves target paths against `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Context {
        Context { base_dir: dir.into() }
    }
}

enum Name {
    Input(InputId),
    /// An input whose declaration failed (reported there): its uses are not
    /// reported again as unknown names.
    BrokenInput,
    Target {
        id: Option<TargetId>,
    },
    Let(Option<Rc<Formula>>),
}

struct TargetSlot {
    name: String,
    path: PathBuf,
    span: Span,
    array: npy::Array,
    /// (members, rows, cols) fixed by the first use.
    layout: Option<(u32, u32, u32, Span)>,
    /// The SHA-256 of the projection a patch target was made through (an
    /// `.npz` target's `projection_sha256`), if its file records one.
    projection: Option<Vec<u8>>,
}

struct Checker<'c> {
    ctx: &'c Context,
    /// Names of lets and targets that some formula refers to.
    used: std::collections::HashSet<String>,
    diagnostics: Vec<Diagnostic>,
    names: HashMap<String, (Name, Span)>,
    inputs: Vec<Input>,
    targets: Vec<TargetSlot>,
    /// Each input's projection (see `same_projection`): its hash, and the
    /// target and distance that fixed it.
    projections: std::collections::HashMap<InputId, (Vec<u8>, String, Span)>,
    specs: Vec<Spec>,
    lets: Vec<Let>,
    spec_names: HashMap<String, Span>,
    metric: Option<(Metric, Span)>,
    rate: Option<(f64, Span)>,
    /// A `rate` was declared but refused (reported once, there).
    rate_failed: bool,
    /// Calibration files read, each once.
    calibrations: Vec<CalibrationUse>,
}

/// Checks a parsed file. Returns the program (with the declarations that
/// checked) and every diagnostic.
pub fn check(file: &ast::File, ctx: &Context) -> (Program, Vec<Diagnostic>) {
    let mut c = Checker {
        ctx,
        used: Default::default(),
        diagnostics: vec![],
        names: HashMap::new(),
        inputs: vec![],
        targets: vec![],
        projections: std::collections::HashMap::new(),
        specs: vec![],
        lets: Vec::new(),
        spec_names: HashMap::new(),
        metric: None,
        rate: None,
        rate_failed: false,
        calibrations: Vec::new(),
    };
    for item in &file.items {
        c.item(item);
    }
    c.warn_unused(file);
    c.finish()
}

/// The most floats a frame may hold: 64 MiB of embeddings per camera frame.
pub const MAX_FRAME_FLOATS: usize = 1 << 24;

fn suggest<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> Option<&'a str> {
    fn distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut prev = row[0];
            row[0] = i + 1;
            for (j, &cb) in b.iter().enumerate() {
                let cur = row[j + 1];
                row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
                prev = cur;
            }
        }
        row[b.len()]
    }
    candidates
        .map(|c| (distance(name, c), c))
        .filter(|&(d, c)| d <= 2.max(c.len() / 3) && d < c.len())
        .min()
        .map(|x| x.1)
}

impl Checker<'_> {
    /// Warns of unused lets and targets — only when nothing failed, since an
    /// error (a misspelt name, say) is often why something looks unused.
    fn warn_unused(&mut self, file: &ast::File) {
        if self.diagnostics.iter().any(Diagnostic::is_error) {
            return;
        }
        for item in &file.items {
            let (name, what) = match item {
                Item::Let { name, .. } => (name, "let"),
                Item::Target { name, .. } => (name, "target"),
                _ => continue,
            };
            if !self.used.contains(&name.name) && self.names.get(&name.name).is_some_and(|(_, s)| *s == name.span) {
                self.diagnostics.push(
                    Diagnostic::warning(format!("{what} `{}` is never used", name.name), name.span, "unused")
                        .with_note("hint: use it in a spec, or remove it"),
                );
            }
        }
    }

    fn error(&mut self, d: Diagnostic) {
        self.diagnostics.push(d);
    }

    fn declare(&mut self, ident: &Ident, name: Name) -> bool {
        if let Some((_, first)) = self.names.get(&ident.name) {
            let first = *first;
            self.error(
                Diagnostic::error(format!("`{}` is declared twice", ident.name), ident.span, "declared again here")
                    .with_label(first, "first declared here")
                    .with_note("hint: inputs, targets and lets share one namespace; rename one"),
            );
            return false;
        }
        self.names.insert(ident.name.clone(), (name, ident.span));
        true
    }

    /// Checks one declaration: each kind in a method of its own below.
    fn item(&mut self, item: &Item) {
        match item {
            Item::Input { name, ty, normalized, bounds } => self.input_item(name, ty, normalized, bounds),
            Item::Target { name, path, path_span } => self.target_item(name, path, path_span),
            Item::Metric { name } => self.metric_item(name),
            Item::Rate { value, span } => self.rate_item(value, span),
            Item::Let { name, body } => self.let_item(name, body),
            Item::Spec { name, body } => self.spec_item(name, body),
        }
    }

    /// `input name: f32[..] [normalized] [in [lo, hi]]`: its shape and declarations.
    fn input_item(
        &mut self,
        name: &Ident,
        ty: &ast::Type,
        normalized: &Option<Span>,
        bounds: &Option<(f64, f64, Span)>,
    ) {
        if let Some((d, span)) = ty.dims.iter().find(|(d, _)| *d > MAX_FRAME_FLOATS as u64) {
            self.error(
                Diagnostic::error(format!("dimension {d} is too large"), *span, "too large")
                    .with_note(format!("a frame holds at most {MAX_FRAME_FLOATS} floats (all inputs together)")),
            );
            self.declare(name, Name::BrokenInput);
            return;
        }
        let kind = match ty.dims.as_slice() {
            [] => InputKind::Scalar,
            [(d, _)] => InputKind::Vector { dims: *d as u32 },
            [(n, _), (d, _)] => InputKind::Patches { patches: *n as u32, dims: *d as u32 },
            _ => {
                self.error(
                    Diagnostic::error("an input has at most two dimensions", ty.span, "too many dimensions")
                        .with_note("hint: `f32`, `f32[768]` (an embedding) or `f32[256][384]` (patches)"),
                );
                self.declare(name, Name::BrokenInput);
                return;
            }
        };
        let frame_len: usize = self.inputs.iter().map(|i| i.kind.len()).sum::<usize>() + kind.len();
        if frame_len > MAX_FRAME_FLOATS {
            self.error(
                Diagnostic::error(format!("frames would hold {frame_len} floats"), ty.span, "too large")
                    .with_note(format!("a frame holds at most {MAX_FRAME_FLOATS} floats (all inputs together)")),
            );
            self.declare(name, Name::BrokenInput);
            return;
        }
        let scalar = kind == InputKind::Scalar;
        if let (Some(span), true) = (normalized, scalar) {
            self.error(
                Diagnostic::error("a scalar cannot be normalized", *span, "only embeddings have a norm")
                    .with_note("hint: bound a scalar instead: `in [0, 5]`"),
            );
        }
        let mut range = Range::ALL;
        if let Some((lo, hi, span)) = *bounds {
            let (l, h) = (lo as f32, hi as f32);
            if !scalar {
                self.error(
                    Diagnostic::error("only scalar inputs can be bounded", span, "bounds on an embedding")
                        .with_note("hint: declare embeddings `normalized` instead"),
                );
            } else if !(l.is_finite() && h.is_finite()) || l > h {
                self.error(Diagnostic::error(
                    format!("bounds [{lo}, {hi}] are not finite f32s with lo <= hi"),
                    span,
                    "bad bounds",
                ));
            } else {
                range = Range { lo: l, hi: h };
            }
        }
        let id = InputId(self.inputs.len() as u32);
        if self.declare(name, Name::Input(id)) {
            self.inputs.push(Input {
                name: name.name.clone(),
                kind,
                normalized: normalized.is_some() && !scalar,
                bounds: range,
                span: name.span,
            });
        }
    }

    /// `target name = "file.npy"` (or an `.npz` with arrays `target` and,
    /// for patch sets, `projection_sha256`): the array, checked.
    fn target_item(&mut self, name: &Ident, path: &str, path_span: &Span) {
        let full = self.ctx.base_dir.join(path);
        // A FIFO or a device would block the compiler or feed it forever.
        let regular = match std::fs::metadata(&full) {
            Ok(m) if !m.is_file() => Err(format!("`{}` is not a regular file", full.display())),
            _ => Ok(()),
        };
        let npz = full.extension().is_some_and(|e| e.eq_ignore_ascii_case("npz"));
        let mut projection = None;
        let loaded = regular.and_then(|()| {
            if !npz {
                return npy::load_npy(&full);
            }
            projection = npy::load_npz_bytes(&full, "projection_sha256", 32)?;
            let mut arrays = npy::load_npz_arrays(&full, &["target"])
                .map_err(|e| format!("{e} (a target .npz holds `target` and, optionally, `projection_sha256`)"))?;
            Ok(arrays.remove(0).1)
        });
        let array = match loaded {
            Ok(a) => Some(a),
            Err(e) => {
                self.error(Diagnostic::error(format!("cannot load target `{}`", name.name), *path_span, e).with_note(
                    format!("paths are relative to the spec file's directory ({})", display_dir(&self.ctx.base_dir)),
                ));
                None
            }
        };
        let array = array.and_then(|a| self.check_target_array(name, *path_span, a));
        let id = array.map(|array| {
            let slot =
                TargetSlot { name: name.name.clone(), path: full, span: name.span, array, layout: None, projection };
            self.targets.push(slot);
            TargetId(self.targets.len() as u32 - 1)
        });
        self.declare(name, Name::Target { id });
    }

    /// `metric m`: the default metric of `dist`.
    fn metric_item(&mut self, name: &Ident) {
        // A similarity cannot be the default: `dist(z, t) <= c` would mean "far".
        let Some(metric) = Metric::from_name(&name.name).filter(|m| !m.is_similarity()) else {
            let distances = Metric::ALL.into_iter().filter(|m| !m.is_similarity()).map(Metric::name);
            self.error(
                Diagnostic::error(format!("unknown metric `{}`", name.name), name.span, "not a distance")
                    .with_note(format!("hint: the default metric is one of {}", one_of(distances))),
            );
            return;
        };
        if let Some((_, first)) = self.metric {
            self.error(
                Diagnostic::error("the default metric is declared twice", name.span, "declared again here")
                    .with_label(first, "first declared here"),
            );
            return;
        }
        self.metric = Some((metric, name.span));
    }

    /// `rate r Hz`: the frame rate that seconds convert with.
    fn rate_item(&mut self, value: &f64, span: &Span) {
        if !(value.is_finite() && *value > 0.0) {
            self.error(Diagnostic::error("the frame rate must be positive", *span, "not a positive rate"));
            // Bounds in seconds are then not checked (not "no rate declared").
            self.rate_failed = true;
        } else if let Some((_, first)) = self.rate {
            self.error(
                Diagnostic::error("the frame rate is declared twice", *span, "declared again here")
                    .with_label(first, "first declared here"),
            );
        } else {
            self.rate = Some((*value, *span));
        }
    }

    /// `let name = φ`: a named formula.
    fn let_item(&mut self, name: &Ident, body: &Expr) {
        let formula = self.formula(body);
        if let Some(f) = &formula {
            self.lets.push(Let { name: name.name.clone(), formula: f.clone() });
        }
        self.declare(name, Name::Let(formula));
    }

    /// `spec name = φ`: a spec to monitor.
    fn spec_item(&mut self, name: &Ident, body: &Expr) {
        let formula = self.formula(body);
        if formula.is_none() && !self.diagnostics.iter().any(Diagnostic::is_error) {
            // Every way a formula fails reports why (here, or at the target or
            // rate it depends on); should one not, the spec must still not
            // vanish in silence.
            self.error(Diagnostic::error(
                format!("spec `{}` could not be checked (a compiler bug: please report it)", name.name),
                name.span,
                "not checked",
            ));
        }
        if let Some(first) = self.spec_names.get(&name.name) {
            let first = *first;
            self.error(
                Diagnostic::error(format!("spec `{}` is declared twice", name.name), name.span, "declared again here")
                    .with_label(first, "first declared here"),
            );
            return;
        }
        self.spec_names.insert(name.name.clone(), name.span);
        if let Some(formula) = formula {
            self.specs.push(Spec { name: name.name.clone(), formula, span: name.span });
        }
    }

    fn check_target_array(&mut self, name: &Ident, span: Span, a: npy::Array) -> Option<npy::Array> {
        if a.shape.is_empty() || a.shape.len() > 3 || a.data.is_empty() {
            self.error(
                Diagnostic::error(format!("target `{}` has shape {}", name.name, a.shape_text()), span, "unusable shape")
                    .with_note("expected (d,) for an embedding, (m, d) for a set of m embeddings or one patch set, (k, m, d) for k patch sets"),
            );
            return None;
        }
        if let Some(i) = a.data.iter().position(|v| !v.is_finite()) {
            self.error(Diagnostic::error(
                format!("target `{}` has a non-finite value at flat index {i}", name.name),
                span,
                "NaN or infinite value in this file",
            ));
            return None;
        }
        Some(a)
    }

    fn finish(mut self) -> (Program, Vec<Diagnostic>) {
        self.check_families();
        let targets = self
            .targets
            .into_iter()
            .map(|t| {
                // An unused target keeps its file's own layout: rows of its last axis.
                let (members, rows, cols) = t.layout.map(|(m, r, c, _)| (m, r, c)).unwrap_or_else(|| {
                    let cols = *t.array.shape.last().unwrap_or(&1) as u32;
                    ((t.array.data.len() / cols.max(1) as usize) as u32, 1, cols)
                });
                let norms = t.array.data.chunks_exact(cols.max(1) as usize).map(etl_runtime::distance::norm).collect();
                Target { name: t.name, members, rows, cols, data: t.array.data, norms, path: t.path, span: t.span }
            })
            .collect();
        let program = Program {
            inputs: self.inputs,
            targets,
            specs: self.specs,
            lets: self.lets,
            rate_hz: self.rate.map(|r| r.0),
            calibrations: self.calibrations,
        };
        (program, self.diagnostics)
    }

    /// The checked formula of `e`, sharing the formulas of the lets it
    /// names; `None` after reporting why not.
    fn formula(&mut self, e: &Expr) -> Option<Rc<Formula>> {
        crate::limits::with_stack(|| self.formula_here(e))
    }

    fn formula_here(&mut self, e: &Expr) -> Option<Rc<Formula>> {
        let kind = match &e.kind {
            ExprKind::Bool(b) => FormulaKind::Const(*b),
            ExprKind::Ref(name) => return self.reference(name),
            ExprKind::Not(x) => FormulaKind::Not(self.formula(x)?),
            ExprKind::And(a, b) | ExprKind::Or(a, b) | ExprKind::Implies(a, b) => {
                let (a, b) = (self.formula(a), self.formula(b));
                let (a, b) = (a?, b?);
                match e.kind {
                    ExprKind::And(..) => FormulaKind::And(a, b),
                    ExprKind::Or(..) => FormulaKind::Or(a, b),
                    _ => FormulaKind::Implies(a, b),
                }
            }
            ExprKind::Unary { op, interval, body, .. } => {
                let window = self.window(interval.as_ref());
                let body = self.formula(body);
                let op = match op {
                    UnaryTemporal::Eventually => Unary::Eventually,
                    UnaryTemporal::Always => Unary::Always,
                    UnaryTemporal::Once => Unary::Once,
                    UnaryTemporal::Historically => Unary::Historically,
                };
                FormulaKind::Temporal { op, window: window?, body: body? }
            }
            ExprKind::Binary { op, interval, lhs, rhs, .. } => {
                let window = self.window(interval.as_ref());
                let (phi, psi) = (self.formula(lhs), self.formula(rhs));
                let (window, phi, psi) = (window?, phi?, psi?);
                match op {
                    BinaryTemporal::Until => FormulaKind::Until { window, phi, psi },
                    BinaryTemporal::Since => FormulaKind::Since { window, phi, psi },
                }
            }
            ExprKind::Cmp { lhs, op, rhs, .. } => self.comparison(lhs, *op, rhs)?,
        };
        let formula = Formula::at(kind, e.span);
        if formula.depth() > MAX_NESTING {
            // Only through lets: the parser bounds what is written in one place.
            // The operands are within the limit, so this is reported once.
            self.error(
                Diagnostic::error(
                    format!(
                        "formula nested {} levels deep once its lets are expanded (the limit is {MAX_NESTING})",
                        formula.depth()
                    ),
                    e.span,
                    "too deep",
                )
                .with_note("every let a formula names adds its own depth (docs/LANGUAGE.md, Limits)"),
            );
            return None;
        }
        Some(Rc::new(formula))
    }

    fn reference(&mut self, name: &Ident) -> Option<Rc<Formula>> {
        self.used.insert(name.name.clone());
        match self.names.get(&name.name) {
            Some((Name::Let(f), _)) => f.clone(),
            Some((Name::BrokenInput, _)) => None,
            Some((Name::Input(id), _)) => {
                let hint = if self.inputs[id.index()].kind == InputKind::Scalar {
                    format!("hint: compare it with a constant: `{} < 1.0`", name.name)
                } else {
                    format!("hint: compare a distance: `dist({}, target) <= 0.3`", name.name)
                };
                self.error(
                    Diagnostic::error(format!("`{}` is an input, not a formula", name.name), name.span, "an input")
                        .with_note(hint),
                );
                None
            }
            Some((Name::Target { .. }, _)) => {
                self.error(
                    Diagnostic::error(format!("`{}` is a target, not a formula", name.name), name.span, "a target")
                        .with_note(format!("hint: compare a distance to it: `dist(z, {}) <= 0.3`", name.name)),
                );
                None
            }
            None => {
                let lets: Vec<String> =
                    self.names.iter().filter(|(_, (n, _))| matches!(n, Name::Let(_))).map(|(k, _)| k.clone()).collect();
                let mut d = Diagnostic::error(format!("unknown name `{}`", name.name), name.span, "not declared");
                if let Some(s) = suggest(&name.name, lets.iter().map(String::as_str)) {
                    d = d.with_note(format!("hint: did you mean `{s}`?"));
                } else {
                    d = d.with_note("hint: declare it first with `let name = ...`");
                }
                self.error(d);
                None
            }
        }
    }

    /// The window in frames; `Some(None)` for no interval (unbounded).
    fn window(&mut self, interval: Option<&ast::Interval>) -> Option<Option<Window>> {
        let Some(iv) = interval else { return Some(None) };
        let lo = self.frames(&iv.lo);
        let hi = self.frames(&iv.hi);
        let (lo, hi) = (lo?, hi?);
        if lo > hi {
            self.error(
                Diagnostic::error(
                    format!("interval [{lo}, {hi}] is empty"),
                    iv.span,
                    "lower bound exceeds upper bound",
                )
                .with_note(format!("hint: write [{hi}, {lo}]")),
            );
            return None;
        }
        Some(Some(Window { lo, hi }))
    }

    fn frames(&mut self, b: &ast::Bound) -> Option<u32> {
        let (frames, what) = match b.unit {
            Unit::None => (b.value, "frames".to_string()),
            Unit::Seconds | Unit::Millis => {
                let Some((rate, _)) = self.rate else {
                    if self.rate_failed {
                        return None;
                    }
                    self.error(
                        Diagnostic::error(
                            "a bound in seconds needs a frame rate",
                            b.span,
                            "no `rate` declared before this",
                        )
                        .with_note("hint: declare `rate 30 Hz` at the top of the file, or give bounds in frames"),
                    );
                    return None;
                };
                let secs = if b.unit == Unit::Millis { b.value / 1000.0 } else { b.value };
                (secs * rate, format!("frames at {rate} Hz"))
            }
        };
        let rounded = frames.round();
        if frames < 0.0 {
            self.error(
                Diagnostic::error(format!("a bound cannot be negative ({})", b.value), b.span, "negative")
                    .with_note("hint: windows look ahead (F, G, U) or back (O, H, S) from 0: `F[0, 5]`"),
            );
            return None;
        }
        if frames.is_nan() || (frames - rounded).abs() > 1e-9 * rounded.max(1.0) {
            self.error(
                Diagnostic::error(
                    format!("bound is {frames} {what}, not a whole number of frames"),
                    b.span,
                    "not whole",
                )
                .with_note("hint: bounds must be whole, non-negative frame counts"),
            );
            return None;
        }
        if rounded >= MAX_FRAMES as f64 {
            self.error(Diagnostic::error(
                format!("bound of {rounded} frames is too large (the limit is {})", MAX_FRAMES - 1),
                b.span,
                "too large",
            ));
            return None;
        }
        Some(rounded as u32)
    }

    fn comparison(&mut self, lhs: &Operand, op: CmpOp, rhs: &Operand) -> Option<FormulaKind> {
        let constant = |o: &Operand| matches!(o, Operand::Number { .. } | Operand::Calibrated { .. });
        let (signal_side, constant_side, flipped) = match (lhs, rhs) {
            (c, other) if constant(c) => (other, c, true),
            (other, c) if constant(c) => (other, c, false),
            _ => {
                self.error(
                    Diagnostic::error(
                        "a comparison needs a constant on one side",
                        lhs.span().to(rhs.span()),
                        "no constant here",
                    )
                    .with_note("hint: `dist(z, goal) <= 0.3` or `speed < 0.5`"),
                );
                return None;
            }
        };
        if constant(signal_side) {
            self.error(
                Diagnostic::error("a comparison of two constants", lhs.span().to(rhs.span()), "no signal here")
                    .with_note("hint: use `true` or `false`"),
            );
            return None;
        }
        let signal = self.signal(signal_side);
        let (value, value_span, calibration) = match constant_side {
            Operand::Number { value, span } => (*value, *span, None),
            Operand::Calibrated { path, path_span, .. } => {
                let id = self.calibrated(path, *path_span, signal?, signal_side.span())?;
                (f64::from(self.calibrations[id.0 as usize].epsilon), *path_span, Some(id))
            }
            Operand::Call { .. } | Operand::Name(_) => return None,
        };
        let threshold = value as f32;
        if !threshold.is_finite() {
            self.error(Diagnostic::error(
                format!("threshold {value:e} is not a finite f32"),
                value_span,
                "thresholds must be finite 32-bit floats",
            ));
            return None;
        }
        // `signal < c` and `c > signal` both mean "signal below c".
        let below = matches!(op, CmpOp::Lt | CmpOp::Le) != flipped;
        let sense = if below { Sense::Below } else { Sense::Above };
        Some(FormulaKind::Pred { signal: signal?, sense, threshold, calibration })
    }

    fn signal(&mut self, operand: &Operand) -> Option<Signal> {
        match operand {
            Operand::Number { .. } | Operand::Calibrated { .. } => None,
            Operand::Name(name) => match self.names.get(&name.name) {
                Some((Name::Input(id), _)) if self.inputs[id.index()].kind == InputKind::Scalar => {
                    Some(Signal::Scalar(*id))
                }
                Some((Name::BrokenInput, _)) => None,
                Some((Name::Input(_), _)) => {
                    self.error(
                        Diagnostic::error(
                            format!("`{}` is an embedding, not a scalar", name.name),
                            name.span,
                            "not a scalar",
                        )
                        .with_note(format!("hint: compare a distance: `dist({}, target) <= 0.3`", name.name)),
                    );
                    None
                }
                _ => {
                    let scalars: Vec<String> =
                        self.inputs.iter().filter(|i| i.kind == InputKind::Scalar).map(|i| i.name.clone()).collect();
                    let mut d =
                        Diagnostic::error(format!("unknown scalar input `{}`", name.name), name.span, "not an input");
                    d = match suggest(&name.name, scalars.iter().map(String::as_str)) {
                        Some(s) => d.with_note(format!("hint: did you mean `{s}`?")),
                        None => d.with_note(format!("hint: declare it with `input {}: f32`", name.name)),
                    };
                    self.error(d);
                    None
                }
            },
            Operand::Call { func, args, span } => self.dist_call(func, args, *span),
        }
    }
}

fn display_dir(dir: &Path) -> String {
    if dir.as_os_str().is_empty() { ".".into() } else { dir.display().to_string() }
}
