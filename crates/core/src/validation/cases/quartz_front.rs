//! The non-Boussinesq lock exchange at the paper's densities: `quartz-front.toml`
//! (quartz 2650 | water 1000, H = 0.15 m, H/d0 = 15), run to 0.8 s, when the dense front
//! has left the 10–40 % window and not yet reached the end wall. The dense front's speed,
//! fitted where it is 10–40 % of the tank's length from the lock, against Benjamin's (1968)
//! front condition c(h, D) for the current's thickness h and the depth D over it as the run
//! has them (H/3 to H behind the head; `analysis::dense_head_check`), g′ = g (ρ2 − ρ1)/ρ1.
//! Benjamin's relation holds at any density ratio (only the ambient moves in the head's
//! frame), so it needs no lock-exchange theory. The same run in both modes.

use super::lock_exchange::{run_lock, window_line};
use crate::analysis::dense_head_check;
use crate::validation::{
    Case, CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance,
};

pub const CASE: Case = Case {
    id: "quartz-front",
    title: "The quartz front against Benjamin's speed",
    scenario: "quartz-front",
    run,
};

/// The dense front's speed against Benjamin's for its thickness.
pub const SPEED: Criterion = Criterion {
    quantity: "dense front's speed U against Benjamin's c(h, D) for the run's h and D",
    unit: "m/s",
    tolerance: Tolerance::Relative(0.10),
    tolerance_source: "10 %: h read to ±d0/2 at H/d0 = 15 moves c by about 5 %, and Boussinesq experiments sit 4 % under Benjamin's energy-conserving value (0.48 against 0.5); five members read +2.1, −2.1, +2.5, −0.2, +2.6 %, so it is not met by one lucky sample",
    known_gap: None,
};

/// The current must be a current (thinner than half the depth), not a dam break.
pub const THICKNESS: Criterion = Criterion {
    quantity: "current's thickness h/D behind the head (H/3 to H)",
    unit: "",
    tolerance: Tolerance::AtMost(0.5),
    tolerance_source: "a gravity current, not a collapsing column: Benjamin's relation is applied to a current thinner than the energy-conserving h = D/2 (measured 0.30)",
    known_gap: None,
};

/// The run's end: the dense front has crossed the window by then.
const END: f64 = 0.8;

fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let mut sc = opts.scenario(CASE.scenario)?;
    sc.time.end = END;
    let r = run_lock(sc, 1.0, opts, CASE.scenario)?;
    let head = dense_head_check(
        &r.run.frames,
        &r.fronts,
        r.lock,
        r.window,
        r.depth,
        r.g_reduced,
        r.d0,
    )
    .ok_or_else(|| {
        anyhow::anyhow!(
            "{}: the dense front does not cross the 10–40 % window by t = {END} s",
            CASE.scenario
        )
    })?;
    anyhow::ensure!(
        head.frames >= 5,
        "{}: the head is seen in {} frames of the window, fewer than 5",
        CASE.scenario,
        head.frames
    );
    let dense = r.dense();
    let fr = head.speed / r.scale();
    Ok(CaseOutput {
        readings: vec![
            SPEED.check(
                Reference::new(
                    head.benjamin,
                    format!(
                        "Benjamin (1968), J. Fluid Mech. 31, 209–248: c² = g′h(D − h)(2D − h)/(D(D + h)), g′ = {:.2} m/s², for h = {:.4} m and D = {:.4} m read from the run",
                        r.g_reduced, head.thickness, head.depth
                    ),
                ),
                head.speed,
            ),
            THICKNESS.check(
                Reference::new(0.5, "Benjamin's energy-conserving current, h = D/2"),
                head.thickness / head.depth,
            ),
        ],
        plot: Some(Plot {
            title: format!(
                "Quartz front (ρ 2650 in 1000), H/d0 = {:.0}",
                r.depth / r.d0
            ),
            x_label: "time (s)".into(),
            y_label: "dense front's distance from the lock (m)".into(),
            lines: vec![
                Line::new(
                    "Benjamin's c(h, D) through the fit window",
                    Style::Theory,
                    window_line(&dense, r.window, head.benjamin),
                ),
                Line::new("dense front, model", Style::Model, dense),
            ],
        }),
        notes: vec![
            format!(
                "H/d0 = {:.0}, one run to t = {END} s: U = {:.3} m/s (Fr = U/√(g′H) = {fr:.3}) fitted where the front is 10–40 % of the tank from the lock; h = {:.4} m, D = {:.4} m (h/D = {:.2}) averaged over the {} frames of the fit, H/3 to H behind the front",
                r.depth / r.d0,
                head.speed,
                head.thickness,
                head.depth,
                head.thickness / head.depth,
                head.frames
            ),
            "one run is one sample of the particles' noise: five members (gravity scaled by 1 + k·1e-9) read +2.1, −2.1, +2.5, −0.2, +2.6 % (docs/density-driven-flow.md); one member is run in both modes".into(),
        ],
    })
}
