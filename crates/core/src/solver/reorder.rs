//! Particles ordered by cell in memory. The particles move and their arrays would keep the
//! order they were made in, so that after a while each neighbour pass reads scattered
//! memory; every [`Params::reorder_every`] steps the arrays are put back into cell order
//! (as DualSPHysics and GPU particle codes do). A particle keeps its
//! [`Particles::id`], and the frames are given in id order, so no output sees the order.

use super::{Params, Particles};
use crate::geometry::CellList;
use crate::space::Vector;

/// The order (old indices, in their new places) that puts the fluid particles cell by
/// cell, then the wall particles cell by cell: the cell list's own order
/// ([`CellList::ordered`], cells of side `cell`), split so that fluid stays first, as the
/// solver needs. Stable (a cell's particles keep their present order), so the order is a
/// function of the positions and the present order only, the same on any number of threads.
pub(super) fn cell_order<V: Vector>(
    cells: &mut CellList<V>,
    pos: &[V],
    n_fluid: usize,
    cell: f64,
) -> Vec<u32> {
    let sorted = cells.ordered(pos, cell);
    let fluid = sorted.iter().copied().filter(|&i| (i as usize) < n_fluid);
    let walls = sorted.iter().copied().filter(|&i| (i as usize) >= n_fluid);
    fluid.chain(walls).collect()
}

/// Whether the step `step` reorders (the first step of every `reorder_every`; 0 never).
pub(super) fn due<V>(p: &Params<V>, step: u64) -> bool {
    p.reorder_every > 0 && step.is_multiple_of(p.reorder_every as u64)
}

/// Puts `parts` into cell order ([`cell_order`] with cells of side `cell`).
pub(super) fn reorder<V: Vector>(
    cells: &mut CellList<V>,
    parts: &mut Particles<V>,
    n_fluid: usize,
    cell: f64,
) {
    let order = cell_order(cells, &parts.pos, n_fluid, cell);
    parts.permute(&order);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::{Kind, NO_GATE};
    use glam::DVec2;

    /// The order is a permutation, fluid first, and cell by cell within the fluid and the
    /// walls; particles in one cell keep their order.
    #[test]
    fn cell_order_sorts_fluid_and_walls_apart_by_cell_and_is_stable() {
        // Cells of side 1 from the particles' lower-left corner (0.1, 0.1): 3 × 2 of them,
        // row-major, x fastest.
        let pos = [
            DVec2::new(2.5, 1.5), // fluid 0: cell 5
            DVec2::new(0.5, 0.5), // fluid 1: cell 0
            DVec2::new(2.2, 1.2), // fluid 2: cell 5 (after 0)
            DVec2::new(1.5, 0.5), // fluid 3: cell 1
            DVec2::new(0.1, 1.9), // wall 4: cell 3
            DVec2::new(2.9, 0.1), // wall 5: cell 2
        ];
        let mut cells = CellList::default();
        assert_eq!(cell_order(&mut cells, &pos, 4, 1.0), vec![1, 3, 0, 2, 5, 4]);
        assert!(cell_order(&mut cells, &[], 0, 1.0).is_empty());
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
