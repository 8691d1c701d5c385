//! The grains a solid particle stands for: their settling velocity in still water and its
//! hindrance in a suspension. The paper's solid particle is a parcel d0 across with no
//! drag between the phases, so it sinks at a speed set by d0; with grains it slips
//! through the liquid at the grains' own speed ([`crate::solver`]'s interphase drag).
//!
//! - Stokes (1851): w = R g D² / (18 ν).
//! - Ferguson & Church (2004, J. Sediment. Res. 74, 933–937), eq. (4):
//!   w = R g D² / (C1 ν + (0.75 C2 R g D³)^½), C1 = 18 and C2 = 1.0 for natural grains
//!   (sieve diameters), C2 = 0.4 for smooth spheres.
//! - Dietrich (1982, Water Resour. Res. 18, 1615–1626), eq. (9) for spheres (the size term
//!   R1 alone: Corey shape factor 1, Powers roundness 6): log W* = R1(log D*).
//! - Richardson & Zaki (1954, Trans. Instn Chem. Engrs 32, 35–53): a suspension of volume
//!   concentration c settles at w_s0 (1 − c)^n, n from the grain Reynolds number
//!   Re = w_s0 D / ν (their infinite-medium values, the wall term D/D_tube dropped).
//!
//! R = ρ_s/ρ_l − 1 is the submerged specific gravity.

use serde::{Deserialize, Serialize};

/// A settling law for one grain in still water.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SettlingLaw {
    /// Stokes' drag: valid for grain Reynolds numbers below about 0.5 (silt, clay).
    Stokes,
    /// Ferguson & Church (2004) for natural (sieved) grains: silt to gravel.
    #[default]
    #[serde(rename = "ferguson-church-2004")]
    FergusonChurch2004,
    /// Ferguson & Church (2004) for smooth spheres.
    #[serde(rename = "ferguson-church-2004-spheres")]
    FergusonChurch2004Spheres,
    /// Dietrich (1982) for spheres (its size term only).
    #[serde(rename = "dietrich-1982-spheres")]
    Dietrich1982Spheres,
}

impl SettlingLaw {
    /// The terminal settling velocity w_s0 (m/s) of a grain of diameter `d` (m), submerged
    /// specific gravity `r`, in a liquid of kinematic viscosity `nu` (m²/s) under gravity
    /// `g` (m/s²).
    pub fn settling_velocity(self, d: f64, r: f64, g: f64, nu: f64) -> f64 {
        let rg = r * g;
        match self {
            SettlingLaw::Stokes => rg * d * d / (18.0 * nu),
            SettlingLaw::FergusonChurch2004 => ferguson_church(d, rg, nu, 18.0, 1.0),
            SettlingLaw::FergusonChurch2004Spheres => ferguson_church(d, rg, nu, 18.0, 0.4),
            SettlingLaw::Dietrich1982Spheres => {
                // D* = R g D³ / ν², W* = w³ / (R g ν).
                let ld = (rg * d.powi(3) / (nu * nu)).log10();
                let r1 = -3.76715 + 1.92944 * ld - 0.09815 * ld.powi(2) - 0.00575 * ld.powi(3)
                    + 0.00056 * ld.powi(4);
                (10f64.powf(r1) * rg * nu).cbrt()
            }
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SettlingLaw::Stokes => "stokes",
            SettlingLaw::FergusonChurch2004 => "ferguson-church-2004",
            SettlingLaw::FergusonChurch2004Spheres => "ferguson-church-2004-spheres",
            SettlingLaw::Dietrich1982Spheres => "dietrich-1982-spheres",
        }
    }
}

fn ferguson_church(d: f64, rg: f64, nu: f64, c1: f64, c2: f64) -> f64 {
    rg * d * d / (c1 * nu + (0.75 * c2 * rg * d.powi(3)).sqrt())
}

/// Richardson & Zaki's exponent n for a grain Reynolds number `re` = w_s0 D / ν.
pub fn richardson_zaki_exponent(re: f64) -> f64 {
    if re < 0.2 {
        4.65
    } else if re < 1.0 {
        4.35 * re.powf(-0.03)
    } else if re < 500.0 {
        4.45 * re.powf(-0.1)
    } else {
        2.39
    }
}

/// The concentration above which grains are taken as touching (random loose packing,
/// about 0.6): the hindrance stops growing there, so that the drag of a parcel inside a
/// deposit stays finite.
pub const PACKED_CONCENTRATION: f64 = 0.6;

/// A grain class beside the solid phase's main grains: its own grains for a `fraction` of
/// every block's solid particles (each particle's class is its phase flag,
/// [`crate::solver::Particles::grain_class`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GrainClass {
    pub name: String,
    /// The share of every block's solid particles in this class.
    pub fraction: f64,
    pub grains: Grains,
}

/// The grains of the solid phase, as the solver uses them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grains {
    /// Grain diameter D (m).
    pub diameter: f64,
    /// Terminal settling velocity w_s0 of one grain in still liquid (m/s).
    pub settling_velocity: f64,
    /// Richardson & Zaki's n.
    pub hindrance_exponent: f64,
}

impl Grains {
    /// The settling velocity of a suspension at concentration `c` (Richardson & Zaki):
    /// w_s0 (1 − c)^n, c capped at [`PACKED_CONCENTRATION`].
    pub fn hindered_settling_velocity(&self, c: f64) -> f64 {
        let c = c.clamp(0.0, PACKED_CONCENTRATION);
        self.settling_velocity * (1.0 - c).powf(self.hindrance_exponent)
    }

    /// The drag's relaxation time τ(c) (s) of a solid particle in liquid at concentration
    /// `c`: its slip relaxes as du/dt = (ū_l − u)/τ. In a uniform suspension whose
    /// pressure gradient carries the mixture's weight, a particle's balance gives the
    /// slip (1 − c) (1 − ρ_l/ρ_s) g τ, and zero net volume flux makes the solids' speed
    /// (1 − c) times the slip; equal to w_s0 (1 − c)^n when
    /// τ = w_s0 (1 − c)^(n−2) ρ_s / ((ρ_s − ρ_l) g). An isolated particle (c = 0) then
    /// slips at w_s0 against hydrostatic buoyancy.
    pub fn relaxation_time(&self, c: f64, density_ratio: f64, g: f64) -> f64 {
        let c = c.clamp(0.0, PACKED_CONCENTRATION);
        self.settling_velocity * (1.0 - c).powf(self.hindrance_exponent - 2.0) * density_ratio
            / ((density_ratio - 1.0) * g)
    }

    /// The grain Reynolds number w_s0 D / ν.
    pub fn reynolds(&self, nu: f64) -> f64 {
        self.settling_velocity * self.diameter / nu
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 1.65; // quartz in water
    const G: f64 = 9.81;
    const NU: f64 = 1.0e-6;

    #[test]
    fn every_law_tends_to_stokes_for_fine_grains() {
        // Ferguson & Church reduce to Stokes exactly as D → 0 (their C1 = 18): 1 % at 10 µm
        // (D* = R g D³/ν² = 0.016). Dietrich's polynomial is a fit to data from D* ≈ 0.05
        // on; at D* = 1 (D ≈ 40 µm) it is Stokes' W* = D*²/5832 to 1 %.
        let stokes = |d| SettlingLaw::Stokes.settling_velocity(d, R, G, NU);
        for law in [
            SettlingLaw::FergusonChurch2004,
            SettlingLaw::FergusonChurch2004Spheres,
        ] {
            let w = law.settling_velocity(10e-6, R, G, NU);
            assert!(
                (w / stokes(10e-6) - 1.0).abs() < 0.01,
                "{}: {w}",
                law.name()
            );
        }
        let d = (NU * NU / (R * G)).cbrt();
        let w = SettlingLaw::Dietrich1982Spheres.settling_velocity(d, R, G, NU);
        assert!(
            (w / stokes(d) - 1.0).abs() < 0.01,
            "Dietrich: {w} vs {}",
            stokes(d)
        );
    }

    /// A sphere's settling velocity by the standard drag curve in Schiller & Naumann's
    /// (1933) form C_D = 24/Re (1 + 0.15 Re^0.687), solved by bisection.
    fn schiller_naumann(d: f64) -> f64 {
        let (mut lo, mut hi) = (1e-9, 10.0);
        for _ in 0..200 {
            let w = 0.5 * (lo + hi);
            let re = w * d / NU;
            let cd = 24.0 / re * (1.0 + 0.15 * re.powf(0.687));
            if cd * w * w < 4.0 * R * G * d / 3.0 {
                lo = w;
            } else {
                hi = w;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn dietrichs_spheres_follow_the_standard_drag_curve() {
        // 10 %: Schiller & Naumann's curve is within about 5 % of the standard drag curve
        // below Re = 800 (Clift, Grace & Weber 1978), and Dietrich's fit scatters about
        // as much about the data it was fitted to. Measured: at most 9.7 % (D = 0.3 mm).
        for d in [40e-6, 100e-6, 300e-6, 1e-3, 3e-3] {
            let di = SettlingLaw::Dietrich1982Spheres.settling_velocity(d, R, G, NU);
            let sn = schiller_naumann(d);
            assert!((di / sn - 1.0).abs() < 0.10, "D = {d}: {di} vs {sn}");
        }
    }

    #[test]
    fn coarse_grains_reach_newtons_drag() {
        // As D → ∞, Ferguson & Church tend to w = (4 R g D / (3 C2))^½: a constant drag
        // coefficient C_D = C2 (their eq. 4's limit).
        let d = 0.05;
        for (law, c2) in [
            (SettlingLaw::FergusonChurch2004, 1.0),
            (SettlingLaw::FergusonChurch2004Spheres, 0.4),
        ] {
            let w = law.settling_velocity(d, R, G, NU);
            let newton = (4.0 * R * G * d / (3.0 * c2)).sqrt();
            assert!(
                (w / newton - 1.0).abs() < 0.01,
                "{}: {w} vs {newton}",
                law.name()
            );
        }
    }

    #[test]
    fn a_millimetre_quartz_sphere_settles_at_fifteen_centimetres_a_second() {
        // Dietrich (1982)'s curve for spheres at D* = 1.6e4 (D = 1 mm, quartz, 20 °C water):
        // W* ≈ 230, w ≈ 0.155 m/s; within 5 % (the read-off of his curve).
        let w = SettlingLaw::Dietrich1982Spheres.settling_velocity(1e-3, R, G, NU);
        assert!((w - 0.155).abs() < 0.05 * 0.155, "{w}");
    }

    #[test]
    fn the_laws_are_written_by_their_names() {
        for law in [
            SettlingLaw::Stokes,
            SettlingLaw::FergusonChurch2004,
            SettlingLaw::FergusonChurch2004Spheres,
            SettlingLaw::Dietrich1982Spheres,
        ] {
            let text = serde_json::to_string(&law).unwrap();
            assert_eq!(text, format!("\"{}\"", law.name()));
            assert_eq!(serde_json::from_str::<SettlingLaw>(&text).unwrap(), law);
        }
    }

    #[test]
    fn richardson_zaki_is_continuous_enough_and_bounded() {
        assert_eq!(richardson_zaki_exponent(0.01), 4.65);
        assert_eq!(richardson_zaki_exponent(1e4), 2.39);
        // Their table is piecewise: the jumps at Re = 0.2 and 1 are 0.1–0.2 in n.
        for re in [0.2, 1.0] {
            let (lo, hi) = (
                richardson_zaki_exponent(re * 0.999),
                richardson_zaki_exponent(re * 1.001),
            );
            assert!((lo - hi).abs() < 0.25, "Re = {re}: {lo} / {hi}");
        }
    }

    #[test]
    fn the_relaxation_time_gives_the_terminal_slip() {
        // An isolated parcel in hydrostatic liquid: g (1 − 1/s) τ(0) = w_s0.
        let g = Grains {
            diameter: 1e-4,
            settling_velocity: 7e-3,
            hindrance_exponent: 4.0,
        };
        let s = 2.65;
        let tau = g.relaxation_time(0.0, s, G);
        assert!((G * (1.0 - 1.0 / s) * tau - 7e-3).abs() < 1e-15);
        // In a suspension, the solids' speed (1 − c)² (1 − 1/s) g τ(c) is Richardson & Zaki's.
        let c = 0.2;
        let speed = (1.0 - c) * (1.0 - c) * (1.0 - 1.0 / s) * G * g.relaxation_time(c, s, G);
        assert!((speed - g.hindered_settling_velocity(c)).abs() < 1e-15);
    }
}
