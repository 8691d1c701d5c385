//! The checks a scenario must pass before it runs.
//! One file per section they check.

mod bodies;
mod geometry;
mod probes;
mod settings;
mod size;

use super::*;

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
}

/// MemAvailable of /proc/meminfo (bytes); `None` where there is none (not Linux).
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}
