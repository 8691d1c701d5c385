//! The solid phase with grains (`[sediment]`): the interphase drag keeps a suspension's
//! parcels at their grains' settling speed instead of the parcels' own, the same bits on
//! one and two threads, and a scenario without grains untouched by it.

mod common;

use common::{builtin, run};
use sediment_mps_core::solver::Kind;
use sediment_mps_core::stream::{Frame, Outcome};

/// The solids' median height.
fn median(f: &Frame) -> f64 {
    let mut y: Vec<f64> = (0..f.pos.len())
        .filter(|&i| f.kind[i] == Kind::Solid)
        .map(|i| f.pos[i].y)
        .collect();
    y.sort_by(f64::total_cmp);
    y[y.len() / 2]
}

/// The settling column at c = 0.15 (`settling-column.toml`, d0 = 1 cm) to 1.5 s, with its
/// grains and without them: the median's mean descent speed over its first second.
fn descent(with_grains: bool) -> f64 {
    let text = builtin("settling-column");
    let text = if with_grains {
        text.to_string()
    } else {
        let a = text.find("\n[sediment]\n").unwrap();
        let b = text.find("\n[time]\n").unwrap();
        format!("{}{}", &text[..a], &text[b..])
    };
    let r = run(&text, "settling column", Some(1.0), 2);
    assert_eq!(r.end.outcome, Outcome::Completed, "{:?}", r.end);
    let at = |t: f64| {
        r.frames
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
            .unwrap()
    };
    (median(at(0.0)) - median(at(1.0))) / 1.0
}

/// Richardson & Zaki's speed for the column's grains at c = 0.15 is 12.5 mm/s (w_s0 =
/// 23.2 mm/s by Ferguson & Church, n = 3.82). With the drag the median descends within
/// [0.5, 4] times it over the first second: a regression bound on a known gap (measured
/// 2.8 here, the start-up's convection included; the validation case `settling-column`
/// measures 1.2–2.4 times from 0.5 to 3 s at c = 0.05–0.3, docs/grains.md). Without it
/// the parcels sink through the water on their own, at over five times it (measured 10).
#[test]
fn grains_hold_a_suspension_to_their_settling_speed() {
    let rz = 0.0232 * 0.85f64.powf(3.816);
    let with = descent(true);
    let without = descent(false);
    eprintln!("median descent: {with:.4} m/s with grains, {without:.4} without; R&Z {rz:.4}");
    assert!(
        (0.5 * rz..4.0 * rz).contains(&with),
        "with grains {with} m/s against Richardson & Zaki's {rz}"
    );
    assert!(without > 5.0 * rz, "without grains {without} m/s");
}

/// The drag's solve is deterministic: the same bits on one and two threads.
#[test]
fn a_run_with_grains_has_the_same_bits_on_one_and_two_threads() {
    let text = builtin("settling-column");
    let a = run(text, "settling column", Some(0.05), 1);
    let b = run(text, "settling column", Some(0.05), 2);
    let (fa, fb) = (a.frames.last().unwrap(), b.frames.last().unwrap());
    assert!(fa.step > 10);
    assert_eq!(fa.pos, fb.pos);
    assert_eq!(fa.vel, fb.vel);
}

/// `gotoh-fredsoe-2000-grains.toml` is the paper's file word for word with a `[sediment]`
/// section after it: the same model and layout, only the grains added.
#[test]
fn the_paper_case_with_grains_is_the_papers_file_and_its_grains() {
    let paper = builtin("gotoh-fredsoe-2000");
    let grains = builtin("gotoh-fredsoe-2000-grains");
    let at = grains.find(paper).expect("the paper's file, word for word");
    let tail = &grains[at + paper.len()..];
    assert!(tail.trim_start().starts_with("[sediment]"), "{tail}");
    assert_eq!(
        tail.matches('[').count(),
        1,
        "only [sediment] after it: {tail}"
    );
    let p = sediment_mps_core::Scenario::from_toml(paper, "paper").unwrap();
    let g = sediment_mps_core::Scenario::from_toml(grains, "grains").unwrap();
    let (pp, mut gp) = (p.setup().params, g.setup().params);
    let w = gp.grains.take().expect("grains");
    assert_eq!(pp, gp);
    // Ferguson & Church's natural 0.1 mm quartz grain in 20 °C water.
    assert!((w.settling_velocity - 7.54e-3).abs() < 0.01e-3, "{w:?}");
}
