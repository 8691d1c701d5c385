//! Parameter sweeps (`sediment-mps sweep SWEEP.toml --out DIR`): a grid or a list of
//! points over scenario fields, one run per point (and seed) in `DIR/point-NNN/`, a local
//! pool as `ensemble` has; `sweep collect DIR` writes one table of every point's inputs and
//! engineering numbers. Resumable: a finished point is skipped.
//!
//! A sweep file:
//!
//! ```toml
//! scenario = "gotoh-fredsoe-2000"   # a file (relative to the sweep file) or a built-in
//! until = 0.5                       # optional end time
//! seeds = [1, 2]                    # optional: every point once per seed
//! [grid]                            # every combination of these values
//! "physics.density_solid" = [2000.0, 2650.0]
//! "blocks.0.solid_fraction" = [0.3, 0.46]
//! "derived.water_depth" = [0.17, 0.20]   # several fields at once (see below)
//! # or, instead of [grid], a list of points:
//! # [[points]]
//! # "physics.density_solid" = 2000.0
//! ```
//!
//! Field paths are the scenario file's own keys, with `blocks.K` for its K-th block.
//! `derived.water_depth` and `derived.hopper_width` each move several fields at once
//! (defined in [`derived`]); they are applied after the plain fields.
//!
//! Each point runs in its folder from what the folder holds (`point-scenario.toml`, the
//! end time and seed in `point-run.json`) through [`run_point`], whether the local pool
//! runs it or a task of a Slurm job array ([`slurm`], `--scheduler slurm`) does; a point
//! that cannot run leaves its error in `error.txt`.

use crate::headless::{self, RunOptions};
use crate::status::{RunResult, Status};
use anyhow::{Context, bail};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

pub mod derived;
pub mod slurm;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    scenario: String,
    until: Option<f64>,
    #[serde(default)]
    seeds: Vec<u64>,
    grid: Option<BTreeMap<String, Vec<toml::Value>>>,
    points: Option<Vec<BTreeMap<String, toml::Value>>>,
}

/// One run of a sweep: its inputs (field path → value) and seed.
#[derive(Clone, Debug)]
pub struct Point {
    pub id: usize,
    pub inputs: Vec<(String, toml::Value)>,
    pub seed: Option<u64>,
    /// The scenario text with the inputs written in.
    pub text: String,
}

/// Reads a sweep file and builds its points, each checked as a scenario: a bad field or
/// value is an error naming the sweep file, the point and the field.
pub fn load(path: &Path) -> anyhow::Result<(Vec<Point>, Option<f64>)> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {file}"))?;
    let sweep: SweepFile = toml::from_str(&text).map_err(|e| anyhow::anyhow!("{file}: {e}"))?;
    let spec = match path.parent().map(|d| d.join(&sweep.scenario)) {
        Some(p) if p.exists() => p.display().to_string(),
        _ => sweep.scenario.clone(),
    };
    let (base, base_file) = crate::scenario::Scenario::load_text(&spec)
        .map_err(|e| anyhow::anyhow!("{file}: field `scenario`: {e}"))?;
    let combos: Vec<Vec<(String, toml::Value)>> = match (&sweep.grid, &sweep.points) {
        (Some(_), Some(_)) => bail!("{file}: give [grid] or [[points]], not both"),
        (None, None) => bail!("{file}: no [grid] and no [[points]]: nothing to sweep"),
        (Some(grid), None) => {
            let mut combos = vec![Vec::new()];
            for (field, values) in grid {
                if values.is_empty() {
                    bail!("{file}: field `grid.{field}`: an empty list of values");
                }
                combos = combos
                    .into_iter()
                    .flat_map(|c| {
                        values.iter().map(move |v| {
                            let mut c = c.clone();
                            c.push((field.clone(), v.clone()));
                            c
                        })
                    })
                    .collect();
            }
            combos
        }
        (None, Some(points)) => {
            if points.is_empty() {
                bail!("{file}: field `points`: no point");
            }
            points
                .iter()
                .map(|p| p.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
                .collect()
        }
    };
    let seeds: Vec<Option<u64>> = if sweep.seeds.is_empty() {
        vec![None]
    } else {
        sweep.seeds.iter().copied().map(Some).collect()
    };
    let mut points = Vec::new();
    for inputs in combos {
        for &seed in &seeds {
            let id = points.len();
            let mut doc: toml_edit::DocumentMut = base
                .parse()
                .map_err(|e| anyhow::anyhow!("{base_file}: {e}"))?;
            let is_derived = |f: &str| f.starts_with("derived.");
            for (field, value) in inputs.iter().filter(|(f, _)| !is_derived(f)) {
                set_field(&mut doc, field, value)
                    .map_err(|e| anyhow::anyhow!("{file}: point {id}: field `{field}`: {e}"))?;
            }
            let label = format!("{file}: point {id}");
            let mut scenario = crate::scenario::Scenario::from_toml(&doc.to_string(), &label)?;
            for (field, _) in inputs.iter().filter(|(f, _)| is_derived(f)) {
                let name = &field["derived.".len()..];
                if !derived::NAMES.contains(&name) {
                    let known = derived::NAMES.map(|n| format!("derived.{n}")).join(", ");
                    bail!("{label}: field `{field}`: no such derived field (there are {known})");
                }
            }
            for name in derived::NAMES {
                let field = format!("derived.{name}");
                let Some((_, value)) = inputs.iter().find(|(f, _)| *f == field) else {
                    continue;
                };
                let here = format!("{label}: field `{field}`");
                let sets = derived::expand(name, value, &scenario)
                    .map_err(|e| anyhow::anyhow!("{here}: {e}"))?;
                for (path, v) in &sets {
                    if inputs.iter().any(|(f, _)| f == path) {
                        bail!("{here}: it sets `{path}`, which the point sets too");
                    }
                    set_field(&mut doc, path, v).map_err(|e| anyhow::anyhow!("{here}: {e}"))?;
                }
                scenario = crate::scenario::Scenario::from_toml(&doc.to_string(), &here)?;
            }
            let text = doc.to_string();
            points.push(Point {
                id,
                inputs: inputs.clone(),
                seed,
                text,
            });
        }
    }
    Ok((points, sweep.until))
}

/// The `k`-th table of the array of tables `name` (`None`: the scenario has none).
fn nth_table<'a>(
    tables: Option<&'a mut toml_edit::ArrayOfTables>,
    name: &str,
    k: &str,
) -> anyhow::Result<&'a mut toml_edit::Table> {
    let index: usize = k
        .parse()
        .with_context(|| format!("`{k}` is not an index of `{name}`"))?;
    let tables = tables.with_context(|| format!("the scenario has no [[{name}]]"))?;
    let n = tables.len();
    tables
        .get_mut(index)
        .with_context(|| format!("no {name} {index}: the scenario has {n}"))
}

/// Writes `value` at the dotted `path` of a scenario document: `TABLE.FIELD` (for
/// example `physics.density_solid`), `ARRAY.K.FIELD` for the K-th of an array of tables
/// (`blocks.0.solid_fraction`), `TABLE.ARRAY.K.FIELD` for one inside a table
/// (`sediment.classes.0.fraction`), or a top-level `FIELD`.
fn set_field(
    doc: &mut toml_edit::DocumentMut,
    path: &str,
    value: &toml::Value,
) -> anyhow::Result<()> {
    let v = toml_edit::value(to_edit(value)?);
    match path.split('.').collect::<Vec<_>>()[..] {
        [field] => {
            doc[field] = v;
        }
        [table, field] => {
            if doc.get(table).is_none() {
                doc[table] = toml_edit::table();
            }
            let t = doc[table]
                .as_table_like_mut()
                .with_context(|| format!("`{table}` is not a table"))?;
            t.insert(field, v);
        }
        [array, k, field] => {
            let tables = doc.get_mut(array).and_then(|i| i.as_array_of_tables_mut());
            nth_table(tables, array, k)?.insert(field, v);
        }
        [table, array, k, field] => {
            let tables = doc
                .get_mut(table)
                .and_then(|t| t.as_table_like_mut())
                .and_then(|t| t.get_mut(array))
                .and_then(|i| i.as_array_of_tables_mut());
            nth_table(tables, &format!("{table}.{array}"), k)?.insert(field, v);
        }
        _ => bail!("a field path is FIELD, TABLE.FIELD, ARRAY.K.FIELD or TABLE.ARRAY.K.FIELD"),
    }
    Ok(())
}

fn to_edit(v: &toml::Value) -> anyhow::Result<toml_edit::Value> {
    Ok(match v {
        toml::Value::Float(f) => (*f).into(),
        toml::Value::Integer(i) => (*i).into(),
        toml::Value::Boolean(b) => (*b).into(),
        toml::Value::String(s) => s.as_str().into(),
        toml::Value::Array(a) => {
            let mut arr = toml_edit::Array::new();
            for x in a {
                arr.push(to_edit(x)?);
            }
            arr.into()
        }
        other => bail!("{other} cannot be a scenario value"),
    })
}

/// The folder of point `id` in a sweep's output folder.
pub fn point_dir(out: &Path, id: usize) -> PathBuf {
    out.join(format!("point-{id:03}"))
}

/// What a point's run needs beside its scenario, in its folder (`point-run.json`), so
/// that `sweep run-point DIR N` runs it from the folder alone.
#[derive(Debug, Serialize, Deserialize)]
struct PointRun {
    until: Option<f64>,
    seed: Option<u64>,
}

const RUN_FILE: &str = "point-run.json";
/// A point whose run could not start (or ended in an error before its summary) says why here.
const ERROR_FILE: &str = "error.txt";

/// Runs every point not yet finished, `jobs` at a time, then writes the table.
pub fn run(
    sweep: &Path,
    out: &Path,
    jobs: usize,
    progress: bool,
    stop: Option<Arc<AtomicBool>>,
) -> anyhow::Result<Vec<(usize, RunResult)>> {
    let (points, until) = load(sweep)?;
    crate::output::prepare_output_dir(out)?;
    let results = crate::ensemble::pool(&points, jobs, stop.as_deref(), |p| {
        let dir = point_dir(out, p.id);
        let status = if crate::ensemble::finished(&dir) {
            RunResult::new(Status::Skipped)
        } else {
            match write_point(&dir, p, until) {
                Ok(()) => run_point(out, p.id, stop.clone()),
                Err(e) => record_failure(&dir, &e),
            }
        };
        if progress {
            eprintln!("point {}: {status}", p.id);
        }
        (p.id, status)
    });
    collect(out)?;
    let mut results = results;
    results.sort_by_key(|(id, _)| *id);
    Ok(results)
}

/// `sweep SWEEP.toml --out DIR` on the local pool: [`run`], then an error naming every
/// point that did not finish (a run again resumes them).
pub fn run_all(
    sweep: &Path,
    out: &Path,
    jobs: usize,
    progress: bool,
    stop: Option<Arc<AtomicBool>>,
) -> anyhow::Result<()> {
    let results = run(sweep, out, jobs, progress, stop)?;
    let failed: Vec<String> = results
        .iter()
        .filter(|(_, s)| !s.finished())
        .map(|(id, s)| format!("point {id}: {s}"))
        .collect();
    eprintln!(
        "{} points; table in {}",
        results.len(),
        out.join("sweep.csv").display()
    );
    anyhow::ensure!(
        failed.is_empty(),
        "{} of {} points did not finish (run again to resume):\n{}",
        failed.len(),
        results.len(),
        failed.join("\n")
    );
    Ok(())
}

/// Runs point `id` of the sweep in `out` from what its folder holds (written by
/// [`run`] or [`slurm::submit`]), one solver thread, and returns its status: completed,
/// skipped (finished before), stopped or failed. The local pool and every task of a Slurm
/// job array run their points through this one function.
pub fn run_point(out: &Path, id: usize, stop: Option<Arc<AtomicBool>>) -> RunResult {
    let dir = point_dir(out, id);
    if crate::ensemble::finished(&dir) {
        return RunResult::new(Status::Skipped);
    }
    let _ = std::fs::remove_file(dir.join(ERROR_FILE));
    let run = || -> anyhow::Result<RunResult> {
        let path = dir.join(RUN_FILE);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let pr: PointRun = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a point's run file", path.display()))?;
        let r = headless::run_plane(
            &RunOptions {
                scenario: dir.join(SCENARIO_FILE).display().to_string(),
                until: pr.until,
                out: dir.clone(),
                threads: Some(1),
                seed: pr.seed,
                stop,
                ..Default::default()
            },
            "sweep",
        )?;
        Ok(RunResult::of(&r.end.outcome, false))
    };
    run().unwrap_or_else(|e| record_failure(&dir, &e))
}

/// Writes a point's error into its folder and returns its status.
fn record_failure(dir: &Path, e: &anyhow::Error) -> RunResult {
    let msg = format!("{e:#}");
    let _ = std::fs::create_dir_all(dir);
    let _ = std::fs::write(dir.join(ERROR_FILE), format!("{msg}\n"));
    RunResult::failed(msg)
}

const SCENARIO_FILE: &str = "point-scenario.toml";

/// The point's inputs (`point.toml`), its scenario and how to run it (end time, seed), in
/// its folder.
fn write_point(dir: &Path, p: &Point, until: Option<f64>) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut inputs = toml::Table::new();
    for (k, v) in &p.inputs {
        inputs.insert(k.clone(), v.clone());
    }
    if let Some(s) = p.seed {
        inputs.insert("seed".into(), toml::Value::Integer(s as i64));
    }
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    write("point.toml", &toml::to_string(&inputs)?)?;
    write(SCENARIO_FILE, &p.text)?;
    let run = PointRun {
        until,
        seed: p.seed,
    };
    write(RUN_FILE, &serde_json::to_string_pretty(&run)?)
}

/// A point folder's status: from its `summary.json`, else its recorded error; None for a
/// point not finished (the table writes `not finished`).
pub fn point_status(dir: &Path) -> Option<RunResult> {
    crate::status::recorded(dir).or_else(|| {
        std::fs::read_to_string(dir.join(ERROR_FILE))
            .ok()
            .map(|e| RunResult::failed(e.trim()))
    })
}

/// `sweep.csv` in `out`: one row per point folder: its inputs (from `point.toml`), its
/// status and its engineering numbers (from `summary.json`; empty for a point that did not
/// finish, whose error is in the status).
pub fn collect(out: &Path) -> anyhow::Result<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(out)
        .with_context(|| format!("cannot read {}", out.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("point-"))
        })
        .collect();
    dirs.sort();
    let mut rows: Vec<(String, BTreeMap<String, String>)> = Vec::new();
    let mut input_names: Vec<String> = Vec::new();
    for d in &dirs {
        let name = d.file_name().unwrap().to_string_lossy().to_string();
        let mut row = BTreeMap::new();
        if let Ok(t) = std::fs::read_to_string(d.join("point.toml"))
            && let Ok(table) = t.parse::<toml::Table>()
        {
            for (k, v) in table {
                if !input_names.contains(&k) {
                    input_names.push(k.clone());
                }
                row.insert(k, v.to_string());
            }
        }
        let summary = std::fs::read_to_string(d.join("summary.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
        let status = point_status(d).map_or("not finished".into(), |r| r.to_string());
        row.insert("status".into(), status.replace([',', '\n'], ";"));
        if let Some(s) = &summary {
            let num =
                |v: &serde_json::Value| v.as_f64().map_or(String::new(), |x| format!("{x:.6}"));
            let e = &s["engineering"];
            let b = &s["bottom_surge"];
            for (k, v) in [
                ("bed_impact_s", &e["bed_impact_s"]),
                ("suspended_fraction", &e["suspended_fraction"]),
                ("water_concentration", &e["water_concentration"]),
                ("footprint_min_m", &e["footprint_m"][0]),
                ("footprint_max_m", &e["footprint_m"][1]),
                ("centroid_m", &e["centroid_m"]),
                ("spread_m", &e["spread_m"]),
                ("run_up_left_m", &e["run_up_left_m"]),
                ("run_up_right_m", &e["run_up_right_m"]),
                ("surge_left_reach_m", &b["left_reach_m"]),
                ("surge_right_reach_m", &b["right_reach_m"]),
                ("surge_left_speed_m_s", &b["left_speed_m_s"]),
                ("surge_right_speed_m_s", &b["right_speed_m_s"]),
            ] {
                row.insert(k.into(), num(v));
            }
            for p in s["probes"].as_array().into_iter().flatten() {
                let name = p["name"].as_str().unwrap_or("?");
                row.insert(format!("arrival_{name}_s"), num(&p["arrival_s"]));
            }
        }
        rows.push((name, row));
    }
    let mut columns: Vec<String> = input_names;
    for (_, row) in &rows {
        for k in row.keys() {
            if !columns.contains(k) {
                columns.push(k.clone());
            }
        }
    }
    let path = out.join("sweep.csv");
    let mut f = std::io::BufWriter::new(
        std::fs::File::create(&path)
            .with_context(|| format!("cannot create {}", path.display()))?,
    );
    writeln!(f, "point,{}", columns.join(","))?;
    for (name, row) in &rows {
        let cells: Vec<&str> = columns
            .iter()
            .map(|c| row.get(c).map_or("", String::as_str))
            .collect();
        writeln!(f, "{name},{}", cells.join(","))?;
    }
    f.flush()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}
