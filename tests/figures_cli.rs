//! `sediment-mps figures` end to end on a short run: the figures, the series and the
//! video frames are written and readable.

use std::process::Command;

#[test]
fn figures_writes_the_figures_the_series_and_frames() {
    let out = std::env::temp_dir().join(format!("sediment-mps-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args([
            "figures",
            "hydrostatic",
            "--until",
            "0.25",
            "--frames",
            "20",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    // t = 0.2 s is in the run: fig1 has its first panel; fig2's times (0.6–0.8 s) are not.
    let fig1 = image::open(out.join("fig1.png"))
        .expect("fig1.png")
        .to_rgba8();
    assert!(fig1.width() >= 1000 && fig1.height() >= 400);
    assert!(!out.join("fig2.png").exists());
    let fig4 = image::open(out.join("fig4.png")).expect("fig4.png");
    assert!(fig4.width() >= 800);
    let csv = std::fs::read_to_string(out.join("fig4.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time_s,c_bottom"));
    let rows: Vec<f64> = lines
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert!(rows.len() >= 5 && rows.iter().all(|c| (0.0..=1.0).contains(c)));
    assert!(
        std::fs::read_to_string(out.join("eddies.csv"))
            .unwrap()
            .starts_with("time_s,id,name,")
    );
    // A frame every 1/20 s from t = 0 to 0.25 s.
    let frames = std::fs::read_dir(out.join("frames")).unwrap().count();
    assert_eq!(frames, 6, "frames at 0, 0.05, …, 0.25 s");
    let frame = image::open(out.join("frames").join("frame_00003.png"))
        .unwrap()
        .to_rgba8();
    // The picture shows particles: many non-background pixels.
    let drawn = frame
        .pixels()
        .filter(|p| p.0[..3] != [245, 245, 245] && p.0[..3] != [255, 255, 255])
        .count();
    assert!(drawn > 10_000, "only {drawn} drawn pixels");
}

/// With no adapter at all (here: only Metal allowed, on Linux) `figures` stops before the
/// run with an error that says what to install.
#[test]
#[cfg(target_os = "linux")]
fn no_adapter_is_a_clear_error_before_the_run() {
    let out = std::env::temp_dir().join(format!("sediment-mps-noadapter-{}", std::process::id()));
    let result = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args([
            "figures",
            "hydrostatic",
            "--until",
            "0.05",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .env("WGPU_BACKEND", "metal")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&result.stderr);
    assert!(!result.status.success());
    assert!(
        err.contains("no graphics adapter") && err.contains("mesa-vulkan-drivers"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !out.join("steps.csv").exists()
            || std::fs::read_to_string(out.join("steps.csv"))
                .unwrap()
                .lines()
                .count()
                <= 1
    );
}
