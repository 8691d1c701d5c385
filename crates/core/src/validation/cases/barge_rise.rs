//! The barge dump: `barge-dump.toml`, the paper's hopper as the hold of a split-hopper
//! barge with two pontoons, free in heave, its hold's bottom open at t = 0. The hold's
//! floor is the water surface, so only the hull displaces water: with its load the barge
//! floats at T0 = (M_hull + M_load)/(ρ B_wp), once the load has left at
//! T = M_hull/(ρ B_wp): it rises by the lost load's weight over ρ g B_wp (Archimedes; in
//! the file 9 cm, 2.78 cm and 6.22 cm). The barge heaves about its new draft once the load
//! has left the hold, with a period near 0.8 s and a swing that decays slowly or fast as
//! the scheme damps it. The run goes on to 4 s, and the level it settles to is read by a
//! damped-oscillation fit over t = 1–4 s, after the first swing
//! ([`crate::analysis::fit_damped_oscillation`]); the mean over t = 3–4 s is reported. (A
//! mean over t = 1–2 s of a 2 s run, the reading before, is one sample of a swing that has
//! not died out: in the paper's scheme the draft wanders 5 mm about its level until 4 s;
//! in the quiet schemes the first swing alone is 60 mm.)
//! The draft is the still-water level less the keel, the level from the fluid's area and
//! the hull's submerged area (as the floating box's).

use crate::scenario::BlockPhase;
use crate::solver::Kind;
use crate::stream::Frame;
use crate::validation::{
    Case, CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance, completed,
};

pub const CASE: Case = Case {
    id: "barge-rise",
    title: "The barge's rise as it dumps",
    scenario: "barge-dump",
    run,
};

/// The rise, from the draft with the load to the level the draft settles to.
pub const RISE: Criterion = Criterion {
    quantity: "the barge's rise once its load has left (T0 less the level of a damped-oscillation fit of the draft over t = 1–4 s)",
    unit: "mm",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: "5 %, the barge's rise's target; the quick run is the full one (4 s of a 5 k-particle case)",
    known_gap: None,
};

/// The level the draft settles to itself, against Archimedes' without the load.
pub const FINAL_DRAFT: Criterion = Criterion {
    quantity: "the level the draft settles to (the fit's), against Archimedes' without the load",
    unit: "mm",
    tolerance: Tolerance::Reported,
    tolerance_source: "reported: the rise above judges the same level against the same Archimedes, with the target's 5 % of the rise (3.1 mm); 5 % of the final draft would be 1.4 mm, tighter than the target",
    known_gap: None,
};

/// The mean draft over t = 3–4 s, against the same.
pub const WINDOW_MEAN: Criterion = Criterion {
    quantity: "mean draft over t = 3–4 s, against Archimedes' without the load",
    unit: "mm",
    tolerance: Tolerance::Reported,
    tolerance_source: "reported: it reads the level where the swing has died out by 3 s",
    known_gap: None,
};

/// The window of the mean (s).
/// The window of the fit (s); the mean is over its last second.
const WINDOW: [f64; 2] = [1.0, 4.0];

/// The hull's keel (its lowest particle less half a particle) and its draft in `f`: the
/// still-water level L, from the fluid's area A and the hull's submerged area
/// b_wp (L − y_k) over the tank's width w, L = (A − b_wp y_k)/(w − b_wp), less y_k.
fn keel_and_draft(f: &Frame, d0: f64, w: f64, b_wp: f64) -> (f64, f64) {
    let keel = (0..f.pos.len())
        .filter(|&i| f.body.get(i) == Some(&0) && f.kind[i] == Kind::Wall)
        .map(|i| f.pos[i].y)
        .fold(f64::INFINITY, f64::min)
        - 0.5 * d0;
    let area = f.kind.iter().filter(|k| k.is_fluid()).count() as f64 * d0 * d0;
    let level = (area - b_wp * keel) / (w - b_wp);
    (keel, level - keel)
}

// Over 100 lines: the case reads top to bottom as its measurement: run, drafts, readings, plot, notes; each piece is used once.
fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let mut sc = opts.scenario(CASE.scenario)?;
    sc.time.end = sc.time.end.max(WINDOW[1]);
    let d0 = sc.physics.d0;
    let (rho, rho_s) = (sc.physics.density_liquid, sc.physics.density_solid);
    let w = sc.tank.width;
    let body = sc
        .bodies
        .first()
        .ok_or_else(|| anyhow::anyhow!("the scenario has no body"))?;
    let m_hull = body
        .mass
        .ok_or_else(|| anyhow::anyhow!("the body `{}` is not free", body.name))?;
    // The waterplane: the widths of the hull's blocks whose bottom is its keel (the
    // pontoons, 2 × 0.34 m).
    let bottom = body
        .blocks
        .iter()
        .map(|b| b.y[0])
        .fold(f64::INFINITY, f64::min);
    let b_wp: f64 = body
        .blocks
        .iter()
        .filter(|b| (b.y[0] - bottom).abs() < 1e-9)
        .map(|b| b.x[1] - b.x[0])
        .sum();
    // The still-water level: the top of the liquid blocks; the load is the fluid above it.
    let surface = sc
        .blocks
        .iter()
        .filter(|b| b.phase == BlockPhase::Liquid)
        .map(|b| b.y[1])
        .fold(f64::NEG_INFINITY, f64::max);
    let run = crate::simulation::Simulation::new(sc.setup()).run_collecting(opts.threads);
    completed(&run, CASE.scenario)?;
    let first = &run.frames[0];
    let m_load: f64 = (0..first.pos.len())
        .filter(|&i| first.kind[i].is_fluid() && first.pos[i].y > surface)
        .map(|i| {
            d0 * d0
                * match first.kind[i] {
                    Kind::Solid => rho_s,
                    _ => rho,
                }
        })
        .sum();
    let t0 = (m_hull + m_load) / (rho * b_wp);
    let t_end = m_hull / (rho * b_wp);
    let (k0, _) = keel_and_draft(first, d0, w, b_wp);
    // The level formula holds once the load has left the hold (at the start it is above
    // the surface, and would count as water there): the series from then on.
    let series: Vec<(f64, f64)> = run
        .frames
        .iter()
        .skip_while(|f| (0..f.pos.len()).any(|i| f.kind[i] == Kind::Solid && f.pos[i].y > surface))
        .map(|f| (f.time, keel_and_draft(f, d0, w, b_wp).1))
        .collect();
    let late: Vec<f64> = series
        .iter()
        .filter(|p| p.0 >= WINDOW[1] - 1.0 - 1e-9 && p.0 <= WINDOW[1] + 1e-9)
        .map(|p| p.1)
        .collect();
    anyhow::ensure!(!late.is_empty(), "no frame in t = 3–4 s");
    let mean = late.iter().sum::<f64>() / late.len() as f64;
    let (lo, hi) = late
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let left_hold = series.first().map_or(f64::NAN, |p| p.0);
    // Heave periods from 0.2 to 3 s, decay times down to 0.1 s.
    let windowed: Vec<(f64, f64)> = series
        .iter()
        .copied()
        .filter(|p| p.0 >= WINDOW[0] - 1e-9 && p.0 <= WINDOW[1] + 1e-9)
        .collect();
    let fit = crate::analysis::fit_damped_oscillation(&windowed, [2.0, 30.0], 10.0)
        .ok_or_else(|| anyhow::anyhow!("fewer than six frames after the load left the hold"))?;
    let source = format!(
        "Archimedes: the load's weight {:.2} kg/m over ρ g B_wp (B_wp = {b_wp:.2} m, M_hull = {m_hull} kg/m): T0 = {:.2} mm, T = {:.2} mm",
        m_load,
        1e3 * t0,
        1e3 * t_end
    );
    let readings = vec![
        RISE.check(
            Reference::new(1e3 * (t0 - t_end), source.clone()),
            1e3 * (t0 - fit.level),
        ),
        FINAL_DRAFT.check(Reference::new(1e3 * t_end, source.clone()), 1e3 * fit.level),
        WINDOW_MEAN.check(Reference::new(1e3 * t_end, source), 1e3 * mean),
    ];
    let t_last = series.last().map_or(WINDOW[1], |p| p.0);
    Ok(CaseOutput {
        readings,
        plot: Some(Plot {
            title: "Barge dump: the barge's draft".into(),
            x_label: "time t (s)".into(),
            y_label: "draft (mm)".into(),
            lines: vec![
                Line::new(
                    "model",
                    Style::Model,
                    series.iter().map(|&(t, d)| (t, 1e3 * d)).collect(),
                ),
                Line::new(
                    "Archimedes, with the load",
                    Style::Theory,
                    vec![(0.0, 1e3 * t0), (t_last, 1e3 * t0)],
                ),
                Line::new(
                    "Archimedes, without it",
                    Style::Theory,
                    vec![(0.0, 1e3 * t_end), (t_last, 1e3 * t_end)],
                ),
            ],
        }),
        notes: vec![
            format!(
                "d0 = {d0} m, run to {:.1} s (the quick run is the full one); the draft at the start {:.2} mm (keel at {:.3} m), Archimedes' T0 {:.2} mm",
                sc.time.end,
                1e3 * (surface - k0),
                k0,
                1e3 * t0
            ),
            format!(
                "over t = 3–4 s the draft swings between {:.2} and {:.2} mm about its mean {:.2} mm; every solid particle below the still-water level from t = {left_hold:.2} s, where the series starts (before, the load above the surface would count as water in the level)",
                1e3 * lo,
                1e3 * hi,
                1e3 * mean
            ),
            format!(
                "the fit c + e^(−λt)(A cos ωt + B sin ωt) over t = 1–4 s: level {:.2} mm, period {:.3} s, decay time 1/λ {:.2} s, rms residual {:.2} mm",
                1e3 * fit.level,
                std::f64::consts::TAU / fit.omega,
                1.0 / fit.decay,
                1e3 * fit.rms_residual
            ),
        ],
    })
}
