//! The solver's parameters and initial state, built from a checked scenario.

use super::*;
use crate::solver::{
    BodyMotion, BodySpec, BodyState, FreeMotion, Gate, Kind, NO_GATE, Params, Particles,
    Stabilization, State,
};
use glam::DVec2;

/// A scenario ready to run.
pub struct Setup {
    /// The scenario's name (its `name` field), for the run header.
    pub name: String,
    /// The tank's inner width and height (m): the domain the consumers draw.
    pub tank: DVec2,
    pub params: Params,
    pub state: State,
    pub probes: Vec<Probe>,
    /// The wall pressure probes, with the index of the body each sits on.
    pub pressure_probes: Vec<PressureProbe>,
    pub output_interval: f64,
    pub end_time: f64,
}

impl Scenario {
    /// The solver's parameters.
    pub fn params(&self) -> Params {
        let ph = &self.physics;
        // The bodies' box, with room above the side walls for splashes before a particle
        // counts as lost: as high as a particle at the speed limit can rise from the walls'
        // top (v²/2g), so that a splash is lost only by breaking `limits.max_speed`, never
        // by flying high.
        let [lo, mut hi] = self.body_domain();
        let g = DVec2::from(ph.gravity).length();
        if g > 0.0 {
            hi.y =
                hi.y.max(self.tank.height + self.limits.max_speed.powi(2) / (2.0 * g));
        }
        Params {
            d0: ph.d0,
            gravity: DVec2::from(ph.gravity),
            viscosity: ph.viscosity,
            density_liquid: ph.density_liquid,
            density_solid: ph.density_solid,
            re_number_density: ph.re_number_density,
            re_gradient: ph.re_gradient,
            re_viscous: ph.re_viscous,
            re_ppe_laplacian: ph.re_ppe_laplacian,
            surface_beta: ph.surface_beta,
            courant: self.time.courant,
            max_dt: self.time.max_dt,
            min_dt: self.time.min_dt,
            max_speed: self.limits.max_speed,
            stabilization: Stabilization {
                negative_pressure_clamp: self.stabilization.negative_pressure_clamp,
                source_relaxation: self.stabilization.source_relaxation,
                compressibility: self.stabilization.compressibility,
                ppe_density: self.stabilization.ppe_density,
                collision_distance: self.stabilization.collision_distance,
                collision_restitution: self.stabilization.collision_restitution,
                pressure_gradient: self.stabilization.pressure_gradient,
                shifting: self.stabilization.shifting,
                divergence_source: self.stabilization.divergence_source,
                wall_pressure: self.stabilization.wall_pressure,
                free_surface_pressure: self.stabilization.free_surface_pressure,
                pressure_repulsion: self.stabilization.pressure_repulsion,
                dynamic_stabilization: self.stabilization.dynamic_stabilization,
                space_potential_particles: self.stabilization.space_potential_particles,
            },
            ppe_tolerance: self.ppe.tolerance,
            ppe_max_iterations: self.ppe.max_iterations,
            ppe_preconditioner: self.ppe.preconditioner,
            domain: [lo, hi],
            bodies: self.body_specs(),
            reorder_every: crate::solver::REORDER_EVERY,
        }
    }

    /// Where a body's blocks must stay: the tank, its walls and half the tank's height
    /// above it (the particles' domain reaches higher, for splashes).
    pub fn body_domain(&self) -> [DVec2; 2] {
        let layers = self.tank.wall_layers as f64 * self.physics.d0;
        [
            DVec2::new(-layers, -layers),
            DVec2::new(
                self.tank.width + layers,
                self.tank.height + 0.5 * self.tank.height,
            ),
        ]
    }

    /// Particles on the centres of the d0 cells of the rectangle.
    fn lattice(d0: f64, x: [f64; 2], y: [f64; 2]) -> impl Iterator<Item = DVec2> {
        let nx = ((x[1] - x[0]) / d0).round() as i64;
        let ny = ((y[1] - y[0]) / d0).round() as i64;
        (0..ny).flat_map(move |j| {
            (0..nx).map(move |i| {
                DVec2::new(x[0] + (i as f64 + 0.5) * d0, y[0] + (j as f64 + 0.5) * d0)
            })
        })
    }

    /// Builds the initial state: fluid blocks first, then the tank walls, wall blocks,
    /// gates and bodies.
    pub fn setup(&self) -> Setup {
        let (parts, gates) = self.particles();
        Setup {
            name: self.name.clone(),
            tank: DVec2::new(self.tank.width, self.tank.height),
            params: self.params(),
            state: State {
                time: self.time.start,
                step: 0,
                particles: parts,
                gates,
                bodies: vec![BodyState::default(); self.bodies.len() + self.gates.len()],
            },
            probes: self.probes.clone(),
            pressure_probes: self.pressure_probes.clone(),
            output_interval: self.output.interval,
            end_time: self.time.end,
        }
    }

    /// The bodies as the solver sees them: the `[[bodies]]`, then each of the `[[gates]]`
    /// as a body that stands still and leaves at its `open_at`.
    fn body_specs(&self) -> Vec<BodySpec> {
        let gates = self.gates.iter().enumerate().map(|(g, gb)| BodySpec {
            name: format!("gates[{g}]"),
            centre: DVec2::new(0.5 * (gb.x[0] + gb.x[1]), 0.5 * (gb.y[0] + gb.y[1])),
            motion: BodyMotion::Prescribed {
                table: vec![[gb.open_at, 0.0, 0.0]],
                rotation: Vec::new(),
            },
            leave_at: Some(gb.open_at),
        });
        self.bodies
            .iter()
            .map(|b| BodySpec {
                name: b.name.clone(),
                centre: b
                    .pivot
                    .or(b.centre_of_mass)
                    .map_or_else(|| b.centroid(), DVec2::from),
                motion: match (&b.motion, &b.rotation, b.free) {
                    (Some(_), _, _) | (None, Some(_), _) => BodyMotion::Prescribed {
                        table: b
                            .motion
                            .clone()
                            .unwrap_or_else(|| vec![[self.time.start, 0.0, 0.0]]),
                        rotation: b
                            .rotation
                            .iter()
                            .flatten()
                            .map(|r| [r[0], r[1].to_radians()])
                            .collect(),
                    },
                    (None, None, dof) => BodyMotion::Free {
                        dof: dof.unwrap_or(FreeMotion::Heave),
                        mass: b.mass.unwrap_or(0.0),
                        moment_of_inertia: b.moment_of_inertia.unwrap_or(0.0),
                        release_at: b.release_at,
                        fictitious_mass: b.fictitious_mass.unwrap_or(0.0),
                    },
                },
                leave_at: b.leave_at,
            })
            .chain(gates)
            .collect()
    }

    /// The initial particles and gates.
    pub(super) fn particles(&self) -> (Particles, Vec<Gate>) {
        let d0 = self.physics.d0;
        let mut parts = Particles::default();
        for b in &self.blocks {
            let sites: Vec<DVec2> = Self::lattice(d0, b.x, b.y).collect();
            let mut kinds = vec![
                match b.phase {
                    BlockPhase::Solid => Kind::Solid,
                    _ => Kind::Liquid,
                };
                sites.len()
            ];
            if let Some(it) = &b.interface {
                let upper = match b.phase {
                    BlockPhase::Solid => Kind::Liquid,
                    _ => Kind::Solid,
                };
                for (k, p) in kinds.iter_mut().zip(&sites) {
                    let boundary = if it.displaced { it.y } else { it.height(p.x) };
                    if p.y > boundary {
                        *k = upper;
                    }
                }
            }
            if b.phase == BlockPhase::Mixture {
                // Exactly round(f N) solid sites, chosen by a seeded Fisher–Yates shuffle.
                let n_solid =
                    (b.solid_fraction.unwrap_or(0.0) * sites.len() as f64).round() as usize;
                let mut order: Vec<usize> = (0..sites.len()).collect();
                let mut rng = SplitMix64(b.seed.unwrap_or(0));
                for i in (1..order.len()).rev() {
                    let j = (rng.next() % (i as u64 + 1)) as usize;
                    order.swap(i, j);
                }
                for &i in &order[..n_solid] {
                    kinds[i] = Kind::Solid;
                }
            }
            let displace = |p: DVec2| match &b.interface {
                Some(it) if it.displaced => p + it.interface_displacement(p),
                _ => p,
            };
            for (p, k) in sites.into_iter().zip(kinds) {
                parts.push(displace(p), k, NO_GATE);
            }
        }
        let (w, h) = (self.tank.width, self.tank.height);
        let t = self.tank.wall_layers as f64 * d0;
        for (x, y) in [
            ([-t, 0.0], [-t, h]),
            ([w, w + t], [-t, h]),
            ([0.0, w], [-t, 0.0]),
        ] {
            for p in Self::lattice(d0, x, y) {
                parts.push(p, Kind::Wall, NO_GATE);
            }
        }
        for wb in &self.walls {
            for p in Self::lattice(d0, wb.x, wb.y) {
                parts.push(p, Kind::Wall, NO_GATE);
            }
        }
        // Gates are bodies that stand still and leave at their `open_at` (after the
        // `[[bodies]]` in the solver's list).
        let gates = Vec::new();
        for (g, gb) in self.gates.iter().enumerate() {
            for p in Self::lattice(d0, gb.x, gb.y) {
                parts.push(p, Kind::Wall, NO_GATE);
                *parts.body.last_mut().unwrap() = (self.bodies.len() + g) as u32;
            }
        }
        for (k, body) in self.bodies.iter().enumerate() {
            for b in &body.blocks {
                for p in Self::lattice(d0, b.x, b.y) {
                    parts.push(p, Kind::Wall, NO_GATE);
                    *parts.body.last_mut().unwrap() = k as u32;
                }
            }
        }
        if !self.bodies.is_empty() || !self.gates.is_empty() {
            crate::solver::bodies::exposed_faces(&mut parts, d0);
        }
        (parts, gates)
    }
}

/// Steele, Lea & Flood's SplitMix64: small, fast and the same on every platform.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}
