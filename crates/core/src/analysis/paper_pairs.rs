//! A run's tracked eddies judged against the paper's pairs A/A' and B/B'.

use super::eddies::Eddy;
use super::tracker::{EddyTracker, NamedFrame};
use glam::DVec2;

/// The paper's pairs of eddies in a tracked run, as the tests and the ensembles judge them.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PaperPairs {
    /// At the frame nearest 0.3 s (within 0.01 s): A left and A′ right of the axis, turning opposite ways,
    /// each centre within 5 d0 of the other's mirror image.
    pub a_pair_at_0_3_s: bool,
    /// In some frame of 0.6–0.8 s: B and B′ inside A and A′ (A < B < axis < B′ < A′),
    /// B and B′ turning opposite ways.
    pub b_pair_0_6_to_0_8_s: bool,
}

/// Judges a run's tracked eddies against the paper's description (SPEC.md §6): `axis` is
/// the hopper's centre line, `d0` the particle size.
pub fn paper_pairs(tracker: &EddyTracker, axis: f64, d0: f64) -> PaperPairs {
    let named = tracker.named();
    fn find<'a>(f: &NamedFrame<'a>, name: &str) -> Option<&'a Eddy> {
        f.eddies.iter().find(|(n, _)| *n == name).map(|(_, e)| *e)
    }
    // The frame nearest 0.3 s, if the run has one within 0.01 s of it.
    let a_pair = super::nearest_in_time(&named, |f| f.time, 0.3)
        .filter(|f| (f.time - 0.3).abs() <= 0.01)
        .and_then(|f| {
            let (a, a2) = (find(f, "A")?, find(f, "A'")?);
            let mirror = DVec2::new(2.0 * axis - a.centre.x, a.centre.y);
            Some(
                a.rotation != a2.rotation
                    && a.centre.x < axis
                    && a2.centre.x > axis
                    && mirror.distance(a2.centre) < 5.0 * d0,
            )
        })
        .unwrap_or(false);
    let b_pair = named
        .iter()
        .filter(|f| (0.6..=0.8).contains(&f.time))
        .any(
            |f| match (find(f, "A"), find(f, "A'"), find(f, "B"), find(f, "B'")) {
                (Some(a), Some(a2), Some(b), Some(b2)) => {
                    let (xa, xa2, xb, xb2) = (a.centre.x, a2.centre.x, b.centre.x, b2.centre.x);
                    xa < xb
                        && xb < axis
                        && axis < xb2
                        && xb2 < xa2
                        && b.circulation.signum() == -b2.circulation.signum()
                }
                _ => false,
            },
        );
    PaperPairs {
        a_pair_at_0_3_s: a_pair,
        b_pair_0_6_to_0_8_s: b_pair,
    }
}
