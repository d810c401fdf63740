//! What happened on a recorded trace, spec by spec: ρ(t) of each spec and of
//! the predicates it is made of, the frame where each predicate first holds
//! (a goal first reached) and the spans where the spec is violated. `etlc plot`
//! draws it; `etlc eval` prints its summary.

use etl_compiler::hir::{Formula, FormulaKind, Program};
use etl_compiler::reference;
use etl_compiler::trace::Trace;

/// One spec over a trace.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecReport {
    /// The spec's name.
    pub name: String,
    /// `ρ(spec, t)` for every frame `t`.
    pub values: Vec<f32>,
    /// Its predicates, in order of first appearance, each once.
    pub predicates: Vec<PredicateReport>,
    /// When ρ(0) < 0: the predicate and frame that decide it (`etlc explain`).
    pub witness: Option<WitnessMark>,
}

/// Where a violation comes from: the witness of ρ(spec, 0).
#[derive(Clone, Debug, PartialEq)]
pub struct WitnessMark {
    /// The frame.
    pub frame: usize,
    /// The predicate's label (as in [`PredicateReport::label`]).
    pub predicate: String,
    /// Whether the spec negates it there (`!near_man_in_suit`).
    pub negated: bool,
}

/// One predicate (an atomic comparison) of a spec over a trace.
#[derive(Clone, Debug, PartialEq)]
pub struct PredicateReport {
    /// The `let` that names it, or its text (`cos(z, taxi) <= 0.25`).
    pub label: String,
    /// `ρ(predicate, t)` for every frame `t`.
    pub values: Vec<f32>,
    /// The first frame where it holds (ρ ≥ 0): the goal first reached.
    pub first_holds: Option<usize>,
}

impl SpecReport {
    /// Maximal runs of frames `[start, end)` where ρ(t) < 0.
    pub fn violations(&self) -> Vec<(usize, usize)> {
        runs(&self.values, |v| v < 0.0)
    }
    /// The first `t` where ρ(t) < 0.
    pub fn first_violation(&self) -> Option<usize> {
        self.values.iter().position(|&v| v < 0.0)
    }
}

/// A Markdown table: each spec's ρ(0), its verdict, where it is first
/// violated, and the frame where each of its predicates first holds.
pub fn table(specs: &[SpecReport]) -> String {
    let mut out =
        String::from("| spec | ρ(0) | verdict | first violated at t | predicates: first frame where each holds |\n");
    out.push_str("|---|---|---|---|---|\n");
    for s in specs {
        let rho0 = s.values.first().copied().unwrap_or(f32::NAN);
        let verdict = if rho0 > 0.0 {
            "satisfied"
        } else if rho0 < 0.0 {
            "violated"
        } else {
            "boundary"
        };
        let first_violation = s.first_violation().map_or("never".to_string(), |t| t.to_string());
        let goals: Vec<String> = s
            .predicates
            .iter()
            .map(|p| format!("`{}` {}", p.label, p.first_holds.map_or("never".to_string(), |k| k.to_string())))
            .collect();
        out.push_str(&format!("| `{}` | {rho0:.4} | {verdict} | {first_violation} | {} |\n", s.name, goals.join(", ")));
    }
    out
}

/// Evaluates every spec and its predicates on `trace` with the reference evaluator.
///
/// ```
/// use etl_compiler::trace::Trace;
/// use etlc::report;
/// let src = "input u: f32\nlet high = u >= 1\nspec reach = F[0, 3] high";
/// let program = etl_compiler::check_source(src, ".".as_ref()).unwrap();
/// let trace = Trace::from_frames(1, vec![0.0, 0.5, 1.5, 0.2]);
/// let specs = report::report(&program, &trace);
/// assert_eq!(specs[0].predicates[0].label, "high");
/// assert_eq!(specs[0].predicates[0].first_holds, Some(2));
/// assert_eq!(specs[0].first_violation(), Some(3));
/// ```
pub fn report(program: &Program, trace: &Trace) -> Vec<SpecReport> {
    program
        .specs
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            let atoms = spec.formula.post_order().into_iter().filter(|f| matches!(f.kind, FormulaKind::Pred { .. }));
            let mut predicates: Vec<PredicateReport> = Vec::new();
            for atom in atoms {
                let label = label(program, atom);
                if predicates.iter().any(|p| p.label == label) {
                    continue;
                }
                let values = reference::evaluate(program, atom, trace);
                let first_holds = values.iter().position(|&v| v >= 0.0);
                predicates.push(PredicateReport { label, values, first_holds });
            }
            let values = reference::evaluate(program, &spec.formula, trace);
            let violated = values.first().is_some_and(|&v| v < 0.0);
            let witness = violated
                .then(|| reference::explain::explain(program, i, trace, 0).ok())
                .flatten()
                .and_then(|e| e.witness)
                .map(|leaf| WitnessMark {
                    frame: leaf.frame,
                    predicate: leaf.predicate.trim_start_matches('!').to_string(),
                    negated: leaf.negated,
                });
            SpecReport { name: spec.name.clone(), values, predicates, witness }
        })
        .collect()
}

/// A predicate's name: the `let` whose formula it is (same span, same form),
/// else its text.
fn label(program: &Program, atom: &Formula) -> String {
    program
        .lets
        .iter()
        .find(|l| *l.formula == *atom)
        .map_or_else(|| atom.display(program).to_string(), |l| l.name.clone())
}

fn runs(values: &[f32], inside: impl Fn(f32) -> bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for (t, &v) in values.iter().enumerate() {
        match (inside(v), start) {
            (true, None) => start = Some(t),
            (false, Some(s)) => {
                out.push((s, t));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((s, values.len()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn violation_runs_are_maximal_and_close_at_the_end() {
        assert_eq!(runs(&[1.0, -1.0, -2.0, 0.0, -1.0], |v| v < 0.0), vec![(1, 3), (4, 5)]);
        assert_eq!(runs(&[], |v: f32| v < 0.0), vec![]);
    }

    #[test]
    fn predicates_are_named_by_their_let_or_their_text_and_listed_once() {
        let src = "input u: f32\nlet high = u >= 1\nspec s = F[0, 2] high && G[0, 2] (u <= 5) && O high";
        let program = etl_compiler::check_source(src, ".".as_ref()).unwrap();
        let trace = Trace::from_frames(1, vec![0.0, 2.0, 6.0]);
        let r = report(&program, &trace);
        let labels: Vec<&str> = r[0].predicates.iter().map(|p| p.label.as_str()).collect();
        assert_eq!(labels, ["high", "u <= 5.0"]);
        assert_eq!(r[0].predicates[1].first_holds, Some(0));
        assert_eq!(r[0].predicates[1].values, vec![5.0, 3.0, -1.0]);
    }
}
