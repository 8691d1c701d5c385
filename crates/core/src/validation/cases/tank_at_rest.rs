//! A tank at rest: `hydrostatic.toml`, a column of water 30 cm wide and 20 cm deep
//! (d0 = 1 cm), run for 10 s (full) or the file's 3 s (quick). Still water does not move:
//! the fluid's rms speed over every fluid particle at every frame, its mean over the run's
//! last half against 0, and whether it still grows (the last quarter's mean against the
//! second quarter's). The paper's scheme does not keep the water still: the column moves
//! at about 0.1 m/s rms once a disturbance from where the free surface meets the side
//! walls has grown (docs/step-map.md: modes of the step map that grow by
//! 2–3 % per step). Ported from `crates/core/examples/at_rest.rs`.

use crate::stream::Frame;
use crate::validation::{
    Case, CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance, completed,
};

pub const CASE: Case = Case {
    id: "tank-at-rest",
    title: "A tank at rest: rms speed over time",
    scenario: "hydrostatic",
    run,
};

/// The rms speed over the run's last half, against still water.
pub const RMS: Criterion = Criterion {
    quantity: "rms fluid speed, mean over the run's last half",
    unit: "m/s",
    tolerance: Tolerance::AtMost(0.001),
    tolerance_source: "the target for still water: at most 1 mm/s",
    known_gap: Some("docs/step-map.md"),
};

/// Whether the motion still grows: the last quarter's mean rms over the second quarter's.
/// A ratio at 1 would pass or miss by the scatter of a saturated motion, so the bound
/// sits above that scatter: the quarter means of the paper's scheme, once saturated, lie
/// within ±3 % of each other (the full 10 s run's eighths 0.1026–0.1053 m/s, the quick
/// 3 s run's 0.0983–0.1061 m/s), and a motion still growing by 10 % over a quarter of the
/// run fails.
pub const GROWTH: Criterion = Criterion {
    quantity: "rms speed, last quarter's mean over the second quarter's",
    unit: "",
    tolerance: Tolerance::AtMost(1.1),
    tolerance_source: "saturated, not growing: within 10 % of the second quarter's, above the ±3 % scatter of a saturated motion's quarter means (docs/step-map.md)",
    known_gap: None,
};

/// The rms speed of the fluid particles (both phases) of a frame.
pub fn rms_speed(f: &Frame) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for i in 0..f.pos.len() {
        if f.kind[i].is_fluid() {
            sum += f.vel[i].length_squared();
            n += 1;
        }
    }
    (sum / n.max(1) as f64).sqrt()
}

/// The mean of the series' values at times in [from, to] (the ends included).
pub fn mean_over(series: &[(f64, f64)], from: f64, to: f64) -> anyhow::Result<f64> {
    let v: Vec<f64> = series
        .iter()
        .filter(|&&(t, _)| t >= from - 1e-9 && t <= to + 1e-9)
        .map(|&(_, v)| v)
        .collect();
    anyhow::ensure!(!v.is_empty(), "no frame in t = {from:.2}–{to:.2} s");
    Ok(v.iter().sum::<f64>() / v.len() as f64)
}

/// A regression bound that a change can fail while still water is a known gap: the
/// paper's scheme settles at 0.104 ± 0.003 m/s (3 s and 10 s runs), so twice that.
pub const RMS_REGRESSION: Criterion = Criterion {
    quantity: "rms fluid speed, mean over the run's last half (regression bound)",
    unit: "m/s",
    tolerance: Tolerance::AtMost(0.2),
    tolerance_source: "twice the paper's scheme's measured 0.104 m/s: a scheme that stirs still water more than that is a regression",
    known_gap: None,
};

fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let mut sc = opts.scenario(CASE.scenario)?;
    sc.time.end = opts.pick(sc.time.end, 10.0);
    let (end, d0) = (sc.time.end, sc.physics.d0);
    let run = crate::simulation::Simulation::new(sc.setup()).run_collecting(opts.threads);
    completed(&run, CASE.scenario)?;
    let series: Vec<(f64, f64)> = run.frames.iter().map(|f| (f.time, rms_speed(f))).collect();
    let fluid = run.frames[0].kind.iter().filter(|k| k.is_fluid()).count();
    let last_half = mean_over(&series, 0.5 * end, end)?;
    let second_quarter = mean_over(&series, 0.25 * end, 0.5 * end)?;
    let last_quarter = mean_over(&series, 0.75 * end, end)?;
    let largest = series.iter().map(|s| s.1).fold(0.0, f64::max);
    // When the motion first reaches 90 % of its last half's level, and how much the frames
    // scatter about that level there.
    let settled = series
        .iter()
        .find(|s| s.1 >= 0.9 * last_half)
        .map_or(f64::NAN, |s| s.0);
    let tail: Vec<f64> = series
        .iter()
        .filter(|s| s.0 >= 0.5 * end - 1e-9)
        .map(|s| s.1)
        .collect();
    let scatter =
        (tail.iter().map(|v| (v - last_half).powi(2)).sum::<f64>() / tail.len() as f64).sqrt();
    Ok(CaseOutput {
        readings: vec![
            RMS.check(Reference::new(0.0, "still water"), last_half),
            RMS_REGRESSION.check(Reference::new(0.0, "still water"), last_half),
            GROWTH.check(
                Reference::new(1.0, "still water: nothing grows"),
                last_quarter / second_quarter,
            ),
        ],
        plot: Some(Plot {
            title: "Rms fluid speed in a tank at rest".into(),
            x_label: "t (s)".into(),
            y_label: "rms speed (m/s)".into(),
            lines: vec![
                Line::new("model", Style::Model, series),
                Line::new(
                    "the target for still water (1 mm/s)",
                    Style::Theory,
                    vec![(0.0, 0.001), (end, 0.001)],
                ),
            ],
        }),
        notes: vec![
            format!(
                "{fluid} fluid particles, d0 = {} cm, {end:.1} s; the rms over all fluid particles at every frame; the mean over t = {:.2}–{end:.1} s is {} m/s, the second quarter's {} m/s, the last quarter's {} m/s, the largest frame's {} m/s",
                100.0 * d0,
                0.5 * end,
                crate::validation::trim(last_half),
                crate::validation::trim(second_quarter),
                crate::validation::trim(last_quarter),
                crate::validation::trim(largest),
            ),
            format!(
                "the rms reaches 90 % of its last half's level by t = {settled:.2} s and then holds there, scattering by {} m/s (standard deviation of the frames over the last half); the growth ratio's bound, 1.1, sits above that scatter",
                crate::validation::trim(scatter)
            ),
            "known gap: the paper's scheme does not keep still water still; modes of the step map grow by 2–3 % per step, whatever Δt (docs/step-map.md), until the column moves at about 0.1 m/s rms; a smaller Δt makes it louder (0.16 m/s at 0.5 ms)".into(),
        ],
    })
}
