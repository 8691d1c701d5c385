//! Derived sweep fields: one value that moves several scenario fields together, written
//! `derived.NAME` in a sweep file. Each expands, against the point's scenario (with its
//! plain fields already set), into ordinary field paths and values; the result must be a
//! valid scenario. Coordinates are compared to within 10⁻⁶ d0.
//!
//! - `derived.water_depth = H` (m). The water surface S is the highest top of the liquid
//!   blocks that stand on the tank floor (y = 0). The water column (every fluid block,
//!   of any phase, whose top is S and whose bottom is below it) gets its top at H; every
//!   block, wall and gate wholly at or above S (the hopper, its walls and its load,
//!   which sit on the surface) and every probe at or above S moves up by H − S;
//!   everything below S stays. H − S must be a whole number of d0 (the water gains or
//!   loses whole layers and what sits on it stays on the lattice). A block, wall or
//!   gate that reaches across S without being part of the column is an error: moving
//!   the surface would cut it.
//! - `derived.hopper_width = W` (m), the hopper's inner width. The hopper's load is the
//!   scenario's first mixture block, centred at c; it gets x = [c − W/2, c + W/2] (same
//!   height, so W/W₀ times the particles at the same solid fraction). The hopper's side
//!   walls (walls and gates whose inner face touches a side of the load, with y ranges
//!   that overlap the load's) move out by (W − W₀)/2 each, keeping their thickness; a
//!   wall or gate under the load (its top at the load's bottom) spanning the load's inner
//!   width, or the outer width of its side walls, widens with it. The water, other
//!   blocks and the probes stay. (W − W₀)/2 must be a whole number of d0, so W is W₀ ± 2n
//!   d0.

use crate::scenario::{BlockPhase, Scenario};
use anyhow::bail;

/// The derived fields, in the order they are applied.
pub const NAMES: [&str; 2] = ["water_depth", "hopper_width"];

/// The plain field paths and values that `derived.NAME = value` sets in `sc`.
pub fn expand(
    name: &str,
    value: &toml::Value,
    sc: &Scenario,
) -> anyhow::Result<Vec<(String, toml::Value)>> {
    let v = match value {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        other => bail!("must be a number of metres, got {other}"),
    };
    if !(v.is_finite() && v > 0.0) {
        bail!("must be a positive length in m, got {v}");
    }
    match name {
        "water_depth" => water_depth(v, sc),
        "hopper_width" => hopper_width(v, sc),
        _ => bail!(
            "no such derived field (there are {})",
            NAMES.map(|n| format!("derived.{n}")).join(", ")
        ),
    }
}

/// A coordinate as written: rounded to 10⁻¹² m, so 0.17 + 0.03 is written 0.2.
fn tidy(x: f64) -> f64 {
    (x * 1e12).round() / 1e12
}

fn range(r: [f64; 2]) -> toml::Value {
    toml::Value::Array(vec![
        toml::Value::Float(tidy(r[0])),
        toml::Value::Float(tidy(r[1])),
    ])
}

/// `change` as a whole number of d0, or an error saying what it is.
fn whole_d0(change: f64, d0: f64, what: &str) -> anyhow::Result<()> {
    let n = change / d0;
    if (n - n.round()).abs() > 1e-6 {
        bail!(
            "{what} by {} m, not a whole number of d0 = {d0} m",
            tidy(change)
        );
    }
    Ok(())
}

/// Every rectangle of the scenario: (kind, index, x, y).
fn rects(sc: &Scenario) -> Vec<(&'static str, usize, [f64; 2], [f64; 2])> {
    let mut r = Vec::new();
    r.extend(
        sc.blocks
            .iter()
            .enumerate()
            .map(|(i, b)| ("blocks", i, b.x, b.y)),
    );
    r.extend(
        sc.walls
            .iter()
            .enumerate()
            .map(|(i, b)| ("walls", i, b.x, b.y)),
    );
    r.extend(
        sc.gates
            .iter()
            .enumerate()
            .map(|(i, b)| ("gates", i, b.x, b.y)),
    );
    r
}

fn water_depth(h: f64, sc: &Scenario) -> anyhow::Result<Vec<(String, toml::Value)>> {
    let d0 = sc.physics.d0;
    let tol = 1e-6 * d0;
    let surface = sc
        .blocks
        .iter()
        .filter(|b| b.phase == BlockPhase::Liquid && b.y[0].abs() < tol)
        .map(|b| b.y[1])
        .fold(f64::NAN, f64::max);
    if surface.is_nan() {
        bail!("the scenario has no liquid block on the tank floor: no water depth to change");
    }
    let dh = h - surface;
    whole_d0(
        dh,
        d0,
        &format!("{h} m changes the water depth {surface} m"),
    )?;
    let mut set = Vec::new();
    for (kind, i, _, y) in rects(sc) {
        let column = kind == "blocks" && (y[1] - surface).abs() < tol && y[0] < surface - tol;
        if column {
            if h <= y[0] + tol {
                bail!(
                    "blocks.{i} (y from {} to {surface} m) would vanish: the depth must be above {} m",
                    y[0],
                    y[0]
                );
            }
            set.push((format!("blocks.{i}.y"), range([y[0], h])));
        } else if y[0] >= surface - tol {
            set.push((format!("{kind}.{i}.y"), range([y[0] + dh, y[1] + dh])));
        } else if y[1] > surface + tol {
            bail!(
                "{kind}.{i} reaches from y = {} to {} m across the water surface at {surface} m: \
                 moving the surface would cut it",
                y[0],
                y[1]
            );
        }
    }
    for (i, p) in sc.probes.iter().enumerate() {
        if p.y >= surface - tol {
            set.push((format!("probes.{i}.y"), toml::Value::Float(tidy(p.y + dh))));
        }
    }
    Ok(set)
}

fn hopper_width(w: f64, sc: &Scenario) -> anyhow::Result<Vec<(String, toml::Value)>> {
    let d0 = sc.physics.d0;
    let tol = 1e-6 * d0;
    let Some(k) = sc
        .blocks
        .iter()
        .position(|b| b.phase == BlockPhase::Mixture)
    else {
        bail!("the scenario has no mixture block: no hopper load to widen");
    };
    let load = &sc.blocks[k];
    let [x0, x1] = load.x;
    let w0 = x1 - x0;
    let dx = 0.5 * (w - w0);
    whole_d0(
        dx,
        d0,
        &format!(
            "{w} m moves each side of the hopper (inner width {} m)",
            tidy(w0)
        ),
    )?;
    let overlaps_load = |y: [f64; 2]| y[0] < load.y[1] - tol && load.y[0] < y[1] - tol;
    let mut set = vec![(format!("blocks.{k}.x"), range([x0 - dx, x1 + dx]))];
    let (mut outer0, mut outer1) = (x0, x1);
    let mut sides = Vec::new();
    for (kind, i, x, y) in rects(sc) {
        if kind == "blocks" {
            continue;
        }
        if (x[1] - x0).abs() < tol && overlaps_load(y) {
            outer0 = outer0.min(x[0]);
            sides.push((kind, i));
            set.push((format!("{kind}.{i}.x"), range([x[0] - dx, x[1] - dx])));
        } else if (x[0] - x1).abs() < tol && overlaps_load(y) {
            outer1 = outer1.max(x[1]);
            sides.push((kind, i));
            set.push((format!("{kind}.{i}.x"), range([x[0] + dx, x[1] + dx])));
        }
    }
    for (kind, i, x, y) in rects(sc) {
        if kind == "blocks" || sides.contains(&(kind, i)) || (y[1] - load.y[0]).abs() >= tol {
            continue;
        }
        let spans = |a: f64, b: f64| (x[0] - a).abs() < tol && (x[1] - b).abs() < tol;
        if spans(x0, x1) || spans(outer0, outer1) {
            set.push((format!("{kind}.{i}.x"), range([x[0] - dx, x[1] + dx])));
        }
    }
    Ok(set)
}
