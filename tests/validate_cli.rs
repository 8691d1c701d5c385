//! `sediment-mps validate --quick` end to end: every benchmark case runs, none fails (a
//! known gap of the model is reported as such), none ranks below its verdict in the
//! committed quick report (`captures/validation-quick/`), and the folder holds validation.json,
//! report.md and one plot per case. The cases' criteria are the core's
//! (`sediment_mps_core::validation::cases`): this test asks their verdict, it has no
//! tolerance of its own.

use sediment_mps_core::validation;
use std::process::Command;

fn temp(name: &str) -> std::path::PathBuf {
    let out = std::env::temp_dir().join(format!("sediment-mps-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    out
}

#[test]
fn validate_quick_runs_every_case_and_none_fails() {
    let out = temp("validate");
    let run = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["validate", "--quick", "--jobs", "2", "--quiet", "--out"])
        .arg(&out)
        // Any case or reading below its verdict in the committed quick report fails.
        .arg("--baseline")
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/captures/validation-quick/validation.json"
        ))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    let report = std::fs::read_to_string(out.join("report.md")).unwrap_or_default();
    assert!(run.status.success(), "{stderr}\n{report}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("validation.json")).unwrap())
            .unwrap();
    assert_eq!(json["mode"], "quick");
    assert_eq!(json["failures"], 0);
    let cases = json["cases"].as_array().unwrap();
    let ids: Vec<&str> = cases.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(ids, validation::case_ids(), "every case, in order");
    for c in cases {
        let id = c["id"].as_str().unwrap();
        let status = c["status"].as_str().unwrap();
        assert!(
            ["pass", "known-gap"].contains(&status),
            "{id}: {status}\n{report}"
        );
        let readings = c["readings"].as_array().unwrap();
        assert!(!readings.is_empty(), "{id} reads nothing");
        for r in readings {
            // Every reading states its reference, tolerance and their sources.
            for key in [
                "quantity",
                "reference_source",
                "tolerance_text",
                "tolerance_source",
            ] {
                assert!(
                    !r[key].as_str().unwrap_or("").is_empty(),
                    "{id}: a reading without {key}"
                );
            }
            assert!(
                r["measured"].is_number(),
                "{id}: {} not measured",
                r["quantity"]
            );
        }
        let png = image::open(out.join(format!("{id}.png")))
            .unwrap_or_else(|e| panic!("{id}.png: {e}"))
            .to_rgb8();
        // A plot, not a blank: more than a few thousand non-white pixels.
        let drawn = png.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(drawn > 5_000, "{id}.png has only {drawn} drawn pixels");
        assert!(
            report.contains(&format!("## {id}:")),
            "{id} missing from report.md"
        );
    }
    assert!(report.contains("| case | quantity | reference | tolerance | measured | status |"));
}

/// Bad options are errors that name the option and what is allowed, before anything runs.
#[test]
fn validate_refuses_an_unknown_scheme_field_or_case() {
    for (args, expect) in [
        (vec!["--scheme", "nope"], "gotoh-fredsoe-2000"),
        (
            vec!["--set", "stabilization.no_such_field=1"],
            "no_such_field",
        ),
        (vec!["--set", "stabilization.shifting"], "FIELD=VALUE"),
        (vec!["--case", "nope"], "hydrostatic"),
    ] {
        let out = temp("validate-bad");
        let run = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
            .arg("validate")
            .args(&args)
            .args(["--quiet", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{args:?} was accepted");
        assert!(stderr.contains(expect), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!out.join("validation.json").exists(), "{args:?} ran cases");
    }
}

/// `check` prints the settings a run uses and where each came from.
#[test]
fn check_prints_the_resolved_settings_and_their_sources() {
    let run = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["check", "lock-exchange"])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8_lossy(&run.stdout);
    let line = |field: &str| {
        text.lines()
            .find(|l| l.trim_start().starts_with(field))
            .unwrap_or_else(|| panic!("no {field} in\n{text}"))
            .to_string()
    };
    assert!(line("physics.re_gradient").contains("4.0"), "{text}");
    assert!(
        line("physics.re_gradient").contains("[scheme quiet-4d0]"),
        "{text}"
    );
    assert!(line("tank.wall_layers").contains("6"), "{text}");
    let paper = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["check", "gotoh-fredsoe-2000"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&paper.stdout);
    assert!(
        text.lines().any(|l| l.contains("physics.re_ppe_laplacian")
            && l.contains("2.1")
            && l.contains("[file]")),
        "{text}"
    );
}

/// The README's validation table is the committed full run's (`captures/validation/`, made
/// by `sediment-mps validate --out captures/validation`), and that run was the full one.
#[test]
fn the_readme_shows_the_committed_full_validation_table() {
    let root = env!("CARGO_MANIFEST_DIR");
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!("{root}/captures/validation/validation.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(json["mode"], "full");
    let table =
        std::fs::read_to_string(format!("{root}/captures/validation/summary-table.md")).unwrap();
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    assert!(
        readme.contains(&table),
        "README.md's validation table is not captures/validation/summary-table.md"
    );
    let ids: Vec<&str> = json["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["id"].as_str().unwrap())
        .collect();
    assert_eq!(
        ids,
        validation::case_ids(),
        "the committed run has every case"
    );
}

/// The committed summary is what `validate --rewrite` makes of the committed report: the
/// README's table comes from `captures/validation/validation.json` by that one command.
#[test]
fn the_committed_summary_is_the_committed_reports() {
    let root = env!("CARGO_MANIFEST_DIR");
    let out = temp("validate-rewrite");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::copy(
        format!("{root}/captures/validation/validation.json"),
        out.join("validation.json"),
    )
    .unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["validate", "--rewrite", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for file in ["summary-table.md", "report.md"] {
        let made = std::fs::read_to_string(out.join(file)).unwrap();
        let committed =
            std::fs::read_to_string(format!("{root}/captures/validation/{file}")).unwrap();
        assert!(
            made == committed,
            "captures/validation/{file} is not what `validate --rewrite` makes of validation.json"
        );
    }
    // A folder without a report is named.
    let empty = temp("validate-rewrite-empty");
    std::fs::create_dir_all(&empty).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["validate", "--rewrite", "--out"])
        .arg(&empty)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        !run.status.success() && err.contains("validation.json"),
        "{err}"
    );
}

/// `--update` re-runs the named cases into an earlier report and keeps the others' results
/// as they were; it refuses a folder without a report and a report of the other mode.
#[test]
fn update_reruns_the_named_cases_and_keeps_the_others() {
    let out = temp("validate-update");
    let validate = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
            .args(["validate", "--quick", "--quiet", "--out"])
            .arg(&out)
            .args(args)
            .output()
            .unwrap()
    };
    let report = || -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join("validation.json")).unwrap())
            .unwrap()
    };
    let missing = validate(&["--update", "--case", "paper-case"]);
    assert!(!missing.status.success());
    assert!(
        String::from_utf8_lossy(&missing.stderr).contains("validation.json"),
        "{}",
        String::from_utf8_lossy(&missing.stderr)
    );
    let first = validate(&["--case", "dam-break-martin-moyce", "--case", "paper-case"]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let before = report();
    let second = validate(&["--update", "--case", "dam-break-martin-moyce"]);
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    let after = report();
    let ids = |r: &serde_json::Value| -> Vec<String> {
        r["cases"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["id"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(ids(&after), ["dam-break-martin-moyce", "paper-case"]);
    assert_eq!(
        after["updated"],
        serde_json::json!(["dam-break-martin-moyce"])
    );
    // The case not re-run is the earlier run's, to its wall time.
    assert_eq!(after["cases"][1], before["cases"][1]);
    assert_ne!(
        after["cases"][0]["wall_seconds"],
        before["cases"][0]["wall_seconds"]
    );
    // The report's time: the earlier one less the re-run case's earlier time, plus the
    // update's own (its case's and the writing, well under the case's earlier time).
    let wall = |r: &serde_json::Value| r["wall_seconds"].as_f64().unwrap();
    let case = |r: &serde_json::Value| r["cases"][0]["wall_seconds"].as_f64().unwrap();
    let added = wall(&after) - (wall(&before) - case(&before));
    assert!(
        added >= case(&after) - 1e-9 && added - case(&after) < 0.9 * case(&before),
        "report time {} from {}, the case's {} from {}",
        wall(&after),
        wall(&before),
        case(&after),
        case(&before)
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("Updated: `dam-break-martin-moyce` re-run"),
        "{md}"
    );
    // A second update adds its case to the list: every case any update re-ran, in the
    // registry's order.
    let third = validate(&["--update", "--case", "paper-case"]);
    assert!(
        third.status.success(),
        "{}",
        String::from_utf8_lossy(&third.stderr)
    );
    assert_eq!(
        report()["updated"],
        serde_json::json!(["dam-break-martin-moyce", "paper-case"])
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("Updated: `dam-break-martin-moyce`, `paper-case` re-run"),
        "{md}"
    );
    // A full run does not update a quick report.
    let full = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args([
            "validate",
            "--quiet",
            "--update",
            "--case",
            "paper-case",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!full.status.success());
    let err = String::from_utf8_lossy(&full.stderr);
    assert!(err.contains("--quick") && err.contains("full run"), "{err}");
}

/// `--baseline`: a run ranks against an earlier report reading by reading; the committed
/// full report against itself has no regression, one pass turned into a known gap is
/// exactly one, named by its case and quantity, and reports of different modes are not
/// compared.
#[test]
fn a_pass_that_becomes_a_known_gap_is_a_regression_against_the_baseline() {
    use sediment_mps::validate::{read_report, regressions};
    let committed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("captures/validation/validation.json");
    let baseline = read_report(&committed).unwrap();
    let mut now = read_report(&committed).unwrap();
    assert!(regressions(&baseline, &now).unwrap().is_empty());
    let (case, reading) = now
        .cases
        .iter_mut()
        .find_map(|c| {
            let id = c.id.clone();
            c.readings
                .iter_mut()
                .find(|r| r.status == validation::Status::Pass)
                .map(|r| (id, r))
        })
        .expect("a passing reading");
    reading.status = validation::Status::KnownGap;
    let quantity = reading.quantity.clone();
    let found = regressions(&baseline, &now).unwrap();
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].starts_with(&format!("{case}: {quantity}: known gap")),
        "{found:?}"
    );
    // Better than the baseline is no regression.
    let improved = regressions(&now, &baseline).unwrap();
    assert!(improved.is_empty(), "{improved:?}");
    now.mode = validation::Mode::Quick;
    assert!(regressions(&baseline, &now).is_err());
}
