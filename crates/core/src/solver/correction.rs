//! Correction (8), (12): the pressures from the PPE's solution, then the pressure
//! gradient corrects u* and r* into the step's velocities and positions.

use super::{Gradient, NONE, Particles, PpeSystem, Predicted, StepContext, WallPressure};
use crate::geometry::NeighborList;
use crate::operators;
use crate::space::{Periodicity, Vector};
use rayon::prelude::*;

/// Writes every particle's pressure, and the fluid particles' u_{k+1} and r_{k+1}, into
/// `parts`. `nb` are the neighbours at r*, `star` u* and r*, `ppe` the solved system,
/// `wall_acceleration` each particle's acceleration in the step where bodies move
/// ([`super::bodies::wall_accelerations`]; empty: every wall at rest). Returns, with
/// `wall_pressure = "extrapolated"`, the wall particles whose pressure was extrapolated
/// from fluid around them (ascending; empty otherwise).
pub(super) fn correct<V: Vector>(
    cx: StepContext<V>,
    parts: &mut Particles<V>,
    nb: &NeighborList,
    star: &Predicted<V>,
    ppe: &PpeSystem,
    wall_acceleration: &[V],
) -> Vec<usize> {
    let StepContext { p, dt, .. } = cx;
    set_pressures(
        &mut parts.pressure,
        ppe,
        p.stabilization.negative_pressure_clamp,
    );
    let extrapolated = if p.stabilization.wall_pressure == WallPressure::Extrapolated {
        extrapolate_wall_pressures(cx, parts, nb, &star.pos, ppe, wall_acceleration)
    } else {
        Vec::new()
    };
    let grads = pressure_gradients(cx, parts, nb, &star.pos, ppe);
    for (i, &grad) in grads.iter().enumerate() {
        let rho = p.density(parts.kind[i]);
        let u_new = star.vel[i] - grad * (dt / rho);
        parts.pos[i] = star.pos[i] + (u_new - star.vel[i]) * dt;
        parts.vel[i] = u_new;
    }
    if p.stabilization.dynamic_stabilization > 0.0 {
        super::dynamic_stabilization::stabilize(
            &mut parts.pos,
            &mut parts.vel,
            &parts.kind,
            nb,
            cx.n_fluid,
            dt,
            p,
        );
    }
    if p.stabilization.shifting > 0.0 {
        shift(cx, parts, nb);
    }
    // Back into the period (a periodic breadth), as the explicit step does for r*.
    cx.per.wrap_all(&mut parts.pos[..cx.n_fluid]);
    extrapolated
}

/// Particle shifting (Lind et al. 2012, J. Comput. Phys. 231, 1499–1523), in MPS form:
/// δr_i = −A d0 |u_i| Δt ∇C_i, ∇C_i = (1/n0) Σ_j (re/r_ij²) r_ij/|r_ij| over the
/// number-density neighbours (walls included, so particles move away from them). It moves
/// particles from crowded towards sparse places and so keeps the spacing even, which the
/// pressure-gradient model needs to be accurate. Free-surface particles are not shifted
/// (their neighbourhood is one-sided; shifting would carry them off the surface).
fn shift<V: Vector>(cx: StepContext<V>, parts: &mut Particles<V>, nb: &NeighborList) {
    let StepContext {
        p,
        k,
        dt,
        n_fluid,
        per,
    } = cx;
    let (re, n0) = (k.number_density.re, k.number_density.n0);
    let a = p.stabilization.shifting * p.d0 * dt;
    let pos = &parts.pos;
    let deltas: Vec<V> = (0..n_fluid)
        .into_par_iter()
        .map(|i| {
            if parts.free_surface[i] {
                return V::ZERO;
            }
            let mut grad = V::ZERO;
            for &j in nb.of(i) {
                let rij = per.delta(pos[j as usize], pos[i]);
                let r = rij.length();
                if r > 0.0 && r < re {
                    grad += rij * (re / (r * r * r));
                }
            }
            grad * (-a * parts.vel[i].length()) / n0
        })
        .collect();
    for (i, d) in deltas.into_iter().enumerate() {
        parts.pos[i] += d;
    }
}

/// p_i from the solution where i is an unknown; 0 on the free surface (the Dirichlet
/// condition) and at dummy walls.
fn set_pressures(pressure: &mut [f64], ppe: &PpeSystem, negative_pressure_clamp: bool) {
    for (i, pi_out) in pressure.iter_mut().enumerate() {
        let row = ppe.unknown[i];
        let mut pi = if row != NONE {
            ppe.x[row as usize]
        } else {
            // Free surface (its Dirichlet value) or dummy wall.
            ppe.surface_pressure.get(i).copied().unwrap_or(0.0)
        };
        if negative_pressure_clamp && pi < 0.0 {
            pi = 0.0;
        }
        *pi_out = pi;
    }
}

/// The pressure gradient model (12) at each fluid particle, at r*.
fn pressure_gradients<V: Vector>(
    cx: StepContext<V>,
    parts: &Particles<V>,
    nb: &NeighborList,
    pos: &[V],
    ppe: &PpeSystem,
) -> Vec<V> {
    let (k, per) = (cx.k, cx.per);
    let (kind, pressure) = (&parts.kind, &parts.pressure);
    let re_g2 = k.gradient.re * k.gradient.re;
    let p_hat = |i: usize| min_neighbour_pressure(i, kind, pressure, nb, (pos, per), ppe, re_g2);
    match cx.p.stabilization.gradient {
        Gradient::MinNeighbour => (0..cx.n_fluid)
            .into_par_iter()
            .map(|i| operators::gradient(i, nb.of(i), pos, per, pressure, p_hat(i), &k.gradient))
            .collect(),
        // Khayyer & Gotoh's (2008) corrected gradient:
        // (D/n0) Σ_j (p_i + p_j − p̂_i − p̂_j) r_ij/|r_ij|² w, antisymmetric in i and j.
        Gradient::Cmps => {
            // p − p̂ of every particle in the pressure solve (fluid and pressure walls).
            let excess: Vec<f64> = (0..parts.len())
                .into_par_iter()
                .map(|i| {
                    if ppe.in_pressure(kind, i) {
                        pressure[i] - p_hat(i)
                    } else {
                        pressure[i]
                    }
                })
                .collect();
            (0..cx.n_fluid)
                .into_par_iter()
                .map(|i| {
                    operators::gradient(i, nb.of(i), pos, per, &excess, -excess[i], &k.gradient)
                })
                .collect()
        }
        Gradient::MinDynamic(r) | Gradient::CorrectedMinDynamic(r) => {
            let model = if matches!(cx.p.stabilization.gradient, Gradient::MinDynamic(_)) {
                operators::min_dynamic_gradient
            } else {
                operators::corrected_min_dynamic_gradient
            };
            let repulsion = r.factor;
            let spp = r.space_potential_particles;
            (0..cx.n_fluid)
                .into_par_iter()
                .map(|i| {
                    let rho_g = cx.p.gravity * cx.p.density(kind[i]);
                    let in_grad = |j: usize| ppe.in_pressure(kind, j);
                    // Only at the free surface: an inside particle a little short of
                    // n0 would get a p = 0 neighbour against its depth's pressure.
                    let extra = if spp && parts.free_surface[i] {
                        space_potential_particle(i, nb.of(i), pos, per, &k.number_density)
                    } else {
                        None
                    };
                    model(
                        i,
                        nb.of(i),
                        pos,
                        per,
                        pressure,
                        rho_g,
                        repulsion,
                        &k.gradient,
                        in_grad,
                        extra,
                    )
                })
                .collect()
        }
        Gradient::Plain => (0..cx.n_fluid)
            .into_par_iter()
            .map(|i| operators::gradient(i, nb.of(i), pos, per, pressure, pressure[i], &k.gradient))
            .collect(),
        Gradient::Corrected => (0..cx.n_fluid)
            .into_par_iter()
            .map(|i| {
                let in_grad = |j: usize| ppe.in_pressure(kind, j);
                operators::corrected_gradient(i, nb.of(i), pos, per, pressure, &k.gradient, in_grad)
            })
            .collect(),
    }
}

/// The space potential particle of particle i (Tsuruta, Khayyer & Gotoh 2015, as OpenMPS
/// places it): where i's number density n_i falls short of n0, a virtual particle at
/// p = 0 whose kernel weight is the shortfall, w(r_s) = n0 − n_i, i.e.
/// r_s = re/(n0 − n_i + 1), on the side away from the centroid of i's number-density
/// neighbours (into the void). None where n_i ≥ n0 or the neighbourhood has no side.
fn space_potential_particle<V: Vector>(
    i: usize,
    neighbors: &[u32],
    pos: &[V],
    per: Periodicity,
    k: &crate::kernel::LatticeConstants,
) -> Option<(V, f64)> {
    let (mut n, mut centroid) = (0.0, V::ZERO);
    for &j in neighbors {
        let rij = per.delta(pos[j as usize], pos[i]);
        let w = crate::kernel::weight(rij.length(), k.re);
        if w > 0.0 {
            n += w;
            centroid += rij * w;
        }
    }
    let shortfall = k.n0 - n;
    if shortfall <= 0.0 || centroid.length_squared() == 0.0 {
        return None;
    }
    let r = k.re / (shortfall + 1.0);
    Some((pos[i] - centroid.normalize() * r, 0.0))
}

/// p̂_i = min over the gradient neighbourhood in the pressure solve, i included.
fn min_neighbour_pressure<V: Vector>(
    i: usize,
    kind: &[super::Kind],
    pressure: &[f64],
    nb: &NeighborList,
    (pos, per): (&[V], Periodicity),
    ppe: &PpeSystem,
    re_g2: f64,
) -> f64 {
    nb.of(i)
        .iter()
        .map(|&j| j as usize)
        .filter(|&j| {
            ppe.in_pressure(kind, j) && per.delta(pos[j], pos[i]).length_squared() <= re_g2
        })
        .map(|j| pressure[j])
        .fold(pressure[i], f64::min)
}

/// The pressure walls' pressures for the gradient from the fluid around them (Adami, Hu &
/// Adams 2012, J. Comput. Phys. 231, 7057–7075):
/// p_w = Σ_f (p_f + ρ_f (g − a_w)·(r_w − r_f)) w / Σ_f w over the fluid neighbours within
/// the gradient radius, a_w the wall's acceleration (a moving body's; zero for fixed
/// walls), not below zero where the fluid's negative pressures are clamped. The solved wall
/// pressures need not carry the horizontal pressure gradient of the fluid above them.
/// Returns the walls extrapolated (those with fluid within the radius), ascending.
fn extrapolate_wall_pressures<V: Vector>(
    cx: StepContext<V>,
    parts: &mut Particles<V>,
    nb: &NeighborList,
    pos: &[V],
    ppe: &PpeSystem,
    wall_acceleration: &[V],
) -> Vec<usize> {
    let StepContext { p, k, per, .. } = cx;
    let re = k.gradient.re;
    let (kind, pressure) = (&parts.kind, &parts.pressure);
    let walls: Vec<(usize, bool, f64)> = (0..parts.len())
        .filter(|&i| kind[i] == super::Kind::Wall && ppe.in_pressure(kind, i))
        .map(|w| {
            let (mut num, mut den) = (0.0, 0.0);
            let g = match wall_acceleration.get(w) {
                Some(&a) => p.gravity - a,
                None => p.gravity,
            };
            for &j in nb.of(w) {
                let j = j as usize;
                if !kind[j].is_fluid() {
                    continue;
                }
                let rwj = per.delta(pos[j], pos[w]);
                let wt = crate::kernel::weight(rwj.length(), re);
                num += (pressure[j] - p.density(kind[j]) * g.dot(rwj)) * wt;
                den += wt;
            }
            (
                w,
                den > 0.0,
                if den > 0.0 && p.stabilization.negative_pressure_clamp {
                    (num / den).max(0.0)
                } else if den > 0.0 {
                    // Negative pressures allowed in the fluid are allowed here too: in a
                    // closed box the pressure's level floats, and a wall held at zero
                    // beside fluid far below it would fling the fluid off.
                    num / den
                } else {
                    pressure[w]
                },
            )
        })
        .collect();
    let mut extrapolated = Vec::new();
    for (w, from_fluid, pw) in walls {
        parts.pressure[w] = pw;
        if from_fluid {
            extrapolated.push(w);
        }
    }
    extrapolated
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::reference_search;
    use crate::kernel::{LatticeConstants, weight};
    use glam::DVec2;

    /// The top row of a lattice block: its space potential particle sits straight above
    /// it, where the kernel weight is the number density it lacks; a particle inside the
    /// block (n = n0) gets none.
    #[test]
    fn a_surface_particle_gets_its_missing_number_density_above_it() {
        let d0 = 0.01;
        let k = LatticeConstants::square_lattice(d0, 2.1 * d0);
        let pos: Vec<DVec2> = (0..15)
            .flat_map(|j| (0..15).map(move |i| DVec2::new(i as f64 * d0, j as f64 * d0)))
            .collect();
        let nb = reference_search(&pos, 2.1 * d0);
        let (top, inside) = (14 * 15 + 7, 7 * 15 + 7);
        assert_eq!(
            space_potential_particle(inside, nb.of(inside), &pos, Periodicity::NONE, &k),
            None
        );
        let (x, p) =
            space_potential_particle(top, nb.of(top), &pos, Periodicity::NONE, &k).unwrap();
        assert_eq!(p, 0.0);
        let r = x - pos[top];
        assert!(r.x.abs() < 1e-12 && r.y > 0.0, "{r}");
        let n: f64 = nb
            .of(top)
            .iter()
            .map(|&j| weight((pos[j as usize] - pos[top]).length(), k.re))
            .sum();
        assert!((weight(r.y, k.re) - (k.n0 - n)).abs() < 1e-9);
    }
}
