//! The ceiling of the evaluation: a "world model" that is the world itself.
//!
//! [`OracleModel`] predicts with the real dynamics: it finds the camera
//! position whose view is the history's last embedding (the views differ
//! from place to place, so the position is the one whose view is nearest),
//! then moves the camera as the world does and observes. A planner over it
//! fails only where planning itself does (the horizon, the sampler, the
//! spec's thresholds), so docs/PLANNING.md puts its figures beside the
//! learned models' as what a perfect model would give.

use super::world::{Action, GridWorld, Position, STACK_SCRATCH, WorldModel, scratch};

/// The real world as a world model (see the module docs).
#[derive(Clone, Copy, Debug)]
pub struct OracleModel<'w> {
    world: &'w GridWorld,
}

impl<'w> OracleModel<'w> {
    /// The oracle of `world`.
    pub fn new(world: &'w GridWorld) -> OracleModel<'w> {
        OracleModel { world }
    }

    /// The position whose view is nearest to `z` (squared L2): the nearest
    /// grid view, then a pattern search that halves its step down to a
    /// hundredth of a pixel. Allocates nothing for views up to 1024 floats.
    pub fn locate(&self, z: &[f32]) -> Position {
        let w = self.world;
        let (mut stack, mut heap) = ([0f32; STACK_SCRATCH], Vec::new());
        let view = scratch(&mut stack, &mut heap, w.dims());
        let gap = |p: Position, view: &mut [f32]| {
            w.observe_into(p, view);
            view.iter().zip(z).map(|(a, b)| (a - b) * (a - b)).sum::<f32>()
        };
        let ((xl, yl), (xh, yh)) = w.bounds();
        let step = w.grid_step();
        let (mut best, mut best_gap) = ((xl, yl), f32::INFINITY);
        let mut y = yl;
        while y <= yh {
            let mut x = xl;
            while x <= xh {
                let g = gap((x, y), view);
                if g < best_gap {
                    (best, best_gap) = ((x, y), g);
                }
                x += step;
            }
            y += step;
        }
        let mut delta = step / 2.0;
        while delta > 0.01 {
            let mut moved = false;
            for (dx, dy) in [(delta, 0.0), (-delta, 0.0), (0.0, delta), (0.0, -delta)] {
                let p = ((best.0 + dx).clamp(xl, xh), (best.1 + dy).clamp(yl, yh));
                let g = gap(p, view);
                if g < best_gap {
                    (best, best_gap, moved) = (p, g, true);
                }
            }
            if !moved {
                delta /= 2.0;
            }
        }
        best
    }
}

impl WorldModel for OracleModel<'_> {
    fn dims(&self) -> usize {
        self.world.dims()
    }

    fn rollout(&self, history: &[f32], actions: &[Action], horizon: usize, out: &mut [f32]) {
        let d = self.world.dims();
        let start = self.locate(&history[history.len() - d..]);
        for (seq, block) in actions.chunks_exact(horizon).zip(out.chunks_exact_mut(horizon * d)) {
            let mut p = start;
            for (a, z) in seq.iter().zip(block.chunks_exact_mut(d)) {
                p = self.world.step(p, *a);
                self.world.observe_into(p, z);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_oracle_finds_the_camera_and_predicts_what_it_will_see() {
        let w = crate::world::tests::tiny();
        let oracle = OracleModel::new(&w);
        let p = (7.3, 12.0);
        let found = oracle.locate(&w.observe(p));
        // The tiny world's views turn with x only: y is any.
        assert!((found.0 - p.0).abs() < 0.05, "{found:?}");
        let actions = [[1.0, 0.0], [-0.5, 0.0]];
        let mut out = [0.0; 4];
        oracle.rollout(&w.observe(p), &actions, 2, &mut out);
        let after = w.step(found, actions[0]);
        assert_eq!(&out[..2], &w.observe(after)[..]);
        assert_eq!(&out[2..], &w.observe(w.step(after, actions[1]))[..]);
    }
}
