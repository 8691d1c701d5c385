//! The linear potential theory of a box heaving in a closed tank (`linear_heave`), the
//! reference for the floating box's free heave, checked against limits it must reach.

use sediment_mps_core::linear_heave::{BoxInTank, fit_two_modes};
use std::f64::consts::PI;

mod common;

/// The floating box of `tests/bodies.rs`: 20 × 5 cm submerged, 10 kg/m, in a tank 1 m wide
/// with 30 cm of water.
fn floating_box() -> BoxInTank {
    common::floating_box_theory(0.3)
}

/// Slow heave in a closed tank: the water beside the box falls by B Z/(W − B) as the box
/// rises by Z, so the box's stiffness is ρ g B W/(W − B), not ρ g B; in the frequency
/// equation ω² (M + a) = ρ g B that is ω² a(ω) → −ρ g B²/(W − B) as ω → 0 (volume and
/// hydrostatics; source: the geometry). Within 1 % at ω = 0.1 rad/s, where the frequency's
/// own correction is of order (ω²/g) W ≈ 1e-3.
#[test]
fn slow_heave_sees_the_closed_tanks_water_fall() {
    let b = floating_box();
    let omega = 0.1;
    let got = omega * omega * b.added_mass(omega);
    let expected = -1000.0 * 9.81 * 0.2 * 0.2 / 0.8;
    eprintln!("ω² a(ω) at 0.1 rad/s: {got:.3} against {expected:.3} N/m²");
    assert!((got / expected - 1.0).abs() < 0.01);
}

/// A float too small to matter (2 cm wide, 2 mm draft, the water's mass) heaves with the
/// water surface at the tank's centre, so its natural frequencies are the tank's sloshing
/// modes that are symmetric about the centre: ω² = g k tanh(k h), k = 2πn/W (Lamb's
/// standing waves; source: the dispersion relation). The lowest two within 1 %.
#[test]
fn a_tiny_float_heaves_at_the_tanks_symmetric_sloshing_frequencies() {
    let b = BoxInTank {
        beam: 0.02,
        mass: 1000.0 * 0.02 * 0.002,
        ..floating_box()
    };
    let got = b.natural_frequencies(20.0);
    for n in 1..=2 {
        let k = 2.0 * PI * n as f64 / 1.0;
        let sloshing = (9.81 * k * (k * 0.3).tanh()).sqrt();
        let nearest = got
            .iter()
            .copied()
            .min_by(|a, b| (a - sloshing).abs().total_cmp(&(b - sloshing).abs()))
            .unwrap();
        eprintln!("mode {n}: {nearest:.4} rad/s against sloshing's {sloshing:.4}");
        assert!((nearest / sloshing - 1.0).abs() < 0.01);
    }
}

/// The modes are complete for a release: their amplitudes sum to the release height at
/// t = 0 (within 0.1 %), and doubling the eigenfunctions kept moves no frequency by more
/// than 1e-4 (relative): the expansion has converged.
#[test]
fn the_free_decay_starts_at_the_release_and_the_expansion_converges() {
    let coarse = floating_box().free_decay(0.008, 40.0);
    let fine = BoxInTank {
        terms: (80, 120),
        ..floating_box()
    }
    .natural_frequencies(14.0);
    eprintln!(
        "modes {:?}, amplitudes {:?} m; at t = 0: {:.6} m",
        coarse.frequencies,
        coarse.amplitudes,
        coarse.heave(0.0)
    );
    assert!((coarse.heave(0.0) / 0.008 - 1.0).abs() < 1e-3);
    assert!(coarse.frequencies.len() >= 3);
    assert_eq!(fine.len(), 3);
    for (a, b) in coarse.frequencies.iter().zip(&fine) {
        assert!((a / b - 1.0).abs() < 1e-4, "{a} against {b}");
    }
}

/// The fit finds two cosines it is given: frequencies 6.0 and 9.0 rad/s, amplitudes
/// 3 and −1 mm about a level of 0.5 mm, sampled every 5 ms over 1.25 s, from guesses 10 %
/// off: to the grid's 0.25 % resolution.
#[test]
fn the_two_mode_fit_recovers_two_cosines() {
    let samples: Vec<(f64, f64)> = (1..=250)
        .map(|i| {
            let t = 0.005 * i as f64;
            (t, 3e-3 * (6.0 * t).cos() - 1e-3 * (9.0 * t).cos() + 5e-4)
        })
        .collect();
    let fit = fit_two_modes(&samples, [6.6, 8.1], 0.3);
    eprintln!("{fit:?}");
    assert!((fit.frequencies[0] / 6.0 - 1.0).abs() < 0.0025);
    assert!((fit.frequencies[1] / 9.0 - 1.0).abs() < 0.0025);
    assert!((fit.equilibrium - 5e-4).abs() < 1e-4);
}
