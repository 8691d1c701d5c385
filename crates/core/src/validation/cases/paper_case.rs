//! The paper's case: `gotoh-fredsoe-2000.toml`, fine sediment dumped from a hopper at the
//! centre of the water surface of a tank 1.54 m wide with water 17 cm deep (d0 = 1 cm),
//! against what the paper's text says of it (SPEC.md §5–6, `assets/reference/
//! gotoh-fredsoe-2000.csv`): its particle counts, the sediment reaching the bottom at
//! about 0.3 s, a left–right symmetric dump, and at 0.3 s the eddy pair A/A′ of opposite
//! senses left and right of the hopper (the figures' eddy tracker,
//! [`crate::analysis::EddyTracker`]). The full run goes on to 1 s and reports whether the
//! second pair B/B′ forms inside A/A′ between 0.6 and 0.8 s ([`paper_pairs`]).

use crate::analysis::{EddySettings, EddyTracker, NamedFrame, nearest_in_time, paper_pairs};
use crate::solver::Kind;
use crate::stream::Frame;
use crate::validation::{
    Case, CaseOutput, Criterion, Line, Options, Plot, Reference, Style, Tolerance, completed,
    reference,
};
use glam::DVec2;

pub const CASE: Case = Case {
    id: "paper-case",
    title: "The paper's case: bed contact, symmetry, A/A′",
    scenario: "gotoh-fredsoe-2000",
    run,
};

/// The liquid particles, against the paper's "about 3200".
pub const LIQUID_COUNT: Criterion = Criterion {
    quantity: "liquid particles",
    unit: "",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: "SPEC.md §5: both counts within 5 % of the paper's",
    known_gap: None,
};

/// The solid particles, against the paper's "about 480".
pub const SOLID_COUNT: Criterion = Criterion {
    quantity: "solid particles",
    unit: "",
    tolerance: Tolerance::Relative(0.05),
    tolerance_source: "SPEC.md §5: both counts within 5 % of the paper's",
    known_gap: None,
};

/// The first frame with five solid particles within 1.5 d0 of the bottom.
pub const BED_CONTACT: Criterion = Criterion {
    quantity: "sediment reaches the bottom (first frame with 5 solid particles within 1.5 d0 of it)",
    unit: "s",
    tolerance: Tolerance::Absolute(0.1),
    tolerance_source: "the paper says \"about\" 0.3 s and its snapshots are 0.1 s apart; the same in the quick run (it runs to 0.4 s)",
    known_gap: None,
};

/// The solids' centroid from the hopper's axis at 0.3 s.
pub const CENTROID: Criterion = Criterion {
    quantity: "solids' centroid from the hopper's axis at 0.3 s",
    unit: "d0",
    tolerance: Tolerance::AtMost(2.0),
    tolerance_source: "the paper's dump is symmetric; the mixture's random sites are not, so the tolerance of the random start (2 d0)",
    known_gap: None,
};

/// The halves' solid counts at 0.3 s.
pub const HALVES_COUNT: Criterion = Criterion {
    quantity: "difference of the solid counts left and right of the axis at 0.3 s, of their mean",
    unit: "%",
    tolerance: Tolerance::AtMost(15.0),
    tolerance_source: "symmetry to the random start's tolerance (15 %)",
    known_gap: None,
};

/// The halves' mean distances from the axis at 0.3 s.
pub const HALVES_DISTANCE: Criterion = Criterion {
    quantity: "difference of the halves' mean distances from the axis at 0.3 s, of their mean",
    unit: "%",
    tolerance: Tolerance::AtMost(15.0),
    tolerance_source: "symmetry to the random start's tolerance (15 %)",
    known_gap: None,
};

/// A left of the axis and A′ right of it, turning opposite ways, at 0.3 s.
pub const A_PAIR: Criterion = Criterion {
    quantity: "eddies A (left) and A′ (right) at 0.3 s, turning opposite ways (1 = yes)",
    unit: "",
    tolerance: Tolerance::AtLeast(1.0),
    tolerance_source: "the paper: a pair of eddies left and right of the hopper at 0.3 s (a pair turns opposite ways)",
    known_gap: None,
};

/// A′ from A's mirror image about the axis, at 0.3 s.
pub const A_MIRROR: Criterion = Criterion {
    quantity: "A′ from the mirror image of A about the axis at 0.3 s",
    unit: "d0",
    tolerance: Tolerance::AtMost(5.0),
    tolerance_source: "the paper's pair is mirror-symmetric; the random mixture is not itself, so 5 d0",
    known_gap: None,
};

/// B/B′ inside A/A′ in some frame of 0.6–0.8 s (full run only).
pub const B_PAIR: Criterion = Criterion {
    quantity: "a second pair B/B′ inside A/A′ in some frame of 0.6–0.8 s (1 = yes)",
    unit: "",
    tolerance: Tolerance::Reported,
    tolerance_source: "reported, not judged: the tracker finds B/B′ in 14 of 16 equally likely dumps (README, `ensemble`), so one dump without it is no regression",
    known_gap: None,
};

fn solids(f: &Frame) -> impl Iterator<Item = DVec2> + '_ {
    (0..f.pos.len())
        .filter(|&i| f.kind[i] == Kind::Solid)
        .map(|i| f.pos[i])
}

fn eddy<'a>(f: &NamedFrame<'a>, name: &str) -> Option<&'a crate::analysis::Eddy> {
    f.eddies.iter().find(|(n, _)| *n == name).map(|(_, e)| *e)
}

// Over 100 lines: the case reads top to bottom as its measurement: run, each reading of the paper's text, plot, notes; each piece is used once.
fn run(opts: &Options) -> anyhow::Result<CaseOutput> {
    let paper = reference::table("gotoh-fredsoe-2000")?;
    let cite = paper.source();
    let mut sc = opts.scenario(CASE.scenario)?;
    sc.time.end = opts.pick(0.4, 1.0);
    let d0 = sc.physics.d0;
    let (width, height) = (sc.tank.width, sc.tank.height);
    let axis = 0.5 * width;
    let run = crate::simulation::Simulation::new(sc.setup()).run_collecting(opts.threads);
    completed(&run, CASE.scenario)?;
    let frames = &run.frames;
    let first = &frames[0];
    let liquid = first.kind.iter().filter(|&&k| k == Kind::Liquid).count();
    let solid = solids(first).count();

    // The bed contact, and the solids near the bed over time for the plot.
    let near_bed: Vec<(f64, f64)> = frames
        .iter()
        .map(|f| (f.time, solids(f).filter(|p| p.y < 1.5 * d0).count() as f64))
        .collect();
    let contact = near_bed
        .iter()
        .find(|p| p.1 >= 5.0)
        .map_or(f64::NAN, |p| p.0);

    // Symmetry at the frame nearest 0.3 s.
    let t_a = paper.value("eddy_pair_a_s")?;
    let f = nearest_in_time(frames, |f| f.time, t_a).unwrap();
    let s: Vec<DVec2> = solids(f).collect();
    let cx = s.iter().map(|p| p.x).sum::<f64>() / s.len() as f64;
    let left: Vec<f64> = s
        .iter()
        .filter(|p| p.x < axis)
        .map(|p| axis - p.x)
        .collect();
    let right: Vec<f64> = s
        .iter()
        .filter(|p| p.x >= axis)
        .map(|p| p.x - axis)
        .collect();
    let (nl, nr) = (left.len() as f64, right.len() as f64);
    let (ml, mr) = (
        left.iter().sum::<f64>() / nl,
        right.iter().sum::<f64>() / nr,
    );
    let count_asym = (nl - nr).abs() / (0.5 * (nl + nr));
    let distance_asym = (ml - mr).abs() / (0.5 * (ml + mr));

    // The eddies: the figures' tracker over every frame.
    let settings = EddySettings::for_d0(d0, axis);
    let mut tracker = EddyTracker::new(settings.tracking);
    for f in frames {
        tracker.push(f.time, settings.detect(f, DVec2::new(width, height)));
    }
    let named = tracker.named();
    let nf = nearest_in_time(&named, |f| f.time, t_a).unwrap();
    let (a, a2) = (eddy(nf, "A"), eddy(nf, "A'"));
    let (pair, mirror) = match (a, a2) {
        (Some(a), Some(a2)) => {
            let ok = a.rotation != a2.rotation && a.centre.x < axis && a2.centre.x > axis;
            let m = DVec2::new(2.0 * axis - a.centre.x, a.centre.y);
            (f64::from(u8::from(ok)), m.distance(a2.centre) / d0)
        }
        _ => (0.0, f64::NAN),
    };
    let eddies_note = match (a, a2) {
        (Some(a), Some(a2)) => format!(
            "at t = {:.2} s: A at ({:.3}, {:.3}) m, {:?}, Γ = {:+.3} m²/s; A′ at ({:.3}, {:.3}) m, {:?}, Γ = {:+.3} m²/s",
            nf.time,
            a.centre.x,
            a.centre.y,
            a.rotation,
            a.circulation,
            a2.centre.x,
            a2.centre.y,
            a2.rotation,
            a2.circulation
        ),
        _ => format!(
            "at t = {:.2} s the tracker names {}",
            nf.time,
            nf.eddies
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };

    let at = |name: &str| paper.value(name).map(|v| Reference::new(v, cite.clone()));
    let symmetric = |what: &str| Reference::new(0.0, format!("{what}; {cite}"));
    let mut readings = vec![
        LIQUID_COUNT.check(at("liquid_particles")?, liquid as f64),
        SOLID_COUNT.check(at("solid_particles")?, solid as f64),
        BED_CONTACT.check(at("bed_contact_s")?, contact),
        CENTROID.check(symmetric("a symmetric dump"), (cx - axis).abs() / d0),
        HALVES_COUNT.check(symmetric("a symmetric dump"), 100.0 * count_asym),
        HALVES_DISTANCE.check(symmetric("a symmetric dump"), 100.0 * distance_asym),
        A_PAIR.check(Reference::new(1.0, cite.clone()), pair),
        A_MIRROR.check(symmetric("a mirror-symmetric pair"), mirror),
    ];
    let mut notes = vec![
        format!(
            "d0 = {d0} m, {liquid} liquid and {solid} solid particles (the mixture's seed as shipped), run to {} s",
            sc.time.end
        ),
        format!(
            "at t = {:.2} s: solid centroid x = {cx:.4} m (axis {axis} m), {nl} left and {nr} right of the axis, mean distances {ml:.4} and {mr:.4} m",
            f.time
        ),
        eddies_note,
    ];
    if opts.mode == crate::validation::Mode::Full {
        let b = paper_pairs(&tracker, axis, d0).b_pair_0_6_to_0_8_s;
        let t_b = paper.value("eddy_pair_b_s")?;
        let r = Reference::new(1.0, format!("B/B′ inside A/A′ at {t_b} s; {cite}"));
        readings.push(B_PAIR.check(r, f64::from(u8::from(b))));
        notes.push(
            "B/B′ is the tracker's second named pair inside A/A′ (A < B < axis < B′ < A′, turning opposite ways); the tracker finds it in 14 of 16 equally likely dumps, weak and near the axis in some (README)".into(),
        );
    }
    Ok(CaseOutput {
        readings,
        plot: Some(Plot {
            title: "The paper's case: sediment at the bed".into(),
            x_label: "time t (s)".into(),
            y_label: "solid particles within 1.5 d0 of the bottom".into(),
            lines: vec![
                Line::new("model", Style::Model, near_bed),
                Line::new(
                    "the paper: the sediment reaches the bottom",
                    Style::Reference,
                    vec![(paper.value("bed_contact_s")?, 5.0)],
                ),
            ],
        }),
        notes,
    })
}
