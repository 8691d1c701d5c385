//! `sediment-mps validate`: runs the core's benchmark cases (`sediment_mps_core::validation`)
//! and writes `validation.json`, `report.md`, `summary-table.md` (the README's table) and
//! one plot per case (`CASE.png`, the model against its reference) into a folder. The cases, their references and tolerances are the
//! core's; this module only runs them, shows progress and writes what they give.

use crate::plot::{Chart, draw_legend, legend_key, register_font, save_rgb};
use anyhow::Context;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use plotters::prelude::*;
use sediment_mps_core::validation::{self, Case, CaseResult, Mode, Options, Status, Style, trim};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// What `validate` was asked.
pub struct ValidateOptions {
    pub cases: Options,
    /// Only these case ids (all when empty).
    pub only: Vec<String>,
    /// Merge them into the report already in `out` ([`Report::updated`]).
    pub update: bool,
    /// Cases run at once, each on `cases.threads` solver threads.
    pub jobs: usize,
    pub out: PathBuf,
    pub quiet: bool,
}

/// `validation.json`.
#[derive(Serialize, Deserialize)]
pub struct Report {
    pub mode: Mode,
    pub scheme: Option<String>,
    pub sets: Vec<String>,
    pub threads_per_case: usize,
    pub jobs: usize,
    pub wall_seconds: f64,
    /// Cases that failed or did not run (known gaps are not counted).
    pub failures: usize,
    pub cases: Vec<CaseResult>,
    /// The cases every `--update` since the report's first run re-ran into it, in the
    /// registry's order (the others are that first run's); `wall_seconds` is then the sum
    /// of all the runs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub updated: Vec<String>,
}

impl Report {
    /// The report `validate` wrote into `out`, to update: it must exist and have been made
    /// with the same mode, scheme and `--set` fields.
    fn earlier(out: &Path, opts: &Options, sets: &[String]) -> anyhow::Result<Report> {
        let path = out.join("validation.json");
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "--update: cannot read {}: run `validate` into {} first",
                path.display(),
                out.display()
            )
        })?;
        let report: Report = serde_json::from_str(&text)
            .with_context(|| format!("--update: {} is not a validate report", path.display()))?;
        let mode = |m: Mode| match m {
            Mode::Quick => "--quick",
            Mode::Full => "the full run",
        };
        anyhow::ensure!(
            report.mode == opts.mode,
            "--update: {} was made by {}, this is {}",
            path.display(),
            mode(report.mode),
            mode(opts.mode)
        );
        anyhow::ensure!(
            report.scheme == opts.scheme && report.sets == sets,
            "--update: {} was made with scheme {:?} and --set {:?}, this run has {:?} and {:?}",
            path.display(),
            report.scheme,
            report.sets,
            opts.scheme,
            sets
        );
        Ok(report)
    }
}

/// The cases selected by `--case`, in the registry's order; an unknown id is an error
/// that lists the ids.
pub fn selected(only: &[String]) -> anyhow::Result<Vec<&'static Case>> {
    for id in only {
        anyhow::ensure!(
            validation::case(id).is_some(),
            "--case {id}: no such case; the cases are {}",
            validation::case_ids().join(", ")
        );
    }
    Ok(validation::cases::ALL
        .iter()
        .filter(|c| only.is_empty() || only.iter().any(|o| o == c.id))
        .collect())
}

/// Runs the cases, writes the report and returns it.
pub fn validate(opts: &ValidateOptions) -> anyhow::Result<Report> {
    let cases = selected(&opts.only)?;
    // Bad --scheme or --set values fail here, once, naming the field, not in every case.
    opts.cases
        .scenario_text(sediment_mps_core::scenario::DEFAULT)
        .context("validate")?;
    let sets: Vec<String> = opts
        .cases
        .sets
        .iter()
        .map(|(f, v)| format!("{f}={v}"))
        .collect();
    let earlier = if opts.update {
        anyhow::ensure!(
            !opts.only.is_empty(),
            "--update re-runs the cases named by --case: name at least one"
        );
        Some(Report::earlier(&opts.out, &opts.cases, &sets)?)
    } else {
        None
    };
    std::fs::create_dir_all(&opts.out)
        .with_context(|| format!("cannot create {}", opts.out.display()))?;
    let started = Instant::now();
    let bar = if opts.quiet {
        ProgressBar::hidden()
    } else {
        let bar =
            ProgressBar::with_draw_target(Some(cases.len() as u64), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} cases {msg}")
                .expect("a valid template")
                .progress_chars("=> "),
        );
        bar.enable_steady_tick(std::time::Duration::from_millis(500));
        bar
    };
    let running: Mutex<Vec<&str>> = Mutex::new(Vec::new());
    let results: Mutex<Vec<(usize, CaseResult)>> = Mutex::new(Vec::new());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let show = |running: &[&str]| format!("running: {}", running.join(", "));
    std::thread::scope(|s| {
        for _ in 0..opts.jobs.clamp(1, cases.len().max(1)) {
            s.spawn(|| {
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(case) = cases.get(k) else { break };
                    {
                        let mut r = running.lock().unwrap();
                        r.push(case.id);
                        bar.set_message(show(&r));
                    }
                    let result = validation::run_case(case, &opts.cases);
                    let line = format!(
                        "{:24} {:9} {:6.1} s{}",
                        case.id,
                        result.status.text(),
                        result.wall_seconds,
                        result
                            .error
                            .as_deref()
                            .map_or(String::new(), |e| format!(": {e}"))
                    );
                    if bar.is_hidden() && !opts.quiet {
                        eprintln!("{line}");
                    } else {
                        bar.println(line);
                    }
                    let mut r = running.lock().unwrap();
                    r.retain(|id| *id != case.id);
                    bar.set_message(show(&r));
                    bar.inc(1);
                    results.lock().unwrap().push((k, result));
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut results = results.into_inner().unwrap();
    results.sort_by_key(|(k, _)| *k);
    let mut cases: Vec<CaseResult> = results.into_iter().map(|(_, r)| r).collect();
    let mut wall_seconds = started.elapsed().as_secs_f64();
    let mut updated = Vec::new();
    let (mut jobs, mut threads_per_case) = (opts.jobs, opts.cases.threads);
    if let Some(earlier) = earlier {
        // The header tells how most of the cases ran: the earlier run's way.
        (jobs, threads_per_case) = (earlier.jobs, earlier.threads_per_case);
        // The registry's order: each case's new result where it was re-run, else its
        // earlier one.
        // Every case any update re-ran, this one's and the earlier ones', once each.
        updated = validation::case_ids()
            .into_iter()
            .filter(|id| {
                cases.iter().any(|c| c.id == *id) || earlier.updated.iter().any(|u| u == id)
            })
            .map(String::from)
            .collect();
        // The report's time is its cases' runs: the re-run cases' new times replace
        // their earlier ones.
        let replaced: f64 = earlier
            .cases
            .iter()
            .filter(|c| cases.iter().any(|n| n.id == c.id))
            .map(|c| c.wall_seconds)
            .sum();
        let mut merged = Vec::new();
        for id in validation::case_ids() {
            let new = cases
                .iter()
                .position(|c| c.id == id)
                .map(|k| cases.remove(k));
            if let Some(c) = new.or_else(|| earlier.cases.iter().find(|c| c.id == id).cloned()) {
                merged.push(c);
            }
        }
        cases = merged;
        wall_seconds += (earlier.wall_seconds - replaced).max(0.0);
    }
    let failures = cases
        .iter()
        .filter(|c| matches!(c.status, Status::Fail | Status::Error))
        .count();
    let report = Report {
        mode: opts.cases.mode,
        scheme: opts.cases.scheme.clone(),
        sets,
        threads_per_case,
        jobs,
        wall_seconds,
        failures,
        cases,
        updated,
    };
    write_report(&opts.out, &report)?;
    Ok(report)
}

/// Writes `validation.json`, `report.md` and each case's plot.
pub fn write_report(out: &Path, report: &Report) -> anyhow::Result<()> {
    let json = out.join("validation.json");
    std::fs::write(&json, serde_json::to_string_pretty(report)? + "\n")
        .with_context(|| format!("cannot write {}", json.display()))?;
    for case in &report.cases {
        if let Some(plot) = &case.plot {
            let path = out.join(format!("{}.png", case.id));
            draw_plot(&path, plot, &case.title, case.status)
                .with_context(|| format!("the plot of case {}", case.id))?;
        }
    }
    // The summary as the README shows it (links from the repository's top).
    let summary = out.join("summary-table.md");
    std::fs::write(&summary, summary_table(report))
        .with_context(|| format!("cannot write {}", summary.display()))?;
    let md = out.join("report.md");
    std::fs::write(&md, markdown(report)).with_context(|| format!("cannot write {}", md.display()))
}

/// A verdict's rank: pass > known gap > fail > error; a reading that is only reported
/// is not judged.
fn rank(s: Status) -> Option<u8> {
    match s {
        Status::Pass => Some(3),
        Status::KnownGap => Some(2),
        Status::Fail => Some(1),
        Status::Error => Some(0),
        Status::Reported => None,
    }
}

/// Reads a `validation.json` (to write its tables again, or to compare a run against:
/// [`regressions`]).
pub fn read_report(path: &Path) -> anyhow::Result<Report> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not a validation report", path.display()))
}

/// An error listing every regression of `report` against `baseline` (read from `path`),
/// if there is any ([`regressions`]).
pub fn require_no_regressions(
    baseline: &Report,
    report: &Report,
    path: &Path,
) -> anyhow::Result<()> {
    let found = regressions(baseline, report)?;
    anyhow::ensure!(
        found.is_empty(),
        "{} regression(s) against {}:\n{}",
        found.len(),
        path.display(),
        found.join("\n")
    );
    Ok(())
}

/// Where `report` ranks below `baseline`, one line each: a case whose verdict is lower
/// than the baseline's, and a reading (found by its case, its quantity and which of the
/// case's readings of that quantity it is) whose verdict is lower, such as a pass that
/// became a known gap. Cases that only one of the two ran are not compared; the two must
/// be of the same mode.
pub fn regressions(baseline: &Report, report: &Report) -> anyhow::Result<Vec<String>> {
    anyhow::ensure!(
        baseline.mode == report.mode,
        "--baseline: the baseline is a {:?} report and this run is {:?}",
        baseline.mode,
        report.mode
    );
    let lower = |now: Status, then: Status| match (rank(now), rank(then)) {
        (Some(a), Some(b)) => a < b,
        _ => false,
    };
    let mut found = Vec::new();
    for case in &report.cases {
        let Some(then) = baseline.cases.iter().find(|c| c.id == case.id) else {
            continue;
        };
        if lower(case.status, then.status) {
            found.push(format!(
                "{}: {} (the baseline: {})",
                case.id,
                case.status.text(),
                then.status.text()
            ));
        }
        for (k, r) in case.readings.iter().enumerate() {
            let nth = case.readings[..k]
                .iter()
                .filter(|o| o.quantity == r.quantity)
                .count();
            let Some(b) = then
                .readings
                .iter()
                .filter(|o| o.quantity == r.quantity)
                .nth(nth)
            else {
                continue;
            };
            if lower(r.status, b.status) {
                found.push(format!(
                    "{}: {}: {} (measured {}; the baseline: {}, measured {})",
                    case.id,
                    r.quantity,
                    r.status.text(),
                    r.measured,
                    b.status.text(),
                    b.measured
                ));
            }
        }
    }
    Ok(found)
}

/// Writes `report.md`, `summary-table.md` and the plots again from `out`'s
/// `validation.json`, without running a case.
pub fn rewrite(out: &Path) -> anyhow::Result<Report> {
    let report = read_report(&out.join("validation.json"))?;
    write_report(out, &report)?;
    Ok(report)
}

/// The summary the README shows, one row per case: what it checks, how many of its
/// judged readings pass, are known gaps or fail, and its first gap (measured against
/// reference, with the page that explains it). Every reading is in `report.md`.
pub fn summary_table(report: &Report) -> String {
    let mut s = String::from(
        "| case | what it checks | pass | known gap | fail | the first gap |\n|---|---|---|---|---|---|\n",
    );
    for c in &report.cases {
        let count = |st: Status| c.readings.iter().filter(|r| r.status == st).count();
        let gap = match &c.error {
            Some(e) => format!("ERROR: {}", e.replace('|', "/")),
            None => c
                .readings
                .iter()
                .find(|r| matches!(r.status, Status::Fail | Status::KnownGap))
                .map_or("—".into(), |r| {
                    let unit = if r.unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {}", r.unit)
                    };
                    let why = r
                        .known_gap
                        .as_deref()
                        .map_or(String::new(), |doc| format!(" ([why]({doc}))"));
                    format!(
                        "{}: {}{unit} against {}{unit} ({}){why}",
                        r.quantity.replace('|', "\\|"),
                        trim(r.measured),
                        trim(r.reference),
                        r.tolerance_text
                    )
                }),
        };
        s += &format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            c.id,
            c.title.replace('|', "\\|"),
            count(Status::Pass),
            count(Status::KnownGap),
            count(Status::Fail),
            gap
        );
    }
    s
}

/// The full table, one row per reading (`report.md`'s). With `links` a known
/// gap links its docs page (paths from the repository's top, as in the README).
pub fn table(report: &Report, links: bool) -> String {
    let mut s = String::from(
        "| case | quantity | reference | tolerance | measured | status |\n|---|---|---|---|---|---|\n",
    );
    for c in &report.cases {
        if let Some(e) = &c.error {
            s += &format!(
                "| {} | the run | — | — | {} | ERROR |\n",
                c.id,
                e.replace('|', "/")
            );
        }
        for r in &c.readings {
            let unit = if r.unit.is_empty() {
                String::new()
            } else {
                format!(" {}", r.unit)
            };
            let status = match (&r.status, &r.known_gap) {
                (Status::KnownGap, Some(doc)) if links => format!("known gap ([why]({doc}))"),
                (Status::KnownGap, Some(doc)) => format!("known gap ({doc})"),
                (st, _) => st.text().to_string(),
            };
            s += &format!(
                "| {} | {} | {}{unit} | {} | {}{unit} | {} |\n",
                c.id,
                r.quantity.replace('|', "\\|"),
                trim(r.reference),
                r.tolerance_text,
                trim(r.measured),
                status
            );
        }
    }
    s
}

fn markdown(report: &Report) -> String {
    let mut s = format!(
        "# Validation report\n\n{} run, scheme {}{}, {} case(s) at a time on {} solver thread(s) each, {:.0} s wall time. Made by `sediment-mps validate{}{}{} --out DIR`.\n\n",
        match report.mode {
            Mode::Quick => "Quick (coarse)",
            Mode::Full => "Full",
        },
        report
            .scheme
            .as_deref()
            .map_or("as each scenario file sets it".to_string(), |s| format!(
                "`{s}` alone"
            )),
        if report.sets.is_empty() {
            String::new()
        } else {
            format!(", with {}", report.sets.join(", "))
        },
        report.jobs,
        report.threads_per_case,
        report.wall_seconds,
        if report.mode == Mode::Quick {
            " --quick"
        } else {
            ""
        },
        report
            .scheme
            .as_deref()
            .map_or(String::new(), |s| format!(" --scheme {s}")),
        report
            .sets
            .iter()
            .map(|x| format!(" --set {x}"))
            .collect::<String>(),
    );
    if !report.updated.is_empty() {
        s += &format!(
            "Updated: {} re-run by `validate --update --case …`, the other cases from the first run into this folder; the wall time is all the runs'.\n\n",
            report
                .updated
                .iter()
                .map(|id| format!("`{id}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let gaps = report
        .cases
        .iter()
        .filter(|c| c.status == Status::KnownGap)
        .count();
    s += &format!(
        "{} case(s): {} pass, {} known gap(s), {} fail or error.\n\n",
        report.cases.len(),
        report
            .cases
            .iter()
            .filter(|c| c.status == Status::Pass)
            .count(),
        gaps,
        report.failures
    );
    s += &table(report, false);
    s += "\n";
    for c in &report.cases {
        s += &format!(
            "## {}: {}\n\nScenario `assets/scenarios/{}.toml`; {} in {:.1} s.\n\n",
            c.id,
            c.title,
            c.scenario,
            c.status.text(),
            c.wall_seconds
        );
        if c.plot.is_some() {
            s += &format!("![{}]({}.png)\n\n", c.id, c.id);
        }
        if let Some(e) = &c.error {
            s += &format!("Error: {e}\n\n");
        }
        for r in &c.readings {
            s += &format!(
                "- {}: measured {}, reference {} ({}); tolerance {} ({}): {}\n",
                r.quantity,
                trim(r.measured),
                trim(r.reference),
                r.reference_source,
                r.tolerance_text,
                r.tolerance_source,
                r.status.text()
            );
        }
        for n in &c.notes {
            s += &format!("- Note: {n}\n");
        }
        s += "\n";
    }
    s
}

/// One case's plot: the model's lines solid, theory dashed, data as circles.
fn draw_plot(
    path: &Path,
    plot: &validation::Plot,
    title: &str,
    status: Status,
) -> anyhow::Result<()> {
    register_font();
    let (width, height) = (900u32, 600u32);
    let points = plot.lines.iter().flat_map(|l| l.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(1e-9 * a.abs().max(1.0)) * 0.05;
        (a - d, b + d)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart: Chart = ChartBuilder::on(&root)
            .caption(format!("{title}: {}", status.text()), ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(plot.x_label.as_str())
            .y_desc(plot.y_label.as_str())
            .axis_desc_style(("sans-serif", 17))
            .label_style(("sans-serif", 14))
            .draw()?;
        // The k-th theory line takes the k-th model line's colour, dashed: cases list
        // them in the same order (a model quantity and its theory).
        let mut model_colour = crate::plot::SERIES_RGB.iter().cycle();
        let mut theory_colour = crate::plot::SERIES_RGB.iter().cycle();
        for line in &plot.lines {
            let pts: Vec<(f64, f64)> = line
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            match line.style {
                Style::Model => {
                    let &(r, g, b) = model_colour.next().expect("a cycle");
                    let c = RGBColor(r, g, b);
                    chart
                        .draw_series(LineSeries::new(pts, c.stroke_width(2)))?
                        .label(line.label.as_str())
                        .legend(legend_key(c, false));
                }
                Style::Theory => {
                    let &(r, g, b) = theory_colour.next().expect("a cycle");
                    let c = RGBColor(r / 2, g / 2, b / 2);
                    chart
                        .draw_series(std::iter::once(plotters::element::DashedPathElement::new(
                            pts,
                            6,
                            4,
                            c.stroke_width(2),
                        )))?
                        .label(line.label.as_str())
                        .legend(legend_key(c, true));
                }
                Style::Reference => {
                    chart
                        .draw_series(
                            pts.into_iter()
                                .map(|p| Circle::new(p, 4, BLACK.stroke_width(2))),
                        )?
                        .label(line.label.as_str())
                        .legend(|(x, y)| Circle::new((x + 12, y), 4, BLACK.stroke_width(2)));
                }
            }
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present()?;
    }
    save_rgb(path, width, height, buf)
}
