//! The tank, the blocks and walls, and the interfaces they carry.

use crate::scenario::*;
use glam::DVec2;

impl Scenario {
    /// `[tank]`: its size, and walls thicker than the largest influence radius.
    pub(super) fn validate_tank(&self, file: &str) -> Result<(), ScenarioError> {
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
    pub(super) fn check_interface(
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

    pub(super) fn validate_geometry(&self, file: &str) -> Result<(), ScenarioError> {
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
    pub(super) fn check_rect(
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
    pub(super) fn check_range(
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

    /// Where a moving body's block corner `x` lies more than half a particle into one of
    /// the tank's fixed walls, the problem in words; `None` where it does not (a corner can
    /// graze the wall's outline, a door that lifts as it turns: its particles, half a
    /// particle inside it, stay out).
    pub(super) fn tank_wall_holding(&self, x: DVec2) -> Option<String> {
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
}
