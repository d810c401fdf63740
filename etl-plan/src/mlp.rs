//! A small neural world model: one hidden layer, `(z_t, a_t) → z_{t+1}`,
//! learned from random rollouts with Adam — the model the planning evaluation
//! uses (the bilinear ridge model of [`super::model`] cannot follow how the view
//! changes from place to place; this one can).
//!
//! `h = relu(W₁ [z, a] + b₁)`, `ẑ_{t+1} = normalise(z_t + W₂ h + b₂)`, trained on
//! the squared error of `z_t + W₂ h + b₂` against `z_{t+1}`. Deterministic: the
//! initial weights and the sample order come from the seed.

use super::model::{Transition, transitions};
use super::rng::Rng;
use super::world::{
    ACTION_DIMS, Action, GridWorld, Position, STACK_SCRATCH, WorldModel, normalise_patches, open_loop, scratch,
};
use etl_compiler::npy;
use std::path::Path;

/// The model's weights.
#[derive(Clone, Debug, PartialEq)]
pub struct MlpModel {
    dims: usize,
    /// Floats per patch, each normalised on its own (`dims`: one embedding).
    patch: usize,
    hidden: usize,
    /// `hidden × (dims + 2)`, row-major.
    w1: Vec<f32>,
    b1: Vec<f32>,
    /// `dims × hidden`, row-major.
    w2: Vec<f32>,
    b2: Vec<f32>,
}

/// How to train it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MlpTraining {
    /// Hidden units.
    pub hidden: usize,
    /// Passes over the data.
    pub epochs: usize,
    /// Samples per Adam step.
    pub batch: usize,
    /// Adam's step size (halved for the last third of the epochs).
    pub learning_rate: f32,
    /// Seeds the initial weights and the sample order.
    pub seed: u64,
    /// Floats per patch of the embeddings, each patch normalised on its own
    /// in the predictions (the world's [`crate::world::GridWorld::patch_len`]);
    /// 0 for one embedding.
    pub patch: usize,
}

/// How [`MlpModel::train_on_own_predictions`] feeds the model its own predictions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiStep {
    /// Rounds of rollouts and retraining.
    pub rounds: usize,
    /// Steps of each open-loop rollout.
    pub horizon: usize,
    /// A rollout starts at every `stride`-th step of a run.
    pub stride: usize,
}

impl Default for MlpTraining {
    fn default() -> MlpTraining {
        MlpTraining { hidden: 128, epochs: 30, batch: 32, learning_rate: 1e-3, seed: 1, patch: 0 }
    }
}

struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
}

impl Adam {
    fn new(n: usize) -> Adam {
        Adam { m: vec![0.0; n], v: vec![0.0; n] }
    }
    fn step(&mut self, w: &mut [f32], g: &[f32], lr: f32, t: i32) {
        let (b1, b2) = (0.9f32, 0.999f32);
        let (c1, c2) = (1.0 - b1.powi(t), 1.0 - b2.powi(t));
        for i in 0..w.len() {
            self.m[i] = b1 * self.m[i] + (1.0 - b1) * g[i];
            self.v[i] = b2 * self.v[i] + (1.0 - b2) * g[i] * g[i];
            w[i] -= lr * (self.m[i] / c1) / ((self.v[i] / c2).sqrt() + 1e-8);
        }
    }
}

impl MlpModel {
    /// Trains a model on `data`; `report` is called after each epoch with the mean training loss.
    ///
    /// # Errors
    /// A message if there is no data or the embeddings differ in size.
    pub fn train(
        data: &[Transition],
        cfg: MlpTraining,
        mut report: impl FnMut(usize, f64),
    ) -> Result<MlpModel, String> {
        let dims = data.first().map(|t| t.z.len()).ok_or("no transitions to learn from")?;
        if data.iter().any(|t| t.z.len() != dims || t.next.len() != dims) {
            return Err("transitions of different embedding sizes".into());
        }
        let patch = if cfg.patch == 0 { dims } else { cfg.patch };
        if !dims.is_multiple_of(patch) {
            return Err(format!("embeddings of {dims} floats are not patches of {patch}"));
        }
        let (h, inputs) = (cfg.hidden, dims + ACTION_DIMS);
        let mut rng = Rng::new(cfg.seed);
        let mut uniform = |n: usize, fan_in: usize| -> Vec<f32> {
            let limit = (6.0 / fan_in as f64).sqrt();
            (0..n).map(|_| rng.range(-limit, limit) as f32).collect()
        };
        let mut m = MlpModel {
            dims,
            patch,
            hidden: h,
            w1: uniform(h * inputs, inputs),
            b1: vec![0.0; h],
            w2: uniform(dims * h, h).into_iter().map(|w| w * 0.1).collect(),
            b2: vec![0.0; dims],
        };
        m.fit(data, cfg, &mut report);
        Ok(m)
    }

    /// Trains this model further on `data` (its weights as the start, a fresh
    /// Adam state): `cfg`'s epochs, batch, learning rate and sample order.
    fn fit(&mut self, data: &[Transition], cfg: MlpTraining, report: &mut impl FnMut(usize, f64)) {
        let (dims, h) = (self.dims, self.hidden);
        let inputs = dims + ACTION_DIMS;
        let m = self;
        let (mut g1, mut gb1, mut g2, mut gb2) =
            (vec![0.0; h * inputs], vec![0.0; h], vec![0.0; dims * h], vec![0.0; dims]);
        let (mut a1, mut ab1, mut a2, mut ab2) =
            (Adam::new(h * inputs), Adam::new(h), Adam::new(dims * h), Adam::new(dims));
        let (mut x, mut hid, mut out, mut dout, mut dh) =
            (vec![0.0; inputs], vec![0.0; h], vec![0.0; dims], vec![0.0; dims], vec![0.0; h]);
        let mut order: Vec<usize> = (0..data.len()).collect();
        let mut shuffle = Rng::new(cfg.seed ^ 0x5eed);
        let mut t = 0;
        for epoch in 0..cfg.epochs {
            for i in (1..order.len()).rev() {
                order.swap(i, (shuffle.next_u64() % (i as u64 + 1)) as usize);
            }
            let lr = if epoch * 3 >= cfg.epochs * 2 { cfg.learning_rate * 0.5 } else { cfg.learning_rate };
            let mut loss = 0.0f64;
            for batch in order.chunks(cfg.batch.max(1)) {
                g1.fill(0.0);
                gb1.fill(0.0);
                g2.fill(0.0);
                gb2.fill(0.0);
                for &s in batch {
                    let tr = &data[s];
                    m.forward(&tr.z, tr.a, &mut x, &mut hid, &mut out);
                    let scale = 2.0 / (batch.len() * dims) as f32;
                    for j in 0..dims {
                        let err = tr.z[j] + out[j] - tr.next[j];
                        loss += f64::from(err * err);
                        dout[j] = err * scale;
                    }
                    // Output layer gradients, and the error sent back to the hidden layer.
                    dh.fill(0.0);
                    for j in 0..dims {
                        let row = &m.w2[j * h..(j + 1) * h];
                        let grow = &mut g2[j * h..(j + 1) * h];
                        let dj = dout[j];
                        gb2[j] += dj;
                        for k in 0..h {
                            grow[k] += dj * hid[k];
                            dh[k] += dj * row[k];
                        }
                    }
                    for k in 0..h {
                        if hid[k] <= 0.0 {
                            continue;
                        }
                        let dk = dh[k];
                        gb1[k] += dk;
                        let grow = &mut g1[k * inputs..(k + 1) * inputs];
                        grow.iter_mut().zip(&x).for_each(|(g, xi)| *g += dk * xi);
                    }
                }
                t += 1;
                a1.step(&mut m.w1, &g1, lr, t);
                ab1.step(&mut m.b1, &gb1, lr, t);
                a2.step(&mut m.w2, &g2, lr, t);
                ab2.step(&mut m.b2, &gb2, lr, t);
            }
            report(epoch, loss / (data.len() * dims) as f64);
        }
    }

    /// Trains this model (trained one step ahead on `runs`' transitions) on
    /// its own multi-step predictions too (Venkatraman, Hebert, Bagnell,
    /// "Improving multi-step prediction of learned time series models", AAAI
    /// 2015: *data as demonstrator*): each of `steps.rounds` rounds rolls the
    /// model out open loop from every `stride`-th step of each run for up to
    /// `horizon` steps, adds, for each predicted embedding, the transition
    /// from it under the true action to the true next embedding — so that
    /// the model learns to come back from its own errors instead of
    /// compounding them — and trains on the union for `cfg.epochs` more
    /// epochs. The planner rolls out 15 steps open loop: this is what its
    /// predictions need.
    pub fn train_on_own_predictions(
        &mut self,
        world: &GridWorld,
        runs: &[Vec<(Position, Action)>],
        cfg: MlpTraining,
        steps: MultiStep,
        mut report: impl FnMut(usize, usize, f64),
    ) {
        let m = self;
        let mut data = transitions(world, runs);
        // Each run's views: before every step, and after the last.
        let observed: Vec<Vec<Vec<f32>>> = runs
            .iter()
            .map(|run| {
                let after = run.last().map(|&(p, a)| world.observe(world.step(p, a)));
                run.iter().map(|&(p, _)| world.observe(p)).chain(after).collect()
            })
            .collect();
        let original = data.len();
        for round in 0..steps.rounds {
            data.truncate(original);
            for (run, views) in runs.iter().zip(&observed) {
                for start in (0..run.len()).step_by(steps.stride.max(1)) {
                    let mut z = views[start].clone();
                    for j in start..run.len().min(start + steps.horizon) {
                        let a = run[j].1;
                        let next = m.predict(&z, a);
                        if j > start {
                            data.push(Transition { z: z.clone(), a, next: views[j + 1].clone() });
                        }
                        z = next;
                    }
                }
            }
            let cfg = MlpTraining { seed: cfg.seed.wrapping_add(round as u64 + 1), ..cfg };
            m.fit(&data, cfg, &mut |epoch, loss| report(round, epoch, loss));
        }
    }

    /// The change `W₂ h + b₂` for `(z, a)`, with the activations left in the buffers.
    fn forward(&self, z: &[f32], a: Action, x: &mut [f32], hid: &mut [f32], out: &mut [f32]) {
        let (d, h, inputs) = (self.dims, self.hidden, self.dims + ACTION_DIMS);
        x[..d].copy_from_slice(z);
        x[d..].copy_from_slice(&a);
        let x = &x[..inputs];
        rows_dot(&self.w1, x, &mut hid[..h]);
        hid[..h].iter_mut().zip(&self.b1).for_each(|(hk, b)| *hk = (*hk + b).max(0.0));
        let hid = &hid[..h];
        rows_dot(&self.w2, hid, &mut out[..d]);
        out[..d].iter_mut().zip(&self.b2).for_each(|(oj, b)| *oj += b);
    }

    /// One prediction into `out`, using `scratch` (`dims + 2 + hidden` floats) for activations.
    pub fn predict_with(&self, z: &[f32], a: Action, scratch: &mut [f32], out: &mut [f32]) {
        let (x, hid) = scratch.split_at_mut(self.dims + ACTION_DIMS);
        self.forward(z, a, x, &mut hid[..self.hidden], out);
        out.iter_mut().zip(z).for_each(|(o, zi)| *o += zi);
        normalise_patches(out, self.patch);
    }

    /// One prediction (allocates its scratch; the planner uses [`WorldModel::rollout`]).
    pub fn predict(&self, z: &[f32], a: Action) -> Vec<f32> {
        let mut scratch = vec![0.0; self.scratch_len()];
        let mut out = vec![0.0; self.dims];
        self.predict_with(z, a, &mut scratch, &mut out);
        out
    }

    /// Floats of scratch [`MlpModel::predict_with`] needs.
    pub fn scratch_len(&self) -> usize {
        self.dims + ACTION_DIMS + self.hidden
    }

    /// Saves the weights as `.npz` (`w1`, `b1`, `w2`, `b2`, and `patch`: the
    /// floats per patch).
    ///
    /// # Errors
    /// An I/O failure.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let (d, h) = (self.dims, self.hidden);
        npy::write_npz(
            path,
            &[
                ("w1", &[h, d + ACTION_DIMS], &self.w1),
                ("b1", &[h], &self.b1),
                ("w2", &[d, h], &self.w2),
                ("b2", &[d], &self.b2),
                ("patch", &[1], &[self.patch as f32]),
            ],
        )
    }

    /// Loads weights saved by [`MlpModel::save`].
    ///
    /// # Errors
    /// A message for a missing or malformed file.
    pub fn load(path: &Path) -> Result<MlpModel, String> {
        let arrays = npy::load_npz(path)?;
        let get = |name: &str| {
            arrays.iter().find(|(n, _)| n == name).map(|(_, a)| a).ok_or_else(|| format!("no array `{name}`"))
        };
        let (w1, b1, w2, b2) = (get("w1")?, get("b1")?, get("w2")?, get("b2")?);
        let [h, inputs] = w1.shape[..] else { return Err("`w1` must be hidden × (dims + 2)".into()) };
        let dims = inputs.checked_sub(ACTION_DIMS).ok_or("`w1` is too narrow")?;
        if h == 0 || dims == 0 {
            return Err(format!("`w1` has shape {}: the model needs hidden units and dimensions", w1.shape_text()));
        }
        if b1.shape != [h] || w2.shape != [dims, h] || b2.shape != [dims] {
            return Err("the layers' shapes do not fit together".into());
        }
        // Files from before patch worlds have no `patch`: one embedding.
        let patch = get("patch").ok().and_then(|p| p.data.first()).map_or(dims, |&p| p as usize);
        if patch == 0 || !dims.is_multiple_of(patch) {
            return Err(format!("`patch` = {patch} does not divide the {dims} dimensions"));
        }
        let weights = [("w1", w1), ("b1", b1), ("w2", w2), ("b2", b2)];
        if let Some((name, i)) =
            weights.iter().find_map(|(name, a)| a.data.iter().position(|v| !v.is_finite()).map(|i| (name, i)))
        {
            return Err(format!("`{name}` value {i} is NaN or infinite"));
        }
        Ok(MlpModel {
            dims,
            patch,
            hidden: h,
            w1: w1.data.clone(),
            b1: b1.data.clone(),
            w2: w2.data.clone(),
            b2: b2.data.clone(),
        })
    }
}

/// `Σ aᵢbᵢ` in eight running sums, added up at the end: a fixed order the
/// compiler turns into vector instructions (a single running sum it may not
/// reorder). The forward pass is most of a planning evaluation's time.
#[inline]
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0f32; 8];
    for (x, y) in a.chunks_exact(8).zip(b.chunks_exact(8)) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    let tail = n - n % 8;
    let rest: f32 = a[tail..].iter().zip(&b[tail..]).map(|(x, y)| x * y).sum();
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + rest
}

/// `out[k] = dot(row k of w, x)` for each row (`w` row-major, rows as long
/// as `x`): four rows at a time, so that eight chains of additions run side
/// by side where two waited on their last — each row's sums are [`dot`]'s,
/// bit for bit (lanes 0–3 and 4–7 of its eight, as two 4-lane vectors;
/// a multiply, then an add, never fused).
fn rows_dot(w: &[f32], x: &[f32], out: &mut [f32]) {
    use wide::f32x4;
    let n = x.len();
    if n == 0 {
        out.fill(0.0);
        return;
    }
    let (xc, x_rest) = x.as_chunks::<8>();
    let halves = |c: &[f32; 8]| (f32x4::from([c[0], c[1], c[2], c[3]]), f32x4::from([c[4], c[5], c[6], c[7]]));
    let mut quads = out.chunks_exact_mut(4);
    let mut rows = w.chunks_exact(n);
    for quad in &mut quads {
        let r: [&[f32]; 4] = std::array::from_fn(|_| rows.next().unwrap_or(&[]));
        let [(r0, t0), (r1, t1), (r2, t2), (r3, t3)] = r.map(|r| r.as_chunks::<8>());
        let mut acc = [(f32x4::ZERO, f32x4::ZERO); 4];
        for ((((x, v0), v1), v2), v3) in xc.iter().zip(r0).zip(r1).zip(r2).zip(r3) {
            let (xl, xh) = halves(x);
            for (a, v) in acc.iter_mut().zip([v0, v1, v2, v3]) {
                let (vl, vh) = halves(v);
                *a = (a.0 + vl * xl, a.1 + vh * xh);
            }
        }
        let lanes = |(lo, hi): (f32x4, f32x4), t: &[f32]| {
            let (l, h) = (lo.to_array(), hi.to_array());
            let rest: f32 = t.iter().zip(x_rest).map(|(p, q)| p * q).sum();
            ((l[0] + h[0]) + (l[1] + h[1])) + ((l[2] + h[2]) + (l[3] + h[3])) + rest
        };
        quad.copy_from_slice(&[lanes(acc[0], t0), lanes(acc[1], t1), lanes(acc[2], t2), lanes(acc[3], t3)]);
    }
    for (o, row) in quads.into_remainder().iter_mut().zip(rows) {
        *o = dot(row, x);
    }
}

impl WorldModel for MlpModel {
    fn dims(&self) -> usize {
        self.dims
    }

    fn rollout(&self, history: &[f32], actions: &[Action], horizon: usize, out: &mut [f32]) {
        // Activations on the stack for the usual sizes; no allocation per call.
        let (mut stack, mut heap) = ([0f32; STACK_SCRATCH], Vec::new());
        let scratch = scratch(&mut stack, &mut heap, self.scratch_len());
        open_loop(history, actions, horizon, self.dims, out, |z, a, next| self.predict_with(z, a, scratch, next));
    }
}

/// Several MLPs as one model: each step's prediction is the members' mean
/// (patch by patch renormalised), fed back as the next step's input — the
/// members' errors partly cancel.
#[derive(Clone, Debug)]
pub struct MlpEnsemble {
    members: Vec<MlpModel>,
}

impl MlpEnsemble {
    /// The ensemble of `members` (one at least, all of one world).
    ///
    /// # Errors
    /// A message for no member, or members of different sizes.
    pub fn new(members: Vec<MlpModel>) -> Result<MlpEnsemble, String> {
        let first = members.first().ok_or("an ensemble needs a member")?;
        if members.iter().any(|m| m.dims != first.dims || m.patch != first.patch) {
            return Err("the ensemble's members were trained on different worlds".into());
        }
        Ok(MlpEnsemble { members })
    }

    fn predict_with(&self, z: &[f32], a: Action, scratch: &mut [f32], one: &mut [f32], out: &mut [f32]) {
        out.fill(0.0);
        for m in &self.members {
            m.predict_with(z, a, scratch, one);
            out.iter_mut().zip(&*one).for_each(|(o, v)| *o += v);
        }
        normalise_patches(out, self.members[0].patch);
    }
}

impl WorldModel for MlpEnsemble {
    fn dims(&self) -> usize {
        self.members[0].dims
    }

    fn rollout(&self, history: &[f32], actions: &[Action], horizon: usize, out: &mut [f32]) {
        let d = self.dims();
        let len = self.members.iter().map(MlpModel::scratch_len).max().unwrap_or(0) + d;
        let (mut stack, mut heap) = ([0f32; STACK_SCRATCH], Vec::new());
        let (one, scratch) = scratch(&mut stack, &mut heap, len).split_at_mut(d);
        open_loop(history, actions, horizon, d, out, |z, a, next| self.predict_with(z, a, scratch, one, next));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::random_rollouts;

    /// Four rows at a time against one [`dot`] per row (the forward pass
    /// before `rows_dot`): the same sums, bit for bit, for row lengths with
    /// and without a tail of fewer than eight and row counts that leave
    /// rows over.
    #[test]
    fn rows_dot_sums_each_row_as_dot_does() {
        let mut rng = Rng::new(3);
        for (rows, n) in [(256, 66), (64, 256), (7, 13), (5, 8), (3, 5), (4, 1), (9, 0)] {
            let w: Vec<f32> = (0..rows * n).map(|_| rng.range(-2.0, 2.0) as f32).collect();
            let x: Vec<f32> = (0..n).map(|_| rng.range(-3.0, 3.0) as f32).collect();
            let mut out = vec![f32::NAN; rows];
            rows_dot(&w, &x, &mut out);
            let one: Vec<f32> = (0..rows).map(|k| if n == 0 { 0.0 } else { dot(&w[k * n..(k + 1) * n], &x) }).collect();
            assert_eq!(
                out.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                one.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "{rows} rows of {n}"
            );
        }
    }

    #[test]
    fn an_ensemble_predicts_its_members_normalised_mean() {
        let world = crate::world::tests::tiny();
        let data = transitions(&world, &random_rollouts(&world, 20, 5, 1));
        let member = |seed| {
            MlpModel::train(&data, MlpTraining { hidden: 8, epochs: 2, seed, ..Default::default() }, |_, _| {}).unwrap()
        };
        let (a, b) = (member(1), member(2));
        let z = world.observe((5.0, 5.0));
        let actions = [[0.5, -0.2], [1.0, 0.3]];
        // One member, or the same member twice: that member's rollout.
        let mut alone = [0.0; 4];
        a.rollout(&z, &actions, 2, &mut alone);
        for members in [vec![a.clone()], vec![a.clone(), a.clone()]] {
            let mut out = [0.0; 4];
            MlpEnsemble::new(members).unwrap().rollout(&z, &actions, 2, &mut out);
            assert!(out.iter().zip(&alone).all(|(x, y)| (x - y).abs() < 1e-6), "{out:?} {alone:?}");
        }
        // Two members: each step the normalised mean, fed back.
        let mut out = [0.0; 4];
        MlpEnsemble::new(vec![a.clone(), b.clone()]).unwrap().rollout(&z, &actions, 2, &mut out);
        let mean = |x: &[f32], y: &[f32]| {
            let mut m: Vec<f32> = x.iter().zip(y).map(|(p, q)| p + q).collect();
            let whole = m.len();
            normalise_patches(&mut m, whole);
            m
        };
        let first = mean(&a.predict(&z, actions[0]), &b.predict(&z, actions[0]));
        let second = mean(&a.predict(&first, actions[1]), &b.predict(&first, actions[1]));
        let want: Vec<f32> = first.into_iter().chain(second).collect();
        assert!(out.iter().zip(&want).all(|(x, y)| (x - y).abs() < 1e-6), "{out:?} {want:?}");
        assert!(MlpEnsemble::new(vec![]).is_err());
    }
}
