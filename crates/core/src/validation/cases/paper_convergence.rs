//! The paper's case at two resolutions: `gotoh-fredsoe-2000.toml` at its d0 = 1 cm and
//! refined to 5 mm (`Scenario::refined(2, ..)`, as `sediment-mps convergence --refine 1,2`
//! runs it), and the engineering numbers of the `convergence` table compared between the
//! two: the bed contact and the bottom surge ([`BottomSurge`]: the solids within 2 d0 of
//! the bed, its reach from the axis and its least-squares speed), and at the end the
//! deposit's centroid and spread and the fraction of the solids in suspension
//! ([`deposit_state`]). Each against the finer level's value: the coarse level is
//! converged to 5 % when it is within 5 % of the fine one.

use crate::analysis::{BottomSurge, deposit_state, nearest_in_time};
use crate::scenario::Scenario;
use crate::validation::{
    Case, CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance, completed,
};

pub const CASE: Case = Case {
    id: "paper-convergence",
    title: "The paper's case between two resolutions",
    scenario: "gotoh-fredsoe-2000",
    run,
};

const BETWEEN: &str = "issue 30's 5 % between resolutions";

pub const BED_CONTACT: Criterion = Criterion {
    quantity: "bed contact (first frame with solids within 2 d0 of the bed), d0 = 1 cm against 5 mm",
    unit: "s",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: BETWEEN,
    known_gap: None,
};

pub const REACH: Criterion = Criterion {
    quantity: "bottom surge's reach from the axis at 0.6 s (mean of both sides), d0 = 1 cm against 5 mm",
    unit: "m",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: BETWEEN,
    known_gap: None,
};

pub const SPEED: Criterion = Criterion {
    quantity: "bottom surge's speed from 0.1 s after the bed contact to 1 s (mean of both sides), d0 = 1 cm against 5 mm",
    unit: "m/s",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: BETWEEN,
    known_gap: None,
};

pub const CENTROID: Criterion = Criterion {
    quantity: "deposit's centroid at 1 s, d0 = 1 cm against 5 mm",
    unit: "m",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: BETWEEN,
    known_gap: None,
};

pub const SPREAD: Criterion = Criterion {
    quantity: "deposit's spread (standard deviation of x) at 1 s, d0 = 1 cm against 5 mm",
    unit: "m",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: BETWEEN,
    // Measured +7.5 % (0.462 against 0.430 m): the deposit is the solids connected to the
    // bed, and at 5 mm twice as many of them are still in suspension at 1 s.
    known_gap: Some("docs/paper-case.md"),
};

/// The quick run's: both levels to 0.5 s, 0.16–0.17 s after the bed contact.
pub const QUICK_REACH: Criterion = Criterion {
    quantity: "bottom surge's reach from the axis at 0.5 s (mean of both sides), d0 = 1 cm against 5 mm",
    unit: "m",
    tolerance: Tolerance::Relative(0.10),
    tolerance_source: "regression bound, twice the full run's 5 %: at 0.5 s the surge still runs out at about 1.5 m/s, so a frame's (0.01 s) difference in its start is 3 % of its reach (measured −1.9 %)",
    known_gap: None,
};

pub const QUICK_CENTROID: Criterion = Criterion {
    quantity: "deposit's centroid at 0.5 s, d0 = 1 cm against 5 mm",
    unit: "m",
    tolerance: Tolerance::Relative(0.10),
    tolerance_source: "regression bound, twice the full run's 5 %: at 0.5 s the deposit is still forming from an asymmetric random mixture (measured −5.0 %)",
    known_gap: None,
};

pub const QUICK_SPREAD: Criterion = Criterion {
    quantity: "deposit's spread (standard deviation of x) at 0.5 s, d0 = 1 cm against 5 mm",
    unit: "m",
    tolerance: Tolerance::Reported,
    tolerance_source: "reported: at 0.5 s the deposit is still forming and its spread differs by a third between the levels (+36 %); the full run judges it at 1 s",
    known_gap: None,
};

pub const QUICK_SUSPENDED: Criterion = Criterion {
    quantity: "fraction of the solids in suspension at 0.5 s, d0 = 1 cm against 5 mm",
    unit: "",
    tolerance: Tolerance::Relative(0.30),
    tolerance_source: "regression bound: known not to converge (the full run's known gap, −51 % at 1 s); measured −17 % at 0.5 s",
    known_gap: None,
};

pub const SUSPENDED: Criterion = Criterion {
    quantity: "fraction of the solids in suspension at 1 s, d0 = 1 cm against 5 mm",
    unit: "",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: BETWEEN,
    known_gap: Some("docs/paper-case.md"),
};

/// What one level measures.
struct Level {
    d0: f64,
    particles: usize,
    bed_contact: f64,
    /// (left, right) reach at the reach time (m).
    reach: (f64, f64),
    speed: (f64, f64),
    centroid: f64,
    spread: f64,
    suspended: f64,
    /// (t, mean reach) for the plot.
    series: Vec<(f64, f64)>,
    end: f64,
}

fn measure(sc: &Scenario, opts: &Options, label: &str, reach_at: f64) -> anyhow::Result<Level> {
    let (d0, width) = (sc.physics.d0, sc.tank.width);
    let run = crate::simulation::Simulation::new(sc.setup()).run_collecting(opts.threads);
    completed(&run, label)?;
    let mut surge = BottomSurge::new(0.5 * width, 2.0 * d0);
    for f in &run.frames {
        surge.observe(f);
    }
    let record = surge.record();
    let near =
        nearest_in_time(&surge.series, |p| p.0, reach_at).filter(|p| (p.0 - reach_at).abs() < 0.02);
    let last = run.frames.last().unwrap();
    let deposit = deposit_state(last, d0, width, sc.physics.density_solid);
    let nan = f64::NAN;
    Ok(Level {
        d0,
        particles: last.pos.len(),
        bed_contact: record.bed_contact_s.unwrap_or(nan),
        reach: near.map_or((nan, nan), |p| (p.1, p.2)),
        speed: (
            record.left_speed_m_s.unwrap_or(nan),
            record.right_speed_m_s.unwrap_or(nan),
        ),
        centroid: deposit.centroid.unwrap_or(nan),
        spread: deposit.spread.unwrap_or(nan),
        suspended: deposit.suspended_fraction,
        series: surge
            .series
            .iter()
            .map(|p| (p.0, 0.5 * (p.1 + p.2)))
            .collect(),
        end: last.time,
    })
}

fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let quick = opts.mode == crate::validation::Mode::Quick;
    let mut coarse = opts.scenario(CASE.scenario)?;
    coarse.time.end = opts.pick(0.5, 1.0);
    let fine = coarse.refined(2, CASE.scenario)?;
    let reach_at = opts.pick(0.5, 0.6);
    let c = measure(&coarse, opts, "refine 1", reach_at)?;
    let f = measure(&fine, opts, "refine 2", reach_at)?;
    let mean = |p: (f64, f64)| 0.5 * (p.0 + p.1);
    let src = |what: &str| format!("the same case at d0 = {} m (refine 2): {what}", f.d0);
    let mut readings = vec![
        BED_CONTACT.check(
            Reference::new(f.bed_contact, src("its bed contact")),
            c.bed_contact,
        ),
        opts.pick(QUICK_REACH, REACH).check(
            Reference::new(mean(f.reach), src("its reach")),
            mean(c.reach),
        ),
    ];
    // The speed's fit needs the surge's run from 0.1 s after the contact: the full run's
    // 0.56 s, not the quick run's 0.06 s.
    if !quick {
        readings.push(SPEED.check(
            Reference::new(mean(f.speed), src("its speed")),
            mean(c.speed),
        ));
    }
    readings.extend([
        opts.pick(QUICK_CENTROID, CENTROID)
            .check(Reference::new(f.centroid, src("its centroid")), c.centroid),
        opts.pick(QUICK_SPREAD, SPREAD)
            .check(Reference::new(f.spread, src("its spread")), c.spread),
        opts.pick(QUICK_SUSPENDED, SUSPENDED).check(
            Reference::new(f.suspended, src("its suspended fraction")),
            c.suspended,
        ),
    ]);
    let side = |l: &Level| {
        format!(
            "d0 = {} m, {} particles: bed contact {:.3} s; reach at {reach_at} s left {:.3}, right {:.3} m; speed left {:.3}, right {:.3} m/s; at {:.2} s centroid {:.4} m, spread {:.4} m, suspended {:.3}",
            l.d0,
            l.particles,
            l.bed_contact,
            l.reach.0,
            l.reach.1,
            l.speed.0,
            l.speed.1,
            l.end,
            l.centroid,
            l.spread,
            l.suspended
        )
    };
    let mut notes = vec![
        side(&c),
        side(&f),
        "reach and speed are the mean of the two fronts (the dump is symmetric; the mean halves the random mixture's asymmetry)".into(),
    ];
    if quick {
        notes.push("quick: both levels to 0.5 s (the 5 mm level costs about 20 s of one core per 0.1 s simulated); no surge speed (its fit starts 0.1 s after the contact)".into());
    }
    Ok(CaseOutput {
        readings,
        plot: Some(Plot {
            title: "The paper's case: the bottom surge at two resolutions".into(),
            x_label: "time t (s)".into(),
            y_label: "surge reach from the axis, mean of both sides (m)".into(),
            lines: vec![
                Line::new(format!("d0 = {} m", c.d0), Style::Model, c.series),
                Line::new(format!("d0 = {} m", f.d0), Style::Model, f.series),
            ],
        }),
        notes,
    })
}
