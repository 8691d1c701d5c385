//! The window's hold on the solver (pause, single steps, real time, probes added on the
//! fly) and the side panel's scenario tweaks. Steering must never change what the solver
//! computes.

use sediment_mps_core::scenario::{Probe, Scenario, Tweaks};
use sediment_mps_core::simulation::{RunControl, Simulation};
use sediment_mps_core::stream::{Broadcaster, Outcome};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn dam_break(until: f64) -> Simulation {
    let (sc, _) = Scenario::load("dam-break").unwrap();
    let mut setup = sc.setup();
    setup.end_time = until;
    Simulation::new(setup)
}

/// Polls `done` until it holds, at most 60 s.
fn wait_for(done: impl Fn() -> bool, what: &str) {
    let start = Instant::now();
    while !done() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn a_paused_stepped_and_resumed_run_computes_what_a_plain_run_does() {
    let until = 0.03;
    let plain = dam_break(until)
        .spawn(Broadcaster::new(), Arc::default(), Some(1))
        .join()
        .unwrap();
    let control = Arc::new(RunControl::new());
    control.set_paused(true);
    let steered = dam_break(until).spawn_controlled(Broadcaster::new(), control.clone(), Some(1));
    // Five single steps, then play, pause and play again.
    for _ in 0..5 {
        control.step_once();
    }
    std::thread::sleep(Duration::from_millis(100));
    control.set_paused(false);
    std::thread::sleep(Duration::from_millis(30));
    control.set_paused(true);
    std::thread::sleep(Duration::from_millis(50));
    control.set_paused(false);
    let (sim, end) = steered.join().unwrap();
    assert_eq!(end.outcome, Outcome::Completed);
    assert_eq!(sim.state.step, plain.0.state.step);
    // Exact: steering acts only between steps.
    assert_eq!(sim.state.particles.pos, plain.0.state.particles.pos);
}

#[test]
fn single_steps_advance_exactly_one_step_each() {
    let control = Arc::new(RunControl::new());
    control.set_paused(true);
    let h = dam_break(1.0).spawn_controlled(Broadcaster::new(), control.clone(), Some(1));
    // Paused from the start, it publishes the first frame and waits with it its last.
    wait_for(|| control.paused_after() == Some(0), "the first frame");
    for _ in 0..3 {
        control.step_once();
    }
    // A single step publishes its frame; the thread then waits with that frame its last.
    wait_for(
        || control.paused_after() == Some(3),
        "the third step's frame",
    );
    control.request_stop();
    let (sim, end) = h.join().unwrap();
    assert_eq!(sim.state.step, 3);
    assert!(matches!(end.outcome, Outcome::Stopped { .. }));
}

#[test]
fn real_time_never_runs_ahead_of_the_clock() {
    // 0.15 s of simulated time may not take less than 0.15 s of wall time (the tolerance
    // is one step: the pacing waits before a step, never inside it).
    let until = 0.15;
    let control = Arc::new(RunControl::new());
    control.set_realtime(true);
    let started = Instant::now();
    let (sim, end) = dam_break(until)
        .spawn_controlled(Broadcaster::new(), control, Some(1))
        .join()
        .unwrap();
    let wall = started.elapsed().as_secs_f64();
    assert_eq!(end.outcome, Outcome::Completed);
    assert!(
        wall >= until - 1e-3,
        "{until} s simulated in {wall:.3} s of wall time at real time"
    );
    assert!(sim.state.time >= until - 1e-9);
}

#[test]
fn a_probe_added_while_running_is_sampled_in_later_frames() {
    let control = Arc::new(RunControl::new());
    control.set_paused(true);
    let mut out = Broadcaster::new();
    let mailbox = out.subscribe_latest();
    let h = dam_break(1.0).spawn_controlled(out, control.clone(), Some(1));
    control.add_probe(Probe {
        name: "P1".into(),
        x: 0.02,
        y: 0.01,
        z: None,
    });
    control.step_once();
    let start = Instant::now();
    let frame = loop {
        if let Some(f) = mailbox.take_frame()
            && f.step == 1
        {
            break f;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no frame after the step"
        );
        std::thread::sleep(Duration::from_millis(5));
    };
    control.request_stop();
    h.join().unwrap();
    let p = frame
        .probes
        .iter()
        .find(|p| p.name == "P1")
        .expect("P1 sampled");
    // At the bottom of the water column, with no sediment: eq. (22) gives 0.
    assert_eq!(p.concentration, 0.0);
}

#[test]
fn a_narrower_hopper_moves_its_walls_and_probes_with_its_edges() {
    let (sc, file) = Scenario::load("gotoh-fredsoe-2000").unwrap();
    let t = sc
        .with_tweaks(
            &Tweaks {
                hopper_width: Some(0.30),
                ..Tweaks::default()
            },
            &file,
        )
        .unwrap();
    let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9;
    // The file: hopper load [0.57, 0.97], walls [0.53, 0.57] and [0.97, 1.01], centre 0.77.
    assert!((t.hopper_width().unwrap() - 0.30).abs() < 1e-9);
    let mixture = t
        .blocks
        .iter()
        .find(|b| b.solid_fraction.is_some())
        .unwrap();
    assert!(close(mixture.x, [0.62, 0.92]), "{:?}", mixture.x);
    assert!(close(t.walls[0].x, [0.58, 0.62]), "{:?}", t.walls[0].x);
    assert!(close(t.walls[1].x, [0.92, 0.96]), "{:?}", t.walls[1].x);
    // The water still fills the tank from wall to wall; B stays under the hopper's edge.
    assert!(close(t.blocks[0].x, [0.0, 1.54]), "{:?}", t.blocks[0].x);
    let b = t.probes.iter().find(|p| p.name == "B").unwrap();
    assert!((b.x - 0.92).abs() < 1e-9);
    // And it is a valid scenario that sets up: fewer particles in the load.
    let before = sc.setup().state.particles.len();
    assert!(t.setup().state.particles.len() < before);
}

#[test]
fn tweaks_that_break_the_scenario_are_errors_naming_the_field() {
    let (sc, file) = Scenario::load("gotoh-fredsoe-2000").unwrap();
    // A hopper wider than the tank pushes the water blocks inside out.
    let err = sc
        .with_tweaks(
            &Tweaks {
                hopper_width: Some(1.6),
                ..Tweaks::default()
            },
            &file,
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("blocks[") || err.contains("walls["), "{err}");
    let err = sc
        .with_tweaks(
            &Tweaks {
                solid_fraction: Some(1.5),
                ..Tweaks::default()
            },
            &file,
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("solid_fraction"), "{err}");
    let (db, file) = Scenario::load("dam-break").unwrap();
    let err = db
        .with_tweaks(
            &Tweaks {
                hopper_width: Some(0.2),
                ..Tweaks::default()
            },
            &file,
        )
        .unwrap_err()
        .to_string();
    assert!(err.contains("no mixture block"), "{err}");
}
