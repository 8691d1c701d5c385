//! The README's generated tables and quoted numbers against the committed captures
//! (`sediment-mps tables --check`): they agree, and a number changed in the prose or in a
//! capture is a disagreement that names the file and the capture.

use std::path::{Path, PathBuf};
use std::process::Command;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[test]
fn the_prose_agrees_with_the_captures() {
    let out = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["tables", "--check", "--root", ROOT])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A copy of what the check reads, in a scratch folder.
fn copy_of_the_sources(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sediment-tables-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let files = [
        "README.md",
        "docs/grains.md",
        "docs/performance.md",
        "captures/validation/validation.json",
        "captures/validation-schemes/quiet-4d0/validation.json",
        "captures/validation-schemes/quiet-calibrated/validation.json",
        "captures/validation-schemes/constraint-projection-hexagonal-at-rest/validation.json",
        "captures/convergence-grains/convergence.csv",
        "captures/convergence-grains/water_windows.csv",
        "captures/convergence-grains-quiet/convergence.csv",
        "captures/grain-classes/summary.json",
        "captures/three-d-grains/summary.json",
    ];
    let mut all: Vec<PathBuf> = files.iter().map(PathBuf::from).collect();
    for sub in ["captures/performance", "captures/performance/profile"] {
        for e in std::fs::read_dir(Path::new(ROOT).join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                all.push(p.strip_prefix(ROOT).unwrap().to_path_buf());
            }
        }
    }
    for f in all {
        let to = dir.join(&f);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(Path::new(ROOT).join(&f), &to).unwrap();
    }
    dir
}

#[test]
fn a_changed_number_is_a_disagreement_naming_its_capture() {
    let dir = copy_of_the_sources("prose");
    assert!(sediment_mps::tables::check(&dir).is_empty());
    // The floating box's swing in the README's known limits, written as another number.
    let readme = dir.join("README.md");
    let text = std::fs::read_to_string(&readme).unwrap();
    assert!(text.contains("swings by up to 4.76 %"));
    std::fs::write(
        &readme,
        text.replace("swings by up to 4.76 %", "swings by up to 3.8 %"),
    )
    .unwrap();
    let problems = sediment_mps::tables::check(&dir);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(
        problems[0].contains("README.md")
            && problems[0].contains("4.76")
            && problems[0].contains("captures/validation/validation.json"),
        "{}",
        problems[0]
    );
    // A generated table edited by hand disagrees with its captures; `tables` writes it again.
    let text = std::fs::read_to_string(&readme)
        .unwrap()
        .replace("swings by up to 3.8 %", "swings by up to 4.76 %")
        .replace("| 6.25 mm, 0.5 s | 33.4 s |", "| 6.25 mm, 0.5 s | 30.0 s |");
    std::fs::write(&readme, text).unwrap();
    let problems = sediment_mps::tables::check(&dir);
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(
        problems[0].contains("side-by-side table"),
        "{}",
        problems[0]
    );
    sediment_mps::tables::write(&dir).unwrap();
    assert!(sediment_mps::tables::check(&dir).is_empty());
    // A capture that changes (a re-run's report) makes the old prose disagree.
    let report = dir.join("captures/validation/validation.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let case = json["cases"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|c| c["id"] == "kleefsman-2005-3d")
        .unwrap();
    let reading = case["readings"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|r| {
            r["quantity"]
                .as_str()
                .unwrap()
                .starts_with("the run reaches its end time")
        })
        .unwrap();
    reading["measured"] = serde_json::json!(0.7149);
    std::fs::write(&report, json.to_string()).unwrap();
    let problems = sediment_mps::tables::check(&dir);
    assert!(
        problems.iter().any(|p| p.contains("Kleefsman")),
        "{problems:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
