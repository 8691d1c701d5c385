//! `sediment-mps run`: a scenario headless, into an output folder, with a progress bar.
//! The CLI is a thin layer over this.

use crate::output::{ParticleFrames, ProbeLog, StepLog, SummaryWriter, prepare_output_dir};
use crate::scenario::Scenario;
use crate::simulation::Simulation;
use crate::solver::StepStats;
use crate::stream::{Broadcaster, Consumer, Delivery, Frame, Outcome, RunEnd};
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

pub struct RunOptions {
    /// A scenario file, or the name of a built-in one.
    pub scenario: String,
    /// Overrides the scenario's end time.
    pub until: Option<f64>,
    pub out: PathBuf,
    /// Rayon threads of the solver (None: all cores).
    pub threads: Option<usize>,
    pub progress: bool,
    /// Also write every frame's particles as CSV into `out/particles/`.
    pub particle_frames: bool,
}

/// What a finished run hands back.
pub struct RunReport {
    pub end: Arc<RunEnd>,
    pub simulation: Simulation,
}

/// Progress on stderr: a bar on a terminal, a line every tenth of the run elsewhere (CI logs).
struct Progress {
    bar: Option<ProgressBar>,
    t0: f64,
    t1: f64,
    started: Instant,
    next_line: u32,
    steps: u64,
}

impl Progress {
    fn new(t0: f64, t1: f64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{bar:40} {msg} ETA {eta}")
                    .expect("valid progress template"),
            );
            bar
        });
        Self {
            bar,
            t0,
            t1,
            started: Instant::now(),
            next_line: 1,
            steps: 0,
        }
    }
}

impl Consumer for Progress {
    fn on_step(&mut self, s: &StepStats) -> anyhow::Result<()> {
        self.steps += 1;
        let frac = ((s.time - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0);
        let rate = self.steps as f64 / self.started.elapsed().as_secs_f64().max(1e-9);
        let msg = format!(
            "t = {:.3} / {:.3} s, step {}, {:.0} steps/s",
            s.time, self.t1, s.step, rate
        );
        match &self.bar {
            Some(bar) => {
                bar.set_position((frac * 1000.0) as u64);
                bar.set_message(msg);
            }
            None => {
                if frac * 10.0 >= self.next_line as f64 {
                    let left = self.started.elapsed().as_secs_f64() * (1.0 - frac) / frac.max(1e-9);
                    eprintln!("{msg}, about {left:.0} s left");
                    self.next_line = (frac * 10.0).floor() as u32 + 1;
                }
            }
        }
        Ok(())
    }
    fn on_frame(&mut self, _frame: &Frame) -> anyhow::Result<()> {
        Ok(())
    }
    fn on_end(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        Ok(())
    }
}

/// Loads the scenario, checks the output folder, runs, and writes `steps.csv`,
/// `probes.csv`, `summary.json` and the final (or last good) state into `out`.
pub fn run(opts: &RunOptions) -> anyhow::Result<RunReport> {
    run_with(opts, |_, _| Ok(Vec::new()))
}

/// A consumer that a caller adds to a run, with its name for error messages.
pub type ExtraConsumer = (&'static str, Box<dyn Consumer>);

/// As [`run`], with more consumers on the stream: `extra` gets the scenario and the setup
/// once the output folder is known to be writable.
pub fn run_with(
    opts: &RunOptions,
    extra: impl FnOnce(&Scenario, &crate::scenario::Setup) -> anyhow::Result<Vec<ExtraConsumer>>,
) -> anyhow::Result<RunReport> {
    let (scenario, file) = Scenario::load(&opts.scenario)?;
    let mut setup = scenario.setup();
    if let Some(t) = opts.until {
        if !(t.is_finite() && t > setup.state.time) {
            bail!(
                "--until {t}: must be later than the scenario's start time {} s",
                setup.state.time
            );
        }
        setup.end_time = t;
    }
    prepare_output_dir(&opts.out)?;
    let threads = opts.threads.unwrap_or_else(rayon::current_num_threads);
    let mut stream = Broadcaster::new();
    let every = Delivery::Every { capacity: 256 };
    let mut consumers = vec![
        (
            "steps.csv",
            stream.attach(
                "steps",
                Box::new(StepLog::create(&opts.out.join("steps.csv"))?),
                every,
            ),
        ),
        (
            "probes.csv",
            stream.attach(
                "probes",
                Box::new(ProbeLog::create(&opts.out.join("probes.csv"))?),
                every,
            ),
        ),
        (
            "summary.json",
            stream.attach(
                "summary",
                Box::new(SummaryWriter::new(
                    &opts.out,
                    &scenario.name,
                    &file,
                    threads,
                )),
                every,
            ),
        ),
    ];
    if opts.particle_frames {
        let writer = ParticleFrames::create(&opts.out.join("particles"))?;
        consumers.push((
            "particles/",
            stream.attach("particles", Box::new(writer), every),
        ));
    }
    for (name, consumer) in extra(&scenario, &setup)? {
        consumers.push((name, stream.attach(name, consumer, every)));
    }
    if opts.progress {
        consumers.push((
            "progress",
            stream.attach(
                "progress",
                Box::new(Progress::new(setup.state.time, setup.end_time)),
                every,
            ),
        ));
    }
    let stop = Arc::new(AtomicBool::new(false));
    let sim = Simulation::new(setup);
    let (simulation, end) = sim
        .spawn(stream, stop, opts.threads)
        .join()
        .map_err(|_| anyhow::anyhow!("the solver thread panicked"))?;
    for (name, handle) in consumers {
        handle
            .join()
            .map_err(|_| anyhow::anyhow!("the {name} writer panicked"))?
            .with_context(|| format!("writing {name}"))?;
    }
    Ok(RunReport { end, simulation })
}

/// The run's outcome as a process result: a failed run is an error.
pub fn outcome_result(end: &RunEnd, out: &std::path::Path) -> anyhow::Result<()> {
    match &end.outcome {
        Outcome::Completed => Ok(()),
        Outcome::Stopped { reason } => bail!(
            "run stopped: {reason}; outputs written so far are in {}",
            out.display()
        ),
        Outcome::Failed { error, .. } => bail!(
            "the solver failed: {error}\nthe outputs written so far and the last good state (last_good_state.csv) are in {}",
            out.display()
        ),
    }
}
