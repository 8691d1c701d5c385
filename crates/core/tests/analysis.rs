//! Flow analysis against known flows: Lamb–Oseen vortices, uniform and shear flows, the
//! grid interpolation of a lattice of particles, and the tracking and naming of eddies.

use glam::DVec2;
use sediment_mps_core::analysis::{
    Eddy, EddyParams, EddyTracker, Rotation, TrackerParams, VelocityGrid, detect_eddies,
    write_eddies_csv,
};
use sediment_mps_core::solver::Kind;
use sediment_mps_core::stream::Frame;
use std::f64::consts::PI;

/// The velocity of a Lamb–Oseen vortex of circulation `gamma` (> 0 counter-clockwise) and
/// core radius `rc` centred at `c`: u_θ(r) = Γ/(2πr)(1 − exp(−r²/rc²)).
fn lamb_oseen(x: DVec2, c: DVec2, gamma: f64, rc: f64) -> DVec2 {
    let d = x - c;
    let r2 = d.length_squared();
    if r2 == 0.0 {
        return DVec2::ZERO;
    }
    // u_θ / r, times the tangent r·e_θ = (−dy, dx).
    let u_over_r = gamma / (2.0 * PI * r2) * (1.0 - (-r2 / (rc * rc)).exp());
    u_over_r * DVec2::new(-d.y, d.x)
}

/// The fraction of a Lamb–Oseen vortex's circulation inside radius r: 1 − exp(−r²/rc²).
fn enclosed_fraction(r: f64, rc: f64) -> f64 {
    1.0 - (-(r * r) / (rc * rc)).exp()
}

/// Two Lamb–Oseen vortices, ccw at (0.5, 0.1) and cw at (1.0, 0.1), rc = 0.04 m,
/// |Γ| = 0.05 m²/s, on a 0.005 m grid over [0, 1.5] × [0, 0.2].
///
/// Expected circulation: for an axisymmetric vortex with angular velocity Ω(r) = u_θ/r the
/// strain is rΩ′ and ω = 2Ω + rΩ′, so W = (rΩ′)² − ω² < 0 exactly where du_θ/dr > 0, i.e.
/// inside the radius of peak velocity, r < 1.1209 rc, which encloses 1 − e^(−1.2564) =
/// 71.5 % of Γ. The threshold W < −0.2 σ_W trims the fringe where W → 0, so the detected
/// circulation must lie below 71.5 %. The threshold trims a little: σ_W over this mostly
/// quiet box is ≈ 0.091 ω0² (ω0 = Γ/(π rc²); ∫W² dA = 0.768 rc² ω0⁴ per vortex, by
/// quadrature of the exact profile, spread over the 0.3 m² box), so W < −0.2 σ_W ≈
/// −0.018 ω0² holds for r < 1.082 rc, which encloses 1 − e^(−1.082²) = 69.0 % of Γ. We
/// require 66 %–72 % of |Γ| (±3 %: the grid's staircase edge and central differences;
/// measured 69.6 %), the equivalent radius within 1.082 rc ± one spacing, and the
/// circulation to match the fraction enclosed by that radius within 10 % (a disc).
/// Centres: within one grid spacing (the region is symmetric about the true centre up to
/// the other vortex's weak field and the grid's offset).
#[test]
fn lamb_oseen_pair_gives_two_eddies_of_the_right_sense_centre_and_circulation() {
    let (rc, gamma, h) = (0.04, 0.05, 0.005);
    let (c1, c2) = (DVec2::new(0.5, 0.1), DVec2::new(1.0, 0.1));
    let grid = VelocityGrid::from_fn(h, DVec2::ZERO, DVec2::new(1.5, 0.2), |x| {
        lamb_oseen(x, c1, gamma, rc) + lamb_oseen(x, c2, -gamma, rc)
    });
    assert_eq!((grid.nx(), grid.ny()), (301, 41));
    // Vorticity at the centre node: ω0 = Γ/(π rc²) within 2 % (central differences over
    // h = rc/8 underestimate the Gaussian peak by about (h/rc)²/3 ≈ 0.5 %).
    let omega0 = gamma / (PI * rc * rc);
    let w_centre = grid.vorticity(100, 20).unwrap();
    assert!(
        (w_centre / omega0 - 1.0).abs() < 0.02,
        "ω(centre) = {w_centre}, ω0 = {omega0}"
    );

    let eddies = detect_eddies(&grid, &EddyParams::default());
    assert_eq!(eddies.len(), 2, "{eddies:#?}");
    let expect = [
        (c1, Rotation::CounterClockwise, 1.0),
        (c2, Rotation::Clockwise, -1.0),
    ];
    for (e, (c, rot, sign)) in eddies.iter().zip(expect) {
        println!(
            "eddy at {:?}: Γ = {:.5} ({:.1} % of |Γ|), radius {:.4} m = {:.3} rc, {} cells",
            e.centre,
            e.circulation,
            100.0 * e.circulation.abs() / gamma,
            e.radius,
            e.radius / rc,
            e.cells
        );
        assert!(e.centre.distance(c) < h, "centre {:?} vs {c:?}", e.centre);
        assert_eq!(e.rotation, rot);
        assert!(e.circulation * sign > 0.0);
        let fraction = e.circulation.abs() / gamma;
        assert!((0.66..0.72).contains(&fraction), "fraction {fraction}");
        let disc = enclosed_fraction(e.radius, rc);
        assert!(
            (fraction / disc - 1.0).abs() < 0.10,
            "fraction {fraction} vs disc {disc}"
        );
        assert!((e.radius - 1.082 * rc).abs() < h, "radius {}", e.radius);
        assert!((e.area - e.cells as f64 * h * h).abs() < 1e-12);
        assert_eq!(e.peak_vorticity.signum(), sign);
    }
}

/// A uniform flow has no velocity gradient, and a pure shear u = γ y has W = γ² − γ² = 0:
/// neither has a rotation-dominated region, so no eddy (exactly: the rounding-level floor
/// of the threshold keeps W ≈ ±1e-16 γ² from counting).
#[test]
fn uniform_and_shear_flows_have_no_eddy() {
    let (lower, upper) = (DVec2::ZERO, DVec2::new(1.5, 0.2));
    let uniform = VelocityGrid::from_fn(0.005, lower, upper, |_| DVec2::new(0.3, -0.1));
    assert!(detect_eddies(&uniform, &EddyParams::default()).is_empty());
    for gamma in [0.7, -3.0] {
        let shear = VelocityGrid::from_fn(0.005, lower, upper, |x| DVec2::new(gamma * x.y, 0.0));
        // Its vorticity is −γ everywhere inside, within rounding.
        assert!((shear.vorticity(10, 10).unwrap() + gamma).abs() < 1e-9);
        let params = EddyParams {
            min_cells: 1,
            ..EddyParams::default()
        };
        assert!(
            detect_eddies(&shear, &params).is_empty(),
            "shear γ = {gamma}"
        );
    }
}

/// A frame of particles on a square lattice (spacing d0) filling [0, 0.3] × [0, 0.2], with
/// a row of wall particles under it moving at an absurd speed (walls must be ignored).
fn lattice_frame(d0: f64, field: impl Fn(DVec2) -> DVec2) -> Frame {
    let mut pos = Vec::new();
    let mut kind = Vec::new();
    for j in -1..=20 {
        for i in 0..=30 {
            pos.push(DVec2::new(i as f64 * d0, j as f64 * d0));
            kind.push(match j {
                -1 => Kind::Wall,
                0..=5 => Kind::Solid,
                _ => Kind::Liquid,
            });
        }
    }
    let vel = pos
        .iter()
        .zip(&kind)
        .map(|(&p, &k)| {
            if k == Kind::Wall {
                DVec2::splat(100.0)
            } else {
                field(p)
            }
        })
        .collect();
    let n = pos.len();
    Frame {
        time: 0.0,
        step: 0,
        pos,
        vel,
        pressure: vec![0.0; n],
        kind,
        free_surface: vec![false; n],
        number_density: vec![0.0; n],
        concentration: vec![0.0; n],
        body: vec![sediment_mps_core::solver::NO_BODY; n],
        bodies: Vec::new(),
        probes: Vec::new(),
        grain_class: Vec::new(),
    }
}

/// The grid from a lattice of particles in solid-body rotation u = Ω ẑ × (x − c).
///
/// The MPS-weighted (Shepard) average reproduces a constant exactly and a linear field up
/// to |∇u| = Ω times the distance between the node and the weight centroid of its
/// neighbours. That distance is zero at lattice points and cell centres (symmetry) and
/// small elsewhere (measured: at most 0.08 d0 on this lattice; the weight's 1/r peak pulls
/// the centroid towards the nearest particle), so at nodes at least re from the lattice's
/// edges we require |u − u_exact| < 0.15 Ω d0. The vorticity from central differences of
/// that error over 2h can be off by up to 2·(0.15 Ω d0)/h = 0.2·(2Ω) at h = 0.0075 m, so
/// ω = 2Ω within 20 % (measured about 11 %). Nodes more than re above the top row
/// (y > 0.2 + 2.1 d0) must be empty, those inside non-empty.
#[test]
fn grid_from_a_lattice_frame_reproduces_solid_body_rotation_and_marks_empty_nodes() {
    let (d0, omega) = (0.01, 2.0);
    let c = DVec2::new(0.15, 0.1);
    let field = |x: DVec2| omega * DVec2::new(-(x.y - c.y), x.x - c.x);
    let frame = lattice_frame(d0, field);
    let re = 2.1 * d0;
    // 0.0075 m does not divide d0, so nodes fall at all offsets from the particles.
    let h = 0.0075;
    let grid = VelocityGrid::from_frame(&frame, h, re, DVec2::new(0.0, 0.0), DVec2::new(0.3, 0.3));
    let (mut max_err, mut max_omega_err, mut inside, mut empty_above) = (0.0f64, 0.0f64, 0, 0);
    for j in 0..grid.ny() {
        for i in 0..grid.nx() {
            let x = grid.node_position(i, j);
            let interior = x.x >= re && x.x <= 0.3 - re && x.y >= re && x.y <= 0.2 - re;
            if interior {
                let u = grid.velocity(i, j).expect("interior node is not empty");
                max_err = max_err.max((u - field(x)).length());
                inside += 1;
                if let Some(w) = grid.vorticity(i, j) {
                    max_omega_err = max_omega_err.max((w / (2.0 * omega) - 1.0).abs());
                }
            }
            if x.y > 0.2 + re {
                assert!(
                    grid.is_empty(i, j),
                    "node {x:?} above the fluid is not empty"
                );
                assert!(grid.vorticity(i, j).is_none());
                empty_above += 1;
            }
        }
    }
    println!(
        "max |u − u_exact| = {max_err:.5} m/s = {:.3} Ω d0",
        max_err / (omega * d0)
    );
    assert!(
        inside > 500 && empty_above > 200,
        "{inside} inside, {empty_above} above"
    );
    println!("max |ω/2Ω − 1| = {max_omega_err:.4}");
    assert!(max_err < 0.15 * omega * d0, "max error {max_err}");
    assert!(max_omega_err < 0.20, "max vorticity error {max_omega_err}");
    // The wall row under the lattice moves at 100 m/s: had it been averaged in, the bottom
    // nodes would be far off. Nodes at y = 0 see only fluid above and walls below.
    for i in 0..grid.nx() {
        let x = grid.node_position(i, 0);
        let u = grid.velocity(i, 0).expect("bottom node is not empty");
        assert!(
            (u - field(x)).length() < 3.0 * omega * d0,
            "bottom node {x:?}: {u}"
        );
    }
    // A linear field's constant part is reproduced exactly: a uniform flow, to rounding.
    let uniform = lattice_frame(d0, |_| DVec2::new(0.25, -0.05));
    let g = VelocityGrid::from_frame(&uniform, h, re, DVec2::ZERO, DVec2::new(0.3, 0.3));
    let u = g.velocity(20, 13).unwrap();
    assert!((u - DVec2::new(0.25, -0.05)).length() < 1e-12);
    assert!(detect_eddies(&g, &EddyParams::default()).is_empty());
}

/// A Lamb–Oseen vortex (rc = 4 d0) carried by the particles of the lattice, interpolated
/// and detected end to end: one eddy, counter-clockwise, centred within one grid spacing
/// (the lattice is symmetric about the vortex centre).
#[test]
fn grid_from_a_lattice_frame_finds_the_rotation_as_one_eddy() {
    let d0 = 0.01;
    let c = DVec2::new(0.15, 0.1);
    let frame = lattice_frame(d0, |x| lamb_oseen(x, c, 0.05, 0.04));
    let grid = VelocityGrid::from_frame(&frame, 0.005, 2.1 * d0, DVec2::ZERO, DVec2::new(0.3, 0.3));
    let eddies = detect_eddies(&grid, &EddyParams::default());
    assert_eq!(eddies.len(), 1, "{eddies:#?}");
    assert_eq!(eddies[0].rotation, Rotation::CounterClockwise);
    assert!(
        eddies[0].centre.distance(c) < 0.005,
        "{:?}",
        eddies[0].centre
    );
}

fn eddy(x: f64, y: f64, rotation: Rotation, strength: f64) -> Eddy {
    let sign = if rotation == Rotation::CounterClockwise {
        1.0
    } else {
        -1.0
    };
    let radius: f64 = 0.04;
    Eddy {
        centre: DVec2::new(x, y),
        rotation,
        circulation: sign * strength,
        area: PI * radius * radius,
        radius,
        cells: 50,
        peak_vorticity: sign * 10.0,
    }
}

/// Synthetic eddies over five frames (axis x = 0.77 m): first a lone left eddy, then its
/// mirror partner (→ A, A', the lone one's id keeping its name back to the first frame), a
/// noise eddy that never pairs, then a second symmetric pair nearer the axis (→ B, B'),
/// everything drifting by a centimetre or two a frame (< the 0.05 m matching distance).
#[test]
fn tracker_keeps_ids_and_names_a_then_b_pairs() {
    use Rotation::{Clockwise as Cw, CounterClockwise as Ccw};
    // Naming order and id matching; persistence is tested on its own below.
    let mut tracker = EddyTracker::new(TrackerParams {
        min_frames: 1,
        ..TrackerParams::default()
    });
    let frames: Vec<(f64, Vec<Eddy>)> = vec![
        (0.1, vec![eddy(0.56, 0.10, Cw, 0.02)]),
        (
            0.2,
            vec![eddy(0.55, 0.11, Cw, 0.03), eddy(0.99, 0.11, Ccw, 0.03)],
        ),
        (
            0.3,
            vec![
                eddy(0.54, 0.12, Cw, 0.04),
                eddy(1.00, 0.12, Ccw, 0.04),
                eddy(0.20, 0.05, Ccw, 0.01),
            ],
        ),
        (
            0.6,
            vec![
                eddy(0.53, 0.13, Cw, 0.04),
                eddy(0.68, 0.08, Ccw, 0.02),
                eddy(0.86, 0.08, Cw, 0.02),
                eddy(1.01, 0.13, Ccw, 0.04),
            ],
        ),
        (
            0.7,
            vec![
                // Listed in another order: matching must not depend on it.
                eddy(1.02, 0.14, Ccw, 0.04),
                eddy(0.87, 0.09, Cw, 0.02),
                eddy(0.52, 0.14, Cw, 0.04),
                eddy(0.67, 0.09, Ccw, 0.02),
            ],
        ),
    ];
    for (t, e) in frames {
        tracker.push(t, e);
    }
    let id = |name: &str| tracker.id_of(name).unwrap_or_else(|| panic!("no {name}"));
    let (a, a2, b, b2) = (id("A"), id("A'"), id("B"), id("B'"));
    let f = tracker.frames();
    // The lone eddy of the first frame is A (the same id throughout).
    assert_eq!(f[0].eddies[0].id, a);
    for frame in &f[1..] {
        let ids: Vec<u64> = frame.eddies.iter().map(|t| t.id).collect();
        assert!(
            ids.contains(&a) && ids.contains(&a2),
            "t = {}: {ids:?}",
            frame.time
        );
    }
    // The noise eddy at x = 0.2 has an id but no name.
    let noise = f[2].eddies.iter().find(|t| t.eddy.centre.x < 0.3).unwrap();
    assert_eq!(tracker.name_of(noise.id), None);
    assert!(![a, a2, b, b2].contains(&noise.id));
    // B/B' appear at t = 0.6 and keep their ids at 0.7.
    for frame in &f[3..] {
        let find = |id: u64| frame.eddies.iter().find(|t| t.id == id).unwrap().eddy;
        assert!(find(b).centre.x < 0.77 && find(b2).centre.x > 0.77);
        assert!(find(b).centre.x > find(a).centre.x && find(b2).centre.x < find(a2).centre.x);
        assert_eq!(find(b).rotation, Ccw);
        assert_eq!(find(a).rotation, Cw);
    }
    let named = tracker.named();
    let names = |k: usize| named[k].eddies.iter().map(|(n, _)| *n).collect::<Vec<_>>();
    assert_eq!(names(0), vec!["A"]);
    assert_eq!(names(2), vec!["A", "A'"]);
    assert_eq!(names(4), vec!["A", "A'", "B", "B'"]);
    assert_eq!(named[4].time, 0.7);
    assert_eq!(named[4].eddies[0].1.centre, DVec2::new(0.52, 0.14));

    // The CSV: a header and one row per tracked eddy and frame.
    let dir = std::env::temp_dir().join(format!("sediment_mps_analysis_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("eddies.csv");
    write_eddies_csv(&path, &tracker).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("time_s,id,name,x_m,y_m,rotation,circulation_m2_s,radius_m")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 1 + 2 + 3 + 4 + 4);
    assert!(rows.iter().all(|r| r.len() == 8));
    let row = rows.iter().find(|r| r[0] == "0.7" && r[2] == "B'").unwrap();
    assert_eq!(
        (row[3], row[4], row[5], row[6], row[7]),
        ("0.87", "0.09", "cw", "-0.02", "0.04")
    );
    assert!(rows.iter().any(|r| r[2].is_empty() && r[5] == "ccw"));
    std::fs::remove_dir_all(&dir).unwrap();

    // An unwritable path: the error names it.
    let bad = dir.join("no/such/dir/eddies.csv");
    let err = write_eddies_csv(&bad, &tracker).unwrap_err();
    assert!(
        format!("{err:#}").contains(&bad.display().to_string()),
        "{err:#}"
    );
}

/// Eddies that move further than the matching distance, or change sense, get new ids; an
/// inner pair does not become B while A/A' are gone, and a pair that appears first near the
/// axis is A (names go by order of appearance, not by position).
#[test]
fn tracker_starts_new_ids_for_jumps_and_sense_changes() {
    use Rotation::{Clockwise as Cw, CounterClockwise as Ccw};
    // Naming order and id matching; persistence is tested on its own below.
    let mut tracker = EddyTracker::new(TrackerParams {
        min_frames: 1,
        ..TrackerParams::default()
    });
    tracker.push(
        0.0,
        vec![eddy(0.60, 0.1, Cw, 0.02), eddy(0.94, 0.1, Ccw, 0.02)],
    );
    let first: Vec<u64> = tracker.frames()[0].eddies.iter().map(|t| t.id).collect();
    // Left one jumps 0.1 m, right one flips sense.
    tracker.push(
        0.1,
        vec![eddy(0.50, 0.1, Cw, 0.02), eddy(0.94, 0.1, Cw, 0.02)],
    );
    let second: Vec<u64> = tracker.frames()[1].eddies.iter().map(|t| t.id).collect();
    assert!(
        second.iter().all(|id| !first.contains(id)),
        "{first:?} → {second:?}"
    );
    assert_eq!(tracker.id_of("A"), Some(first[0]));
    assert_eq!(tracker.id_of("A'"), Some(first[1]));
    // A/A' are gone: a new inner pair is not B.
    tracker.push(
        0.2,
        vec![eddy(0.70, 0.1, Ccw, 0.02), eddy(0.84, 0.1, Cw, 0.02)],
    );
    assert_eq!(tracker.id_of("B"), None);
}

/// A pair that lasts fewer than `min_frames` frames, or that is weak next to the strongest
/// eddy of its frame, is not named; a strong pair that lasts is named A/A'.
#[test]
fn tracker_names_only_lasting_strong_pairs() {
    use Rotation::{Clockwise as Cw, CounterClockwise as Ccw};
    let params = TrackerParams::default();
    assert_eq!((params.min_frames, params.min_strength_fraction), (5, 0.25));
    let mut tracker = EddyTracker::new(params);
    // A brief strong pair (2 frames) at the hopper walls, then gone.
    for k in 0..2 {
        let t = 0.01 * k as f64;
        tracker.push(
            t,
            vec![eddy(0.55, 0.16, Cw, 0.2), eddy(0.99, 0.16, Ccw, 0.2)],
        );
    }
    // A lasting strong pair further out, with a weak symmetric noise pair beside it.
    for k in 2..10 {
        let t = 0.01 * k as f64;
        tracker.push(
            t,
            vec![
                eddy(0.47, 0.12, Cw, 0.2),
                eddy(0.70, 0.05, Ccw, 0.03),
                eddy(0.84, 0.05, Cw, 0.03),
                eddy(1.07, 0.12, Ccw, 0.2),
            ],
        );
    }
    let last = tracker.named().pop().unwrap();
    let names: Vec<(&str, f64)> = last.eddies.iter().map(|(n, e)| (*n, e.centre.x)).collect();
    assert_eq!(
        names,
        vec![("A", 0.47), ("A'", 1.07)],
        "the weak inner pair stays unnamed"
    );
    // The brief pair at 0.55/0.99 was never named.
    assert!(tracker.named()[0].eddies.is_empty());
}

/// A named eddy whose detection jumps further than the matching distance gets a new id;
/// once its old id is lost for good (unseen for more than `max_gap_frames`) and the new
/// eddy has lasted `min_frames` and mirrors its living partner, the name passes to it (as
/// under `quiet-calibrated` in the paper's case, where A's centre jumped 6 cm at 0.21 s).
/// In the frames where the two were seen together the name stays the old one's, so no
/// frame has two A's. A lone eddy that mirrors nothing, or one too weak, takes no name.
#[test]
fn a_lost_named_eddy_passes_its_name_to_the_one_that_mirrors_its_partner() {
    use Rotation::{Clockwise as Cw, CounterClockwise as Ccw};
    let params = TrackerParams::default();
    assert_eq!((params.min_frames, params.max_gap_frames), (5, 3));
    let mut tracker = EddyTracker::new(params);
    let mut t = 0.0;
    let mut push = |tracker: &mut EddyTracker, eddies: Vec<Eddy>| {
        t += 0.01;
        tracker.push(t, eddies);
    };
    let (old, new) = (eddy(0.55, 0.16, Cw, 0.2), eddy(0.48, 0.16, Cw, 0.2));
    let partner = eddy(0.99, 0.16, Ccw, 0.2);
    for _ in 0..6 {
        push(&mut tracker, vec![old, partner]);
    }
    let (a, a2) = (tracker.id_of("A").unwrap(), tracker.id_of("A'").unwrap());
    // A new eddy 7 cm from A (beyond 5 cm and its 4 cm radius) beside it for two frames;
    // a strong cw eddy that mirrors nothing and a weak one that does, on the left too.
    let others = [eddy(0.40, 0.05, Cw, 0.2), eddy(0.60, 0.08, Cw, 0.01)];
    for _ in 0..2 {
        push(&mut tracker, vec![old, new, others[0], others[1], partner]);
    }
    // Then A is gone: its id is lost after more than three frames unseen, and the name
    // passes in the fifth (frame 12).
    for k in 0..4 {
        push(&mut tracker, vec![new, others[0], others[1], partner]);
        assert_eq!(tracker.id_of("A"), Some(a), "frame {k} after the jump");
    }
    push(&mut tracker, vec![new, others[0], others[1], partner]);
    let successor = tracker.id_of("A").unwrap();
    assert_ne!(successor, a);
    assert_eq!(tracker.id_of("A'"), Some(a2));
    let named = tracker.named();
    let names = |k: usize| -> Vec<(&str, f64)> {
        named[k]
            .eddies
            .iter()
            .map(|(n, e)| (*n, e.centre.x))
            .collect()
    };
    for k in 0..8 {
        assert_eq!(names(k), vec![("A", 0.55), ("A'", 0.99)], "frame {k}");
    }
    for k in 8..13 {
        assert_eq!(names(k), vec![("A", 0.48), ("A'", 0.99)], "frame {k}");
    }
    assert_eq!(tracker.name_of(a), Some("A"));
    assert_eq!(
        (tracker.name_in(successor, 7), tracker.name_in(successor, 8)),
        (None, Some("A"))
    );
}
