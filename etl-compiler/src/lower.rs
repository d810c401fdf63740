//! Lowering: [`crate::hir::Program`] → monitor table.
//!
//! Each distinct signal is one node computed once per frame, however often it
//! appears; identical sub-formulas are shared (the builder interns nodes).
//! Operands of different delays are aligned with delay lines. Two rewrites keep
//! every runtime node simple (both exact, since min and max distribute):
//!
//! - `φ U[a,b] ψ (t) = min( G[0,a−1] φ (t), max_{k∈[t+a,t+b]} min(ψ(k), min_{j∈[t+a,k)} φ(j)) )`
//!   for `a > 0` — the second part is the runtime's `Until` node. (The
//!   continuous-time rewrite `F[a,b]ψ ∧ G[0,a](φ U ψ)` is wrong in discrete time.)
//! - `φ S[a,b] ψ (t) = min( H[0,a−1] φ (t), max_{k∈[t−b,t−a]} min(ψ(k), min_{j∈(k,t−a]} φ(j)) )`.

use crate::diagnostic::{Diagnostic, Span};
use crate::hir::{CalibrationId, CalibrationUse, Formula, FormulaKind, Program, Signal, Unary};
use crate::limits::DEFAULT_MAX_STATE_BYTES;
use etl_runtime::robustness::{BOTTOM, TOP};
use etl_runtime::table::{BuildError, Calibration, DELAYS_DO_NOT_FIT, NodeId, Op, Sense, TableBuilder, Window};
use std::collections::{HashMap, HashSet};

/// Lowers a checked program into table words, refusing a monitor state over
/// [`DEFAULT_MAX_STATE_BYTES`] (see [`lower_with_limit`]).
///
/// # Errors
/// A diagnostic for each unbounded future operator (streaming cannot wait for
/// the end of the trace), and for tables too large to build.
pub fn lower(program: &Program) -> Result<Vec<u32>, Vec<Diagnostic>> {
    lower_with_limit(program, DEFAULT_MAX_STATE_BYTES)
}

/// [`lower`], refusing a table whose monitor state — with early verdicts,
/// the larger of the two modes — would exceed `max_state_bytes`, with the
/// error at the operator that holds the most of it.
///
/// # Errors
/// As [`lower`], and the state limit.
pub fn lower_with_limit(program: &Program, max_state_bytes: u64) -> Result<Vec<u32>, Vec<Diagnostic>> {
    let mut b = TableBuilder::new();
    let mut diagnostics = Vec::new();
    for input in &program.inputs {
        if let Err(e) = b.constrained_input(&input.name, input.kind, input.normalized, input.bounds) {
            diagnostics.push(internal(e, input.span));
        }
    }
    for t in &program.targets {
        if let Err(e) = b.target(&t.name, t.members, t.rows, t.cols, t.data.clone()) {
            diagnostics.push(internal(e, t.span));
        }
    }
    if let Some(rate) = program.rate_hz {
        b.rate_millihz((rate * 1000.0).round().min(u32::MAX as f64) as u32);
    }
    let mut l = Lowering {
        b,
        calibrations: &program.calibrations,
        signals: HashMap::new(),
        visited: HashSet::new(),
        lowered: HashMap::new(),
        spans: Vec::new(),
        failure: None,
    };
    // Signal nodes come first in evaluation order, then the predicates: the
    // monitor runs a leading run of comparisons in a tight loop of its own,
    // without the per-node dispatch.
    diagnostics.extend(l.leaves(&program.specs).into_iter().map(|(span, e)| internal(e, span)));
    for spec in &program.specs {
        if let Some(f) = spec.formula.unbounded_future() {
            diagnostics.push(unbounded(f, &spec.name));
            continue;
        }
        match l.formula(&spec.formula) {
            Ok(root) => {
                l.b.spec(&spec.name, root);
            }
            Err(e) => diagnostics.push(l.failure.take().unwrap_or_else(|| internal(e, spec.span))),
        }
    }
    if !diagnostics.is_empty() {
        return Err(diagnostics);
    }
    l.check_state(max_state_bytes)?;
    let spans = std::mem::take(&mut l.spans);
    l.b.finish().map_err(|e| {
        let span = match e {
            BuildError::TooLarge { node, .. } => spans.get(node.index()).copied().unwrap_or_default(),
            _ => Span::default(),
        };
        vec![internal(e, span)]
    })
}

/// `bytes` in the unit that reads best.
fn bytes_text(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 => format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64),
        b if b >= 1 << 10 => format!("{:.1} KiB", b as f64 / 1024.0),
        b => format!("{b} bytes"),
    }
}

fn unbounded(f: &Formula, spec: &str) -> Diagnostic {
    // `f` is what `Formula::unbounded_future` found: an unbounded `F`/`G` or `U`.
    let op = if let FormulaKind::Temporal { op, .. } = &f.kind { op.letter() } else { "U" };
    let example = if op == "U" { "φ U[0, 300] ψ".to_string() } else { format!("{op}[0, 300] φ") };
    Diagnostic::error(
        format!("unbounded `{op}` in spec `{spec}` cannot be monitored on a stream"),
        f.span,
        "no upper bound",
    )
    .with_note(format!("hint: bound it, e.g. `{example}`: a streaming monitor must know how long to wait"))
    .with_note("`etlc eval` accepts unbounded future operators on finite traces")
}

fn internal(e: BuildError, span: Span) -> Diagnostic {
    if let BuildError::BadNode { reason: DELAYS_DO_NOT_FIT, .. } = e {
        return Diagnostic::error(
            format!(
                "the windows here make the monitor wait more than {} frames for a verdict (the format's limit)",
                etl_runtime::table::MAX_FRAMES
            ),
            span,
            "too long a wait",
        )
        .with_note("a future window's upper bound adds to the delay of everything inside it");
    }
    Diagnostic::error(format!("cannot build the monitor table: {e}"), span, "while lowering this")
}

struct Lowering<'p> {
    b: TableBuilder,
    /// The program's calibration files, by [`CalibrationId`].
    calibrations: &'p [CalibrationUse],
    signals: HashMap<Signal, NodeId>,
    /// (formula, negated) pairs whose predicates are added: a shared operand
    /// (a `let` used twice) is walked once, so lowering stays linear in the
    /// program (the builder would intern the nodes anyway; this bounds time).
    visited: HashSet<(*const Formula, bool)>,
    /// The node of each formula already lowered, and of each negation.
    lowered: HashMap<(*const Formula, bool), NodeId>,
    /// Where each node came from (by node id), for errors about one node.
    spans: Vec<Span>,
    /// The first node that could not be built, reported at the innermost
    /// formula that failed rather than at its spec.
    failure: Option<Diagnostic>,
}

impl Lowering<'_> {
    /// Attributes the nodes added since the last call to `span`.
    fn attribute(&mut self, span: Span) {
        let n = self.b.node_count();
        self.spans.resize(n, span);
    }

    /// Refuses a monitor state over `max_bytes` (with early verdicts, the
    /// larger mode), at the operator that holds the largest share.
    fn check_state(&self, max_bytes: u64) -> Result<(), Vec<Diagnostic>> {
        let shares = self.b.node_state_words();
        let plain = shares.iter().fold(shares.len() as u64, |sum, &(region, _)| sum.saturating_add(region));
        let early = shares.iter().fold(plain, |sum, &(_, ring)| sum.saturating_add(ring));
        let bytes = early.saturating_mul(4);
        if bytes <= max_bytes {
            return Ok(());
        }
        let (node, share) = shares
            .iter()
            .enumerate()
            .map(|(i, &(region, ring))| (i, region.saturating_add(ring)))
            .max_by_key(|&(_, words)| words)
            .unwrap_or((0, 0));
        let span = self.spans.get(node).copied().unwrap_or_default();
        Err(vec![
            Diagnostic::error(
                format!(
                    "the monitor would need {} of state with early verdicts ({} without); the limit is {}",
                    bytes_text(bytes),
                    bytes_text(plain.saturating_mul(4)),
                    bytes_text(max_bytes)
                ),
                span,
                format!("this operator alone keeps {}", bytes_text(share.saturating_mul(4))),
            )
            .with_note("a window keeps one value per frame it spans (two for `U` and `S`)")
            .with_note("hint: narrow the window, or raise the limit with `--max-state` (e.g. `--max-state 1GiB`)"),
        ])
    }

    fn signals(&mut self, f: &Formula) -> Result<(), BuildError> {
        if !self.visited.insert((f.key(), false)) {
            return Ok(());
        }
        if let FormulaKind::Pred { signal, .. } = f.kind {
            let op = match signal {
                Signal::Scalar(input) => Op::Input { input },
                Signal::Dist { metric, input, target } => Op::Dist { metric, input, target },
            };
            let id = self.b.node(op)?;
            self.attribute(f.span);
            self.signals.insert(signal, id);
        }
        f.children().into_iter().try_for_each(|c| crate::limits::with_stack(|| self.signals(c)))
    }

    /// Every predicate's signal node, then its comparison node, in the order
    /// `lower` wants them.
    fn leaves(&mut self, specs: &[crate::hir::Spec]) -> Vec<(Span, BuildError)> {
        let mut errors = Vec::new();
        for spec in specs {
            if let Err(e) = self.signals(&spec.formula) {
                errors.push((spec.span, e));
            }
        }
        self.visited.clear();
        for spec in specs {
            if let Err(e) = self.predicates(&spec.formula, false) {
                errors.push((spec.span, e));
            }
        }
        errors
    }

    /// Adds the comparison node of every predicate of `f` (`negated`: of `¬f`),
    /// with the polarity [`Lowering::formula`] will give it, so that they all
    /// come right after the signals; `formula` then finds them interned.
    fn predicates(&mut self, f: &Formula, negated: bool) -> Result<(), BuildError> {
        if !self.visited.insert((f.key(), negated)) {
            return Ok(());
        }
        match &f.kind {
            FormulaKind::Pred { signal, sense, threshold, calibration } => {
                self.cmp(*signal, *sense, *threshold, *calibration, negated)?;
                self.attribute(f.span);
            }
            FormulaKind::Not(x) => crate::limits::with_stack(|| self.predicates(x, !negated))?,
            FormulaKind::Implies(a, b) => {
                crate::limits::with_stack(|| self.predicates(a, true))?;
                crate::limits::with_stack(|| self.predicates(b, false))?;
            }
            // A negation above these is a `Not` node: their predicates keep their sense.
            FormulaKind::Const(_)
            | FormulaKind::And(..)
            | FormulaKind::Or(..)
            | FormulaKind::Temporal { .. }
            | FormulaKind::Until { .. }
            | FormulaKind::Since { .. } => {
                for c in f.children() {
                    crate::limits::with_stack(|| self.predicates(c, false))?;
                }
            }
        }
        Ok(())
    }

    /// The comparison node of a predicate, or of its negation (the sense
    /// flipped: the same bits, see [`Lowering::negated`]).
    /// The comparison node of a predicate, with the record of the
    /// calibration its threshold came from.
    fn cmp(
        &mut self,
        signal: Signal,
        sense: Sense,
        threshold: f32,
        calibration: Option<CalibrationId>,
        negated: bool,
    ) -> Result<NodeId, BuildError> {
        let sense = match (sense, negated) {
            (s, false) => s,
            (Sense::Below, true) => Sense::Above,
            (Sense::Above, true) => Sense::Below,
        };
        let node = self.b.node(Op::Cmp { signal: self.signals[&signal], sense, threshold })?;
        if let Some(u) = calibration.and_then(|id| self.calibrations.get(id.0 as usize)) {
            self.b.calibration(Calibration {
                node,
                mode: u.mode,
                alpha: u.alpha as f32,
                family: u.family,
                file_sha256: u.file_sha256,
            });
        }
        Ok(node)
    }

    fn delay(&self, x: NodeId) -> u32 {
        self.b.delay(x)
    }

    /// Both operands delayed to the larger delay (and at least `min`).
    fn aligned(&mut self, x: NodeId, y: NodeId, min: u32) -> Result<(NodeId, NodeId), BuildError> {
        let d = self.delay(x).max(self.delay(y)).max(min);
        Ok((self.b.align(x, d)?, self.b.align(y, d)?))
    }

    fn and(&mut self, x: NodeId, y: NodeId) -> Result<NodeId, BuildError> {
        let (x, y) = self.aligned(x, y, 0)?;
        self.b.node(Op::And { x, y })
    }

    /// The node computing `f` (`negated`: `¬f`), lowered once however often
    /// `f` is shared.
    fn formula(&mut self, f: &Formula) -> Result<NodeId, BuildError> {
        self.memo(f, false)
    }

    fn negated(&mut self, f: &Formula) -> Result<NodeId, BuildError> {
        self.memo(f, true)
    }

    fn memo(&mut self, f: &Formula, negated: bool) -> Result<NodeId, BuildError> {
        if let Some(&id) = self.lowered.get(&(f.key(), negated)) {
            return Ok(id);
        }
        let id = crate::limits::with_stack(|| if negated { self.lower_negated(f) } else { self.lower(f) });
        let id = id.inspect_err(|e| {
            if self.failure.is_none() {
                self.failure = Some(internal(e.clone(), f.span));
            }
        })?;
        self.attribute(f.span);
        self.lowered.insert((f.key(), negated), id);
        Ok(id)
    }

    fn lower(&mut self, f: &Formula) -> Result<NodeId, BuildError> {
        Ok(match &f.kind {
            FormulaKind::Const(v) => self.b.node(Op::Const { value: if *v { TOP } else { BOTTOM } })?,
            FormulaKind::Pred { signal, sense, threshold, calibration } => {
                self.cmp(*signal, *sense, *threshold, *calibration, false)?
            }
            FormulaKind::Not(x) => self.negated(x)?,
            FormulaKind::And(a, b) => {
                let (a, b) = (self.formula(a)?, self.formula(b)?);
                self.and(a, b)?
            }
            FormulaKind::Or(a, b) => {
                let (a, b) = (self.formula(a)?, self.formula(b)?);
                let (x, y) = self.aligned(a, b, 0)?;
                self.b.node(Op::Or { x, y })?
            }
            FormulaKind::Implies(a, b) => {
                let not_a = self.negated(a)?;
                let b = self.formula(b)?;
                let (x, y) = self.aligned(not_a, b, 0)?;
                self.b.node(Op::Or { x, y })?
            }
            FormulaKind::Temporal { op, window, body } => {
                let x = self.formula(body)?;
                self.temporal(*op, *window, x)?
            }
            FormulaKind::Until { window: Some(window), phi, psi } => {
                let (p, q) = (self.formula(phi)?, self.formula(psi)?);
                let (pa, qa) = self.aligned(p, q, 0)?;
                let witness = self.b.node(Op::Until { phi: pa, psi: qa, window: *window })?;
                if window.lo == 0 {
                    witness
                } else {
                    let hold = self.b.node(Op::Always { x: p, window: Window { lo: 0, hi: window.lo - 1 } })?;
                    self.and(hold, witness)?
                }
            }
            FormulaKind::Since { window, phi, psi } => {
                let (p, q) = (self.formula(phi)?, self.formula(psi)?);
                match window {
                    None => {
                        let (phi, psi) = self.aligned(p, q, 0)?;
                        self.b.node(Op::SinceUnbounded { phi, psi })?
                    }
                    Some(window) => {
                        let (pa, qa) = self.aligned(p, q, window.lo)?;
                        let witness = self.b.node(Op::Since { phi: pa, psi: qa, window: *window })?;
                        if window.lo == 0 {
                            witness
                        } else {
                            let hold =
                                self.b.node(Op::Historically { x: p, window: Window { lo: 0, hi: window.lo - 1 } })?;
                            self.and(hold, witness)?
                        }
                    }
                }
            }
            // Rejected by `lower` before this is reached.
            FormulaKind::Until { window: None, .. } => {
                return Err(BuildError::BadNode { op: Op::Const { value: 0.0 }, reason: "unbounded until" });
            }
        })
    }

    /// `¬f`, with the negation folded where that gives the same bits and one
    /// node fewer per frame: `¬(s > c)` is `s < c` (`0 − (s − c)` and
    /// `c − s` round alike, and neither is `−0`), `¬¬f` is `f`, `¬true` is
    /// `false`. Elsewhere a `Not` node.
    fn lower_negated(&mut self, f: &Formula) -> Result<NodeId, BuildError> {
        match &f.kind {
            FormulaKind::Pred { signal, sense, threshold, calibration } => {
                self.cmp(*signal, *sense, *threshold, *calibration, true)
            }
            FormulaKind::Not(x) => self.formula(x),
            FormulaKind::Const(v) => self.b.node(Op::Const { value: if *v { BOTTOM } else { TOP } }),
            FormulaKind::And(..)
            | FormulaKind::Or(..)
            | FormulaKind::Implies(..)
            | FormulaKind::Temporal { .. }
            | FormulaKind::Until { .. }
            | FormulaKind::Since { .. } => {
                let x = self.formula(f)?;
                self.b.node(Op::Not { x })
            }
        }
    }

    fn temporal(&mut self, op: Unary, window: Option<Window>, x: NodeId) -> Result<NodeId, BuildError> {
        let node = match (op, window) {
            (Unary::Eventually, Some(window)) => Op::Eventually { x, window },
            (Unary::Always, Some(window)) => Op::Always { x, window },
            (Unary::Once | Unary::Historically, Some(window)) => {
                // A past window ending `lo` frames back needs an operand at least that late.
                let x = self.b.align(x, self.delay(x).max(window.lo))?;
                if op == Unary::Once { Op::Once { x, window } } else { Op::Historically { x, window } }
            }
            (Unary::Once, None) => Op::OnceUnbounded { x },
            (Unary::Historically, None) => Op::HistoricallyUnbounded { x },
            (Unary::Eventually | Unary::Always, None) => {
                return Err(BuildError::BadNode { op: Op::Const { value: 0.0 }, reason: "unbounded future" });
            }
        };
        self.b.node(node)
    }
}
