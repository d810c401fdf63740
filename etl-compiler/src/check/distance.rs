//! Distance calls, `metric(input, target)` or `dist(input, target)`: the
//! metric chosen, the input and the target looked up, and the target's shape
//! checked against what the metric reads from that input.

use super::{Checker, Name, suggest};
use crate::ast::Ident;
use crate::diagnostic::{Diagnostic, Span};
use crate::hir::{Input, Signal};
use crate::npy;
use etl_runtime::table::{InputId, InputKind, Metric, TargetId};

/// The call names a distance can be written with: every metric's, and
/// `dist` (the spec's default metric).
fn distance_names() -> impl Iterator<Item = &'static str> {
    Metric::ALL.into_iter().map(Metric::name).chain(["dist"])
}

/// `names` as a list for a message: "`a`, `b` or `c`".
pub(super) fn one_of(names: impl Iterator<Item = &'static str>) -> String {
    let names: Vec<String> = names.map(|n| format!("`{n}`")).collect();
    match names.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// The closest of `candidates` to `name`, if close enough to be a typo.
impl Checker<'_> {
    pub(super) fn dist_call(&mut self, func: &Ident, args: &[Ident], span: Span) -> Option<Signal> {
        let explicit = Metric::from_name(&func.name);
        if explicit.is_none() && func.name != "dist" {
            let mut d = Diagnostic::error(format!("unknown distance `{}`", func.name), func.span, "not a distance");
            d = match suggest(&func.name, distance_names()) {
                Some(s) => d.with_note(format!("hint: did you mean `{s}`?")),
                None => d.with_note(format!("expected one of {}", one_of(distance_names()))),
            };
            self.error(d);
            return None;
        }
        let [input, target] = args else {
            self.error(Diagnostic::error(
                format!("`{}` takes 2 arguments (an input and a target), found {}", func.name, args.len()),
                span,
                "wrong number of arguments",
            ));
            return None;
        };
        // Both looked up, so that both are reported.
        let input_id = self.distance_input(input);
        let target_id = self.distance_target(target);
        // A target whose file failed to load was already reported.
        let (input_id, target_id) = (input_id?, target_id??);
        let input_decl = self.inputs[input_id.index()].clone();
        let metric = match explicit {
            Some(m) => m,
            None => match (self.metric, input_decl.kind) {
                (Some((m, _)), _) => m,
                (None, InputKind::Patches { .. }) => Metric::Chamfer,
                (None, InputKind::Scalar | InputKind::Vector { .. }) => Metric::L2,
            },
        };
        let layout = self.target_layout(metric, (input, &input_decl), target, target_id, span)?;
        if metric.needs_norm() {
            self.nonzero_rows(metric, target, target_id, layout.2)?;
        }
        self.record_layout(target, target_id, layout, span)?;
        self.same_projection(input, input_id, target, target_id, span)?;
        Some(Signal::Dist { metric, input: input_id, target: target_id })
    }

    /// Targets compared with one input must come through one projection
    /// (patch sets made by a PCA: `encode.py` records its SHA-256 in each
    /// `.npz` target): the first target that records one fixes the input's.
    fn same_projection(
        &mut self,
        input: &Ident,
        input_id: InputId,
        target: &Ident,
        target_id: TargetId,
        span: Span,
    ) -> Option<()> {
        let Some(hash) = self.targets[target_id.index()].projection.clone() else { return Some(()) };
        match self.projections.get(&input_id) {
            None => {
                self.projections.insert(input_id, (hash, target.name.clone(), span));
                Some(())
            }
            Some((first, _, _)) if *first == hash => Some(()),
            Some((first, other, at)) => {
                let hex = |h: &[u8]| h.iter().take(4).map(|b| format!("{b:02x}")).collect::<String>();
                let d = Diagnostic::error(
                    format!(
                        "target `{}` was made through projection {}…, target `{other}` through {}…",
                        target.name,
                        hex(&hash),
                        hex(first)
                    ),
                    span,
                    format!("compared with `{}` here", input.name),
                )
                .with_label(*at, format!("`{other}` compared with `{}` here", input.name))
                .with_note("patch sets through different PCAs live in different spaces: their distances mean nothing")
                .with_note("hint: make every target with `encode.py … --pca` of the trace's projection");
                self.error(d);
                None
            }
        }
    }

    /// The input a distance reads, or an error at its name.
    fn distance_input(&mut self, input: &Ident) -> Option<InputId> {
        match self.names.get(&input.name) {
            Some((Name::Input(id), _)) => return Some(*id),
            Some((Name::BrokenInput, _)) => return None,
            _ => {}
        }
        let inputs: Vec<String> = self.inputs.iter().map(|i| i.name.clone()).collect();
        let mut d = Diagnostic::error(format!("unknown input `{}`", input.name), input.span, "not an input");
        if let Some(s) = suggest(&input.name, inputs.iter().map(String::as_str)) {
            d = d.with_note(format!("hint: did you mean `{s}`?"));
        }
        self.error(d);
        None
    }

    /// The target a distance measures to (`Some(None)`: declared, but its
    /// file failed to load, which was reported), or an error at its name.
    fn distance_target(&mut self, target: &Ident) -> Option<Option<TargetId>> {
        self.used.insert(target.name.clone());
        if let Some((Name::Target { id }, _)) = self.names.get(&target.name) {
            return Some(*id);
        }
        let targets: Vec<String> = self.targets.iter().map(|t| t.name.clone()).collect();
        let mut d = Diagnostic::error(format!("unknown target `{}`", target.name), target.span, "not a target");
        d = match suggest(&target.name, targets.iter().map(String::as_str)) {
            Some(s) => d.with_note(format!("hint: did you mean `{s}`?")),
            None => {
                d.with_note(format!("hint: declare it with `target {} = \"path/to/{}.npy\"`", target.name, target.name))
            }
        };
        self.error(d);
        None
    }

    /// The target's `(members, rows, cols)` as `metric` reads it from this
    /// input, or an error saying why the metric, the input and the target's
    /// shape do not fit together.
    fn target_layout(
        &mut self,
        metric: Metric,
        (input, decl): (&Ident, &Input),
        target: &Ident,
        target_id: TargetId,
        span: Span,
    ) -> Option<(u32, u32, u32)> {
        let shape = self.targets[target_id.index()].array.shape.clone();
        let shape_text = npy::shape_text(&shape);
        let patches = metric.reads_patch_sets();
        match decl.kind {
            InputKind::Scalar => {
                self.error(
                    Diagnostic::error(
                        format!("`{}` is a scalar; distances need an embedding", input.name),
                        input.span,
                        "a scalar input",
                    )
                    .with_note(format!("hint: compare the scalar directly: `{} < 1.0`", input.name)),
                );
                None
            }
            InputKind::Vector { .. } if patches => {
                self.error(
                    Diagnostic::error(
                        format!("{} needs a patch set, but `{}` is one embedding", metric.name(), input.name),
                        span,
                        format!("{} on a vector input", metric.name()),
                    )
                    .with_label(decl.span, "declared as a vector here")
                    .with_note("hint: declare patches as `input p: f32[256][384]`, or use `l2`/`cos` for vectors"),
                );
                None
            }
            InputKind::Patches { .. } if !patches => {
                let patch_metrics = Metric::ALL.into_iter().filter(|m| m.reads_patch_sets()).map(Metric::name);
                self.error(
                    Diagnostic::error(
                        format!("`{}` is a patch set; {} compares single embeddings", input.name, metric.name()),
                        span,
                        "vector metric on patches",
                    )
                    .with_label(decl.span, "declared as patches here")
                    .with_note(format!(
                        "hint: use {} for patch sets, e.g. `chamfer(p, target)`",
                        one_of(patch_metrics)
                    )),
                );
                None
            }
            InputKind::Vector { dims } => match shape.as_slice() {
                [d] if *d == dims as usize => Some((1, 1, dims)),
                [m, d] if *d == dims as usize => Some((*m as u32, 1, dims)),
                _ => self.dims_error(target, input, decl, &shape_text, dims),
            },
            InputKind::Patches { dims, .. } => match shape.as_slice() {
                [m, d] if *d == dims as usize => Some((1, *m as u32, dims)),
                [k, m, d] if *d == dims as usize => Some((*k as u32, *m as u32, dims)),
                _ => self.dims_error(target, input, decl, &shape_text, dims),
            },
        }
    }

    /// A cosine needs every row of the target to have a norm: a zero row (or
    /// one whose squares underflow `f32`) makes the distance to it constant,
    /// whatever the frame shows.
    fn nonzero_rows(&mut self, metric: Metric, target: &Ident, target_id: TargetId, cols: u32) -> Option<()> {
        let data = &self.targets[target_id.index()].array.data;
        // Below this, ‖y‖² is subnormal or 0 in f32: the norm is lost.
        let smallest = f32::MIN_POSITIVE.sqrt();
        let vanishing =
            data.chunks(cols.max(1) as usize).map(etl_runtime::distance::norm).enumerate().find(|&(_, n)| n < smallest);
        let Some((row, norm)) = vanishing else { return Some(()) };
        self.error(
            Diagnostic::error(
                format!(
                    "target `{}` has a row of norm {norm:?} (row {row}): {} to it is undefined",
                    target.name,
                    metric.name()
                ),
                target.span,
                "a zero (or vanishing) embedding",
            )
            .with_note("every frame would be at the same distance from it, whatever it shows")
            .with_note("hint: check the file (an all-zero embedding is usually a failed encoding), or use `l2`"),
        );
        None
    }

    /// Keeps the first shape a target is used with; an error if this use reads it as another.
    fn record_layout(
        &mut self,
        target: &Ident,
        target_id: TargetId,
        layout: (u32, u32, u32),
        span: Span,
    ) -> Option<()> {
        let slot = &mut self.targets[target_id.index()];
        match slot.layout {
            None => slot.layout = Some((layout.0, layout.1, layout.2, span)),
            Some((m, r, c, first)) if (m, r, c) != layout => {
                self.error(
                    Diagnostic::error(
                        format!("target `{}` is used with inputs of different shapes", target.name),
                        span,
                        "used here as one shape",
                    )
                    .with_label(first, "and here as another"),
                );
                return None;
            }
            Some(_) => {}
        }
        Some(())
    }

    fn dims_error<T>(&mut self, target: &Ident, input: &Ident, decl: &Input, shape: &str, dims: u32) -> Option<T> {
        let what = match decl.kind {
            InputKind::Patches { .. } => format!("patches of {dims} floats"),
            InputKind::Scalar | InputKind::Vector { .. } => format!("{dims} dimensions"),
        };
        let last = self
            .targets
            .iter()
            .find(|t| t.name == target.name)
            .and_then(|t| t.array.shape.last().copied())
            .unwrap_or(0);
        if last == dims as usize {
            // The sizes agree; the rank does not.
            let expected = match decl.kind {
                InputKind::Patches { .. } => {
                    format!("(m, {dims}) for one patch set or (k, m, {dims}) for a set of them")
                }
                InputKind::Scalar | InputKind::Vector { .. } => {
                    format!("({dims},) for one embedding or (m, {dims}) for a set of them")
                }
            };
            self.error(
                Diagnostic::error(
                    format!("target `{}` has shape {shape}, which input `{}` cannot read", target.name, input.name),
                    target.span,
                    format!("shape {shape}"),
                )
                .with_label(decl.span, format!("`{}` declared with {what}", input.name))
                .with_note(format!("expected {expected}")),
            );
            return None;
        }
        self.error(
            Diagnostic::error(
                format!("target `{}` has {last} dimensions but input `{}` has {what}", target.name, input.name),
                target.span,
                format!("shape {shape}"),
            )
            .with_label(decl.span, format!("`{}` declared with {what}", input.name))
            .with_note("hint: the target must come from the same encoder as the input"),
        );
        None
    }
}
