//! The checked program: names resolved, shapes and metrics checked, bounds in
//! frames. This is what the reference evaluator interprets and the lowering
//! turns into a table.

use crate::diagnostic::Span;
use etl_runtime::table::{InputId, InputKind, Metric, Range, Sense, TargetId, Window};
use std::fmt;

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
}

impl Program {
    /// Floats in one frame.
    pub fn frame_len(&self) -> usize {
        self.inputs.iter().map(|i| i.kind.len()).sum()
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
    pub formula: Formula,
    /// Its name's span.
    pub span: Span,
}

/// A named sub-formula (`let name = formula`).
#[derive(Clone, Debug, PartialEq)]
pub struct Let {
    /// Its name.
    pub name: String,
    /// Its formula: inlined where it is used, with the same spans.
    pub formula: Formula,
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
#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    /// What it is.
    pub kind: FormulaKind,
    /// Where it was written (for lets: in the `let`).
    pub span: Span,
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
    Pred {
        signal: Signal,
        sense: Sense,
        threshold: f32,
    },
    Not(Box<Formula>),
    And(Box<Formula>, Box<Formula>),
    Or(Box<Formula>, Box<Formula>),
    /// `a -> b`, robustness `max(−ρa, ρb)`.
    Implies(Box<Formula>, Box<Formula>),
    Temporal {
        op: Unary,
        window: Option<Window>,
        body: Box<Formula>,
    },
    /// `phi U[a,b] psi`.
    Until {
        window: Option<Window>,
        phi: Box<Formula>,
        psi: Box<Formula>,
    },
    /// `phi S[a,b] psi`.
    Since {
        window: Option<Window>,
        phi: Box<Formula>,
        psi: Box<Formula>,
    },
}

impl Formula {
    /// A formula with no source position (for generated formulas).
    pub fn new(kind: FormulaKind) -> Formula {
        Formula { kind, span: Span::default() }
    }

    /// Operands, in order.
    pub fn children(&self) -> Vec<&Formula> {
        match &self.kind {
            FormulaKind::Const(_) | FormulaKind::Pred { .. } => vec![],
            FormulaKind::Not(x) | FormulaKind::Temporal { body: x, .. } => vec![x],
            FormulaKind::And(a, b) | FormulaKind::Or(a, b) | FormulaKind::Implies(a, b) => vec![a, b],
            FormulaKind::Until { phi, psi, .. } | FormulaKind::Since { phi, psi, .. } => vec![phi, psi],
        }
    }

    /// The first unbounded future operator inside, if any (streaming rejects them).
    pub fn unbounded_future(&self) -> Option<&Formula> {
        match &self.kind {
            FormulaKind::Temporal { op, window: None, .. } if !op.is_past() => Some(self),
            FormulaKind::Until { window: None, .. } => Some(self),
            FormulaKind::Temporal { .. }
            | FormulaKind::Until { .. }
            | FormulaKind::Since { .. }
            | FormulaKind::Const(_)
            | FormulaKind::Pred { .. }
            | FormulaKind::Not(_)
            | FormulaKind::And(..)
            | FormulaKind::Or(..)
            | FormulaKind::Implies(..) => self.children().into_iter().find_map(Formula::unbounded_future),
        }
    }

    /// Renders the formula in spec syntax, naming inputs and targets from `program`.
    pub fn display<'a>(&'a self, program: &'a Program) -> impl fmt::Display + 'a {
        Show { f: self, p: program }
    }
}

struct Show<'a> {
    f: &'a Formula,
    p: &'a Program,
}

impl fmt::Display for Show<'_> {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.p;
        let sub = |f| Show { f, p };
        let window = |w: &Option<Window>| w.map_or(String::new(), |w| format!("[{}, {}]", w.lo, w.hi));
        match &self.f.kind {
            FormulaKind::Const(b) => write!(out, "{b}"),
            FormulaKind::Pred { signal, sense, threshold } => {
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
