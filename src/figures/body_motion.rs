//! `body_motion.png`: the path of every body that moves (a free body, or a prescribed one
//! whose table changes), drawn at the run's end from the bodies' states in the frames.
//! Drawn with plotters, so the headless `run` makes it without a GPU; `figures` gets it
//! through `run`, and `figures --from-run` from the run's `bodies.csv` ([`read_bodies_csv`]).

use crate::plot::{MotionTrace, body_motion_figure};
use crate::solver::{BodyMotion, BodySpec, FreeMotion};
use crate::space::Vector;
use crate::stream::{Consumer, Frame, RunEnd, RunHeader};
use anyhow::Context;
use std::path::{Path, PathBuf};

/// The figure's file name in the output folder.
pub const FILE: &str = "body_motion.png";

/// Whether a body can move sideways: free in the plane, or a table whose dx changes.
pub fn moves_sideways<V>(spec: &BodySpec<V>) -> bool {
    match &spec.motion {
        BodyMotion::Free { dof, .. } => *dof == FreeMotion::Planar,
        BodyMotion::Prescribed { table, .. } => table.iter().any(|r| r[1] != table[0][1]),
    }
}

/// The consumer that gathers each moving body's displacement at every frame and draws
/// `body_motion.png` at the end; nothing where no body moves. In 3-D the same: a body moves
/// in x and y and turns about z only.
pub struct BodyMotionFigure {
    path: PathBuf,
    /// (index in the header's bodies, its trace), for the bodies that move.
    traces: Vec<(usize, MotionTrace)>,
}

impl BodyMotionFigure {
    /// The figure `body_motion.png` in `dir`.
    pub fn new(dir: &Path) -> Self {
        Self {
            path: dir.join(FILE),
            traces: Vec::new(),
        }
    }

    /// The traces gathered so far.
    pub fn traces(&self) -> impl Iterator<Item = &MotionTrace> {
        self.traces.iter().map(|(_, t)| t)
    }

    /// Draws the figure if a body moved; returns its path then.
    pub fn write(&self) -> anyhow::Result<Option<PathBuf>> {
        if self
            .traces
            .iter()
            .all(|(_, t)| t.points.is_empty() && t.angles.is_empty())
        {
            return Ok(None);
        }
        let traces: Vec<MotionTrace> = self.traces().cloned().collect();
        body_motion_figure(&self.path, &traces, 1000, 560)?;
        Ok(Some(self.path.clone()))
    }
}

impl<V: Vector> Consumer<V> for BodyMotionFigure {
    fn on_start(&mut self, header: &RunHeader<V>) -> anyhow::Result<()> {
        self.traces = header
            .params
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.moves())
            .map(|(k, b)| {
                let trace = MotionTrace {
                    name: b.name.clone(),
                    translates: b.translates(),
                    sideways: moves_sideways(b),
                    turns: b.turns(),
                    ..MotionTrace::default()
                };
                (k, trace)
            })
            .collect();
        Ok(())
    }

    fn on_frame(&mut self, f: &Frame<V>) -> anyhow::Result<()> {
        for (k, trace) in &mut self.traces {
            let Some(b) = f.bodies.get(*k) else {
                anyhow::bail!(
                    "the frame at t = {} s has no state for body {} ({})",
                    f.time,
                    k,
                    trace.name
                );
            };
            // A body that has left the tank has no place any more.
            if !b.left {
                trace
                    .points
                    .push([f.time, b.displacement.x(), b.displacement.y()]);
                if trace.turns {
                    // The angle about z in 2-D, the turn's angle in 3-D.
                    let turn = V::orientation_components(b.angle);
                    let angle = turn
                        .iter()
                        .map(|a| a * a)
                        .sum::<f64>()
                        .sqrt()
                        .copysign(turn[turn.len() - 1]);
                    trace.angles.push([f.time, angle.to_degrees()]);
                }
            }
        }
        Ok(())
    }

    fn on_end(&mut self, _end: &RunEnd<V>) -> anyhow::Result<()> {
        self.write().map(|_| ())
    }
}

/// The bodies' states of a finished run, from its `bodies.csv` (`output::BodyLog`), as the
/// frames they came from: one frame per step with every body's state (displacement,
/// velocity, angle, forces, torques, left), the particles left empty. `names` are the run's
/// bodies in the header's order, which the file must follow.
pub fn read_bodies_csv(path: &Path, names: &[String]) -> anyhow::Result<Vec<Frame>> {
    use crate::solver::BodyState;
    use glam::DVec2;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines().enumerate();
    let bad =
        |n: usize, what: String| anyhow::anyhow!("{}: line {}: {what}", path.display(), n + 1);
    match lines.next() {
        Some((_, h)) if h == crate::output::BodyLog::HEADER => {}
        Some((n, h)) => {
            return Err(bad(
                n,
                format!("expected the columns of bodies.csv, got {h:?}"),
            ));
        }
        None => anyhow::bail!("{}: empty file", path.display()),
    }
    const COLUMNS: usize = 16;
    let mut frames: Vec<Frame> = Vec::new();
    for (n, line) in lines {
        let cells = split_csv_line(line);
        if cells.len() != COLUMNS {
            return Err(bad(
                n,
                format!("{} fields, expected {COLUMNS}", cells.len()),
            ));
        }
        let num = |k: usize| {
            cells[k]
                .parse::<f64>()
                .map_err(|_| bad(n, format!("{:?} is not a number", cells[k])))
        };
        let (time, step) = (
            num(0)?,
            cells[1]
                .parse::<u64>()
                .map_err(|_| bad(n, format!("step {:?} is not a whole number", cells[1])))?,
        );
        let state = BodyState {
            displacement: DVec2::new(num(3)?, num(4)?),
            angle: num(5)?,
            velocity: DVec2::new(num(6)?, num(7)?),
            angular_velocity: num(8)?,
            force: DVec2::new(num(9)?, num(10)?),
            torque: num(11)?,
            viscous_force: DVec2::new(num(12)?, num(13)?),
            viscous_torque: num(14)?,
            left: cells[15] == "1",
            ..Default::default()
        };
        if frames
            .last()
            .is_none_or(|f| f.step != step || f.bodies.len() == names.len())
        {
            frames.push(Frame::empty(time, step));
        }
        let f = frames.last_mut().expect("a frame was pushed");
        let k = f.bodies.len();
        if names.get(k) != Some(&cells[2]) {
            return Err(bad(
                n,
                format!(
                    "body {:?} where the scenario's body {} is {:?}",
                    cells[2],
                    k,
                    names.get(k).map_or("none", String::as_str)
                ),
            ));
        }
        f.bodies.push(state);
    }
    if let Some(f) = frames.last()
        && f.bodies.len() != names.len()
    {
        anyhow::bail!(
            "{}: the last frame (step {}) has {} of the {} bodies",
            path.display(),
            f.step,
            f.bodies.len(),
            names.len()
        );
    }
    Ok(frames)
}

/// The cells of one CSV line, with `"…"` quoting (a body's name may hold commas).
fn split_csv_line(line: &str) -> Vec<String> {
    let mut cells = vec![String::new()];
    let (mut quoted, mut chars) = (false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                cells.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(String::new()),
            _ => cells.last_mut().unwrap().push(c),
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quoted_cell_keeps_its_commas_and_quotes() {
        assert_eq!(
            split_csv_line("1,\"a, \"\"b\"\"\",c"),
            vec!["1", "a, \"b\"", "c"]
        );
        assert_eq!(split_csv_line("x,,y"), vec!["x", "", "y"]);
    }
}
