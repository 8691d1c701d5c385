//! The frames of a finished run, read back from its output folder: `scenario.toml` (the
//! scenario as it ran), `particles/frame_NNNNN.csv` (written by `run --particles`) and
//! `probes.csv`. `figures --from-run DIR` feeds them to the figure collector, the same
//! consumer that a live run feeds, so the figures do not need the case to be run again.

use crate::scenario::Scenario;
use crate::solver::Kind;
use crate::stream::{Frame, ProbeSample};
use anyhow::{Context, bail};
use glam::DVec2;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The scenario file a run leaves in its output folder.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// A finished run: its scenario and the paths of its particle frames, in time order.
pub struct FinishedRun {
    pub scenario: Scenario,
    pub frames: Vec<PathBuf>,
    /// step → the probe readings of that frame (from probes.csv).
    probes: BTreeMap<u64, Vec<f64>>,
}

impl FinishedRun {
    /// Opens the output folder of `run --particles`.
    pub fn open(dir: &Path) -> anyhow::Result<FinishedRun> {
        let file = dir.join(SCENARIO_FILE);
        let text = std::fs::read_to_string(&file).with_context(|| {
            format!(
                "cannot read {}: is {} the output folder of `sediment-mps run --particles`?",
                file.display(),
                dir.display()
            )
        })?;
        let scenario = Scenario::from_toml(&text, &file.display().to_string())?;
        let pdir = dir.join("particles");
        let mut frames: Vec<PathBuf> = std::fs::read_dir(&pdir)
            .with_context(|| {
                format!(
                    "cannot read {}: the run was not made with --particles",
                    pdir.display()
                )
            })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("frame_") && n.ends_with(".csv"))
            })
            .collect();
        frames.sort();
        if frames.is_empty() {
            bail!("{}: no frame_NNNNN.csv files", pdir.display());
        }
        let probes = read_probes(&dir.join("probes.csv"), scenario.probes.len())?;
        Ok(FinishedRun {
            scenario,
            frames,
            probes,
        })
    }

    /// Reads frame `k` (in time order).
    pub fn frame(&self, k: usize) -> anyhow::Result<Frame> {
        let path = &self.frames[k];
        let mut frame = read_frame(path)?;
        let readings = self.probes.get(&frame.step).with_context(|| {
            format!(
                "{}: step {} has no line in probes.csv",
                path.display(),
                frame.step
            )
        })?;
        frame.probes = self
            .scenario
            .probes
            .iter()
            .zip(readings)
            .map(|(p, &c)| ProbeSample {
                name: p.name.clone(),
                x: p.x,
                y: p.y,
                concentration: c,
            })
            .collect();
        Ok(frame)
    }
}

fn read_probes(path: &Path, count: usize) -> anyhow::Result<BTreeMap<u64, Vec<f64>>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut out = BTreeMap::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let bad = |what: &str| anyhow::anyhow!("{}: line {}: {what}", path.display(), n + 1);
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != 2 + count {
            return Err(bad(&format!(
                "{} fields where the scenario's {count} probes make {}",
                fields.len(),
                2 + count
            )));
        }
        let step: u64 = fields[1]
            .parse()
            .map_err(|_| bad("the step is not a number"))?;
        let values = fields[2..]
            .iter()
            .map(|v| {
                v.parse::<f64>()
                    .map_err(|_| bad("a concentration is not a number"))
            })
            .collect::<anyhow::Result<Vec<f64>>>()?;
        out.insert(step, values);
    }
    Ok(out)
}

/// Reads one `particles/frame_NNNNN.csv` (see `output::write_particles_csv`).
pub fn read_frame(path: &Path) -> anyhow::Result<Frame> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines().enumerate();
    let bad =
        |n: usize, what: String| anyhow::anyhow!("{}: line {}: {what}", path.display(), n + 1);
    let (n, head) = lines
        .next()
        .ok_or_else(|| anyhow::anyhow!("{}: empty file", path.display()))?;
    // "# t = {time} s, step {step}"
    let parsed = head
        .strip_prefix("# t = ")
        .and_then(|r| r.split_once(" s, step "))
        .and_then(|(t, s)| Some((t.parse::<f64>().ok()?, s.trim().parse::<u64>().ok()?)));
    let (time, step) =
        parsed.ok_or_else(|| bad(n, format!("expected \"# t = T s, step N\", got {head:?}")))?;
    lines.next(); // the column names
    let mut f = Frame {
        time,
        step,
        pos: Vec::new(),
        vel: Vec::new(),
        pressure: Vec::new(),
        kind: Vec::new(),
        free_surface: Vec::new(),
        number_density: Vec::new(),
        concentration: Vec::new(),
        probes: Vec::new(),
    };
    for (n, line) in lines {
        let c: Vec<&str> = line.split(',').collect();
        if c.len() != 10 {
            return Err(bad(n, format!("{} fields, expected 10", c.len())));
        }
        let num = |i: usize, name: &str| {
            c[i].parse::<f64>()
                .map_err(|_| bad(n, format!("{name} {:?} is not a number", c[i])))
        };
        f.kind.push(match c[1] {
            "liquid" => Kind::Liquid,
            "solid" => Kind::Solid,
            "wall" => Kind::Wall,
            other => return Err(bad(n, format!("unknown kind {other:?}"))),
        });
        f.pos.push(DVec2::new(num(2, "x")?, num(3, "y")?));
        f.vel.push(DVec2::new(num(4, "u")?, num(5, "v")?));
        f.pressure.push(num(6, "pressure")?);
        f.number_density.push(num(7, "number density")?);
        f.concentration.push(num(8, "concentration")?);
        f.free_surface.push(c[9] == "1");
    }
    Ok(f)
}
