//! `sediment-mps run`: a scenario headless, into an output folder, with a progress bar,
//! in the dimension the scenario has (one run path over [`Dimension`]). The CLI is a thin
//! layer over this.

use crate::checkpoint::{Checkpoint, CheckpointPlan};
use crate::dimension::{Dimension, ExtraConsumer};
use crate::output::{
    BodyLog, ParticleFrames, PressureProbeLog, ProbeLog, StepLog, SummaryWriter, prepare_output_dir,
};
use crate::scenario::Scenario;
use crate::simulation::Simulation;
use crate::solver::StepStats;
use crate::space::Vector;
use crate::stream::{Consumer, Outcome, RunEnd};
use crate::vtk::VtkWriter;
use crate::wiring::Wiring;
use anyhow::{Context, bail};
use glam::{DVec2, DVec3};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

#[derive(Clone, Default)]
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
    /// Record the run into this Rerun file.
    pub rrd: Option<PathBuf>,
    /// With `rrd`: velocity arrows too.
    pub rrd_arrows: bool,
    /// Write a VTK series (`.vtu` per frame, `particles.pvd`) into this folder.
    pub vtk: Option<PathBuf>,
    /// Write a checkpoint into `out/checkpoints/` every this many simulated seconds.
    pub checkpoint_every: Option<f64>,
    /// Continue from this checkpoint instead of starting the scenario.
    pub resume: Option<PathBuf>,
    /// Reseed the random placement of the scenario's mixture blocks
    /// ([`Scenario::reseed_text`]): one member of an ensemble of dumps.
    pub seed: Option<u64>,
    /// Run at this many times the scenario's resolution ([`Scenario::refine_text`]).
    pub refine: Option<u32>,
    /// Run under this named scheme ([`crate::scenario::scheme::with_scheme_text`]): the
    /// file's own scheme settings out, the scheme's preset in.
    pub scheme: Option<String>,
    /// Set from outside (Ctrl-C, SIGTERM) to stop the run cleanly.
    pub stop: Option<Arc<AtomicBool>>,
}

/// Progress on stderr: a bar on a terminal, a line every tenth of the run elsewhere (CI logs).
struct ProgressLine {
    bar: Option<ProgressBar>,
    t0: f64,
    t1: f64,
    started: Instant,
    next_line: u32,
    steps: u64,
}

impl ProgressLine {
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

    fn step(&mut self, s: &StepStats) {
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
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// A run's progress line, in either dimension (its summary prints the probes and the
/// analyses at the end: [`SummaryWriter::reporting`]).
struct Progress(ProgressLine);

impl<V: Vector> Consumer<V> for Progress {
    fn on_step(&mut self, s: &StepStats) -> anyhow::Result<()> {
        self.0.step(s);
        Ok(())
    }
    fn on_frame(&mut self, _frame: &crate::stream::Frame<V>) -> anyhow::Result<()> {
        Ok(())
    }
    fn on_end(&mut self, _end: &RunEnd<V>) -> anyhow::Result<()> {
        self.0.finish();
        Ok(())
    }
}

/// What a finished run hands back.
pub struct RunReport<V: Vector = DVec2> {
    pub end: Arc<RunEnd<V>>,
    pub simulation: Simulation<V>,
}

/// A finished run of either dimension.
pub enum Report {
    Plane(RunReport<DVec2>),
    Space(RunReport<DVec3>),
}

impl Report {
    pub fn outcome(&self) -> &Outcome {
        match self {
            Report::Plane(r) => &r.end.outcome,
            Report::Space(r) => &r.end.outcome,
        }
    }

    /// The one line a finished run prints: its steps, time and wall time.
    pub fn end_line(&self) -> String {
        fn line<V: Vector>(e: &RunEnd<V>) -> String {
            format!(
                "{} steps to t = {:.4} s in {:.2} s wall time ({:.2} ms/step)",
                e.steps, e.time, e.wall_seconds, e.timings.ms_per_step
            )
        }
        match self {
            Report::Plane(r) => line(&r.end),
            Report::Space(r) => line(&r.end),
        }
    }

    /// What `figures` wrote for a run of this dimension ([`Dimension::FIGURES`]).
    pub fn figures_written(&self) -> &'static str {
        match self {
            Report::Plane(_) => DVec2::FIGURES,
            Report::Space(_) => DVec3::FIGURES,
        }
    }

    /// The 2-D run, or an error for a 3-D one.
    pub fn into_plane(self) -> anyhow::Result<RunReport<DVec2>> {
        match self {
            Report::Plane(r) => Ok(r),
            Report::Space(_) => bail!("a 3-D run where a 2-D one was expected"),
        }
    }
}

/// The consumers a caller adds to a run, made for the dimension the scenario has once the
/// output folder is known to be writable.
pub trait Extras {
    fn consumers<V: Dimension>(
        self,
        scenario: &Scenario,
        setup: &crate::scenario::Setup<V>,
    ) -> anyhow::Result<Vec<ExtraConsumer<V>>>;
}

/// No consumers beyond the run's own outputs.
impl Extras for () {
    fn consumers<V: Dimension>(
        self,
        _: &Scenario,
        _: &crate::scenario::Setup<V>,
    ) -> anyhow::Result<Vec<ExtraConsumer<V>>> {
        Ok(Vec::new())
    }
}

/// The figures `figures` draws ([`Dimension::figures`]), into `out`.
pub struct Figures {
    pub out: PathBuf,
    pub frames_fps: Option<f64>,
}

impl Extras for Figures {
    fn consumers<V: Dimension>(
        self,
        _: &Scenario,
        _: &crate::scenario::Setup<V>,
    ) -> anyhow::Result<Vec<ExtraConsumer<V>>> {
        V::figures(&self.out, self.frames_fps)
    }
}

/// Loads the scenario, checks the output folder, runs, and writes `steps.csv`,
/// `probes.csv`, `summary.json` and the final (or last good) state into `out`, with the
/// series of the scenario's dimension ([`Dimension::attach_series`]), and what the
/// options ask for: a Rerun recording, a VTK series, the particles of every frame and
/// checkpoints, from which `--resume` continues bit for bit.
pub fn run(opts: &RunOptions) -> anyhow::Result<Report> {
    run_with(opts, ())
}

/// As [`run`], with more consumers on the stream (`extras`).
pub fn run_with(opts: &RunOptions, extras: impl Extras) -> anyhow::Result<Report> {
    Ok(match load(opts)? {
        Loaded::Plane(run) => Report::Plane(run_loaded(run, opts, extras)?),
        Loaded::Space(run) => Report::Space(run_loaded(run, opts, extras)?),
    })
}

/// `figures`: the run of `opts` with its figures ([`Figures`]) into `opts.out` and, for
/// the paper's case as it ships (`paper_case`, neither resumed nor put under a scheme)
/// while the default scheme is not the paper's, the same case under the default scheme
/// beside it in `out/default-scheme/` (without the recordings asked for: they are the
/// shipped run's), so that the two can be compared. Each run with the options it ran
/// with; a run that fails stops the list there.
pub fn figures(
    opts: RunOptions,
    frames_fps: Option<f64>,
    paper_case: bool,
) -> anyhow::Result<Vec<(Report, RunOptions)>> {
    use crate::scenario::scheme::{DEFAULT_SCHEME, PAPER_SCHEME};
    let beside = (paper_case
        && opts.resume.is_none()
        && opts.scheme.is_none()
        && DEFAULT_SCHEME != PAPER_SCHEME)
        .then(|| RunOptions {
            out: opts.out.join("default-scheme"),
            scheme: Some(DEFAULT_SCHEME.into()),
            rrd: None,
            vtk: None,
            ..opts.clone()
        });
    let mut ran = Vec::new();
    for opts in std::iter::once(opts).chain(beside) {
        let figures = Figures {
            out: opts.out.clone(),
            frames_fps,
        };
        let report = run_with(&opts, figures)?;
        let failed = !matches!(report.outcome(), Outcome::Completed);
        ran.push((report, opts));
        if failed {
            break;
        }
    }
    Ok(ran)
}

/// As [`run`], for a command whose other outputs read 2-D runs only (`command` names it
/// in the error a 3-D scenario gets).
pub fn run_plane(opts: &RunOptions, command: &str) -> anyhow::Result<RunReport<DVec2>> {
    match load(opts)? {
        Loaded::Plane(run) => run_loaded(run, opts, ()),
        Loaded::Space(run) => match run.scenario.require_2d(&run.file, command) {
            Err(e) => Err(e.into()),
            Ok(()) => bail!("{command}: {} is not a 2-D scenario", run.file),
        },
    }
}

/// The one run path of both dimensions.
fn run_loaded<V: Dimension>(
    run: LoadedRun<V>,
    opts: &RunOptions,
    extras: impl Extras,
) -> anyhow::Result<RunReport<V>> {
    let history = run.prepare_output(opts)?;
    let threads = opts.threads.unwrap_or_else(rayon::current_num_threads);
    let out = &opts.out;
    let resumed = history.is_some();
    let mut wiring = Wiring::<V>::new();
    attach_series(&mut wiring, out, resumed)?;
    V::attach_series(&mut wiring, out, resumed, &run.scenario.name)?;
    wiring.attach(
        "bodies.csv",
        Box::new(BodyLog::new(&out.join("bodies.csv"), resumed)),
    );
    wiring.attach(
        crate::figures::body_motion::FILE,
        Box::new(crate::figures::body_motion::BodyMotionFigure::new(out)),
    );
    let summary = SummaryWriter::<V, V::Analyses>::new(out, &run.scenario.name, &run.file, threads)
        .reporting(opts.progress);
    let summary = match history.as_ref() {
        Some(h) => summary.with_history(h.clone()),
        None => summary,
    };
    wiring.attach("summary.json", Box::new(summary));
    if let Some(path) = &opts.rrd {
        wiring.attach("Rerun recording", V::recorder(path, opts.rrd_arrows)?);
    }
    if let Some(dir) = &opts.vtk {
        wiring.attach(
            "VTK series",
            Box::new(VtkWriter::create(dir, history.as_ref())?),
        );
    }
    if opts.particle_frames {
        let writer = ParticleFrames::create(&out.join("particles"), history.as_ref())?;
        wiring.attach("particles/", Box::new(writer));
    }
    for (name, consumer) in extras.consumers(&run.scenario, &run.setup)? {
        wiring.attach(name, consumer);
    }
    if opts.progress {
        let progress = Progress(ProgressLine::new(run.setup.state.time, run.setup.end_time));
        wiring.attach("progress", Box::new(progress));
    }
    let (simulation, end) = run.spawn(opts, wiring)?;
    Ok(RunReport { end, simulation })
}

/// The series every run writes in either dimension: `steps.csv`, `probes.csv` and
/// `pressure_probes.csv` (`resumed`: appended to the first part's, [`History::keep`]).
///
/// [`History::keep`]: crate::output::History::keep
fn attach_series<V: Vector>(
    wiring: &mut Wiring<V>,
    out: &Path,
    resumed: bool,
) -> anyhow::Result<()> {
    wiring.attach(
        "steps.csv",
        Box::new(StepLog::create(&out.join("steps.csv"), resumed)?),
    );
    wiring.attach(
        "probes.csv",
        Box::new(ProbeLog::create(&out.join("probes.csv"), resumed)?),
    );
    wiring.attach(
        "pressure_probes.csv",
        Box::new(PressureProbeLog::new(
            &out.join("pressure_probes.csv"),
            resumed,
        )),
    );
    Ok(())
}

/// A scenario ready to run: its text and label, the parsed scenario, and its setup with
/// the options' seed, checkpoint and end time applied.
struct LoadedRun<V: Vector> {
    text: String,
    file: String,
    scenario: Scenario,
    setup: crate::scenario::Setup<V>,
    /// The scenario's start: frames fall on its grid also for a resumed run.
    time_origin: f64,
}

impl<V: Vector> LoadedRun<V> {
    /// Makes the output folder and writes the scenario as it runs beside its outputs (to
    /// reproduce the run, and for `figures --from-run`); for a run resumed into the folder
    /// its first part wrote, cuts that part's series at the resume and returns what they
    /// keep.
    fn prepare_output(&self, opts: &RunOptions) -> anyhow::Result<Option<crate::output::History>> {
        prepare_output_dir(&opts.out)?;
        let scenario_copy = opts.out.join(crate::replay::SCENARIO_FILE);
        std::fs::write(&scenario_copy, &self.text)
            .with_context(|| format!("cannot write {}", scenario_copy.display()))?;
        if opts.resume.is_none() {
            return Ok(None);
        }
        let start = self.setup.state.time;
        let again =
            crate::simulation::frame_at_start(self.time_origin, self.setup.output_interval, start);
        Ok(Some(crate::output::History::keep(&opts.out, start, again)?))
    }

    /// Runs the solver thread with checkpoints into `out/checkpoints/`, feeding `wiring`'s
    /// consumers, and waits for it and them.
    fn spawn(
        self,
        opts: &RunOptions,
        wiring: Wiring<V>,
    ) -> anyhow::Result<(Simulation<V>, Arc<RunEnd<V>>)> {
        let stop = opts
            .stop
            .clone()
            .unwrap_or_else(|| Arc::new(AtomicBool::new(false)));
        let end_time = self.setup.end_time;
        let mut sim = Simulation::new(self.setup);
        sim.time_origin = self.time_origin;
        sim.checkpoints = Some(CheckpointPlan {
            dir: opts.out.join("checkpoints"),
            every: opts.checkpoint_every,
            scenario_file: self.file,
            scenario_toml: self.text,
            end_time,
        });
        let (stream, consumers) = wiring.finish();
        let ran = sim
            .spawn(stream, stop, opts.threads)
            .join()
            .map_err(|_| anyhow::anyhow!("the solver thread panicked"))?;
        consumers.join()?;
        Ok(ran)
    }
}

/// The scenario text `run` runs for `spec` (a file or a built-in name), reseeded, put under
/// a scheme and refined as asked, in that order (refined last, so that `--refine K`
/// multiplies the wall layers the run has, the scheme's where one is named), with the name
/// its errors give it.
pub fn scenario_text(
    spec: &str,
    seed: Option<u64>,
    refine: Option<u32>,
    scheme: Option<&str>,
) -> anyhow::Result<(String, String)> {
    let (mut text, mut file) = Scenario::load_text(spec)?;
    if let Some(seed) = seed {
        text = Scenario::reseed_text(&text, &file, seed)?;
        file = format!("{file} with --seed {seed}");
    }
    if let Some(name) = scheme {
        text = crate::scenario::scheme::with_scheme_text(&text, &file, name)?;
        file = format!("{file} with --scheme {name}");
    }
    if let Some(k) = refine {
        text = Scenario::refine_text(&text, &file, k)?;
        file = format!("{file} with --refine {k}");
    }
    Ok((text, file))
}

/// A loaded run of the dimension its scenario (or checkpoint) has.
enum Loaded {
    Plane(LoadedRun<DVec2>),
    Space(LoadedRun<DVec3>),
}

/// The scenario, parsed once, and its setup in the scenario's dimensions, with the
/// options' checkpoint and end time applied.
fn load(opts: &RunOptions) -> anyhow::Result<Loaded> {
    if opts.seed.is_some() && opts.resume.is_some() {
        bail!("--seed and --resume: a resumed run keeps the seeds it started with");
    }
    if opts.refine.is_some() && opts.resume.is_some() {
        bail!("--refine and --resume: a resumed run keeps the resolution it started with");
    }
    if opts.scheme.is_some() && opts.resume.is_some() {
        bail!("--scheme and --resume: a resumed run keeps the scheme it started with");
    }
    if let Some(e) = opts.checkpoint_every
        && !(e.is_finite() && e > 0.0)
    {
        bail!("--checkpoint-every {e}: must be a positive number of seconds");
    }
    if let Some(path) = &opts.resume {
        return Ok(match crate::checkpoint::dimensions_of(path)? {
            3 => Loaded::Space(LoadedRun::resumed(path, opts)?),
            _ => Loaded::Plane(LoadedRun::resumed(path, opts)?),
        });
    }
    let (text, file) = scenario_text(
        &opts.scenario,
        opts.seed,
        opts.refine,
        opts.scheme.as_deref(),
    )?;
    let scenario = Scenario::from_toml(&text, &file)?;
    Ok(match scenario.dimensions {
        3 => Loaded::Space(LoadedRun::new(text, file, scenario, None, opts)?),
        _ => Loaded::Plane(LoadedRun::new(text, file, scenario, None, opts)?),
    })
}

impl<V: Vector> LoadedRun<V> {
    /// The run a checkpoint continues.
    fn resumed(path: &Path, opts: &RunOptions) -> anyhow::Result<Self> {
        let ck = Checkpoint::<V>::load_in(path)?;
        let file = format!(
            "{} (from the checkpoint {})",
            ck.scenario_file,
            path.display()
        );
        let scenario = Scenario::from_toml(&ck.scenario_toml, &file)?;
        Self::new(
            ck.scenario_toml,
            file,
            scenario,
            Some((ck.state, ck.end_time)),
            opts,
        )
    }

    fn new(
        text: String,
        file: String,
        scenario: Scenario,
        resumed: Option<(crate::solver::State<V>, f64)>,
        opts: &RunOptions,
    ) -> anyhow::Result<Self> {
        let mut setup = scenario.setup_in::<V>();
        let time_origin = setup.state.time;
        if let Some((state, end_time)) = resumed {
            setup.state = state;
            setup.end_time = end_time;
        }
        if let Some(t) = opts.until {
            if !(t.is_finite() && t > setup.state.time) {
                bail!(
                    "--until {t}: must be later than the start time {} s",
                    setup.state.time
                );
            }
            setup.end_time = t;
        }
        Ok(LoadedRun {
            text,
            file,
            scenario,
            setup,
            time_origin,
        })
    }
}

/// The run's outcome as a process result: a failed run is an error.
pub fn outcome_result(outcome: &Outcome, out: &std::path::Path) -> anyhow::Result<()> {
    match outcome {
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
