//! The world the planner acts in, and what it may know of it.
//!
//! [`WorldModel`] is the planner's only view of the dynamics: it predicts
//! embeddings from embeddings and actions, many candidate action sequences at
//! once. [`GridWorld`] is the real thing the episodes run in: a camera over a
//! large image, whose observations are real encoder embeddings precomputed on a
//! grid of camera positions (examples/world) and interpolated between them.

use etl_compiler::npy;
use std::path::Path;

/// Components of an action: the camera's velocity `(dx, dy)`, each in `[-1, 1]`.
pub const ACTION_DIMS: usize = 2;
/// One action.
pub type Action = [f32; ACTION_DIMS];

/// Predicts the embeddings that follow a history under candidate action sequences.
pub trait WorldModel {
    /// Floats per embedding.
    fn dims(&self) -> usize;

    /// Rolls out `candidates` action sequences of `horizon` actions each from the
    /// last embedding of `history` (frames × dims, oldest first): `actions` is
    /// `candidates × horizon` and `out` receives `candidates × horizon × dims`
    /// predicted embeddings (the one after each action). Must not allocate: the
    /// planner calls it every step.
    fn rollout(&self, history: &[f32], actions: &[Action], horizon: usize, out: &mut [f32]);
}

/// A camera over a large image: position `(x, y)` in pixels, the view a crop
/// centred there. Observations come from a grid of encoded views, bilinearly
/// interpolated and unit-normalised — one embedding, or a set of patches
/// (examples/world/patches.npz), each patch normalised on its own.
#[derive(Clone, Debug)]
pub struct GridWorld {
    grid: Vec<f32>,
    cols: usize,
    rows: usize,
    dims: usize,
    /// Floats per patch (`dims` for one embedding a view).
    patch: usize,
    x0: f32,
    y0: f32,
    step: f32,
    /// Pixels per unit of action, per step (loaded worlds: three grid steps).
    pub speed: f32,
    /// The image's size in pixels (for plots).
    pub size: (f32, f32),
    /// Side of the camera's square crop, in pixels.
    pub crop: f32,
}

/// A camera position in pixels.
pub type Position = (f32, f32);

impl GridWorld {
    /// A world from its grid of views: `rows × cols` views of `dims` floats
    /// (row-major, unit norm), the first at `origin`, `step` px apart; the
    /// camera moves `speed` px per unit of action.
    ///
    /// # Errors
    /// A message if the grid's size does not match or is smaller than 2 × 2.
    pub fn new(
        grid: Vec<f32>,
        rows: usize,
        cols: usize,
        origin: Position,
        step: f32,
        speed: f32,
    ) -> Result<GridWorld, String> {
        if rows < 2 || cols < 2 || grid.is_empty() || !grid.len().is_multiple_of(rows * cols) {
            return Err(format!("a grid of {} floats is not {rows} × {cols} views (2 × 2 at least)", grid.len()));
        }
        let dims = grid.len() / (rows * cols);
        let size = (origin.0 * 2.0 + step * (cols - 1) as f32, origin.1 * 2.0 + step * (rows - 1) as f32);
        Ok(GridWorld {
            grid,
            rows,
            cols,
            dims,
            patch: dims,
            x0: origin.0,
            y0: origin.1,
            step,
            speed,
            size,
            crop: origin.0 * 2.0,
        })
    }

    /// This world's views read as sets of patches of `patch` floats each,
    /// every patch normalised on its own (as chamfer's `normalized` patch
    /// sets are).
    ///
    /// # Errors
    /// A message unless `patch` divides the views' size.
    pub fn with_patch_len(mut self, patch: usize) -> Result<GridWorld, String> {
        if patch == 0 || !self.dims.is_multiple_of(patch) {
            return Err(format!("views of {} floats are not patches of {patch}", self.dims));
        }
        self.patch = patch;
        for view in self.grid.chunks_exact_mut(self.dims) {
            normalise_patches(view, patch);
        }
        Ok(self)
    }

    /// Loads `world.npz` (arrays `grid`: rows × cols × dims, or rows × cols ×
    /// patches × dims for patch sets; `meta`: x0, y0, step, crop, width, height, …).
    ///
    /// # Errors
    /// A message for a missing or malformed file.
    pub fn load(path: &Path) -> Result<GridWorld, String> {
        let arrays = npy::load_npz(path)?;
        let get = |name: &str| {
            arrays.iter().find(|(n, _)| n == name).map(|(_, a)| a).ok_or_else(|| format!("no array `{name}`"))
        };
        let grid = get("grid")?;
        let meta = get("meta")?;
        let (rows, cols, patches, patch) = match grid.shape[..] {
            [rows, cols, dims] => (rows, cols, 1, dims),
            [rows, cols, patches, dims] => (rows, cols, patches, dims),
            _ => {
                return Err(format!(
                    "`grid` must be rows × cols × dims or rows × cols × patches × dims, not {}",
                    grid.shape_text()
                ));
            }
        };
        let dims = patches * patch;
        if meta.data.len() < 6 || rows < 2 || cols < 2 || dims == 0 {
            return Err("`meta` needs x0, y0, step, crop, width, height, and the grid 2 × 2 views at least".into());
        }
        let m = &meta.data;
        let names = ["x0", "y0", "step", "crop", "width", "height"];
        if let Some(i) = (0..6).find(|&i| !m[i].is_finite() || m[i] < 0.0) {
            return Err(format!("`meta` {} = {} must be a finite number ≥ 0", names[i], m[i]));
        }
        if m[2] == 0.0 {
            return Err("`meta` step = 0: the views must be apart".into());
        }
        if let Some(i) = grid.data.iter().position(|v| !v.is_finite()) {
            return Err(format!("`grid` value {i} is NaN or infinite"));
        }
        Ok(GridWorld {
            grid: grid.data.clone(),
            rows,
            cols,
            dims,
            patch,
            x0: m[0],
            y0: m[1],
            step: m[2],
            crop: m[3],
            size: (m[4], m[5]),
            speed: m[2] * 3.0,
        })
    }

    /// The same world seen through the first `dims` components of each patch
    /// (renormalised). With the bundled worlds these are the leading principal
    /// components, so this is the world in a smaller embedding space.
    pub fn truncated(&self, dims: usize) -> GridWorld {
        let keep = dims.clamp(1, self.patch);
        let mut grid = Vec::with_capacity(self.grid.len() / self.patch * keep);
        for patch in self.grid.chunks_exact(self.patch) {
            let norm = patch[..keep].iter().map(|v| v * v).sum::<f32>().sqrt();
            grid.extend(patch[..keep].iter().map(|v| v / norm));
        }
        GridWorld { grid, dims: self.patches() * keep, patch: keep, ..self.clone() }
    }

    /// Floats per observation.
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// Pixels between the grid's views.
    pub fn grid_step(&self) -> f32 {
        self.step
    }

    /// Floats per patch: [`GridWorld::dims`] for one embedding a view.
    pub fn patch_len(&self) -> usize {
        self.patch
    }

    /// Patches per view (1 for one embedding).
    pub fn patches(&self) -> usize {
        self.dims / self.patch
    }

    /// The positions the camera can take: `[x_min, x_max] × [y_min, y_max]`.
    pub fn bounds(&self) -> (Position, Position) {
        let x1 = self.x0 + self.step * (self.cols - 1) as f32;
        let y1 = self.y0 + self.step * (self.rows - 1) as f32;
        ((self.x0, self.y0), (x1, y1))
    }

    /// Where the camera is after `action` from `p` (actions are clipped to `[-1, 1]`,
    /// positions to the bounds).
    pub fn step(&self, p: Position, action: Action) -> Position {
        let ((xl, yl), (xh, yh)) = self.bounds();
        let a = |v: f32| v.clamp(-1.0, 1.0) * self.speed;
        ((p.0 + a(action[0])).clamp(xl, xh), (p.1 + a(action[1])).clamp(yl, yh))
    }

    /// The embedding the camera sees at `p`, written into `out` (`dims` floats).
    pub fn observe_into(&self, p: Position, out: &mut [f32]) {
        let ((xl, yl), (xh, yh)) = self.bounds();
        let gx = (p.0.clamp(xl, xh) - self.x0) / self.step;
        let gy = (p.1.clamp(yl, yh) - self.y0) / self.step;
        let (c0, r0) = ((gx as usize).min(self.cols - 2), (gy as usize).min(self.rows - 2));
        let (fx, fy) = (gx - c0 as f32, gy - r0 as f32);
        let at = |r: usize, c: usize| &self.grid[(r * self.cols + c) * self.dims..][..self.dims];
        let (a, b, c, d) = (at(r0, c0), at(r0, c0 + 1), at(r0 + 1, c0), at(r0 + 1, c0 + 1));
        for i in 0..self.dims {
            let top = a[i] + (b[i] - a[i]) * fx;
            let bottom = c[i] + (d[i] - c[i]) * fx;
            out[i] = top + (bottom - top) * fy;
        }
        normalise_patches(out, self.patch);
    }

    /// The embedding the camera sees at `p`.
    pub fn observe(&self, p: Position) -> Vec<f32> {
        let mut z = vec![0.0; self.dims];
        self.observe_into(p, &mut z);
        z
    }
}

/// The open loop every learned model rolls out: for each candidate sequence
/// of `horizon` actions, `step(z, a, out)` from the history's last embedding,
/// then from each prediction in turn (the [`WorldModel::rollout`] contract).
pub fn open_loop(
    history: &[f32],
    actions: &[Action],
    horizon: usize,
    dims: usize,
    out: &mut [f32],
    mut step: impl FnMut(&[f32], Action, &mut [f32]),
) {
    let last = &history[history.len() - dims..];
    for (seq, block) in actions.chunks_exact(horizon).zip(out.chunks_exact_mut(horizon * dims)) {
        step(last, seq[0], &mut block[..dims]);
        for k in 1..horizon {
            let (done, todo) = block.split_at_mut(k * dims);
            step(&done[(k - 1) * dims..], seq[k], &mut todo[..dims]);
        }
    }
}

/// Floats of scratch a model keeps on the stack ([`scratch`]).
pub const STACK_SCRATCH: usize = 1024;

/// `len` floats of scratch: in `stack` for the usual sizes, else in `heap`
/// (grown once) — so that a rollout allocates nothing in the usual case.
pub fn scratch<'a>(stack: &'a mut [f32; STACK_SCRATCH], heap: &'a mut Vec<f32>, len: usize) -> &'a mut [f32] {
    if len <= STACK_SCRATCH {
        &mut stack[..len]
    } else {
        heap.resize(len, 0.0);
        heap
    }
}

/// Scales each `patch` floats of `z` to unit norm (a zero patch stays zero).
pub fn normalise_patches(z: &mut [f32], patch: usize) {
    for p in z.chunks_mut(patch.max(1)) {
        let norm = p.iter().map(|v| v * v).sum::<f32>().sqrt();
        if norm > 0.0 {
            p.iter_mut().for_each(|v| *v /= norm);
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A 3 × 3 grid of 2-d views on 10-px steps, rotating with x.
    pub fn tiny() -> GridWorld {
        let mut grid = Vec::new();
        for _r in 0..3 {
            for c in 0..3 {
                let angle = c as f32 * 0.6;
                grid.extend([angle.cos(), angle.sin()]);
            }
        }
        GridWorld {
            grid,
            rows: 3,
            cols: 3,
            dims: 2,
            patch: 2,
            x0: 0.0,
            y0: 0.0,
            step: 10.0,
            speed: 5.0,
            size: (20.0, 20.0),
            crop: 10.0,
        }
    }

    #[test]
    fn views_interpolate_between_grid_points_and_stay_unit_norm() {
        let w = tiny();
        assert_eq!(w.observe((0.0, 0.0)), vec![1.0, 0.0]);
        let mid = w.observe((5.0, 3.0));
        let want = 0.3f32;
        assert!((mid[1].atan2(mid[0]) - want).abs() < 1e-2, "{mid:?}");
        assert!((mid.iter().map(|v| v * v).sum::<f32>() - 1.0).abs() < 1e-6);
        assert_eq!(w.observe((99.0, -5.0)), w.observe((20.0, 0.0)), "positions are clamped");
    }

    #[test]
    fn steps_are_clipped_to_the_speed_and_the_bounds() {
        let w = tiny();
        assert_eq!(w.step((10.0, 10.0), [1.0, -0.5]), (15.0, 7.5));
        assert_eq!(w.step((10.0, 10.0), [9.0, 0.0]), (15.0, 10.0));
        assert_eq!(w.step((19.0, 1.0), [1.0, -1.0]), (20.0, 0.0));
    }
}
