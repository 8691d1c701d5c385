//! The interphase drag between solid and liquid particles, where the scenario gives the
//! solid phase its grains ([`crate::grains`]); the paper's model has none.
//!
//! A solid particle i and a liquid neighbour j within the number-density radius exchange
//! the pair force K_ij (u_j − u_i), K_ij = (ρ_i / τ_i) w_ij / Σ_l w_il over i's liquid
//! neighbours l, so that i against still liquid relaxes at 1/τ_i
//! ([`Grains::relaxation_time`]) and the force on j is the opposite of that on i: the
//! momentum is kept. Fine grains relax far within one step (τ ≈ 0.1 ms for 30 µm silt),
//! so the drag is implicit (backward Euler over every pair at once):
//! (M + Δt L) u_{k+1} = M u, L the pairs' weighted graph Laplacian; symmetric and positive
//! definite, solved by PCG. It is the step's last stage: the pressure's correction makes
//! the slip each step, (1 − ρ_l/ρ_s) g Δt against hydrostatic buoyancy, and the drag then
//! relaxes it, so a parcel's steady slip after the stage is g (1 − ρ_l/ρ_s) τ = w_s0 for
//! any Δt/τ. Positions move with the velocity change (r += Δt δu), so that the step's
//! displacement is Δt u_{k+1}, as in the correction.

use super::{Kind, Particles, StepContext};
use crate::geometry::NeighborList;
use crate::grains::Grains;
use crate::kernel::weight;
use crate::linalg::{PcgError, PcgReport, PcgSettings, Preconditioner, solve_pcg};
use crate::space::Vector;
use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;

/// The drag's PCG stops at this relative residual of the velocity change.
const TOLERANCE: f64 = 1e-10;
const MAX_ITERATIONS: usize = 500;

/// Applies the drag of `grains` (class k's at index k, [`Particles::grain_class`]) to the
/// fluid particles' velocities and positions. `nb` are
/// the neighbours at r* (within the number-density radius at least); the weights are
/// taken at the corrected positions. Returns the largest PCG report of the components.
pub(super) fn apply<V: Vector>(
    cx: StepContext<V>,
    grains: &[&Grains],
    parts: &mut Particles<V>,
    nb: &NeighborList,
) -> Result<PcgReport, PcgError> {
    let StepContext {
        p,
        k,
        dt,
        n_fluid,
        per,
    } = cx;
    let re = k.number_density.re;
    let kind = &parts.kind[..n_fluid];
    let pos = &parts.pos;
    let ratio = p.density_solid / p.density_liquid;
    let g = p.gravity.length();
    // a_i = ρ_i / (τ_i Σ_l w_il) for a solid with liquid neighbours, 0 otherwise.
    let coeff: Vec<f64> = (0..n_fluid)
        .into_par_iter()
        .map(|i| {
            if kind[i] != Kind::Solid {
                return 0.0;
            }
            let total: f64 = nb
                .of(i)
                .iter()
                .map(|&j| j as usize)
                .filter(|&j| j < n_fluid && kind[j] == Kind::Liquid)
                .map(|j| weight(per.delta(pos[j], pos[i]).length(), re))
                .sum();
            if total > 0.0 {
                let class = parts.grain_class.get(i).copied().unwrap_or(0) as usize;
                let tau = grains[class].relaxation_time(parts.concentration[i], ratio, g);
                p.density_solid / (tau * total)
            } else {
                0.0
            }
        })
        .collect();
    // A particle's drag partners and each pair's K Δt.
    let coeff = &coeff;
    let partners = |i: usize| {
        let ci = coeff[i];
        nb.of(i).iter().filter_map(move |&j| {
            let j = j as usize;
            if j >= n_fluid || j == i {
                return None;
            }
            // A pair is one solid and one liquid; its coefficient is the solid's.
            let a = match (kind[i], kind[j]) {
                (Kind::Solid, Kind::Liquid) => ci,
                (Kind::Liquid, Kind::Solid) => coeff[j],
                _ => return None,
            };
            let w = weight(per.delta(pos[j], pos[i]).length(), re);
            (a > 0.0 && w > 0.0).then_some((j, a * w * dt))
        })
    };
    // Each fluid particle's partners, found once: the rows are the particles with one at
    // least, in index order.
    let pairs: Vec<Vec<(usize, f64)>> = (0..n_fluid)
        .into_par_iter()
        .map(|i| partners(i).collect())
        .collect();
    let mut row = vec![u32::MAX; n_fluid];
    let mut members = Vec::new();
    for (i, r) in row.iter_mut().enumerate() {
        if !pairs[i].is_empty() {
            *r = members.len() as u32;
            members.push(i);
        }
    }
    if members.is_empty() {
        return Ok(PcgReport::default());
    }
    // (M + Δt L) in CSR, columns ascending (the neighbour lists are not sorted).
    let rows: Vec<Vec<(usize, f64)>> = members
        .par_iter()
        .map(|&i| {
            let mut entries: Vec<(usize, f64)> = Vec::with_capacity(pairs[i].len() + 1);
            let mut diagonal = p.density(kind[i]);
            for &(j, kdt) in &pairs[i] {
                diagonal += kdt;
                entries.push((row[j] as usize, -kdt));
            }
            entries.push((row[i] as usize, diagonal));
            entries.sort_unstable_by_key(|e| e.0);
            entries
        })
        .collect();
    let n = members.len();
    let mut offsets = Vec::with_capacity(n + 1);
    let (mut cols, mut vals) = (Vec::new(), Vec::new());
    offsets.push(0);
    for r in &rows {
        for &(c, v) in r {
            cols.push(c);
            vals.push(v);
        }
        offsets.push(cols.len());
    }
    let a = CsrMatrix::try_from_csr_data(n, n, offsets, cols, vals)
        .expect("the drag matrix's rows are sorted and in range");
    // Solve for the change δu: (M + Δt L) δu = −Δt L u, one component at a time.
    let settings = PcgSettings {
        tolerance: TOLERANCE,
        max_iterations: MAX_ITERATIONS,
        preconditioner: Preconditioner::IncompleteCholesky,
    };
    let vel = &parts.vel;
    let mut change = vec![V::ZERO; n];
    let mut report = PcgReport::default();
    for axis in 0..V::DIM {
        let b: Vec<f64> = rows
            .par_iter()
            .zip(&members)
            .map(|(entries, &i)| {
                // −Δt (L u)_i = Σ_j K_ij Δt (u_j − u_i): the off-diagonal entries are −K Δt.
                let ui = vel[i].axis(axis);
                entries
                    .iter()
                    .filter(|e| e.0 != row[i] as usize)
                    .map(|&(c, v)| -v * (vel[members[c]].axis(axis) - ui))
                    .sum()
            })
            .collect();
        let mut x = vec![0.0; n];
        let r = solve_pcg(&a, &b, &mut x, &settings)?;
        if r.iterations > report.iterations {
            report = r;
        }
        for (c, xv) in change.iter_mut().zip(&x) {
            c.set_axis(axis, *xv);
        }
    }
    for (r, &i) in members.iter().enumerate() {
        parts.vel[i] += change[r];
        parts.pos[i] += change[r] * dt;
    }
    per.wrap_all(&mut parts.pos[..n_fluid]);
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::CellList;
    use crate::kernel::KernelSet;
    use crate::scenario::Scenario;
    use crate::solver::{NO_GATE, Params};
    use crate::space::Periodicity;
    use glam::DVec2;

    fn params() -> Params {
        let text = "name = \"t\"\n[physics]\nd0 = 0.01\n[sediment]\ngrain_diameter = 1e-4\n\
                    [tank]\nwidth = 0.2\nheight = 0.2\n[[blocks]]\nphase = \"liquid\"\n\
                    x = [0.0, 0.2]\ny = [0.0, 0.1]\n";
        Scenario::from_toml(text, "t").unwrap().params()
    }

    /// One solid particle at the centre of a 9 × 9 lattice of liquid.
    fn star() -> Particles {
        let mut parts = Particles::default();
        for i in 0..9 {
            for j in 0..9 {
                let kind = if (i, j) == (4, 4) {
                    Kind::Solid
                } else {
                    Kind::Liquid
                };
                parts.push(DVec2::new(i as f64, j as f64) * 0.01, kind, NO_GATE);
            }
        }
        parts.concentration.iter_mut().for_each(|c| *c = 0.0);
        parts
    }

    fn drag(p: &Params, parts: &mut Particles, dt: f64) -> PcgReport {
        let k = KernelSet::in_dimensions(
            2,
            p.d0,
            [
                p.re_number_density,
                p.re_gradient,
                p.re_viscous,
                p.re_ppe_laplacian,
            ],
        );
        let mut nb = NeighborList::default();
        CellList::default().search(&parts.pos, k.number_density.re, &mut nb);
        let cx = StepContext {
            p,
            k: &k,
            dt,
            n_fluid: parts.len(),
            per: Periodicity::NONE,
        };
        apply(cx, &[p.grains.as_ref().unwrap()], parts, &nb).unwrap()
    }

    /// The solid's partners: its liquid neighbours' weights w_j.
    fn weights(parts: &Particles, p: &Params) -> Vec<(usize, f64)> {
        let s = 40;
        let re = p.re_number_density * p.d0;
        (0..parts.len())
            .filter(|&j| j != s)
            .map(|j| (j, weight((parts.pos[j] - parts.pos[s]).length(), re)))
            .filter(|e| e.1 > 0.0)
            .collect()
    }

    /// The star graph (one solid, its liquid neighbours not coupled to each other) has a
    /// closed-form backward-Euler step: with the liquid at rest,
    /// u_s' = ρ_s u_s / (ρ_s + Σ_j Δt K_j ρ_l / (ρ_l + Δt K_j)) and
    /// u_j' = Δt K_j u_s' / (ρ_l + Δt K_j). The stage matches it to 1e-9 at Δt/τ from 0.1
    /// to 100 (no step is too long), and keeps the momentum to 1e-12.
    #[test]
    fn one_parcel_matches_the_closed_form_step_at_any_step_length() {
        let p = params();
        let g = p.grains.unwrap();
        let s_ratio = p.density_solid / p.density_liquid;
        let tau = g.relaxation_time(0.0, s_ratio, 9.81);
        for ratio in [0.1, 1.0, 10.0, 100.0] {
            let dt = ratio * tau;
            let mut parts = star();
            let u0 = DVec2::new(0.02, -0.1);
            parts.vel[40] = u0;
            let w = weights(&parts, &p);
            let total: f64 = w.iter().map(|e| e.1).sum();
            let (rs, rl) = (p.density_solid, p.density_liquid);
            let kdt: Vec<f64> = w.iter().map(|e| rs / tau * e.1 / total * dt).collect();
            let us = u0 * rs / (rs + kdt.iter().map(|k| k * rl / (rl + k)).sum::<f64>());
            drag(&p, &mut parts, dt);
            assert!(
                (parts.vel[40] - us).length() < 1e-9 * u0.length(),
                "Δt/τ = {ratio}: {:?} vs {us:?}",
                parts.vel[40]
            );
            for ((j, _), k) in w.iter().zip(&kdt) {
                let uj = us * (k / (rl + k));
                assert!((parts.vel[*j] - uj).length() < 1e-9 * u0.length());
            }
            let momentum: DVec2 = (0..parts.len())
                .map(|i| parts.vel[i] * p.density(parts.kind[i]))
                .sum();
            assert!((momentum - u0 * rs).length() < 1e-12 * rs * u0.length());
            // Positions moved by Δt times the velocity change.
            assert!((parts.pos[40] - DVec2::new(0.04, 0.04) - us * dt + u0 * dt).length() < 1e-15);
        }
    }

    /// The slip the pressure makes each step against hydrostatic buoyancy,
    /// (1 − ρ_l/ρ_s) g Δt, relaxed by the stage, settles at the grains' w_s0 relative to
    /// the liquid partners' weighted mean, for any Δt/τ (the liquid held at rest between
    /// steps, as a hydrostatic reservoir holds it, and every particle put back in its place). Exact in the closed form above; the
    /// test allows 1e-9 of w_s0 after 2 000 steps.
    #[test]
    fn a_parcel_settles_at_the_grains_velocity_relative_to_its_liquid() {
        let p = params();
        let g = p.grains.unwrap();
        let ws = g.settling_velocity;
        let s = p.density_solid / p.density_liquid;
        let tau = g.relaxation_time(0.0, s, 9.81);
        for ratio in [0.05, 1.0, 30.0] {
            let dt = ratio * tau;
            let mut parts = star();
            let w = weights(&parts, &p);
            let total: f64 = w.iter().map(|e| e.1).sum();
            let mut slip = 0.0;
            let start = parts.pos.clone();
            for _ in 0..2000 {
                parts.pos.copy_from_slice(&start);
                for (i, v) in parts.vel.iter_mut().enumerate() {
                    if i != 40 {
                        *v = DVec2::ZERO;
                    }
                }
                parts.vel[40].y -= (1.0 - 1.0 / s) * 9.81 * dt;
                drag(&p, &mut parts, dt);
                let mean: DVec2 = w.iter().map(|&(j, wj)| parts.vel[j] * (wj / total)).sum();
                slip = -(parts.vel[40] - mean).y;
            }
            assert!(
                (slip - ws).abs() < 1e-9 * ws,
                "Δt/τ = {ratio}: {slip} vs {ws}"
            );
        }
    }
}
