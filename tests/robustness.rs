//! Blow-ups stop with a clear message and keep what was written. (Bit identity across
//! thread counts is the core's: `crates/core/tests/determinism.rs`.)

mod common;

use common::builtin;
use sediment_mps::headless::{self, RunOptions};
use sediment_mps::stream::Outcome;

/// The hydrostatic column with steps 5 times the 1 ms cap and no CFL limit diverges
/// (after about 70 steps here).
fn diverging() -> String {
    builtin("hydrostatic").replace(
        "[time]\nend = 3.0",
        "[time]\nend = 3.0\nmax_dt = 0.005\ncourant = 100.0",
    )
}

#[test]
fn a_diverging_run_stops_with_step_time_and_cause_and_keeps_its_outputs() {
    let text = diverging();
    assert!(text.contains("max_dt = 0.005"));
    let dir = std::env::temp_dir().join(format!("sediment-mps-blowup-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("diverging.toml");
    std::fs::write(&file, &text).unwrap();
    let out = dir.join("out");
    let report = headless::run(&RunOptions {
        scenario: file.to_str().unwrap().into(),
        until: None,
        out: out.clone(),
        threads: Some(2),
        ..Default::default()
    })
    .unwrap();
    let Outcome::Failed { step, time, error } = report.outcome() else {
        panic!("expected a failure, got {:?}", report.outcome())
    };
    assert!(
        *time < 3.0 && *step > 10,
        "it should run a while before it diverges"
    );
    assert!(
        error.contains(&format!("step {step}")) && error.contains("t = "),
        "{error}"
    );
    assert!(
        [
            "left the domain",
            "not finite",
            "exceeds the limit",
            "did not converge",
            "broke down"
        ]
        .iter()
        .any(|c| error.contains(c)),
        "no cause in {error}"
    );
    let msg = headless::outcome_result(report.outcome(), &out)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("last_good_state.csv"), "{msg}");
    // What was written stays readable: every step up to the failure, the summary, the state.
    let steps = std::fs::read_to_string(out.join("steps.csv")).unwrap();
    assert_eq!(
        steps.lines().count() as u64,
        1 + step,
        "one line per completed step"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["status"], "failed");
    assert_eq!(summary["error"].as_str().unwrap(), error);
    let state = std::fs::read_to_string(out.join("last_good_state.csv")).unwrap();
    assert_eq!(
        state.lines().count(),
        2 + 600 + 392,
        "header lines and every particle"
    );
    assert!(!state.contains("NaN"));
    assert!(
        std::fs::read_to_string(out.join("probes.csv"))
            .unwrap()
            .lines()
            .count()
            >= 2
    );
}
