//! The concentration probes and the wall pressure probes.

use crate::scenario::*;
use crate::solver::Kind;

impl Scenario {
    /// `[[pressure_probes]]`: unique names, a positive radius, on a named body if any, and
    /// with at least one wall particle of that body (or of the fixed walls) within the
    /// radius at the start.
    pub(super) fn validate_pressure_probes(&self, file: &str) -> Result<(), ScenarioError> {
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
    pub(super) fn wall_places(&self) -> Vec<(glam::DVec3, u32)> {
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
    pub(super) fn validate_probes(&self, file: &str) -> Result<(), ScenarioError> {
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
