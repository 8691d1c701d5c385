//! The 3-D solver against the 2-D one on a flow that is the same at every z:
//! `dam-break-periodic-3d.toml`, the dam break of `dam-break-3d.toml` (a = 10 cm) at
//! d0 = a/20 in a slab 7 columns broad whose breadth is a period, and the same scenario
//! with its breadth taken away, run in 2-D. The quick run takes d0 = a/10 (the slab still
//! 7 columns) and holds the front to a regression bound. The target is a dam break in a
//! channel one column wide with periodic or free-slip sides matching the 2-D run within 5 %;
//! the slab is the narrowest period the minimum-image convention allows (more than twice
//! the largest radius, 3.1 d0), so it is seven columns, not one (docs/three-d.md says why).
//!
//! Judged: the surge front Z = x/a at every frame with 1 ≤ T ≤ 3 (T = t √(2g/a)), the
//! worst |Z₃/Z₂ − 1|, and its speed dZ/dT there. Reported: the column's residual height at
//! the back wall (it moves in steps of d0 = a/10), and how much the slab's flow has of z in
//! it (the root-mean-square z velocity over that of the whole velocity, at the frames with
//! 1 ≤ T ≤ 3; 0 for a flow exactly the same at every z).

use super::dam_break::back_wall_height;
use crate::analysis::{least_squares_slope as slope, surge_front};
use crate::simulation::Simulation;
use crate::solver::Kind;
use crate::space::Vector;
use crate::stream::Frame;
use crate::validation::{
    Case, CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance, completed,
    linear_at, trim,
};
use glam::{DVec2, DVec3};
use std::sync::Arc;

pub const CASE: Case = Case {
    id: "dam-break-periodic-3d",
    title: "A dam break in a periodic 3-D slab against the 2-D run",
    scenario: "dam-break-periodic-3d",
    run,
};

/// The slab's front against the 2-D run's, frame by frame.
pub const FRONTS: Criterion = Criterion {
    quantity: "surge front Z = x/a of the periodic slab against the 2-D run, worst |Z₃/Z₂ − 1| over the frames with 1 ≤ T ≤ 3",
    unit: "",
    tolerance: Tolerance::AtMost(0.05),
    tolerance_source: "5 %: the one-column channel with periodic or free-slip sides must match the 2-D run within that",
    known_gap: None,
};

/// The same at d0 = a/10, as a regression bound.
pub const QUICK_FRONTS: Criterion = Criterion {
    quantity: "surge front Z = x/a of the periodic slab against the 2-D run at d0 = a/10, worst |Z₃/Z₂ − 1| over the frames with 1 ≤ T ≤ 3",
    unit: "",
    tolerance: Tolerance::AtMost(0.10),
    tolerance_source: "a regression bound, not the validation: at d0 = a/10 the two fronts differ by up to 5.3 % (0.6 % at a/20) when the test was written, and must not pass 10 %",
    known_gap: None,
};

/// The slab's front speed against the 2-D run's.
pub const SPEED: Criterion = Criterion {
    quantity: "front speed dZ/dT of the periodic slab, least squares over 1 ≤ T ≤ 3, against the 2-D run's",
    unit: "",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: "5 %, as for the reach, on the speed",
    known_gap: None,
};

/// The residual height at the back wall, reported.
pub const RESIDUAL: Criterion = Criterion {
    quantity: "residual height at the back wall h/a at the run's end, slab against the 2-D run",
    unit: "",
    tolerance: Tolerance::Reported,
    tolerance_source: "reported: the height moves in steps of d0 (a/20), so 5 % of it is under two particles",
    known_gap: None,
};

/// The share of z in the slab's velocities, reported.
pub const Z_SHARE: Criterion = Criterion {
    quantity: "root-mean-square z velocity of the slab's liquid over that of its whole velocity, frames with 1 ≤ T ≤ 3",
    unit: "",
    tolerance: Tolerance::Reported,
    tolerance_source: "reported: 0 for a flow exactly the same at every z; the particles' disorder gives them some",
    known_gap: None,
};

/// The front (in a) and the back wall's height (in a) at each frame, against T.
struct Series {
    front: Vec<(f64, f64)>,
    height: Vec<(f64, f64)>,
}

fn series<V: Vector>(frames: &[Arc<Frame<V>>], a: f64, d0: f64, scale: f64) -> Series {
    let at = |f: &Frame<V>| f.time * scale;
    Series {
        front: frames
            .iter()
            .map(|f| (at(f), surge_front(&f.pos, &f.kind, 2.1 * d0) / a))
            .collect(),
        height: frames
            .iter()
            .map(|f| (at(f), back_wall_height(f, d0, 2.1 * d0) / a))
            .collect(),
    }
}

/// √(Σ w²/Σ |u|²) over the liquid particles of the frames with 1 ≤ T ≤ 3.
fn z_share(frames: &[Arc<Frame<DVec3>>], scale: f64) -> f64 {
    let (mut zz, mut all) = (0.0, 0.0);
    for f in frames
        .iter()
        .filter(|f| (1.0..=3.0).contains(&(f.time * scale)))
    {
        for (v, k) in f.vel.iter().zip(&f.kind) {
            if *k == Kind::Liquid {
                zz += v.z * v.z;
                all += v.length_squared();
            }
        }
    }
    if all > 0.0 { (zz / all).sqrt() } else { 0.0 }
}

// Over 100 lines: the case reads top to bottom as its measurement: the two runs, the fronts frame by frame, the speeds, the reported readings, the plot and the notes.
fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let mut slab = opts.scenario(CASE.scenario)?;
    if opts.pick(true, false) {
        // Quick: twice the particle size, the slab still seven columns broad.
        slab.physics.d0 *= 2.0;
        slab.tank.breadth = slab.tank.breadth.map(|b| 2.0 * b);
        slab.validate(&format!("{} at twice its d0", CASE.scenario))?;
    }
    anyhow::ensure!(
        slab.dimensions == 3 && slab.tank.periodic_breadth,
        "{}: the case needs a 3-D scenario with tank.periodic_breadth = true",
        CASE.scenario
    );
    // The same scenario without its breadth: the 2-D run it must match.
    let plane = slab.without_breadth(&format!("{} in 2-D", CASE.scenario))?;
    let block = slab
        .blocks
        .first()
        .ok_or_else(|| anyhow::anyhow!("{}: no liquid block", CASE.scenario))?;
    let a = block.x[1] - block.x[0];
    let d0 = slab.physics.d0;
    let scale = (2.0 * slab.physics.gravity[1].abs() / a).sqrt();
    let run3 = Simulation::new(slab.setup_in::<DVec3>()).run_collecting(opts.threads);
    completed(&run3, CASE.scenario)?;
    let run2 = Simulation::new(plane.setup_in::<DVec2>()).run_collecting(opts.threads);
    completed(&run2, &format!("{} in 2-D", CASE.scenario))?;
    let s3 = series(&run3.frames, a, d0, scale);
    let s2 = series(&run2.frames, a, d0, scale);
    // The runs write their frames at the first step past each output time, which their
    // steps do not share: the 2-D front is interpolated to the slab's frames' times.
    let pairs: Vec<(f64, f64, f64)> = s3
        .front
        .iter()
        .filter(|(t, _)| (1.0..=3.0).contains(t))
        .filter_map(|&(t, z3)| linear_at(&s2.front, t).map(|z2| (t, z3, z2)))
        .collect();
    anyhow::ensure!(
        pairs.len() >= 10,
        "only {} frames of the slab in 1 ≤ T ≤ 3 fall within the 2-D run",
        pairs.len()
    );
    let worst = pairs
        .iter()
        .map(|&(_, z3, z2)| (z3 / z2 - 1.0).abs())
        .fold(0.0, f64::max);
    let fit = |pick: fn(&(f64, f64, f64)) -> f64| {
        slope(&pairs.iter().map(|s| (s.0, pick(s))).collect::<Vec<_>>())
    };
    let (speed3, speed2) = (fit(|s| s.1), fit(|s| s.2));
    let last = |s: &Series| s.height.last().map_or(f64::NAN, |h| h.1);
    let (h3, h2) = (last(&s3), last(&s2));
    let share = z_share(&run3.frames, scale);
    let plane_source = format!(
        "the 2-D run of the same scenario without its breadth ({} particles)",
        run2.frames.first().map_or(0, |f| f.pos.len())
    );
    let fronts = opts
        .pick(QUICK_FRONTS, FRONTS)
        .check(Reference::new(0.0, plane_source.clone()), worst);
    Ok(CaseOutput {
        readings: vec![
            fronts,
            SPEED.check(Reference::new(speed2, plane_source.clone()), speed3),
            RESIDUAL.check(Reference::new(h2, plane_source), h3),
            Z_SHARE.check(
                Reference::new(0.0, "a flow the same at every z"),
                share,
            ),
        ],
        plot: Some(Plot {
            title: "Dam break: a periodic 3-D slab against the 2-D run".into(),
            x_label: "T = t √(2g/a)".into(),
            y_label: "Z = x/a (front), h/a (height at the back wall)".into(),
            lines: vec![
                Line::new("3-D slab front Z", Style::Model, s3.front),
                Line::new("2-D front Z", Style::Reference, s2.front),
                Line::new("3-D slab residual height h/a", Style::Model, s3.height),
                Line::new("2-D residual height h/a", Style::Reference, s2.height),
            ],
        }),
        notes: vec![
            format!(
                "a = {a} m, d0 = a/{}, a slab of {} columns ({} m) periodic along z, {} particles; to T = {} ({} s); {} frames with 1 ≤ T ≤ 3 (the 2-D front interpolated to their times)",
                trim(a / d0),
                trim(slab.tank.breadth.unwrap_or(0.0) / d0),
                trim(slab.tank.breadth.unwrap_or(0.0)),
                run3.frames.first().map_or(0, |f| f.pos.len()),
                trim(slab.time.end * scale),
                trim(slab.time.end),
                pairs.len()
            ),
            format!(
                "front speed dZ/dT {} in the slab against {} in 2-D ({:+.1} %); the residual height {} a against {} a",
                trim(speed3),
                trim(speed2),
                100.0 * (speed3 / speed2 - 1.0),
                trim(h3),
                trim(h2)
            ),
            "seven columns, not one: a particle must see one image of each neighbour (the minimum-image convention), which needs a period over twice the largest radius (3.1 d0); a slab of one column would see its own images at d0, 2 d0 and 3 d0, which the neighbour lists do not hold (docs/three-d.md)".into(),
        ],
    })
}
