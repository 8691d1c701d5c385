//! The step map linearised: the Jacobian of one solver step, F: (r, u) of every fluid
//! particle → (r, u) after the step, by central differences about a state. A mode with
//! |μ| > 1 grows by μ per step (docs/step-map.md). The PPE must be solved far below the
//! difference's ε for the entries to be the map's (the callers set its tolerance to 1e-12).

use crate::solver::{Solver, SolverError, State};
use nalgebra::DMatrix;

/// The fluid particles' (x, y, u, v) in units of d0 and d0 / Δt, particle by particle.
pub fn pack(state: &State, n_fluid: usize, d0: f64, dt: f64) -> Vec<f64> {
    let p = &state.particles;
    let mut out = Vec::with_capacity(4 * n_fluid);
    for i in 0..n_fluid {
        out.extend([
            p.pos[i].x / d0,
            p.pos[i].y / d0,
            p.vel[i].x * dt / d0,
            p.vel[i].y * dt / d0,
        ]);
    }
    out
}

/// `base` with variable `var` of [`pack`]'s order moved by `by` (in d0 or d0 / Δt).
fn perturbed(base: &State, var: usize, by: f64, d0: f64, dt: f64) -> State {
    let mut s = base.clone();
    let (i, c) = (var / 4, var % 4);
    let p = &mut s.particles;
    match c {
        0 => p.pos[i].x += by * d0,
        1 => p.pos[i].y += by * d0,
        2 => p.vel[i].x += by * d0 / dt,
        _ => p.vel[i].y += by * d0 / dt,
    }
    s
}

/// [`pack`] of `s` after one step (`s` itself is left as it was).
pub fn step_of(
    solver: &mut Solver,
    s: &State,
    n_fluid: usize,
    d0: f64,
    dt: f64,
) -> Result<Vec<f64>, SolverError> {
    let mut s = s.clone();
    solver.step(&mut s)?;
    Ok(pack(&s, n_fluid, d0, dt))
}

/// The step map's Jacobian about `base` (4 N_fluid square), each column by central
/// differences of ±`eps` (in d0 and d0 / Δt), Δt the step the map takes.
pub fn jacobian(
    solver: &mut Solver,
    base: &State,
    d0: f64,
    dt: f64,
    eps: f64,
) -> Result<DMatrix<f64>, SolverError> {
    let n_fluid = base.particles.fluid_count();
    let dim = 4 * n_fluid;
    let mut jac = DMatrix::<f64>::zeros(dim, dim);
    for var in 0..dim {
        let plus = step_of(solver, &perturbed(base, var, eps, d0, dt), n_fluid, d0, dt)?;
        let minus = step_of(solver, &perturbed(base, var, -eps, d0, dt), n_fluid, d0, dt)?;
        for row in 0..dim {
            jac[(row, var)] = (plus[row] - minus[row]) / (2.0 * eps);
        }
    }
    Ok(jac)
}
