//! Neighbour search stage: the cell lists at r_k (before the explicit step) and at the
//! provisional r* (before the pressure stages).

use crate::geometry::{CellList, NeighborList};
use crate::kernel::KernelSet;
use crate::space::Vector;

/// The radii of the two searches: (every radius, the pressure stages' radii).
///
/// The explicit step needs every radius (the viscous one is the largest); the pressure
/// stages at r* only the number-density, gradient and PPE radii, so the second search is
/// made with those, which keeps its lists short.
pub(super) fn radii(k: &KernelSet) -> (f64, f64) {
    let re_max = k.max_re();
    let re_pressure = k.number_density.re.max(k.gradient.re).max(k.ppe.re);
    (re_max, re_pressure)
}

/// Neighbours at r_k, of the fluid particles only: the explicit step moves nothing else.
pub(super) fn at_start<V: Vector>(
    cells: &mut CellList<V>,
    neighbors: &mut NeighborList,
    pos: &[V],
    re: f64,
    n_fluid: usize,
) {
    cells.search_first(pos, re, n_fluid, neighbors)
}

/// Neighbours at r*, of every particle: the number density n* and the free-surface test
/// (24) count the walls' neighbours too.
pub(super) fn at_predicted<V: Vector>(
    cells: &mut CellList<V>,
    neighbors: &mut NeighborList,
    pos_star: &[V],
    re: f64,
) {
    cells.search(pos_star, re, neighbors)
}
