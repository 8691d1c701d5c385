//! What the two window tests (tests/viewer.rs, tests/viewer3d.rs) do alike with an
//! egui_kittest harness: step until the solver thread has done something, pause and play
//! it, and read where a recording went.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use sediment_mps::simulation::RunControl;
use std::time::{Duration, Instant};

/// Steps the UI until `done` holds (the solver runs on its own thread), at most 60 s.
pub fn step_until<A>(h: &mut Harness<'static, A>, what: &str, done: impl Fn(&A) -> bool) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(20));
        h.step();
    }
    h.step();
}

/// Steps the UI until the solver thread waits paused and the window shows the last frame
/// it published before it ([`RunControl::paused_after`]): after that nothing comes.
pub fn step_until_parked<A>(
    h: &mut Harness<'static, A>,
    control: impl Fn(&A) -> &RunControl,
    newest: impl Fn(&A) -> Option<u64>,
) {
    step_until(h, "the paused solver's last frame", |a| {
        control(a)
            .paused_after()
            .is_some_and(|s| newest(a) == Some(s))
    });
}

/// With frames coming: *Pause* pauses the solver, and once it waits with its last frame
/// shown ([`step_until_parked`]) no frame comes over `hold`; *Play* resumes it and frames
/// come again. `control` and `newest` read the app's run control and newest frame's step.
pub fn pause_holds_and_play_resumes<A>(
    h: &mut Harness<'static, A>,
    control: impl Fn(&A) -> &RunControl,
    newest: impl Fn(&A) -> Option<u64>,
    hold: Duration,
) {
    step_until(h, "frames while running", |a| newest(a).unwrap_or(0) > 0);
    h.get_by_label("Pause").click();
    h.step();
    assert!(control(h.state()).is_paused());
    step_until_parked(h, &control, &newest);
    let frozen = newest(h.state());
    std::thread::sleep(hold);
    h.step();
    assert_eq!(newest(h.state()), frozen, "frames came while paused");
    h.get_by_label("Play").click();
    h.step();
    assert!(!control(h.state()).is_paused());
    step_until(h, "frames after play", |a| newest(a) > frozen);
}

/// The file a stopped recording went to, from the window's message ("recording saved:
/// PATH"); a failure's message fails the test.
pub fn saved_recording(message: Option<(bool, String)>) -> std::path::PathBuf {
    let (error, text) = message.expect("a message with the file");
    assert!(!error, "recording failed: {text}");
    text.strip_prefix("recording saved: ")
        .unwrap_or_else(|| panic!("unexpected message {text:?}"))
        .into()
}
