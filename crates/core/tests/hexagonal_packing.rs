//! The triangular packing (`stabilization.packing = "hexagonal"`) and the scheme that uses
//! it, `constraint-projection-hexagonal`: the sites' area, one lattice through blocks and
//! walls, its n0 against a particle's own sum, the bodies' faces, the settings' errors, and
//! the step map's target (no growing mode at rest) with the square packing's growth
//! beside it.

mod common;

use common::{error_of, largest_step_map_growth, still_column_16cm as column};
use sediment_mps_core::kernel::{LatticeConstants, Packing, weight};
use sediment_mps_core::scenario::Scenario;
use sediment_mps_core::simulation::Simulation;

const HEXAGONAL: &str = "scheme = \"constraint-projection-hexagonal\"";

/// Each site of the triangular packing stands for d0², as on the square lattice: a block
/// of area A holds A/d0² particles to within the sites its edges cut (one row and one
/// column's worth, (W/a + H/(√3/2 a))).
#[test]
fn a_triangular_site_stands_for_d0_squared() {
    let s = Scenario::from_toml(&column(0.10, HEXAGONAL), "column").unwrap();
    let parts = s.setup().state.particles;
    let n = parts.fluid_count() as f64;
    let d0 = 0.01;
    let a = Packing::Hexagonal.spacing(d0);
    let (w, h) = (0.16, 0.10);
    let edges = w / a + h / (0.75f64.sqrt() * a);
    let expected = w * h / (d0 * d0);
    eprintln!("{n} particles against {expected} (edges {edges:.1})");
    assert!((n - expected).abs() <= edges, "{n} against {expected}");
    assert!(
        ((0.75f64.sqrt() * a * a) - d0 * d0).abs() < 1e-15,
        "the cell of the triangular lattice is d0²"
    );
}

/// The water and the walls are one lattice: no pair of particles is closer than the
/// sites' spacing a (the blocks' seams included), and a particle with its whole
/// neighbourhood on the lattice has the number density the reference constants sum, by
/// the O(N²) sum of the weight over the built particles.
#[test]
fn blocks_and_walls_continue_one_triangular_lattice_with_its_n0() {
    let d0 = 0.01;
    let re = 2.1 * d0;
    let s = Scenario::from_toml(&column(0.10, HEXAGONAL), "column").unwrap();
    let parts = s.setup().state.particles;
    let a = Packing::Hexagonal.spacing(d0);
    let pos = &parts.pos;
    let mut closest = f64::INFINITY;
    for i in 0..pos.len() {
        for j in 0..i {
            closest = closest.min((pos[i] - pos[j]).length());
        }
    }
    assert!(
        (closest - a).abs() < 1e-12,
        "closest pair {closest} against a = {a}"
    );
    let n0 = LatticeConstants::of(Packing::Hexagonal, 2, d0, re).n0;
    let square = LatticeConstants::square_lattice(d0, re).n0;
    let mut checked = 0;
    for (i, p) in pos.iter().enumerate() {
        // Deep enough in the water, or in the bed's top rows (four layers deep), to have
        // all of re filled.
        let inside = p.x > 0.03 && p.x < 0.13 && p.y > -0.015 && p.y < 0.10 - 0.03;
        if !inside {
            continue;
        }
        let n: f64 = (0..pos.len())
            .filter(|&j| j != i)
            .map(|j| weight((pos[j] - *p).length(), re))
            .sum();
        assert!(
            (n - n0).abs() < 1e-9 * n0,
            "particle {i} at {p:?} ({:?}): n = {n}, n0 = {n0}",
            parts.kind[i]
        );
        checked += 1;
    }
    assert!(checked > 80, "{checked} particles checked");
    // Another lattice, another n0 (the packing's is not the square lattice's).
    assert!((n0 - square).abs() > 1e-3 * square, "{n0} against {square}");
}

/// A body's faces on the triangular packing close on themselves (a uniform pressure gives
/// no force) and its bottom's add up to its width (a hydrostatic pressure's lift), to
/// within half a spacing at either end.
#[test]
fn a_bodys_faces_on_the_triangular_packing_close_and_span_its_width() {
    let text = column(0.10, HEXAGONAL)
        + r#"
[[gates]]
x = [0.04, 0.12]
y = [0.12, 0.16]
open_at = 0.5
"#;
    let s = Scenario::from_toml(&text, "gate").unwrap();
    let parts = s.setup().state.particles;
    let d0 = 0.01;
    let (mut total, mut bottom) = (glam::DVec2::ZERO, 0.0);
    let mut count = 0;
    for i in 0..parts.len() {
        if parts.body[i] == 0 {
            count += 1;
            let f = parts.face[i] * d0;
            total += f;
            if f.y < 0.0 {
                bottom -= f.y;
            }
        }
    }
    assert!(count > 20, "{count} gate particles");
    assert!(total.length() < 1e-12, "the faces sum to {total:?}");
    let a = Packing::Hexagonal.spacing(d0);
    assert!(
        (bottom - 0.08).abs() <= a,
        "the bottom faces span {bottom} m against 0.08"
    );
}

#[test]
fn the_packing_and_the_constraint_weight_are_refused_where_they_do_not_apply() {
    let three_d = r#"
name = "box"
dimensions = 3
[physics]
d0 = 0.02
[time]
end = 0.1
[tank]
width = 0.2
height = 0.2
breadth = 0.2
[[blocks]]
phase = "liquid"
x = [0.0, 0.2]
y = [0.0, 0.1]
[stabilization]
packing = "hexagonal"
"#;
    let e = error_of(three_d, "box.toml");
    assert!(
        e.contains("box.toml") && e.contains("stabilization.packing") && e.contains("3-D"),
        "{e}"
    );
    let poisson = column(0.10, "constraint_weight = \"power-6\"");
    let e = error_of(&poisson, "column.toml");
    assert!(
        e.contains("stabilization.constraint_weight") && e.contains("number-density-constraint"),
        "{e}"
    );
    let steep = column(
        0.10,
        "scheme = \"constraint-projection\"\nconstraint_weight = \"power-20\"",
    );
    let e = error_of(&steep, "column.toml");
    assert!(
        e.contains("column.toml") && e.contains("constraint_weight") && e.contains("power-N"),
        "{e}"
    );
    let fast = column(0.10, "pressure_courant = 2.0");
    let e = error_of(&fast, "column.toml");
    assert!(
        e.contains("stabilization.pressure_courant") && e.contains("[0, 1]"),
        "{e}"
    );
    let unknown = column(0.10, "packing = \"cubic\"");
    let e = error_of(&unknown, "column.toml");
    assert!(e.contains("packing") && e.contains("hexagonal"), "{e}");
}

/// The target of a step that amplifies nothing at rest: the largest |μ| at most 1 + 1e-4,
/// no mode growing by more than 1e-4 per step (measured 0.99986 on the 16 × 10 cm column,
/// docs/step-map.md). The same weight on the
/// square packing grows, by at least 2 % per step (measured 1.053 here, 1.080 on the 16 × 10 cm
/// column, docs/step-map.md): the packing, not the weight alone, removes the growth.
#[test]
fn the_step_map_of_the_hexagonal_constraint_projection_amplifies_nothing() {
    let hexagonal = largest_step_map_growth(&column(0.05, HEXAGONAL));
    let square = largest_step_map_growth(&column(
        0.05,
        "scheme = \"constraint-projection\"\nconstraint_weight = \"power-6\"",
    ));
    eprintln!("largest |μ|: hexagonal {hexagonal:.6}, square {square:.6}");
    assert!(
        hexagonal <= 1.0 + 1e-4,
        "hexagonal: largest |μ| = {hexagonal}"
    );
    assert!(square >= 1.02, "square: largest |μ| = {square}");
}

/// `pressure_courant` limits each step to α_p d0 √(ρ_min / p_max), p_max the largest fluid
/// pressure the last step left: on a column 20 cm deep at d0 = 5 mm (ρ g h ≈ 1 960 Pa at
/// the bed) that is 0.71 ms, under the 1 ms cap, and each step takes exactly it.
#[test]
fn the_pressure_courant_number_limits_the_step() {
    let text = column(0.20, HEXAGONAL).replace("d0 = 0.01", "d0 = 0.005");
    let scenario = Scenario::from_toml(&text, "column").unwrap();
    let mut sim = Simulation::new(scenario.setup());
    let n_fluid = sim.state.particles.fluid_count();
    let alpha = sim.solver.params.stabilization.pressure_courant;
    assert_eq!(alpha, 0.2, "the scheme's α_p");
    for step in 0..20 {
        let p_max = sim.state.particles.pressure[..n_fluid]
            .iter()
            .fold(0.0f64, |a, &b| a.max(b));
        let dt = sim.solver.step(&mut sim.state).expect("a still column").dt;
        if step >= 5 {
            let limit = alpha * 0.005 * (1000.0 / p_max).sqrt();
            assert!(limit < 1e-3 && limit > 6e-4, "step {step}: limit {limit}");
            assert!(
                (dt - limit).abs() < 1e-15,
                "step {step}: Δt {dt} against {limit}"
            );
        }
    }
}

/// A closed still box (`captures/step-map/closed-box.toml`: 10 × 40 cm of water at d0 =
/// 5 mm under a lid) for 0.02 s. Without a compliance a uniform pressure exerts no force
/// on the full lattice, so nothing fixes the pressure's level: it runs away and the
/// pressure step limit shrinks the step below `time.min_dt` within 0.005 s (measured; the
/// run fails). With water's compressibility the box stays still: rms speed under 1 mm/s
/// (the still-water target) and the largest pressure within 10 % of ρ g H = 3 924 Pa.
#[test]
fn water_compressibility_fixes_the_pressure_level_in_a_closed_box() {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../captures/step-map/closed-box.toml"
    );
    let text = std::fs::read_to_string(file).expect("closed-box.toml");
    let run = |kappa: &str| {
        let t = text
            .replace("end = 0.3", "end = 0.02")
            .replace("interval = 0.05", "interval = 0.01")
            .replace(
                "scheme = \"constraint-projection-hexagonal\"",
                &format!("scheme = \"constraint-projection-hexagonal\"\ncompressibility = {kappa}"),
            );
        common::run(&t, "closed box", None, 2)
    };
    let loose = run("0.0");
    assert!(
        matches!(
            loose.end.outcome,
            sediment_mps_core::stream::Outcome::Failed { .. }
        ),
        "without a compliance: {:?}",
        loose.end.outcome
    );
    let water = run("0.45e-9");
    assert_eq!(
        water.end.outcome,
        sediment_mps_core::stream::Outcome::Completed,
        "{:?}",
        water.end
    );
    let last = water.frames.last().unwrap();
    let n = last.kind.iter().filter(|k| k.is_fluid()).count();
    let rms = (last.vel[..n]
        .iter()
        .map(|v| v.length_squared())
        .sum::<f64>()
        / n as f64)
        .sqrt();
    let p_max = last.pressure[..n].iter().fold(0.0f64, |a, &b| a.max(b));
    eprintln!("rms {rms:.2e} m/s, p max {p_max:.0} Pa");
    assert!(rms < 1e-3, "rms speed {rms} m/s");
    assert!((p_max / 3924.0 - 1.0).abs() < 0.1, "p max {p_max} Pa");
}
