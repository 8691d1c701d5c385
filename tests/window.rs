//! A real window: `sediment-mps view` on a virtual X display (Xvfb, which `.ci/run`
//! installs), closed by itself after a number of frames with a screenshot; the screenshot
//! must show the particles, not a blank or black window.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Xvfb(Child);

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM, so that Xvfb removes its lock file and socket (SIGKILL leaves them, and
        // the display number stays taken for the next run).
        let stopped = Command::new("kill")
            .arg(self.0.id().to_string())
            .status()
            .is_ok_and(|s| s.success());
        if !stopped {
            let _ = self.0.kill();
        }
        let _ = self.0.wait();
    }
}

/// One window test at a time: two would race for one free display number.
static ONE_WINDOW: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The display to test on: the one `.ci/run` started (SEDIMENT_MPS_TEST_DISPLAY), or a
/// fresh Xvfb on a free display number, once its socket is there.
fn start_xvfb() -> (Option<Xvfb>, String) {
    if let Ok(d) = std::env::var("SEDIMENT_MPS_TEST_DISPLAY") {
        let n = d.trim_start_matches(':');
        let start = Instant::now();
        while !std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "display {d} is not up"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        return (None, d);
    }
    for n in 90..120 {
        if std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            || std::path::Path::new(&format!("/tmp/.X{n}-lock")).exists()
        {
            continue;
        }
        let child = Command::new("Xvfb")
            .args([
                &format!(":{n}"),
                "-screen",
                "0",
                "1600x1000x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| {
                panic!(
                    "cannot start Xvfb ({e}): install it with `apt-get install xvfb` (.ci/run does)"
                )
            });
        let x = Xvfb(child);
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(10) {
            if std::path::Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() {
                return (Some(x), format!(":{n}"));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        panic!("Xvfb :{n} did not come up within 10 s");
    }
    panic!("no free X display number in 90..120");
}

/// Runs `sediment-mps view ARGS --screenshot … --out …` on a virtual display (one window
/// test at a time), waits at most 180 s for the window to close itself, checks that it
/// exited cleanly, and returns its standard output and the screenshot.
fn view_with_screenshot(name: &str, args: &[&str]) -> (String, image::RgbaImage) {
    let _one = ONE_WINDOW.lock().unwrap_or_else(|e| e.into_inner());
    let (_xvfb, display) = start_xvfb();
    let dir = std::env::temp_dir().join(format!("sediment-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot: PathBuf = dir.join(format!("{name}.png"));
    let _ = std::fs::remove_file(&shot);
    let mut child = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .arg("view")
        .args(args)
        .arg("--screenshot")
        .arg(&shot)
        .arg("--out")
        .arg(&dir)
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start sediment-mps view");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(180) {
            let _ = child.kill();
            panic!("the window did not close itself within 180 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let out = child.wait_with_output().unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        status.success(),
        "view failed: {status}\nstdout: {stdout}\nstderr: {stderr}"
    );
    let img = image::open(&shot)
        .unwrap_or_else(|e| panic!("no screenshot at {}: {e}\n{stderr}", shot.display()))
        .to_rgba8();
    (stdout, img)
}

#[test]
fn view_opens_a_window_that_shows_the_particles() {
    let (stdout, img) = view_with_screenshot("window", &["dam-break", "--exit-after-frames", "60"]);
    assert!(
        stdout.contains("window:") && stdout.contains("fps") && stdout.contains("view: 2-D"),
        "no rates printed: {stdout}"
    );
    assert!(
        img.width() >= 800 && img.height() >= 500,
        "screenshot {}×{}",
        img.width(),
        img.height()
    );
    // Water particles are drawn light blue over the white tank (WATER over WHITE:
    // about (192, 220, 255)); the dam-break column holds ~800 of them, each ~25 px.
    // A blank, black or grey window has none of that colour.
    let watery = img
        .pixels()
        .filter(|p| {
            let [r, g, b, _] = p.0;
            b > 230 && r < 215 && r > 150 && g > 195 && g < 240
        })
        .count();
    assert!(
        watery > 2000,
        "only {watery} water-coloured pixels: the particles are not drawn"
    );
    let dark = img
        .pixels()
        .filter(|p| p.0[0] < 40 && p.0[1] < 40 && p.0[2] < 40)
        .count();
    assert!(
        (dark as f64) < 0.5 * (img.width() * img.height()) as f64,
        "the window is mostly black"
    );
}

#[test]
fn view_without_a_display_says_what_it_needs() {
    let out = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["view", "dam-break"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .expect("start sediment-mps view");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("needs a display") && err.contains("Xvfb"),
        "{err}"
    );
}

#[test]
fn view_of_a_3d_scenario_opens_its_3d_view() {
    let (stdout, img) = view_with_screenshot(
        "window-3d",
        &[
            "dam-break-3d",
            "--threads",
            "1",
            "--exit-after-frames",
            "20",
        ],
    );
    assert!(stdout.contains("view: 3-D"), "{stdout}");
    // The water's surface is drawn as light-blue shaded spheres over the light background:
    // blue well above red. A blank or black window has none.
    let watery = img
        .pixels()
        .filter(|p| {
            let [r, g, b, _] = p.0;
            b > 180 && (b as i32 - r as i32) > 40 && g > r
        })
        .count();
    assert!(watery > 1000, "only {watery} water-coloured pixels");
}
