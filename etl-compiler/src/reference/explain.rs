//! Why `ρ(spec, t)` has its value: the chain from the spec down to one
//! predicate at one frame (`etlc explain`).
//!
//! The descent follows the witnesses of [`super::witness`]: at `∧`/`∨` the
//! operand whose witnessed value is the node's, at a window the earliest
//! frame whose value (and witness) the window's is, at `U`/`S` the witness
//! frame `k` and — when the value comes from `φ` — the earliest frame that
//! blocks it. Every step keeps the value: the leaf's robustness is exactly
//! `ρ(spec, t)` (negated along the way where a `¬` stands).
//!
//! ```
//! use etl_compiler::{reference::explain, trace::Trace};
//! let src = "input x: f32\nlet low = x < 0.5\nspec slow = G[0, 3] low";
//! let program = etl_compiler::check_source(src, ".".as_ref()).unwrap();
//! let trace = Trace::from_frames(1, vec![0.1, 0.2, 0.9, 0.3, 0.0]);
//! let e = explain::explain(&program, 0, &trace, 0).unwrap();
//! let leaf = e.witness.unwrap();
//! assert_eq!((leaf.predicate.as_str(), leaf.frame, leaf.robustness), ("low", 2, e.rho));
//! assert_eq!(e.rho, 0.5 - 0.9);
//! ```

use super::Evaluator;
use super::witness::Witnessed;
use crate::hir::{Formula, FormulaKind, Program, Signal, Unary};
use crate::trace::Trace;
use etl_runtime::table::{Sense, Window};
use serde::Serialize;
use std::fmt;

/// One step of the chain: at `formula`, time `t`, value `rho`, and why the
/// chain goes where it goes next.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    /// The sub-formula (its `let` name where it has one).
    pub formula: String,
    /// The time it is evaluated at.
    pub t: usize,
    /// Its value there.
    pub rho: f32,
    /// Why the chain continues where it does.
    pub reason: String,
}

/// The predicate at the end of the chain.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Leaf {
    /// Its `let` name, or its text; `!` in front where the chain negates it.
    pub predicate: String,
    /// The comparison itself, e.g. `cos(z, man_in_suit) <= 0.25`.
    pub comparison: String,
    /// What it compares: `cos(z, man_in_suit)`, or a scalar input's name.
    pub signal_name: String,
    /// Whether the chain passes an odd number of negations.
    pub negated: bool,
    /// The frame.
    pub frame: usize,
    /// The signal there: the distance, or the scalar input.
    pub signal: f32,
    /// The threshold.
    pub threshold: f32,
    /// The predicate's robustness there, with the chain's sign: exactly `ρ(spec, t)`.
    pub robustness: f32,
    /// The atom's rank ([`Program::atoms`]), which breaks ties.
    pub atom: u32,
}

/// Why `ρ(spec, t)` has its value.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Explanation {
    /// The spec.
    pub spec: String,
    /// The time.
    pub t: usize,
    /// `ρ(spec, t)`.
    pub rho: f32,
    /// `satisfied` (ρ > 0) or `violated`.
    pub verdict: &'static str,
    /// The chain, from the spec down.
    pub path: Vec<Step>,
    /// The predicate at its end; `None` when the value is a constant's or an
    /// empty window's (`±inf`).
    pub witness: Option<Leaf>,
    /// Why there is no witness, when there is none.
    pub no_witness: Option<String>,
}

/// Why `ρ(spec, t)` has its value, for spec number `spec` of `program`.
///
/// # Errors
/// A message if `spec` or `t` is out of range.
pub fn explain(program: &Program, spec: usize, trace: &Trace, t: usize) -> Result<Explanation, String> {
    let s = program.specs.get(spec).ok_or_else(|| format!("no spec number {spec}"))?;
    if t >= trace.len() {
        return Err(format!("t = {t} is past the trace's last frame ({})", trace.len().saturating_sub(1)));
    }
    let mut ev = Evaluator::<Witnessed>::keeping_all(program, trace);
    Ok(explain_with(&mut ev, program, s.name.clone(), &s.formula, trace.len(), t))
}

/// Every spec's explanation at `t`, sharing one evaluation.
pub fn explain_all(program: &Program, trace: &Trace, t: usize) -> Result<Vec<Explanation>, String> {
    if t >= trace.len() {
        return Err(format!("t = {t} is past the trace's last frame ({})", trace.len().saturating_sub(1)));
    }
    let mut ev = Evaluator::<Witnessed>::keeping_all(program, trace);
    Ok(program
        .specs
        .iter()
        .map(|s| explain_with(&mut ev, program, s.name.clone(), &s.formula, trace.len(), t))
        .collect())
}

/// The name a reader knows `f` by: its `let`'s, or its text (shortened).
fn name_of(program: &Program, f: &Formula) -> String {
    if let Some(l) = program.lets.iter().find(|l| std::ptr::eq(&*l.formula, f)) {
        return l.name.clone();
    }
    let text = f.display(program).to_string();
    if text.chars().count() > 72 {
        let cut: String = text.chars().take(69).collect();
        format!("{cut}...")
    } else {
        text
    }
}

/// `G[0, 250]`, with the seconds when the spec declares a rate: `G[0, 250] (0–10 s)`.
fn window_text(op: &str, w: &Option<Window>, rate_hz: Option<f64>) -> String {
    match (w, rate_hz) {
        (Some(w), Some(hz)) => {
            format!("{op}[{}, {}] ({}–{} s)", w.lo, w.hi, f64::from(w.lo) / hz, f64::from(w.hi) / hz)
        }
        (Some(w), None) => format!("{op}[{}, {}]", w.lo, w.hi),
        (None, _) => op.to_string(),
    }
}

fn explain_with(
    ev: &mut Evaluator<'_, Witnessed>,
    program: &Program,
    spec: String,
    root: &Formula,
    n: usize,
    t0: usize,
) -> Explanation {
    let rho = ev.eval(root)[t0].rho;
    let mut path = Vec::new();
    let (mut f, mut t, mut negated) = (root, t0, false);
    let mut no_witness = None;
    let witness = loop {
        let here = ev.eval(f)[t];
        let mut step = |reason: String| path.push(Step { formula: name_of(program, f), t, rho: here.rho, reason });
        match &f.kind {
            FormulaKind::Const(b) => {
                no_witness = Some(format!("the constant `{b}`"));
                break None;
            }
            FormulaKind::Pred { signal, sense, threshold, .. } => {
                let s = ev.signal(*signal, t);
                let signal_text = match *signal {
                    Signal::Scalar(i) => program.inputs[i.index()].name.clone(),
                    Signal::Dist { metric, input, target } => format!(
                        "{}({}, {})",
                        metric.name(),
                        program.inputs[input.index()].name,
                        program.targets[target.index()].name
                    ),
                };
                let op = if *sense == Sense::Below { "<=" } else { ">=" };
                let name = name_of(program, f);
                break Some(Leaf {
                    predicate: if negated { format!("!{name}") } else { name },
                    comparison: format!("{signal_text} {op} {threshold}"),
                    signal_name: signal_text,
                    negated,
                    frame: t,
                    signal: s,
                    threshold: *threshold,
                    robustness: if negated { etl_runtime::robustness::not(here.rho) } else { here.rho },
                    atom: here.witness.rank().unwrap_or(0),
                });
            }
            FormulaKind::Not(x) => {
                step(format!("the negation of `{}`", name_of(program, x)));
                negated = !negated;
                f = x;
            }
            FormulaKind::And(a, b) | FormulaKind::Or(a, b) => {
                let and = matches!(f.kind, FormulaKind::And(..));
                let (va, vb) = (ev.eval(a)[t], ev.eval(b)[t]);
                let (pick, other, vp, vo) = if va.same(here) { (a, b, va, vb) } else { (b, a, vb, va) };
                let (op, which) = if and { ("&&", "the lesser") } else { ("||", "the greater") };
                step(format!(
                    "{op}: `{}` (ρ = {}) is {which}; `{}` has ρ = {}",
                    name_of(program, pick),
                    vp.rho,
                    name_of(program, other),
                    vo.rho
                ));
                f = pick;
            }
            FormulaKind::Implies(a, b) => {
                let (na, vb) = (ev.eval(a)[t].negated(), ev.eval(b)[t]);
                if na.same(here) {
                    step(format!(
                        "->: the antecedent `{}` decides (ρ = {}; the consequent has {})",
                        name_of(program, a),
                        -na.rho,
                        vb.rho
                    ));
                    negated = !negated;
                    f = a;
                } else {
                    step(format!(
                        "->: the consequent `{}` decides (ρ = {}; the antecedent has {})",
                        name_of(program, b),
                        vb.rho,
                        -na.rho
                    ));
                    f = b;
                }
            }
            FormulaKind::Temporal { op, window, body } => {
                let (range, op_name) = match (op, window) {
                    (Unary::Eventually | Unary::Always, Some(w)) => (
                        t + w.lo as usize..(t + w.hi as usize + 1).min(n),
                        if *op == Unary::Always { "G" } else { "F" },
                    ),
                    (Unary::Once | Unary::Historically, Some(w)) => (
                        t.saturating_sub(w.hi as usize)..(t + 1).saturating_sub(w.lo as usize),
                        if *op == Unary::Historically { "H" } else { "O" },
                    ),
                    (Unary::Eventually | Unary::Always, None) => (t..n, if *op == Unary::Always { "G" } else { "F" }),
                    (Unary::Once | Unary::Historically, None) => {
                        (0..t + 1, if *op == Unary::Historically { "H" } else { "O" })
                    }
                };
                let head = window_text(op_name, window, program.rate_hz);
                let x = ev.eval(body);
                let found = range.clone().find(|&k| x[k].same(here));
                let Some(k) = found else {
                    no_witness = Some(format!("{head} at t = {t}: its window holds no frame of the trace"));
                    step(format!("{head}: no frame of its window is in the trace"));
                    break None;
                };
                let extreme = if matches!(op, Unary::Always | Unary::Historically) { "least" } else { "greatest" };
                step(format!(
                    "{head}: the {extreme} value over frames {}..={} is at frame {k}",
                    range.start,
                    range.end.saturating_sub(1)
                ));
                t = k;
                f = body;
            }
            FormulaKind::Until { window, phi, psi } | FormulaKind::Since { window, phi, psi } => {
                let until = matches!(f.kind, FormulaKind::Until { .. });
                let (p, q) = (ev.eval(phi), ev.eval(psi));
                // Witness frames k, each with φ required over [t, k) (until) or (k, t] (since).
                let ks: Vec<usize> = match (until, window) {
                    (true, Some(w)) => (t + w.lo as usize..(t + w.hi as usize + 1).min(n)).collect(),
                    (true, None) => (t..n).collect(),
                    (false, Some(w)) if (w.lo as usize) > t => vec![],
                    (false, Some(w)) => (t.saturating_sub(w.hi as usize)..=t - w.lo as usize).collect(),
                    (false, None) => (0..=t).collect(),
                };
                let head = window_text(if until { "U" } else { "S" }, window, program.rate_hz);
                // φ's least value between each witness frame and t: over
                // [t, k) for until (growing with k), over (k, t] for since
                // (shrinking with k: folded from t down, then read upwards).
                let top = Witnessed::TOP;
                let held: Vec<Witnessed> = if until {
                    let (mut acc, mut next) = (top, t);
                    ks.iter()
                        .map(|&k| {
                            while next < k {
                                acc = acc.min(p[next]);
                                next += 1;
                            }
                            acc
                        })
                        .collect()
                } else {
                    let (mut acc, mut next) = (top, t);
                    let mut down: Vec<Witnessed> = ks
                        .iter()
                        .rev()
                        .map(|&k| {
                            while next > k {
                                acc = acc.min(p[next]);
                                next -= 1;
                            }
                            acc
                        })
                        .collect();
                    down.reverse();
                    down
                };
                // The earliest witness frame whose value is the node's.
                let best = ks.iter().zip(&held).map(|(&k, &h)| (k, q[k].min(h))).find(|(_, c)| c.same(here));
                let Some((k, c)) = best else {
                    no_witness = Some(format!("{head} at t = {t}: no witness frame of its window is in the trace"));
                    step(format!("{head}: no witness frame is in the trace"));
                    break None;
                };
                if q[k].same(c) {
                    step(format!(
                        "{head}: the best witness is frame {k}, where `{}` has ρ = {} (and `{}` holds at least as well {})",
                        name_of(program, psi),
                        q[k].rho,
                        name_of(program, phi),
                        if until { "before it" } else { "after it" }
                    ));
                    t = k;
                    f = psi;
                } else {
                    let between: Vec<usize> = if until { (t..k).collect() } else { (k + 1..=t).collect() };
                    let j = between.into_iter().find(|&j| p[j].same(c)).unwrap_or(k);
                    step(format!(
                        "{head}: the best witness is frame {k}, blocked at frame {j}, where `{}` has ρ = {}",
                        name_of(program, phi),
                        p[j].rho
                    ));
                    t = j;
                    f = phi;
                }
            }
        }
    };
    // The root is the spec: call it by its name.
    if let Some(first) = path.first_mut() {
        first.formula = format!("spec `{spec}`");
    }
    let verdict = if rho > 0.0 { "satisfied" } else { "violated" };
    Explanation { spec, t: t0, rho, verdict, path, witness, no_witness }
}

impl Explanation {
    /// One line: the verdict and its witness, e.g. ``no_pedestrian` violated
    /// at t = 0 (ρ = -0.2097): !near_man_in_suit at frame 30: cos(z,
    /// man_in_suit) = 0.0403 <= 0.25``.
    pub fn one_line(&self) -> String {
        let head = format!("`{}` {} at t = {} (ρ = {})", self.spec, self.verdict, self.t, self.rho);
        match &self.witness {
            Some(w) => format!("{head}: {} at frame {}: {}", w.predicate, w.frame, w.relation()),
            None => format!("{head}: {}", self.no_witness.as_deref().unwrap_or("no witness")),
        }
    }
}

impl Leaf {
    /// The comparison with the signal's value: `cos(z, taxi) = 0.31 > 0.25`.
    pub fn relation(&self) -> String {
        let lhs = &self.signal_name;
        let rel = match self.signal.partial_cmp(&self.threshold) {
            Some(std::cmp::Ordering::Less) => "<",
            Some(std::cmp::Ordering::Greater) => ">",
            _ => "=",
        };
        format!("{lhs} = {} {rel} {}", self.signal, self.threshold)
    }
}

impl fmt::Display for Explanation {
    /// The whole chain, one step per line.
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(out, "`{}` {} at t = {} (ρ = {})", self.spec, self.verdict, self.t, self.rho)?;
        for (depth, s) in self.path.iter().enumerate() {
            writeln!(out, "{:indent$}at t = {}: {} (ρ = {})", "", s.t, s.formula, s.rho, indent = 2 + 2 * depth)?;
            writeln!(out, "{:indent$}{}", "", s.reason, indent = 4 + 2 * depth)?;
        }
        let indent = 2 + 2 * self.path.len();
        match &self.witness {
            Some(w) => writeln!(
                out,
                "{:indent$}witness: {} at frame {}: {} (robustness {})",
                "",
                w.predicate,
                w.frame,
                w.relation(),
                w.robustness
            ),
            None => writeln!(out, "{:indent$}no witness: {}", "", self.no_witness.as_deref().unwrap_or("—")),
        }
    }
}
