//! The number-density constraint projection (`stabilization.projection =
//! "number-density-constraint"`, the scheme `constraint-projection`): a still column
//! against ρ g h, its motion against the paper's scheme's, the pressure forces' momentum,
//! the same bits on one and two threads, and a regression bound on its step map's growth.

mod common;

use common::{Lcg, builtin, largest_step_map_growth, run, still_column_16cm};
use sediment_mps_core::scenario::Scenario;
use sediment_mps_core::simulation::Simulation;
use sediment_mps_core::solver::State;
use sediment_mps_core::stream::Outcome;
use sediment_mps_core::validation::Status;
use sediment_mps_core::validation::cases::{hydrostatic, tank_at_rest};

const SCHEME: &str = "[stabilization]\nscheme = \"constraint-projection\"\n";

/// `hydrostatic.toml` under the constraint projection, to `end` s.
fn still_column(end: f64) -> String {
    format!(
        "{}\n{SCHEME}",
        builtin("hydrostatic").replace("end = 3.0", &format!("end = {end}"))
    )
}

/// `hydrostatic.toml` (30 × 20 cm at d0 = 1 cm) under the constraint projection for 2 s:
/// over [1, 2] s the hydrostatic case's readings all pass (p against ρ g h within 5 % at
/// seven depths, the centre of mass within half a particle, no particle two above the
/// surface), and the rms speed over the same frames is at most 0.015 m/s. That bound is
/// a regression bound, not the target: still water's target is 1 mm/s (tank-at-rest),
/// which this scheme misses (measured 0.005–0.006 m/s, from particles of the bed row that
/// the inequality leaves without pressure; docs/constraint-projection.md); the paper's
/// scheme reads 0.104 m/s on the same column.
#[test]
fn a_still_column_is_hydrostatic_under_the_constraint_projection() {
    let r = run(
        &still_column(2.0),
        "hydrostatic, constraint projection",
        None,
        2,
    );
    assert_eq!(r.end.outcome, Outcome::Completed, "{:?}", r.end);
    let column = hydrostatic::measure(&r, 0.01, 0.30, 1000.0 * 9.81, 1.0).unwrap();
    for (h, p) in &column.profile {
        eprintln!("h = {h:.4} m: p / ρgh = {:.4}", p / (1000.0 * 9.81 * h));
    }
    for reading in column.readings() {
        eprintln!("{}: {}", reading.quantity, reading.measured);
        assert_eq!(reading.status, Status::Pass, "{reading:?}");
    }
    let series: Vec<(f64, f64)> = r
        .frames
        .iter()
        .map(|f| (f.time, tank_at_rest::rms_speed(f)))
        .collect();
    let mean = tank_at_rest::mean_over(&series, 1.0, 2.0).unwrap();
    eprintln!("rms speed over [1, 2] s: {mean:.4} m/s");
    assert!(mean <= 0.015, "rms speed {mean} m/s");
}

/// A disordered, compressed blob of water and sediment in zero gravity, far from every
/// wall, for one step: the pressure forces are equal and opposite pair by pair, so the
/// total momentum Σ m u does not change (to 1e-12 of Σ m |u| the pressure changes),
/// while the pressures are active (the blob is compressed, so they are positive).
#[test]
fn the_pressure_forces_keep_the_momentum() {
    let text = r#"
name = "compressed blob"
[physics]
d0 = 0.01
gravity = [0.0, 0.0]
viscosity = 0.0
[time]
end = 0.001
[tank]
width = 0.5
height = 0.5
[[blocks]]
phase = "liquid"
x = [0.2, 0.3]
y = [0.2, 0.3]
[[blocks]]
phase = "solid"
x = [0.3, 0.33]
y = [0.2, 0.3]
[stabilization]
scheme = "constraint-projection"
"#;
    let scenario = Scenario::from_toml(text, "blob").expect("valid scenario");
    let mut sim = Simulation::new(scenario.setup());
    let mut rng = Lcg(7);
    let n_fluid = sim.state.particles.fluid_count();
    let centre = glam::DVec2::new(0.265, 0.25);
    for i in 0..n_fluid {
        let p = &mut sim.state.particles;
        // 3 % closer to the centre (compressed), and 0.1 d0 of disorder.
        p.pos[i] = centre
            + (p.pos[i] - centre) * 0.97
            + glam::DVec2::new(rng.uniform() - 0.5, rng.uniform() - 0.5) * 0.001;
    }
    let params = sim.solver.params.clone();
    let momentum = |s: &State| {
        (0..n_fluid).fold(glam::DVec2::ZERO, |m, i| {
            m + s.particles.vel[i] * params.density(s.particles.kind[i])
        })
    };
    let before = momentum(&sim.state);
    sim.solver.step(&mut sim.state).expect("one step");
    let after = momentum(&sim.state);
    let moved: f64 = (0..n_fluid)
        .map(|i| sim.state.particles.vel[i].length() * params.density(sim.state.particles.kind[i]))
        .sum();
    let p_max = sim.state.particles.pressure[..n_fluid]
        .iter()
        .fold(0.0f64, |a, &b| a.max(b));
    assert!(p_max > 100.0, "the blob's pressures are active: {p_max} Pa");
    assert!(
        (after - before).length() <= 1e-12 * moved,
        "momentum changed by {:?} against Σ m|u| = {moved}",
        after - before
    );
}

/// The same bits on one and two threads after 100 steps of the still column.
#[test]
fn the_constraint_projection_gives_the_same_bits_on_any_thread_count() {
    let text = still_column(0.1);
    let one = run(&text, "one thread", None, 1);
    let two = run(&text, "two threads", None, 2);
    let (a, b) = (one.frames.last().unwrap(), two.frames.last().unwrap());
    assert_eq!(a.time, b.time);
    assert_eq!(a.pos, b.pos);
    assert_eq!(a.vel, b.vel);
    assert_eq!(a.pressure, b.pressure);
}

/// The step map of a 16 × 5 cm column at rest (d0 = 1 cm, 80 particles), linearised by
/// central differences after 50 steps (`step_map::jacobian`, as `examples/step_map_spectrum.rs`): its largest
/// |μ| is at most 1.08. A regression bound on a known gap: the target is 1 + 1e-4 (no
/// growing mode at rest), which the projection misses: the pressure's geometric
/// stiffness on the lattice's shear modes makes them grow at a rate ∝ √(p/ρ)/d0, not per
/// step (measured 1.0645 here; docs/constraint-projection.md).
#[test]
fn the_step_map_of_a_shallow_column_grows_no_faster_than_measured() {
    let largest = largest_step_map_growth(&still_column_16cm(
        0.05,
        "scheme = \"constraint-projection\"",
    ));
    eprintln!("largest |μ| = {largest:.6}");
    assert!(largest <= 1.08, "largest |μ| = {largest}");
}
