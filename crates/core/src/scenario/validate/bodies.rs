//! The bodies: their motion tables, turns, and free bodies' masses.

use crate::scenario::*;
use crate::solver::FreeMotion;
use glam::{DVec2, DVec3};

impl Scenario {
    /// A point of a body (`pivot`, `centre_of_mass`): [x, y], or [x, y, z] in 3-D, finite.
    pub(super) fn check_point(
        &self,
        file: &str,
        field: &str,
        p: &[f64],
    ) -> Result<(), ScenarioError> {
        let fits = p.len() == 2 || (p.len() == 3 && self.dimensions == 3);
        if !fits {
            return Err(Self::invalid(
                file,
                field,
                if self.dimensions == 3 {
                    format!("must be [x, y] or [x, y, z] (m), got {} numbers", p.len())
                } else {
                    format!("must be [x, y] (m), got {} numbers", p.len())
                },
            ));
        }
        if !p.iter().all(|v| v.is_finite()) {
            return Err(Self::invalid(file, field, "must be finite".into()));
        }
        Ok(())
    }

    /// A table of rows [t, …] (a body's `motion` or `rotation`): non-empty, finite, times
    /// increasing; `columns` names the rows' form for the message.
    pub(super) fn check_time_rows<const N: usize>(
        file: &str,
        field: &str,
        rows: &[[f64; N]],
        columns: &str,
    ) -> Result<(), ScenarioError> {
        if rows.is_empty() {
            return Err(Self::invalid(
                file,
                field,
                format!("the table is empty: give rows {columns}"),
            ));
        }
        for (r, row) in rows.iter().enumerate() {
            if !row.iter().all(|v| v.is_finite()) {
                return Err(Self::invalid(
                    file,
                    field,
                    format!("row {r} {row:?} is not finite"),
                ));
            }
            if r > 0 && row[0] <= rows[r - 1][0] {
                return Err(Self::invalid(
                    file,
                    field,
                    format!(
                        "times must increase: row {r} has t = {} s after t = {} s in row {}",
                        row[0],
                        rows[r - 1][0],
                        r - 1
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A body's `rotation` table and `pivot`: both or neither; rows finite with increasing
    /// times, the angle zero at the start, and the turned blocks out of the tank's fixed
    /// walls and inside the particles' domain at every row of either table and at 16
    /// points between (a corner sweeps an arc, which can leave the domain between two rows
    /// that keep it inside).
    // Over 100 lines because the two corner checks each spell out a full error message
    // (the corner, where it went and why); the logic itself is one sampled sweep.
    pub(super) fn validate_rotation(
        &self,
        file: &str,
        i: usize,
        body: &BodyBlock,
    ) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let field = format!("bodies[{i}]");
        if let Some(a) = body.axis {
            let v = DVec3::from(a);
            let problem = if body.rotation.is_none() {
                Some("is the axis a `rotation` table turns the body about; give the table too")
            } else if !(v.is_finite() && v.length() > 0.0) {
                Some("must be a finite direction [ax, ay, az], not zero")
            } else if self.dimensions == 2 && v.truncate() != DVec2::ZERO {
                Some("a 2-D body turns about z only: remove it, or give [0, 0, 1]")
            } else {
                None
            };
            if let Some(p) = problem {
                return Err(bad(&format!("{field}.axis"), p.into()));
            }
        }
        let (rotation, pivot) = match (&body.rotation, &body.pivot) {
            (None, None) => return Ok(()),
            (None, Some(_)) => {
                return Err(bad(
                    &format!("{field}.pivot"),
                    "is the point a `rotation` table turns the body about; give the table too"
                        .into(),
                ));
            }
            (Some(_), None) => {
                return Err(bad(
                    &format!("{field}.pivot"),
                    "a `rotation` turns the body about its pivot: give pivot = [x, y] (m)".into(),
                ));
            }
            (Some(r), Some(p)) => {
                self.check_point(file, &format!("{field}.pivot"), p)?;
                (r, p.clone())
            }
        };
        let f = format!("{field}.rotation");
        let spec_centre =
            |z: f64| DVec3::new(pivot[0], pivot[1], pivot.get(2).copied().unwrap_or(z));
        let axis = DVec3::from(body.unit_axis());
        let pivot_z = spec_centre(self.body_mid_z(body));
        let pivot = pivot_z.truncate();
        Self::check_time_rows(file, &f, rotation, "[t, angle in degrees]")?;
        let radians: Vec<[f64; 2]> = rotation.iter().map(|r| [r[0], r[1].to_radians()]).collect();
        let angle_at = |t: f64| crate::solver::bodies::interpolate_angle(&radians, t);
        // The start's angle read from the table in its own degrees, as the user wrote it.
        let start = crate::solver::bodies::interpolate_angle(rotation, self.time.start);
        if start != 0.0 {
            return Err(bad(
                &f,
                format!(
                    "the angle at time.start = {} s must be 0 (the blocks are given where the body starts), got {} degrees",
                    self.time.start, start
                ),
            ));
        }
        let motion = body
            .motion
            .clone()
            .unwrap_or_else(|| vec![[self.time.start, 0.0, 0.0]]);
        let mut times: Vec<f64> = motion
            .iter()
            .map(|r| r[0])
            .chain(rotation.iter().map(|r| r[0]))
            .collect();
        times.push(self.time.start);
        times.sort_by(f64::total_cmp);
        times.dedup();
        let [lo, hi] = self.body_domain();
        let tol = 1e-9 * self.physics.d0;
        let mut samples = Vec::new();
        for w in times.windows(2) {
            samples.extend((0..16).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 16.0));
        }
        samples.extend(times.last());
        // A 3-D turn about an axis other than z moves the blocks in z too: their corners'
        // z stay inside the breadth (or its period).
        let z_bounds = self.body_domain_in::<DVec3>().map(|c| c.z);
        let turns_out_of_plane = self.dimensions == 3 && axis.truncate() != DVec2::ZERO;
        for t in samples {
            let (d, a): (DVec2, f64) =
                (crate::solver::bodies::interpolate(&motion, t), angle_at(t));
            for (k, b) in body.blocks.iter().enumerate() {
                let z = self.z_range(b.z);
                for (c, corner) in [
                    [b.x[0], b.y[0]],
                    [b.x[1], b.y[0]],
                    [b.x[0], b.y[1]],
                    [b.x[1], b.y[1]],
                ]
                .into_iter()
                .enumerate()
                {
                    let x = if turns_out_of_plane {
                        // Both ends of the block's z range, the one kept the farther out.
                        let ends = z.map(|z| {
                            let rest = DVec3::new(corner[0], corner[1], z);
                            let turn = <DVec3 as crate::space::Vector>::about(axis, a);
                            crate::solver::bodies::place(rest, pivot_z, d.extend(0.0), turn)
                        });
                        for end in ends {
                            if end.z < z_bounds[0] - tol || end.z > z_bounds[1] + tol {
                                return Err(bad(
                                    &f,
                                    format!(
                                        "at t = {t:.4} s (angle {:.1} degrees) blocks[{k}]'s corner {c} goes to z = {:.4} m, outside the breadth bodies must stay in (z {:.4} to {:.4} m)",
                                        a.to_degrees(),
                                        end.z,
                                        z_bounds[0],
                                        z_bounds[1]
                                    ),
                                ));
                            }
                        }
                        let far = |p: DVec3| (p.truncate() - pivot).length();
                        if far(ends[0]) >= far(ends[1]) {
                            ends[0].truncate()
                        } else {
                            ends[1].truncate()
                        }
                    } else {
                        crate::solver::bodies::place(DVec2::from(corner), pivot, d, a)
                    };
                    if let Some(why) = self.tank_wall_holding(x) {
                        return Err(bad(
                            &f,
                            format!(
                                "at t = {t:.4} s (angle {:.1} degrees) blocks[{k}]'s corner ({}, {}) is at ({:.4}, {:.4}) m, {why}",
                                a.to_degrees(),
                                corner[0],
                                corner[1],
                                x.x,
                                x.y
                            ),
                        ));
                    }
                    if x.x < lo.x - tol || x.x > hi.x + tol || x.y < lo.y - tol || x.y > hi.y + tol
                    {
                        return Err(bad(
                            &f,
                            format!(
                                "at t = {t:.4} s (angle {:.1} degrees) blocks[{k}]'s corner ({}, {}) is at ({:.4}, {:.4}) m, outside the domain bodies must stay in (x {:.4} to {:.4}, y {:.4} to {:.4} m: the tank, its walls and half its height above it)",
                                a.to_degrees(),
                                corner[0],
                                corner[1],
                                x.x,
                                x.y,
                                lo.x,
                                hi.x,
                                lo.y,
                                hi.y
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// `[[bodies]]`: unique names; a prescribed `motion` table (non-empty, finite, times
    /// increasing, zero displacement at the start, every row keeping the body out of the
    /// tank's fixed walls and inside the particles' domain) or a `free` body with its mass
    /// (and moment of inertia).
    pub(super) fn validate_bodies(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let mut names = std::collections::HashSet::new();
        let [lo, hi] = self.body_domain();
        for (i, body) in self.bodies.iter().enumerate() {
            let field = format!("bodies[{i}]");
            if body.name.trim().is_empty() || !names.insert(body.name.clone()) {
                return Err(bad(
                    &format!("{field}.name"),
                    format!("must be a unique, non-empty name, got {:?}", body.name),
                ));
            }
            if let Some(t) = body.leave_at
                && !t.is_finite()
            {
                return Err(bad(
                    &format!("{field}.leave_at"),
                    "must be a finite time".into(),
                ));
            }
            self.validate_rotation(file, i, body)?;
            let no_motion = vec![[self.time.start, 0.0, 0.0]];
            let motion = match (&body.motion, &body.rotation) {
                (Some(table), _) => Some(table),
                (None, Some(_)) => Some(&no_motion),
                (None, None) => None,
            };
            match (motion, body.free) {
                (Some(_), Some(_)) => {
                    return Err(bad(
                        &field,
                        "give either a prescribed `motion` (or `rotation`) or `free`, not both"
                            .into(),
                    ));
                }
                (None, None) => {
                    return Err(bad(
                        &field,
                        "needs a prescribed `motion` table (or a `rotation`) or `free = \"heave\"` / `\"planar\"`"
                            .into(),
                    ));
                }
                (Some(table), None) => {
                    self.validate_prescribed(file, &field, body, table, [lo, hi])?
                }
                (None, Some(dof)) => self.validate_free(file, &field, body, dof)?,
            }
        }
        Ok(())
    }

    /// `bodies[i]` (`field`) with a prescribed `motion` table (or the still one a
    /// `rotation` alone gives): its rows, the start, and no free-body fields.
    pub(super) fn validate_prescribed(
        &self,
        file: &str,
        field: &str,
        body: &BodyBlock,
        table: &[[f64; 3]],
        [lo, hi]: [DVec2; 2],
    ) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let f = format!("{field}.motion");
        Self::check_time_rows(file, &f, table, "[t, dx, dy]")?;
        for (r, row) in table.iter().enumerate() {
            // Every row keeps each block inside the domain the particles must
            // stay in (the linear path between rows then does too).
            let d0 = self.physics.d0;
            for (k, b) in body.blocks.iter().enumerate() {
                let (x0, x1) = (b.x[0] + row[1], b.x[1] + row[1]);
                let (y0, y1) = (b.y[0] + row[2], b.y[1] + row[2]);
                let tol = 1e-9 * d0;
                if let Some(why) = [DVec2::new(x0, y0), DVec2::new(x1, y0)]
                    .into_iter()
                    .find_map(|c| self.tank_wall_holding(c))
                {
                    return Err(bad(
                        &f,
                        format!(
                            "row {r} (t = {} s) moves blocks[{k}] to x = [{x0}, {x1}], y = [{y0}, {y1}] m: its corner is {why}",
                            row[0]
                        ),
                    ));
                }
                if x0 < lo.x - tol || x1 > hi.x + tol || y0 < lo.y - tol || y1 > hi.y + tol {
                    return Err(bad(
                        &f,
                        format!(
                            "row {r} (t = {} s) moves blocks[{k}] to x = [{x0}, {x1}], y = [{y0}, {y1}] m, outside the domain bodies must stay in (x {} to {}, y {} to {} m: the tank, its walls and half its height above it)",
                            row[0], lo.x, hi.x, lo.y, hi.y
                        ),
                    ));
                }
            }
        }
        let d: glam::DVec2 = crate::solver::bodies::interpolate(table, self.time.start);
        if d != DVec2::ZERO {
            return Err(bad(
                &f,
                format!(
                    "the displacement at time.start = {} s must be [0, 0] (the blocks are given where the body starts), got [{}, {}]",
                    self.time.start, d.x, d.y
                ),
            ));
        }
        if body.principal_moments.is_some() {
            return Err(bad(
                &format!("{field}.principal_moments"),
                "is for free bodies; a prescribed body moves as its table says".into(),
            ));
        }
        for (what, v) in [
            ("mass", body.mass),
            ("moment_of_inertia", body.moment_of_inertia),
            ("fictitious_mass", body.fictitious_mass),
        ] {
            if v.is_some() {
                return Err(bad(
                    &format!("{field}.{what}"),
                    "is for free bodies; a prescribed body moves as its table says".into(),
                ));
            }
        }
        for (what, given) in [
            ("centre_of_mass", body.centre_of_mass.is_some()),
            ("release_at", body.release_at.is_some()),
        ] {
            if given {
                return Err(bad(&format!("{field}.{what}"), "is for free bodies".into()));
            }
        }
        Ok(())
    }

    /// `bodies[i]` (`field`) free in `dof`: its mass, moment of inertia and the other
    /// free-body fields.
    pub(super) fn validate_free(
        &self,
        file: &str,
        field: &str,
        body: &BodyBlock,
        dof: FreeMotion,
    ) -> Result<(), ScenarioError> {
        let bad = |field: &str, problem: String| Self::invalid(file, field, problem);
        let mass = body.mass.ok_or_else(|| {
            bad(
                &format!("{field}.mass"),
                if self.dimensions == 3 {
                    "a free body needs its mass (kg)".into()
                } else {
                    "a free body needs its mass per metre of depth (kg/m)".into()
                },
            )
        })?;
        Self::positive(file, &format!("{field}.mass"), mass)?;
        match (dof, body.moment_of_inertia) {
            (FreeMotion::Planar, None) => {
                return Err(bad(
                    &format!("{field}.moment_of_inertia"),
                    if self.dimensions == 3 {
                        "a planar body needs its moment of inertia about the z axis through its centre of mass (kg m²)".into()
                    } else {
                        "a planar body needs its moment of inertia about its centre of mass (kg m per metre of depth)".into()
                    },
                ));
            }
            (FreeMotion::Planar, Some(j)) => {
                Self::positive(file, &format!("{field}.moment_of_inertia"), j)?
            }
            (FreeMotion::Heave, Some(_)) => {
                return Err(bad(
                    &format!("{field}.moment_of_inertia"),
                    "is for free = \"planar\"; a heaving body does not turn".into(),
                ));
            }
            (FreeMotion::Heave, None) => {}
            (FreeMotion::Rigid, Some(_)) => {
                return Err(bad(
                    &format!("{field}.moment_of_inertia"),
                    "is for free = \"planar\"; a rigid body takes principal_moments = [Ix, Iy, Iz] (kg m²)".into(),
                ));
            }
            (FreeMotion::Rigid, None) => {}
        }
        match (dof, body.principal_moments) {
            (FreeMotion::Rigid, _) if self.dimensions == 2 => {
                return Err(bad(
                    &format!("{field}.free"),
                    "\"rigid\" turns a body about any axis, which needs 3-D (dimensions = 3); in 2-D use \"planar\"".into(),
                ));
            }
            (FreeMotion::Rigid, None) => {
                return Err(bad(
                    &format!("{field}.principal_moments"),
                    "a rigid body needs its principal moments of inertia [Ix, Iy, Iz] (kg m²) about axes through its centre of mass along x, y and z".into(),
                ));
            }
            (FreeMotion::Rigid, Some(m)) => {
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    Self::positive(
                        file,
                        &format!("{field}.principal_moments[{k}] (about {axis})"),
                        m[k],
                    )?;
                }
            }
            (_, Some(_)) => {
                return Err(bad(
                    &format!("{field}.principal_moments"),
                    "is for free = \"rigid\" (3-D)".into(),
                ));
            }
            (_, None) => {}
        }
        if let Some(m) = body.fictitious_mass
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(bad(
                &format!("{field}.fictitious_mass"),
                format!("must be a mass of zero or more (kg/m), not {m}"),
            ));
        }
        if let Some(r) = body.release_at
            && !r.is_finite()
        {
            return Err(bad(
                &format!("{field}.release_at"),
                "must be a finite time".into(),
            ));
        }
        if let Some(c) = &body.centre_of_mass {
            self.check_point(file, &format!("{field}.centre_of_mass"), c)?;
        }
        Ok(())
    }
}
