//! Rigid bodies of wall particles: blocks of wall particles that move as one
//! body, either with a prescribed motion (a table of time → displacement, such as a gate
//! lifted at its measured speed, and of time → angle about a pivot, such as a hopper's
//! door that swings open) or free (heave only; planar: heave, sway and roll; in 3-D also
//! rigid: every translation and rotation), driven by gravity and the fluid's pressure and
//! viscous forces on the body's surface. Angles, angular velocities and torques are the
//! space's own ([`Vector::Orientation`], [`Vector::Angular`]): about z in 2-D, about any
//! axis in 3-D.
//!
//! The fluid sees a body's particles as walls: they count in the number density, those
//! touching fluid are pressure walls solved with it, and they have the body's velocity,
//! which the viscous term (no-slip), the collisions and the divergence source read.
//!
//! Within one step k → k+1 of Δt: at its start the body's particles get the step's velocity
//! (prescribed: the mean (D(t+Δt) − D(t))/Δt of the table over the step; free: v_k) and sit
//! at r_k; at r* (where n* and the PPE are evaluated) they stand where the body is predicted
//! at t + Δt (prescribed: D(t + Δt) exactly; free: d_k + Δt v_k); after the correction a
//! free body's velocity is advanced by the fluid's force, v_{k+1} = v_k + Δt (g + F/M)
//! (semi-implicit Euler, as the fluid particles), and every body's particles are put at
//! their place at t + Δt.

use super::{Kind, Particles};
use crate::space::{Periodicity, Vector};
use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

/// Index of a particle's body in [`Particles::body`] for particles of no body.
pub const NO_BODY: u32 = u32::MAX;

/// What a body is: its name, its reference point and how it moves. Fixed for a run (part
/// of the [`super::Params`]); what changes is in [`BodyState`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(deserialize = "V: Vector"))]
pub struct BodySpec<V = DVec2> {
    pub name: String,
    /// The body's reference point at rest (m): its centre of mass for a free body, about
    /// which it rolls; for a prescribed one its pivot, about which its rotation table
    /// turns it, or the blocks' centroid when it has none.
    pub centre: V,
    pub motion: BodyMotion,
    /// The time (s) at which the body leaves: its particles are removed (a gate that
    /// opens); `None`: it stays.
    #[serde(default)]
    pub leave_at: Option<f64>,
}

/// How a body moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BodyMotion {
    /// Rows (t, dx, dy): the displacement from the scenario's place at time t, linear
    /// between rows; before the first row the first displacement, after the last the last.
    /// `rotation`: rows (t, angle in rad, right-handed about `axis`: anticlockwise in
    /// 2-D) about the reference point, the same way (empty: the body does not turn).
    Prescribed {
        table: Vec<[f64; 3]>,
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        rotation: Vec<[f64; 2]>,
        /// The unit axis the rotation turns about: z in 2-D, any in 3-D.
        #[serde(default = "z_axis", skip_serializing_if = "is_z_axis")]
        axis: [f64; 3],
    },
    /// Moved by gravity and the fluid's pressure force (and torque, for planar motion).
    Free {
        dof: FreeMotion,
        /// Mass per metre of depth (kg/m).
        mass: f64,
        /// Moment of inertia about the centre of mass per metre of depth (kg m); planar only.
        moment_of_inertia: f64,
        /// The principal moments of inertia (kg m²) about axes through the centre of mass
        /// along x, y and z as the body stands in the scenario; rigid (3-D) only.
        #[serde(default, skip_serializing_if = "is_zero3")]
        principal_moments: [f64; 3],
        /// Held at rest before this time (s), so that the water around it can settle
        /// first; `None`: free from the start.
        #[serde(default)]
        release_at: Option<f64>,
        /// The fictitious mass m_f (kg/m) of Baek & Karniadakis's (2012, J. Comput. Phys.
        /// 231, 629–652) partitioned coupling: the translation is advanced by
        /// (M + m_f) a_{k+1} = M g + F_k + m_f a_k, which at a steady or slowly varying
        /// motion is M a = M g + F. Without it (m_f = 0) a body lighter than the water it
        /// moves with (added mass m_a > M) is unstable: the force of a step answers the
        /// last step's acceleration with −m_a a_k, so a_{k+1} = −(m_a/M) a_k + …, which
        /// grows. With m_f the factor is (m_f − m_a)/(M + m_f): stable for
        /// m_f > (m_a − M)/2, none at all for m_f = m_a. Translation only.
        #[serde(default)]
        fictitious_mass: f64,
    },
}

fn z_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

fn is_z_axis(a: &[f64; 3]) -> bool {
    *a == z_axis()
}

fn is_zero3(a: &[f64; 3]) -> bool {
    *a == [0.0; 3]
}

/// The degrees of freedom of a free body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FreeMotion {
    /// Vertical translation only.
    Heave,
    /// Translation in x and y and rotation about the centre of mass, about z.
    Planar,
    /// 3-D only: translation in x, y and z and rotation about any axis through the centre
    /// of mass (Euler's equations with the principal moments of inertia).
    Rigid,
}

/// What evolves of one body; part of the [`super::State`], so checkpoints keep it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(bound(deserialize = "V: Vector", serialize = "V: Vector"))]
pub struct BodyState<V: Vector = DVec2> {
    /// Displacement of the reference point from its place in the scenario (m).
    pub displacement: V,
    /// Velocity of the reference point (m/s): for a prescribed body the mean over the last step.
    pub velocity: V,
    /// Rotation from the scenario's orientation: an angle (rad, anticlockwise) in 2-D, a
    /// unit quaternion in 3-D.
    pub angle: V::Orientation,
    pub angular_velocity: V::Angular,
    /// The fluid's pressure force on the body (N/m) and its torque about the reference
    /// point (N m/m) in the last step, at the predicted positions r*.
    pub force: V,
    pub torque: V::Angular,
    /// The fluid's viscous force on the body (N/m) and its torque about the reference
    /// point (N m/m) in the last step ([`viscous_forces`]); a free body moves under both.
    #[serde(default)]
    pub viscous_force: V,
    #[serde(default)]
    pub viscous_torque: V::Angular,
    /// The body has left ([`BodySpec::leave_at`]): it has no particles any more.
    #[serde(default)]
    pub left: bool,
    /// The reference point's acceleration in the last step (m/s²), which the fictitious
    /// mass of a free body reads ([`BodyMotion::Free`]), and the extrapolated wall
    /// pressures of the next step ([`Predicted::acceleration`]).
    #[serde(default)]
    pub acceleration: V,
    /// The angular acceleration in the last step (rad/s²).
    #[serde(default)]
    pub angular_acceleration: V::Angular,
}

impl<V: Vector> BodySpec<V> {
    /// Whether the body ever moves: it translates or it turns.
    pub fn moves(&self) -> bool {
        self.translates() || self.turns()
    }

    /// Whether the body's reference point moves: a free body, or a table whose displacement
    /// changes (a door that only turns about its hinge does not).
    pub fn translates(&self) -> bool {
        match &self.motion {
            BodyMotion::Free { .. } => true,
            BodyMotion::Prescribed { table, .. } => table
                .iter()
                .any(|r| r[1] != table[0][1] || r[2] != table[0][2]),
        }
    }

    /// Whether the body turns: free in the plane or rigid, or a rotation table whose angle
    /// changes.
    pub fn turns(&self) -> bool {
        match &self.motion {
            BodyMotion::Free { dof, .. } => *dof != FreeMotion::Heave,
            BodyMotion::Prescribed { rotation, .. } => {
                rotation.iter().any(|r| r[1] != rotation[0][1])
            }
        }
    }

    /// Whether a free body is still held at rest at time `t` (before its `release_at`).
    pub fn held(&self, t: f64) -> bool {
        match &self.motion {
            BodyMotion::Free {
                release_at: Some(r),
                ..
            } => t < *r - 1e-12,
            _ => false,
        }
    }

    /// The prescribed displacement at time `t` ([`BodyMotion::Prescribed`]), or `None` for
    /// a free body.
    pub fn prescribed_displacement(&self, t: f64) -> Option<V> {
        match &self.motion {
            BodyMotion::Prescribed { table, .. } => Some(interpolate(table, t)),
            BodyMotion::Free { .. } => None,
        }
    }
}

/// A rotation table's angle at `t`, as [`interpolate`] does; 0 for an empty table.
pub fn interpolate_angle(rotation: &[[f64; 2]], t: f64) -> f64 {
    if rotation.is_empty() {
        0.0
    } else {
        table_value(rotation, t, |r| r[1])
    }
}

/// The table's displacement at `t`: linear between rows, held before the first and after
/// the last. The table is non-empty with increasing times (the scenario checks it). Its
/// rows move the body in x and y; in 3-D not in z.
pub fn interpolate<V: Vector>(table: &[[f64; 3]], t: f64) -> V {
    table_value(table, t, |r| {
        V::from_axes(|k| if k < 2 { r[1 + k] } else { 0.0 })
    })
}

/// The value `row` reads from a non-empty table of rows [t, …] with increasing times at
/// `t`: linear between rows, held before the first and after the last.
fn table_value<const N: usize, T>(table: &[[f64; N]], t: f64, row: impl Fn(&[f64; N]) -> T) -> T
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    let first = &table[0];
    let last = &table[table.len() - 1];
    if t <= first[0] {
        return row(first);
    }
    if t >= last[0] {
        return row(last);
    }
    // The first row later than t; t lies in [table[j − 1].t, table[j].t).
    let j = table.partition_point(|r| r[0] <= t);
    let (a, b) = (&table[j - 1], &table[j]);
    let s = (t - a[0]) / (b[0] - a[0]);
    row(a) + (row(b) - row(a)) * s
}

/// Where a body particle with rest place `rest` is for displacement `d` and orientation
/// `angle` of a body with reference point `centre`. Exactly `rest + d` unturned.
#[inline]
pub fn place<V: Vector>(rest: V, centre: V, d: V, angle: V::Orientation) -> V {
    if angle == V::Orientation::default() {
        rest + d
    } else {
        centre + d + (rest - centre).rotated(angle)
    }
}

/// The velocity of a body point at `x` for a body moving with `v` and `omega` about `c`.
#[inline]
fn point_velocity<V: Vector>(x: V, c: V, v: V, omega: V::Angular) -> V {
    v + (x - c).spun(omega)
}

/// One step's predicted motion of each body: where it is at t + Δt as far as the PPE is
/// concerned, and the velocity its particles have during the step.
#[derive(Clone, Debug, Default)]
pub(super) struct Predicted<V: Vector> {
    pub displacement: Vec<V>,
    pub angle: Vec<V::Orientation>,
    pub velocity: Vec<V>,
    pub angular_velocity: Vec<V::Angular>,
    /// The change of the body's velocity into this step over Δt: the acceleration the
    /// fluid beside it must take in the step ([`wall_accelerations`]). A prescribed body's
    /// (v_step − v_last)/Δt; a free body's velocity for the step is v_last + Δt_last a_last,
    /// so its a_last; zero while held.
    pub acceleration: Vec<V>,
    pub angular_acceleration: Vec<V::Angular>,
}

/// At the start of a step from `time` of length `dt`: each body's velocity for the step and
/// its predicted place at t + Δt; the body particles' velocities are set to it (they are at
/// r_k already).
pub(super) fn start_step<V: Vector>(
    specs: &[BodySpec<V>],
    bodies: &[BodyState<V>],
    parts: &mut Particles<V>,
    time: f64,
    dt: f64,
) -> Predicted<V> {
    let mut pr = Predicted::default();
    for (spec, st) in specs.iter().zip(bodies) {
        match &spec.motion {
            BodyMotion::Prescribed {
                table,
                rotation,
                axis,
            } => {
                let (d0, d1): (V, V) = (interpolate(table, time), interpolate(table, time + dt));
                let (a0, a1) = (
                    interpolate_angle(rotation, time),
                    interpolate_angle(rotation, time + dt),
                );
                let axis = DVec3::from(*axis);
                let (v, omega) = ((d1 - d0) / dt, V::rate_about(axis, (a1 - a0) / dt));
                pr.displacement.push(d1);
                pr.velocity.push(v);
                pr.angle.push(V::about(axis, a1));
                pr.angular_velocity.push(omega);
                pr.acceleration.push((v - st.velocity) / dt);
                pr.angular_acceleration
                    .push((omega - st.angular_velocity) / dt);
            }
            BodyMotion::Free { .. } if spec.held(time) => {
                pr.displacement.push(st.displacement);
                pr.velocity.push(V::ZERO);
                pr.angle.push(st.angle);
                pr.angular_velocity.push(V::Angular::default());
                pr.acceleration.push(V::ZERO);
                pr.angular_acceleration.push(V::Angular::default());
            }
            BodyMotion::Free { .. } => {
                pr.displacement.push(st.displacement + st.velocity * dt);
                pr.velocity.push(st.velocity);
                pr.angle.push(V::turned(st.angle, st.angular_velocity, dt));
                pr.angular_velocity.push(st.angular_velocity);
                pr.acceleration.push(st.acceleration);
                pr.angular_acceleration.push(st.angular_acceleration);
            }
        }
    }
    for i in 0..parts.len() {
        let b = parts.body[i];
        if b != NO_BODY {
            let (b, spec) = (b as usize, &specs[b as usize]);
            let c = spec.centre + bodies[b].displacement;
            parts.vel[i] = point_velocity(parts.pos[i], c, pr.velocity[b], pr.angular_velocity[b]);
        }
    }
    pr
}

/// The body particles' predicted places r* (their velocities u* are those of the step).
pub(super) fn predicted_positions<V: Vector>(
    specs: &[BodySpec<V>],
    pr: &Predicted<V>,
    parts: &Particles<V>,
    pos_star: &mut [V],
) {
    for (i, x) in pos_star.iter_mut().enumerate() {
        let b = parts.body[i];
        if b != NO_BODY {
            let b = b as usize;
            *x = place(
                parts.rest[i],
                specs[b].centre,
                pr.displacement[b],
                pr.angle[b],
            );
        }
    }
}

/// Each particle's acceleration in the step at its predicted place r*: a body particle's
/// a + α (x − c)⊥ − ω² (x − c) about the body's predicted reference point c (the rigid
/// motion's, centripetal part included), zero for every other particle. The extrapolated
/// wall pressures read it (Adami, Hu & Adams 2012: p_w carries ρ_f (g − a_w)·(r_w − r_f)),
/// so that a wall that accelerates pushes the fluid beside it with the pressure gradient
/// that acceleration needs.
pub(super) fn wall_accelerations<V: Vector>(
    specs: &[BodySpec<V>],
    pr: &Predicted<V>,
    parts: &Particles<V>,
    pos_star: &[V],
) -> Vec<V> {
    (0..parts.len())
        .map(|i| {
            let b = parts.body[i];
            if b == NO_BODY {
                return V::ZERO;
            }
            let b = b as usize;
            let r = pos_star[i] - (specs[b].centre + pr.displacement[b]);
            V::point_acceleration(
                pr.acceleration[b],
                r,
                pr.angular_velocity[b],
                pr.angular_acceleration[b],
            )
        })
        .collect()
}

/// How a body particle's pressure reaches its faces ([`pressure_forces`]).
pub(super) struct FacePressure<'a, V> {
    /// The wall particles whose pressure was extrapolated from the fluid around them
    /// (`wall_pressure = "extrapolated"`), ascending; empty otherwise.
    pub extrapolated: &'a [usize],
    /// The liquid's density ρ_l and gravity: the pressure gradient ρ_l (g − a_w) (Pa/m)
    /// carries an extrapolated pressure from the particle's centre to its faces.
    pub density: f64,
    pub gravity: V,
    /// Each particle's acceleration ([`wall_accelerations`]), where the wall pressures
    /// were extrapolated.
    pub wall_acceleration: &'a [V],
}

/// The fluid's pressure force and torque on each body: −Σ p_f e d0 over the exposed faces e
/// of the body's particles (the outward unit normals of the faces that no particle of the
/// body covers, [`Particles::face`], rotated with the body), p_f the pressure on the face.
/// The particle's own pressure p_w after the correction is read at its centre, half a
/// particle inside the outline. Where it was extrapolated from the fluid around it
/// (`wall_pressure = "extrapolated"`) it is that fluid's hydrostatic field at the centre by
/// construction, so its faces get p_f = p_w + ρ_l (g − a_w)·e d0/2: the field carried on to the
/// outline, without which a body floating at its draft T would read ρ g (T − d0/2) on its
/// keel and sink half a particle (10 % of the floating box's draft at d0 = 1 cm). A solved
/// wall pressure is not a field value at a known point (the PPE treats the wall particle
/// as fluid), and a particle with no fluid around it is dry: both are used as they are. A
/// uniform pressure gives no force; a hydrostatic one, with the extrapolation, ρ g times
/// the submerged area (Archimedes).
pub(super) fn pressure_forces<V: Vector>(
    specs: &[BodySpec<V>],
    pr: &Predicted<V>,
    parts: &Particles<V>,
    pos_star: &[V],
    d0: f64,
    faces: FacePressure<V>,
) -> Vec<(V, V::Angular)> {
    // A face's size: d0 per metre of depth in 2-D, d0² in 3-D.
    let area = if V::DIM == 3 { d0 * d0 } else { d0 };
    let mut out = vec![(V::ZERO, V::Angular::default()); specs.len()];
    for (i, &x) in pos_star.iter().enumerate() {
        let b = parts.body[i];
        if b == NO_BODY || parts.face[i] == V::ZERO {
            continue;
        }
        let b = b as usize;
        let angle = pr.angle[b];
        let n = parts.face[i].rotated(angle);
        let mut f = n * (-parts.pressure[i] * area);
        if faces.extrapolated.binary_search(&i).is_ok() {
            // Each exposed face on its own: the lattice's faces are along the axes.
            let local = parts.face[i];
            let a = faces.wall_acceleration.get(i).copied().unwrap_or_default();
            let gradient = (faces.gravity - a) * faces.density;
            for k in 0..V::DIM {
                let e = V::from_axes(|m| if m == k { local.axis(k) } else { 0.0 });
                if e != V::ZERO {
                    let e = e.normalize().rotated(angle);
                    f -= e * (gradient.dot(e) * 0.5 * d0 * area);
                }
            }
        }
        let c = specs[b].centre + pr.displacement[b];
        out[b].0 += f;
        out[b].1 += (x - c).moment(f);
    }
    out
}

/// The fluid's viscous force and torque on each body in the step from r_k: the reaction to
/// the no-slip part of the viscous term. Fluid particle i of mass m_i = ρ_i d0² (per metre)
/// gets m_i ν_i (2d/λ n0) Σ_j (u_j − u_i) w(r_ij) from the body's particles j (eq. (16)
/// with the mixture viscosity ν_i of its concentration, as the explicit step applies it),
/// so the body gets the opposite, pair by pair, its torque about its reference point from
/// where each pair's body particle sits. Sums in particle order (the same bits on any
/// thread count); bodies with no particles left get zero.
pub(super) fn viscous_forces<V: Vector>(
    specs: &[BodySpec<V>],
    bodies: &[BodyState<V>],
    parts: &Particles<V>,
    nb: &crate::geometry::NeighborList,
    p: &super::Params<V>,
    k: &crate::kernel::LatticeConstants,
    n_fluid: usize,
) -> Vec<(V, V::Angular)> {
    use rayon::prelude::*;
    let ratio = p.density_solid / p.density_liquid;
    let per = p.periodicity();
    let scale = 2.0 * crate::operators::dim::<V>() / (k.lambda0 * k.n0);
    // A particle's volume: d0² per metre of depth in 2-D, d0³ in 3-D.
    let cell = if V::DIM == 3 {
        p.d0 * p.d0 * p.d0
    } else {
        p.d0 * p.d0
    };
    let centres: Vec<V> = specs
        .iter()
        .zip(bodies)
        .map(|(spec, st)| spec.centre + st.displacement)
        .collect();
    // One pass over the fluid for every body: each fluid particle's reaction on each body
    // it touches, (body, force, torque), in the order of its neighbours' bodies' first
    // appearance. Most particles touch none, so nothing is allocated for them.
    let per_particle: Vec<Vec<(u32, V, V::Angular)>> = (0..n_fluid)
        .into_par_iter()
        .map(|i| {
            let touches = nb.of(i).iter().any(|&j| parts.body[j as usize] != NO_BODY);
            if !touches {
                return Vec::new();
            }
            let (pi, ui) = (parts.pos[i], parts.vel[i]);
            let rho = p.density(parts.kind[i]);
            let nu = crate::mixture::mixture_viscosity(p.viscosity, ratio, parts.concentration[i]);
            let m_nu = rho * cell * nu * scale;
            let mut out: Vec<(u32, V, V::Angular)> = Vec::new();
            for &j in nb.of(i) {
                let j = j as usize;
                let b = parts.body[j];
                if b == NO_BODY || bodies[b as usize].left {
                    continue;
                }
                let w = crate::kernel::weight(per.delta(parts.pos[j], pi).length(), k.re);
                let on_body = (parts.vel[j] - ui) * (-m_nu * w);
                let t = (parts.pos[j] - centres[b as usize]).moment(on_body);
                match out.iter_mut().find(|e| e.0 == b) {
                    Some(e) => {
                        e.1 += on_body;
                        e.2 += t;
                    }
                    None => out.push((b, on_body, t)),
                }
            }
            out
        })
        .collect();
    // Each body's sum in particle order, whatever the thread count.
    let mut totals = vec![(V::ZERO, V::Angular::default()); specs.len()];
    for (b, f, t) in per_particle.into_iter().flatten() {
        totals[b as usize].0 += f;
        totals[b as usize].1 += t;
    }
    totals
}

/// The end of a step: free bodies' velocities and places advanced by gravity and the
/// fluid's force (a body still held at `time`, the step's start, stays put); every body's
/// particles put at its place at t + Δt with its velocity.
#[allow(clippy::too_many_arguments)]
pub(super) fn finish_step<V: Vector>(
    specs: &[BodySpec<V>],
    bodies: &mut [BodyState<V>],
    pr: &Predicted<V>,
    forces: &[(V, V::Angular)],
    viscous: &[(V, V::Angular)],
    parts: &mut Particles<V>,
    gravity: V,
    time: f64,
    dt: f64,
) {
    for (b, (spec, st)) in specs.iter().zip(bodies.iter_mut()).enumerate() {
        let (pressure_force, pressure_torque) = forces.get(b).copied().unwrap_or_default();
        let (viscous_force, viscous_torque) = viscous.get(b).copied().unwrap_or_default();
        st.force = pressure_force;
        st.torque = pressure_torque;
        st.viscous_force = viscous_force;
        st.viscous_torque = viscous_torque;
        let (force, torque) = (
            pressure_force + viscous_force,
            pressure_torque + viscous_torque,
        );
        match &spec.motion {
            BodyMotion::Prescribed { .. } => {
                st.acceleration = pr.acceleration[b];
                st.angular_acceleration = pr.angular_acceleration[b];
                st.displacement = pr.displacement[b];
                st.velocity = pr.velocity[b];
                st.angle = pr.angle[b];
                st.angular_velocity = pr.angular_velocity[b];
            }
            BodyMotion::Free { .. } if spec.held(time) => {}
            BodyMotion::Free {
                dof,
                mass,
                moment_of_inertia,
                principal_moments,
                fictitious_mass,
                ..
            } => {
                let mut a = if *fictitious_mass == 0.0 {
                    gravity + force / *mass
                } else {
                    (gravity * *mass + force + st.acceleration * *fictitious_mass)
                        / (*mass + *fictitious_mass)
                };
                let (mut omega, mut alpha) = (st.angular_velocity, V::Angular::default());
                match dof {
                    FreeMotion::Heave => {
                        // Vertical only: every horizontal component held.
                        for k in (0..V::DIM).filter(|&k| k != 1) {
                            a.set_axis(k, 0.0);
                        }
                    }
                    FreeMotion::Planar => {
                        // In the plane: the translation in z (3-D) held, the turn about z.
                        if V::DIM == 3 {
                            a.set_axis(2, 0.0);
                        }
                        let torque = V::about_z(torque);
                        omega += torque * dt / *moment_of_inertia;
                        alpha = torque / *moment_of_inertia;
                    }
                    FreeMotion::Rigid => {
                        alpha = V::rigid_acceleration(st.angle, omega, torque, *principal_moments);
                        omega += alpha * dt;
                    }
                }
                let v = st.velocity + a * dt;
                st.acceleration = a;
                st.angular_acceleration = alpha;
                st.velocity = v;
                st.angular_velocity = omega;
                st.displacement += v * dt;
                st.angle = V::turned(st.angle, omega, dt);
            }
        }
    }
    for i in 0..parts.len() {
        let b = parts.body[i];
        if b != NO_BODY {
            let (spec, st) = (&specs[b as usize], &bodies[b as usize]);
            let x = place(parts.rest[i], spec.centre, st.displacement, st.angle);
            parts.pos[i] = x;
            parts.vel[i] = point_velocity(
                x,
                spec.centre + st.displacement,
                st.velocity,
                st.angular_velocity,
            );
        }
    }
}

/// The outward faces of each body particle on the d0 lattice: for each of the four (2-D)
/// or six (3-D) directions ±x, ±y (±z) in which no particle of the same body sits d0 away,
/// that direction's unit vector, summed. Zero inside a body. Computed once from the rest
/// places. Along a periodic z (`per`) the lattice closes on itself: a body's particles at
/// either end of the period are neighbours across it.
///
/// On the triangular packing the faces are those of the particle's hexagonal cell, one
/// towards each of its six neighbours, a/√3 long (a the sites' spacing): each missing
/// neighbour's unit vector enters scaled by a/(√3 d0), so that the pressure force
/// −p e d0 of [`pressure_forces`] is −p e a/√3 per face.
pub fn exposed_faces<V: Vector>(
    parts: &mut Particles<V>,
    d0: f64,
    per: Periodicity,
    packing: crate::kernel::Packing,
) {
    use std::collections::HashSet;
    if packing == crate::kernel::Packing::Hexagonal {
        return hexagonal_faces(parts, d0);
    }
    // The period in lattice cells (the scenario makes it a whole number of d0).
    let z_cells = per.period_z().map(|l| (l / d0).round() as i64);
    let key = |x: V| -> [i64; 3] {
        let mut k = [0; 3];
        for (a, k) in k.iter_mut().enumerate().take(V::DIM) {
            *k = (x.axis(a) / d0).floor() as i64;
        }
        k
    };
    let mut occupied: HashSet<(u32, [i64; 3])> = HashSet::new();
    for i in 0..parts.len() {
        if parts.body[i] != NO_BODY {
            occupied.insert((parts.body[i], key(parts.rest[i])));
        }
    }
    // +x, −x, +y, −y (, +z, −z): the 2-D sum in its old order.
    let directions: Vec<[i64; 3]> = (0..V::DIM)
        .flat_map(|a| {
            [1, -1].map(|s| {
                let mut d = [0; 3];
                d[a] = s;
                d
            })
        })
        .collect();
    for i in 0..parts.len() {
        let b = parts.body[i];
        if b == NO_BODY || parts.kind[i] != Kind::Wall {
            continue;
        }
        let k = key(parts.rest[i]);
        let mut n = V::ZERO;
        for d in &directions {
            let mut z = k[2] + d[2];
            if let Some(nz) = z_cells {
                z = z.rem_euclid(nz);
            }
            if !occupied.contains(&(b, [k[0] + d[0], k[1] + d[1], z])) {
                n += V::from_axes(|a| d[a] as f64);
            }
        }
        parts.face[i] = n;
    }
}

/// [`exposed_faces`] on the triangular packing (2-D): the sites' indices (i, j) read back
/// from the rest places by [`crate::kernel::Packing::site`]'s layout.
fn hexagonal_faces<V: Vector>(parts: &mut Particles<V>, d0: f64) {
    use std::collections::HashSet;
    let packing = crate::kernel::Packing::Hexagonal;
    let a = packing.spacing(d0);
    let index = |x: V| packing.index_of(d0, x.x(), x.y());
    let occupied: HashSet<(u32, (i64, i64))> = (0..parts.len())
        .filter(|&i| parts.body[i] != NO_BODY)
        .map(|i| (parts.body[i], index(parts.rest[i])))
        .collect();
    let scale = a / (3f64.sqrt() * d0);
    for m in 0..parts.len() {
        let b = parts.body[m];
        if b == NO_BODY || parts.kind[m] != Kind::Wall {
            continue;
        }
        let (i, j) = index(parts.rest[m]);
        // The row above and below is shifted by +a/2 from an even row, −a/2 from an odd one.
        let shift = j.rem_euclid(2);
        let neighbours = [
            ((i + 1, j), 0.0f64),
            ((i + shift, j + 1), 60.0),
            ((i + shift - 1, j + 1), 120.0),
            ((i - 1, j), 180.0),
            ((i + shift - 1, j - 1), 240.0),
            ((i + shift, j - 1), 300.0),
        ];
        let mut n = V::ZERO;
        for (site, angle) in neighbours {
            if !occupied.contains(&(b, site)) {
                let t = angle.to_radians();
                n += V::from_axes(|k| match k {
                    0 => t.cos() * scale,
                    1 => t.sin() * scale,
                    _ => 0.0,
                });
            }
        }
        parts.face[m] = n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DQuat;

    fn rigid(principal: [f64; 3]) -> BodySpec<DVec3> {
        BodySpec {
            name: "box".into(),
            centre: DVec3::ZERO,
            motion: BodyMotion::Free {
                dof: FreeMotion::Rigid,
                mass: 1.0,
                moment_of_inertia: 0.0,
                principal_moments: principal,
                release_at: None,
                fictitious_mass: 0.0,
            },
            leave_at: None,
        }
    }

    /// Steps of a free rigid body under `torque` from `omega`, without gravity.
    fn spin(
        spec: &BodySpec<DVec3>,
        omega: DVec3,
        torque: DVec3,
        dt: f64,
        steps: usize,
    ) -> BodyState<DVec3> {
        let specs = std::slice::from_ref(spec);
        let mut bodies = vec![BodyState::<DVec3> {
            angular_velocity: omega,
            ..Default::default()
        }];
        let mut parts = Particles::<DVec3>::default();
        for k in 0..steps {
            let pr = start_step(specs, &bodies, &mut parts, k as f64 * dt, dt);
            let forces = [(DVec3::ZERO, torque)];
            let viscous = [(DVec3::ZERO, DVec3::ZERO)];
            finish_step(
                specs,
                &mut bodies,
                &pr,
                &forces,
                &viscous,
                &mut parts,
                DVec3::ZERO,
                k as f64 * dt,
                dt,
            );
        }
        bodies[0]
    }

    /// A torque about a principal axis turns the body at τ/I about it: after n steps of
    /// Δt, ω = n Δt τ/I (semi-implicit Euler: exact for a constant α), the angle
    /// Σ_k k Δt² τ/I. Rounding only: 1e-12.
    #[test]
    fn a_torque_about_a_principal_axis_turns_the_body_at_torque_over_inertia() {
        let spec = rigid([1.0, 2.0, 3.0]);
        let (dt, n) = (1e-3, 100);
        let b = spin(&spec, DVec3::ZERO, DVec3::Y * 4.0, dt, n);
        let alpha = 4.0 / 2.0;
        assert!((b.angular_velocity - DVec3::Y * (alpha * n as f64 * dt)).length() < 1e-12);
        let angle: f64 = (1..=n).map(|k| k as f64 * dt * dt * alpha).sum();
        assert!(
            (b.angle.to_scaled_axis() - DVec3::Y * angle).length() < 1e-12,
            "{}",
            b.angle
        );
        assert!((b.angular_acceleration - DVec3::Y * alpha).length() < 1e-12);
    }

    /// Torque-free, an asymmetric body spinning mostly about its axis of largest moment
    /// keeps its angular momentum L = R I_b Rᵀ ω (Euler's equations conserve it exactly;
    /// the step's first-order integration drifts by O(Δt) relative over the run: 1 % over
    /// 2 s at Δt = 1 ms and |ω| ≈ 2 rad/s), and its kinetic energy to the same order, while
    /// ω itself wobbles about the body's axis.
    #[test]
    fn torque_free_spin_keeps_its_angular_momentum() {
        let principal = [1.0, 2.0, 3.0];
        let spec = rigid(principal);
        let omega0 = DVec3::new(0.2, 0.1, 2.0);
        let momentum = |b: &BodyState<DVec3>| {
            let r = glam::DMat3::from_quat(b.angle);
            r * glam::DMat3::from_diagonal(DVec3::from(principal))
                * r.transpose()
                * b.angular_velocity
        };
        let l0 = DVec3::from(principal) * omega0;
        let b = spin(&spec, omega0, DVec3::ZERO, 1e-3, 2000);
        let l = momentum(&b);
        assert!((l - l0).length() < 0.01 * l0.length(), "L {l} against {l0}");
        let energy = |l: DVec3, w: DVec3| 0.5 * l.dot(w);
        let (e0, e) = (energy(l0, omega0), energy(l, b.angular_velocity));
        assert!((e - e0).abs() < 0.01 * e0, "energy {e} against {e0}");
        assert_ne!(b.angle, DQuat::IDENTITY);
    }
}
