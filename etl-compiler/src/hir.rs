//! The checked program: names resolved, shapes and metrics checked, bounds in
//! frames. This is what the reference evaluator interprets and the lowering
//! turns into a table.

use crate::diagnostic::Span;
use etl_runtime::table::{CalibrationMode, InputId, InputKind, Metric, Range, Sense, TargetId, Window};
use std::collections::HashSet;
use std::fmt;
use std::rc::Rc;

/// A checked spec file.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Inputs in declaration (frame) order.
    pub inputs: Vec<Input>,
    /// Targets, loaded.
    pub targets: Vec<Target>,
    /// Specs in declaration order.
    pub specs: Vec<Spec>,
    /// Lets that checked, in declaration order (already inlined into the specs;
    /// kept to name sub-formulas in reports and plots).
    pub lets: Vec<Let>,
    /// The declared frame rate, if any.
    pub rate_hz: Option<f64>,
    /// The calibration files thresholds were read from, in first-use order.
    pub calibrations: Vec<CalibrationUse>,
}

/// Index into [`Program::calibrations`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CalibrationId(pub u32);

/// A threshold read from a calibration file (`calibrated("file.json")`).
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationUse {
    /// The path as written in the spec.
    pub path: String,
    /// Where it is written.
    pub span: Span,
    /// SHA-256 of the file's bytes (recorded in the table).
    pub file_sha256: [u8; 32],
    /// The threshold it gives.
    pub epsilon: f32,
    /// Which error its α bounds.
    pub mode: CalibrationMode,
    /// The miscoverage asked for (for the whole family).
    pub alpha: f64,
    /// How many predicates share α.
    pub family: u32,
}

impl Program {
    /// Floats in one frame.
    pub fn frame_len(&self) -> usize {
        self.inputs.iter().map(|i| i.kind.len()).sum()
    }
    /// Every distinct predicate atom of the specs — a signal and a threshold,
    /// whatever the comparison's direction (`p` and `!p` are one atom) — in
    /// [`Atom::order`]: an atom's index here is its *rank*, which breaks ties
    /// between witnesses (docs/LANGUAGE.md, "Explanations").
    pub fn atoms(&self) -> Vec<Atom> {
        let mut atoms: Vec<Atom> = Vec::new();
        for spec in &self.specs {
            for f in spec.formula.post_order() {
                if let FormulaKind::Pred { signal, threshold, .. } = f.kind {
                    atoms.push(Atom { signal, threshold });
                }
            }
        }
        atoms.sort_by(Atom::order);
        atoms.dedup_by(|a, b| a.order(b).is_eq());
        atoms
    }

    /// Every distinct distance signal the specs use, in first-use order.
    pub fn distance_signals(&self) -> Vec<Signal> {
        let mut seen = Vec::new();
        for spec in &self.specs {
            for f in spec.formula.post_order() {
                if let FormulaKind::Pred { signal: s @ Signal::Dist { .. }, .. } = f.kind
                    && !seen.contains(&s)
                {
                    seen.push(s);
                }
            }
        }
        seen
    }

    /// Offset of input `i`'s first float in a frame.
    pub fn input_offset(&self, i: InputId) -> usize {
        self.inputs[..i.index()].iter().map(|i| i.kind.len()).sum()
    }
}

/// A declared input.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// Its name.
    pub name: String,
    /// Its shape.
    pub kind: InputKind,
    /// Declared `normalized` (unit norm per embedding or patch).
    pub normalized: bool,
    /// Declared bounds of a scalar (`in [lo, hi]`), else unbounded.
    pub bounds: Range,
    /// Its declaration.
    pub span: Span,
}

/// A loaded target, with the layout its uses gave it.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Its name.
    pub name: String,
    /// Members of the set (1 for a single embedding).
    pub members: u32,
    /// Rows per member (1 for vectors, patches for patch sets).
    pub rows: u32,
    /// Floats per row.
    pub cols: u32,
    /// `members × rows × cols` floats.
    pub data: Vec<f32>,
    /// One norm per row ([`etl_runtime::distance::norm`]).
    pub norms: Vec<f32>,
    /// The file it was read from, as resolved (empty for generated targets).
    pub path: std::path::PathBuf,
    /// Its declaration.
    pub span: Span,
}

impl Target {
    /// A view in the runtime's terms, so both sides share the distance code.
    pub fn view(&self) -> etl_runtime::table::Embeddings<'_> {
        etl_runtime::table::Embeddings {
            members: self.members,
            rows: self.rows,
            cols: self.cols,
            data: &self.data,
            norms: &self.norms,
        }
    }
}

/// A named formula.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// Its name.
    pub name: String,
    /// Its formula.
    pub formula: Rc<Formula>,
    /// Its name's span.
    pub span: Span,
}

/// A named sub-formula (`let name = formula`).
#[derive(Clone, Debug, PartialEq)]
pub struct Let {
    /// Its name.
    pub name: String,
    /// Its formula: shared by every formula that names it, with the same spans.
    pub formula: Rc<Formula>,
}

/// A predicate's atom: what it compares and with what, not in which direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Atom {
    /// The signal.
    pub signal: Signal,
    /// The threshold.
    pub threshold: f32,
}

impl Atom {
    /// The atoms' order: scalar inputs before distances, then by input,
    /// metric and target, then by threshold.
    pub fn order(&self, other: &Atom) -> std::cmp::Ordering {
        let key = |s: Signal| match s {
            Signal::Scalar(i) => (0, i.0, 0, 0),
            Signal::Dist { metric, input, target } => (1, input.0, metric.code(), target.0),
        };
        key(self.signal).cmp(&key(other.signal)).then(self.threshold.total_cmp(&other.threshold))
    }
}

/// What a predicate compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Signal {
    /// A scalar input's value.
    Scalar(InputId),
    /// `metric(input, target)`.
    Dist {
        /// The metric.
        metric: Metric,
        /// The input.
        input: InputId,
        /// The target.
        target: TargetId,
    },
}

/// A formula with its source span.
///
/// Operands are shared ([`Rc`]): a `let` used twice is one formula with two
/// parents, so a file's program is a DAG no larger than the file. Passes that
/// walk it remember what they have visited (by address, see
/// [`Formula::key`]) so that they stay linear in the program's size too.
#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    /// What it is.
    pub kind: FormulaKind,
    /// Where it was written (for lets: in the `let`).
    pub span: Span,
    /// Levels of operators from here to the deepest leaf (a leaf is 1).
    depth: u32,
}

/// Temporal operators over one operand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unary {
    /// `F`: max over the future window.
    Eventually,
    /// `G`: min over the future window.
    Always,
    /// `O`: max over the past window.
    Once,
    /// `H`: min over the past window.
    Historically,
}

impl Unary {
    /// Whether the window looks back.
    pub fn is_past(self) -> bool {
        matches!(self, Unary::Once | Unary::Historically)
    }
    /// The operator's letter.
    pub fn letter(self) -> &'static str {
        match self {
            Unary::Eventually => "F",
            Unary::Always => "G",
            Unary::Once => "O",
            Unary::Historically => "H",
        }
    }
}

/// A formula's form. Windows are `None` when unbounded: to the end of the
/// trace for future operators, to its start for past ones.
#[derive(Clone, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum FormulaKind {
    /// `true` / `false`.
    Const(bool),
    /// `signal <= threshold` (`Below`) or `signal >= threshold` (`Above`).
    /// `calibration`: the file the threshold came from, if it did.
    Pred {
        signal: Signal,
        sense: Sense,
        threshold: f32,
        calibration: Option<CalibrationId>,
    },
    Not(Rc<Formula>),
    And(Rc<Formula>, Rc<Formula>),
    Or(Rc<Formula>, Rc<Formula>),
    /// `a -> b`, robustness `max(−ρa, ρb)`.
    Implies(Rc<Formula>, Rc<Formula>),
    Temporal {
        op: Unary,
        window: Option<Window>,
        body: Rc<Formula>,
    },
    /// `phi U[a,b] psi`.
    Until {
        window: Option<Window>,
        phi: Rc<Formula>,
        psi: Rc<Formula>,
    },
    /// `phi S[a,b] psi`.
    Since {
        window: Option<Window>,
        phi: Rc<Formula>,
        psi: Rc<Formula>,
    },
}

impl Formula {
    /// A formula with no source position (for generated formulas).
    pub fn new(kind: FormulaKind) -> Formula {
        Formula::at(kind, Span::default())
    }

    /// A formula written at `span`.
    pub fn at(kind: FormulaKind, span: Span) -> Formula {
        let below = children(&kind).iter().map(|c| c.depth).max().unwrap_or(0);
        Formula { kind, span, depth: below.saturating_add(1) }
    }

    /// Levels of operators from here to the deepest leaf, `let`s expanded
    /// (a predicate or a constant is 1); see [`crate::limits::MAX_NESTING`].
    pub fn depth(&self) -> usize {
        self.depth as usize
    }

    /// This formula's identity while the program lives: shared operands
    /// (a `let` used twice) have one key.
    pub fn key(&self) -> *const Formula {
        self
    }

    /// Operands, in order.
    pub fn children(&self) -> Vec<&Formula> {
        children(&self.kind)
    }

    /// Every distinct sub-formula (this one included), each once however
    /// often it is shared, operands before the formulas that use them.
    pub fn post_order(&self) -> Vec<&Formula> {
        let mut seen = HashSet::new();
        let mut order = Vec::new();
        // An explicit stack: (formula, whether its operands are done).
        let mut stack = vec![(self, false)];
        while let Some((f, expanded)) = stack.pop() {
            if expanded {
                order.push(f);
            } else if seen.insert(f.key()) {
                stack.push((f, true));
                stack.extend(f.children().into_iter().rev().map(|c| (c, false)));
            }
        }
        order
    }

    /// The outermost unbounded future operator inside, if any (streaming
    /// rejects them).
    pub fn unbounded_future(&self) -> Option<&Formula> {
        let mut seen = HashSet::new();
        let mut stack = vec![self];
        while let Some(f) = stack.pop() {
            if !seen.insert(f.key()) {
                continue;
            }
            let unbounded = match &f.kind {
                FormulaKind::Temporal { op, window, .. } => window.is_none() && !op.is_past(),
                FormulaKind::Until { window, .. } => window.is_none(),
                FormulaKind::Since { .. }
                | FormulaKind::Const(_)
                | FormulaKind::Pred { .. }
                | FormulaKind::Not(_)
                | FormulaKind::And(..)
                | FormulaKind::Or(..)
                | FormulaKind::Implies(..) => false,
            };
            if unbounded {
                return Some(f);
            }
            stack.extend(f.children().into_iter().rev());
        }
        None
    }

    /// Renders the formula in spec syntax, naming inputs and targets from `program`.
    pub fn display<'a>(&'a self, program: &'a Program) -> impl fmt::Display + 'a {
        Show { f: self, p: program }
    }
}

fn children(kind: &FormulaKind) -> Vec<&Formula> {
    match kind {
        FormulaKind::Const(_) | FormulaKind::Pred { .. } => vec![],
        FormulaKind::Not(x) | FormulaKind::Temporal { body: x, .. } => vec![x],
        FormulaKind::And(a, b) | FormulaKind::Or(a, b) | FormulaKind::Implies(a, b) => vec![a, b],
        FormulaKind::Until { phi, psi, .. } | FormulaKind::Since { phi, psi, .. } => vec![phi, psi],
    }
}

struct Show<'a> {
    f: &'a Formula,
    p: &'a Program,
}

impl fmt::Display for Show<'_> {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        crate::limits::with_stack(|| self.show(out))
    }
}

impl Show<'_> {
    fn show(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.p;
        let sub = |f| Show { f, p };
        let window = |w: &Option<Window>| w.map_or(String::new(), |w| format!("[{}, {}]", w.lo, w.hi));
        match &self.f.kind {
            FormulaKind::Const(b) => write!(out, "{b}"),
            FormulaKind::Pred { signal, sense, threshold, .. } => {
                match *signal {
                    Signal::Scalar(i) => write!(out, "{}", self.p.inputs[i.index()].name)?,
                    Signal::Dist { metric, input, target } => write!(
                        out,
                        "{}({}, {})",
                        metric.name(),
                        self.p.inputs[input.index()].name,
                        self.p.targets[target.index()].name
                    )?,
                }
                let op = if *sense == Sense::Below { "<=" } else { ">=" };
                write!(out, " {op} {threshold:?}")
            }
            FormulaKind::Not(x) => write!(out, "!({})", sub(x)),
            FormulaKind::And(a, b) => write!(out, "({}) && ({})", sub(a), sub(b)),
            FormulaKind::Or(a, b) => write!(out, "({}) || ({})", sub(a), sub(b)),
            FormulaKind::Implies(a, b) => write!(out, "({}) -> ({})", sub(a), sub(b)),
            FormulaKind::Temporal { op, window: w, body } => {
                write!(out, "{}{} ({})", op.letter(), window(w), sub(body))
            }
            FormulaKind::Until { window: w, phi, psi } => write!(out, "({}) U{} ({})", sub(phi), window(w), sub(psi)),
            FormulaKind::Since { window: w, phi, psi } => write!(out, "({}) S{} ({})", sub(phi), window(w), sub(psi)),
        }
    }
}
