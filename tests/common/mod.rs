#![allow(dead_code)]
//! Helpers shared by the integration tests.

use sediment_mps::scenario::Scenario;
use sediment_mps::simulation::Simulation;
use sediment_mps::stream::{Broadcaster, Consumer, Delivery, Frame, RunEnd};
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

struct Collect(Arc<Mutex<Vec<Arc<Frame>>>>);

impl Consumer for Collect {
    fn on_frame(&mut self, f: &Frame) -> anyhow::Result<()> {
        self.0.lock().unwrap().push(Arc::new(f.clone()));
        Ok(())
    }
}

pub struct Run {
    pub sim: Simulation,
    pub end: Arc<RunEnd>,
    pub frames: Vec<Arc<Frame>>,
}

/// Runs a scenario (TOML text) to `until` on `threads` rayon threads and keeps every frame.
pub fn run(text: &str, label: &str, until: Option<f64>, threads: usize) -> Run {
    let scenario = Scenario::from_toml(text, label).expect("valid scenario");
    let mut setup = scenario.setup();
    if let Some(t) = until {
        setup.end_time = t;
    }
    let frames = Arc::new(Mutex::new(Vec::new()));
    let mut stream = Broadcaster::new();
    let h = stream.attach(
        "collect",
        Box::new(Collect(frames.clone())),
        Delivery::Every { capacity: 64 },
    );
    let sim = Simulation::new(setup);
    let (sim, end) = sim
        .spawn(stream, Arc::new(AtomicBool::new(false)), Some(threads))
        .join()
        .unwrap();
    h.join().unwrap().unwrap();
    let frames = std::mem::take(&mut *frames.lock().unwrap());
    Run { sim, end, frames }
}

pub fn builtin(name: &str) -> &'static str {
    sediment_mps::scenario::BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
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
