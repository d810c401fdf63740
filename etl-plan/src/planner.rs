//! Sampling-based receding-horizon planning (the paper's section 4).
//!
//! At each step the planner samples candidate action sequences of `horizon`
//! actions, rolls each out through the [`WorldModel`], scores each predicted
//! trace (history plus prediction) with the [`BatchScorer`], and keeps the
//! sequence of lowest cost `J = max(0, −ρ)`, ties broken by larger ρ — which
//! ranks candidates exactly as larger ρ does. Its first action is applied; the
//! next step plans again from the new observation.
//!
//! Two samplers: **random shooting** (uniform sequences, as in the paper) and
//! the **cross-entropy method** (the paper's footnote: a learned sampling
//! distribution — a Gaussian per step and action component, refitted to the
//! best candidates a few times per step, warm-started from the previous plan).
//!
//! All buffers are made in [`Planner::new`]; [`Planner::plan`] allocates nothing.

use super::rng::Rng;
use super::scorer::BatchScorer;
use super::world::{ACTION_DIMS, Action, WorldModel};
use etl_runtime::Monitor;

/// How candidate sequences are drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampler {
    /// `samples` uniform sequences in `[-1, 1]`, once.
    RandomShooting,
    /// `iterations` rounds of `samples` Gaussian sequences, refitted to the `elites` best.
    Cem {
        /// Rounds per planning step.
        iterations: usize,
        /// Candidates the distribution is refitted to.
        elites: usize,
        /// The standard deviation a step starts from.
        init_std: f32,
        /// How much each step's noise follows the step before's, in `[0, 1)`:
        /// `n_k = β n_{k−1} + √(1 − β²) ε_k` (0: white noise, each step
        /// drawn apart). Correlated noise draws sequences that keep a heading
        /// and so travel far — the places are many steps away, and white
        /// noise's random walks seldom get there (Pinneri et al., "Sample-
        /// efficient cross-entropy method for real-time planning", CoRL 2020,
        /// iCEM: coloured noise and elites kept from one round to the next).
        correlation: f32,
        /// The best candidates of one round carried into the next (iCEM), so
        /// that refitting never loses them: at most `elites`.
        keep: usize,
    },
}

/// A planner's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannerConfig {
    /// Actions per candidate sequence (the prediction horizon K).
    pub horizon: usize,
    /// Candidates per round.
    pub samples: usize,
    /// How they are drawn.
    pub sampler: Sampler,
    /// The seed: the same seed, world and history give the same plan.
    pub seed: u64,
}

impl PlannerConfig {
    /// Candidates scored per planning step.
    pub fn budget(&self) -> usize {
        match self.sampler {
            Sampler::RandomShooting => self.samples,
            Sampler::Cem { iterations, .. } => self.samples * iterations,
        }
    }
}

/// What one planning step chose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Decision {
    /// The action to apply now.
    pub action: Action,
    /// `ρ(spec, 0)` of the history followed by the chosen sequence's prediction.
    pub predicted_rho: f32,
    /// `J = max(0, −ρ)` of that prediction.
    pub cost: f32,
}

/// The planner and its buffers.
#[derive(Debug)]
pub struct Planner {
    config: PlannerConfig,
    dims: usize,
    rng: Rng,
    actions: Vec<Action>,
    predictions: Vec<f32>,
    scores: Vec<f32>,
    order: Vec<usize>,
    mean: Vec<Action>,
    std: Vec<Action>,
    best: Vec<Action>,
    /// CEM's candidates kept from one round to the next (`keep × horizon`).
    kept: Vec<Action>,
}

impl Sampler {
    /// Candidates kept from one CEM round to the next.
    fn kept(self) -> usize {
        match self {
            Sampler::RandomShooting => 0,
            Sampler::Cem { keep, .. } => keep,
        }
    }
}

/// `J = max(0, −ρ)`.
pub fn cost(rho: f32) -> f32 {
    (-rho).max(0.0)
}

/// Whether a candidate scoring `a` is better than one scoring `b`: lower cost,
/// then larger ρ.
fn better(a: f32, b: f32) -> bool {
    let (ca, cb) = (cost(a), cost(b));
    ca < cb || (ca == cb && a > b)
}

impl Planner {
    /// A planner for embeddings of `dims` floats.
    ///
    /// # Panics
    /// If `horizon` or `samples` is 0, or CEM's `elites` is 0 or more than `samples`.
    pub fn new(config: PlannerConfig, dims: usize) -> Planner {
        assert!(config.horizon > 0 && config.samples > 0, "a planner needs a horizon and samples");
        if let Sampler::Cem { elites, correlation, keep, .. } = config.sampler {
            assert!(elites > 0 && elites <= config.samples, "CEM needs 1..=samples elites");
            assert!((0.0..1.0).contains(&correlation), "CEM's correlation must be in [0, 1)");
            assert!(
                keep <= elites && keep < config.samples,
                "CEM keeps at most its elites, and fewer than its samples"
            );
        }
        let (n, k) = (config.samples, config.horizon);
        let mut p = Planner {
            config,
            dims,
            rng: Rng::new(config.seed),
            actions: vec![[0.0; ACTION_DIMS]; n * k],
            predictions: vec![0.0; n * k * dims],
            scores: vec![0.0; n],
            order: (0..n).collect(),
            mean: vec![[0.0; ACTION_DIMS]; k],
            std: vec![[0.0; ACTION_DIMS]; k],
            best: vec![[0.0; ACTION_DIMS]; k],
            kept: vec![[0.0; ACTION_DIMS]; k * config.sampler.kept()],
        };
        p.reset();
        p
    }

    /// Starts a new episode: the seed's stream from the start, no warm start.
    pub fn reset(&mut self) {
        self.rng = Rng::new(self.config.seed);
        self.mean.iter_mut().for_each(|m| *m = [0.0; ACTION_DIMS]);
        self.best.iter_mut().for_each(|m| *m = [0.0; ACTION_DIMS]);
    }

    /// Its settings.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The sequence the last [`Planner::plan`] chose.
    pub fn plan_actions(&self) -> &[Action] {
        &self.best
    }

    /// Plans from the history: `frames` are its embeddings (oldest first, the
    /// model's input), `history` the monitor that has stepped them.
    pub fn plan<M: WorldModel>(
        &mut self,
        model: &M,
        frames: &[f32],
        history: &Monitor<'_, '_>,
        scorer: &mut BatchScorer,
    ) -> Decision {
        let k = self.config.horizon;
        let mut best_score = f32::NEG_INFINITY;
        match self.config.sampler {
            Sampler::RandomShooting => {
                for a in &mut self.actions {
                    *a = [self.rng.range(-1.0, 1.0) as f32, self.rng.range(-1.0, 1.0) as f32];
                }
                best_score = self.evaluate(model, frames, history, scorer, best_score);
            }
            Sampler::Cem { iterations, elites, init_std, correlation, keep } => {
                // Warm start: the previous plan, shifted by the step just taken.
                self.mean.rotate_left(1);
                let last = self.mean.len() - 1;
                self.mean[last] = [0.0; ACTION_DIMS];
                self.std.iter_mut().for_each(|s| *s = [init_std; ACTION_DIMS]);
                for round in 0..iterations {
                    self.draw(correlation);
                    // The first candidate is the current mean itself, so a good
                    // plan is never lost to sampling noise; then the best of the
                    // round before.
                    self.actions[..k].copy_from_slice(&self.mean);
                    if round > 0 {
                        self.actions[k..k * (1 + keep)].copy_from_slice(&self.kept);
                    }
                    best_score = self.evaluate(model, frames, history, scorer, best_score);
                    for (j, &c) in self.order[..keep].iter().enumerate() {
                        self.kept[j * k..(j + 1) * k].copy_from_slice(&self.actions[c * k..(c + 1) * k]);
                    }
                    self.refit(elites);
                }
            }
        }
        Decision { action: self.best[0], predicted_rho: best_score, cost: cost(best_score) }
    }

    /// Rolls out and scores the current candidates; keeps the best sequence seen.
    fn evaluate<M: WorldModel>(
        &mut self,
        model: &M,
        frames: &[f32],
        history: &Monitor<'_, '_>,
        scorer: &mut BatchScorer,
        mut best_score: f32,
    ) -> f32 {
        let k = self.config.horizon;
        model.rollout(frames, &self.actions, k, &mut self.predictions);
        scorer.score_all(history, &self.predictions, k, &mut self.scores);
        let scores = &self.scores;
        for (i, o) in self.order.iter_mut().enumerate() {
            *o = i;
        }
        // Best first; the index breaks exact ties, so the order is deterministic.
        self.order.sort_unstable_by(|&a, &b| {
            if better(scores[a], scores[b]) {
                std::cmp::Ordering::Less
            } else if better(scores[b], scores[a]) {
                std::cmp::Ordering::Greater
            } else {
                a.cmp(&b)
            }
        });
        let top = self.order[0];
        if best_score == f32::NEG_INFINITY || better(scores[top], best_score) {
            best_score = scores[top];
            self.best.copy_from_slice(&self.actions[top * k..(top + 1) * k]);
        }
        best_score
    }

    /// CEM: the mean and spread of the elites become the next round's distribution.
    /// Fills the candidates from the sampling distribution: each step's noise
    /// `n_k = β n_{k−1} + √(1 − β²) ε_k` (`β = correlation`), so every step
    /// is `N(mean, std²)` and steps `j` apart correlate by `β^j`; clipped to
    /// the action range.
    fn draw(&mut self, correlation: f32) {
        let k = self.config.horizon;
        let fresh = (1.0 - correlation * correlation).sqrt();
        for seq in self.actions.chunks_exact_mut(k) {
            let mut noise = [0.0f32; ACTION_DIMS];
            for (step, a) in seq.iter_mut().enumerate() {
                let (m, s) = (self.mean[step], self.std[step]);
                for d in 0..ACTION_DIMS {
                    let e = self.rng.normal() as f32;
                    noise[d] = if step == 0 { e } else { correlation * noise[d] + fresh * e };
                    a[d] = (m[d] + s[d] * noise[d]).clamp(-1.0, 1.0);
                }
            }
        }
    }

    fn refit(&mut self, elites: usize) {
        let k = self.config.horizon;
        for step in 0..k {
            for d in 0..ACTION_DIMS {
                let values = self.order[..elites].iter().map(|&c| self.actions[c * k + step][d]);
                let mean = values.clone().sum::<f32>() / elites as f32;
                let var = values.map(|v| (v - mean).powi(2)).sum::<f32>() / elites as f32;
                self.mean[step][d] = mean;
                self.std[step][d] = var.sqrt().max(0.05);
            }
        }
    }

    /// Bytes of the buffers made at setup (actions, predictions, scores, the
    /// sampling distribution, CEM's kept candidates): all a planning step uses
    /// besides the model's own weights and the scorer's one monitor state.
    pub fn buffer_bytes(&self) -> usize {
        use std::mem::size_of;
        let sequences = self.actions.len() + self.mean.len() + self.std.len() + self.best.len() + self.kept.len();
        let actions = sequences * size_of::<Action>();
        actions + (self.predictions.len() + self.scores.len()) * 4 + self.order.len() * size_of::<usize>()
    }

    /// Floats per embedding this planner was made for.
    pub fn dims(&self) -> usize {
        self.dims
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lag-1 correlation of the drawn steps, and their spread.
    fn drawn(correlation: f32) -> (f64, f64) {
        let sampler = Sampler::Cem { iterations: 1, elites: 1, init_std: 0.3, correlation, keep: 0 };
        let mut p = Planner::new(PlannerConfig { horizon: 10, samples: 2000, sampler, seed: 3 }, 1);
        p.std.iter_mut().for_each(|s| *s = [0.3; ACTION_DIMS]);
        p.draw(correlation);
        let k = p.config.horizon;
        let (mut xy, mut xx, mut n) = (0.0, 0.0, 0.0);
        for seq in p.actions.chunks_exact(k) {
            for w in seq.windows(2) {
                let (a, b) = (f64::from(w[0][0]), f64::from(w[1][0]));
                (xy, xx, n) = (xy + a * b, xx + a * a, n + 1.0);
            }
        }
        (xy / xx, (xx / n).sqrt())
    }

    #[test]
    fn correlated_noise_keeps_a_heading_and_white_noise_does_not() {
        let (white, white_spread) = drawn(0.0);
        let (red, red_spread) = drawn(0.9);
        assert!(white.abs() < 0.05, "white noise's steps correlate by {white}");
        assert!((red - 0.9).abs() < 0.05, "β = 0.9, measured {red}");
        // Every step keeps the same spread (σ = 0.3, hardly clipped).
        assert!((white_spread - 0.3).abs() < 0.02 && (red_spread - 0.3).abs() < 0.02, "{white_spread} {red_spread}");
    }
}
