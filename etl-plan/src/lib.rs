//! ETL-guided planning: sampling-based receding-horizon control over a learned
//! world model (the paper's section 4), scored by the compiled monitor.
//!
//! - [`world`]: the [`WorldModel`](world::WorldModel) trait and
//!   [`GridWorld`](world::GridWorld), a camera over a large real image whose
//!   observations are real encoder embeddings;
//! - [`model`]: a world model learned from random rollouts (ridge regression on
//!   bilinear features), with its prediction error; [`mlp`]: the neural one
//!   the evaluation uses; [`oracle`]: the world itself, the evaluation's ceiling;
//! - [`scorer`]: `ρ(spec, 0)` of history + prediction for many candidates, by
//!   forking one monitor;
//! - [`planner`]: random shooting and the cross-entropy method;
//! - [`episode`]: a policy acting in the world, robustness measured as it goes;
//! - [`tasks`]: the paper's φ1–φ3 and ψ1–ψ3 on the bundled world;
//! - [`rng`]: the seeded generator everything draws from.
//!
//! ```
//! use etl_plan::{planner::*, scorer::BatchScorer, world::{Action, WorldModel}};
//! use etl_runtime::{Monitor, MonitorTable, table::SpecId};
//!
//! /// A 1-d world: the action moves the value.
//! struct Line;
//! impl WorldModel for Line {
//!     fn dims(&self) -> usize { 1 }
//!     fn rollout(&self, history: &[f32], actions: &[Action], horizon: usize, out: &mut [f32]) {
//!         for (c, seq) in actions.chunks(horizon).enumerate() {
//!             let mut x = history[history.len() - 1];
//!             for (k, a) in seq.iter().enumerate() {
//!                 x += a[0];
//!                 out[c * horizon + k] = x;
//!             }
//!         }
//!     }
//! }
//! let words = etl_compiler::compile_source("input x: f32\nspec reach = F[0, 10] (x >= 2)", ".".as_ref()).unwrap();
//! let (table, _) = MonitorTable::from_bytes(bytemuck::cast_slice(&words)).unwrap();
//! let mut state = vec![0; table.state_words()];
//! let mut history = Monitor::new(table, &mut state).unwrap();
//! history.step(&[0.0]).unwrap().for_each(drop);
//! let config = PlannerConfig { horizon: 8, samples: 64, sampler: Sampler::RandomShooting, seed: 1 };
//! let mut planner = Planner::new(config, 1);
//! let mut scorer = BatchScorer::new(&table, SpecId(0));
//! let decision = planner.plan(&Line, &[0.0], &history, &mut scorer);
//! assert!(decision.predicted_rho > 0.0 && decision.action[0] > 0.0, "{decision:?}");
//! ```

pub mod calibration;
pub mod episode;
pub mod eval;
pub mod mlp;
pub mod model;
pub mod oracle;
pub mod planner;
pub mod rng;
pub mod scorer;
pub mod tasks;
pub mod world;
