//! The solver thread: steps the solver, publishes frames at a fixed rate of simulated time
//! (SPlisHSPlasH-style, not every n steps) and ends with a [`RunEnd`]. The headless run
//! and the window share it.

use crate::checkpoint::CheckpointPlan;
use crate::scenario::{PressureProbe, Probe, Setup};
use crate::solver::{Kind, Solver, State};
use crate::space::Vector;
use crate::stream::{
    Broadcaster, Consumer, Delivery, Frame, Message, Outcome, PressureSample, ProbeSample, RunEnd,
    RunHeader,
};
use glam::DVec2;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How a driver (the window) steers a running simulation from another thread: stop,
/// pause, single steps, real-time pacing, probes added on the fly. The solver reads it
/// between steps, so a step is never cut short and results do not depend on it (a paced
/// or paused run computes exactly what an unpaced one does).
#[derive(Default)]
pub struct RunControl {
    pub stop: AtomicBool,
    state: Mutex<ControlState>,
    changed: Condvar,
}

#[derive(Default)]
struct ControlState {
    paused: bool,
    single_steps: u32,
    realtime: bool,
    new_probes: Vec<Probe>,
    /// While the solver thread waits paused: the step of the last frame it published.
    parked_after: Option<u64>,
}

/// What the solver does next, as [`RunControl::next_turn`] decides.
enum Turn {
    Step { single: bool },
    Stop,
}

impl RunControl {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn request_stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
        self.changed.notify_all();
    }
    pub fn set_paused(&self, paused: bool) {
        self.state.lock().unwrap().paused = paused;
        self.changed.notify_all();
    }
    pub fn is_paused(&self) -> bool {
        self.state.lock().unwrap().paused
    }
    /// While the solver thread waits paused, the step of the last frame it published (every
    /// step before it is done and nothing more comes until play or a single step); `None`
    /// while it runs or has not reached its wait yet. What a window's tests wait for after
    /// a pause, instead of a fixed time.
    pub fn paused_after(&self) -> Option<u64> {
        self.state.lock().unwrap().parked_after
    }
    /// While paused: advance by one step (and publish a frame after it).
    pub fn step_once(&self) {
        self.state.lock().unwrap().single_steps += 1;
        self.changed.notify_all();
    }
    /// Real time: simulated time advances no faster than the wall clock.
    pub fn set_realtime(&self, realtime: bool) {
        self.state.lock().unwrap().realtime = realtime;
        self.changed.notify_all();
    }
    /// A probe the solver adds before its next frame.
    pub fn add_probe(&self, probe: Probe) {
        self.state.lock().unwrap().new_probes.push(probe);
    }
    fn take_probes(&self) -> Vec<Probe> {
        std::mem::take(&mut self.state.lock().unwrap().new_probes)
    }

    /// Waits while paused or ahead of the wall clock. `pace` anchors real time: (wall
    /// clock, simulated time) when pacing began; reset after a pause.
    fn next_turn(
        &self,
        sim_time: f64,
        pace: &mut Option<(Instant, f64)>,
        last_frame: Option<u64>,
    ) -> Turn {
        let mut st = self.state.lock().unwrap();
        let turn = loop {
            if self.stop.load(Ordering::Relaxed) {
                break Turn::Stop;
            }
            if st.paused {
                *pace = None;
                if st.single_steps > 0 {
                    st.single_steps -= 1;
                    break Turn::Step { single: true };
                }
                st.parked_after = last_frame;
                st = self.changed.wait(st).unwrap();
                continue;
            }
            st.single_steps = 0;
            if !st.realtime {
                *pace = None;
                break Turn::Step { single: false };
            }
            let (wall0, sim0) = *pace.get_or_insert((Instant::now(), sim_time));
            let ahead = (sim_time - sim0) - wall0.elapsed().as_secs_f64();
            if ahead <= 0.0 {
                break Turn::Step { single: false };
            }
            // Sleep in short slices so that pause, stop and speed changes act at once.
            let slice = Duration::from_secs_f64(ahead.min(0.05));
            st = self.changed.wait_timeout(st, slice).unwrap().0;
        };
        st.parked_after = None;
        turn
    }
}

/// A snapshot of `state` with the probe readings and the bodies' states.
pub fn make_frame<V: Vector>(solver: &Solver<V>, state: &State<V>, probes: &[Probe]) -> Frame<V> {
    let mut frame = Frame::from_particles(state.time, state.step, &state.particles);
    frame.bodies = state.bodies.clone();
    frame.probes = probes
        .iter()
        .map(|pr| ProbeSample {
            name: pr.name.clone(),
            x: pr.x,
            y: pr.y,
            concentration: solver.concentration_at_point(state, probe_point(pr, &solver.params)),
        })
        .collect();
    frame
}

/// A probe's point: (x, y), and in 3-D its z (the tank's mid-breadth by default, the
/// middle of the particles' domain along z).
fn probe_point<V: Vector>(pr: &Probe, p: &crate::solver::Params<V>) -> V {
    let mid = 0.5 * (p.domain[0].axis(V::DIM - 1) + p.domain[1].axis(V::DIM - 1));
    let z = pr.z.unwrap_or(mid);
    let at = [pr.x, pr.y, z];
    V::from_axes(|k| at[k])
}

/// The wall pressure at a probe ([`PressureProbe`]): the mean pressure of the wall particles
/// of its body (or of the fixed walls) within its radius of its point, the point moving
/// with its body. The pressures are those the correction used: as solved with the fluid
/// (`wall_pressure = "solved"`, the default) or extrapolated from it. 0 where no wall
/// particle is in reach.
pub fn pressure_probe_reading<V: Vector>(
    solver: &Solver<V>,
    state: &State<V>,
    probe: &PressureProbe,
) -> f64 {
    let p = &solver.params;
    let body = match &probe.body {
        Some(name) => match p.bodies.iter().position(|b| &b.name == name) {
            Some(k) => k as u32,
            None => return 0.0,
        },
        None => crate::solver::NO_BODY,
    };
    // In 3-D at the probe's z (the mid-breadth by default); bodies are 2-D only.
    let mid = 0.5 * (p.domain[0].axis(V::DIM - 1) + p.domain[1].axis(V::DIM - 1));
    let at = [probe.x, probe.y, probe.z.unwrap_or(mid)];
    let mut x = V::from_axes(|k| at[k]);
    if body != crate::solver::NO_BODY {
        let (spec, st) = (&p.bodies[body as usize], &state.bodies[body as usize]);
        x = crate::solver::bodies::place(x, spec.centre, st.displacement, st.angle);
    }
    let r2 = (probe.radius * p.d0).powi(2);
    let parts = &state.particles;
    let (mut sum, mut n) = (0.0, 0usize);
    for i in parts.fluid_count()..parts.len() {
        if parts.kind[i] == Kind::Wall
            && parts.body[i] == body
            && (parts.pos[i] - x).length_squared() <= r2
        {
            sum += parts.pressure[i];
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// One run of the solver from a scenario's setup to `end_time`, in 2-D (`Simulation`) or
/// 3-D (`Simulation<DVec3>`).
pub struct Simulation<V: Vector = DVec2> {
    /// The scenario's name and its tank's inner size (m), for the run header.
    pub name: String,
    pub tank: V,
    pub solver: Solver<V>,
    pub state: State<V>,
    pub probes: Vec<Probe>,
    /// Wall pressure probes, read after every step.
    pub pressure_probes: Vec<PressureProbe>,
    pub output_interval: f64,
    pub end_time: f64,
    /// Frames (and checkpoints) fall at time_origin + k · interval: the scenario's start,
    /// also for a run resumed from a checkpoint.
    pub time_origin: f64,
    pub checkpoints: Option<CheckpointPlan>,
}

/// The index k of the first frame mark t0 + k · interval that a run starting at `start`
/// publishes (a mark counts as reached within a millionth of an interval).
fn first_mark(time_origin: f64, interval: f64, start: f64) -> u64 {
    ((start - time_origin) / interval - 1e-6).ceil().max(0.0) as u64
}

/// Whether a run starting at `start` publishes a frame at once, before its first step: the
/// scenario's start, or a resumed run's start that falls on a frame mark. A resumed run
/// that starts between marks does not publish its start again (the run it resumes
/// published the frame there, if any).
pub fn frame_at_start(time_origin: f64, interval: f64, start: f64) -> bool {
    let mark = first_mark(time_origin, interval, start);
    start >= time_origin + mark as f64 * interval - 1e-6 * interval
}

/// The solver thread of a spawned simulation: it returns the simulation (its last
/// state) and how the run ended.
pub type SolverThread<V = DVec2> = JoinHandle<(Simulation<V>, Arc<RunEnd<V>>)>;

impl<V: Vector> Simulation<V> {
    pub fn new(setup: Setup<V>) -> Self {
        let time_origin = setup.state.time;
        Self {
            name: setup.name,
            tank: setup.tank,
            solver: Solver::new(setup.params),
            state: setup.state,
            probes: setup.probes,
            pressure_probes: setup.pressure_probes,
            output_interval: setup.output_interval,
            end_time: setup.end_time,
            time_origin,
            checkpoints: None,
        }
    }

    /// Runs to the end time (or until `stop` is set), publishing into `out`. Frames come at
    /// t_start + k · interval: the first step that reaches each such time publishes one.
    pub fn run(&mut self, out: &mut Broadcaster<V>, stop: &AtomicBool) -> Arc<RunEnd<V>> {
        self.run_inner(out, stop, None)
    }

    /// [`Simulation::run`], steered by `control` (pause, single steps, pacing, new probes).
    pub fn run_controlled(
        &mut self,
        out: &mut Broadcaster<V>,
        control: &RunControl,
    ) -> Arc<RunEnd<V>> {
        self.run_inner(out, &control.stop, Some(control))
    }

    // Over 100 lines: the solver thread's loop: control, stepping, blow-up checks and the stream in the order they happen each step; split, its state would have to travel between the pieces.
    fn run_inner(
        &mut self,
        out: &mut Broadcaster<V>,
        stop: &AtomicBool,
        control: Option<&RunControl>,
    ) -> Arc<RunEnd<V>> {
        let mut pace = None;
        let mut force_frame = false;
        let started = Instant::now();
        let t0 = self.time_origin;
        let interval = self.output_interval;
        // A mark counts as reached within a millionth of an interval.
        let slack = 1e-6 * interval;
        let mut next_mark = first_mark(t0, interval, self.state.time);
        let mut frame_step = None;
        let mut last_good = None;
        let mut checkpoint_error = None;
        let ck_every = self.checkpoints.as_ref().and_then(|c| c.every);
        let mut next_ck = ck_every.map(|e| ((self.state.time - t0) / e + 1e-6).floor() as u64 + 1);
        out.publish(Message::Start(Arc::new(self.header())));
        let outcome = loop {
            if let Some(c) = control {
                self.probes.extend(c.take_probes());
            }
            if force_frame && self.state.time < t0 + next_mark as f64 * interval - slack {
                // A single step from the window shows its result at once.
                self.publish_frame(out);
                frame_step = Some(self.state.step);
            }
            force_frame = false;
            if self.state.time >= t0 + next_mark as f64 * interval - slack {
                self.publish_frame(out);
                frame_step = Some(self.state.step);
                while t0 + next_mark as f64 * interval <= self.state.time + slack {
                    next_mark += 1;
                }
            }
            if self.state.time >= self.end_time - slack {
                break Outcome::Completed;
            }
            if stop.load(Ordering::Relaxed) {
                break Outcome::Stopped {
                    reason: "stop requested".into(),
                };
            }
            if !out.lost().is_empty() {
                break Outcome::Stopped {
                    reason: format!("output consumer failed: {}", out.lost().join(", ")),
                };
            }
            if let (Some(every), Some(k)) = (ck_every, next_ck.as_mut())
                && let Err(e) = self.periodic_checkpoint(every, k)
            {
                checkpoint_error = Some(e.to_string());
                break Outcome::Stopped {
                    reason: format!("checkpoint failed: {e:#}"),
                };
            }
            if let Some(c) = control {
                match c.next_turn(self.state.time, &mut pace, frame_step) {
                    Turn::Stop => continue,
                    Turn::Step { single } => force_frame = single,
                }
            }
            let before = self.state.clone();
            match self.solver.step(&mut self.state) {
                Ok(stats) => {
                    out.publish(Message::Step(stats));
                    if !self.pressure_probes.is_empty() {
                        out.publish(Message::Pressures(Arc::new(self.pressure_sample())));
                    }
                }
                Err(e) => {
                    last_good = Some(Arc::new(make_frame(&self.solver, &before, &self.probes)));
                    let (step, time) = (before.step, before.time);
                    self.state = before;
                    break Outcome::Failed {
                        step,
                        time,
                        error: e.to_string(),
                    };
                }
            }
        };
        // Consumers always get the state the run ended in.
        if frame_step != Some(self.state.step) && last_good.is_none() {
            self.publish_frame(out);
        }
        let outcome = match checkpoint_error {
            None => self.leave_last_checkpoint(outcome),
            Some(_) => outcome,
        };
        let end = Arc::new(RunEnd {
            outcome,
            steps: self.state.step,
            time: self.state.time,
            wall_seconds: started.elapsed().as_secs_f64(),
            timings: self.solver.timers.report(),
            last_good,
        });
        out.publish(Message::End(end.clone()));
        out.close();
        end
    }

    /// Writes the checkpoint due at mark `k` (every `every` s from the origin), if the run
    /// has reached it, and moves `k` past the present time.
    fn periodic_checkpoint(&self, every: f64, k: &mut u64) -> anyhow::Result<()> {
        let due = |k: u64| self.state.time >= self.time_origin + k as f64 * every - 1e-6 * every;
        if !due(*k) {
            return Ok(());
        }
        self.write_checkpoint(&format!("checkpoint_t{:.4}.json", self.state.time))?;
        while due(*k) {
            *k += 1;
        }
        Ok(())
    }

    /// A stopped run leaves a checkpoint to resume from, and says where it is.
    fn leave_last_checkpoint(&self, outcome: Outcome) -> Outcome {
        match outcome {
            Outcome::Stopped { reason } if self.checkpoints.is_some() => {
                match self.write_checkpoint("checkpoint_last.json") {
                    Ok(path) => Outcome::Stopped {
                        reason: format!("{reason}; resume with --resume {}", path.display()),
                    },
                    Err(e) => Outcome::Stopped {
                        reason: format!("{reason}; the last checkpoint failed: {e:#}"),
                    },
                }
            }
            other => other,
        }
    }

    /// The pressure probes' readings of the present state.
    pub fn pressure_sample(&self) -> PressureSample {
        PressureSample {
            time: self.state.time,
            step: self.state.step,
            pressure: self
                .pressure_probes
                .iter()
                .map(|pr| pressure_probe_reading(&self.solver, &self.state, pr))
                .collect(),
        }
    }

    /// The run header: what the consumers need before the first frame.
    pub fn header(&self) -> RunHeader<V> {
        let p = &self.state.particles;
        RunHeader {
            scenario: self.name.clone(),
            params: self.solver.params.clone(),
            tank: self.tank,
            frame_interval: self.output_interval,
            time_origin: self.time_origin,
            start_time: self.state.time,
            end_time: self.end_time,
            liquid: p.count(Kind::Liquid),
            solid: p.count(Kind::Solid),
            wall: p.count(Kind::Wall),
            probes: self.probes.clone(),
            pressure_probes: self.pressure_probes.clone(),
        }
    }

    fn write_checkpoint(&self, name: &str) -> anyhow::Result<std::path::PathBuf> {
        match &self.checkpoints {
            Some(plan) => plan.write(&self.state, name),
            None => anyhow::bail!("no checkpoint folder"),
        }
    }

    fn publish_frame(&self, out: &mut Broadcaster<V>) {
        out.publish(Message::Frame(Arc::new(make_frame(
            &self.solver,
            &self.state,
            &self.probes,
        ))));
    }

    /// Runs on a thread of its own ("the solver thread"); the handle gives the simulation back.
    pub fn spawn(
        self,
        out: Broadcaster<V>,
        stop: Arc<AtomicBool>,
        threads: Option<usize>,
    ) -> SolverThread<V> {
        self.spawn_with(out, threads, move |sim, out| sim.run(out, &stop))
    }

    /// [`Simulation::spawn`], steered by `control`.
    pub fn spawn_controlled(
        self,
        out: Broadcaster<V>,
        control: Arc<RunControl>,
        threads: Option<usize>,
    ) -> SolverThread<V> {
        self.spawn_with(out, threads, move |sim, out| {
            sim.run_controlled(out, &control)
        })
    }

    fn spawn_with(
        mut self,
        mut out: Broadcaster<V>,
        threads: Option<usize>,
        run: impl FnOnce(&mut Simulation<V>, &mut Broadcaster<V>) -> Arc<RunEnd<V>> + Send + 'static,
    ) -> SolverThread<V> {
        std::thread::Builder::new()
            .name("solver".into())
            .spawn(move || {
                let go = || {
                    let end = run(&mut self, &mut out);
                    (self, end)
                };
                // The loop itself runs on a worker of the pool, so that its parallel loops
                // fork and join cheaply instead of waking the pool from outside each time.
                let mut pool =
                    rayon::ThreadPoolBuilder::new().thread_name(|i| format!("solver-{i}"));
                if let Some(n) = threads {
                    pool = pool.num_threads(n);
                }
                pool.build()
                    .expect("build the solver's thread pool")
                    .install(go)
            })
            .expect("spawn the solver thread")
    }

    /// Runs to the end on a solver thread with `threads`
    /// rayon threads, waits for it, and keeps every frame in memory: for tests and studies
    /// that read a whole run at once.
    pub fn run_collecting(self, threads: usize) -> CollectedRun<V> {
        let frames = Arc::new(Mutex::new(Vec::new()));
        let pressures = Arc::new(Mutex::new(Vec::new()));
        let mut stream = Broadcaster::<V>::new();
        let collector = stream.attach(
            "collect",
            Box::new(Collect(frames.clone(), pressures.clone())),
            Delivery::Every { capacity: 64 },
        );
        let (sim, end) = self
            .spawn(stream, Arc::new(AtomicBool::new(false)), Some(threads))
            .join()
            .expect("the solver thread panicked");
        collector
            .join()
            .expect("the collecting consumer panicked")
            .expect("collecting frames in memory cannot fail");
        let frames = std::mem::take(&mut *frames.lock().unwrap());
        let pressures = std::mem::take(&mut *pressures.lock().unwrap());
        CollectedRun {
            sim,
            end,
            frames,
            pressures,
        }
    }
}

/// A whole run held in memory ([`Simulation::run_collecting`]).
pub struct CollectedRun<V: Vector = DVec2> {
    pub sim: Simulation<V>,
    pub end: Arc<RunEnd<V>>,
    pub frames: Vec<Arc<Frame<V>>>,
    /// The pressure probes' readings after every step.
    pub pressures: Vec<PressureSample>,
}

type Shared<T> = Arc<Mutex<Vec<T>>>;

struct Collect<V: Vector>(Shared<Arc<Frame<V>>>, Shared<PressureSample>);

impl<V: Vector> Consumer<V> for Collect<V> {
    fn on_frame(&mut self, f: &Frame<V>) -> anyhow::Result<()> {
        self.0.lock().unwrap().push(Arc::new(f.clone()));
        Ok(())
    }
    fn on_pressures(&mut self, s: &PressureSample) -> anyhow::Result<()> {
        self.1.lock().unwrap().push(s.clone());
        Ok(())
    }
}
