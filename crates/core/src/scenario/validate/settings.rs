//! The `[physics]`, `[sediment]`, `[time]`, `[stabilization]` and `[ppe]` sections.

use crate::scenario::*;
use crate::solver::PressureGradient;

impl Scenario {
    /// `[physics]`: d0, densities, viscosity, gravity, the influence radii and β.
    pub(super) fn validate_physics(&self, file: &str) -> Result<(), ScenarioError> {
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
        let fits = ph.gravity.len() == 2 || (ph.gravity.len() == 3 && self.dimensions == 3);
        if !fits || !ph.gravity.iter().all(|g| g.is_finite()) {
            return Err(bad(
                "physics.gravity",
                if self.dimensions == 3 {
                    "must be two or three finite numbers, [gx, gy] or [gx, gy, gz] (m/s²)".into()
                } else {
                    "must be two finite numbers, [gx, gy] (m/s²)".into()
                },
            ));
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
    pub(super) fn validate_sediment(&self, file: &str) -> Result<(), ScenarioError> {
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
        if ph.gravity.iter().all(|&g| g == 0.0) {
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
        self.validate_grain_classes(file, sed)
    }

    /// `[[sediment.classes]]`: unique names, grains like the main ones, and shares that
    /// leave the main grains some (at most 254 classes: a class is one byte per particle).
    fn validate_grain_classes(&self, file: &str, sed: &Sediment) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let ph = &self.physics;
        if sed.classes.len() > 254 {
            return Err(bad(
                "sediment.classes",
                format!("at most 254 classes, got {}", sed.classes.len()),
            ));
        }
        let mut names = std::collections::HashSet::new();
        let mut total = 0.0;
        for (k, c) in sed.classes.iter().enumerate() {
            let field = |f: &str| format!("sediment.classes[{k}].{f}");
            if c.name.trim().is_empty() || !names.insert(c.name.clone()) {
                return Err(bad(
                    &field("name"),
                    format!("must be a unique, non-empty name, got {:?}", c.name),
                ));
            }
            let d = c.grain_diameter;
            if !(d.is_finite() && d > 0.0 && d < ph.d0) {
                return Err(bad(
                    &field("grain_diameter"),
                    format!(
                        "must be positive and smaller than physics.d0 = {} m, got {d}",
                        ph.d0
                    ),
                ));
            }
            if !(c.fraction.is_finite() && c.fraction > 0.0 && c.fraction < 1.0) {
                return Err(bad(
                    &field("fraction"),
                    format!(
                        "is the class's share of the solid particles, in (0, 1), got {}",
                        c.fraction
                    ),
                ));
            }
            total += c.fraction;
            if let Some(w) = c.settling_velocity {
                Self::positive(file, &field("settling_velocity"), w)?;
            }
            if let Some(n) = c.hindrance_exponent
                && !(n.is_finite() && (2.0..=6.0).contains(&n))
            {
                return Err(bad(
                    &field("hindrance_exponent"),
                    format!("must lie in [2, 6] (Richardson & Zaki: 2.39–4.65), got {n}"),
                ));
            }
        }
        if total >= 1.0 {
            return Err(bad(
                "sediment.classes",
                format!(
                    "the classes' fractions sum to {total}: they must leave the main grains (sediment.grain_diameter) a share, so sum to less than 1"
                ),
            ));
        }
        Ok(())
    }

    /// `[time]`: the run's interval and the time-step rule's settings.
    pub(super) fn validate_time(&self, file: &str) -> Result<(), ScenarioError> {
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
    pub(super) fn validate_solver_settings(&self, file: &str) -> Result<(), ScenarioError> {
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
        // The repulsion's settings belong to the `min-dynamic` models only
        // (`Gradient::of` builds the solver's model from them).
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
        if st.constraint_weight != crate::solver::ConstraintWeight::Paper
            && st.projection != Projection::NumberDensityConstraint
        {
            return Err(bad(
                "stabilization.constraint_weight",
                "is the weight of projection = \"number-density-constraint\" only; remove it or choose that projection".into(),
            ));
        }
        if !(st.pressure_courant.is_finite() && (0.0..=1.0).contains(&st.pressure_courant)) {
            return Err(bad(
                "stabilization.pressure_courant",
                format!("must lie in [0, 1] (0 = off), got {}", st.pressure_courant),
            ));
        }
        if st.packing == crate::kernel::Packing::Hexagonal {
            if self.dimensions != 2 {
                return Err(bad(
                    "stabilization.packing",
                    format!(
                        "\"hexagonal\" is the triangular lattice of 2-D runs; this scenario is {}-D (use \"square\")",
                        self.dimensions
                    ),
                ));
            }
            if !self.bodies.is_empty() && st.wall_pressure == WallPressure::Extrapolated {
                return Err(bad(
                    "stabilization.packing",
                    "\"hexagonal\" with bodies needs wall_pressure = \"solved\": the extrapolated wall pressure carries its field to the faces along the square lattice's axes".into(),
                ));
            }
        }
        Self::positive(file, "limits.max_speed", self.limits.max_speed)
    }
}
