//! The Boussinesq lock exchange: `lock-exchange.toml` (ρ 1000 | 1050,
//! H = 0.15 m, tank 1.2 m, lock at the centre, free surface, H/d0 = 15, the quiet scheme
//! with 4 d0 radii in the file). Both fronts are read as `analysis::lock_exchange_fronts`
//! reads them (the third particle from the front within 2 d0 of the bed or the surface)
//! and fitted by least squares where they are 10–40 % of the tank's length from the lock,
//! as the benchmark defines; Fr = U / sqrt(g′H), g′ = g (ρ2 − ρ1)/ρ1, against the experiments'
//! 0.48 (Shin, Dalziel & Linden 2004).
//!
//! One run is one sample of the particles' noise (it grows by about e³⁰ over the run), so
//! the full version takes the mean of several members, member k with gravity scaled by
//! 1 + k·10⁻⁹ (Fr read from the file's constants changes by 1e-8): five at H/d0 = 15,
//! two at 30 (`refined(2)`, about 3.5 minutes each on two cores) and one at 45
//! (`refined(3)`, about 12 minutes), the three depths of the target.

use crate::analysis::{LockFronts, front_speed, lock_exchange_fronts};
use crate::scenario::Scenario;
use crate::simulation::{CollectedRun, Simulation};
use crate::solver::Kind;
use crate::validation::{
    Case, CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance, completed,
    reference,
};

pub const CASE: Case = Case {
    id: "lock-exchange",
    title: "Boussinesq lock exchange at H/d0 = 15, 30 and 45",
    scenario: "lock-exchange",
    run,
};

const ASKED: &str = "10 % of the experiments' 0.48, the target";
const GAP: Option<&str> = Some("docs/density-driven-flow.md");

/// The dense (bed) front's Fr at H/d0 = 15, the mean of five members.
pub const DENSE_15: Criterion = Criterion {
    quantity: "dense (bed) front Fr = U/√(g′H), H/d0 = 15, mean of 5 members",
    unit: "",
    tolerance: Tolerance::Relative(0.10),
    tolerance_source: ASKED,
    known_gap: GAP,
};

/// The light (surface) front's Fr at H/d0 = 15, the mean of five members.
pub const LIGHT_15: Criterion = Criterion {
    quantity: "light (surface) front Fr = U/√(g′H), H/d0 = 15, mean of 5 members",
    ..DENSE_15
};

/// The dense front's Fr at H/d0 = 30, the mean of two members.
pub const DENSE_30: Criterion = Criterion {
    quantity: "dense (bed) front Fr = U/√(g′H), H/d0 = 30, mean of 2 members",
    ..DENSE_15
};

/// The light front's Fr at H/d0 = 30, the mean of two members.
pub const LIGHT_30: Criterion = Criterion {
    quantity: "light (surface) front Fr = U/√(g′H), H/d0 = 30, mean of 2 members",
    ..DENSE_15
};

/// The dense front's Fr at H/d0 = 45, one run.
pub const DENSE_45: Criterion = Criterion {
    quantity: "dense (bed) front Fr = U/√(g′H), H/d0 = 45, one run",
    ..DENSE_15
};

/// The light front's Fr at H/d0 = 45, one run.
pub const LIGHT_45: Criterion = Criterion {
    quantity: "light (surface) front Fr = U/√(g′H), H/d0 = 45, one run",
    ..DENSE_15
};

const QUICK_BOUND: &str = "the regression bound of the former test (20 %): the file's own run reads −10.6 % / −3.3 % and five members span −14.4 to −10.4 % (dense) and −9.8 to +1.7 % (light), so a healthy run passes; the paper's scheme (0.08 / 0.18, 63–83 % short) or a front slowed by a broken pressure fails";

/// The full run's regression bound on each front (its known gaps included).
pub const FULL_BOUND: Criterion = Criterion {
    quantity: "front Fr (regression bound)",
    unit: "",
    tolerance: Tolerance::Relative(0.20),
    tolerance_source: "a regression bound on the known gaps, the quick run's 20 %: the full run's fronts read −13.6 % to +11.1 % (docs/density-driven-flow.md); the paper's scheme (63–83 % short) or a front slowed by a broken pressure fails it",
    known_gap: None,
};

/// Quick: the dense front of one run at H/d0 = 15.
pub const QUICK_DENSE: Criterion = Criterion {
    quantity: "dense (bed) front Fr = U/√(g′H), H/d0 = 15, one run",
    unit: "",
    tolerance: Tolerance::Relative(0.20),
    tolerance_source: QUICK_BOUND,
    known_gap: None,
};

/// Quick: the light front of one run at H/d0 = 15.
pub const QUICK_LIGHT: Criterion = Criterion {
    quantity: "light (surface) front Fr = U/√(g′H), H/d0 = 15, one run",
    ..QUICK_DENSE
};

/// A lock exchange run to its end: the lock (the tank's centre), the initial depth H, the
/// reduced gravity g′, d0, the fitting window (10–40 % of the tank from the lock), the run
/// and both fronts in every frame.
pub(crate) struct LockRun {
    pub lock: f64,
    pub depth: f64,
    pub g_reduced: f64,
    pub d0: f64,
    pub window: [f64; 2],
    pub run: CollectedRun,
    pub fronts: Vec<LockFronts>,
}

impl LockRun {
    /// The dense front's distance from the lock over time.
    pub fn dense(&self) -> Vec<(f64, f64)> {
        self.fronts
            .iter()
            .map(|f| (f.time, f.dense - self.lock))
            .collect()
    }

    /// The light front's distance from the lock over time.
    pub fn light(&self) -> Vec<(f64, f64)> {
        self.fronts
            .iter()
            .map(|f| (f.time, self.lock - f.light))
            .collect()
    }

    /// The scale of the Froude number, √(g′H) (m/s).
    pub fn scale(&self) -> f64 {
        (self.g_reduced * self.depth).sqrt()
    }
}

/// Runs a lock exchange whose heavy fluid (the solid phase) starts left of the tank's
/// centre; `label` names it in an error. g′ is read from the scenario's gravity as given
/// (a member's 10⁻⁹ perturbation is applied after, by the caller's `gravity_scale`).
pub(crate) fn run_lock(
    mut sc: Scenario,
    gravity_scale: f64,
    opts: &Options,
    label: &str,
) -> anyhow::Result<LockRun> {
    let width = sc.tank.width;
    let depth = sc.blocks.iter().map(|b| b.y[1]).fold(0.0, f64::max);
    let (rho1, rho2) = (sc.physics.density_liquid, sc.physics.density_solid);
    let g = sc.physics.gravity[1].abs();
    let d0 = sc.physics.d0;
    sc.physics.gravity[1] *= gravity_scale;
    let run = Simulation::new(sc.setup()).run_collecting(opts.threads);
    completed(&run, label)?;
    let fronts = run
        .frames
        .iter()
        .map(|f| lock_exchange_fronts(f, Kind::Solid, 0.0, 2.0 * d0))
        .collect();
    Ok(LockRun {
        lock: 0.5 * width,
        depth,
        g_reduced: g * (rho2 - rho1) / rho1,
        d0,
        window: [0.1 * width, 0.4 * width],
        run,
        fronts,
    })
}

/// The time at which a front (time, distance) first reaches `distance`, linearly
/// interpolated between frames; `None` if it never does.
pub(crate) fn arrival(samples: &[(f64, f64)], distance: f64) -> Option<f64> {
    samples.windows(2).find_map(|w| {
        let ((t0, d0), (t1, d1)) = (w[0], w[1]);
        (d0 < distance && d1 >= distance).then(|| t0 + (distance - d0) / (d1 - d0) * (t1 - t0))
    })
}

/// A theory line of slope `speed` through the fit window, starting where the model's
/// front enters it (empty if it never does).
pub(crate) fn window_line(samples: &[(f64, f64)], window: [f64; 2], speed: f64) -> Vec<(f64, f64)> {
    arrival(samples, window[0]).map_or_else(Vec::new, |t| {
        vec![
            (t, window[0]),
            (t + (window[1] - window[0]) / speed, window[1]),
        ]
    })
}

/// Both fronts' Fr of one member (NaN for a front that does not cross the window).
fn froude(r: &LockRun) -> (f64, f64) {
    let fr = |s: Vec<(f64, f64)>| front_speed(&s, r.window).map_or(f64::NAN, |u| u / r.scale());
    (fr(r.dense()), fr(r.light()))
}

/// Mean and standard error of the mean (NaN for one value).
fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

/// The members' Fr at one resolution, the first member's run kept for the plot.
struct Ensemble {
    dense: Vec<f64>,
    light: Vec<f64>,
    first: LockRun,
    resolution: f64,
}

fn ensemble(
    sc: &Scenario,
    members: usize,
    opts: &Options,
    label: &str,
) -> anyhow::Result<Ensemble> {
    let (mut dense, mut light, mut first) = (Vec::new(), Vec::new(), None);
    for k in 0..members {
        let r = run_lock(
            sc.clone(),
            1.0 + k as f64 * 1e-9,
            opts,
            &format!("{label}, member {k}"),
        )?;
        let (d, l) = froude(&r);
        dense.push(d);
        light.push(l);
        if first.is_none() {
            first = Some(r);
        }
    }
    let first = first.ok_or_else(|| anyhow::anyhow!("{label}: no members"))?;
    let resolution = first.depth / first.d0;
    Ok(Ensemble {
        dense,
        light,
        first,
        resolution,
    })
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let table = reference::table("lock-exchange-froude")?;
    let fr_ref = table.value("fr_experiments")?;
    let source = format!(
        "both fronts' Fr measured by Shin, Dalziel & Linden (2004), {}",
        table.source()
    );
    let sc = opts.scenario(CASE.scenario)?;
    let mut readings = Vec::new();
    let mut notes = Vec::new();
    let mut sets: Vec<(Ensemble, [Criterion; 2])> = Vec::new();
    match opts.mode {
        crate::validation::Mode::Quick => {
            let e = ensemble(&sc, 1, opts, CASE.scenario)?;
            sets.push((e, [QUICK_DENSE, QUICK_LIGHT]));
        }
        crate::validation::Mode::Full => {
            let e15 = ensemble(&sc, 5, opts, CASE.scenario)?;
            sets.push((e15, [DENSE_15, LIGHT_15]));
            let label = format!("{} refined 2", CASE.scenario);
            let fine = sc.refined(2, &label)?;
            let e30 = ensemble(&fine, 2, opts, &label)?;
            sets.push((e30, [DENSE_30, LIGHT_30]));
            let label = format!("{} refined 3", CASE.scenario);
            let finest = sc.refined(3, &label)?;
            let e45 = ensemble(&finest, 1, opts, &label)?;
            sets.push((e45, [DENSE_45, LIGHT_45]));
        }
    }
    for (e, [dense_c, light_c]) in &sets {
        let n = e.dense.len();
        let (dense, dense_se) = mean_se(&e.dense);
        let (light, light_se) = mean_se(&e.light);
        readings.push(dense_c.check(Reference::new(fr_ref, source.clone()), dense));
        readings.push(light_c.check(Reference::new(fr_ref, source.clone()), light));
        if opts.mode == crate::validation::Mode::Full {
            for (c, fr) in [(dense_c, dense), (light_c, light)] {
                let mut b = FULL_BOUND.check(Reference::new(fr_ref, source.clone()), fr);
                b.quantity = format!("{} (regression bound)", c.quantity);
                readings.push(b);
            }
        }
        let at = format!("H/d0 = {:.0}", e.resolution);
        if n > 1 {
            notes.push(format!(
                "{at}, {n} members (gravity scaled by 1 + k·1e-9, k = 0–{}): Fr dense {dense:.3} ± {dense_se:.3}, light {light:.3} ± {light_se:.3} (mean ± standard error); the members read {} (dense) and {} (light)",
                n - 1,
                list(&e.dense),
                list(&e.light)
            ));
        } else {
            notes.push(format!(
                "{at}, one run (the file's own, member 0): Fr dense {dense:.3}, light {light:.3}; one run is one sample of the particles' noise, which spreads Fr by ±0.01 (dense) and ±0.02 (light), one standard deviation"
            ));
        }
    }
    if opts.mode == crate::validation::Mode::Full {
        notes.push(
            "H/d0 = 30 by the mean of two members only (each about 3.5 minutes on two cores): docs/density-driven-flow.md's mean of four members at 30 is 0.443 / 0.530 (dense / light); H/d0 = 45 by one run (about 12 minutes)".into(),
        );
    }
    notes.push(
        "Fr fitted by least squares where the fronts are 10–40 % of the tank's length (0.12–0.48 m) from the lock; fronts read as the third particle from the front within 2 d0 of the bed (dense) or of the highest fluid particle (light)".into(),
    );
    notes.push(
        "the dense head runs under Benjamin's front speed for its own thickness (18 % at H/d0 = 15), where the quartz front's meets it: a drag on the Boussinesq head (docs/density-driven-flow.md)".into(),
    );
    let first = &sets[0].0.first;
    let u_ref = fr_ref * first.scale();
    let (dense, light) = (first.dense(), first.light());
    let plot = Plot {
        title: format!(
            "Lock exchange fronts, H/d0 = {:.0}, member 0",
            sets[0].0.resolution
        ),
        x_label: "time (s)".into(),
        y_label: "front's distance from the lock (m)".into(),
        lines: vec![
            Line::new(
                "Fr = 0.48 through the fit window (dense)",
                Style::Theory,
                window_line(&dense, first.window, u_ref),
            ),
            Line::new(
                "Fr = 0.48 through the fit window (light)",
                Style::Theory,
                window_line(&light, first.window, u_ref),
            ),
            Line::new("dense (bed) front, model", Style::Model, dense),
            Line::new("light (surface) front, model", Style::Model, light),
        ],
    };
    Ok(CaseOutput {
        readings,
        plot: Some(plot),
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The full version's finer resolutions are valid files at H/d0 = 30 and 45 (the full
    /// run takes many minutes, so only their set-up is checked here).
    #[test]
    fn the_full_version_refines_the_file_to_30_and_45_particles_per_depth() {
        let sc = Options::default().scenario(CASE.scenario).unwrap();
        for (k, per_depth) in [(2, 30.0), (3, 45.0)] {
            let fine = sc.refined(k, "lock-exchange refined").unwrap();
            let depth = fine.blocks.iter().map(|b| b.y[1]).fold(0.0, f64::max);
            assert!(
                (depth / fine.physics.d0 - per_depth).abs() < 1e-9,
                "refine {k}"
            );
        }
    }

    #[test]
    fn a_theory_line_starts_where_the_front_enters_the_window() {
        let front = [(0.0, 0.0), (1.0, 0.25), (2.0, 0.75)];
        assert_eq!(arrival(&front, 0.5), Some(1.5));
        assert_eq!(arrival(&front, 1.0), None);
        let line = window_line(&front, [0.5, 1.0], 0.25);
        assert_eq!(line, vec![(1.5, 0.5), (3.5, 1.0)]);
        assert!(window_line(&front, [1.0, 2.0], 0.25).is_empty());
    }
}
