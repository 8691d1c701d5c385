//! The solver's parameters and initial state, built from a checked scenario.

use super::*;
use crate::kernel::Packing;
use crate::solver::{
    BodyMotion, BodySpec, BodyState, FreeMotion, Gate, Kind, NO_GATE, Params, Particles,
    Stabilization, State,
};
use crate::space::Vector;
use glam::DVec2;

/// A scenario ready to run, in 2-D (`Setup`) or 3-D (`Setup<DVec3>`).
pub struct Setup<V: Vector = DVec2> {
    /// The scenario's name (its `name` field), for the run header.
    pub name: String,
    /// The tank's inner width and height (and breadth, in 3-D) (m): the domain the
    /// consumers draw.
    pub tank: V,
    pub params: Params<V>,
    pub state: State<V>,
    pub probes: Vec<Probe>,
    /// The wall pressure probes, with the index of the body each sits on.
    pub pressure_probes: Vec<PressureProbe>,
    pub output_interval: f64,
    pub end_time: f64,
}

impl Scenario {
    /// The solver's parameters in 2-D.
    pub fn params(&self) -> Params {
        self.params_in()
    }

    /// The solver's parameters in `V`'s dimensions.
    pub fn params_in<V: Vector>(&self) -> Params<V> {
        let ph = &self.physics;
        // The bodies' box, with room above the side walls for splashes before a particle
        // counts as lost: as high as a particle at the speed limit can rise from the walls'
        // top (v²/2g), so that a splash is lost only by breaking `limits.max_speed`, never
        // by flying high.
        let [lo, mut hi] = self.body_domain_in::<V>();
        let gravity = V::from_axes(|k| ph.gravity.get(k).copied().unwrap_or(0.0));
        let g = gravity.length();
        if g > 0.0 {
            let top = hi
                .y()
                .max(self.tank.height + self.limits.max_speed.powi(2) / (2.0 * g));
            hi.set_axis(1, top);
        }
        Params {
            d0: ph.d0,
            gravity,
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
                gradient: self.stabilization.gradient().expect(
                    "a validated scenario: its checks refuse a repulsion on a gradient without one",
                ),
                shifting: self.stabilization.shifting,
                divergence_source: self.stabilization.divergence_source,
                wall_pressure: self.stabilization.wall_pressure,
                free_surface_pressure: self.stabilization.free_surface_pressure,
                dynamic_stabilization: self.stabilization.dynamic_stabilization,
                projection: self.stabilization.projection,
                constraint_weight: self.stabilization.constraint_weight,
                packing: self.stabilization.packing,
                pressure_courant: self.stabilization.pressure_courant,
            },
            ppe_tolerance: self.ppe.tolerance,
            ppe_max_iterations: self.ppe.max_iterations,
            ppe_preconditioner: self.ppe.preconditioner,
            domain: [lo, hi],
            bodies: self.body_specs(),
            reorder_every: crate::solver::REORDER_EVERY,
            periodic_z: self.tank.periodic_breadth,
            grains: self.sediment.as_ref().map(|s| s.grains(ph)),
            grain_classes: self
                .sediment
                .as_ref()
                .map_or_else(Vec::new, |s| s.grain_classes(ph)),
        }
    }

    /// Where a body's blocks must stay: the tank, its walls and half the tank's height
    /// above it (the particles' domain reaches higher, for splashes).
    pub fn body_domain(&self) -> [DVec2; 2] {
        self.body_domain_in()
    }

    /// [`Scenario::body_domain`] in `V`'s dimensions: in 3-D from the walls' outside
    /// along z too.
    pub fn body_domain_in<V: Vector>(&self) -> [V; 2] {
        let layers = self.tank.wall_layers as f64 * self.physics.d0;
        let breadth = self.tank.breadth.unwrap_or(0.0);
        // A periodic breadth has no walls along z: the domain is the period.
        let z_walls = if self.tank.periodic_breadth {
            0.0
        } else {
            layers
        };
        let hi = [
            self.tank.width + layers,
            self.tank.height + 0.5 * self.tank.height,
            breadth + z_walls,
        ];
        let lo = [-layers, -layers, -z_walls];
        [V::from_axes(|k| lo[k]), V::from_axes(|k| hi[k])]
    }

    /// The middle of a body's blocks' z ranges (3-D).
    pub(super) fn body_mid_z(&self, b: &BodyBlock) -> f64 {
        let (lo, hi) = b
            .blocks
            .iter()
            .map(|w| self.z_range(w.z))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), z| {
                (lo.min(z[0]), hi.max(z[1]))
            });
        if lo.is_finite() { 0.5 * (lo + hi) } else { 0.0 }
    }

    /// The block's z range in 3-D: as written, or the tank's whole breadth.
    pub fn z_range(&self, z: Option<[f64; 2]>) -> [f64; 2] {
        z.unwrap_or([0.0, self.tank.breadth.unwrap_or(0.0)])
    }

    /// The sites of the scenario's packing in the rectangle `x` × `y` (the box in 3-D):
    /// the square lattice's from its lower corner, the triangular lattice's where its one
    /// lattice, anchored at the origin, falls inside (x0 ≤ x < x1, y0 ≤ y < y1), so that
    /// the blocks and walls that tile the tank continue one another's rows.
    fn sites<V: Vector>(&self, x: [f64; 2], y: [f64; 2], z: [f64; 2]) -> Vec<V> {
        let d0 = self.physics.d0;
        match self.stabilization.packing {
            Packing::Square => Self::lattice(d0, x, y, z),
            Packing::Hexagonal => {
                let packing = Packing::Hexagonal;
                let a = packing.spacing(d0);
                let dy = packing.row_spacing(d0);
                let rows = ((y[0] / dy - 0.5).floor() as i64 - 1)..=((y[1] / dy).ceil() as i64 + 1);
                let mut out = Vec::new();
                for j in rows {
                    let cols = ((x[0] / a).floor() as i64 - 2)..=((x[1] / a).ceil() as i64 + 1);
                    for i in cols {
                        let s = packing.site(d0, i, j, 0);
                        if s[0] >= x[0] && s[0] < x[1] && s[1] >= y[0] && s[1] < y[1] {
                            out.push(V::from_axes(|k| s[k]));
                        }
                    }
                }
                out
            }
        }
    }

    /// Particles on the centres of the d0 cells of the rectangle `x` × `y` (the box
    /// `x` × `y` × `z` in 3-D): x fastest, then y, then z.
    fn lattice<V: Vector>(d0: f64, x: [f64; 2], y: [f64; 2], z: [f64; 2]) -> Vec<V> {
        let count = |r: [f64; 2]| ((r[1] - r[0]) / d0).round() as i64;
        let (nx, ny) = (count(x), count(y));
        let nz = if V::DIM == 3 { count(z) } else { 1 };
        let mut out = Vec::with_capacity((nx * ny * nz).max(0) as usize);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let at = [
                        x[0] + (i as f64 + 0.5) * d0,
                        y[0] + (j as f64 + 0.5) * d0,
                        z[0] + (k as f64 + 0.5) * d0,
                    ];
                    out.push(V::from_axes(|a| at[a]));
                }
            }
        }
        out
    }

    /// Builds the initial state of a 2-D scenario: fluid blocks first, then the tank
    /// walls, wall blocks, gates and bodies.
    pub fn setup(&self) -> Setup {
        self.setup_in()
    }

    /// Builds the initial state in `V`'s dimensions, which must be the scenario's
    /// `dimensions` (the commands check that first and say so).
    pub fn setup_in<V: Vector>(&self) -> Setup<V> {
        assert_eq!(
            V::DIM as u32,
            self.dimensions,
            "scenario `{}` is {}-D; set up in {} dimensions",
            self.name,
            self.dimensions,
            V::DIM
        );
        let (parts, gates) = self.particles_in::<V>();
        let tank = [
            self.tank.width,
            self.tank.height,
            self.tank.breadth.unwrap_or(0.0),
        ];
        Setup {
            name: self.name.clone(),
            tank: V::from_axes(|k| tank[k]),
            params: self.params_in(),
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
    fn body_specs<V: Vector>(&self) -> Vec<BodySpec<V>> {
        let gates = self.gates.iter().enumerate().map(|(g, gb)| BodySpec {
            name: format!("gates[{g}]"),
            centre: {
                let z = self.z_range(gb.z);
                let c = [
                    0.5 * (gb.x[0] + gb.x[1]),
                    0.5 * (gb.y[0] + gb.y[1]),
                    0.5 * (z[0] + z[1]),
                ];
                V::from_axes(|k| c[k])
            },
            motion: BodyMotion::Prescribed {
                table: vec![[gb.open_at, 0.0, 0.0]],
                rotation: Vec::new(),
                axis: [0.0, 0.0, 1.0],
            },
            leave_at: Some(gb.open_at),
        });
        self.bodies
            .iter()
            .map(|b| BodySpec {
                name: b.name.clone(),
                centre: {
                    // The pivot or the centre of mass as given; where it has no z (or
                    // is not given), the middle of the blocks' z ranges.
                    let given = b.pivot.as_ref().or(b.centre_of_mass.as_ref());
                    let c = given.map_or_else(|| b.centroid(), |p| DVec2::new(p[0], p[1]));
                    let z = given
                        .and_then(|p| p.get(2).copied())
                        .unwrap_or_else(|| self.body_mid_z(b));
                    V::from_axes(|k| if k < 2 { c[k] } else { z })
                },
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
                        axis: b.unit_axis(),
                    },
                    (None, None, dof) => BodyMotion::Free {
                        dof: dof.unwrap_or(FreeMotion::Heave),
                        mass: b.mass.unwrap_or(0.0),
                        moment_of_inertia: b.moment_of_inertia.unwrap_or(0.0),
                        principal_moments: b.principal_moments.unwrap_or_default(),
                        release_at: b.release_at,
                        fictitious_mass: b.fictitious_mass.unwrap_or(0.0),
                    },
                },
                leave_at: b.leave_at,
            })
            .chain(gates)
            .collect()
    }

    /// Each site's grain class among a block's sites of `kinds`: exactly round(f N) of its
    /// N solid sites in each class of fraction f (the main grains the rest), chosen by a
    /// seeded shuffle of the solids apart from the one that picks them; 0 for the others.
    fn grain_classes_of(&self, kinds: &[Kind], seed: u64) -> Vec<u8> {
        let mut classes = vec![0u8; kinds.len()];
        let Some(sed) = self.sediment.as_ref().filter(|s| !s.classes.is_empty()) else {
            return classes;
        };
        let mut solids: Vec<usize> = (0..kinds.len())
            .filter(|&i| kinds[i] == Kind::Solid)
            .collect();
        // Another stream than the mixture's solid sites': the classes are not the sites'
        // order again.
        let mut rng = SplitMix64(seed ^ 0x6772_6169_6e5f_636c);
        for i in (1..solids.len()).rev() {
            let j = (rng.next() % (i as u64 + 1)) as usize;
            solids.swap(i, j);
        }
        let n = solids.len() as f64;
        let mut at = 0;
        for (k, c) in sed.classes.iter().enumerate() {
            let count = ((c.fraction * n).round() as usize).min(solids.len() - at);
            for &i in &solids[at..at + count] {
                classes[i] = (k + 1) as u8;
            }
            at += count;
        }
        classes
    }

    /// The initial particles and gates in 2-D.
    pub(super) fn particles(&self) -> (Particles, Vec<Gate>) {
        self.particles_in()
    }

    /// The initial particles and gates in `V`'s dimensions.
    pub(super) fn particles_in<V: Vector>(&self) -> (Particles<V>, Vec<Gate>) {
        let d0 = self.physics.d0;
        let mut parts = Particles::<V>::default();
        for b in &self.blocks {
            let sites: Vec<V> = self.sites(b.x, b.y, self.z_range(b.z));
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
                    let boundary = if it.displaced { it.y } else { it.height(p.x()) };
                    if p.y() > boundary {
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
            // A cosine interface varies along x only: in 3-D it is the same at every z.
            let displace = |p: V| match &b.interface {
                Some(it) if it.displaced => {
                    let d = it.interface_displacement(DVec2::new(p.x(), p.y()));
                    p + V::from_axes(|k| if k < 2 { d[k] } else { 0.0 })
                }
                _ => p,
            };
            let classes = self.grain_classes_of(&kinds, b.seed.unwrap_or(0));
            for ((p, k), c) in sites.into_iter().zip(kinds).zip(classes) {
                parts.push(displace(p), k, NO_GATE);
                *parts.grain_class.last_mut().unwrap() = c;
            }
        }
        for (x, y, z) in self.tank_walls(V::DIM) {
            for p in self.sites::<V>(x, y, z) {
                parts.push(p, Kind::Wall, NO_GATE);
            }
        }
        for wb in &self.walls {
            for p in self.sites::<V>(wb.x, wb.y, self.z_range(wb.z)) {
                parts.push(p, Kind::Wall, NO_GATE);
            }
        }
        // Gates are bodies that stand still and leave at their `open_at` (after the
        // `[[bodies]]` in the solver's list).
        let gates = Vec::new();
        for (g, gb) in self.gates.iter().enumerate() {
            for p in self.sites::<V>(gb.x, gb.y, self.z_range(gb.z)) {
                parts.push(p, Kind::Wall, NO_GATE);
                *parts.body.last_mut().unwrap() = (self.bodies.len() + g) as u32;
            }
        }
        for (k, body) in self.bodies.iter().enumerate() {
            for b in &body.blocks {
                for p in self.sites::<V>(b.x, b.y, self.z_range(b.z)) {
                    parts.push(p, Kind::Wall, NO_GATE);
                    *parts.body.last_mut().unwrap() = k as u32;
                }
            }
        }
        if !self.bodies.is_empty() || !self.gates.is_empty() {
            let per = self.params_in::<V>().periodicity();
            crate::solver::bodies::exposed_faces(&mut parts, d0, per, self.stabilization.packing);
        }
        (parts, gates)
    }
}

impl Scenario {
    /// The tank's wall blocks (x, y, z ranges), `wall_layers` thick: in 2-D the two side
    /// walls, full height, and the bottom between them; in 3-D the side walls and the
    /// bottom across the whole breadth and the end walls (front and back) between them.
    pub(super) fn tank_walls(&self, dim: usize) -> Vec<([f64; 2], [f64; 2], [f64; 2])> {
        let (w, h) = (self.tank.width, self.tank.height);
        let t = self.tank.wall_layers as f64 * self.physics.d0;
        if dim == 3 && self.tank.periodic_breadth {
            // The period has no front and back walls; the others span it exactly, so that
            // their lattice is the same across z = 0 and z = breadth.
            let all = [0.0, self.tank.breadth.unwrap_or(0.0)];
            vec![
                ([-t, 0.0], [-t, h], all),
                ([w, w + t], [-t, h], all),
                ([0.0, w], [-t, 0.0], all),
            ]
        } else if dim == 3 {
            let b = self.tank.breadth.unwrap_or(0.0);
            let all = [-t, b + t];
            vec![
                ([-t, 0.0], [-t, h], all),
                ([w, w + t], [-t, h], all),
                ([0.0, w], [-t, 0.0], all),
                ([0.0, w], [0.0, h], [-t, 0.0]),
                ([0.0, w], [0.0, h], [b, b + t]),
            ]
        } else {
            let none = [0.0, 0.0];
            vec![
                ([-t, 0.0], [-t, h], none),
                ([w, w + t], [-t, h], none),
                ([0.0, w], [-t, 0.0], none),
            ]
        }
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
