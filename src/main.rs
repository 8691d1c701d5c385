//! The `sediment-mps` command line: a thin layer over the library.

use clap::{Parser, Subcommand};
use sediment_mps::headless::{self, RunOptions};
use sediment_mps::scenario::{BUILTIN, Scenario};
use std::path::PathBuf;
use std::process::ExitCode;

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

#[derive(Subcommand)]
enum Command {
    /// Run a scenario headless and write its logs and probe series into a folder.
    Run {
        /// Scenario file (TOML) or built-in name; default: the paper's case.
        scenario: Option<String>,
        /// End time in seconds of simulated time (default: the scenario's time.end).
        #[arg(long)]
        until: Option<f64>,
        /// Output folder.
        #[arg(long, default_value = "captures/run")]
        out: PathBuf,
        /// Solver threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
        /// Also write every frame's particles as CSV into OUT/particles/.
        #[arg(long)]
        particles: bool,
    },
    /// Run a scenario and draw the paper's figures: fig1.png, fig2.png (snapshots with the
    /// eddies), fig4.png and fig4.csv (probe concentrations), eddies.csv.
    Figures {
        /// Scenario file (TOML) or built-in name; default: the paper's case.
        scenario: Option<String>,
        /// Output folder.
        #[arg(long, default_value = "captures")]
        out: PathBuf,
        /// End time in seconds of simulated time (default: the scenario's time.end).
        #[arg(long)]
        until: Option<f64>,
        /// Also write a PNG frame every 1/FPS seconds of simulated time into OUT/frames/.
        #[arg(long, value_name = "FPS")]
        frames: Option<f64>,
        /// Solver threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress output.
        #[arg(long)]
        quiet: bool,
    },
    /// Check a scenario file and print its particle counts.
    Check { scenario: Option<String> },
    /// List the built-in scenarios.
    Scenarios,
}

fn main() -> ExitCode {
    match real_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

const DEFAULT: &str = "gotoh-fredsoe-2000";

fn real_main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            until,
            out,
            threads,
            quiet,
            particles,
        } => {
            let opts = RunOptions {
                scenario: scenario.unwrap_or_else(|| DEFAULT.to_string()),
                until,
                out: out.clone(),
                threads,
                progress: !quiet,
                particle_frames: particles,
            };
            let report = headless::run(&opts)?;
            let end = &report.end;
            eprintln!(
                "{} steps to t = {:.4} s in {:.2} s wall time ({:.2} ms/step); outputs in {}",
                end.steps,
                end.time,
                end.wall_seconds,
                end.timings.ms_per_step,
                out.display()
            );
            headless::outcome_result(end, &out)
        }
        Command::Figures {
            scenario,
            out,
            until,
            frames,
            threads,
            quiet,
        } => {
            if let Some(fps) = frames {
                anyhow::ensure!(
                    fps.is_finite() && fps > 0.0,
                    "--frames {fps}: must be a positive number of frames per second"
                );
            }
            let opts = RunOptions {
                scenario: scenario.unwrap_or_else(|| DEFAULT.to_string()),
                until,
                out: out.clone(),
                threads,
                progress: !quiet,
                particle_frames: false,
            };
            let report = headless::run_with(&opts, |sc, setup| {
                let spec = sediment_mps::figures::FigureSpec {
                    out: out.clone(),
                    fig1_times: vec![0.2, 0.3, 0.4, 0.5],
                    fig2_times: vec![0.6, 0.7, 0.8],
                    frames_fps: frames,
                    tank_width: sc.tank.width,
                    tank_height: sc.tank.height,
                    d0: sc.physics.d0,
                    axis: 0.5 * sc.tank.width,
                    frame_interval: setup.output_interval,
                };
                Ok(vec![(
                    "figures",
                    Box::new(sediment_mps::figures::FigureCollector::new(spec)?) as _,
                )])
            })?;
            let end = &report.end;
            eprintln!(
                "{} steps to t = {:.4} s in {:.2} s wall time; figures and data in {}",
                end.steps,
                end.time,
                end.wall_seconds,
                out.display()
            );
            headless::outcome_result(end, &out)
        }
        Command::Check { scenario } => {
            let (sc, file) = Scenario::load(scenario.as_deref().unwrap_or(DEFAULT))?;
            let setup = sc.setup();
            let p = &setup.state.particles;
            use sediment_mps::solver::Kind;
            println!(
                "{file}: {:?} is valid: {} liquid, {} solid, {} wall particles",
                sc.name,
                p.count(Kind::Liquid),
                p.count(Kind::Solid),
                p.count(Kind::Wall)
            );
            Ok(())
        }
        Command::Scenarios => {
            for (name, text) in BUILTIN {
                let sc = Scenario::from_toml(text, name)?;
                println!("{name:20} {}", sc.name);
            }
            Ok(())
        }
    }
}
