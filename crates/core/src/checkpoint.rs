//! Checkpoints: the whole solver state with the scenario it belongs to, as JSON (floats
//! round-trip exactly), a format version and a checksum. A run resumed from one continues
//! bit for bit as the run that wrote it would have.

use crate::solver::State;
use crate::space::Vector;
use anyhow::{Context, bail};
use glam::DVec2;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const FORMAT: &str = "sediment-mps checkpoint";
/// 2: the state has the bodies' state and the particles' body, rest place and faces;
/// a format-1 checkpoint lacks them and is refused by name.
const FORMAT_VERSION: u32 = 2;

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound(deserialize = "V: Vector", serialize = "V: Vector"))]
pub struct Checkpoint<V: Vector = DVec2> {
    pub format: String,
    pub format_version: u32,
    pub program_version: String,
    /// Where the scenario came from, and its text: a resume needs nothing else.
    pub scenario_file: String,
    pub scenario_toml: String,
    /// The end time the interrupted run had.
    pub end_time: f64,
    pub state: State<V>,
    /// FNV-1a 64 of the state's JSON, to tell a damaged file.
    pub checksum: String,
}

fn fnv1a(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// Where and how often a run writes checkpoints.
#[derive(Clone, Debug)]
pub struct CheckpointPlan {
    pub dir: PathBuf,
    /// Simulated seconds between checkpoints; None: only the last one when stopped.
    pub every: Option<f64>,
    pub scenario_file: String,
    pub scenario_toml: String,
    pub end_time: f64,
}

impl CheckpointPlan {
    /// Writes `state` as `<dir>/<name>`, atomically (temporary file, then rename).
    pub fn write<V: Vector>(&self, state: &State<V>, name: &str) -> anyhow::Result<PathBuf> {
        std::fs::create_dir_all(&self.dir)
            .with_context(|| format!("cannot create {}", self.dir.display()))?;
        let state_json = serde_json::to_vec(state)?;
        let ck = Checkpoint {
            format: FORMAT.into(),
            format_version: FORMAT_VERSION,
            program_version: env!("CARGO_PKG_VERSION").into(),
            scenario_file: self.scenario_file.clone(),
            scenario_toml: self.scenario_toml.clone(),
            end_time: self.end_time,
            state: state.clone(),
            checksum: fnv1a(&state_json),
        };
        let path = self.dir.join(name);
        let tmp = self.dir.join(format!("{name}.tmp"));
        std::fs::write(&tmp, serde_json::to_vec(&ck)?)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(path)
    }
}

/// A checkpoint file as JSON, or an error that says it cannot be read or is damaged.
fn read_json(path: &Path) -> anyhow::Result<serde_json::Value> {
    let bytes = std::fs::read(path)
        .with_context(|| format!("cannot read the checkpoint {}", path.display()))?;
    let value: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| {
        anyhow::anyhow!(
            "{}: the checkpoint is damaged (not valid JSON: {e})",
            path.display()
        )
    })?;
    Ok(value)
}

/// The dimensions (2 or 3) of the run a checkpoint file holds, from its scenario, before its
/// state is read (a 3-D state does not read as a 2-D one).
pub fn dimensions_of(path: &Path) -> anyhow::Result<u32> {
    let value = read_json(path)?;
    let text = value
        .get("scenario_toml")
        .and_then(|t| t.as_str())
        .ok_or_else(|| anyhow::anyhow!("{}: not a sediment-mps checkpoint", path.display()))?;
    let table: toml::Table = text.parse().map_err(|e| {
        anyhow::anyhow!(
            "{}: the checkpoint's scenario does not parse: {e}",
            path.display()
        )
    })?;
    Ok(table
        .get("dimensions")
        .and_then(|d| d.as_integer())
        .map_or(2, |d| d as u32))
}

impl Checkpoint {
    /// Reads and checks a 2-D checkpoint file: format, version and checksum.
    pub fn load(path: &Path) -> anyhow::Result<Checkpoint> {
        Self::load_in(path)
    }
}

impl<V: Vector> Checkpoint<V> {
    /// Reads and checks a checkpoint file of `V`'s dimensions.
    pub fn load_in(path: &Path) -> anyhow::Result<Checkpoint<V>> {
        let value = read_json(path)?;
        if value.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
            bail!("{}: not a sediment-mps checkpoint", path.display());
        }
        let (fv, pv) = (
            value.get("format_version").and_then(|v| v.as_u64()),
            value
                .get("program_version")
                .and_then(|v| v.as_str())
                .unwrap_or("?"),
        );
        if fv != Some(FORMAT_VERSION as u64) || pv != env!("CARGO_PKG_VERSION") {
            bail!(
                "{}: the checkpoint was written by sediment-mps {pv} (checkpoint format {}); this is sediment-mps {} \
                 (format {FORMAT_VERSION}): resume it with the version that wrote it",
                path.display(),
                fv.map_or("?".to_string(), |v| v.to_string()),
                env!("CARGO_PKG_VERSION")
            );
        }
        let mut ck: Checkpoint<V> = serde_json::from_value(value)
            .map_err(|e| anyhow::anyhow!("{}: the checkpoint is damaged ({e})", path.display()))?;
        if fnv1a(&serde_json::to_vec(&ck.state)?) != ck.checksum {
            bail!(
                "{}: the checkpoint is damaged (its checksum does not match its contents)",
                path.display()
            );
        }
        // A checkpoint from before particle ids: its particles were in id order.
        ck.state.particles.number_if_unnumbered();
        Ok(ck)
    }
}
