//! The `sediment-mps` command line: a thin layer over the library.

use clap::{Parser, Subcommand};
use sediment_mps::headless::{self, RunOptions};
use sediment_mps::scenario::{BUILTIN, Scenario};
#[cfg(feature = "window")]
use sediment_mps::viewer::ViewOptions;
#[cfg(feature = "window")]
use sediment_mps::viewer::session::SessionOptions;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

#[derive(Parser)]
#[command(
    name = "sediment-mps",
    version,
    about = "Dumped sediment in water: the two-phase MPS model of Gotoh & Fredsøe (2000)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Outputs and run control shared by `run` and `figures`.
#[derive(clap::Args, Clone)]
struct RunFlags {
    /// End time in seconds of simulated time (default: the scenario's time.end, or the
    /// interrupted run's for --resume).
    #[arg(long)]
    until: Option<f64>,
    /// Solver threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Also write a VTK series for ParaView (a .vtu per frame and particles.pvd) into DIR.
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
    /// Write a checkpoint into OUT/checkpoints/ every T seconds of simulated time.
    #[arg(long, value_name = "T")]
    checkpoint_every: Option<f64>,
    /// Also record the run for the Rerun viewer into FILE (.rrd; open it with `rerun FILE`).
    #[arg(long, value_name = "FILE")]
    rrd: Option<PathBuf>,
    /// Put velocity arrows into the recording too.
    #[arg(long, requires = "rrd")]
    rrd_arrows: bool,
    /// Continue from a checkpoint (the scenario comes from it).
    #[arg(long, value_name = "FILE", conflicts_with = "scenario")]
    resume: Option<PathBuf>,
    /// Reseed the random placement of the sediment: the k-th mixture block gets seed N + k
    /// (the copy of the scenario written beside the outputs has the new seeds). Runs with
    /// seeds 1, 2, 3, … make an ensemble of equally likely dumps.
    #[arg(long, value_name = "N", conflicts_with = "resume")]
    seed: Option<u64>,
    /// Run at K times the resolution: d0 ÷ K, K times the wall layers, the geometry,
    /// probes and times unchanged (the copy of the scenario beside the outputs has them).
    #[arg(long, value_name = "K", conflicts_with = "resume")]
    refine: Option<u32>,
    /// Run under this named scheme (assets/schemes/): the file's own scheme settings are
    /// taken out and the scheme's preset fills them (`check` lists the schemes' fields).
    #[arg(long, value_name = "NAME", conflicts_with = "resume")]
    scheme: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario headless and write its logs and probe series into a folder.
    Run(RunArgs),
    /// Run a scenario and draw the paper's figures: fig1.png, fig2.png (snapshots with the
    /// eddies), fig4.png and fig4.csv (probe concentrations), eddies.csv.
    Figures(FiguresArgs),
    /// Open a window and watch the scenario run live (pan, zoom, colour modes, plots,
    /// parameters, screenshots and Rerun recordings).
    #[cfg(feature = "window")]
    View(ViewArgs),
    /// Run an ensemble of dumps, one per seed (N at a time), and aggregate their series
    /// into mean and 10/50/90 % bands (ensemble.csv, ensemble.json, figures). Resumable.
    Ensemble(EnsembleArgs),
    /// Sweep scenario fields: `sweep SWEEP.toml --out DIR` runs one job per point (a
    /// local pool, resumable) and writes DIR/sweep.csv; `sweep collect DIR` rewrites the
    /// table from what is there.
    Sweep(SweepArgs),
    /// Run one case at several resolutions (`--refine 1,2,4`, one after another, each into
    /// DIR/refine-K/) and tabulate its engineering numbers per level with the differences
    /// between levels (convergence.csv, convergence.json) and the bed front x(t) per level
    /// (convergence.png). Resumable.
    Convergence(ConvergenceArgs),
    /// Run the benchmark cases against their references and write validation.json,
    /// report.md and a plot per case into a folder; exits non-zero if a case fails (a
    /// known gap of the model, shown as such, does not).
    Validate(ValidateArgs),
    /// Check a scenario file and print its particle counts and the numerical settings a
    /// run will use, with where each came from (the file or its scheme).
    Check {
        scenario: Option<String>,
        /// Check it at K times its resolution, as `run --refine K` would run it.
        #[arg(long, value_name = "K")]
        refine: Option<u32>,
    },
    /// List the built-in scenarios.
    Scenarios,
    /// Time a stretch of steps of a scenario and print each stage's cost in ms per step and
    /// µs per particle-step (nothing is written unless --json is given).
    Profile(ProfileArgs),
    /// Write the README's tables from the committed captures (validation, cost by stage,
    /// side by side); with --check write nothing and list every table and quoted number of
    /// the prose that disagrees with its capture (non-zero exit if any).
    Tables {
        #[arg(long)]
        check: bool,
        /// The repository's root.
        #[arg(long, default_value = ".")]
        root: PathBuf,
    },
}

#[derive(clap::Args)]
struct ProfileArgs {
    /// Scenario file (TOML) or built-in name; default: the paper's case.
    scenario: Option<String>,
    /// Run to T seconds of simulated time first, untimed (the timed steps start there).
    #[arg(long, value_name = "T", default_value_t = 0.0)]
    from: f64,
    /// Timed steps.
    #[arg(long, value_name = "N", default_value_t = 50)]
    steps: usize,
    /// At K times the resolution, as `run --refine K`.
    #[arg(long, value_name = "K")]
    refine: Option<u32>,
    /// Under this named scheme, as `run --scheme NAME`.
    #[arg(long, value_name = "NAME")]
    scheme: Option<String>,
    /// Solver threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Reorder the particle arrays into cell order every N steps instead of the solver's
    /// 20 (0 = never), to measure what the ordering saves.
    #[arg(long, value_name = "N")]
    reorder_every: Option<u32>,
    /// Shuffle the particle arrays before the timed steps (the worst order, which a long
    /// run's mixing tends towards), to measure what the ordering by cell is worth.
    #[arg(long)]
    shuffle: bool,
    /// Also write the report as JSON into FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Scenario file (TOML) or built-in name; default: the paper's case.
    scenario: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "captures/run")]
    out: PathBuf,
    /// Also write every frame's particles as CSV into OUT/particles/.
    #[arg(long)]
    particles: bool,
    #[command(flatten)]
    flags: RunFlags,
}

#[derive(clap::Args)]
struct EnsembleArgs {
    /// Scenario file (TOML) or built-in name with a mixture block; default: the paper's case.
    scenario: Option<String>,
    /// Seeds: N, N-M or a list of them ("1-16", "1,3,5", "1-4,9").
    #[arg(long, default_value = "1-16")]
    seeds: String,
    /// Runs at a time, each on one solver thread (default: one per core).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Run every seed at K times the resolution.
    #[arg(long, value_name = "K")]
    refine: Option<u32>,
    /// End time in seconds of simulated time (default: the scenario's time.end).
    #[arg(long)]
    until: Option<f64>,
    /// Output folder: DIR/seed-N/ per seed, the aggregates at its top.
    #[arg(long, default_value = "captures/ensemble")]
    out: PathBuf,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args)]
struct ValidateArgs {
    /// Run every case under this scheme alone (the case files' own scheme settings taken
    /// out): a preset of assets/schemes/ (gotoh-fredsoe-2000, quiet-4d0, quiet-calibrated,
    /// constraint-projection, constraint-projection-hexagonal).
    #[arg(long, value_name = "NAME")]
    scheme: Option<String>,
    /// Set a scenario field in every case (after --scheme), e.g.
    /// --set stabilization.pressure_repulsion=0.5; repeat it for more fields.
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    sets: Vec<String>,
    /// Coarse, short versions of the cases (minutes on two cores; what the tests run).
    #[arg(long)]
    quick: bool,
    /// Run only these cases (repeat it); default: all.
    #[arg(long = "case", value_name = "ID")]
    cases: Vec<String>,
    /// Re-run the --case cases into the report already in --out (made with the same
    /// --quick, --scheme and --set) and keep its other cases' results, so that one case of
    /// a long full run can be run again alone.
    #[arg(long)]
    update: bool,
    /// Cases run at a time (default 1); the cores are shared between them.
    #[arg(long, value_name = "N", default_value_t = 1)]
    jobs: usize,
    /// Solver threads per case (default: the cores over the jobs).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder.
    #[arg(long, default_value = "captures/validation")]
    out: PathBuf,
    /// Run nothing: write report.md, summary-table.md and the plots again from
    /// --out's validation.json.
    #[arg(long, conflicts_with_all = ["update", "cases", "quick", "scheme", "sets"])]
    rewrite: bool,
    /// Fail where a case or a reading ranks below its verdict in this earlier
    /// validation.json of the same mode (pass > known gap > fail > error), e.g. a pass
    /// that became a known gap: captures/validation-quick/validation.json for --quick.
    #[arg(long, value_name = "FILE", conflicts_with = "rewrite")]
    baseline: Option<PathBuf>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args)]
struct ConvergenceArgs {
    /// Scenario file (TOML) or built-in name; default: the paper's case.
    scenario: Option<String>,
    /// The refinement factors, coarsest first: d0 ÷ K at each level.
    #[arg(long, value_name = "K,K,...", default_value = "1,2,4")]
    refine: String,
    /// End time in seconds of simulated time (default: the scenario's time.end).
    #[arg(long)]
    until: Option<f64>,
    /// Solver threads of each run (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder: DIR/refine-K/ per level, the table and the figure at its top.
    #[arg(long, default_value = "captures/convergence")]
    out: PathBuf,
    /// Every level under this named scheme, as `run --scheme NAME`.
    #[arg(long)]
    scheme: Option<String>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// The sweep file: a scenario and the values to vary.
    #[arg(required = true, value_name = "SWEEP.toml")]
    sweep: Option<PathBuf>,
    /// Output folder: DIR/point-NNN/ per point, DIR/sweep.csv.
    #[arg(long, default_value = "captures/sweep")]
    out: PathBuf,
    /// Runs at a time, each on one solver thread (default: one per core; with Slurm: no
    /// limit but the cluster's, else at most N tasks of the array at once).
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Where the points run: `local` (a pool on this machine) or `slurm` (one job array,
    /// submitted with sbatch; the job id is printed).
    #[arg(long, value_enum, default_value_t = Scheduler::Local)]
    scheduler: Scheduler,
    /// With --scheduler slurm: wait for the job array to end (polling squeue), then write
    /// the table.
    #[arg(long)]
    wait: bool,
    /// With --scheduler slurm: one more option for sbatch (repeat it), for example
    /// --sbatch-arg=--partition=long --sbatch-arg=--time=2:00:00.
    #[arg(long, value_name = "OPTION", allow_hyphen_values = true)]
    sbatch_arg: Vec<String>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

#[derive(clap::Subcommand)]
enum SweepAction {
    /// Write DIR/sweep.csv from the point folders in DIR.
    Collect {
        #[arg(value_name = "DIR")]
        dir: PathBuf,
    },
    /// Run point N of the sweep in DIR from its folder: what each task of a Slurm job array
    /// runs.
    RunPoint {
        #[arg(value_name = "DIR")]
        dir: PathBuf,
        #[arg(value_name = "N")]
        id: usize,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Scheduler {
    Local,
    Slurm,
}

#[derive(clap::Args)]
struct FiguresArgs {
    /// Scenario file (TOML) or built-in name; default: the paper's case.
    scenario: Option<String>,
    /// Output folder.
    #[arg(long, default_value = "captures")]
    out: PathBuf,
    /// Also write a PNG frame every 1/FPS seconds of simulated time into OUT/frames/.
    #[arg(long, value_name = "FPS")]
    frames: Option<f64>,
    /// Draw the figures from the frames of a finished run instead of running the case:
    /// DIR is the output folder of `sediment-mps run --particles`.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "resume", "rrd", "vtk", "checkpoint_every", "until"])]
    from_run: Option<PathBuf>,
    #[command(flatten)]
    flags: RunFlags,
}

#[cfg(feature = "window")]
#[derive(clap::Args)]
struct ViewArgs {
    /// Scenario file (TOML) or built-in name; default: the paper's case.
    scenario: Option<String>,
    /// Folder for screenshots and recordings.
    #[arg(long, default_value = "captures")]
    out: PathBuf,
    /// Solver threads (default: all cores but one, which the window draws on).
    #[arg(long)]
    threads: Option<usize>,
    /// Start paused (at the initial state).
    #[arg(long)]
    paused: bool,
    /// Run in real time (simulated time no faster than the clock) instead of as fast
    /// as possible.
    #[arg(long)]
    realtime: bool,
    /// Simulated seconds between the frames the window gets.
    #[arg(long, default_value_t = 0.005, value_name = "T")]
    frame_interval: f64,
    /// Frames kept for scrubbing back (a 3-D window keeps fewer where they would pass 1 GiB).
    #[arg(long, default_value_t = 400)]
    history: usize,
    /// Most window frames per second while the solver runs and nothing is touched (input
    /// repaints at once): the solver makes new frames several times a second, and on a
    /// software renderer each paint takes processor time from it.
    #[arg(long, default_value_t = 30.0, value_name = "FPS")]
    max_fps: f64,
    /// Close after N painted frames and print the window's and the solver's rates.
    #[arg(long, value_name = "N")]
    exit_after_frames: Option<u64>,
    /// Close when the run ends and print the window's and the solver's rates.
    #[arg(long)]
    exit_at_end: bool,
    /// End time in seconds of simulated time (default: the scenario's time.end).
    #[arg(long)]
    until: Option<f64>,
    /// With --exit-after-frames or --exit-at-end: save a screenshot of the window first.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// Reseed the random placement of the sediment, as `run --seed N` does.
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Load every scenario at K times its resolution, as `run --refine K` does.
    #[arg(long, value_name = "K")]
    refine: Option<u32>,
}

fn main() -> ExitCode {
    quiet_vulkan_device_select_when_headless();
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// Mesa's Vulkan device-select layer (an implicit layer of `mesa-vulkan-drivers`) looks for
/// a Wayland compositor when the renderer starts and, on a machine with no session at all,
/// prints "error: XDG_RUNTIME_DIR is invalid or not set in the environment." to stderr,
/// twice, though nothing is wrong: a headless run needs no display. With no display of any
/// kind there is nothing for the layer to match the device to, so it is switched off (its
/// own `NODEVICE_SELECT`); wgpu chooses the adapter as before. A user's own setting wins.
fn quiet_vulkan_device_select_when_headless() {
    let unset = |k: &str| std::env::var_os(k).is_none_or(|v| v.is_empty());
    if [
        "WAYLAND_DISPLAY",
        "DISPLAY",
        "XDG_RUNTIME_DIR",
        "NODEVICE_SELECT",
    ]
    .iter()
    .all(|k| unset(k))
    {
        // SAFETY: the first thing `main` does, before any other thread exists.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

const DEFAULT: &str = sediment_mps::scenario::DEFAULT;

/// Ctrl-C and SIGTERM set this; the solver then stops after its step, the outputs are
/// closed and a last checkpoint is written.
fn stop_on_signals() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, stop.clone())?;
    }
    Ok(stop)
}

fn run_options(scenario: Option<String>, out: &std::path::Path, f: RunFlags) -> RunOptions {
    RunOptions {
        scenario: scenario.unwrap_or_else(|| DEFAULT.to_string()),
        until: f.until,
        out: out.to_path_buf(),
        threads: f.threads,
        progress: !f.quiet,
        vtk: f.vtk,
        rrd: f.rrd,
        rrd_arrows: f.rrd_arrows,
        checkpoint_every: f.checkpoint_every,
        resume: f.resume,
        seed: f.seed,
        refine: f.refine,
        scheme: f.scheme,
        stop: stop_on_signals().ok(),
        ..Default::default()
    }
}

fn real_main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run(args) => run(args),
        Command::Figures(args) => figures(args),
        Command::Ensemble(args) => ensemble(args),
        Command::Sweep(args) => sweep(args),
        Command::Convergence(args) => convergence(args),
        Command::Validate(args) => validate(args),
        #[cfg(feature = "window")]
        Command::View(args) => view(args),
        Command::Check { scenario, refine } => print_to_stdout(&sediment_mps::check::report(
            scenario.as_deref().unwrap_or(DEFAULT),
            refine,
        )?),
        Command::Profile(args) => profile(args),
        Command::Tables { check, root } => tables(check, &root),
        Command::Scenarios => {
            let mut out = String::new();
            for (name, text) in BUILTIN {
                let sc = Scenario::from_toml(text, name)?;
                out += &format!("{name:20} {}\n", sc.name);
            }
            print_to_stdout(&out)
        }
    }
}

fn tables(check: bool, root: &std::path::Path) -> anyhow::Result<()> {
    use sediment_mps::tables;
    if check {
        let problems = tables::check(root);
        for p in &problems {
            eprintln!("{p}");
        }
        anyhow::ensure!(
            problems.is_empty(),
            "{} disagreement(s) between the prose and the captures",
            problems.len()
        );
        println!(
            "the tables and {} quoted numbers agree with their captures",
            tables::CLAIMS.len()
        );
        return Ok(());
    }
    for w in tables::write(root)? {
        println!("wrote {w}");
    }
    Ok(())
}

/// Writes a listing to stdout; a reader that stops early (`check FILE | head`) is not an
/// error (println! would panic on the broken pipe).
fn print_to_stdout(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

fn profile(args: ProfileArgs) -> anyhow::Result<()> {
    use sediment_mps_core::profile::{ProfileOptions, profile};
    // The case `run` would run with the same options.
    let (text, file) = headless::scenario_text(
        args.scenario.as_deref().unwrap_or(DEFAULT),
        None,
        args.refine,
        args.scheme.as_deref(),
    )?;
    let sc = Scenario::from_toml(&text, &file)?;
    anyhow::ensure!(args.steps >= 1, "--steps must be 1 or more");
    anyhow::ensure!(
        args.from.is_finite() && args.from >= 0.0,
        "--from must be a time of 0 s or more"
    );
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = args.threads {
        anyhow::ensure!(n >= 1, "--threads must be 1 or more");
        pool = pool.num_threads(n);
    }
    let opts = ProfileOptions {
        from: args.from,
        steps: args.steps,
        reorder_every: args.reorder_every,
        shuffle: args.shuffle,
    };
    let report = pool
        .build()?
        .install(|| profile(&sc, &opts))
        .map_err(|e| anyhow::anyhow!("{file}: {e}"))?;
    print!("{}", report.table());
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&report)? + "\n")
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    }
    Ok(())
}

fn validate(args: ValidateArgs) -> anyhow::Result<()> {
    use anyhow::Context as _;
    use sediment_mps::validate::{ValidateOptions, validate};
    use sediment_mps_core::validation::{Mode, Options};
    if args.rewrite {
        let report = sediment_mps::validate::rewrite(&args.out)?;
        eprintln!(
            "{} case(s) rewritten into {}",
            report.cases.len(),
            args.out.display()
        );
        return Ok(());
    }
    let sets = args
        .sets
        .iter()
        .map(|s| {
            s.split_once('=')
                .map(|(f, v)| (f.trim().to_string(), v.trim().to_string()))
                .ok_or_else(|| anyhow::anyhow!("--set {s}: write it FIELD=VALUE"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    anyhow::ensure!(args.jobs >= 1, "--jobs must be 1 or more");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = args.threads.unwrap_or((cores / args.jobs).max(1));
    anyhow::ensure!(threads >= 1, "--threads must be 1 or more");
    let baseline = args
        .baseline
        .as_deref()
        .map(|p| sediment_mps::validate::read_report(p).context("--baseline"))
        .transpose()?;
    let report = validate(&ValidateOptions {
        cases: Options {
            mode: if args.quick { Mode::Quick } else { Mode::Full },
            scheme: args.scheme,
            sets,
            threads,
        },
        only: args.cases,
        update: args.update,
        jobs: args.jobs,
        out: args.out.clone(),
        quiet: args.quiet,
    })?;
    eprintln!(
        "{} case(s) in {:.0} s: report in {}",
        report.cases.len(),
        report.wall_seconds,
        args.out.join("report.md").display()
    );
    anyhow::ensure!(
        report.failures == 0,
        "{} case(s) failed or did not run (see {})",
        report.failures,
        args.out.join("report.md").display()
    );
    match (&baseline, &args.baseline) {
        (Some(baseline), Some(path)) => {
            sediment_mps::validate::require_no_regressions(baseline, &report, path)
        }
        _ => Ok(()),
    }
}

fn run(args: RunArgs) -> anyhow::Result<()> {
    let RunArgs {
        scenario,
        out,
        particles,
        flags,
    } = args;
    let opts = RunOptions {
        particle_frames: particles,
        ..run_options(scenario, &out, flags)
    };
    let report = headless::run(&opts)?;
    eprintln!("{}; outputs in {}", report.end_line(), out.display());
    headless::outcome_result(report.outcome(), &out)
}

/// `--jobs N`, or one per core.
fn jobs_or_cores(jobs: Option<usize>) -> anyhow::Result<usize> {
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    anyhow::ensure!(jobs > 0, "--jobs must be 1 or more");
    Ok(jobs)
}

fn convergence(args: ConvergenceArgs) -> anyhow::Result<()> {
    use sediment_mps::convergence;
    let levels = convergence::parse_levels(&args.refine)?;
    let started = std::time::Instant::now();
    let table = convergence::run(&convergence::ConvergenceOptions {
        scenario: args.scenario.unwrap_or_else(|| DEFAULT.to_string()),
        levels,
        until: args.until,
        out: args.out.clone(),
        threads: args.threads,
        scheme: args.scheme,
        progress: !args.quiet,
        stop: stop_on_signals().ok(),
    })?;
    eprintln!(
        "{} levels in {:.1} s; the table in {}",
        table.levels.len(),
        started.elapsed().as_secs_f64(),
        args.out.join("convergence.csv").display()
    );
    Ok(())
}

fn ensemble(args: EnsembleArgs) -> anyhow::Result<()> {
    let seeds = sediment_mps::ensemble::parse_seeds(&args.seeds)?;
    let jobs = jobs_or_cores(args.jobs)?;
    let started = std::time::Instant::now();
    let results = sediment_mps::ensemble::run(&sediment_mps::ensemble::EnsembleOptions {
        scenario: args.scenario.unwrap_or_else(|| DEFAULT.to_string()),
        seeds,
        jobs,
        refine: args.refine,
        until: args.until,
        out: args.out.clone(),
        progress: !args.quiet,
        stop: stop_on_signals().ok(),
    })?;
    let failed: Vec<String> = results
        .iter()
        .filter(|r| !r.result.finished())
        .map(|r| format!("seed {}: {}", r.seed, r.result))
        .collect();
    eprintln!(
        "{} seeds in {:.1} s, {} at a time; aggregates in {}",
        results.len(),
        started.elapsed().as_secs_f64(),
        jobs,
        args.out.display()
    );
    anyhow::ensure!(
        failed.is_empty(),
        "{} of {} seeds did not finish (run again to resume them):\n{}",
        failed.len(),
        results.len(),
        failed.join("\n")
    );
    Ok(())
}

fn sweep(args: SweepArgs) -> anyhow::Result<()> {
    match &args.action {
        Some(SweepAction::Collect { dir }) => {
            let table = sediment_mps::sweep::collect(dir)?;
            eprintln!("table written: {}", table.display());
            return Ok(());
        }
        Some(SweepAction::RunPoint { dir, id }) => {
            let status = sediment_mps::sweep::run_point(dir, *id, stop_on_signals().ok());
            eprintln!("point {id}: {status}");
            anyhow::ensure!(status.finished(), "point {id} did not finish");
            return Ok(());
        }
        None => {}
    }
    let Some(file) = args.sweep.clone() else {
        anyhow::bail!("sweep SWEEP.toml --out DIR (or sweep collect DIR)");
    };
    if args.scheduler == Scheduler::Slurm {
        return sweep_slurm(&file, args);
    }
    anyhow::ensure!(
        !args.wait && args.sbatch_arg.is_empty(),
        "--wait and --sbatch-arg are for --scheduler slurm"
    );
    let jobs = jobs_or_cores(args.jobs)?;
    sediment_mps::sweep::run_all(&file, &args.out, jobs, !args.quiet, stop_on_signals().ok())
}

/// `sweep SWEEP.toml --scheduler slurm [--wait]`.
fn sweep_slurm(file: &std::path::Path, args: SweepArgs) -> anyhow::Result<()> {
    use sediment_mps::sweep::slurm;
    let opts = slurm::SlurmOptions {
        max_running: args.jobs,
        sbatch_args: args.sbatch_arg.clone(),
    };
    let stop = if args.wait {
        stop_on_signals().ok()
    } else {
        None
    };
    slurm::run(
        file,
        &args.out,
        &opts,
        args.wait,
        !args.quiet,
        stop.as_deref(),
    )
}

fn figures(args: FiguresArgs) -> anyhow::Result<()> {
    let FiguresArgs {
        scenario,
        out,
        frames,
        from_run,
        flags,
    } = args;
    if let Some(fps) = frames {
        anyhow::ensure!(
            fps.is_finite() && fps > 0.0,
            "--frames {fps}: must be a positive number of frames per second"
        );
    }
    if let Some(dir) = from_run {
        let written =
            sediment_mps::replay::from_finished_run(&dir, out.clone(), frames, !flags.quiet)?;
        eprintln!(
            "figures of the run in {} written: {}",
            dir.display(),
            written
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        return Ok(());
    }
    let paper_case = scenario.is_none();
    let opts = run_options(scenario, &out, flags);
    for (report, opts) in headless::figures(opts, frames, paper_case)? {
        eprintln!(
            "{}; {} in {}{}",
            report.end_line(),
            report.figures_written(),
            opts.out.display(),
            opts.scheme
                .as_ref()
                .map(|s| format!(" (scheme {s})"))
                .unwrap_or_default()
        );
        headless::outcome_result(report.outcome(), &opts.out)?;
    }
    Ok(())
}

#[cfg(feature = "window")]
fn view(args: ViewArgs) -> anyhow::Result<()> {
    let ViewArgs {
        scenario,
        out,
        threads,
        paused,
        realtime,
        frame_interval,
        history,
        exit_after_frames,
        exit_at_end,
        until,
        screenshot,
        max_fps,
        seed,
        refine,
    } = args;
    anyhow::ensure!(
        screenshot.is_none() || exit_after_frames.is_some() || exit_at_end,
        "--screenshot needs --exit-after-frames N or --exit-at-end"
    );
    if let Some(t) = until {
        anyhow::ensure!(
            t.is_finite() && t > 0.0,
            "--until {t}: must be a positive number of seconds"
        );
    }
    anyhow::ensure!(
        frame_interval.is_finite() && frame_interval > 0.0,
        "--frame-interval must be a positive number of seconds, got {frame_interval}"
    );
    sediment_mps::viewer::run_window(ViewOptions {
        scenario: scenario.unwrap_or_else(|| DEFAULT.to_string()),
        session: SessionOptions {
            threads,
            frame_interval,
            history: history.max(1),
            start_paused: paused,
            realtime,
            until,
        },
        out,
        exit_after_frames,
        exit_at_end,
        screenshot,
        max_fps,
        seed,
        refine,
        ..Default::default()
    })
}
