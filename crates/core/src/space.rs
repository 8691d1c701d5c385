//! The space the particles live in: 2-D (`DVec2`) or 3-D (`DVec3`), y up in both.
//!
//! The kernels, the neighbour search and the particle-interaction models are written once
//! over [`Vector`], and the dimension enters only where the paper's formulas name it
//! (D0 in (14) and (16), the lattice n0 and λ0 are summed over), in the cell list's
//! 3ᴰ cells and in the corrective matrix's d × d inverse. The 2-D implementation does
//! its arithmetic in the same order as the solver's 2-D code always did, so 2-D results
//! stay bit for bit what they were.

use glam::{DMat3, DQuat, DVec2, DVec3};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// An angular velocity, torque or angular acceleration: about z in 2-D (`f64`), a vector
/// in 3-D (`DVec3`), so that a 3-D body can turn about any axis.
pub trait Angular:
    Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + Serialize
    + DeserializeOwned
{
}

impl Angular for f64 {}
impl Angular for DVec3 {}

/// A position or velocity in the solver's space.
pub trait Vector:
    Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign<f64>
    + DivAssign<f64>
    + Serialize
    + DeserializeOwned
{
    /// The number of space dimensions, D0 of (14) and (16).
    const DIM: usize;
    const ZERO: Self;
    /// The symmetric d × d matrix Σ w r ⊗ r / r² of the corrective matrix, packed.
    type Symmetric: Copy + Debug + Default;

    fn splat(v: f64) -> Self;
    /// The vector whose k-th component is `f(k)`.
    fn from_axes(f: impl FnMut(usize) -> f64) -> Self;
    /// The k-th component (0 = x, 1 = y: up, 2 = z).
    fn axis(self, k: usize) -> f64;
    fn dot(self, other: Self) -> f64;
    fn length_squared(self) -> f64;
    fn length(self) -> f64;
    fn min(self, other: Self) -> Self;
    fn max(self, other: Self) -> Self;
    fn is_finite(self) -> bool;
    fn normalize(self) -> Self;
    fn normalize_or_zero(self) -> Self;
    /// x, the first horizontal component.
    #[inline]
    fn x(self) -> f64 {
        self.axis(0)
    }
    /// y, the height.
    #[inline]
    fn y(self) -> f64 {
        self.axis(1)
    }
    fn set_axis(&mut self, k: usize, v: f64);
    /// Angular velocities, torques and angular accelerations ([`Angular`]).
    type Angular: Angular;
    /// A body's orientation from its place in the scenario: an angle (rad, anticlockwise)
    /// in 2-D, a unit quaternion in 3-D; the default is no rotation.
    type Orientation: Copy
        + Debug
        + Default
        + PartialEq
        + Send
        + Sync
        + Serialize
        + DeserializeOwned;
    /// The vector turned by `o`.
    fn rotated(self, o: Self::Orientation) -> Self;
    /// ω × `self`: the velocity of a point at `self` from the centre of a rotation at ω.
    fn spun(self, omega: Self::Angular) -> Self;
    /// `self` × `f`: the torque of the force `f` acting at `self`.
    fn moment(self, f: Self) -> Self::Angular;
    /// The acceleration of a body point at `r` from the reference point of a body whose
    /// reference point accelerates at `a` and which turns at ω with angular acceleration α:
    /// a + α × r + ω × (ω × r) (the rigid motion's, centripetal part included).
    fn point_acceleration(a: Self, r: Self, omega: Self::Angular, alpha: Self::Angular) -> Self;
    /// `o` turned on at ω for `dt`.
    fn turned(o: Self::Orientation, omega: Self::Angular, dt: f64) -> Self::Orientation;
    /// The turn by `angle` (rad, right-handed) about the unit `axis` (in 2-D the z axis,
    /// the only one there is), and the angular velocity `rate` about it.
    fn about(axis: DVec3, angle: f64) -> Self::Orientation;
    fn rate_about(axis: DVec3, rate: f64) -> Self::Angular;
    /// The part of ω about z (all of it in 2-D): a planar body's.
    fn about_z(omega: Self::Angular) -> Self::Angular;
    /// The angular acceleration of a free rigid body at orientation `o` turning at ω under
    /// `torque`, with `principal` moments of inertia about its own x, y and z axes (as it
    /// stands in the scenario): Euler's equations, I α = τ − ω × I ω with I = R I_b Rᵀ.
    /// In 2-D, τ / I_z.
    fn rigid_acceleration(
        o: Self::Orientation,
        omega: Self::Angular,
        torque: Self::Angular,
        principal: [f64; 3],
    ) -> Self::Angular;
    /// The components of an angular quantity (one in 2-D, three in 3-D), for the records.
    fn angular_components(a: Self::Angular) -> Vec<f64>;
    /// An orientation as components: the angle in 2-D, the rotation vector (axis times
    /// angle, rad) in 3-D.
    fn orientation_components(o: Self::Orientation) -> Vec<f64>;
    /// `m += w r ⊗ r`, for the corrective matrix.
    fn add_outer(m: &mut Self::Symmetric, r: Self, w: f64);
    /// `m / n0` inverted times `s / n0`, or `None` where det(m / n0) is below a quarter of
    /// its lattice value 1/D0ᵈ (a one-sided neighbourhood: the caller falls back on the
    /// lattice's C = D0 I).
    fn corrective_solve(m: Self::Symmetric, s: Self, n0: f64) -> Option<Self>;
}

impl Vector for DVec2 {
    const DIM: usize = 2;
    const ZERO: Self = DVec2::ZERO;
    /// [xx, xy, yy].
    type Symmetric = [f64; 3];

    #[inline]
    fn splat(v: f64) -> Self {
        DVec2::splat(v)
    }
    #[inline]
    fn from_axes(mut f: impl FnMut(usize) -> f64) -> Self {
        DVec2::new(f(0), f(1))
    }
    #[inline]
    fn axis(self, k: usize) -> f64 {
        self[k]
    }
    #[inline]
    fn dot(self, other: Self) -> f64 {
        DVec2::dot(self, other)
    }
    #[inline]
    fn length_squared(self) -> f64 {
        DVec2::length_squared(self)
    }
    #[inline]
    fn length(self) -> f64 {
        DVec2::length(self)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        DVec2::min(self, other)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        DVec2::max(self, other)
    }
    #[inline]
    fn is_finite(self) -> bool {
        DVec2::is_finite(self)
    }
    #[inline]
    fn normalize(self) -> Self {
        DVec2::normalize(self)
    }
    #[inline]
    fn normalize_or_zero(self) -> Self {
        DVec2::normalize_or_zero(self)
    }
    #[inline]
    fn set_axis(&mut self, k: usize, v: f64) {
        self[k] = v;
    }
    type Angular = f64;
    type Orientation = f64;
    #[inline]
    fn rotated(self, angle: f64) -> Self {
        DVec2::from_angle(angle).rotate(self)
    }
    #[inline]
    fn spun(self, omega: f64) -> Self {
        omega * self.perp()
    }
    #[inline]
    fn moment(self, f: Self) -> f64 {
        self.perp_dot(f)
    }
    #[inline]
    fn point_acceleration(a: Self, r: Self, omega: f64, alpha: f64) -> Self {
        a + r.spun(alpha) - r * (omega * omega)
    }
    #[inline]
    fn turned(angle: f64, omega: f64, dt: f64) -> f64 {
        angle + dt * omega
    }
    fn about(_axis: DVec3, angle: f64) -> f64 {
        angle
    }
    fn rate_about(_axis: DVec3, rate: f64) -> f64 {
        rate
    }
    fn about_z(omega: f64) -> f64 {
        omega
    }
    fn rigid_acceleration(_o: f64, _omega: f64, torque: f64, principal: [f64; 3]) -> f64 {
        torque / principal[2]
    }
    fn angular_components(a: f64) -> Vec<f64> {
        vec![a]
    }
    fn orientation_components(angle: f64) -> Vec<f64> {
        vec![angle]
    }
    #[inline]
    fn add_outer(m: &mut [f64; 3], r: Self, w: f64) {
        m[0] += w * r.x * r.x;
        m[1] += w * r.x * r.y;
        m[2] += w * r.y * r.y;
    }
    #[inline]
    fn corrective_solve(m: [f64; 3], sum: Self, n0: f64) -> Option<Self> {
        let (mxx, mxy, myy) = (m[0] / n0, m[1] / n0, m[2] / n0);
        let det = mxx * myy - mxy * mxy;
        // On the lattice M = I/D0, det = 1/D0²; below a quarter of that, do not invert.
        if det < 0.25 / (2.0 * 2.0) {
            return None;
        }
        let s = sum / n0;
        Some(DVec2::new(myy * s.x - mxy * s.y, -mxy * s.x + mxx * s.y) / det)
    }
}

impl Vector for DVec3 {
    const DIM: usize = 3;
    const ZERO: Self = DVec3::ZERO;
    /// [xx, xy, xz, yy, yz, zz].
    type Symmetric = [f64; 6];

    #[inline]
    fn splat(v: f64) -> Self {
        DVec3::splat(v)
    }
    #[inline]
    fn from_axes(mut f: impl FnMut(usize) -> f64) -> Self {
        DVec3::new(f(0), f(1), f(2))
    }
    #[inline]
    fn axis(self, k: usize) -> f64 {
        self[k]
    }
    #[inline]
    fn dot(self, other: Self) -> f64 {
        DVec3::dot(self, other)
    }
    #[inline]
    fn length_squared(self) -> f64 {
        DVec3::length_squared(self)
    }
    #[inline]
    fn length(self) -> f64 {
        DVec3::length(self)
    }
    #[inline]
    fn min(self, other: Self) -> Self {
        DVec3::min(self, other)
    }
    #[inline]
    fn max(self, other: Self) -> Self {
        DVec3::max(self, other)
    }
    #[inline]
    fn is_finite(self) -> bool {
        DVec3::is_finite(self)
    }
    #[inline]
    fn normalize(self) -> Self {
        DVec3::normalize(self)
    }
    #[inline]
    fn normalize_or_zero(self) -> Self {
        DVec3::normalize_or_zero(self)
    }
    #[inline]
    fn set_axis(&mut self, k: usize, v: f64) {
        self[k] = v;
    }
    type Angular = DVec3;
    type Orientation = DQuat;
    #[inline]
    fn rotated(self, o: DQuat) -> Self {
        o * self
    }
    #[inline]
    fn spun(self, omega: DVec3) -> Self {
        omega.cross(self)
    }
    #[inline]
    fn moment(self, f: Self) -> DVec3 {
        self.cross(f)
    }
    #[inline]
    fn point_acceleration(a: Self, r: Self, omega: DVec3, alpha: DVec3) -> Self {
        a + alpha.cross(r) + omega.cross(omega.cross(r))
    }
    fn turned(o: DQuat, omega: DVec3, dt: f64) -> DQuat {
        let turn = omega * dt;
        if turn == DVec3::ZERO {
            return o;
        }
        // The exact turn at a constant ω over the step, renormalised against drift.
        (DQuat::from_scaled_axis(turn) * o).normalize()
    }
    fn about(axis: DVec3, angle: f64) -> DQuat {
        DQuat::from_axis_angle(axis, angle)
    }
    fn rate_about(axis: DVec3, rate: f64) -> DVec3 {
        axis * rate
    }
    fn about_z(omega: DVec3) -> DVec3 {
        DVec3::new(0.0, 0.0, omega.z)
    }
    fn rigid_acceleration(o: DQuat, omega: DVec3, torque: DVec3, principal: [f64; 3]) -> DVec3 {
        let r = DMat3::from_quat(o);
        let inertia = r * DMat3::from_diagonal(DVec3::from(principal)) * r.transpose();
        inertia.inverse() * (torque - omega.cross(inertia * omega))
    }
    fn angular_components(a: DVec3) -> Vec<f64> {
        a.to_array().to_vec()
    }
    fn orientation_components(o: DQuat) -> Vec<f64> {
        o.to_scaled_axis().to_array().to_vec()
    }
    #[inline]
    fn add_outer(m: &mut [f64; 6], r: Self, w: f64) {
        m[0] += w * r.x * r.x;
        m[1] += w * r.x * r.y;
        m[2] += w * r.x * r.z;
        m[3] += w * r.y * r.y;
        m[4] += w * r.y * r.z;
        m[5] += w * r.z * r.z;
    }
    #[inline]
    fn corrective_solve(m: [f64; 6], sum: Self, n0: f64) -> Option<Self> {
        let [xx, xy, xz, yy, yz, zz] = m.map(|v| v / n0);
        // Cofactors of the symmetric matrix: its inverse is their matrix over det.
        let (cxx, cxy, cxz) = (yy * zz - yz * yz, xz * yz - xy * zz, xy * yz - xz * yy);
        let det = xx * cxx + xy * cxy + xz * cxz;
        // On the lattice M = I/D0, det = 1/D0³; below a quarter of that, do not invert.
        if det < 0.25 / (3.0 * 3.0 * 3.0) {
            return None;
        }
        let (cyy, cyz, czz) = (xx * zz - xz * xz, xy * xz - xx * yz, xx * yy - xy * xy);
        let s = sum / n0;
        Some(
            DVec3::new(
                cxx * s.x + cxy * s.y + cxz * s.z,
                cxy * s.x + cyy * s.y + cyz * s.z,
                cxz * s.x + cyz * s.y + czz * s.z,
            ) / det,
        )
    }
}

/// How the displacement r_ij = r_j − r_i between two particles is measured: directly, or,
/// for a 3-D tank whose breadth is periodic (`tank.periodic_breadth`), along z to the
/// nearest periodic image (the minimum-image convention). What leaves the tank at
/// z = breadth comes back at z = 0, so that a slab of columns stands for a flow that is the
/// same at every z: the 2-D flow, in the 3-D solver.
///
/// The minimum image is the only image within reach when the period exceeds twice the
/// largest kernel radius (the scenario checks that), so a pair is one neighbour-list entry
/// with one displacement, as without the period. In 2-D, and in 3-D without a period, the
/// displacement is the plain difference, to the bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodicity {
    /// The period's lower end along z (m): positions are kept in [lo, lo + period).
    lo: f64,
    /// The period along z (m); infinite for none.
    period: f64,
}

impl Default for Periodicity {
    fn default() -> Self {
        Self::NONE
    }
}

impl Periodicity {
    /// No period: displacements are plain differences.
    pub const NONE: Self = Self {
        lo: 0.0,
        period: f64::INFINITY,
    };

    /// Periodic along z over [lo, lo + period).
    pub fn along_z(lo: f64, period: f64) -> Self {
        assert!(
            period > 0.0 && period.is_finite(),
            "a period must be positive"
        );
        Self { lo, period }
    }

    /// The period along z, if there is one.
    pub fn period_z(self) -> Option<f64> {
        self.period.is_finite().then_some(self.period)
    }

    /// The z range [lo, lo + period) the positions are kept in, if periodic.
    pub fn z_range(self) -> Option<[f64; 2]> {
        self.period_z().map(|l| [self.lo, self.lo + l])
    }

    /// r_to − r_from, to the nearest image of `to`. Both must lie in the period's range
    /// (so their z differ by less than one period and one shift suffices).
    #[inline(always)]
    pub fn delta<V: Vector>(self, to: V, from: V) -> V {
        let mut d = to - from;
        if V::DIM == 3 {
            // Without a period, `half` is infinite and neither test holds.
            let half = 0.5 * self.period;
            let z = d.axis(2);
            if z > half {
                d.set_axis(2, z - self.period);
            } else if z < -half {
                d.set_axis(2, z + self.period);
            }
        }
        d
    }

    /// `x` with its z brought back into [lo, lo + period) (unchanged without a period).
    /// A particle moves far less than a period in a step, so one shift suffices.
    #[inline]
    pub fn wrap<V: Vector>(self, mut x: V) -> V {
        if V::DIM == 3 && self.period.is_finite() {
            let hi = self.lo + self.period;
            let mut z = x.axis(2);
            if z < self.lo {
                z += self.period;
            } else if z >= hi {
                z -= self.period;
            }
            // A z a rounding below lo comes back as hi itself, which is lo's image.
            if z >= hi || z < self.lo {
                z = self.lo;
            }
            x.set_axis(2, z);
        }
        x
    }

    /// Brings every position back into the period's range.
    pub fn wrap_all<V: Vector>(self, pos: &mut [V]) {
        if V::DIM == 3 && self.period.is_finite() {
            for x in pos {
                *x = self.wrap(*x);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 3-D corrective solve inverts a symmetric matrix: M (M⁻¹ s) = s.
    #[test]
    fn corrective_solve_3d_inverts() {
        let r = [
            DVec3::new(1.0, 0.2, -0.3),
            DVec3::new(-0.4, 1.1, 0.5),
            DVec3::new(0.3, -0.6, 0.9),
            DVec3::new(0.7, 0.7, 0.1),
        ];
        let mut m = [0.0; 6];
        for (k, &v) in r.iter().enumerate() {
            DVec3::add_outer(&mut m, v, 1.0 + k as f64 * 0.3);
        }
        let s = DVec3::new(0.3, -1.2, 2.0);
        let x = DVec3::corrective_solve(m, s, 1.0).unwrap();
        let full = glam::DMat3::from_cols(
            DVec3::new(m[0], m[1], m[2]),
            DVec3::new(m[1], m[3], m[4]),
            DVec3::new(m[2], m[4], m[5]),
        );
        // 1e-12: a few roundings of O(1) numbers.
        assert!((full * x - s).length() < 1e-12, "{:?}", full * x - s);
    }

    /// Turning about z: a quarter turn takes x to y in both dimensions and keeps z; the
    /// torque of a unit y force at unit x is 1 about z; ω ẑ × x̂ = ω ŷ. In 3-D about any
    /// axis: a quarter turn about x takes y to z, and ω x̂ × ŷ = ω ẑ.
    #[test]
    fn rotation_and_torque() {
        let q = std::f64::consts::FRAC_PI_2;
        assert!((DVec2::X.rotated(DVec2::about(DVec3::Z, q)) - DVec2::Y).length() < 1e-15);
        let v = DVec3::new(1.0, 0.0, 0.7).rotated(DVec3::about(DVec3::Z, q));
        assert!((v - DVec3::new(0.0, 1.0, 0.7)).length() < 1e-15);
        let w = DVec3::Y.rotated(DVec3::about(DVec3::X, q));
        assert!((w - DVec3::Z).length() < 1e-15);
        assert_eq!(DVec3::X.moment(DVec3::Y), DVec3::Z);
        assert_eq!(DVec2::X.moment(DVec2::Y), 1.0);
        assert_eq!(DVec3::X.spun(DVec3::Z * 2.0), DVec3::new(0.0, 2.0, 0.0));
        assert_eq!(DVec2::X.spun(2.0), DVec2::new(0.0, 2.0));
        assert_eq!(DVec3::Y.spun(DVec3::X * 2.0), DVec3::new(0.0, 0.0, 2.0));
    }

    /// The rigid motion's acceleration: in 2-D and 3-D alike −ω² r towards the axis for a
    /// point at r ⟂ ω, plus α × r.
    #[test]
    fn the_centripetal_and_tangential_accelerations() {
        let r2 = DVec2::new(0.5, 0.0);
        assert_eq!(
            DVec2::point_acceleration(DVec2::ZERO, r2, 2.0, 3.0),
            DVec2::new(-2.0, 1.5)
        );
        let r3 = DVec3::new(0.0, 0.5, 0.0);
        let a = DVec3::point_acceleration(DVec3::ZERO, r3, DVec3::X * 2.0, DVec3::X * 3.0);
        assert!((a - DVec3::new(0.0, -2.0, 1.5)).length() < 1e-15, "{a}");
    }

    /// Turning on at a constant ω: about z it adds ω Δt to the angle in 2-D and 3-D; a body
    /// spinning about a principal axis needs no torque (Euler's equations), and a torque
    /// about a principal axis turns it at τ/I whatever its orientation's other axes.
    #[test]
    fn turning_on_and_eulers_equations() {
        assert_eq!(DVec2::turned(0.25, 2.0, 0.5), 1.25);
        let o = DVec3::turned(DQuat::IDENTITY, DVec3::Z * 2.0, 0.5);
        assert!((o.to_scaled_axis() - DVec3::Z).length() < 1e-15);
        let principal = [1.0, 2.0, 3.0];
        let spin =
            DVec3::rigid_acceleration(DQuat::IDENTITY, DVec3::Y * 5.0, DVec3::ZERO, principal);
        assert!(spin.length() < 1e-12, "{spin}");
        // Turned a quarter about z, the body's own x axis lies along the world's y.
        let o = DVec3::about(DVec3::Z, std::f64::consts::FRAC_PI_2);
        let alpha = DVec3::rigid_acceleration(o, DVec3::ZERO, DVec3::Y * 2.0, principal);
        assert!((alpha - DVec3::Y * 2.0).length() < 1e-12, "{alpha}");
        assert_eq!(DVec2::rigid_acceleration(0.0, 1.0, 6.0, principal), 2.0);
    }

    /// The nearest image across a period of 1 along z: 0.9 − 0.05 is −0.15 away, not
    /// 0.85; x and y are never wrapped; without a period (or in 2-D) the plain difference.
    #[test]
    fn the_nearest_image_across_the_period() {
        let per = Periodicity::along_z(0.0, 1.0);
        let (a, b) = (DVec3::new(0.5, 0.2, 0.05), DVec3::new(0.1, 0.9, 0.9));
        let d = per.delta(b, a);
        assert!((d - DVec3::new(-0.4, 0.7, -0.15)).length() < 1e-15, "{d}");
        assert!((per.delta(a, b) + d).length() < 1e-15);
        assert_eq!(Periodicity::NONE.delta(b, a), b - a);
        let (p, q) = (DVec2::new(0.1, 0.9), DVec2::new(0.9, 0.1));
        assert_eq!(per.delta(p, q), p - q);
        assert_eq!(
            per.wrap(DVec3::new(2.0, 0.0, 1.25)),
            DVec3::new(2.0, 0.0, 0.25)
        );
        assert_eq!(per.wrap(DVec3::new(0.0, 0.0, -0.25)).z, 0.75);
        assert_eq!(per.wrap(DVec3::new(0.0, 0.0, -1e-18)).z, 0.0);
        assert_eq!(per.wrap(DVec3::new(0.0, 0.0, 1.0)).z, 0.0);
        assert_eq!(Periodicity::NONE.wrap(DVec3::new(0.0, 0.0, 7.0)).z, 7.0);
    }

    /// A neighbourhood on one side of a plane (rank-deficient M) is refused.
    #[test]
    fn corrective_solve_refuses_a_flat_neighbourhood() {
        let mut m = [0.0; 6];
        for v in [DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)] {
            DVec3::add_outer(&mut m, v, 1.0);
        }
        assert!(DVec3::corrective_solve(m, DVec3::ONE, 1.0).is_none());
        let mut m2 = [0.0; 3];
        DVec2::add_outer(&mut m2, DVec2::X, 1.0);
        assert!(DVec2::corrective_solve(m2, DVec2::ONE, 1.0).is_none());
    }
}
