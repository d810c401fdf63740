//! The per-node steps of the steady pass: one function per kind of formula
//! node, over the node's state region (laid out as docs/FORMAT.md says). The
//! interpreter's node loop ([`super::pass`]) calls them, and so does code
//! that `etlc rust` generates (through [`crate::compiled`], which re-exports
//! them), so the two cannot drift apart.

use crate::robustness::{and, or};
use crate::window::{Blocks, Max, Min, Since, Summary, Until};

/// `F` or `O` over the last `width` values, `x` the newest (state: the node's
/// region, laid out as docs/FORMAT.md says for bounded windows).
#[inline(always)]
pub fn max_window(region: &mut [u32], width: u32, x: f32) -> f32 {
    Blocks::<Max>::push_full(region, width, x)
}

/// `G` or `H` over the last `width` values, `x` the newest.
#[inline(always)]
pub fn min_window(region: &mut [u32], width: u32, x: f32) -> f32 {
    Blocks::<Min>::push_full(region, width, x)
}

/// The witness part of `φ U ψ` over the last `width` frames (`phi`, `psi`
/// the newest operand values).
#[inline(always)]
pub fn until_window(region: &mut [u32], width: u32, phi: f32, psi: f32) -> f32 {
    Blocks::<Until>::push_full(region, width, Summary { u: psi, m: phi }).u
}

/// The witness part of `φ S ψ` over the last `width` frames.
#[inline(always)]
pub fn since_window(region: &mut [u32], width: u32, phi: f32, psi: f32) -> f32 {
    Blocks::<Since>::push_full(region, width, Summary { u: psi, m: phi }).u
}

/// A delay line of `ticks` frames: returns the value pushed `ticks` frames ago.
#[inline(always)]
pub fn delay(region: &mut [u32], ticks: u32, x: f32) -> f32 {
    let [head, ring @ ..] = region else { return 0.0 };
    let at = *head as usize;
    let Some(slot) = ring.get_mut(at) else { return 0.0 };
    let out = f32::from_bits(*slot);
    *slot = x.to_bits();
    *head = if at + 1 == ticks as usize { 0 } else { at as u32 + 1 };
    out
}

/// `O x` over the whole past.
#[inline(always)]
pub fn once(region: &mut [u32], x: f32) -> f32 {
    running(region, |r| or(r, x))
}

/// `H x` over the whole past.
#[inline(always)]
pub fn historically(region: &mut [u32], x: f32) -> f32 {
    running(region, |r| and(r, x))
}

/// `φ S ψ` over the whole past.
#[inline(always)]
pub fn since(region: &mut [u32], phi: f32, psi: f32) -> f32 {
    running(region, |r| or(psi, and(phi, r)))
}

#[inline(always)]
fn running(region: &mut [u32], f: impl FnOnce(f32) -> f32) -> f32 {
    let Some(slot) = region.first_mut() else { return 0.0 };
    let r = f(f32::from_bits(*slot));
    *slot = r.to_bits();
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_steps_never_panic_on_a_region_too_short() {
        // Generated code slices constant ranges of a fixed-size array, so this
        // cannot happen there; the interpreter passes what the loader checked.
        // Either way a short region gives a value, not a panic.
        assert_eq!(delay(&mut [], 3, 1.0), 0.0);
        assert_eq!(delay(&mut [7], 3, 1.0), 0.0);
        assert_eq!(once(&mut [], 1.0), 0.0);
        assert_eq!(historically(&mut [], 1.0), 0.0);
        assert_eq!(since(&mut [], 1.0, 2.0), 0.0);
        assert_eq!(max_window(&mut [0; 3], 10, 1.0), f32::NEG_INFINITY);
        assert_eq!(until_window(&mut [0; 3], 10, 1.0, 2.0), f32::NEG_INFINITY);
    }

    #[test]
    fn a_delay_line_gives_back_what_it_took_ticks_ago() {
        let mut ring = [0u32; 4]; // head, then 3 slots
        let out: [f32; 7] = core::array::from_fn(|k| delay(&mut ring, 3, k as f32 + 1.0));
        assert_eq!(out, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0]);
    }
}
