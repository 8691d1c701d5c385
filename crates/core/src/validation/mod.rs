//! Validation: the benchmark scenarios of `assets/scenarios/` run and compared with their
//! references (`assets/reference/`, analytic solutions, the paper). Each case is one file
//! in `cases/` that holds its criteria (quantity, reference, tolerance and where each comes
//! from); `sediment-mps validate` and the tests both run the cases through [`run_case`], so
//! a tolerance has one definition.
//!
//! A case has a full version (the benchmark as its target or the literature states it) and a
//! quick one (coarser or shorter, minutes for all cases on two cores) whose criteria are
//! stated separately in the same place, each with its reason.

pub mod cases;
pub mod reference;

use crate::scenario::{Scenario, ScenarioError, scheme};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Which version of the cases runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Coarse or short versions: the regression bounds the tests run.
    Quick,
    /// The benchmarks as specified.
    Full,
}

/// How `validate` runs the cases.
#[derive(Clone, Debug)]
pub struct Options {
    pub mode: Mode,
    /// Run every case under this scheme alone (the files' own scheme fields taken out).
    pub scheme: Option<String>,
    /// `FIELD=VALUE` edits applied to every case's scenario after the scheme.
    pub sets: Vec<(String, String)>,
    /// Solver threads per case (results do not depend on it).
    pub threads: usize,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            mode: Mode::Quick,
            scheme: None,
            sets: Vec::new(),
            threads: 2,
        }
    }
}

impl Options {
    /// The text of the shipped scenario `name` with `--scheme` and `--set` applied, and the
    /// label to give it in messages.
    pub fn scenario_text(&self, name: &str) -> Result<(String, String), ScenarioError> {
        let (mut text, mut label) = Scenario::load_text(name)?;
        if let Some(s) = &self.scheme {
            text = scheme::with_scheme_text(&text, &label, s)?;
            label = format!("{label} with --scheme {s}");
        }
        for (field, value) in &self.sets {
            text = scheme::set_text(&text, &label, field, value)?;
            label = format!("{label} with --set {field}={value}");
        }
        Ok((text, label))
    }

    /// The shipped scenario `name` with `--scheme` and `--set` applied.
    pub fn scenario(&self, name: &str) -> Result<Scenario, ScenarioError> {
        let (text, label) = self.scenario_text(name)?;
        Scenario::from_toml(&text, &label)
    }

    /// `full` in the full run, `quick` in the quick one.
    pub fn pick<T>(&self, quick: T, full: T) -> T {
        match self.mode {
            Mode::Quick => quick,
            Mode::Full => full,
        }
    }
}

/// How a measured value is judged against its reference.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", content = "value", rename_all = "kebab-case")]
pub enum Tolerance {
    /// |measured / reference − 1| ≤ the fraction.
    Relative(f64),
    /// |measured − reference| ≤ the amount (in the quantity's unit).
    Absolute(f64),
    /// measured ≤ the bound (the reference is the ideal, usually 0).
    AtMost(f64),
    /// measured ≥ the bound.
    AtLeast(f64),
    /// Reported beside the reference, not judged (the case's notes say why).
    Reported,
}

impl Tolerance {
    pub fn accepts(&self, reference: f64, measured: f64) -> bool {
        if !measured.is_finite() {
            return matches!(self, Tolerance::Reported);
        }
        match *self {
            Tolerance::Relative(f) => (measured / reference - 1.0).abs() <= f,
            Tolerance::Absolute(a) => (measured - reference).abs() <= a,
            Tolerance::AtMost(b) => measured <= b,
            Tolerance::AtLeast(b) => measured >= b,
            Tolerance::Reported => true,
        }
    }

    /// As the report writes it.
    pub fn text(&self, unit: &str) -> String {
        let u = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        match *self {
            Tolerance::Relative(f) => format!("±{}%", trim(100.0 * f)),
            Tolerance::Absolute(a) => format!("±{}{u}", trim(a)),
            Tolerance::AtMost(b) => format!("≤ {}{u}", trim(b)),
            Tolerance::AtLeast(b) => format!("≥ {}{u}", trim(b)),
            Tolerance::Reported => "reported".into(),
        }
    }
}

/// The value of a series of (x, y) samples at `x`, linear between the two around it;
/// `None` outside them.
pub fn linear_at(series: &[(f64, f64)], x: f64) -> Option<f64> {
    series
        .windows(2)
        .find(|w| w[0].0 <= x && x <= w[1].0)
        .map(|w| w[0].1 + (w[1].1 - w[0].1) * (x - w[0].0) / (w[1].0 - w[0].0))
}

/// The least-squares line through `points`: (slope, intercept).
pub fn least_squares(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx).powi(2))
    });
    let s = sxy / sxx;
    (s, my - s * mx)
}

/// The q-quantile (nearest rank) of ascending values `y`.
pub fn quantile(y: &[f64], q: f64) -> f64 {
    y[((q * (y.len() - 1) as f64).round() as usize).min(y.len() - 1)]
}

/// A number as the report writes it: four significant digits, no trailing zeros.
pub fn trim(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e5) {
        return format!("{x:.3e}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A reference value and where it comes from.
#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    pub value: f64,
    /// The citation or the theory, and the file in `assets/reference/` where it is data.
    pub source: String,
}

impl Reference {
    pub fn new(value: f64, source: impl Into<String>) -> Self {
        Self {
            value,
            source: source.into(),
        }
    }
}

/// One criterion of a case: what is measured, how it is judged, and why so.
#[derive(Clone, Copy, Debug)]
pub struct Criterion {
    pub quantity: &'static str,
    pub unit: &'static str,
    pub tolerance: Tolerance,
    /// Where the tolerance comes from.
    pub tolerance_source: &'static str,
    /// A failure that is a known limit of the model, with the docs page that holds the
    /// evidence: reported as a known gap, not as a regression.
    pub known_gap: Option<&'static str>,
}

impl Criterion {
    /// The reading of `measured` against `reference`.
    pub fn check(&self, reference: Reference, measured: f64) -> Reading {
        let pass = self.tolerance.accepts(reference.value, measured);
        let status = match (pass, self.tolerance, self.known_gap) {
            (_, Tolerance::Reported, _) => Status::Reported,
            (true, _, _) => Status::Pass,
            (false, _, Some(_)) => Status::KnownGap,
            (false, _, None) => Status::Fail,
        };
        Reading {
            quantity: self.quantity.to_string(),
            unit: self.unit.to_string(),
            reference: reference.value,
            reference_source: reference.source,
            tolerance: self.tolerance,
            tolerance_text: self.tolerance.text(self.unit),
            tolerance_source: self.tolerance_source.to_string(),
            measured,
            status,
            known_gap: self.known_gap.map(str::to_string),
        }
    }
}

/// The verdict on one reading or one case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    Pass,
    /// Outside its tolerance where the model is known to miss (docs say why).
    KnownGap,
    /// Outside its tolerance: a regression.
    Fail,
    /// Reported against its reference, not judged.
    Reported,
    /// The case did not run to its end (a blow-up or bad input).
    Error,
}

impl Status {
    pub fn text(&self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::KnownGap => "known gap",
            Status::Fail => "FAIL",
            Status::Reported => "reported",
            Status::Error => "ERROR",
        }
    }
}

/// One measured quantity against its reference.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Reading {
    pub quantity: String,
    pub unit: String,
    #[serde(deserialize_with = "nan_as_null::number")]
    pub reference: f64,
    pub reference_source: String,
    pub tolerance: Tolerance,
    pub tolerance_text: String,
    pub tolerance_source: String,
    #[serde(deserialize_with = "nan_as_null::number")]
    pub measured: f64,
    pub status: Status,
    pub known_gap: Option<String>,
}

/// How a line of a plot is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Style {
    /// The model, a line.
    Model,
    /// Reference data or theory, as markers.
    Reference,
    /// Reference theory, a dashed line.
    Theory,
}

/// One line of a plot.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Line {
    pub label: String,
    pub style: Style,
    #[serde(deserialize_with = "nan_as_null::points")]
    pub points: Vec<(f64, f64)>,
}

/// Reading back what `validation.json` wrote: JSON has no NaN, and serde_json writes a NaN
/// (a reading that could not be made, a plot's gap) as `null`, so `null` reads as NaN.
mod nan_as_null {
    use serde::{Deserialize, Deserializer};

    pub fn number<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }

    pub fn points<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(f64, f64)>, D::Error> {
        let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
        Ok(Vec::<(Option<f64>, Option<f64>)>::deserialize(d)?
            .into_iter()
            .map(|(x, y)| (nan(x), nan(y)))
            .collect())
    }
}

impl Line {
    pub fn new(label: impl Into<String>, style: Style, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            style,
            points,
        }
    }
}

/// The data of a case's plot: the model against its reference.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Plot {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
}

/// What a case's run gives.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CaseOutput {
    pub readings: Vec<Reading>,
    pub plot: Option<Plot>,
    /// What the reader should know beside the numbers (resolution, members, Δt
    /// dependence).
    pub notes: Vec<String>,
}

/// A benchmark case.
pub struct Case {
    /// Short name, used for the plot's file and `--case`.
    pub id: &'static str,
    pub title: &'static str,
    /// The shipped scenario it runs (`assets/scenarios/NAME.toml`).
    pub scenario: &'static str,
    pub run: fn(&Options) -> anyhow::Result<CaseOutput>,
}

/// A case's result, as `validation.json` holds it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseResult {
    pub id: String,
    pub title: String,
    pub scenario: String,
    pub mode: Mode,
    pub status: Status,
    pub readings: Vec<Reading>,
    pub plot: Option<Plot>,
    pub notes: Vec<String>,
    pub wall_seconds: f64,
    pub error: Option<String>,
}

/// The case's verdict from its readings: an error or any failing reading fails it; a
/// known gap (and no failure) makes it a known gap.
pub fn case_status(readings: &[Reading]) -> Status {
    if readings.iter().any(|r| r.status == Status::Fail) {
        Status::Fail
    } else if readings.iter().any(|r| r.status == Status::KnownGap) {
        Status::KnownGap
    } else if readings.is_empty() {
        Status::Error
    } else {
        Status::Pass
    }
}

/// Runs one case; an error (a blow-up, bad input) is its result, not a panic.
pub fn run_case(case: &Case, opts: &Options) -> CaseResult {
    let started = Instant::now();
    let out = (case.run)(opts);
    let wall_seconds = started.elapsed().as_secs_f64();
    let (output, error) = match out {
        Ok(o) => (o, None),
        Err(e) => (CaseOutput::default(), Some(format!("{e:#}"))),
    };
    let status = if error.is_some() {
        Status::Error
    } else {
        case_status(&output.readings)
    };
    CaseResult {
        id: case.id.to_string(),
        title: case.title.to_string(),
        scenario: case.scenario.to_string(),
        mode: opts.mode,
        status,
        readings: output.readings,
        plot: output.plot,
        notes: output.notes,
        wall_seconds,
        error,
    }
}

/// The case called `id`.
pub fn case(id: &str) -> Option<&'static Case> {
    cases::ALL.iter().find(|c| c.id == id)
}

/// The cases' ids, for messages.
pub fn case_ids() -> Vec<&'static str> {
    cases::ALL.iter().map(|c| c.id).collect()
}

/// A run stopped early is an error of the case that names where it stopped.
pub fn completed<V: crate::space::Vector>(
    run: &crate::simulation::CollectedRun<V>,
    label: &str,
) -> anyhow::Result<()> {
    use crate::stream::Outcome;
    match &run.end.outcome {
        Outcome::Completed => Ok(()),
        // The solver's error names its step and time.
        Outcome::Failed { error, .. } => anyhow::bail!("{label}: the run failed: {error}"),
        Outcome::Stopped { reason } => anyhow::bail!(
            "{label}: the run stopped at t = {:.4} s: {reason}",
            run.end.time
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerances_judge_as_they_read() {
        assert!(Tolerance::Relative(0.1).accepts(0.48, 0.433));
        assert!(!Tolerance::Relative(0.1).accepts(0.48, 0.419));
        assert!(Tolerance::AtMost(0.05).accepts(0.0, 0.05));
        assert!(!Tolerance::AtMost(0.05).accepts(0.0, f64::NAN));
        assert!(Tolerance::Absolute(0.05).accepts(0.3, 0.26));
        assert!(!Tolerance::AtLeast(1.0).accepts(0.0, 0.9));
        assert_eq!(Tolerance::Relative(0.1).text(""), "±10%");
        assert_eq!(trim(0.4800), "0.48");
    }

    #[test]
    fn a_known_gap_is_not_a_failure_and_a_failure_is() {
        let c = Criterion {
            quantity: "q",
            unit: "",
            tolerance: Tolerance::Relative(0.1),
            tolerance_source: "t",
            known_gap: Some("docs/x.md"),
        };
        let gap = c.check(Reference::new(1.0, "r"), 1.5);
        assert_eq!(gap.status, Status::KnownGap);
        let fail = Criterion {
            known_gap: None,
            ..c
        }
        .check(Reference::new(1.0, "r"), 1.5);
        assert_eq!(case_status(std::slice::from_ref(&gap)), Status::KnownGap);
        assert_eq!(case_status(&[gap, fail]), Status::Fail);
    }

    #[test]
    fn every_case_names_a_shipped_scenario_and_ids_are_unique() {
        let ids = case_ids();
        for (i, c) in cases::ALL.iter().enumerate() {
            assert!(
                crate::scenario::builtin(c.scenario).is_some(),
                "{}: {}",
                c.id,
                c.scenario
            );
            assert!(!ids[..i].contains(&c.id), "{} twice", c.id);
        }
    }
}
