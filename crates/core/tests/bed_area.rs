//! The 3-D bed-area measures on constructed particle sets with known answers: a square
//! layer on the bed (its map, footprint, centroid and spread), a cloud in mid-water (all
//! suspended), a surge of known reach in each direction, and water against each wall.

use glam::DVec3;
use sediment_mps_core::analysis::{BedArea, REACH_DIRECTIONS, bed_area_state};
use sediment_mps_core::solver::Kind;
use sediment_mps_core::stream::Frame;

const D0: f64 = 0.01;
/// A tank 40 × 20 × 30 d0 (x, y, z).
const TANK: DVec3 = DVec3::new(0.40, 0.20, 0.30);

/// Particles at the lattice sites (i, j, k) that `kind` gives a phase, each liquid one with
/// concentration `c_liquid`.
fn frame(kind: &dyn Fn(usize, usize, usize) -> Option<Kind>, c_liquid: f64) -> Frame<DVec3> {
    let mut f = Frame::<DVec3>::empty(0.5, 50);
    for i in 0..40 {
        for j in 0..20 {
            for k in 0..30 {
                let Some(phase) = kind(i, j, k) else { continue };
                let p = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * D0;
                f.pos.push(p);
                f.kind.push(phase);
                f.concentration
                    .push(if phase == Kind::Solid { 1.0 } else { c_liquid });
            }
        }
    }
    let n = f.pos.len();
    f.vel = vec![DVec3::ZERO; n];
    f.pressure = vec![0.0; n];
    f.free_surface = vec![false; n];
    f.number_density = vec![0.0; n];
    f
}

#[test]
fn a_square_layer_has_its_map_footprint_and_spread() {
    // Columns 10..30 in x, 5..15 in z, two particles thick: 400 solids.
    let f = frame(
        &|i, j, k| ((10..30).contains(&i) && (5..15).contains(&k) && j < 2).then_some(Kind::Solid),
        0.0,
    );
    let s = bed_area_state(&f, D0, TANK, 2650.0);
    assert_eq!(s.solids, 400);
    assert_eq!(s.suspended_fraction, 0.0);
    assert_eq!((s.map.nx, s.map.nz), (40, 30));
    for iz in 0..30 {
        for ix in 0..40 {
            let inside = (10..30).contains(&ix) && (5..15).contains(&iz);
            let expect = if inside { 2.0 * D0 } else { 0.0 };
            assert!((s.map.at(ix, iz) - expect).abs() < 1e-12, "({ix}, {iz})");
        }
    }
    // 200 cells of d0².
    assert!((s.map.covered_area() - 200.0 * D0 * D0).abs() < 1e-12);
    assert!((s.map.max() - 2.0 * D0).abs() < 1e-12);
    let [cx, cz] = s.centroid.unwrap();
    assert!(
        (cx - 0.2).abs() < 1e-12 && (cz - 0.1).abs() < 1e-12,
        "{cx} {cz}"
    );
    // A uniform strip of n columns: standard deviation d0 sqrt((n² − 1)/12).
    let sd = |n: f64| D0 * ((n * n - 1.0) / 12.0).sqrt();
    let [sx, sz] = s.spread.unwrap();
    assert!((sx - sd(20.0)).abs() < 1e-12 && (sz - sd(10.0)).abs() < 1e-12);
    // 5–95 % in z of 400 particles, 40 to a z column (nearest rank 20 and 379 of 0–399):
    // the first column (z = 0.055) and the last (0.145).
    let [a, b] = s.footprint_z.unwrap();
    assert!(
        (a - 0.055).abs() < 1e-12 && (b - 0.145).abs() < 1e-12,
        "{a} {b}"
    );
}

#[test]
fn a_cloud_in_mid_water_is_all_suspended_and_sets_no_reach() {
    let f = frame(
        &|i, j, k| {
            if (15..25).contains(&i) && (8..12).contains(&j) && (10..20).contains(&k) {
                Some(Kind::Solid)
            } else if j < 16 {
                Some(Kind::Liquid)
            } else {
                None
            }
        },
        0.02,
    );
    let s = bed_area_state(&f, D0, TANK, 2650.0);
    assert_eq!(s.suspended_fraction, 1.0);
    assert!(s.footprint_x.is_none() && s.centroid.is_none());
    assert_eq!(s.map.covered_area(), 0.0);
    assert!(s.reach.is_none(), "no solid within 2 d0 of the bed");
    // 400 solids displace liquid: the mean c over the liquid is its own 0.02.
    assert!((s.water_concentration - 0.02).abs() < 1e-12);
    // Water 16 layers deep: its top particle at 15.5 d0 against every wall.
    for (w, r) in s.run_up.iter().enumerate() {
        assert!((r.unwrap() - 0.155).abs() < 1e-12, "wall {w}: {r:?}");
    }
}

#[test]
fn a_surge_reaches_as_far_as_it_runs_in_each_direction() {
    // A cross of bed solids about the centre line of a tank 41 × 31 d0, through the
    // particle (20, 0, 15): arms along +x to i = 35 and along −x to i = 8, along +z to
    // k = 27 and along −z to k = 4. With the two outermost of each direction dropped, the
    // reach is the third from the arm's end.
    let f = frame(
        &|i, j, k| {
            let arm_x = k == 15 && (8..=35).contains(&i);
            let arm_z = i == 20 && (4..=27).contains(&k);
            (j == 0 && (arm_x || arm_z)).then_some(Kind::Solid)
        },
        0.0,
    );
    let s = bed_area_state(&f, D0, DVec3::new(0.41, 0.20, 0.31), 2650.0);
    let reach = s.reach.unwrap();
    // Centre at (0.205, 0.155); particle centres at (i + 0.5) d0.
    let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
    assert!(near(reach[0], 0.335 - 0.205), "+x {}", reach[0]);
    assert!(near(reach[4], 0.205 - 0.105), "−x {}", reach[4]);
    assert!(near(reach[2], 0.255 - 0.155), "+z {}", reach[2]);
    assert!(near(reach[6], 0.155 - 0.065), "−z {}", reach[6]);
    // No solid on a diagonal bearing.
    for k in [1, 3, 5, 7] {
        assert_eq!(reach[k], 0.0, "direction {k}");
    }
    assert_eq!(reach.len(), REACH_DIRECTIONS);
}

#[test]
fn run_up_is_kept_at_its_highest_over_the_run() {
    let mut area = BedArea::new(D0, TANK, 2650.0);
    // Water 10 deep, then a wave 18 deep at the x = 0 wall, away from the z walls, then
    // 10 deep again.
    let depth = |left: usize| {
        move |i: usize, j: usize, k: usize| {
            let top = if i < 2 && (10..20).contains(&k) {
                left
            } else {
                10
            };
            (j < top).then_some(Kind::Liquid)
        }
    };
    for left in [10, 18, 10] {
        area.observe(&frame(&depth(left), 0.0));
    }
    let u = &area.record().run_up;
    assert!((u.x0_m.unwrap() - 0.175).abs() < 1e-12, "{u:?}");
    for r in [u.x_l_m, u.z0_m, u.z_b_m] {
        assert!((r.unwrap() - 0.095).abs() < 1e-12, "{u:?}");
    }
    assert!(area.record().bed_impact_s.is_none() && area.record().reach.is_empty());
}
