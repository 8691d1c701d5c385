//! Ensembles of dumps: `--seed` reseeds the random placement of the sediment, and
//! `summary.json` says per probe when the sediment arrived and how high it peaked.

mod common;

use common::builtin;
use sediment_mps::analysis::{ProbeRecords, SEDIMENT_ARRIVAL_CONCENTRATION};
use sediment_mps::headless::{self, RunOptions};
use sediment_mps::scenario::Scenario;
use sediment_mps::solver::Kind;
use sediment_mps::stream::{Outcome, ProbeSample};

fn layout(text: &str) -> (Vec<(u64, u64)>, Vec<Kind>) {
    let s = Scenario::from_toml(text, "test").unwrap().setup().state;
    let p = &s.particles;
    (
        p.pos
            .iter()
            .map(|v| (v.x.to_bits(), v.y.to_bits()))
            .collect(),
        p.kind.clone(),
    )
}

fn count(kinds: &[Kind], k: Kind) -> usize {
    kinds.iter().filter(|&&x| x == k).count()
}

#[test]
fn a_new_seed_moves_the_solid_sites_and_keeps_every_count_and_comment() {
    let text = builtin("gotoh-fredsoe-2000");
    let (pos0, kind0) = layout(text);
    let seven = Scenario::reseed_text(text, "paper", 7).unwrap();
    let (pos7, kind7) = layout(&seven);
    // The same lattice sites, other sites solid.
    assert_eq!(pos0, pos7);
    assert_ne!(
        kind0, kind7,
        "seed 7 placed the solid particles as seed 2000 did"
    );
    for k in [Kind::Liquid, Kind::Solid, Kind::Wall] {
        assert_eq!(count(&kind0, k), count(&kind7, k), "{k:?} count changed");
    }
    // Reproducible, and the file stays the documented file with only the seed changed.
    assert_eq!(seven, Scenario::reseed_text(text, "paper", 7).unwrap());
    assert!(seven.contains("seed = 7"));
    assert!(!seven.contains("seed = 2000"));
    let comments = |t: &str| {
        t.lines()
            .filter(|l| l.trim_start().starts_with('#'))
            .count()
    };
    assert_eq!(comments(text), comments(&seven));
    assert_eq!(text.lines().count(), seven.lines().count());
}

#[test]
fn two_mixture_blocks_get_different_seeds() {
    let text = r#"
name = "two dumps"
[physics]
d0 = 0.01
[tank]
width = 0.4
height = 0.3
[[blocks]]
phase = "mixture"
solid_fraction = 0.5
x = [0.0, 0.1]
y = [0.0, 0.1]
[[blocks]]
phase = "liquid"
x = [0.1, 0.3]
y = [0.0, 0.1]
[[blocks]]
phase = "mixture"
solid_fraction = 0.5
x = [0.3, 0.4]
y = [0.0, 0.1]
"#;
    let out = Scenario::reseed_text(text, "two.toml", 11).unwrap();
    let s = Scenario::from_toml(&out, "two.toml").unwrap();
    let seeds: Vec<Option<u64>> = s.blocks.iter().map(|b| b.seed).collect();
    assert_eq!(seeds, [Some(11), None, Some(12)]);
}

#[test]
fn blocks_written_as_an_inline_array_are_reseeded_too() {
    let text = r#"
name = "inline blocks"
blocks = [
  { phase = "liquid", x = [0.0, 0.2], y = [0.0, 0.1] },
  { phase = "mixture", solid_fraction = 0.5, seed = 1, x = [0.2, 0.3], y = [0.0, 0.1] },
]
[physics]
d0 = 0.01
[tank]
width = 0.3
height = 0.3
"#;
    let out = Scenario::reseed_text(text, "inline.toml", 4).unwrap();
    let s = Scenario::from_toml(&out, "inline.toml").unwrap();
    let seeds: Vec<Option<u64>> = s.blocks.iter().map(|b| b.seed).collect();
    assert_eq!(seeds, [None, Some(4)]);
}

#[test]
fn reseeding_a_scenario_without_sediment_is_a_clear_error() {
    let e = Scenario::reseed_text(builtin("hydrostatic"), "hydrostatic.toml", 3)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("hydrostatic.toml") && e.contains("`blocks`") && e.contains("no mixture block"),
        "{e}"
    );
    let e = Scenario::reseed_text("name = \n", "broken.toml", 3)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("broken.toml:") && e.contains("line 1"), "{e}");
}

#[test]
fn probe_records_take_the_first_time_at_the_threshold_and_the_first_peak() {
    let sample = |c: f64| {
        vec![ProbeSample {
            name: "A".into(),
            x: 0.77,
            y: 0.02,
            concentration: c,
        }]
    };
    let mut r = ProbeRecords::default();
    let series = [
        0.0,
        0.02,
        SEDIMENT_ARRIVAL_CONCENTRATION,
        0.4,
        0.1,
        0.4,
        0.3,
    ];
    for (k, c) in series.iter().enumerate() {
        r.observe(0.1 * k as f64, &sample(*c));
    }
    let a = &r.records()[0];
    assert_eq!(a.arrival_s, Some(0.1 * 2.0));
    assert_eq!((a.peak, a.peak_time_s), (0.4, 0.1 * 3.0));
    assert_eq!(r.arrival("A"), Some(0.2));
    assert_eq!(r.arrival("Z"), None);
    let mut never = ProbeRecords::default();
    never.observe(0.0, &sample(0.0));
    never.observe(0.1, &sample(0.049));
    assert_eq!(never.records()[0].arrival_s, None);
}

/// A reseeded run writes the reseeded file beside its outputs: that copy alone repeats the
/// run's initial state, and the summary names the seed and has the probe records.
#[test]
fn a_seeded_run_writes_a_scenario_copy_that_repeats_it() {
    let dir = std::env::temp_dir().join(format!("sediment-mps-seed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let report = headless::run(&RunOptions {
        scenario: "gotoh-fredsoe-2000".into(),
        seed: Some(5),
        until: Some(0.005),
        out: dir.clone(),
        threads: Some(2),
        ..Default::default()
    })
    .unwrap();
    assert_eq!(*report.outcome(), Outcome::Completed);
    let copy = std::fs::read_to_string(dir.join("scenario.toml")).unwrap();
    let expected = Scenario::reseed_text(builtin("gotoh-fredsoe-2000"), "paper", 5).unwrap();
    assert_eq!(copy, expected);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary["scenario_file"]
            .as_str()
            .unwrap()
            .ends_with("with --seed 5"),
        "{}",
        summary["scenario_file"]
    );
    let probes = summary["probes"].as_array().unwrap();
    let names: Vec<&str> = probes.iter().map(|p| p["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["A", "B", "C"]);
    // 5 ms after the opening no sediment is near the bottom.
    assert!(probes.iter().all(|p| p["arrival_s"].is_null()));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The window reseeds the parsed scenario (`view --seed`); it must place the solid
/// particles exactly as a run of the reseeded file does.
#[test]
fn reseeding_the_parsed_scenario_equals_reseeding_its_file() {
    let text = builtin("gotoh-fredsoe-2000");
    let from_text = layout(&Scenario::reseed_text(text, "paper", 9).unwrap());
    let parsed = Scenario::from_toml(text, "paper").unwrap();
    let s = parsed.with_seed(9, "paper").unwrap().setup().state;
    let p = &s.particles;
    let from_struct = (
        p.pos
            .iter()
            .map(|v| (v.x.to_bits(), v.y.to_bits()))
            .collect::<Vec<_>>(),
        p.kind.clone(),
    );
    assert!(
        from_text == from_struct,
        "--seed 9 differs between the file and the window"
    );
    let hydro = Scenario::from_toml(builtin("hydrostatic"), "hydrostatic.toml").unwrap();
    let e = hydro
        .with_seed(9, "hydrostatic.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("no mixture block"), "{e}");
}
