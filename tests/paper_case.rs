//! The paper's case (Gotoh & Fredsøe 2000, SPEC.md §5–6) to t = 1.0 s.

mod common;

use common::{builtin, run};
use sediment_mps::solver::Kind;
use sediment_mps::stream::{Frame, Outcome};

const HOPPER_X: f64 = 0.77;
const D0: f64 = 0.01;

fn solids(f: &Frame) -> Vec<glam::DVec2> {
    (0..f.pos.len())
        .filter(|&i| f.kind[i] == Kind::Solid)
        .map(|i| f.pos[i])
        .collect()
}

#[test]
fn the_paper_case_runs_to_one_second_and_matches_the_paper() {
    let r = run(
        builtin("gotoh-fredsoe-2000"),
        "gotoh-fredsoe-2000",
        Some(1.0),
        2,
    );
    assert_eq!(
        r.end.outcome,
        Outcome::Completed,
        "the run must reach t = 1.0 s"
    );
    assert!(r.end.time >= 1.0 - 1e-9);
    // Counts within 5 % of the paper's 3200 liquid and 480 solid, conserved exactly.
    let first = &r.frames[0];
    let liquid = first.kind.iter().filter(|&&k| k == Kind::Liquid).count();
    assert!(
        (liquid as f64 - 3200.0).abs() <= 0.05 * 3200.0,
        "{liquid} liquid"
    );
    assert_eq!(solids(first).len(), 480);
    for f in &r.frames {
        assert_eq!(
            f.kind.iter().filter(|&&k| k == Kind::Liquid).count(),
            liquid
        );
        assert_eq!(solids(f).len(), 480);
    }

    // "At t = 0.3 s the sediment reaches the bottom": the first frame in which five solid
    // particles lie within 1.5 d0 of the bottom comes between 0.2 and 0.4 s (the paper's
    // snapshots are 0.1 s apart and it says "about").
    let arrival = r
        .frames
        .iter()
        .find(|f| solids(f).iter().filter(|p| p.y < 1.5 * D0).count() >= 5)
        .map(|f| f.time)
        .expect("the sediment reaches the bottom");
    eprintln!("sediment reaches the bottom at t = {arrival:.3} s");
    assert!(
        (0.2..=0.4).contains(&arrival),
        "the sediment reaches the bottom at t = {arrival:.3} s"
    );

    // Left–right symmetry about the hopper at t = 0.3 s. The mixture's random sites are
    // not symmetric themselves, so the tolerance is that of the random start: the solid
    // centroid within 2 d0 of the hopper's axis, the halves' counts within 15 %, and their
    // mean distances from the axis within 15 % of each other.
    let f = r
        .frames
        .iter()
        .min_by(|a, b| (a.time - 0.3).abs().total_cmp(&(b.time - 0.3).abs()))
        .unwrap();
    let s = solids(f);
    let cx = s.iter().map(|p| p.x).sum::<f64>() / s.len() as f64;
    assert!(
        (cx - HOPPER_X).abs() < 2.0 * D0,
        "t = {:.2}: solid centroid at x = {cx:.4} m",
        f.time
    );
    let left: Vec<f64> = s
        .iter()
        .filter(|p| p.x < HOPPER_X)
        .map(|p| HOPPER_X - p.x)
        .collect();
    let right: Vec<f64> = s
        .iter()
        .filter(|p| p.x >= HOPPER_X)
        .map(|p| p.x - HOPPER_X)
        .collect();
    let (nl, nr) = (left.len() as f64, right.len() as f64);
    assert!(
        (nl - nr).abs() / (0.5 * (nl + nr)) < 0.15,
        "left {nl} vs right {nr} solid particles"
    );
    let (ml, mr) = (
        left.iter().sum::<f64>() / nl,
        right.iter().sum::<f64>() / nr,
    );
    assert!(
        (ml - mr).abs() / (0.5 * (ml + mr)) < 0.15,
        "mean distance left {ml:.4} vs right {mr:.4} m"
    );

    // No particle left the tank: all inside its walls at every frame.
    for f in &r.frames {
        for (i, p) in f.pos.iter().enumerate() {
            if f.kind[i] != Kind::Wall {
                assert!(
                    p.x >= 0.0 && p.x <= 1.54 && p.y >= 0.0,
                    "t = {}: particle {i} at {p}",
                    f.time
                );
            }
        }
    }
}
