//! A world model learned from random rollouts: ridge regression from
//! `(z_t, a_t)` to `z_{t+1}` (not the simulator: it sees embeddings only).
//!
//! The camera's motion changes the view in a way that depends on where it is,
//! so the features are bilinear in the embedding and the action:
//! `φ(z, a) = [1, a₀, a₁, a₀², a₁², a₀a₁, z, a₀z, a₁z]`, and the model predicts
//! the change, `ẑ_{t+1} = normalise(z_t + Wᵀ φ(z_t, a_t))`. `W` solves
//! `(ΦᵀΦ + λI) W = Φᵀ ΔZ` (Cholesky, f64, nalgebra).

use super::rng::Rng;
use super::world::{Action, GridWorld, Position, WorldModel, normalise_patches, open_loop};
use etl_compiler::npy;
use std::path::Path;

/// Features that do not involve `z`: 1, a₀, a₁, a₀², a₁², a₀a₁.
const FIXED: usize = 6;

/// The learned model.
#[derive(Clone, Debug, PartialEq)]
pub struct RidgeModel {
    dims: usize,
    /// Floats per patch, each normalised on its own (`dims`: one embedding).
    patch: usize,
    /// `features × dims`, row-major: `FIXED` rows, then `dims` rows for `z`,
    /// `dims` for `a₀z` and `dims` for `a₁z`.
    w: Vec<f32>,
    /// The regulariser it was trained with.
    pub lambda: f64,
}

/// One observed transition.
#[derive(Clone, Debug)]
pub struct Transition {
    /// The embedding before.
    pub z: Vec<f32>,
    /// The action taken.
    pub a: Action,
    /// The embedding after.
    pub next: Vec<f32>,
}

/// Random rollouts in the world: `rollouts` runs of `steps` uniformly random
/// actions from uniformly random starts. Each run is also returned as its
/// positions, for multi-step evaluation.
pub fn random_rollouts(world: &GridWorld, rollouts: usize, steps: usize, seed: u64) -> Vec<Vec<(Position, Action)>> {
    let mut rng = Rng::new(seed);
    let ((xl, yl), (xh, yh)) = world.bounds();
    (0..rollouts)
        .map(|_| {
            let mut p = (rng.range(xl as f64, xh as f64) as f32, rng.range(yl as f64, yh as f64) as f32);
            (0..steps)
                .map(|_| {
                    let a = [rng.range(-1.0, 1.0) as f32, rng.range(-1.0, 1.0) as f32];
                    let here = p;
                    p = world.step(p, a);
                    (here, a)
                })
                .collect()
        })
        .collect()
}

/// The transitions of rollouts, observed in `world`.
pub fn transitions(world: &GridWorld, runs: &[Vec<(Position, Action)>]) -> Vec<Transition> {
    runs.iter()
        .flat_map(|run| {
            run.iter().map(|&(p, a)| Transition { z: world.observe(p), a, next: world.observe(world.step(p, a)) })
        })
        .collect()
}

fn fixed_features(a: Action) -> [f32; FIXED] {
    [1.0, a[0], a[1], a[0] * a[0], a[1] * a[1], a[0] * a[1]]
}

impl RidgeModel {
    /// Fits the model to `data` with regulariser `lambda`; its predictions
    /// are normalised in pieces of `patch` floats (the world's
    /// [`GridWorld::patch_len`]; the embedding's size for one embedding).
    ///
    /// # Errors
    /// A message if there is no data, the embeddings differ in size or are not
    /// whole patches, or the system is singular.
    pub fn train(data: &[Transition], lambda: f64, patch: usize) -> Result<RidgeModel, String> {
        let dims = data.first().map(|t| t.z.len()).ok_or("no transitions to learn from")?;
        if data.iter().any(|t| t.z.len() != dims || t.next.len() != dims) {
            return Err("transitions of different embedding sizes".into());
        }
        if patch == 0 || !dims.is_multiple_of(patch) {
            return Err(format!("embeddings of {dims} floats are not patches of {patch}"));
        }
        let f = FIXED + 3 * dims;
        let mut gram = nalgebra::DMatrix::<f64>::zeros(f, f);
        let mut rhs = nalgebra::DMatrix::<f64>::zeros(f, dims);
        let mut phi = vec![0f64; f];
        for t in data {
            features(&t.z, t.a, &mut phi);
            // Rank-one updates of the normal equations, upper triangle only.
            for i in 0..f {
                let pi = phi[i];
                if pi == 0.0 {
                    continue;
                }
                for j in i..f {
                    gram[(i, j)] += pi * phi[j];
                }
                for j in 0..dims {
                    rhs[(i, j)] += pi * f64::from(t.next[j] - t.z[j]);
                }
            }
        }
        let scale = data.len() as f64;
        for i in 0..f {
            for j in 0..i {
                gram[(i, j)] = gram[(j, i)];
            }
            gram[(i, i)] += lambda * scale;
        }
        let chol = gram.cholesky().ok_or("the normal equations are singular (raise lambda)")?;
        let w = chol.solve(&rhs);
        let w = (0..f).flat_map(|i| (0..dims).map(move |j| (i, j))).map(|(i, j)| w[(i, j)] as f32).collect();
        Ok(RidgeModel { dims, patch, w, lambda })
    }

    /// One prediction: the embedding after `a` from `z`, into `out`.
    pub fn predict_into(&self, z: &[f32], a: Action, out: &mut [f32]) {
        let d = self.dims;
        let fixed = fixed_features(a);
        out.fill(0.0);
        for (k, &v) in fixed.iter().enumerate() {
            let row = &self.w[k * d..(k + 1) * d];
            out.iter_mut().zip(row).for_each(|(o, w)| *o += v * w);
        }
        let (wz, rest) = self.w[FIXED * d..].split_at(d * d);
        let (wa0, wa1) = rest.split_at(d * d);
        for i in 0..d {
            let (zi, ax, ay) = (z[i], a[0] * z[i], a[1] * z[i]);
            let (r0, r1, r2) = (&wz[i * d..][..d], &wa0[i * d..][..d], &wa1[i * d..][..d]);
            for j in 0..d {
                out[j] += zi * r0[j] + ax * r1[j] + ay * r2[j];
            }
        }
        out.iter_mut().zip(z).for_each(|(o, zi)| *o += zi);
        normalise_patches(out, self.patch);
    }

    /// Saves the model as `.npz` (arrays `w` and `meta` = [lambda, dims, patch]).
    ///
    /// # Errors
    /// An I/O failure.
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        let f = FIXED + 3 * self.dims;
        npy::write_npz(
            path,
            &[
                ("w", &[f, self.dims], &self.w),
                ("meta", &[3], &[self.lambda as f32, self.dims as f32, self.patch as f32]),
            ],
        )
    }

    /// Loads a model saved by [`RidgeModel::save`].
    ///
    /// # Errors
    /// A message for a missing or malformed file.
    pub fn load(path: &Path) -> Result<RidgeModel, String> {
        let arrays = npy::load_npz(path)?;
        let get = |name: &str| {
            arrays.iter().find(|(n, _)| n == name).map(|(_, a)| a).ok_or_else(|| format!("no array `{name}`"))
        };
        let (w, meta) = (get("w")?, get("meta")?);
        let dims = *w.shape.get(1).ok_or("`w` must be features × dims")?;
        if w.shape != [FIXED + 3 * dims, dims] || !(2..=3).contains(&meta.data.len()) {
            return Err(format!("`w` has shape {}, not a ridge model's", w.shape_text()));
        }
        // Files from before patch worlds have no patch: one embedding.
        let patch = meta.data.get(2).map_or(dims, |&p| p as usize);
        if patch == 0 || !dims.is_multiple_of(patch) {
            return Err(format!("`meta` patch = {patch} does not divide the {dims} dimensions"));
        }
        Ok(RidgeModel { dims, patch, w: w.data.clone(), lambda: f64::from(meta.data[0]) })
    }
}

fn features(z: &[f32], a: Action, out: &mut [f64]) {
    let d = z.len();
    for (o, v) in out.iter_mut().zip(fixed_features(a)) {
        *o = f64::from(v);
    }
    for i in 0..d {
        let zi = f64::from(z[i]);
        out[FIXED + i] = zi;
        out[FIXED + d + i] = f64::from(a[0]) * zi;
        out[FIXED + 2 * d + i] = f64::from(a[1]) * zi;
    }
}

impl WorldModel for RidgeModel {
    fn dims(&self) -> usize {
        self.dims
    }

    fn rollout(&self, history: &[f32], actions: &[Action], horizon: usize, out: &mut [f32]) {
        open_loop(history, actions, horizon, self.dims, out, |z, a, next| self.predict_into(z, a, next));
    }
}

/// How well a model predicts, on held-out rollouts: mean L2 distance between
/// predicted and true embeddings after 1 and after `k` steps (open loop, the
/// true actions), and the same for "nothing changes" (`ẑ = z_t`) to compare with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PredictionError {
    /// Steps of the multi-step error.
    pub k: usize,
    /// Mean ‖ẑ_{t+1} − z_{t+1}‖.
    pub one_step: f64,
    /// Mean ‖ẑ_{t+k} − z_{t+k}‖.
    pub k_step: f64,
    /// The same for the persistence baseline, one step.
    pub one_step_persistence: f64,
    /// The same for the persistence baseline, k steps.
    pub k_step_persistence: f64,
}

/// Evaluates `model` on `runs` (rollouts of at least `k` steps count for the k-step error).
pub fn prediction_error<M: WorldModel>(
    model: &M,
    world: &GridWorld,
    runs: &[Vec<(Position, Action)>],
    k: usize,
) -> PredictionError {
    let d = model.dims();
    let l2 = |a: &[f32], b: &[f32]| a.iter().zip(b).map(|(x, y)| f64::from(x - y).powi(2)).sum::<f64>().sqrt();
    let (mut e1, mut ek, mut p1, mut pk, mut n1, mut nk) = (0.0, 0.0, 0.0, 0.0, 0usize, 0usize);
    let mut truth = vec![0.0; d];
    for run in runs {
        for start in 0..run.len() {
            let horizon = k.min(run.len() - start);
            let z0 = world.observe(run[start].0);
            let actions: Vec<Action> = run[start..start + horizon].iter().map(|&(_, a)| a).collect();
            let mut pred = vec![0.0; horizon * d];
            model.rollout(&z0, &actions, horizon, &mut pred);
            let mut p = run[start].0;
            for (step, a) in actions.iter().enumerate() {
                p = world.step(p, *a);
                world.observe_into(p, &mut truth);
                let guess = &pred[step * d..(step + 1) * d];
                if step == 0 {
                    e1 += l2(guess, &truth);
                    p1 += l2(&z0, &truth);
                    n1 += 1;
                }
                if step + 1 == k {
                    ek += l2(guess, &truth);
                    pk += l2(&z0, &truth);
                    nk += 1;
                }
            }
        }
    }
    let mean = |s: f64, n: usize| if n == 0 { f64::NAN } else { s / n as f64 };
    PredictionError {
        k,
        one_step: mean(e1, n1),
        k_step: mean(ek, nk),
        one_step_persistence: mean(p1, n1),
        k_step_persistence: mean(pk, nk),
    }
}
