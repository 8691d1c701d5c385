//! 3-D bodies turning about any axis: a prescribed rotation about x followed exactly, a
//! free rigid body's turn under a torque against Euler's equations, and the scenario's
//! errors for the fields that only 3-D has.

mod common;

use common::assert_mentions;
use glam::{DQuat, DVec3};
use sediment_mps_core::scenario::Scenario;
use sediment_mps_core::solver::Solver;

/// A 30 × 20 × 10 cm tank with a little water in a corner and a flap 10 cm long, 2 cm
/// thick and 4 cm wide, hinged along x through (0.15, 0.11, 0.05) m and turned 30 degrees
/// about x in 0.05 s, well above the water.
const FLAP: &str = r#"
name = "flap about x"
dimensions = 3
[physics]
d0 = 0.01
[time]
end = 0.08
[tank]
width = 0.3
height = 0.2
breadth = 0.1
[[blocks]]
phase = "liquid"
x = [0.0, 0.05]
y = [0.0, 0.03]
[[bodies]]
name = "flap"
blocks = [{ x = [0.10, 0.20], y = [0.10, 0.12], z = [0.03, 0.07] }]
rotation = [[0.0, 0.0], [0.05, 30.0]]
pivot = [0.15, 0.11, 0.05]
axis = [2.0, 0.0, 0.0]
[output]
interval = 0.01
"#;

/// After every step each flap particle stands where the rotation about x puts it,
/// pivot + R_x(θ(t)) (r − pivot), and moves with ω x̂ × (x − pivot) at the step's mean
/// rate. Tolerance 1e-12 m on the places (exact up to rounding; the rotation written out
/// here, independently of the solver's quaternions) and 1e-9 relative on the velocities.
#[test]
fn a_3d_flap_turns_about_its_axis_as_its_table_says() {
    let scenario = Scenario::from_toml(FLAP, "flap.toml").expect("a valid scenario");
    let setup = scenario.setup_in::<DVec3>();
    let pivot = DVec3::new(0.15, 0.11, 0.05);
    let rest: Vec<(usize, DVec3)> = (0..setup.state.particles.len())
        .filter(|&i| setup.state.particles.body[i] == 0)
        .map(|i| (i, setup.state.particles.pos[i]))
        .collect();
    assert_eq!(rest.len(), 10 * 2 * 4);
    let angle_at = |t: f64| (30.0 * (t / 0.05).min(1.0)).to_radians();
    let mut solver = Solver::new(setup.params);
    let mut state = setup.state;
    let (mut worst, mut steps) = (0.0f64, 0);
    while state.time < 0.08 {
        let t0 = state.time;
        let stats = solver.step(&mut state).expect("the step runs");
        let (t1, a) = (state.time, angle_at(state.time));
        let omega = (a - angle_at(t0)) / stats.dt;
        let (c, s) = (a.cos(), a.sin());
        let at = state.particles.index_of_id();
        for &(id, r) in &rest {
            let i = at[id] as usize;
            let q = r - pivot;
            let x = pivot + DVec3::new(q.x, c * q.y - s * q.z, s * q.y + c * q.z);
            let p = &state.particles;
            worst = worst.max((p.pos[i] - x).length());
            let u = DVec3::X.cross(x - pivot) * omega;
            assert!(
                (p.vel[i] - u).length() <= 1e-9 * u.length().max(1.0),
                "t = {t1}: velocity {} against the table's {u}",
                p.vel[i]
            );
        }
        let turn = state.bodies[0].angle.to_scaled_axis();
        assert!(
            (turn - DVec3::X * a).length() <= 1e-12,
            "{turn} at t = {t1}"
        );
        steps += 1;
    }
    assert!(steps > 50, "{steps} steps");
    assert!(
        worst <= 1e-12,
        "a flap particle left its table by {worst:e} m"
    );
    assert_eq!(state.bodies[0].angular_velocity, DVec3::ZERO);
}

/// A box in the air of an empty tank, free and rigid, with no fluid to push it: it falls
/// at g and does not turn (no torque, at rest: Euler's equations give α = 0). Exact to
/// rounding: 1e-12.
#[test]
fn a_free_rigid_body_without_torque_falls_and_keeps_its_orientation() {
    let text = r#"
name = "falling box"
dimensions = 3
[physics]
d0 = 0.01
[time]
end = 0.05
[tank]
width = 0.3
height = 0.3
breadth = 0.1
[[blocks]]
phase = "liquid"
x = [0.0, 0.03]
y = [0.0, 0.02]
z = [0.0, 0.03]
[[bodies]]
name = "box"
blocks = [{ x = [0.12, 0.18], y = [0.15, 0.19], z = [0.03, 0.07] }]
free = "rigid"
mass = 0.5
principal_moments = [1e-4, 2e-4, 3e-4]
[output]
interval = 0.01
"#;
    let scenario = Scenario::from_toml(text, "box.toml").expect("a valid scenario");
    let setup = scenario.setup_in::<DVec3>();
    let mut solver = Solver::new(setup.params);
    let mut state = setup.state;
    while state.time < 0.05 {
        solver.step(&mut state).expect("the step runs");
    }
    let b = &state.bodies[0];
    assert_eq!(b.angle, DQuat::IDENTITY);
    assert_eq!(b.angular_velocity, DVec3::ZERO);
    // v = g t along y, none in x or z (semi-implicit Euler is exact for the velocity).
    assert!((b.velocity - DVec3::new(0.0, -9.81 * state.time, 0.0)).length() <= 1e-12);
}

fn error_of(text: &str) -> String {
    common::error_of(text, "bad-3d.toml")
}

/// The fields only 3-D has, and a rigid body's, are errors that name the file and field
/// where they are missing, misplaced or of the wrong size.
#[test]
fn the_3d_body_fields_are_checked_by_name() {
    let rigid = FLAP.replace(
        "rotation = [[0.0, 0.0], [0.05, 30.0]]\npivot = [0.15, 0.11, 0.05]\naxis = [2.0, 0.0, 0.0]",
        "free = \"rigid\"\nmass = 0.5",
    );
    assert_mentions(
        &error_of(&rigid),
        &["bad-3d.toml", "bodies[0].principal_moments", "[Ix, Iy, Iz]"],
    );
    let negative = rigid.replace(
        "mass = 0.5",
        "mass = 0.5\nprincipal_moments = [1e-4, 0.0, 1e-4]",
    );
    assert_mentions(&error_of(&negative), &["bodies[0].principal_moments[1]"]);
    let planar_with_moments = rigid.replace(
        "free = \"rigid\"\nmass = 0.5",
        "free = \"planar\"\nmass = 0.5\nmoment_of_inertia = 1e-4\nprincipal_moments = [1e-4, 1e-4, 1e-4]",
    );
    assert_mentions(
        &error_of(&planar_with_moments),
        &["bodies[0].principal_moments", "rigid"],
    );
    // In 2-D: no rigid bodies, no axis but z, no third coordinate.
    let flat = FLAP
        .replace("dimensions = 3\n", "")
        .replace("breadth = 0.1\n", "")
        .replace(", z = [0.03, 0.07]", "");
    assert_mentions(&error_of(&flat), &["bodies[0].axis", "z only"]);
    let flat_rigid = rigid
        .replace("dimensions = 3\n", "")
        .replace("breadth = 0.1\n", "")
        .replace(", z = [0.03, 0.07]", "")
        .replace(
            "mass = 0.5",
            "mass = 0.5\nprincipal_moments = [1e-4, 1e-4, 1e-4]",
        );
    assert_mentions(&error_of(&flat_rigid), &["bodies[0].free", "3-D"]);
    let flat_pivot = flat.replace("axis = [2.0, 0.0, 0.0]\n", "");
    assert_mentions(&error_of(&flat_pivot), &["bodies[0].pivot", "[x, y]"]);
    let zero_axis = FLAP.replace("axis = [2.0, 0.0, 0.0]", "axis = [0.0, 0.0, 0.0]");
    assert_mentions(&error_of(&zero_axis), &["bodies[0].axis", "not zero"]);
    let gravity = FLAP.replace("d0 = 0.01", "d0 = 0.01\ngravity = [0.0, -9.81, 0.0, 1.0]");
    assert_mentions(&error_of(&gravity), &["physics.gravity", "[gx, gy, gz]"]);
    // A turn about a hinge at the tank's far side, z = 0.1 m, that takes the flap through
    // the side wall there.
    let through = FLAP
        .replace("[0.05, 30.0]", "[0.05, 150.0]")
        .replace("pivot = [0.15, 0.11, 0.05]", "pivot = [0.15, 0.11, 0.1]");
    assert_mentions(
        &error_of(&through),
        &["bodies[0].rotation", "outside the breadth"],
    );
}

/// Gravity with a z component in 3-D: a tilted tank's gravity, read as given.
#[test]
fn gravity_in_3d_takes_a_z_component() {
    let text = FLAP.replace("d0 = 0.01", "d0 = 0.01\ngravity = [0.0, -9.81, 0.5]");
    let scenario = Scenario::from_toml(&text, "tilted.toml").expect("a valid scenario");
    let setup = scenario.setup_in::<DVec3>();
    assert_eq!(setup.params.gravity, DVec3::new(0.0, -9.81, 0.5));
}
