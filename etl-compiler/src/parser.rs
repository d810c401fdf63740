//! Recursive-descent parser: tokens → [`crate::ast::File`]. Errors are collected; after
//! one, the parser skips to the next declaration and goes on.
//!
//! Precedence, loosest first: `->` (right-assoc), `||`, `&&`, `U`/`S`
//! (right-assoc), then prefix `!`, `F`, `G`, `O`, `H`. Chains of `&&` and
//! `||` become balanced trees (min and max are associative, so the value is
//! the same as left to right, bit for bit); every other way of nesting counts
//! against [`MAX_NESTING`], reported where the limit is passed.

use crate::ast::*;
use crate::diagnostic::{Diagnostic, Span};
use crate::lexer::{Tok, Token, Unit, lex};
use crate::limits::MAX_NESTING;
use etl_runtime::table::MAX_NAME_BYTES;

const ITEM_KEYWORDS: [&str; 6] = ["input", "target", "metric", "rate", "let", "spec"];
/// Words that cannot name inputs, targets or lets.
pub const RESERVED: [&str; 17] = [
    "input",
    "target",
    "metric",
    "rate",
    "let",
    "spec",
    "true",
    "false",
    "F",
    "G",
    "O",
    "H",
    "U",
    "S",
    "f32",
    "inf",
    "normalized",
];

/// Parses a spec file, returning the tree of everything that parsed and the
/// diagnostics for everything that did not.
///
/// ```
/// let (file, diags) = etl_compiler::parser::parse("input speed: f32\nspec slow = G[0, 9] (speed < 0.5)");
/// assert!(diags.is_empty());
/// assert_eq!(file.items.len(), 2);
/// ```
pub fn parse(src: &str) -> (File, Vec<Diagnostic>) {
    let mut diagnostics = Vec::new();
    let tokens = lex(src, &mut diagnostics);
    let mut p = Parser { tokens, pos: 0, depth: 0, diagnostics };
    let mut file = File::default();
    while !p.at_eof() {
        match p.item() {
            Ok(item) => {
                file.items.push(item);
                p.eat(&Tok::Semi);
            }
            Err(d) => {
                p.diagnostics.push(*d);
                p.recover();
            }
        }
    }
    (file, p.diagnostics)
}

type PResult<T> = Result<T, Box<Diagnostic>>;

struct Parser {
    tokens: Vec<Token>,
    pos: usize,
    /// Formula levels open at the cursor (see [`Parser::nested`]).
    depth: usize,
    diagnostics: Vec<Diagnostic>,
}

impl Parser {
    fn peek(&self) -> &Token {
        &self.tokens[self.pos.min(self.tokens.len() - 1)]
    }
    fn peek_at(&self, n: usize) -> &Tok {
        &self.tokens[(self.pos + n).min(self.tokens.len() - 1)].tok
    }
    fn at_eof(&self) -> bool {
        self.peek().tok == Tok::Eof
    }
    fn bump(&mut self) -> Token {
        let t = self.peek().clone();
        if self.pos < self.tokens.len() - 1 {
            self.pos += 1;
        }
        t
    }
    fn eat(&mut self, tok: &Tok) -> bool {
        if &self.peek().tok == tok {
            self.bump();
            true
        } else {
            false
        }
    }
    fn at_word(&self, w: &str) -> bool {
        matches!(&self.peek().tok, Tok::Ident(s) if s == w)
    }
    fn prev_end(&self) -> Span {
        let i = self.pos.saturating_sub(1);
        let e = self.tokens[i].span.end as usize;
        Span::new(e, e)
    }

    fn expected(&self, what: &str) -> Box<Diagnostic> {
        let t = self.peek();
        Box::new(Diagnostic::error(
            format!("expected {what}, found {}", t.tok.describe()),
            t.span,
            format!("expected {what}"),
        ))
    }

    fn expect(&mut self, tok: Tok, what: &str) -> PResult<Token> {
        if self.peek().tok == tok { Ok(self.bump()) } else { Err(self.expected(what)) }
    }

    /// Skips to the next token that starts a declaration. (`item` always
    /// consumes its keyword, so stopping at one always makes progress.)
    fn recover(&mut self) {
        while !self.at_eof() && !ITEM_KEYWORDS.iter().any(|k| self.at_word(k)) {
            self.bump();
        }
    }

    fn name(&mut self, what: &str) -> PResult<Ident> {
        match self.peek().tok.clone() {
            Tok::Ident(name) if RESERVED.contains(&name.as_str()) => {
                let t = self.peek();
                Err(Box::new(
                    Diagnostic::error(format!("`{name}` is a keyword, not a name"), t.span, format!("expected {what}"))
                        .with_note("hint: choose another name"),
                ))
            }
            Tok::Ident(name) if name.len() > MAX_NAME_BYTES => {
                let t = self.peek();
                Err(Box::new(Diagnostic::error(
                    format!("a name of {} bytes is too long (the limit is {MAX_NAME_BYTES})", name.len()),
                    t.span,
                    "too long",
                )))
            }
            Tok::Ident(name) => {
                let span = self.bump().span;
                Ok(Ident { name, span })
            }
            _ => Err(self.expected(what)),
        }
    }

    /// Runs `parse` one nesting level deeper, or reports the limit at the
    /// cursor: the parser's own recursion, and every later pass's, stays
    /// within [`MAX_NESTING`] levels.
    fn nested<T>(&mut self, parse: impl FnOnce(&mut Parser) -> PResult<T>) -> PResult<T> {
        if self.depth >= MAX_NESTING {
            let t = self.peek();
            return Err(Box::new(
                Diagnostic::error(
                    format!("formula nested more than {MAX_NESTING} levels deep"),
                    t.span,
                    format!("level {} starts here", MAX_NESTING + 1),
                )
                .with_note(
                    "the limit counts parentheses, `!`, `F`, `G`, `O`, `H`, `->`, `U` and `S` around this point (docs/LANGUAGE.md, Limits)",
                ),
            ));
        }
        self.depth += 1;
        let result = crate::limits::with_stack(|| parse(self));
        self.depth -= 1;
        result
    }

    fn item(&mut self) -> PResult<Item> {
        self.depth = 0;
        let kw = self.peek().clone();
        let word = match &kw.tok {
            Tok::Ident(w) if ITEM_KEYWORDS.contains(&w.as_str()) => w.clone(),
            _ => {
                return Err(Box::new(
                    Diagnostic::error(
                        format!("expected a declaration, found {}", kw.tok.describe()),
                        kw.span,
                        "expected `input`, `target`, `metric`, `rate`, `let` or `spec`",
                    )
                    .with_note("hint: a formula must be named: `spec name = ...`"),
                ));
            }
        };
        self.bump();
        match word.as_str() {
            "input" => {
                let name = self.name("an input name")?;
                self.expect(Tok::Colon, "`:` and a type")?;
                let ty = self.ty()?;
                let normalized = if self.at_word("normalized") { Some(self.bump().span) } else { None };
                let bounds = if self.at_word("in") { Some(self.bounds()?) } else { None };
                Ok(Item::Input { name, ty, normalized, bounds })
            }
            "target" => {
                let name = self.name("a target name")?;
                self.expect(Tok::Eq, "`=`")?;
                let t = self.peek().clone();
                match t.tok {
                    Tok::Str(path) => {
                        self.bump();
                        Ok(Item::Target { name, path, path_span: t.span })
                    }
                    _ => Err(Box::new(
                        (*self.expected("a quoted path to a .npy file"))
                            .with_note("hint: target kitchen = \"targets/kitchen.npy\""),
                    )),
                }
            }
            "metric" => Ok(Item::Metric { name: self.name("a metric (`l1`, `l2`, `cos`)")? }),
            "rate" => {
                let t = self.peek().clone();
                let Tok::Number { value, unit: Unit::None } = t.tok else {
                    return Err(self.expected("a frame rate, e.g. `rate 30 Hz`"));
                };
                self.bump();
                if !self.at_word("Hz") {
                    return Err(self.expected("`Hz`"));
                }
                let end = self.bump().span;
                Ok(Item::Rate { value, span: t.span.to(end) })
            }
            "let" | "spec" => {
                let name = self.name(if word == "let" { "a name" } else { "a spec name" })?;
                self.expect(Tok::Eq, "`=`")?;
                let body = self.formula()?;
                Ok(if word == "let" { Item::Let { name, body } } else { Item::Spec { name, body } })
            }
            _ => Err(self.expected("a declaration")),
        }
    }

    fn ty(&mut self) -> PResult<Type> {
        let start = self.peek().span;
        if !self.at_word("f32") {
            return Err(Box::new((*self.expected("a type")).with_note("hint: `f32`, `f32[768]` or `f32[256][384]`")));
        }
        self.bump();
        let mut dims = Vec::new();
        while self.eat(&Tok::LBracket) {
            let t = self.peek().clone();
            match t.tok {
                // Whole and exact in f64; the checker bounds the size (and still
                // declares the input, so that its uses are not "unknown").
                Tok::Number { value, unit: Unit::None } if value >= 1.0 && value.fract() == 0.0 && value < 9e15 => {
                    self.bump();
                    dims.push((value as u64, t.span));
                }
                _ => return Err(self.expected("a positive whole dimension")),
            }
            self.expect(Tok::RBracket, "`]`")?;
        }
        Ok(Type { dims, span: start.to(self.prev_end()) })
    }

    /// `in [lo, hi]` after a scalar input's type.
    fn bounds(&mut self) -> PResult<(f64, f64, Span)> {
        let start = self.bump().span;
        self.expect(Tok::LBracket, "`[` and the bounds, e.g. `in [0, 5]`")?;
        let number = |p: &mut Parser| match p.peek().tok {
            Tok::Number { value, unit: Unit::None } => {
                p.bump();
                Ok(value)
            }
            _ => Err(p.expected("a number")),
        };
        let lo = number(self)?;
        self.expect(Tok::Comma, "`,` between the bounds")?;
        let hi = number(self)?;
        let end = self.expect(Tok::RBracket, "`]`")?.span;
        Ok((lo, hi, start.to(end)))
    }

    fn formula(&mut self) -> PResult<Expr> {
        self.nested(|p| {
            let lhs = p.or()?;
            if p.peek().tok == Tok::Arrow {
                p.bump();
                let rhs = p.formula()?;
                let span = lhs.span.to(rhs.span);
                return Ok(Expr { kind: ExprKind::Implies(Box::new(lhs), Box::new(rhs)), span });
            }
            Ok(lhs)
        })
    }

    fn or(&mut self) -> PResult<Expr> {
        let mut operands = vec![self.and()?];
        while self.eat(&Tok::OrOr) {
            operands.push(self.and()?);
        }
        Ok(balanced(operands, ExprKind::Or))
    }

    fn and(&mut self) -> PResult<Expr> {
        let mut operands = vec![self.binary_temporal()?];
        while self.eat(&Tok::AndAnd) {
            operands.push(self.binary_temporal()?);
        }
        Ok(balanced(operands, ExprKind::And))
    }

    fn binary_temporal(&mut self) -> PResult<Expr> {
        let lhs = self.unary()?;
        let op = if self.at_word("U") {
            BinaryTemporal::Until
        } else if self.at_word("S") {
            BinaryTemporal::Since
        } else {
            return Ok(lhs);
        };
        let op_span = self.bump().span;
        let interval = self.interval()?;
        let rhs = self.nested(Parser::binary_temporal)?;
        let span = lhs.span.to(rhs.span);
        Ok(Expr { kind: ExprKind::Binary { op, op_span, interval, lhs: Box::new(lhs), rhs: Box::new(rhs) }, span })
    }

    fn unary(&mut self) -> PResult<Expr> {
        let t = self.peek().clone();
        if t.tok == Tok::Bang {
            self.bump();
            let body = self.nested(Parser::unary)?;
            let span = t.span.to(body.span);
            return Ok(Expr { kind: ExprKind::Not(Box::new(body)), span });
        }
        let op = match &t.tok {
            Tok::Ident(w) if w == "F" => Some(UnaryTemporal::Eventually),
            Tok::Ident(w) if w == "G" => Some(UnaryTemporal::Always),
            Tok::Ident(w) if w == "O" => Some(UnaryTemporal::Once),
            Tok::Ident(w) if w == "H" => Some(UnaryTemporal::Historically),
            _ => None,
        };
        if let Some(op) = op {
            self.bump();
            let interval = self.interval()?;
            let body = self.nested(Parser::unary)?;
            let span = t.span.to(body.span);
            return Ok(Expr { kind: ExprKind::Unary { op, op_span: t.span, interval, body: Box::new(body) }, span });
        }
        self.atom()
    }

    fn interval(&mut self) -> PResult<Option<Interval>> {
        if self.peek().tok != Tok::LBracket {
            return Ok(None);
        }
        let open = self.bump().span;
        let lo = self.bound()?;
        self.expect(Tok::Comma, "`,` between the bounds")?;
        let hi = self.bound()?;
        let close = self.expect(Tok::RBracket, "`]`")?.span;
        Ok(Some(Interval { lo, hi, span: open.to(close) }))
    }

    fn bound(&mut self) -> PResult<Bound> {
        let t = self.peek().clone();
        match t.tok {
            Tok::Number { value, unit } => {
                self.bump();
                Ok(Bound { value, unit, span: t.span })
            }
            Tok::Ident(w) if w == "inf" => Err(Box::new(
                Diagnostic::error("an interval bound cannot be `inf`", t.span, "expected a number")
                    .with_note("hint: leave out the interval for an unbounded operator: `F φ`, `O φ`"),
            )),
            _ => Err(Box::new(
                (*self.expected("a bound (frames, or seconds like `2s`)"))
                    .with_note("hint: intervals look like `[0, 30]`"),
            )),
        }
    }

    fn atom(&mut self) -> PResult<Expr> {
        let t = self.peek().clone();
        match &t.tok {
            Tok::LParen => {
                self.bump();
                let inner = self.formula()?;
                let close = self
                    .expect(Tok::RParen, "`)`")
                    .map_err(|d| Box::new(d.with_label(t.span, "this `(` is never closed")))?
                    .span;
                Ok(Expr { kind: inner.kind, span: t.span.to(close) })
            }
            Tok::Ident(w) if w == "true" || w == "false" => {
                self.bump();
                Ok(Expr { kind: ExprKind::Bool(w == "true"), span: t.span })
            }
            Tok::Ident(_) if !self.starts_comparison() => {
                let name = self.name("a formula")?;
                Ok(Expr { span: name.span, kind: ExprKind::Ref(name) })
            }
            Tok::Ident(_) | Tok::Number { .. } => self.comparison(),
            _ => Err(self.expected("a formula")),
        }
    }

    /// Whether the identifier at the cursor begins a comparison (`x < 1`,
    /// `dist(...) ...`) rather than naming a `let`.
    fn starts_comparison(&self) -> bool {
        matches!(self.peek_at(1), Tok::LParen | Tok::Lt | Tok::Le | Tok::Gt | Tok::Ge)
    }

    fn comparison(&mut self) -> PResult<Expr> {
        let lhs = self.operand()?;
        let t = self.peek().clone();
        let op = match t.tok {
            Tok::Lt => CmpOp::Lt,
            Tok::Le => CmpOp::Le,
            Tok::Gt => CmpOp::Gt,
            Tok::Ge => CmpOp::Ge,
            _ => {
                return Err(Box::new(
                    (*self.expected("a comparison (`<`, `<=`, `>`, `>=`)"))
                        .with_note("hint: a distance becomes a formula by comparing it: `dist(z, goal) <= 0.3`"),
                ));
            }
        };
        self.bump();
        let rhs = self.operand()?;
        let span = lhs.span().to(rhs.span());
        Ok(Expr { kind: ExprKind::Cmp { lhs, op, op_span: t.span, rhs }, span })
    }

    fn operand(&mut self) -> PResult<Operand> {
        let t = self.peek().clone();
        match t.tok {
            Tok::Number { value, unit: Unit::None } => {
                self.bump();
                Ok(Operand::Number { value, span: t.span })
            }
            Tok::Ident(w) if w == "calibrated" && *self.peek_at(1) == Tok::LParen => {
                let start = self.bump().span;
                self.bump();
                let t = self.peek().clone();
                let Tok::Str(path) = t.tok else {
                    return Err(Box::new(
                        (*self.expected("a quoted path to a calibration file"))
                            .with_note("hint: calibrated(\"at_taxi.json\"), as written by `etlc calibrate -o`"),
                    ));
                };
                self.bump();
                let close = self.expect(Tok::RParen, "`)`")?.span;
                Ok(Operand::Calibrated { path, path_span: t.span, span: start.to(close) })
            }
            Tok::Ident(_) if *self.peek_at(1) == Tok::LParen => {
                let func = self.name("a distance function")?;
                self.bump();
                let mut args = vec![self.name("an input name")?];
                while self.eat(&Tok::Comma) {
                    args.push(self.name("a target name")?);
                }
                let close = self.expect(Tok::RParen, "`)`")?.span;
                Ok(Operand::Call { span: func.span.to(close), func, args })
            }
            Tok::Ident(_) => Ok(Operand::Name(self.name("a scalar input")?)),
            _ => Err(self.expected("a number, a scalar input or a distance")),
        }
    }
}

/// `operands` joined by `join` (`&&` or `||`) as a balanced tree, the left
/// half one longer: `a && b && c` is `(a && b) && c` as before, and a chain of
/// n operands nests ⌈log₂ n⌉ levels instead of n.
fn balanced(mut operands: Vec<Expr>, join: fn(Box<Expr>, Box<Expr>) -> ExprKind) -> Expr {
    if operands.len() == 1 {
        return operands.pop().expect("one operand");
    }
    let right = operands.split_off(operands.len().div_ceil(2));
    let (lhs, rhs) = (balanced(operands, join), balanced(right, join));
    let span = lhs.span.to(rhs.span);
    Expr { kind: join(Box::new(lhs), Box::new(rhs)), span }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence() {
        let (f, d) = parse("spec s = !a && F[0,2] b || c U[1,3] d -> e");
        assert!(d.is_empty(), "{d:?}");
        let Item::Spec { body, .. } = &f.items[0] else { panic!() };
        let ExprKind::Implies(l, _) = &body.kind else { panic!("{body:?}") };
        let ExprKind::Or(and, until) = &l.kind else { panic!() };
        assert!(matches!(and.kind, ExprKind::And(..)));
        assert!(matches!(until.kind, ExprKind::Binary { op: BinaryTemporal::Until, .. }));
    }

    #[test]
    fn errors_are_collected_across_items() {
        let (f, d) = parse("spec a = F[0, ] x\nspec b = G[0,1] (y < 1)\nspec c = && ");
        assert_eq!(d.len(), 2, "{d:?}");
        assert_eq!(f.items.len(), 1);
        assert!(d[0].message.contains("expected a bound"), "{}", d[0].message);
    }

    #[test]
    fn comparison_sides() {
        let (f, d) = parse("spec a = 0.3 >= l2(z, t)");
        assert!(d.is_empty(), "{d:?}");
        let Item::Spec { body, .. } = &f.items[0] else { panic!() };
        assert!(matches!(&body.kind, ExprKind::Cmp { lhs: Operand::Number { .. }, op: CmpOp::Ge, .. }));
    }
}
