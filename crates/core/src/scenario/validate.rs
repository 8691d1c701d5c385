//! The checks a scenario must pass before it runs.

use super::*;
use crate::linalg::{AUTO_ENVELOPE_PROFILE, Preconditioner};
use crate::solver::{FreeMotion, Kind, PressureGradient};
use glam::DVec2;

impl Scenario {
    /// Checks what the types cannot: signs, ranges, geometry.
    pub fn validate(&self, file: &str) -> Result<(), ScenarioError> {
        self.validate_dimensions(file)?;
        self.validate_physics(file)?;
        self.validate_sediment(file)?;
        self.validate_time(file)?;
        self.validate_solver_settings(file)?;
        self.validate_tank(file)?;
        Self::positive(file, "output.interval", self.output.interval)?;
        self.validate_geometry(file)?;
        self.validate_bodies(file)?;
        self.validate_probes(file)?;
        // After the size check: it places the particles to find the walls.
        self.validate_size(file)?;
        self.validate_pressure_probes(file)
    }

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
    fn validate_dimensions(&self, file: &str) -> Result<(), ScenarioError> {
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
    fn check_periodic_breadth(&self, file: &str, b: f64) -> Result<(), ScenarioError> {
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
    fn validate_size(&self, file: &str) -> Result<(), ScenarioError> {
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

    /// The error for `field` of scenario `file`.
    pub(super) fn invalid(file: &str, field: &str, problem: String) -> ScenarioError {
        ScenarioError::Invalid {
            file: file.to_string(),
            field: field.to_string(),
            problem,
        }
    }

    /// `v` must be a finite number above zero.
    fn positive(file: &str, field: &str, v: f64) -> Result<(), ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Self::invalid(
                file,
                field,
                format!("must be a positive number, got {v}"),
            ))
        }
    }

    /// `[physics]`: d0, densities, viscosity, gravity, the influence radii and β.
    fn validate_physics(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let positive = |field: &str, v: f64| Self::positive(file, field, v);
        let ph = &self.physics;
        positive("physics.d0", ph.d0)?;
        positive("physics.density_liquid", ph.density_liquid)?;
        positive("physics.density_solid", ph.density_solid)?;
        if !(ph.viscosity.is_finite() && ph.viscosity >= 0.0) {
            return Err(bad(
                "physics.viscosity",
                format!("must be zero or positive, got {}", ph.viscosity),
            ));
        }
        if !ph.gravity.iter().all(|g| g.is_finite()) {
            return Err(bad("physics.gravity", "must be two finite numbers".into()));
        }
        for (field, re) in [
            ("physics.re_number_density", ph.re_number_density),
            ("physics.re_gradient", ph.re_gradient),
            ("physics.re_viscous", ph.re_viscous),
            ("physics.re_ppe_laplacian", ph.re_ppe_laplacian),
        ] {
            if !(re.is_finite() && re > 1.0 && re < 10.0) {
                return Err(bad(
                    field,
                    format!("must lie between 1 and 10 (in multiples of d0), got {re}"),
                ));
            }
        }
        if !(ph.surface_beta > 0.0 && ph.surface_beta < 1.0) {
            return Err(bad(
                "physics.surface_beta",
                format!("must lie in (0, 1), got {}", ph.surface_beta),
            ));
        }
        Ok(())
    }

    /// `[sediment]`: a grain smaller than d0 in a viscous liquid lighter than it.
    fn validate_sediment(&self, file: &str) -> Result<(), ScenarioError> {
        let Some(sed) = &self.sediment else {
            return Ok(());
        };
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let ph = &self.physics;
        let d = sed.grain_diameter;
        if !(d.is_finite() && d > 0.0 && d < ph.d0) {
            return Err(bad(
                "sediment.grain_diameter",
                format!(
                    "must be positive and smaller than physics.d0 = {} m (a solid particle is a parcel of many grains), got {d}",
                    ph.d0
                ),
            ));
        }
        if ph.density_solid <= ph.density_liquid {
            return Err(bad(
                "physics.density_solid",
                format!(
                    "must exceed physics.density_liquid ({}) for grains to settle, got {}",
                    ph.density_liquid, ph.density_solid
                ),
            ));
        }
        if ph.gravity[0].hypot(ph.gravity[1]) <= 0.0 {
            return Err(bad(
                "physics.gravity",
                "grains need gravity to settle".into(),
            ));
        }
        if sed.settling_velocity.is_none() && ph.viscosity <= 0.0 {
            return Err(bad(
                "physics.viscosity",
                "must be positive for a settling law (or give sediment.settling_velocity)".into(),
            ));
        }
        if let Some(w) = sed.settling_velocity {
            Self::positive(file, "sediment.settling_velocity", w)?;
        }
        if let Some(n) = sed.hindrance_exponent
            && !(n.is_finite() && (2.0..=6.0).contains(&n))
        {
            return Err(bad(
                "sediment.hindrance_exponent",
                format!("must lie in [2, 6] (Richardson & Zaki: 2.39–4.65), got {n}"),
            ));
        }
        Ok(())
    }

    /// `[time]`: the run's interval and the time-step rule's settings.
    fn validate_time(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let positive = |field: &str, v: f64| Self::positive(file, field, v);
        let t = &self.time;
        if !t.start.is_finite() {
            return Err(bad("time.start", "must be a finite number".into()));
        }
        if !(t.end.is_finite() && t.end > t.start) {
            return Err(bad(
                "time.end",
                format!("must be later than time.start = {}, got {}", t.start, t.end),
            ));
        }
        positive("time.courant", t.courant)?;
        positive("time.max_dt", t.max_dt)?;
        positive("time.min_dt", t.min_dt)?;
        if t.min_dt > t.max_dt {
            return Err(bad(
                "time.min_dt",
                format!("must not exceed time.max_dt = {}", t.max_dt),
            ));
        }
        Ok(())
    }

    /// `[stabilization]`, `[ppe]` and `[limits]`.
    fn validate_solver_settings(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let st = &self.stabilization;
        if !(st.source_relaxation > 0.0 && st.source_relaxation <= 1.0) {
            return Err(bad(
                "stabilization.source_relaxation",
                format!("must lie in (0, 1], got {}", st.source_relaxation),
            ));
        }
        if !(st.compressibility.is_finite() && st.compressibility >= 0.0) {
            return Err(bad(
                "stabilization.compressibility",
                format!("must be zero or positive, got {}", st.compressibility),
            ));
        }
        if !(st.collision_distance >= 0.0 && st.collision_distance < 1.0) {
            return Err(bad(
                "stabilization.collision_distance",
                format!("must lie in [0, 1) d0, got {}", st.collision_distance),
            ));
        }
        if !(st.shifting.is_finite() && (0.0..=10.0).contains(&st.shifting)) {
            return Err(bad(
                "stabilization.shifting",
                format!("must lie in [0, 10] (0 = off), got {}", st.shifting),
            ));
        }
        if !(st.pressure_repulsion.is_finite() && (0.0..=10.0).contains(&st.pressure_repulsion)) {
            return Err(bad(
                "stabilization.pressure_repulsion",
                format!(
                    "must lie in [0, 10] (1 = the full p̂ repulsion), got {}",
                    st.pressure_repulsion
                ),
            ));
        }
        if !(st.dynamic_stabilization.is_finite() && (0.0..1.0).contains(&st.dynamic_stabilization))
        {
            return Err(bad(
                "stabilization.dynamic_stabilization",
                format!(
                    "is the pair distance in d0 below which Dynamic Stabilization pushes particles apart, in [0, 1) (0 = off), got {}",
                    st.dynamic_stabilization
                ),
            ));
        }
        let dynamic = matches!(
            st.pressure_gradient,
            PressureGradient::MinDynamic | PressureGradient::CorrectedMinDynamic
        );
        if st.space_potential_particles && !dynamic {
            return Err(bad(
                "stabilization.space_potential_particles",
                "enters the gradient of pressure_gradient = \"min-dynamic\" or \"corrected-min-dynamic\" only; remove it or choose one of those".to_string(),
            ));
        }
        if st.pressure_repulsion != 1.0 && !dynamic {
            return Err(bad(
                "stabilization.pressure_repulsion",
                format!(
                    "scales the repulsion of pressure_gradient = \"min-dynamic\" or \"corrected-min-dynamic\" only, not of \"{}\"; remove it or choose one of those",
                    toml::Value::try_from(st.pressure_gradient)
                        .ok()
                        .and_then(|v| v.as_str().map(str::to_owned))
                        .unwrap_or_default()
                ),
            ));
        }
        if !(0.0..=1.0).contains(&st.divergence_source) {
            return Err(bad(
                "stabilization.divergence_source",
                format!("must lie in [0, 1], got {}", st.divergence_source),
            ));
        }
        if !(0.0..=1.0).contains(&st.collision_restitution) {
            return Err(bad(
                "stabilization.collision_restitution",
                format!("must lie in [0, 1], got {}", st.collision_restitution),
            ));
        }
        if !(self.ppe.tolerance > 0.0 && self.ppe.tolerance < 1.0) {
            return Err(bad(
                "ppe.tolerance",
                format!("must lie in (0, 1), got {}", self.ppe.tolerance),
            ));
        }
        if self.ppe.max_iterations == 0 {
            return Err(bad("ppe.max_iterations", "must be at least 1".into()));
        }
        Self::positive(file, "limits.max_speed", self.limits.max_speed)
    }

    /// `[tank]`: its size, and walls thicker than the largest influence radius.
    fn validate_tank(&self, file: &str) -> Result<(), ScenarioError> {
        let positive = |field: &str, v: f64| Self::positive(file, field, v);
        positive("tank.width", self.tank.width)?;
        positive("tank.height", self.tank.height)?;
        let ph = &self.physics;
        let largest_re = ph.largest_re();
        if (self.tank.wall_layers as f64) < largest_re {
            return Err(Self::invalid(
                file,
                "tank.wall_layers",
                format!(
                    "{} layers are thinner than the largest influence radius {largest_re} d0; the wall must be thicker",
                    self.tank.wall_layers
                ),
            ));
        }
        // The pressure walls reach floor(re_gradient) layers into the wall; each needs the
        // layers within its number-density radius behind it, or its n* is cut short by the
        // wall's outer side, the free-surface test (24) takes it for the free surface and
        // p = 0 is imposed inside the wall (measured: the closed Rayleigh–Taylor box with
        // 4 d0 radii in 4 layers lost a particle through its lid's corner at 0.11 s).
        // Whole layers within a radius (in d0; a radius of exactly k d0 reaches layer k).
        let layers_within = |re: f64| (re + 1e-9).floor() as u32;
        let (pressure_layers, behind) = (
            layers_within(ph.re_gradient),
            layers_within(ph.re_number_density),
        );
        let needed = pressure_layers + behind;
        if self.tank.wall_layers < needed {
            return Err(Self::invalid(
                file,
                "tank.wall_layers",
                format!(
                    "{} layers are too few for re_gradient = {} and re_number_density = {} d0: the wall's pressure walls reach {pressure_layers} layers deep and each needs {behind} more behind it for its number density, so at least {needed} layers (set tank.wall_layers = {needed})",
                    self.tank.wall_layers, ph.re_gradient, ph.re_number_density,
                ),
            ));
        }
        Ok(())
    }

    /// Geometry: every block inside the tank, on the d0 lattice, and no two overlapping.
    /// An interface must lie inside its block, with a positive wavelength, in a block of
    /// one phase.
    fn check_interface(
        file: &str,
        field: &str,
        b: &FluidBlock,
        it: &Interface,
        d0: f64,
    ) -> Result<(), ScenarioError> {
        let bad = |what: &str, problem: String| {
            Self::invalid(file, &format!("{field}.interface.{what}"), problem)
        };
        if b.phase == BlockPhase::Mixture {
            return Err(Self::invalid(
                file,
                &format!("{field}.interface"),
                "an interface is for liquid or solid blocks, not mixtures".into(),
            ));
        }
        if !(it.wavelength.is_finite() && it.wavelength > 0.0) {
            return Err(bad(
                "wavelength",
                format!("must be positive, got {}", it.wavelength),
            ));
        }
        if !(it.amplitude.is_finite() && it.amplitude >= 0.0) {
            return Err(bad(
                "amplitude",
                format!("must be zero or positive, got {}", it.amplitude),
            ));
        }
        if !(it.y - it.amplitude > b.y[0] && it.y + it.amplitude < b.y[1]) {
            return Err(bad(
                "y",
                format!(
                    "the interface {} ± {} m must lie inside the block's y range [{}, {}]",
                    it.y, it.amplitude, b.y[0], b.y[1]
                ),
            ));
        }
        if it.displaced {
            let rows = (it.y - b.y[0]) / d0;
            if (rows - rows.round()).abs() > 1e-6 {
                return Err(bad(
                    "y",
                    format!(
                        "a displaced interface lies between two rows of particles: {} m is not a whole number of d0 = {d0} m above the block's bottom {} m",
                        it.y, b.y[0]
                    ),
                ));
            }
            if it.amplitude > 0.5 * d0 {
                return Err(bad(
                    "amplitude",
                    format!(
                        "a displaced interface moves particles by at most d0/2 = {} m, got {} (use displaced = false for larger amplitudes)",
                        0.5 * d0,
                        it.amplitude
                    ),
                ));
            }
        }
        Ok(())
    }

    fn validate_geometry(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        // (field, x, y, z) of every block.
        type Block = (String, [f64; 2], [f64; 2], [f64; 2]);
        let mut rects: Vec<Block> = Vec::new();
        for (i, b) in self.blocks.iter().enumerate() {
            let field = format!("blocks[{i}]");
            self.check_rect(file, &field, b.x, b.y)?;
            match b.phase {
                BlockPhase::Mixture => {
                    let f = b.solid_fraction.ok_or_else(|| {
                        bad(
                            &format!("{field}.solid_fraction"),
                            "a mixture block needs a solid_fraction".into(),
                        )
                    })?;
                    if !(0.0..=1.0).contains(&f) {
                        return Err(bad(
                            &format!("{field}.solid_fraction"),
                            format!("must lie in [0, 1], got {f}"),
                        ));
                    }
                }
                _ => {
                    if b.solid_fraction.is_some() || b.seed.is_some() {
                        return Err(bad(
                            &format!("{field}.solid_fraction"),
                            "solid_fraction and seed are for mixture blocks only".into(),
                        ));
                    }
                }
            }
            if let Some(it) = &b.interface {
                Self::check_interface(file, &field, b, it, self.physics.d0)?;
            }
            rects.push((field, b.x, b.y, self.z_range(b.z)));
        }
        for (i, w) in self.walls.iter().enumerate() {
            let field = format!("walls[{i}]");
            self.check_rect(file, &field, w.x, w.y)?;
            rects.push((field, w.x, w.y, self.z_range(w.z)));
        }
        for (i, g) in self.gates.iter().enumerate() {
            let field = format!("gates[{i}]");
            self.check_rect(file, &field, g.x, g.y)?;
            if !g.open_at.is_finite() {
                return Err(bad(
                    &format!("{field}.open_at"),
                    "must be a finite time".into(),
                ));
            }
            rects.push((field, g.x, g.y, self.z_range(g.z)));
        }
        for (i, body) in self.bodies.iter().enumerate() {
            if body.blocks.is_empty() {
                return Err(bad(
                    &format!("bodies[{i}].blocks"),
                    "a body needs at least one block of wall particles".into(),
                ));
            }
            for (k, b) in body.blocks.iter().enumerate() {
                let field = format!("bodies[{i}].blocks[{k}]");
                self.check_rect(file, &field, b.x, b.y)?;
                rects.push((field, b.x, b.y, self.z_range(b.z)));
            }
        }
        let eps = 1e-9 * self.physics.d0;
        for a in 0..rects.len() {
            for b in a + 1..rects.len() {
                let (ra, rb) = (&rects[a], &rects[b]);
                let overlap = ra.1[0] < rb.1[1] - eps
                    && rb.1[0] < ra.1[1] - eps
                    && ra.2[0] < rb.2[1] - eps
                    && rb.2[0] < ra.2[1] - eps
                    && (self.dimensions == 2
                        || (ra.3[0] < rb.3[1] - eps && rb.3[0] < ra.3[1] - eps));
                if overlap {
                    return Err(bad(&rb.0, format!("overlaps {}", ra.0)));
                }
            }
        }
        Ok(())
    }

    /// A block's rectangle `x` × `y`: ordered, inside the tank, and a whole number of d0
    /// along each axis.
    fn check_rect(
        &self,
        file: &str,
        field: &str,
        x: [f64; 2],
        y: [f64; 2],
    ) -> Result<(), ScenarioError> {
        for (axis, r, hi) in [("x", x, self.tank.width), ("y", y, self.tank.height)] {
            self.check_range(file, &format!("{field}.{axis}"), axis, r, hi)?;
        }
        Ok(())
    }

    /// One axis of a block: `r` = [min, max] ordered, inside 0 to `hi`, and a whole
    /// number of d0 long.
    fn check_range(
        &self,
        file: &str,
        f: &str,
        axis: &str,
        r: [f64; 2],
        hi: f64,
    ) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let d0 = self.physics.d0;
        if !(r[0].is_finite() && r[1].is_finite() && r[1] > r[0]) {
            return Err(bad(
                f,
                format!(
                    "must be [min, max] with min < max, got [{}, {}]",
                    r[0], r[1]
                ),
            ));
        }
        let tol = 1e-9 * hi.max(1.0);
        if r[0] < -tol || r[1] > hi + tol {
            return Err(bad(
                f,
                format!(
                    "[{}, {}] lies outside the tank (0 to {hi} m along {axis})",
                    r[0], r[1]
                ),
            ));
        }
        let cells = (r[1] - r[0]) / d0;
        if (cells - cells.round()).abs() > 1e-6 {
            return Err(bad(
                f,
                format!(
                    "its length {} m is not a whole number of particle sizes d0 = {d0} m",
                    r[1] - r[0]
                ),
            ));
        }
        Ok(())
    }

    /// A table of rows [t, …] (a body's `motion` or `rotation`): non-empty, finite, times
    /// increasing; `columns` names the rows' form for the message.
    fn check_time_rows<const N: usize>(
        file: &str,
        field: &str,
        rows: &[[f64; N]],
        columns: &str,
    ) -> Result<(), ScenarioError> {
        if rows.is_empty() {
            return Err(Self::invalid(
                file,
                field,
                format!("the table is empty: give rows {columns}"),
            ));
        }
        for (r, row) in rows.iter().enumerate() {
            if !row.iter().all(|v| v.is_finite()) {
                return Err(Self::invalid(
                    file,
                    field,
                    format!("row {r} {row:?} is not finite"),
                ));
            }
            if r > 0 && row[0] <= rows[r - 1][0] {
                return Err(Self::invalid(
                    file,
                    field,
                    format!(
                        "times must increase: row {r} has t = {} s after t = {} s in row {}",
                        row[0],
                        rows[r - 1][0],
                        r - 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Where a moving body's block corner `x` lies more than half a particle into one of
    /// the tank's fixed walls, the problem in words; `None` where it does not (a corner can
    /// graze the wall's outline, a door that lifts as it turns: its particles, half a
    /// particle inside it, stay out).
    fn tank_wall_holding(&self, x: DVec2) -> Option<String> {
        let tol = 0.5 * self.physics.d0;
        let side = if x.x < -tol {
            "left"
        } else if x.x > self.tank.width + tol {
            "right"
        } else if x.y < -tol {
            "bottom"
        } else {
            return None;
        };
        Some(format!(
            "in the tank's {side} wall (the tank's inside is x 0 to {} m, y from 0 m): a moving body must not sweep into the fixed walls (by more than half a particle)",
            self.tank.width
        ))
    }

    /// A body's `rotation` table and `pivot`: both or neither; rows finite with increasing
    /// times, the angle zero at the start, and the turned blocks out of the tank's fixed
    /// walls and inside the particles' domain at every row of either table and at 16
    /// points between (a corner sweeps an arc, which can leave the domain between two rows
    /// that keep it inside).
    // Over 100 lines because the two corner checks each spell out a full error message
    // (the corner, where it went and why); the logic itself is one sampled sweep.
    fn validate_rotation(
        &self,
        file: &str,
        i: usize,
        body: &BodyBlock,
    ) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let field = format!("bodies[{i}]");
        let (rotation, pivot) = match (&body.rotation, body.pivot) {
            (None, None) => return Ok(()),
            (None, Some(_)) => {
                return Err(bad(
                    &format!("{field}.pivot"),
                    "is the point a `rotation` table turns the body about; give the table too"
                        .into(),
                ));
            }
            (Some(_), None) => {
                return Err(bad(
                    &format!("{field}.pivot"),
                    "a `rotation` turns the body about its pivot: give pivot = [x, y] (m)".into(),
                ));
            }
            (Some(r), Some(p)) => (r, DVec2::from(p)),
        };
        let f = format!("{field}.rotation");
        if !pivot.is_finite() {
            return Err(bad(&format!("{field}.pivot"), "must be finite".into()));
        }
        Self::check_time_rows(file, &f, rotation, "[t, angle in degrees]")?;
        let radians: Vec<[f64; 2]> = rotation.iter().map(|r| [r[0], r[1].to_radians()]).collect();
        let angle_at = |t: f64| crate::solver::bodies::interpolate_angle(&radians, t);
        // The start's angle read from the table in its own degrees, as the user wrote it.
        let start = crate::solver::bodies::interpolate_angle(rotation, self.time.start);
        if start != 0.0 {
            return Err(bad(
                &f,
                format!(
                    "the angle at time.start = {} s must be 0 (the blocks are given where the body starts), got {} degrees",
                    self.time.start, start
                ),
            ));
        }
        let motion = body
            .motion
            .clone()
            .unwrap_or_else(|| vec![[self.time.start, 0.0, 0.0]]);
        let mut times: Vec<f64> = motion
            .iter()
            .map(|r| r[0])
            .chain(rotation.iter().map(|r| r[0]))
            .collect();
        times.push(self.time.start);
        times.sort_by(f64::total_cmp);
        times.dedup();
        let [lo, hi] = self.body_domain();
        let tol = 1e-9 * self.physics.d0;
        let mut samples = Vec::new();
        for w in times.windows(2) {
            samples.extend((0..16).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 16.0));
        }
        samples.extend(times.last());
        for t in samples {
            let (d, a) = (crate::solver::bodies::interpolate(&motion, t), angle_at(t));
            for (k, b) in body.blocks.iter().enumerate() {
                for corner in [
                    [b.x[0], b.y[0]],
                    [b.x[1], b.y[0]],
                    [b.x[0], b.y[1]],
                    [b.x[1], b.y[1]],
                ] {
                    let x = crate::solver::bodies::place(DVec2::from(corner), pivot, d, a);
                    if let Some(why) = self.tank_wall_holding(x) {
                        return Err(bad(
                            &f,
                            format!(
                                "at t = {t:.4} s (angle {:.1} degrees) blocks[{k}]'s corner ({}, {}) is at ({:.4}, {:.4}) m, {why}",
                                a.to_degrees(),
                                corner[0],
                                corner[1],
                                x.x,
                                x.y
                            ),
                        ));
                    }
                    if x.x < lo.x - tol || x.x > hi.x + tol || x.y < lo.y - tol || x.y > hi.y + tol
                    {
                        return Err(bad(
                            &f,
                            format!(
                                "at t = {t:.4} s (angle {:.1} degrees) blocks[{k}]'s corner ({}, {}) is at ({:.4}, {:.4}) m, outside the domain bodies must stay in (x {:.4} to {:.4}, y {:.4} to {:.4} m: the tank, its walls and half its height above it)",
                                a.to_degrees(),
                                corner[0],
                                corner[1],
                                x.x,
                                x.y,
                                lo.x,
                                hi.x,
                                lo.y,
                                hi.y
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// `[[bodies]]`: unique names; a prescribed `motion` table (non-empty, finite, times
    /// increasing, zero displacement at the start, every row keeping the body out of the
    /// tank's fixed walls and inside the particles' domain) or a `free` body with its mass
    /// (and moment of inertia).
    fn validate_bodies(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let mut names = std::collections::HashSet::new();
        let [lo, hi] = self.body_domain();
        for (i, body) in self.bodies.iter().enumerate() {
            let field = format!("bodies[{i}]");
            if body.name.trim().is_empty() || !names.insert(body.name.clone()) {
                return Err(bad(
                    &format!("{field}.name"),
                    format!("must be a unique, non-empty name, got {:?}", body.name),
                ));
            }
            if let Some(t) = body.leave_at
                && !t.is_finite()
            {
                return Err(bad(
                    &format!("{field}.leave_at"),
                    "must be a finite time".into(),
                ));
            }
            self.validate_rotation(file, i, body)?;
            let no_motion = vec![[self.time.start, 0.0, 0.0]];
            let motion = match (&body.motion, &body.rotation) {
                (Some(table), _) => Some(table),
                (None, Some(_)) => Some(&no_motion),
                (None, None) => None,
            };
            match (motion, body.free) {
                (Some(_), Some(_)) => {
                    return Err(bad(
                        &field,
                        "give either a prescribed `motion` (or `rotation`) or `free`, not both"
                            .into(),
                    ));
                }
                (None, None) => {
                    return Err(bad(
                        &field,
                        "needs a prescribed `motion` table (or a `rotation`) or `free = \"heave\"` / `\"planar\"`"
                            .into(),
                    ));
                }
                (Some(table), None) => {
                    self.validate_prescribed(file, &field, body, table, [lo, hi])?
                }
                (None, Some(dof)) => self.validate_free(file, &field, body, dof)?,
            }
        }
        Ok(())
    }

    /// `bodies[i]` (`field`) with a prescribed `motion` table (or the still one a
    /// `rotation` alone gives): its rows, the start, and no free-body fields.
    fn validate_prescribed(
        &self,
        file: &str,
        field: &str,
        body: &BodyBlock,
        table: &[[f64; 3]],
        [lo, hi]: [DVec2; 2],
    ) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let f = format!("{field}.motion");
        Self::check_time_rows(file, &f, table, "[t, dx, dy]")?;
        for (r, row) in table.iter().enumerate() {
            // Every row keeps each block inside the domain the particles must
            // stay in (the linear path between rows then does too).
            let d0 = self.physics.d0;
            for (k, b) in body.blocks.iter().enumerate() {
                let (x0, x1) = (b.x[0] + row[1], b.x[1] + row[1]);
                let (y0, y1) = (b.y[0] + row[2], b.y[1] + row[2]);
                let tol = 1e-9 * d0;
                if let Some(why) = [DVec2::new(x0, y0), DVec2::new(x1, y0)]
                    .into_iter()
                    .find_map(|c| self.tank_wall_holding(c))
                {
                    return Err(bad(
                        &f,
                        format!(
                            "row {r} (t = {} s) moves blocks[{k}] to x = [{x0}, {x1}], y = [{y0}, {y1}] m: its corner is {why}",
                            row[0]
                        ),
                    ));
                }
                if x0 < lo.x - tol || x1 > hi.x + tol || y0 < lo.y - tol || y1 > hi.y + tol {
                    return Err(bad(
                        &f,
                        format!(
                            "row {r} (t = {} s) moves blocks[{k}] to x = [{x0}, {x1}], y = [{y0}, {y1}] m, outside the domain bodies must stay in (x {} to {}, y {} to {} m: the tank, its walls and half its height above it)",
                            row[0], lo.x, hi.x, lo.y, hi.y
                        ),
                    ));
                }
            }
        }
        let d: glam::DVec2 = crate::solver::bodies::interpolate(table, self.time.start);
        if d != DVec2::ZERO {
            return Err(bad(
                &f,
                format!(
                    "the displacement at time.start = {} s must be [0, 0] (the blocks are given where the body starts), got [{}, {}]",
                    self.time.start, d.x, d.y
                ),
            ));
        }
        for (what, v) in [
            ("mass", body.mass),
            ("moment_of_inertia", body.moment_of_inertia),
            ("fictitious_mass", body.fictitious_mass),
        ] {
            if v.is_some() {
                return Err(bad(
                    &format!("{field}.{what}"),
                    "is for free bodies; a prescribed body moves as its table says".into(),
                ));
            }
        }
        for (what, given) in [
            ("centre_of_mass", body.centre_of_mass.is_some()),
            ("release_at", body.release_at.is_some()),
        ] {
            if given {
                return Err(bad(&format!("{field}.{what}"), "is for free bodies".into()));
            }
        }
        Ok(())
    }

    /// `bodies[i]` (`field`) free in `dof`: its mass, moment of inertia and the other
    /// free-body fields.
    fn validate_free(
        &self,
        file: &str,
        field: &str,
        body: &BodyBlock,
        dof: FreeMotion,
    ) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let mass = body.mass.ok_or_else(|| {
            bad(
                &format!("{field}.mass"),
                if self.dimensions == 3 {
                    "a free body needs its mass (kg)".into()
                } else {
                    "a free body needs its mass per metre of depth (kg/m)".into()
                },
            )
        })?;
        Self::positive(file, &format!("{field}.mass"), mass)?;
        match (dof, body.moment_of_inertia) {
            (FreeMotion::Planar, None) => {
                return Err(bad(
                    &format!("{field}.moment_of_inertia"),
                    if self.dimensions == 3 {
                        "a planar body needs its moment of inertia about the z axis through its centre of mass (kg m²)".into()
                    } else {
                        "a planar body needs its moment of inertia about its centre of mass (kg m per metre of depth)".into()
                    },
                ));
            }
            (FreeMotion::Planar, Some(j)) => {
                Self::positive(file, &format!("{field}.moment_of_inertia"), j)?
            }
            (FreeMotion::Heave, Some(_)) => {
                return Err(bad(
                    &format!("{field}.moment_of_inertia"),
                    "is for free = \"planar\"; a heaving body does not turn".into(),
                ));
            }
            (FreeMotion::Heave, None) => {}
        }
        if let Some(m) = body.fictitious_mass
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(bad(
                &format!("{field}.fictitious_mass"),
                format!("must be a mass of zero or more (kg/m), not {m}"),
            ));
        }
        if let Some(r) = body.release_at
            && !r.is_finite()
        {
            return Err(bad(
                &format!("{field}.release_at"),
                "must be a finite time".into(),
            ));
        }
        if let Some(c) = body.centre_of_mass
            && !c.iter().all(|v| v.is_finite())
        {
            return Err(bad(
                &format!("{field}.centre_of_mass"),
                "must be two finite numbers".into(),
            ));
        }
        Ok(())
    }

    /// `[[pressure_probes]]`: unique names, a positive radius, on a named body if any, and
    /// with at least one wall particle of that body (or of the fixed walls) within the
    /// radius at the start.
    fn validate_pressure_probes(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let mut names = std::collections::HashSet::new();
        let setup_walls = self.wall_places();
        for (i, p) in self.pressure_probes.iter().enumerate() {
            let field = format!("pressure_probes[{i}]");
            if p.name.trim().is_empty() || !names.insert(p.name.clone()) {
                return Err(bad(
                    &format!("{field}.name"),
                    format!("must be a unique, non-empty name, got {:?}", p.name),
                ));
            }
            if !(p.x.is_finite() && p.y.is_finite()) {
                return Err(bad(&field, "x and y must be finite".into()));
            }
            if !(p.radius.is_finite() && p.radius > 0.0 && p.radius < 10.0) {
                return Err(bad(
                    &format!("{field}.radius"),
                    format!("must lie in (0, 10) d0, got {}", p.radius),
                ));
            }
            let body = match &p.body {
                None => crate::solver::NO_BODY,
                Some(name) => match self.bodies.iter().position(|b| &b.name == name) {
                    Some(k) => k as u32,
                    None => {
                        return Err(bad(
                            &format!("{field}.body"),
                            format!("no body is called {name:?}"),
                        ));
                    }
                },
            };
            if let (Some(z), Some(b)) = (p.z, self.tank.breadth)
                && !(z.is_finite() && (0.0..=b).contains(&z))
            {
                return Err(bad(
                    &format!("{field}.z"),
                    format!("{z} m lies outside the tank (0 to {b} m)"),
                ));
            }
            let r = p.radius * self.physics.d0;
            let z = p.z.unwrap_or(0.5 * self.tank.breadth.unwrap_or(0.0));
            let x = glam::DVec3::new(p.x, p.y, z);
            if !setup_walls
                .iter()
                .any(|(w, b)| *b == body && (*w - x).length() <= r)
            {
                return Err(bad(
                    &field,
                    format!(
                        "no wall particle of {} lies within its radius {} d0 of ({}, {}) m: put the point on the face of a wall",
                        p.body
                            .as_ref()
                            .map_or("the fixed walls".to_string(), |n| format!("body {n:?}")),
                        p.radius,
                        p.x,
                        p.y
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The wall particles' start places with their body (or NO_BODY), without the fluid;
    /// z = 0 in 2-D.
    fn wall_places(&self) -> Vec<(glam::DVec3, u32)> {
        if self.pressure_probes.is_empty() {
            return Vec::new();
        }
        let walls = |pos: &[glam::DVec3], kind: &[Kind], body: &[u32]| {
            (0..pos.len())
                .filter(|&i| kind[i] == Kind::Wall)
                .map(|i| (pos[i], body[i]))
                .collect()
        };
        if self.dimensions == 3 {
            let (parts, _) = self.particles_in::<glam::DVec3>();
            walls(&parts.pos, &parts.kind, &parts.body)
        } else {
            let (parts, _) = self.particles();
            let pos: Vec<glam::DVec3> = parts.pos.iter().map(|p| p.extend(0.0)).collect();
            walls(&pos, &parts.kind, &parts.body)
        }
    }

    /// `[[probes]]`: inside the tank, with unique names.
    fn validate_probes(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let mut names = std::collections::HashSet::new();
        for (i, p) in self.probes.iter().enumerate() {
            let field = format!("probes[{i}]");
            if !(p.x.is_finite() && p.x >= 0.0 && p.x <= self.tank.width) {
                return Err(bad(
                    &format!("{field}.x"),
                    format!(
                        "{} m lies outside the tank (0 to {} m)",
                        p.x, self.tank.width
                    ),
                ));
            }
            if !(p.y.is_finite() && p.y >= 0.0 && p.y <= self.tank.height) {
                return Err(bad(
                    &format!("{field}.y"),
                    format!(
                        "{} m lies outside the tank (0 to {} m)",
                        p.y, self.tank.height
                    ),
                ));
            }
            if let (Some(z), Some(b)) = (p.z, self.tank.breadth)
                && !(z.is_finite() && (0.0..=b).contains(&z))
            {
                return Err(bad(
                    &format!("{field}.z"),
                    format!("{z} m lies outside the tank (0 to {b} m)"),
                ));
            }
            if p.name.trim().is_empty() || !names.insert(p.name.clone()) {
                return Err(bad(
                    &format!("{field}.name"),
                    format!("must be a unique, non-empty name, got {:?}", p.name),
                ));
            }
        }
        Ok(())
    }
}

/// MemAvailable of /proc/meminfo (bytes); `None` where there is none (not Linux).
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}
