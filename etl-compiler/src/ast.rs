//! The syntax tree, as written (names not yet resolved).
//!
//! Variant fields are named for what they hold and are not documented one by one.
#![allow(missing_docs)]

use crate::diagnostic::Span;
use crate::lexer::Unit;

/// A name and where it is written.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    /// The name.
    pub name: String,
    /// Where.
    pub span: Span,
}

/// A whole spec file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct File {
    /// Declarations in source order.
    pub items: Vec<Item>,
}

/// One declaration.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// `input z: f32[768] normalized`, `input speed: f32 in [0, 5]`
    Input { name: Ident, ty: Type, normalized: Option<Span>, bounds: Option<(f64, f64, Span)> },
    /// `target kitchen = "targets/kitchen.npy"`
    Target { name: Ident, path: String, path_span: Span },
    /// `metric l2`
    Metric { name: Ident },
    /// `rate 30 Hz`
    Rate { value: f64, span: Span },
    /// `let near = dist(z, kitchen) <= 0.3`
    Let { name: Ident, body: Expr },
    /// `spec reach = F[0, 100] near`
    Spec { name: Ident, body: Expr },
}

/// `f32`, `f32[d]` or `f32[n][d]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Type {
    /// The dimensions, outermost first.
    pub dims: Vec<(u64, Span)>,
    /// The whole type.
    pub span: Span,
}

/// A formula.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Its whole extent.
    pub span: Span,
}

/// Unary temporal operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryTemporal {
    /// `F`, eventually.
    Eventually,
    /// `G`, always.
    Always,
    /// `O`, once.
    Once,
    /// `H`, historically.
    Historically,
}

/// Binary temporal operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinaryTemporal {
    /// `U`, until.
    Until,
    /// `S`, since.
    Since,
}

/// Comparison operators.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CmpOp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
}

/// A formula's form.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// `true` or `false`.
    Bool(bool),
    /// A `let` name.
    Ref(Ident),
    /// `!e`
    Not(Box<Expr>),
    /// `a && b`
    And(Box<Expr>, Box<Expr>),
    /// `a || b`
    Or(Box<Expr>, Box<Expr>),
    /// `a -> b`
    Implies(Box<Expr>, Box<Expr>),
    /// `F[a,b] e`, `G e`, ...
    Unary { op: UnaryTemporal, op_span: Span, interval: Option<Interval>, body: Box<Expr> },
    /// `a U[a,b] b`, `a S b`
    Binary { op: BinaryTemporal, op_span: Span, interval: Option<Interval>, lhs: Box<Expr>, rhs: Box<Expr> },
    /// `dist(z, t) <= 0.3`, `speed > 1`, `0.3 >= l2(z, t)`
    Cmp { lhs: Operand, op: CmpOp, op_span: Span, rhs: Operand },
}

/// One side of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub enum Operand {
    /// A constant.
    Number { value: f64, span: Span },
    /// `metric(input, target)`.
    Call { func: Ident, args: Vec<Ident>, span: Span },
    /// A scalar input.
    Name(Ident),
    /// `calibrated("at_taxi.json")`: the threshold of an `etlc calibrate` file.
    Calibrated { path: String, path_span: Span, span: Span },
}

impl Operand {
    /// Where the operand is written.
    pub fn span(&self) -> Span {
        match self {
            Operand::Number { span, .. } | Operand::Call { span, .. } | Operand::Calibrated { span, .. } => *span,
            Operand::Name(i) => i.span,
        }
    }
}

/// `[lo, hi]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: Bound,
    /// Upper bound.
    pub hi: Bound,
    /// The brackets and all.
    pub span: Span,
}

/// One bound of an interval.
#[derive(Clone, Debug, PartialEq)]
pub struct Bound {
    /// The number as written.
    pub value: f64,
    /// Frames, seconds or milliseconds.
    pub unit: Unit,
    /// Where.
    pub span: Span,
}
