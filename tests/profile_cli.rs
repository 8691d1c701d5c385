//! `sediment-mps profile`: the stage table and its JSON, and clear errors for bad options.

use std::ffi::OsStr;
use std::process::{Command, Output};

/// `sediment-mps ARGS`, its output collected.
fn sediment_mps<I: IntoIterator<Item = S>, S: AsRef<OsStr>>(args: I) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(args)
        .output()
        .unwrap()
}

/// `out` succeeded (its standard error shown if not).
fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn profile_prints_every_stage_and_writes_json_that_adds_up() {
    let json =
        std::env::temp_dir().join(format!("sediment-mps-profile-{}.json", std::process::id()));
    let mut args: Vec<std::ffi::OsString> = [
        "profile",
        "hydrostatic",
        "--steps",
        "3",
        "--threads",
        "1",
        "--json",
    ]
    .map(Into::into)
    .to_vec();
    args.push(json.clone().into());
    let out = sediment_mps(&args);
    assert_success(&out);
    let table = String::from_utf8(out.stdout).unwrap();
    for stage in [
        "neighbours",
        "explicit_step",
        "ppe_assembly",
        "ppe_preconditioner",
        "ppe_solve",
        "correction",
        "interphase_drag",
    ] {
        assert!(table.contains(stage), "{stage} missing from\n{table}");
    }
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let _ = std::fs::remove_file(&json);
    assert_eq!(report["steps"], 3);
    assert_eq!(report["threads"], 1);
    // The scenario's particles (hydrostatic.toml: a column with its walls), all of them.
    let particles = report["particles"].as_f64().unwrap();
    assert!(particles > 500.0, "{particles}");
    let stages = report["stages"].as_array().unwrap();
    assert_eq!(stages.len(), 7);
    // The stages make up the step: their µs per particle-step and shares sum to the whole
    // (to rounding).
    let us: f64 = stages
        .iter()
        .map(|s| s["us_per_particle_step"].as_f64().unwrap())
        .sum();
    let whole = report["us_per_particle_step"].as_f64().unwrap();
    assert!(
        whole > 0.0 && (us - whole).abs() <= 1e-9 * whole,
        "{us} against {whole}"
    );
    let share: f64 = stages.iter().map(|s| s["share"].as_f64().unwrap()).sum();
    assert!((share - 1.0).abs() < 1e-9, "{share}");
    let ms = report["ms_per_step"].as_f64().unwrap();
    assert!((ms * 1e3 / particles - whole).abs() <= 1e-9 * whole);
}

/// The measuring options: arrays shuffled, and the reordering off or every step.
#[test]
fn profile_times_a_shuffled_order_with_and_without_reordering() {
    for every in ["0", "1"] {
        let out = sediment_mps([
            "profile",
            "hydrostatic",
            "--steps",
            "2",
            "--shuffle",
            "--reorder-every",
            every,
        ]);
        assert_success(&out);
        assert!(String::from_utf8_lossy(&out.stdout).contains("µs per particle-step"));
    }
}

#[test]
fn profile_refuses_bad_options_with_a_message() {
    for (args, says) in [
        (vec!["profile", "hydrostatic", "--steps", "0"], "--steps"),
        (vec!["profile", "hydrostatic", "--from=-1"], "--from"),
        (vec!["profile", "no-such-case.toml"], "no-such-case.toml"),
        (vec!["profile", "hydrostatic", "--scheme", "nope"], "nope"),
    ] {
        let out = sediment_mps(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}
