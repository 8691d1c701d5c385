//! Hydrostatic pressure in 3-D: `hydrostatic-3d.toml`, a column of water 20 cm wide, 10 cm
//! broad and 15 cm deep at rest in a 3-D tank (d0 = 1 cm, 11 096 particles with the
//! walls), stepped by the same solver as every 2-D case, in three dimensions
//! (`Solver<DVec3>`). The pressure averaged over the run's second half in horizontal bands
//! at least 3 d0 from every wall, at five depths from 3 to 12 cm under the still-water
//! level, against ρ g h; the column must also stay put, as the 2-D column must.

use crate::scenario::Scenario;
use crate::solver::{Kind, Solver, State};
use crate::validation::{CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance};
use glam::DVec3;

pub const CASE: crate::validation::Case = crate::validation::Case {
    id: "hydrostatic-3d",
    title: "Hydrostatic pressure in a 3-D column at rest",
    scenario: "hydrostatic-3d",
    run,
};

/// p against ρ g h, the worst of the five depths.
pub const PRESSURE: Criterion = Criterion {
    quantity: "hydrostatic pressure in 3-D, worst |p/ρgh − 1| of 5 depths (3–12 cm)",
    unit: "",
    tolerance: Tolerance::AtMost(0.05),
    tolerance_source: "the hydrostatic benchmark's tolerance (5 %), as in 2-D",
    known_gap: Some("docs/three-d.md"),
};

/// The same reading against a bound that catches a broken 3-D solve (a column that sags or
/// a pressure that is off by a layer: ρ g d0 is a third of ρ g h at 3 cm).
pub const PRESSURE_BOUND: Criterion = Criterion {
    quantity: "hydrostatic pressure in 3-D, worst |p/ρgh − 1| of 5 depths (regression bound)",
    unit: "",
    tolerance: Tolerance::AtMost(0.10),
    tolerance_source: "twice the 5 % tolerance: the shallowest depth reads 5–8 % low (docs/three-d.md); a layer's error would read 33 %",
    known_gap: None,
};

/// The column's centre of mass, how far it wanders (in d0).
pub const DRIFT: Criterion = Criterion {
    quantity: "largest drift of the 3-D column's centre of mass",
    unit: "d0",
    tolerance: Tolerance::AtMost(0.5),
    tolerance_source: "half a particle, as in 2-D: a column at rest does not move",
    known_gap: None,
};

/// The column's highest particle, how far above the still-water level it rises (in d0).
pub const RISE: Criterion = Criterion {
    quantity: "highest liquid particle above the 3-D still-water level",
    unit: "d0",
    tolerance: Tolerance::AtMost(2.0),
    tolerance_source: "two particles, as in 2-D: a particle thrown higher is a splash in still water",
    known_gap: None,
};

/// Depths (m) under the still-water level at which the pressure is read.
const DEPTHS: [f64; 5] = [0.03, 0.05, 0.08, 0.10, 0.12];

/// Simulated time between two samples of the column (s).
const SAMPLE_EVERY: f64 = 0.01;

/// The still-water level: the liquid's volume (each particle a d0³ cell) over the tank's
/// floor, which does not depend on which particles are flagged free surface.
fn still_water_level(state: &State<DVec3>, d0: f64, floor: f64) -> f64 {
    let liquid = state
        .particles
        .kind
        .iter()
        .filter(|&&k| k == Kind::Liquid)
        .count();
    liquid as f64 * d0 * d0 * d0 / floor
}

fn centre_of_mass(state: &State<DVec3>) -> DVec3 {
    let p = &state.particles;
    let (mut s, mut n) = (DVec3::ZERO, 0.0);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Liquid {
            s += p.pos[i];
            n += 1.0;
        }
    }
    s / n
}

/// What the case reads off one run of the column.
struct Column {
    /// (mean h, mean p) at each of [`DEPTHS`].
    profile: Vec<(f64, f64)>,
    drift: f64,
    rise: f64,
}

/// Runs the column to `end` and samples it every [`SAMPLE_EVERY`] from `from`.
fn measure(sc: &Scenario, from: f64, end: f64) -> anyhow::Result<Column> {
    let d0 = sc.physics.d0;
    let (width, breadth) = (sc.tank.width, sc.tank.breadth.unwrap_or(0.0));
    let setup = sc.setup_in::<DVec3>();
    let mut solver = Solver::new(setup.params);
    let mut state = setup.state;
    let c0 = centre_of_mass(&state);
    let mut sums = vec![(0.0, 0.0, 0usize); DEPTHS.len()];
    let (mut drift, mut rise) = (0.0f64, f64::MIN);
    let mut next = 0.0;
    while state.time < end - 1e-9 {
        solver
            .step(&mut state)
            .map_err(|e| anyhow::anyhow!("{}: the run failed: {e}", CASE.scenario))?;
        if state.time + 1e-9 < next {
            continue;
        }
        next += SAMPLE_EVERY;
        let level = still_water_level(&state, d0, width * breadth);
        drift = drift.max((centre_of_mass(&state) - c0).length() / d0);
        let p = &state.particles;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Liquid {
                continue;
            }
            let x = p.pos[i];
            rise = rise.max((x.y - level) / d0);
            let inside = x.x > 3.0 * d0
                && x.x < width - 3.0 * d0
                && x.z > 3.0 * d0
                && x.z < breadth - 3.0 * d0;
            if state.time < from - 1e-9 || !inside {
                continue;
            }
            let h = level - x.y;
            for (s, depth) in sums.iter_mut().zip(DEPTHS) {
                if (h - depth).abs() <= d0 {
                    s.0 += h;
                    s.1 += p.pressure[i];
                    s.2 += 1;
                }
            }
        }
    }
    let mut profile = Vec::with_capacity(DEPTHS.len());
    for (s, depth) in sums.iter().zip(DEPTHS) {
        anyhow::ensure!(s.2 > 100, "too few samples ({}) at depth {depth} m", s.2);
        profile.push((s.0 / s.2 as f64, s.1 / s.2 as f64));
    }
    Ok(Column {
        profile,
        drift,
        rise,
    })
}

fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let sc = opts.scenario(CASE.scenario)?;
    let rho_g = sc.physics.density_liquid * sc.physics.gravity[1].abs();
    // Quick: 0.3 s, read over its last 0.2 s; full: the file's 1 s, read over its second half.
    let end = opts.pick(0.3, sc.time.end);
    let from = opts.pick(0.1, 0.5 * sc.time.end);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()?;
    let column = pool.install(|| measure(&sc, from, end))?;
    let worst = column
        .profile
        .iter()
        .map(|&(h, p)| (p / (rho_g * h) - 1.0).abs())
        .fold(0.0, f64::max);
    let deepest = DEPTHS[DEPTHS.len() - 1] + 0.03;
    Ok(CaseOutput {
        readings: vec![
            PRESSURE.check(Reference::new(0.0, "hydrostatics, p = ρ g h"), worst),
            PRESSURE_BOUND.check(Reference::new(0.0, "hydrostatics, p = ρ g h"), worst),
            DRIFT.check(Reference::new(0.0, "at rest"), column.drift),
            RISE.check(Reference::new(0.0, "a flat surface"), column.rise),
        ],
        plot: Some(Plot {
            title: format!("Hydrostatic pressure in 3-D (mean over t = {from:.1}–{end:.1} s)"),
            x_label: "depth h under the still-water level (m)".into(),
            y_label: "pressure (Pa)".into(),
            lines: vec![
                Line::new("model (3-D)", Style::Model, column.profile),
                Line::new(
                    "ρ g h",
                    Style::Theory,
                    vec![(0.0, 0.0), (deepest, rho_g * deepest)],
                ),
            ],
        }),
        notes: vec![format!(
            "one run in three dimensions (Solver<DVec3>), sampled every {SAMPLE_EVERY} s over t = {from:.1}–{end:.1} s in bands at least 3 d0 from every wall; h from the still-water level (the liquid's volume over the tank's floor)"
        )],
    })
}
