//! Ensembles of dumps (`sediment-mps ensemble`): one run per seed of the sediment's random
//! placement, each in `DIR/seed-N/` as `run` writes it, N at a time; then every series as
//! its mean and 10/50/90 % bands over the seeds, the probes' arrival statistics, and
//! figures. Resumable: a finished seed is skipped, an unfinished one continues from its
//! last checkpoint.

use crate::headless::{self, RunOptions};
use crate::status::{RunResult, Status};
use anyhow::{Context, bail};
use plotters::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

pub struct EnsembleOptions {
    /// A scenario file or built-in name with at least one mixture block.
    pub scenario: String,
    pub seeds: Vec<u64>,
    /// Runs at a time (each on one solver thread).
    pub jobs: usize,
    pub refine: Option<u32>,
    pub until: Option<f64>,
    pub out: PathBuf,
    pub progress: bool,
    pub stop: Option<Arc<AtomicBool>>,
}

/// "1-16", "3", "1,4,9" or "1-4,8": the seeds, in order, each once.
pub fn parse_seeds(spec: &str) -> anyhow::Result<Vec<u64>> {
    let mut seeds = Vec::new();
    for part in spec.split(',').map(str::trim) {
        let bad = || anyhow::anyhow!("--seeds {spec:?}: {part:?} is not N or N-M");
        let (a, b) = match part.split_once('-') {
            Some((a, b)) => (a.trim().parse::<u64>(), b.trim().parse::<u64>()),
            None => (part.parse::<u64>(), part.parse::<u64>()),
        };
        let (a, b) = (a.map_err(|_| bad())?, b.map_err(|_| bad())?);
        if a > b {
            bail!("--seeds {spec:?}: {part:?} runs backwards");
        }
        for s in a..=b {
            if !seeds.contains(&s) {
                seeds.push(s);
            }
        }
    }
    if seeds.is_empty() {
        bail!("--seeds {spec:?}: no seed");
    }
    Ok(seeds)
}

/// How one seed's run went.
#[derive(Clone, Debug, Serialize)]
pub struct SeedResult {
    pub seed: u64,
    #[serde(flatten)]
    pub result: RunResult,
}

fn seed_dir(out: &Path, seed: u64) -> PathBuf {
    out.join(format!("seed-{seed}"))
}

/// Whether a run's folder holds a finished run (summary.json says completed).
pub(crate) fn finished(dir: &Path) -> bool {
    crate::status::recorded(dir).is_some_and(|r| r.status == Status::Completed)
}

/// The checkpoint an unfinished seed continues from: the last one written.
pub(crate) fn last_checkpoint(dir: &Path) -> Option<PathBuf> {
    let ck = dir.join("checkpoints");
    let last = ck.join("checkpoint_last.json");
    if last.exists() {
        return Some(last);
    }
    let mut found: Vec<PathBuf> = std::fs::read_dir(&ck)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    found.sort();
    found.pop()
}

fn run_seed(opts: &EnsembleOptions, seed: u64) -> SeedResult {
    let dir = seed_dir(&opts.out, seed);
    let result = |result: RunResult| SeedResult { seed, result };
    if finished(&dir) {
        return result(RunResult::new(Status::Skipped));
    }
    let resume = last_checkpoint(&dir);
    let resumed = resume.is_some();
    let run = RunOptions {
        scenario: opts.scenario.clone(),
        until: opts.until,
        out: dir.clone(),
        threads: Some(1),
        progress: false,
        checkpoint_every: Some(0.1),
        seed: (!resumed).then_some(seed),
        refine: if resumed { None } else { opts.refine },
        resume,
        stop: opts.stop.clone(),
        ..Default::default()
    };
    match headless::run_plane(&run, "ensemble") {
        Ok(report) => result(RunResult::of(&report.end.outcome, resumed)),
        Err(e) => result(RunResult::failed(format!("{e:#}"))),
    }
}

/// Runs `job` on every item, `jobs` at a time (each job runs on a thread of its own; the
/// results come back in any order). Stops taking new items once `stop` is set.
pub(crate) fn pool<T: Sync, R: Send>(
    items: &[T],
    jobs: usize,
    stop: Option<&AtomicBool>,
    job: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1).min(items.len()) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(k) else { break };
                    if stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
                        break;
                    }
                    let r = job(item);
                    results.lock().unwrap().push(r);
                }
            });
        }
    });
    results.into_inner().unwrap()
}

/// Runs every seed (`jobs` at a time), then aggregates into `out`. Returns each seed's
/// result; failed seeds are reported and leave the others alone.
pub fn run(opts: &EnsembleOptions) -> anyhow::Result<Vec<SeedResult>> {
    crate::output::prepare_output_dir(&opts.out)?;
    let mut results = pool(&opts.seeds, opts.jobs, opts.stop.as_deref(), |&seed| {
        let r = run_seed(opts, seed);
        if opts.progress {
            eprintln!("seed {seed}: {}", r.result);
        }
        r
    });
    results.sort_by_key(|r| r.seed);
    let done: Vec<u64> = results
        .iter()
        .filter(|r| r.result.finished())
        .map(|r| r.seed)
        .collect();
    aggregate(&opts.out, &done, &results)?;
    Ok(results)
}

/// The mean and the 10, 50 and 90 % quantiles of a set of values (linear interpolation
/// between the order statistics, as numpy's default).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Band {
    pub n: usize,
    pub mean: f64,
    pub p10: f64,
    pub p50: f64,
    pub p90: f64,
}

pub fn band(values: &[f64]) -> Option<Band> {
    if values.is_empty() {
        return None;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let h = p * (v.len() - 1) as f64;
        let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
        v[lo] + (h - lo as f64) * (v[hi] - v[lo])
    };
    Some(Band {
        n: v.len(),
        mean: v.iter().sum::<f64>() / v.len() as f64,
        p10: q(0.1),
        p50: q(0.5),
        p90: q(0.9),
    })
}

/// A CSV's columns by name, its rows in order (empty cells are `None`).
type Columns = BTreeMap<String, Vec<Option<f64>>>;

/// One CSV of a run as [`Columns`].
fn read_columns(path: &Path) -> anyhow::Result<Columns> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .with_context(|| format!("{}: empty", path.display()))?
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols: BTreeMap<String, Vec<Option<f64>>> =
        names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for line in lines {
        for (name, cell) in names.iter().zip(line.split(',')) {
            cols.get_mut(name).unwrap().push(cell.parse().ok());
        }
    }
    Ok(cols)
}

/// A series over the seeds: per frame, the band of the seeds' values.
#[derive(Clone, Debug, Serialize)]
pub struct EnsembleSeries {
    pub name: String,
    pub time_s: Vec<f64>,
    pub bands: Vec<Option<Band>>,
}

// Over 100 lines: one pass over the members' series that fills every aggregate table and figure in the order they are written.
/// Reads the seeds' series and writes `ensemble.csv`, `ensemble.json` and the figures.
fn aggregate(out: &Path, seeds: &[u64], results: &[SeedResult]) -> anyhow::Result<()> {
    let mut per_series: BTreeMap<String, Vec<Vec<Option<f64>>>> = BTreeMap::new();
    let mut times: Vec<f64> = Vec::new();
    let mut arrivals: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut never: BTreeMap<String, usize> = BTreeMap::new();
    let (mut a_pairs, mut b_pairs) = (0usize, 0usize);
    // Each seed's bed.csv, read once: its series here, its profiles for deposit.png.
    let mut beds: Vec<Columns> = Vec::new();
    for &seed in seeds {
        let dir = seed_dir(out, seed);
        for (file, prefix, skip) in [
            ("probes.csv", "", &["time_s", "step"][..]),
            ("suspended.csv", "", &["time_s", "solids"][..]),
            ("surge.csv", "surge_", &["time_s"][..]),
            ("bed.csv", "deposit_", &["time_s"][..]),
        ] {
            let mut cols = read_columns(&dir.join(file))?;
            if file == "bed.csv" {
                beds.push(cols.clone());
            }
            // The thickness profile's bins are drawn at chosen times (deposit.png), not
            // aggregated as series each.
            cols.retain(|name, _| !name.starts_with("h_"));
            if times.is_empty()
                && let Some(t) = cols.get("time_s")
            {
                times = t.iter().map(|v| v.unwrap_or(f64::NAN)).collect();
            }
            for (name, values) in cols {
                if !skip.contains(&name.as_str()) {
                    per_series
                        .entry(format!("{prefix}{name}"))
                        .or_default()
                        .push(values);
                }
            }
        }
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("summary.json"))
                .with_context(|| format!("cannot read {}", dir.join("summary.json").display()))?,
        )?;
        a_pairs += usize::from(summary["paper_pairs"]["a_pair_at_0_3_s"] == true);
        b_pairs += usize::from(summary["paper_pairs"]["b_pair_0_6_to_0_8_s"] == true);
        for p in summary["probes"].as_array().into_iter().flatten() {
            let name = p["name"].as_str().unwrap_or("?").to_string();
            match p["arrival_s"].as_f64() {
                Some(t) => arrivals.entry(name).or_default().push(t),
                None => *never.entry(name).or_default() += 1,
            }
        }
    }
    let series: Vec<EnsembleSeries> = per_series
        .into_iter()
        .map(|(name, runs)| {
            let frames = runs.iter().map(Vec::len).min().unwrap_or(0);
            let bands = (0..frames)
                .map(|k| band(&runs.iter().filter_map(|r| r[k]).collect::<Vec<_>>()))
                .collect();
            EnsembleSeries {
                name,
                time_s: times.iter().copied().take(frames).collect(),
                bands,
            }
        })
        .collect();
    write_series(&out.join("ensemble.csv"), &series)?;
    #[derive(Serialize)]
    struct Arrival {
        probe: String,
        reached: usize,
        never: usize,
        arrival_s: Option<Band>,
    }
    let arrival: Vec<Arrival> = arrivals
        .keys()
        .chain(never.keys())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .map(|p| Arrival {
            probe: p.clone(),
            reached: arrivals.get(p).map_or(0, Vec::len),
            never: never.get(p).copied().unwrap_or(0),
            arrival_s: arrivals.get(p).and_then(|v| band(v)),
        })
        .collect();
    #[derive(Serialize)]
    struct Report<'a> {
        seeds: &'a [SeedResult],
        runs_aggregated: usize,
        /// Dumps with A/A′ at 0.3 s and with B/B′ in 0.6–0.8 s (summary.json's paper_pairs).
        a_pair_dumps: usize,
        b_pair_dumps: usize,
        probe_arrivals: Vec<Arrival>,
        series: &'a [EnsembleSeries],
    }
    let path = out.join("ensemble.json");
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(&path)
            .with_context(|| format!("cannot create {}", path.display()))?,
    );
    serde_json::to_writer_pretty(
        &mut f,
        &Report {
            seeds: results,
            runs_aggregated: seeds.len(),
            a_pair_dumps: a_pairs,
            b_pair_dumps: b_pairs,
            probe_arrivals: arrival,
            series: &series,
        },
    )?;
    writeln!(f)?;
    f.flush()
        .with_context(|| format!("cannot write {}", path.display()))?;
    let pick = |names: &[&str]| -> Vec<&EnsembleSeries> {
        series
            .iter()
            .filter(|s| names.iter().any(|n| s.name.starts_with(n)))
            .collect()
    };
    band_figure(
        &out.join("ensemble_fig4.png"),
        &pick(&["c_"]),
        "Sediment concentration near the bottom: mean, 10–90 % band",
        "solid concentration c (–)",
    )?;
    band_figure(
        &out.join("suspended.png"),
        &pick(&["suspended_mass_fraction"]),
        "Solids in suspension (mass more than 2 cm above the bed): mean, 10–90 % band",
        "fraction of the solids' mass (–)",
    )?;
    deposit_figure(&out.join("deposit.png"), &beds, &[0.5, 1.0])?;
    band_figure(
        &out.join("surge.png"),
        &pick(&["surge_"]),
        "Bottom surge: reach from the centre line, mean, 10–90 % band",
        "reach (m)",
    )?;
    Ok(())
}

/// `ensemble.csv`: one row per series and frame: the band over the seeds.
fn write_series(path: &Path, series: &[EnsembleSeries]) -> anyhow::Result<()> {
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?,
    );
    writeln!(f, "series,time_s,n,mean,p10,p50,p90")?;
    for s in series {
        for (t, b) in s.time_s.iter().zip(&s.bands) {
            match b {
                Some(b) => writeln!(
                    f,
                    "{},{t:.6},{},{:.6},{:.6},{:.6},{:.6}",
                    s.name, b.n, b.mean, b.p10, b.p50, b.p90
                )?,
                None => writeln!(f, "{},{t:.6},0,,,,", s.name)?,
            }
        }
    }
    f.flush()
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The series' means as lines over their 10–90 % bands, against time.
fn band_figure(
    path: &Path,
    series: &[&EnsembleSeries],
    title: &str,
    y_desc: &str,
) -> anyhow::Result<()> {
    band_figure_axes(path, series, title, "time t (s)", y_desc)
}

/// The same against any abscissa (the series' `time_s` holds it).
fn band_figure_axes(
    path: &Path,
    series: &[&EnsembleSeries],
    title: &str,
    x_desc: &str,
    y_desc: &str,
) -> anyhow::Result<()> {
    crate::plot::register_font();
    let (width, height) = (1000u32, 560u32);
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let points = |s: &EnsembleSeries, f: fn(&Band) -> f64| -> Vec<(f64, f64)> {
            s.time_s
                .iter()
                .zip(&s.bands)
                .filter_map(|(t, b)| b.as_ref().map(|b| (*t, f(b))))
                .collect()
        };
        let t_max = series
            .iter()
            .flat_map(|s| s.time_s.iter().copied())
            .fold(1e-3, f64::max);
        let y_max = series
            .iter()
            .flat_map(|s| points(s, |b| b.p90))
            .map(|p| p.1)
            .fold(1e-3, f64::max)
            * 1.05;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..t_max, 0.0..y_max)?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .axis_desc_style(("sans-serif", 18))
            .label_style(("sans-serif", 15))
            .draw()?;
        for (s, &(r, g, b)) in series.iter().zip(crate::plot::SERIES_RGB.iter().cycle()) {
            let color = RGBColor(r, g, b);
            let mut band = points(s, |b| b.p10);
            band.extend(points(s, |b| b.p90).into_iter().rev());
            chart.draw_series(std::iter::once(Polygon::new(band, color.mix(0.2).filled())))?;
            chart
                .draw_series(LineSeries::new(
                    points(s, |b| b.mean),
                    color.stroke_width(2),
                ))?
                .label(s.name.clone())
                .legend(crate::plot::legend_key(color, false));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.9))
            .label_font(("sans-serif", 15))
            .draw()?;
        root.present()?;
    }
    crate::plot::save_rgb(path, width, height, buf)
}

/// The deposit's thickness profiles at `times` (the frame nearest each) of the seeds'
/// `bed.csv` columns: per bed bin the mean over the seeds with its 10–90 % band.
fn deposit_figure(path: &Path, beds: &[Columns], times: &[f64]) -> anyhow::Result<()> {
    let mut profiles: Vec<(f64, Vec<f64>, Vec<Band>)> = Vec::new();
    for &t in times {
        let mut per_seed: Vec<Vec<f64>> = Vec::new();
        let mut xs: Vec<f64> = Vec::new();
        let mut t_found = t;
        for cols in beds {
            let time: Vec<f64> = cols["time_s"]
                .iter()
                .map(|v| v.unwrap_or(f64::NAN))
                .collect();
            let Some(k) = (0..time.len())
                .min_by(|&a, &b| (time[a] - t).abs().total_cmp(&(time[b] - t).abs()))
            else {
                continue;
            };
            if (time[k] - t).abs() > 0.05 {
                continue; // the run ended before t
            }
            t_found = time[k];
            let bins: Vec<(&String, &Vec<Option<f64>>)> =
                cols.iter().filter(|(n, _)| n.starts_with("h_")).collect();
            let mut row: Vec<(f64, f64)> = bins
                .iter()
                .map(|(n, v)| {
                    (
                        n[2..].parse::<f64>().unwrap_or(f64::NAN),
                        v[k].unwrap_or(0.0),
                    )
                })
                .collect();
            row.sort_by(|a, b| a.0.total_cmp(&b.0));
            xs = row.iter().map(|r| r.0).collect();
            per_seed.push(row.into_iter().map(|r| r.1).collect());
        }
        if per_seed.is_empty() {
            continue;
        }
        let bands: Vec<Band> = (0..xs.len())
            .filter_map(|b| band(&per_seed.iter().map(|p| p[b]).collect::<Vec<_>>()))
            .collect();
        profiles.push((t_found, xs, bands));
    }
    let series: Vec<EnsembleSeries> = profiles
        .into_iter()
        .map(|(t, xs, bands)| EnsembleSeries {
            name: format!("t = {t:.2} s"),
            time_s: xs,
            bands: bands.into_iter().map(Some).collect(),
        })
        .collect();
    let refs: Vec<&EnsembleSeries> = series.iter().collect();
    band_figure_axes(
        path,
        &refs,
        "Deposit: solid thickness along the bed, mean, 10–90 % band",
        "position along the bed x (m)",
        "solid thickness h (m)",
    )
}
