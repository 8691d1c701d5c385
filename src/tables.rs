//! The README's numbers that come from runs, in one place. Its tables between
//! `<!-- tables:NAME -->` and `<!-- /tables -->` are written from the committed captures by
//! `sediment-mps tables` (the validation summary from `captures/validation/validation.json`,
//! the cost by stage from `captures/performance/profile/*.json`, the side-by-side timings
//! from `captures/performance/side-by-side-*.txt`), and every number its sentences (and
//! the docs' summaries) quote from a run is a [`Claim`] that `sediment-mps tables --check`
//! compares with the capture it names. A test runs the check, so the prose cannot drift
//! from the data.

use crate::validate::{Report, read_report};
use anyhow::{Context, Result};
use sediment_mps_core::validation::Reading;
use std::path::{Path, PathBuf};

/// A table written from captures.
struct Block {
    name: &'static str,
    file: &'static str,
    render: fn(&Path) -> Result<String>,
}

const BLOCKS: &[Block] = &[
    Block {
        name: "validation",
        file: "README.md",
        render: |root| Ok(crate::validate::summary_table(&full(root)?)),
    },
    Block {
        name: "profile",
        file: "README.md",
        render: profile_table,
    },
    Block {
        name: "side-by-side",
        file: "README.md",
        render: side_by_side_table,
    },
];

/// A number quoted in prose: `text` with `{}` where each value goes (whitespace and line
/// breaks match any whitespace), in `file`, computed from the capture `source`.
pub struct Claim {
    pub file: &'static str,
    pub text: &'static str,
    pub source: &'static str,
    value: fn(&Path) -> Result<Vec<String>>,
}

const FULL: &str = "captures/validation/validation.json";

/// The text of the capture `rel` under `root`.
fn read_text(root: &Path, rel: &str) -> Result<String> {
    let path = root.join(rel);
    std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))
}

/// The capture `rel` under `root`, as JSON.
fn read_json(root: &Path, rel: &str) -> Result<serde_json::Value> {
    serde_json::from_str(&read_text(root, rel)?).with_context(|| format!("{rel}: not JSON"))
}

/// The number `v` of the capture `rel`, named `what` where it is missing.
fn number(v: &serde_json::Value, rel: &str, what: &str) -> Result<f64> {
    v.as_f64()
        .with_context(|| format!("{rel}: no number {what}"))
}

/// µs per particle-step of the profile report `captures/performance/profile/NAME.json`.
fn profile_us(root: &Path, name: &str) -> Result<f64> {
    let rel = format!("captures/performance/profile/{name}.json");
    number(
        &read_json(root, &rel)?["us_per_particle_step"],
        &rel,
        "us_per_particle_step",
    )
}

/// The committed full validation report.
fn full(root: &Path) -> Result<Report> {
    read_report(&root.join(FULL))
}

/// The readings of `case` in `report` whose quantity starts with `prefix` (at least one).
fn readings(report: &Report, case: &str, prefix: &str) -> Result<Vec<Reading>> {
    let c = report
        .cases
        .iter()
        .find(|c| c.id == case)
        .with_context(|| format!("no case {case} in the report"))?;
    let found: Vec<Reading> = c
        .readings
        .iter()
        .filter(|r| r.quantity.starts_with(prefix))
        .cloned()
        .collect();
    anyhow::ensure!(!found.is_empty(), "case {case} has no reading {prefix:?}");
    Ok(found)
}

/// The one reading of `case` whose quantity is exactly `quantity`.
fn reading(report: &Report, case: &str, quantity: &str) -> Result<Reading> {
    readings(report, case, quantity)?
        .into_iter()
        .find(|r| r.quantity == quantity)
        .with_context(|| format!("case {case} has no reading {quantity:?}"))
}

fn fixed(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$}")
}

/// The least and the largest of `values`, each to `decimals`.
fn range(values: impl IntoIterator<Item = f64>, decimals: usize) -> Vec<String> {
    let v: Vec<f64> = values.into_iter().collect();
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    vec![fixed(lo, decimals), fixed(hi, decimals)]
}

/// The claims, README first.
pub const CLAIMS: &[Claim] = &[
    Claim {
        file: "README.md",
        text: "(`constraint-projection-hexagonal`: {} m/s over 10 s",
        source: "captures/validation-schemes/constraint-projection-hexagonal-at-rest/validation.json",
        value: |root| {
            let path = root.join(
                "captures/validation-schemes/constraint-projection-hexagonal-at-rest/validation.json",
            );
            let q = "rms fluid speed, mean over the run's last half";
            let r = reading(&read_report(&path)?, "tank-at-rest", q)?;
            Ok(vec![format!("{:.1e}", r.measured)])
        },
    },
    Claim {
        file: "README.md",
        text: "{} s (`captures/performance/main-job.json`)",
        // Not captures/summary.json: the main job rewrites it with the user's own time.
        source: "captures/performance/main-job.json",
        value: |root| {
            let rel = "captures/performance/main-job.json";
            let wall = number(&read_json(root, rel)?["wall_seconds"], rel, "wall_seconds")?;
            Ok(vec![fixed(wall, 0)])
        },
    },
    Claim {
        file: "README.md",
        text: "Still water is not still: {} m/s rms under the paper's scheme",
        source: FULL,
        value: |root| {
            let r = reading(
                &full(root)?,
                "tank-at-rest",
                "rms fluid speed, mean over the run's last half",
            )?;
            Ok(vec![fixed(r.measured, 3)])
        },
    },
    Claim {
        file: "README.md",
        text: "and {}–{} m/s under the quiet ones (`tank-at-rest`",
        source: "captures/validation-schemes/{quiet-4d0,quiet-calibrated}/validation.json",
        value: |root| {
            let mut v = Vec::new();
            for scheme in ["quiet-4d0", "quiet-calibrated"] {
                let path = root.join(format!(
                    "captures/validation-schemes/{scheme}/validation.json"
                ));
                let report = read_report(&path)?;
                let q = "rms fluid speed, mean over the run's last half";
                v.push(reading(&report, "tank-at-rest", q)?.measured);
            }
            Ok(range(v, 3))
        },
    },
    Claim {
        file: "README.md",
        text: "the quiet scheme's dense front is still {} % slow at H/d0 = 15",
        source: FULL,
        value: |root| {
            let q = "dense (bed) front Fr = U/√(g′H), H/d0 = 15, mean of 5 members";
            let r = reading(&full(root)?, "lock-exchange", q)?;
            Ok(vec![fixed(100.0 * (1.0 - r.measured / r.reference), 1)])
        },
    },
    Claim {
        file: "README.md",
        text: "The dam-break front runs up to {} % ahead of Martin & Moyce's",
        source: FULL,
        value: |root| {
            let r = readings(
                &full(root)?,
                "dam-break-martin-moyce",
                "surge front Z = x/a",
            )?;
            Ok(vec![fixed(100.0 * r[0].measured, 0)])
        },
    },
    Claim {
        file: "README.md",
        text: "A free floating box swings by up to {} % about its draft",
        source: FULL,
        value: |root| {
            let q = "largest departure of the draft from Archimedes'";
            let r = readings(&full(root)?, "floating-box", q)?;
            Ok(vec![fixed(r[0].measured, 2)])
        },
    },
    Claim {
        file: "README.md",
        text: "a settling column settles {}–{} times faster than Richardson & Zaki's",
        source: FULL,
        value: |root| {
            let q = "upper interface's settling speed against Richardson & Zaki's";
            let r = readings(&full(root)?, "settling-column", q)?;
            Ok(range(r.iter().map(|r| r.measured / r.reference), 1))
        },
    },
    Claim {
        file: "README.md",
        text: "the paper's case's turbidity and surge still move by {}–{} % between resolutions",
        source: "captures/convergence-grains/convergence.csv",
        value: grains_convergence,
    },
    Claim {
        file: "docs/grains.md",
        text: "The most turbid window and the surge's reach move by {}–{} %.",
        source: "captures/convergence-grains/convergence.csv",
        value: grains_convergence,
    },
    Claim {
        file: "README.md",
        text: "A released cloud grows {}–{} times as fast as Koh & Chang's thermal and takes {}–{} times as long to descend; its descent moves by {} % when d0 halves",
        source: FULL,
        value: |root| {
            let report = full(root)?;
            let growth = readings(
                &report,
                "particle-cloud",
                "cloud's growth rate over Koh & Chang's α0 (regression bound)",
            )?;
            let descent = readings(
                &report,
                "particle-cloud",
                "cloud's descent time over Koh & Chang's (regression bound)",
            )?;
            let q = "cloud's descent time at d0 = 1 cm against d0 = 0.5 cm";
            let halves = reading(&report, "particle-cloud", q)?;
            let mut v = range(growth.iter().map(|r| r.measured), 1);
            v.extend(range(descent.iter().map(|r| r.measured), 1));
            v.push(fixed(100.0 * (halves.measured / halves.reference - 1.0), 0));
            Ok(v)
        },
    },
    Claim {
        file: "README.md",
        text: "µs per particle-step by `profile`, {}, 2 threads",
        source: "captures/performance/profile/date.txt",
        value: |root| {
            let date = read_text(root, "captures/performance/profile/date.txt")?;
            Ok(vec![date.trim().to_string()])
        },
    },
    Claim {
        file: "docs/performance.md",
        text: "the paper's case {} µs per particle-step at 1 cm and {} at refine 2 and 4 ({}× the 1 cm cost), the dam break {} at 6.25 mm and {} at 3.125 mm, the million-particle still tank {}.",
        source: "captures/performance/profile/*.json",
        value: |root| {
            let us = |name: &str| profile_us(root, name);
            let fine = us("paper-refine-2")?.max(us("paper-refine-4")?);
            Ok(vec![
                fixed(us("paper")?, 2),
                fixed(fine, 2),
                fixed(fine / us("paper")?, 2),
                fixed(us("dam-break")?, 2),
                fixed(us("dam-break-refine-2")?, 2),
                fixed(us("still-tank")?, 2),
            ])
        },
    },
    Claim {
        file: "docs/grains.md",
        text: "At 1 s {} of the sand's and {} of the silt's solids are more than 2 cm above the bed (`captures/grain-classes/summary.json`).",
        source: "captures/grain-classes/summary.json",
        value: |root| {
            let rel = "captures/grain-classes/summary.json";
            let s = read_json(root, rel)?;
            let classes = s["engineering"]["suspended_by_class"]
                .as_array()
                .with_context(|| format!("{rel}: no engineering.suspended_by_class"))?;
            classes
                .iter()
                .map(|c| {
                    let f = number(
                        &c["suspended_mass_fraction"],
                        rel,
                        "suspended_mass_fraction",
                    )?;
                    Ok(format!("{:.0} %", 100.0 * f))
                })
                .collect()
        },
    },
    Claim {
        file: "docs/grains.md",
        text: "gives the reach at 0.6 s as {} / {} m left and {} / {} m right at d0 = 1 / 0.5 cm, +{} % and +{} %, against +{} % and +{} % under the paper's scheme",
        source: "captures/convergence-grains{-quiet,}/convergence.csv",
        value: |root| {
            let quiet = "captures/convergence-grains-quiet/convergence.csv";
            let paper = "captures/convergence-grains/convergence.csv";
            let mut v = Vec::new();
            let sides = ["surge_left_reach_at_0.6s", "surge_right_reach_at_0.6s"];
            for q in sides {
                v.push(fixed(convergence_cell(root, quiet, q, "refine_1")?, 3));
                v.push(fixed(convergence_cell(root, quiet, q, "refine_2")?, 3));
            }
            for (rel, digits) in [(quiet, 1), (paper, 0)] {
                for q in sides {
                    let pct = convergence_cell(root, rel, q, "percent_refine_2_vs_1")?;
                    v.push(fixed(pct, digits));
                }
            }
            Ok(v)
        },
    },
    Claim {
        file: "docs/grains.md",
        text: "Over the water alone (2 to 17 cm) the most turbid window reads {}, {} and {} (−{} % and −{} %), and {} and {} under the quiet scheme (−{} %)",
        source: "captures/convergence-grains/water_windows.csv",
        value: |root| {
            let paper = water_windows(root, "convergence-grains")?;
            let quiet = water_windows(root, "convergence-grains-quiet")?;
            anyhow::ensure!(
                paper.len() == 3 && quiet.len() == 2,
                "the levels 1, 2, 4 and 1, 2"
            );
            let drop = |a: f64, b: f64| fixed(100.0 * (1.0 - b / a), 0);
            Ok(vec![
                fixed(paper[0], 3),
                fixed(paper[1], 3),
                fixed(paper[2], 3),
                drop(paper[0], paper[1]),
                drop(paper[1], paper[2]),
                fixed(quiet[0], 3),
                fixed(quiet[1], 3),
                drop(quiet[0], quiet[1]),
            ])
        },
    },
    Claim {
        file: "docs/grains.md",
        text: "At 1 s {} of the solids' mass is more than 2 cm above the bed while only {} of the solids are outside the bed-connected contacts",
        source: "captures/three-d-grains/summary.json",
        value: |root| {
            let rel = "captures/three-d-grains/summary.json";
            let e = &read_json(root, rel)?["engineering"];
            let pct = |key: &str, digits: usize| -> Result<String> {
                Ok(format!(
                    "{} %",
                    fixed(100.0 * number(&e[key], rel, key)?, digits)
                ))
            };
            Ok(vec![
                pct("suspended_mass_fraction", 0)?,
                pct("suspended_fraction", 1)?,
            ])
        },
    },
    Claim {
        file: "README.md",
        text: "Kleefsman's dam break stops at {} s",
        source: FULL,
        value: |root| {
            let q = "the run reaches its end time without a blow-up";
            let r = reading(&full(root)?, "kleefsman-2005-3d", q)?;
            Ok(vec![fixed(r.measured, 2)])
        },
    },
    Claim {
        file: "README.md",
        text: "the column's pressure reads {} % low at 3 cm",
        source: FULL,
        value: |root| {
            let q = "hydrostatic pressure in 3-D, worst |p/ρgh − 1| of 5 depths (3–12 cm)";
            let r = reading(&full(root)?, "hydrostatic-3d", q)?;
            Ok(vec![fixed(100.0 * r.measured, 1)])
        },
    },
];

/// The cell of row `quantity` and column `column` of a convergence table `rel`.
fn convergence_cell(root: &Path, rel: &str, quantity: &str, column: &str) -> Result<f64> {
    let text = read_text(root, rel)?;
    let col = text
        .lines()
        .next()
        .unwrap_or_default()
        .split(',')
        .position(|h| h == column)
        .with_context(|| format!("{rel}: no column {column}"))?;
    let line = text
        .lines()
        .find(|l| l.split(',').next() == Some(quantity))
        .with_context(|| format!("{rel}: no row {quantity}"))?;
    let cell = line.split(',').nth(col).unwrap_or_default();
    cell.parse()
        .with_context(|| format!("{rel}: row {quantity}: {cell:?} is not a number"))
}

/// The rows of `captures/convergence-grains/water_windows.csv` for `study`: each level's
/// most turbid window over the water alone.
fn water_windows(root: &Path, study: &str) -> Result<Vec<f64>> {
    let rel = "captures/convergence-grains/water_windows.csv";
    let text = read_text(root, rel)?;
    text.lines()
        .skip(1)
        .filter(|l| l.split(',').next() == Some(study))
        .map(|l| {
            let cell = l.split(',').nth(4).unwrap_or_default();
            cell.parse()
                .with_context(|| format!("{rel}: {l:?}: {cell:?} is not a number"))
        })
        .collect()
}

/// Between refine 2 and 4 with grains: the most turbid window and the surge's reach at
/// 0.6 s on either side, their changes in percent (least and largest, whole percent).
fn grains_convergence(root: &Path) -> Result<Vec<String>> {
    let rel = "captures/convergence-grains/convergence.csv";
    let mut v = Vec::new();
    for q in [
        "turbidity_max",
        "surge_left_reach_at_0.6s",
        "surge_right_reach_at_0.6s",
    ] {
        v.push(convergence_cell(root, rel, q, "percent_refine_4_vs_2")?.abs());
    }
    Ok(range(v, 0))
}

/// The profile reports of `captures/performance/profile/` the table shows, in its order:
/// (file, the row's case).
const PROFILES: &[(&str, &str)] = &[
    ("paper", "the paper's case (`--steps 100`)"),
    ("paper-refine-2", "the same, `--refine 2 --steps 40`"),
    ("paper-refine-4", "the same, `--refine 4 --steps 15`"),
    ("dam-break", "dam-break benchmark, 6.25 mm (`--steps 50`)"),
    (
        "dam-break-refine-2",
        "the same at 3.125 mm (`--refine 2 --from 0.2 --steps 60`)",
    ),
    ("still-tank", "still tank (`still-tank-1m.toml --steps 3`)"),
];

/// The cost by stage: µs per particle-step outside the PPE, in its setup and solve, and
/// the whole step, from `profile --json` reports.
fn profile_table(root: &Path) -> Result<String> {
    let mut s = String::from(
        "| case | particles | PPE (iterations per step) | outside the PPE | PPE setup + solve | step |\n|---|---|---|---|---|---|\n",
    );
    for (file, case) in PROFILES {
        let rel = format!("captures/performance/profile/{file}.json");
        let p = read_json(root, &rel)?;
        let num = |v: &serde_json::Value, what: &str| number(v, &rel, what);
        let stage = |name: &str| -> Result<f64> {
            let stages = p["stages"]
                .as_array()
                .with_context(|| format!("{rel}: no stages"))?;
            let st = stages
                .iter()
                .find(|s| s["stage"] == name)
                .with_context(|| format!("{rel}: no stage {name}"))?;
            num(&st["us_per_particle_step"], name)
        };
        let step = num(&p["us_per_particle_step"], "us_per_particle_step")?;
        let ppe = stage("ppe_preconditioner")? + stage("ppe_solve")?;
        let preconditioner = match p["preconditioner"].as_str().unwrap_or_default() {
            "EnvelopeCholesky" => "envelope factor",
            "AlgebraicMultigrid" => "multigrid",
            "IncompleteCholesky" => "IC(0)",
            other => other,
        };
        let particles = num(&p["particles"], "particles")? as u64;
        s += &format!(
            "| {case} | {} | {preconditioner} ({:.1}) | {:.2} | {:.2} | **{:.2}** |\n",
            thousands(particles),
            num(&p["ppe_iterations"], "ppe_iterations")?,
            step - ppe,
            ppe,
            step
        );
    }
    Ok(s)
}

/// 1 013 632: thin spaces between thousands, as the docs write them.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (k, c) in digits.chars().enumerate() {
        if k > 0 && (digits.len() - k).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// The newest `captures/performance/side-by-side-DATE.txt`.
fn side_by_side_file(root: &Path) -> Result<PathBuf> {
    let dir = root.join("captures/performance");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("cannot read {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("side-by-side-") && n.ends_with(".txt"))
        })
        .collect();
    files.sort();
    files
        .pop()
        .with_context(|| format!("no side-by-side-DATE.txt in {}", dir.display()))
}

/// The side-by-side timings: per code and spacing the median over the file's runs of the
/// wall time, and its µs per particle-step, from `side_by_side.sh`'s `key=value` lines.
fn side_by_side_table(root: &Path) -> Result<String> {
    let path = side_by_side_file(root)?;
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let runs: Vec<std::collections::HashMap<&str, &str>> = text
        .lines()
        .filter(|l| l.starts_with("code="))
        .map(|l| {
            l.split_whitespace()
                .filter_map(|kv| kv.split_once('='))
                .collect()
        })
        .collect();
    let median = |code: &str, dp: &str, key: &str| -> Result<f64> {
        let mut v: Vec<f64> = runs
            .iter()
            .filter(|r| r.get("code") == Some(&code) && r.get("dp") == Some(&dp))
            .filter_map(|r| r.get(key).and_then(|x| x.parse().ok()))
            .collect();
        anyhow::ensure!(
            !v.is_empty(),
            "{}: no run of {code} at dp = {dp}",
            path.display()
        );
        v.sort_by(f64::total_cmp);
        Ok(v[v.len() / 2])
    };
    let mut s = String::from(
        "| spacing, simulated time | sediment-mps | DualSPHysics 5.4 (Verlet) | polymps | against DualSPHysics | against polymps, per particle-step |\n|---|---|---|---|---|---|\n",
    );
    for (dp, label) in [
        ("0.00625", "6.25 mm, 0.5 s"),
        ("0.003125", "3.125 mm, 0.1 s"),
    ] {
        let ours = median("sediment-mps", dp, "wall_s")?;
        let dsph = median("dsph-verlet", dp, "wall_s")?;
        let polymps = median("polymps", dp, "wall_s")?;
        let per = median("polymps", dp, "us_per_particle_step")?
            / median("sediment-mps", dp, "us_per_particle_step")?;
        s += &format!(
            "| {label} | {ours:.1} s | {dsph:.1} s | {polymps:.1} s | {:.2}× | {per:.1}× |\n",
            dsph / ours
        );
    }
    Ok(s)
}

const END: &str = "<!-- /tables -->";

/// `text` with block `name`'s contents replaced by `table`.
fn with_block(text: &str, name: &str, table: &str, file: &str) -> Result<String> {
    let start = format!("<!-- tables:{name} -->");
    let a = text
        .find(&start)
        .with_context(|| format!("{file}: no {start} marker"))?
        + start.len();
    let b = a + text[a..]
        .find(END)
        .with_context(|| format!("{file}: no {END} after {start}"))?;
    Ok(format!("{}\n{table}{}", &text[..a], &text[b..]))
}

/// Writes every generated table into its file.
pub fn write(root: &Path) -> Result<Vec<String>> {
    let mut written = Vec::new();
    for b in BLOCKS {
        let path = root.join(b.file);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let table = (b.render)(root).with_context(|| format!("the table {}", b.name))?;
        let new = with_block(&text, b.name, &table, b.file)?;
        if new != text {
            std::fs::write(&path, new)
                .with_context(|| format!("cannot write {}", path.display()))?;
            written.push(format!("{}: the {} table", b.file, b.name));
        }
    }
    Ok(written)
}

/// Whitespace runs as one space, so that a claim matches across line breaks.
fn squash(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `text` with each `{}` filled by the next of `values`.
fn fill(text: &str, values: &[String]) -> Result<String> {
    let parts: Vec<&str> = text.split("{}").collect();
    anyhow::ensure!(
        parts.len() == values.len() + 1,
        "{text:?} has {} places for {} values",
        parts.len() - 1,
        values.len()
    );
    let mut out = parts[0].to_string();
    for (v, p) in values.iter().zip(&parts[1..]) {
        out += v;
        out += p;
    }
    Ok(out)
}

/// Every disagreement between the prose and the captures: a generated table that differs
/// from what its captures give, and a claim whose sentence does not hold the numbers its
/// capture gives (or whose capture cannot be read). Empty when they agree.
pub fn check(root: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    let read = |file: &str| std::fs::read_to_string(root.join(file));
    for b in BLOCKS {
        let outcome = read(b.file)
            .with_context(|| format!("cannot read {}", b.file))
            .and_then(|text| {
                let table = (b.render)(root)?;
                Ok(with_block(&text, b.name, &table, b.file)? == text)
            });
        match outcome {
            Ok(true) => {}
            Ok(false) => problems.push(format!(
                "{}: the {} table is not what its captures give (`sediment-mps tables` writes it)",
                b.file, b.name
            )),
            Err(e) => problems.push(format!("{}: the {} table: {e:#}", b.file, b.name)),
        }
    }
    for c in CLAIMS {
        let outcome = read(c.file)
            .with_context(|| format!("cannot read {}", c.file))
            .and_then(|text| {
                let values = (c.value)(root)?;
                let expected = fill(c.text, &values)?;
                Ok((squash(&text).contains(&squash(&expected)), expected))
            });
        match outcome {
            Ok((true, _)) => {}
            Ok((false, expected)) => problems.push(format!(
                "{}: expected {expected:?} (from {}), not found",
                c.file, c.source
            )),
            Err(e) => problems.push(format!(
                "{}: {:?} (from {}): {e:#}",
                c.file, c.text, c.source
            )),
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::{fill, squash, thousands, with_block};

    #[test]
    fn claims_fill_and_match_across_line_breaks() {
        let filled = fill("grows {}–{} times", &["1.4".into(), "1.5".into()]).unwrap();
        assert_eq!(filled, "grows 1.4–1.5 times");
        assert!(squash("it grows 1.4–1.5\n  times as fast").contains(&squash(&filled)));
        assert!(fill("{} and {}", &["1".into()]).is_err());
        assert_eq!(thousands(1013632), "1 013 632");
        assert_eq!(thousands(980), "980");
    }

    #[test]
    fn a_block_is_replaced_between_its_markers() {
        let text = "a\n<!-- tables:t -->\nold\n<!-- /tables -->\nb";
        let new = with_block(text, "t", "new\n", "f.md").unwrap();
        assert_eq!(new, "a\n<!-- tables:t -->\nnew\n<!-- /tables -->\nb");
        assert!(with_block(text, "u", "x", "f.md").is_err());
    }
}
