//! Regenerates the data of `examples/reach_avoid/`:
//!
//! ```text
//! cargo run --example make_reach_avoid
//! ```
//!
//! A synthetic but shaped-like-real scene in a 32-dimensional unit embedding
//! space: a robot starts in the hallway, turns towards the kitchen and arrives
//! around frame 70, passes a stove that looks a little like fire on the way,
//! and stays. Deterministic (a fixed-seed generator), so the committed files
//! are reproducible bit for bit.

use etl::compiler::npy::write_npy;
use std::path::Path;

const DIMS: usize = 32;
const FRAMES: usize = 150;

/// xorshift64*: small, deterministic, good enough for noise.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        ((x >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }
    fn vector(&mut self) -> Vec<f32> {
        normalize((0..DIMS).map(|_| self.next()).collect())
    }
}

fn normalize(v: Vec<f32>) -> Vec<f32> {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    v.into_iter().map(|x| x / n).collect()
}

fn mix(a: &[f32], b: &[f32], s: f32) -> Vec<f32> {
    normalize(a.iter().zip(b).map(|(x, y)| (1.0 - s) * x + s * y).collect())
}

fn main() -> std::io::Result<()> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/reach_avoid");
    let mut rng = Rng(0x5EED_E71C);
    let hallway = rng.vector();
    let kitchen = rng.vector();
    let stove = rng.vector();
    let fire_a = mix(&stove, &rng.vector(), 0.35);
    let fire_b = rng.vector();
    let mut trace = Vec::with_capacity(FRAMES * DIMS);
    for t in 0..FRAMES {
        let progress = (t as f32 / 70.0).min(1.0);
        let mut view = mix(&hallway, &kitchen, progress * progress * (3.0 - 2.0 * progress));
        // Frames 30..45 glance at the stove.
        if (30..45).contains(&t) {
            let glance = 1.0 - ((t as f32 - 37.0) / 8.0).abs();
            view = mix(&view, &stove, 0.45 * glance);
        }
        let noise: Vec<f32> = (0..DIMS).map(|_| 0.02 * rng.next()).collect();
        trace.extend(normalize(view.iter().zip(&noise).map(|(x, e)| x + e).collect()));
    }
    write_npy(&dir.join("kitchen.npy"), &[DIMS], &kitchen)?;
    write_npy(&dir.join("fire.npy"), &[2, DIMS], &[fire_a, fire_b].concat())?;
    write_npy(&dir.join("trace.npy"), &[FRAMES, DIMS], &trace)?;
    println!("wrote kitchen.npy, fire.npy and trace.npy ({FRAMES} frames × {DIMS}) to {}", dir.display());
    Ok(())
}
