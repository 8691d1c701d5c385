#![allow(dead_code)]
//! Helpers shared by the core's integration tests.

use sediment_mps_core::scenario::Scenario;
pub use sediment_mps_core::simulation::CollectedRun as Run;
use sediment_mps_core::simulation::Simulation;

/// Runs a scenario (TOML text) to `until` on `threads` rayon threads and keeps every frame.
pub fn run(text: &str, label: &str, until: Option<f64>, threads: usize) -> Run {
    let scenario = Scenario::from_toml(text, label).expect("valid scenario");
    let mut setup = scenario.setup();
    if let Some(t) = until {
        setup.end_time = t;
    }
    Simulation::new(setup).run_collecting(threads)
}

/// The quiet scheme of docs/density-driven-flow.md (as `lock-exchange.toml` has it, γ =
/// 0.05) with the free surface's zero pressure at the water's top, as a `[stabilization]`
/// table to append to a scenario.
pub const QUIET_SCHEME_SURFACE_AT_TOP: &str = "[stabilization]\n\
    pressure_gradient = \"corrected-min-dynamic\"\n\
    divergence_source = 1.0\nsource_relaxation = 0.05\nshifting = 1.0\n\
    wall_pressure = \"extrapolated\"\nnegative_pressure_clamp = false\n\
    free_surface_pressure = \"hydrostatic\"\n";

/// Linear theory's box for the floating box of `tests/bodies.rs`: 20 cm wide, 10 kg/m
/// (5 cm draft), in a tank 1 m wide with water `depth` deep.
pub fn floating_box_theory(depth: f64) -> sediment_mps_core::linear_heave::BoxInTank {
    sediment_mps_core::linear_heave::BoxInTank {
        tank_width: 1.0,
        depth,
        beam: 0.2,
        mass: 10.0,
        density: 1000.0,
        gravity: 9.81,
        terms: (40, 60),
    }
}

pub fn builtin(name: &str) -> &'static str {
    sediment_mps_core::scenario::builtin(name).expect("a built-in scenario")
}

/// A linear congruential generator (Knuth's MMIX constants): the same uniform numbers in
/// [0, 1) on every platform, for the tests' random arrangements.
pub struct Lcg(pub u64);
impl Lcg {
    pub fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The error of a scenario text that must be refused, read as `file`.
pub fn error_of(text: &str, file: &str) -> String {
    match Scenario::from_toml(text, file) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// `msg` mentions every one of `parts`.
pub fn assert_mentions(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "{msg:?} does not mention {p:?}");
    }
}

/// A still column 16 cm wide and `depth` deep at d0 = 1 cm (a tank 20 cm high, 1 s) under
/// the `[stabilization]` lines `stabilization`, its PPE solved to 1e-12 by the envelope
/// Cholesky factor, as the step map needs.
pub fn still_column_16cm(depth: f64, stabilization: &str) -> String {
    format!(
        r#"
name = "column"
[physics]
d0 = 0.01
[time]
end = 1.0
[tank]
width = 0.16
height = 0.20
[[blocks]]
phase = "liquid"
x = [0.0, 0.16]
y = [0.0, {depth}]
[stabilization]
{stabilization}
[ppe]
tolerance = 1e-12
preconditioner = "envelope-cholesky"
"#
    )
}

/// The largest |μ| of the step map of a scenario (TOML text) with fluid after 50 steps from
/// its start (`step_map::jacobian` by central differences of ±1e-6 d0, as
/// `examples/step_map_spectrum.rs`).
pub fn largest_step_map_growth(text: &str) -> f64 {
    let scenario = Scenario::from_toml(text, "step map").expect("valid scenario");
    let d0 = scenario.physics.d0;
    let mut sim = Simulation::new(scenario.setup());
    let mut dt = 0.0;
    for _ in 0..50 {
        dt = sim.solver.step(&mut sim.state).expect("settling").dt;
    }
    let base = sim.state.clone();
    assert!(
        base.particles
            .kind
            .contains(&sediment_mps_core::solver::Kind::Liquid)
    );
    let jac = sediment_mps_core::step_map::jacobian(&mut sim.solver, &base, d0, dt, 1e-6)
        .expect("the linearisation's steps");
    jac.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}
