#![allow(dead_code)]
//! Helpers shared by the integration tests.

use std::path::Path;

pub fn builtin(name: &str) -> &'static str {
    sediment_mps::scenario::builtin(name).expect("a built-in scenario")
}

/// `rerun rrd verify FILE` with the official CLI (rerun-sdk 0.36.3, which `.ci/run`
/// installs) must accept the recording.
pub fn rerun_verify(path: &Path) {
    let out = std::process::Command::new("rerun")
        .args(["rrd", "verify"])
        .arg(path)
        .output()
        .expect("the `rerun` CLI (pip install rerun-sdk==0.36.3)");
    assert!(
        out.status.success(),
        "rerun rrd verify {} failed:\n{}\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The error a scenario text must give, as its message (named `case.toml`).
pub fn error_of(text: &str) -> String {
    sediment_mps::scenario::Scenario::from_toml(text, "case.toml")
        .expect_err("must be rejected")
        .to_string()
}

pub fn assert_mentions(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "error {msg:?} does not mention {p:?}");
    }
}

/// The `sediment-mps` binary.
pub fn cli() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
}

/// A fresh scratch folder of this test process.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("sediment-mps-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
