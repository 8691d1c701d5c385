//! How large a scenario is: its particles, its memory, and the dimensions it is in.

use crate::linalg::{AUTO_ENVELOPE_PROFILE, Preconditioner};
use crate::scenario::*;

impl Scenario {
    /// How many particles the setup makes, counted without making them.
    pub fn particle_count(&self) -> f64 {
        let d0 = self.physics.d0;
        let along = |r: [f64; 2]| ((r[1] - r[0]) / d0).round();
        let three = self.dimensions == 3;
        let cells = |x: [f64; 2], y: [f64; 2], z: [f64; 2]| {
            along(x) * along(y) * if three { along(z) } else { 1.0 }
        };
        let dim = self.dimensions as usize;
        let tank: f64 = self
            .tank_walls(dim)
            .into_iter()
            .map(|(x, y, z)| cells(x, y, z))
            .sum();
        let z = |r: Option<[f64; 2]>| self.z_range(r);
        tank + self
            .blocks
            .iter()
            .map(|b| cells(b.x, b.y, z(b.z)))
            .sum::<f64>()
            + self
                .walls
                .iter()
                .map(|b| cells(b.x, b.y, z(b.z)))
                .sum::<f64>()
            + self
                .gates
                .iter()
                .map(|b| cells(b.x, b.y, z(b.z)))
                .sum::<f64>()
            + self
                .bodies
                .iter()
                .flat_map(|b| &b.blocks)
                .map(|b| cells(b.x, b.y, z(b.z)))
                .sum::<f64>()
    }

    /// `dimensions` is 2 or 3; a 3-D tank has a breadth, a 2-D one and its blocks have no z;
    /// a cosine interface is the same at every z, and a body moves in x and y and turns
    /// about z.
    pub(super) fn validate_dimensions(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let zs = self
            .blocks
            .iter()
            .map(|b| b.z)
            .enumerate()
            .map(|(i, z)| (format!("blocks[{i}].z"), z))
            .chain(
                (self.walls.iter().map(|b| b.z).enumerate())
                    .map(|(i, z)| (format!("walls[{i}].z"), z)),
            )
            .chain(
                (self.gates.iter().map(|b| b.z).enumerate())
                    .map(|(i, z)| (format!("gates[{i}].z"), z)),
            )
            .chain(self.bodies.iter().enumerate().flat_map(|(i, body)| {
                (body.blocks.iter().enumerate())
                    .map(move |(k, b)| (format!("bodies[{i}].blocks[{k}].z"), b.z))
            }));
        match self.dimensions {
            2 => {
                if let Some(b) = self.tank.breadth {
                    return Err(bad(
                        "tank.breadth",
                        format!("{b} m: a breadth is for a 3-D tank (set dimensions = 3)"),
                    ));
                }
                if self.tank.periodic_breadth {
                    return Err(bad(
                        "tank.periodic_breadth",
                        "a periodic breadth is for a 3-D tank (set dimensions = 3 and tank.breadth)"
                            .into(),
                    ));
                }
                if let Some((field, _)) = zs.into_iter().find(|(_, z)| z.is_some()) {
                    return Err(bad(
                        &field,
                        "a z range is for a 3-D scenario (set dimensions = 3)".into(),
                    ));
                }
                if let Some(i) = self.probes.iter().position(|p| p.z.is_some()) {
                    return Err(bad(
                        &format!("probes[{i}].z"),
                        "a z is for a 3-D scenario (set dimensions = 3)".into(),
                    ));
                }
                if let Some(i) = self.pressure_probes.iter().position(|p| p.z.is_some()) {
                    return Err(bad(
                        &format!("pressure_probes[{i}].z"),
                        "a z is for a 3-D scenario (set dimensions = 3)".into(),
                    ));
                }
                Ok(())
            }
            3 => {
                let b = self.tank.breadth.ok_or_else(|| {
                    bad(
                        "tank.breadth",
                        "a 3-D tank (dimensions = 3) needs its breadth along z (m)".into(),
                    )
                })?;
                Self::positive(file, "tank.breadth", b)?;
                if self.tank.periodic_breadth {
                    self.check_periodic_breadth(file, b)?;
                }
                for (field, z) in zs {
                    if let Some(z) = z {
                        self.check_range(file, &field, "z", z, b)?;
                    }
                }
                Ok(())
            }
            d => Err(bad("dimensions", format!("must be 2 or 3, got {d}"))),
        }
    }

    /// A periodic breadth holds a whole number of particle columns (so that the lattice
    /// closes on itself across z = 0) and is more than twice the largest radius (so that
    /// only a neighbour's nearest image is within reach of any particle).
    pub(super) fn check_periodic_breadth(&self, file: &str, b: f64) -> Result<(), ScenarioError> {
        let ph = &self.physics;
        if ph.d0.is_nan() || ph.d0 <= 0.0 {
            return Ok(()); // `physics.d0` gets its own error
        }
        let columns = b / ph.d0;
        if (columns - columns.round()).abs() > 1e-6 {
            return Err(Self::invalid(
                file,
                "tank.breadth",
                format!(
                    "{b} m is {columns:.3} d0: a periodic breadth must be a whole number of particles (d0 = {} m)",
                    ph.d0
                ),
            ));
        }
        let largest_re = ph.largest_re();
        let needed = (2.0 * largest_re).floor() + 1.0;
        if columns.round() < needed {
            return Err(Self::invalid(
                file,
                "tank.breadth",
                format!(
                    "{b} m is {} d0: a periodic breadth must exceed twice the largest radius ({largest_re} d0), so at least {needed} d0 = {} m",
                    columns.round(),
                    needed * ph.d0
                ),
            ));
        }
        Ok(())
    }

    /// The memory a run of this scenario needs (bytes), estimated from its particle count:
    /// 3 KiB per particle (measured on the paper's case: 2.9 KiB per particle between 5 k
    /// and 18 k particles, peak resident size of `run`), and for the envelope Cholesky
    /// preconditioner its factor, 8 bytes times the envelope (twice the tank's height in
    /// particles) per particle. `auto` takes that factor only while Σ b² stays under its
    /// crossover per matrix entry, so its envelope is at most √(crossover × entries per
    /// row) wide (entries per row about π re² + 1 for the PPE's Laplacian radius).
    ///
    /// In 3-D a particle has about four times the neighbours (the radius's sphere against
    /// its circle), and 5 KiB per particle is measured there (3.8 KiB at 88 768 particles,
    /// 5.6 with the program's own 10 MB at 11 096: `hydrostatic-3d` at `--refine 2` and 1,
    /// peak resident size of `run`, 2026-12-18); the envelope of unknowns numbered column by
    /// column spans a whole layer of columns, twice the height times the width in particles.
    pub fn memory_estimate(&self) -> f64 {
        let n = self.particle_count();
        let d0 = self.physics.d0;
        let (per_particle, width) = if self.dimensions == 3 {
            (
                5.0 * 1024.0,
                2.0 * self.tank.height / d0 * (self.tank.width / d0),
            )
        } else {
            (3.0 * 1024.0, 2.0 * self.tank.height / d0)
        };
        let re = self.physics.re_ppe_laplacian;
        let entries = if self.dimensions == 3 {
            4.0 / 3.0 * std::f64::consts::PI * re * re * re + 1.0
        } else {
            std::f64::consts::PI * re * re + 1.0
        };
        let auto_width = (AUTO_ENVELOPE_PROFILE * entries).sqrt();
        let envelope = match self.ppe.preconditioner {
            Preconditioner::EnvelopeCholesky => 8.0 * width,
            Preconditioner::Auto => 8.0 * width.min(auto_width),
            _ => 0.0,
        };
        n * (per_particle + envelope)
    }

    /// A case too large for this machine is refused before anything is allocated (an
    /// allocation that fails aborts the process). `SEDIMENT_MPS_MEMORY_CHECK=off` skips it.
    pub(super) fn validate_size(&self, file: &str) -> Result<(), ScenarioError> {
        if std::env::var("SEDIMENT_MPS_MEMORY_CHECK").is_ok_and(|v| v == "off") {
            return Ok(());
        }
        let Some(available) = available_memory() else {
            return Ok(());
        };
        let need = self.memory_estimate();
        if need <= available {
            return Ok(());
        }
        let gib = |b: f64| b / (1024.0 * 1024.0 * 1024.0);
        Err(Self::invalid(
            file,
            "physics.d0",
            format!(
                "d0 = {} m makes about {:.3e} particles, which need about {:.1} GiB; this machine has {:.1} GiB available. Choose a larger d0 or a smaller tank, or set SEDIMENT_MPS_MEMORY_CHECK=off to try anyway",
                self.physics.d0,
                self.particle_count(),
                gib(need),
                gib(available)
            ),
        ))
    }
}
