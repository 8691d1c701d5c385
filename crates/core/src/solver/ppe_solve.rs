//! PPE solve: the pressure Poisson equation A p = b by the preconditioned conjugate
//! gradient, warm-started from the last step's pressures.

use super::{Params, PpeSystem};
use crate::linalg::{PcgError, PcgReport, PcgSettings, solve_pcg_phases};
use nalgebra_sparse::CsrMatrix;
use std::time::Duration;

/// Solves `matrix` p = `ppe.rhs` into `ppe.x` with the scenario's tolerance, iteration
/// limit and preconditioner.
pub(super) fn solve<V>(
    p: &Params<V>,
    matrix: &CsrMatrix<f64>,
    ppe: &mut PpeSystem,
) -> Result<(PcgReport, Duration), PcgError> {
    let settings = PcgSettings {
        tolerance: p.ppe_tolerance,
        max_iterations: p.ppe_max_iterations,
        preconditioner: p.ppe_preconditioner,
    };
    solve_pcg_phases(matrix, &ppe.rhs, &mut ppe.x, &settings)
}
