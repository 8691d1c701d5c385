//! Hydrostatic pressure: `hydrostatic.toml`, a column of water 30 cm wide and 20 cm deep at
//! rest (d0 = 1 cm). The pressure averaged over the run's last second in horizontal bands
//! at least 5 d0 from the walls, at seven depths from 3 cm under the still-water level to
//! 3 cm over the bottom, against ρ g h, by the mean profile of five equally likely runs
//! (members). The column must also stay put: its centre of mass
//! within half a particle of its start, no particle above two particles over the surface.

use crate::solver::Kind;
use crate::stream::Frame;
use crate::validation::{
    CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance, completed,
};
use glam::DVec2;

pub const CASE: crate::validation::Case = crate::validation::Case {
    id: "hydrostatic",
    title: "Hydrostatic pressure in a column at rest",
    scenario: "hydrostatic",
    run,
};

/// p against ρ g h, the worst of the seven depths.
pub const PRESSURE: Criterion = Criterion {
    quantity: "hydrostatic pressure, worst |p/ρgh − 1| of 7 depths (3–17 cm)",
    unit: "",
    tolerance: Tolerance::AtMost(0.05),
    tolerance_source: "the hydrostatic benchmark's tolerance (5 %); ρ g d0/2 = 49 Pa is 16 % of ρgh at 3 cm, so a surface half a particle off fails it",
    known_gap: None,
};

/// The column's centre of mass, how far it wanders (in d0).
pub const DRIFT: Criterion = Criterion {
    quantity: "largest drift of the column's centre of mass",
    unit: "d0",
    tolerance: Tolerance::AtMost(0.5),
    tolerance_source: "half a particle: a column at rest does not move; a drift of a particle is a leak or a blow-up",
    known_gap: None,
};

/// Depths (m) under the still-water level at which the pressure is read.
const DEPTHS: [f64; 7] = [0.03, 0.05, 0.08, 0.10, 0.12, 0.15, 0.17];

/// The column's highest particle, how far above the still-water level it rises (in d0).
pub const RISE: Criterion = Criterion {
    quantity: "highest liquid particle above the still-water level",
    unit: "d0",
    tolerance: Tolerance::AtMost(2.0),
    tolerance_source: "two particles: a still surface's top row sits half a particle under the level; a particle thrown higher is a splash in still water",
    known_gap: None,
};

/// What the case measures on a run of a still column.
pub struct Column {
    /// (h, mean p) at each of [`DEPTHS`], averaged over the frames from `from`.
    pub profile: Vec<(f64, f64)>,
    /// The worst |p/ρgh − 1| of the profile.
    pub worst: f64,
    /// The largest drift of the liquid's centre of mass (d0).
    pub drift: f64,
    /// The highest rise of a liquid particle above the still-water level (d0).
    pub rise: f64,
}

impl Column {
    /// The readings of [`PRESSURE`], [`DRIFT`] and [`RISE`]: what the tests ask of any
    /// still column too.
    pub fn readings(&self) -> Vec<crate::validation::Reading> {
        vec![
            PRESSURE.check(Reference::new(0.0, "hydrostatics, p = ρ g h"), self.worst),
            DRIFT.check(Reference::new(0.0, "at rest"), self.drift),
            RISE.check(Reference::new(0.0, "a flat surface"), self.rise),
        ]
    }
}

/// Measures a still column of `width` (its liquid filling the tank's width) from the
/// frames from `from` on.
pub fn measure(
    run: &crate::simulation::CollectedRun,
    d0: f64,
    width: f64,
    rho_g: f64,
    from: f64,
) -> anyhow::Result<Column> {
    let frames: Vec<&Frame> = run
        .frames
        .iter()
        .map(|f| f.as_ref())
        .filter(|f| f.time >= from - 1e-9)
        .collect();
    let mut profile = Vec::new();
    for depth in DEPTHS {
        let (mut sum_p, mut sum_h, mut n) = (0.0, 0.0, 0usize);
        for f in &frames {
            let surface = still_water_level(f, d0, width);
            for i in 0..f.pos.len() {
                let p = f.pos[i];
                let h = surface - p.y;
                if f.kind[i] == Kind::Liquid
                    && p.x > 5.0 * d0
                    && p.x < width - 5.0 * d0
                    && (h - depth).abs() <= d0
                {
                    sum_p += f.pressure[i];
                    sum_h += h;
                    n += 1;
                }
            }
        }
        anyhow::ensure!(n > 100, "too few samples ({n}) at depth {depth} m");
        profile.push((sum_h / n as f64, sum_p / n as f64));
    }
    let com = |f: &Frame| {
        let (mut s, mut n) = (DVec2::ZERO, 0.0);
        for i in 0..f.pos.len() {
            if f.kind[i] == Kind::Liquid {
                s += f.pos[i];
                n += 1.0;
            }
        }
        s / n
    };
    let c0 = com(&run.frames[0]);
    let drift = run
        .frames
        .iter()
        .map(|f| (com(f) - c0).length() / d0)
        .fold(0.0, f64::max);
    let rise = run
        .frames
        .iter()
        .map(|f| {
            let level = still_water_level(f, d0, width);
            (0..f.pos.len())
                .filter(|&i| f.kind[i] == Kind::Liquid)
                .map(|i| (f.pos[i].y - level) / d0)
                .fold(f64::MIN, f64::max)
        })
        .fold(f64::MIN, f64::max);
    Ok(Column {
        worst: worst_departure(&profile, rho_g),
        profile,
        drift,
        rise,
    })
}

/// Members: equally likely runs of the column, member k with gravity scaled by
/// 1 + k·1e-9 (as the lock exchange's). Still water is not still in any scheme
/// (docs/step-map.md), so one run's mean pressure over a second is one sample of its noise:
/// runs that differ in rounding only read 0.015–0.053 at their worst depth (the paper's
/// scheme, 2026-12-17), across the 5 % tolerance. The case reads the members' mean profile.
const MEMBERS: usize = 5;

fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let sc = opts.scenario(CASE.scenario)?;
    let (d0, width) = (sc.physics.d0, sc.tank.width);
    let rho_g = sc.physics.density_liquid * sc.physics.gravity[1].abs();
    let end = sc.time.end;
    let from = end - 1.0;
    let mut columns = Vec::with_capacity(MEMBERS);
    for k in 0..MEMBERS {
        let mut member = sc.clone();
        member.physics.gravity[1] *= 1.0 + k as f64 * 1e-9;
        let run = crate::simulation::Simulation::new(member.setup()).run_collecting(opts.threads);
        completed(&run, CASE.scenario)?;
        columns.push(measure(&run, d0, width, rho_g, from)?);
    }
    let column = mean_column(&columns, rho_g);
    let deepest = DEPTHS[DEPTHS.len() - 1] + 0.03;
    let each: Vec<String> = columns.iter().map(|c| format!("{:.4}", c.worst)).collect();
    Ok(CaseOutput {
        readings: column.readings(),
        plot: Some(Plot {
            title: format!("Hydrostatic pressure (mean over the last second of {MEMBERS} members)"),
            x_label: "depth h under the still-water level (m)".into(),
            y_label: "pressure (Pa)".into(),
            lines: vec![
                Line::new("model", Style::Model, column.profile),
                Line::new(
                    "ρ g h",
                    Style::Theory,
                    vec![(0.0, 0.0), (deepest, rho_g * deepest)],
                ),
            ],
        }),
        notes: vec![
            format!(
                "mean over t = {from:.1}–{end:.1} s; h from the still-water level (the liquid's area over the tank's width), which does not depend on which particles are flagged free surface"
            ),
            format!(
                "the mean profile of {MEMBERS} members (gravity scaled by 1 + k·1e-9, k = 0–{}); the members alone read a worst |p/ρgh − 1| of {}; drift and rise are the members' largest",
                MEMBERS - 1,
                each.join(", ")
            ),
        ],
    })
}

/// The largest |p/ρgh − 1| of a profile of (h, p).
fn worst_departure(profile: &[(f64, f64)], rho_g: f64) -> f64 {
    profile
        .iter()
        .map(|&(h, p)| (p / (rho_g * h) - 1.0).abs())
        .fold(0.0, f64::max)
}

/// The members' mean pressure profile (depth by depth), its worst |p/ρgh − 1|, and their
/// largest drift and rise.
fn mean_column(columns: &[Column], rho_g: f64) -> Column {
    let n = columns.len() as f64;
    let profile: Vec<(f64, f64)> = (0..DEPTHS.len())
        .map(|d| {
            let h = columns.iter().map(|c| c.profile[d].0).sum::<f64>() / n;
            let p = columns.iter().map(|c| c.profile[d].1).sum::<f64>() / n;
            (h, p)
        })
        .collect();
    Column {
        worst: worst_departure(&profile, rho_g),
        profile,
        drift: columns.iter().map(|c| c.drift).fold(0.0, f64::max),
        rise: columns.iter().map(|c| c.rise).fold(0.0, f64::max),
    }
}

/// The still-water level of a frame: the liquid's area (each particle stands for a d0 × d0
/// cell) over the tank's width. An estimate from the flagged surface particles moves
/// 1–3 mm from run to run, 10 % of ρgh at 3 cm depth.
pub fn still_water_level(f: &Frame, d0: f64, width: f64) -> f64 {
    let liquid = f.kind.iter().filter(|&&k| k == Kind::Liquid).count();
    liquid as f64 * d0 * d0 / width
}
