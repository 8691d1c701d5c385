//! Particles ordered by cell in memory. The particles move and their arrays would keep the
//! order they were made in, so that after a while each neighbour pass reads scattered
//! memory; every [`Params::reorder_every`] steps the arrays are put back into cell order
//! (as DualSPHysics and GPU particle codes do). A particle keeps its
//! [`Particles::id`], and the frames are given in id order, so no output sees the order.

use super::{Params, Particles};
use glam::DVec2;

/// The order (old indices, in their new places) that puts the fluid particles cell by
/// cell, then the wall particles cell by cell: row-major cells of side `cell` over the
/// particles' box, the order in which the cell list reads them. Fluid stays first, as the
/// solver needs. Stable (ties keep their present order), so the order is a function of the
/// positions and the present order only, the same on any number of threads.
pub(super) fn cell_order(pos: &[DVec2], n_fluid: usize, cell: f64) -> Vec<u32> {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for p in pos {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let mut order = Vec::with_capacity(pos.len());
    if pos.is_empty() {
        return order;
    }
    let nx = ((hi.x - lo.x) / cell) as usize + 1;
    let ny = ((hi.y - lo.y) / cell) as usize + 1;
    let cell_of = |p: DVec2| {
        let cx = (((p.x - lo.x) / cell) as usize).min(nx - 1);
        let cy = (((p.y - lo.y) / cell) as usize).min(ny - 1);
        cy * nx + cx
    };
    let mut start = vec![0u32; nx * ny + 1];
    for range in [0..n_fluid, n_fluid..pos.len()] {
        // A counting sort of the range by cell.
        start.iter_mut().for_each(|s| *s = 0);
        for p in &pos[range.clone()] {
            start[cell_of(*p) + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let base = order.len();
        order.resize(base + range.len(), 0);
        for i in range {
            let c = cell_of(pos[i]);
            order[base + start[c] as usize] = i as u32;
            start[c] += 1;
        }
    }
    order
}

/// Whether the step `step` reorders (the first step of every `reorder_every`; 0 never).
pub(super) fn due(p: &Params, step: u64) -> bool {
    p.reorder_every > 0 && step.is_multiple_of(p.reorder_every as u64)
}

/// Puts `parts` into cell order ([`cell_order`] with cells of side `cell`).
pub(super) fn reorder(parts: &mut Particles, n_fluid: usize, cell: f64) {
    let order = cell_order(&parts.pos, n_fluid, cell);
    parts.permute(&order);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::{Kind, NO_GATE};

    /// The order is a permutation, fluid first, and cell by cell within the fluid and the
    /// walls; particles in one cell keep their order.
    #[test]
    fn cell_order_sorts_fluid_and_walls_apart_by_cell_and_is_stable() {
        // Cells of side 1 over x in [0, 3), y in [0, 2): row-major, x fastest.
        let pos = [
            DVec2::new(2.5, 1.5), // fluid 0: cell 5
            DVec2::new(0.5, 0.5), // fluid 1: cell 0
            DVec2::new(2.2, 1.2), // fluid 2: cell 5 (after 0)
            DVec2::new(1.5, 0.5), // fluid 3: cell 1
            DVec2::new(0.1, 1.9), // wall 4: cell 3
            DVec2::new(2.9, 0.1), // wall 5: cell 2
        ];
        assert_eq!(cell_order(&pos, 4, 1.0), vec![1, 3, 0, 2, 5, 4]);
        assert!(cell_order(&[], 0, 1.0).is_empty());
    }

    /// Permuting moves every field with its particle, ids included, and the inverse
    /// gives the particles back.
    #[test]
    fn permute_moves_every_field_with_its_particle() {
        let mut parts = Particles::default();
        for (i, k) in [Kind::Liquid, Kind::Solid, Kind::Wall]
            .into_iter()
            .enumerate()
        {
            parts.push(DVec2::new(i as f64, 0.0), k, NO_GATE);
            parts.vel[i] = DVec2::new(0.0, i as f64);
            parts.pressure[i] = 10.0 * i as f64;
        }
        let before = parts.clone();
        parts.permute(&[1, 0, 2]);
        assert_eq!(parts.id, vec![1, 0, 2]);
        assert_eq!(parts.kind, vec![Kind::Solid, Kind::Liquid, Kind::Wall]);
        assert_eq!(parts.pressure, vec![10.0, 0.0, 20.0]);
        assert_eq!(parts.vel[0], DVec2::new(0.0, 1.0));
        assert_eq!(parts.in_id_order(), before);
    }
}
