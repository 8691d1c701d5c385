//! Bad input: each a clear error naming the file, the field and the problem; never a panic.

mod common;

use common::{assert_mentions, cli, error_of, scratch};
use sediment_mps::scenario::Scenario;
use std::process::Command;

const GOOD: &str = r#"
name = "small"
[physics]
d0 = 0.01
[tank]
width = 0.2
height = 0.2
[[blocks]]
phase = "liquid"
x = [0.0, 0.2]
y = [0.0, 0.1]
[[probes]]
name = "P"
x = 0.1
y = 0.02
"#;

#[test]
fn the_good_scenario_is_accepted() {
    Scenario::from_toml(GOOD, "case.toml").unwrap();
}

#[test]
fn malformed_toml_names_the_file_and_the_line() {
    let text = GOOD.replace("d0 = 0.01", "d0 = = 0.01");
    let msg = error_of(&text);
    assert_mentions(&msg, &["case.toml", "line 4"]);
}

#[test]
fn an_unknown_field_is_named() {
    let text = GOOD.replace("d0 = 0.01", "d0 = 0.01\nviscosty = 1e-6");
    let msg = error_of(&text);
    assert_mentions(&msg, &["case.toml", "unknown field", "viscosty", "line 5"]);
}

#[test]
fn non_positive_density_and_d0_are_rejected() {
    let msg = error_of(&GOOD.replace("d0 = 0.01", "d0 = 0.01\ndensity_solid = -2650.0"));
    assert_mentions(
        &msg,
        &["case.toml", "physics.density_solid", "positive", "-2650"],
    );
    let msg = error_of(&GOOD.replace("d0 = 0.01", "d0 = 0.0"));
    assert_mentions(&msg, &["case.toml", "physics.d0", "positive"]);
}

#[test]
fn a_block_outside_the_tank_is_rejected() {
    let msg = error_of(&GOOD.replace("x = [0.0, 0.2]", "x = [0.1, 0.3]"));
    assert_mentions(&msg, &["case.toml", "blocks[0].x", "outside the tank"]);
}

#[test]
fn overlapping_blocks_are_rejected() {
    let text =
        format!("{GOOD}\n[[blocks]]\nphase = \"solid\"\nx = [0.05, 0.1]\ny = [0.05, 0.15]\n");
    let msg = error_of(&text);
    assert_mentions(&msg, &["case.toml", "blocks[1]", "overlaps blocks[0]"]);
    let text = format!("{GOOD}\n[[walls]]\nx = [0.0, 0.05]\ny = [0.09, 0.12]\n");
    assert_mentions(&error_of(&text), &["walls[0]", "overlaps blocks[0]"]);
}

#[test]
fn a_probe_outside_the_tank_is_rejected() {
    let msg = error_of(&GOOD.replace("x = 0.1\n", "x = 0.25\n"));
    assert_mentions(&msg, &["case.toml", "probes[0].x", "outside the tank"]);
}

#[test]
fn a_block_off_the_particle_lattice_is_rejected() {
    let msg = error_of(&GOOD.replace("y = [0.0, 0.1]", "y = [0.0, 0.105]"));
    assert_mentions(&msg, &["blocks[0].y", "whole number of particle sizes"]);
}

#[test]
fn a_mixture_without_a_solid_fraction_is_rejected() {
    let msg = error_of(&GOOD.replace("phase = \"liquid\"", "phase = \"mixture\""));
    assert_mentions(
        &msg,
        &["blocks[0].solid_fraction", "needs a solid_fraction"],
    );
}

#[test]
fn the_cli_reports_a_bad_file_without_a_panic() {
    let dir = scratch("badfile");
    let file = dir.join("bad.toml");
    std::fs::write(&file, GOOD.replace("d0 = 0.01", "d0 = -1.0")).unwrap();
    let out = cli()
        .args(["run", file.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_mentions(&err, &["error:", "bad.toml", "physics.d0"]);
    assert!(!err.contains("panicked"), "{err}");
    let out = cli()
        .args(["run", dir.join("missing.toml").to_str().unwrap()])
        .output()
        .unwrap();
    assert_mentions(
        &String::from_utf8_lossy(&out.stderr),
        &["missing.toml", "cannot read"],
    );
}

/// Root can write anywhere, so the unwritable folder is one under a regular file.
#[test]
fn an_unwritable_out_fails_before_the_run_starts() {
    let dir = scratch("unwritable");
    let blocker = dir.join("a-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let out = cli()
        .args(["run", "hydrostatic", "--until", "0.01", "--out"])
        .arg(blocker.join("out"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_mentions(
        &err,
        &["error:", "cannot create the output directory", "a-file/out"],
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn density_flow_settings_out_of_range_are_named() {
    let with = |s: &str| format!("{GOOD}\n[stabilization]\n{s}\n");
    let msg = error_of(&with("shifting = -1.0"));
    assert_mentions(&msg, &["case.toml", "stabilization.shifting", "-1"]);
    let msg = error_of(&with("divergence_source = 1.5"));
    assert_mentions(
        &msg,
        &["case.toml", "stabilization.divergence_source", "1.5"],
    );
    let msg = error_of(&with("pressure_gradient = \"central\""));
    assert_mentions(&msg, &["case.toml", "pressure_gradient", "central"]);
    let msg = error_of(&with("wall_pressure = \"mirrored\""));
    assert_mentions(&msg, &["case.toml", "wall_pressure", "mirrored"]);
    let msg = error_of(&with(
        "pressure_gradient = \"corrected-min-dynamic\"\npressure_repulsion = -0.5",
    ));
    assert_mentions(
        &msg,
        &["case.toml", "stabilization.pressure_repulsion", "-0.5"],
    );
    // The factor scales the min-dynamic repulsion only: with Koshizuka & Oka's gradient
    // (the default) it would be silently ignored, so it is refused and the model named.
    let msg = error_of(&with("pressure_repulsion = 0.5"));
    assert_mentions(
        &msg,
        &[
            "case.toml",
            "stabilization.pressure_repulsion",
            "min-neighbour",
        ],
    );
    Scenario::from_toml(
        &with("pressure_gradient = \"min-dynamic\"\npressure_repulsion = 0.5"),
        "case.toml",
    )
    .unwrap();
    // Dynamic Stabilization's threshold is a distance under d0; space potential particles
    // enter the min-dynamic gradients only.
    let msg = error_of(&with("dynamic_stabilization = 1.2"));
    assert_mentions(
        &msg,
        &["case.toml", "stabilization.dynamic_stabilization", "1.2"],
    );
    let msg = error_of(&with("space_potential_particles = true"));
    assert_mentions(
        &msg,
        &[
            "case.toml",
            "stabilization.space_potential_particles",
            "min-dynamic",
        ],
    );
    Scenario::from_toml(
        &with(
            "pressure_gradient = \"cmps\"\nshifting = 1.0\ndivergence_source = 0.5\nwall_pressure = \"extrapolated\"",
        ),
        "case.toml",
    )
    .unwrap();
}

#[test]
fn an_interface_block_puts_the_other_phase_above_its_cosine_and_bad_ones_are_named() {
    let with = |s: &str| GOOD.replace("y = [0.0, 0.1]\n", &format!("y = [0.0, 0.1]\n{s}\n"));
    let text = with("interface = { y = 0.05, amplitude = 0.02, wavelength = 0.2 }");
    let sc = Scenario::from_toml(&text, "case.toml").unwrap();
    let setup = sc.setup();
    let p = &setup.state.particles;
    use sediment_mps::solver::Kind;
    for i in 0..p.len() {
        if p.kind[i] == Kind::Wall {
            continue;
        }
        let (x, y) = (p.pos[i].x, p.pos[i].y);
        let h = 0.05 + 0.02 * (std::f64::consts::TAU * x / 0.2).cos();
        let expect = if y > h { Kind::Solid } else { Kind::Liquid };
        assert_eq!(
            p.kind[i], expect,
            "particle at ({x}, {y}), interface at {h}"
        );
    }
    assert!(p.count(Kind::Solid) > 0 && p.count(Kind::Liquid) > 0);
    let msg = error_of(&with(
        "interface = { y = 0.09, amplitude = 0.02, wavelength = 0.2 }",
    ));
    assert_mentions(&msg, &["case.toml", "blocks[0].interface.y", "inside"]);
    let msg = error_of(&with(
        "interface = { y = 0.05, amplitude = 0.02, wavelength = 0.0 }",
    ));
    assert_mentions(
        &msg,
        &["case.toml", "blocks[0].interface.wavelength", "positive"],
    );
}

/// The counts are made without allocating: for every built-in scenario they are the
/// setup's own; a case too large for the machine (d0 = 10 µm in the paper's tank: about
/// 4e9 particles) is refused by `check` with the count, the estimate, what is available
/// and how to override, not by an allocation failure.
#[test]
fn particle_counts_come_before_allocation_and_too_large_cases_are_refused() {
    for (name, text) in sediment_mps::scenario::BUILTIN {
        let sc = Scenario::from_toml(text, name).unwrap();
        let made = if sc.dimensions == 3 {
            sc.setup_in::<glam::DVec3>().state.particles.len()
        } else {
            sc.setup().state.particles.len()
        };
        assert_eq!(sc.particle_count(), made as f64, "{name}");
    }
    let dir = std::env::temp_dir().join(format!("sediment-mps-huge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("huge.toml");
    let paper = sediment_mps::scenario::builtin("gotoh-fredsoe-2000").unwrap();
    let huge: String = paper
        .lines()
        .map(|l| {
            if l.starts_with("d0 =") {
                "d0 = 0.00001".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&file, huge).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .arg("check")
        .arg(&file)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert_mentions(
        &err,
        &[
            "huge.toml",
            "physics.d0",
            "particles",
            "GiB",
            "available",
            "SEDIMENT_MPS_MEMORY_CHECK=off",
        ],
    );
    assert!(
        !err.contains("panicked") && !err.contains("memory allocation"),
        "{err}"
    );
}

/// `--refine 2` of the paper's case: four times the liquid and solid particles (the
/// solid fraction kept), the same tank, blocks and probes, walls as thick in metres; the
/// refined text keeps its comments and parses to the refined scenario. K = 0 is an error.
#[test]
fn refine_divides_d0_and_keeps_the_geometry() {
    let text = sediment_mps::scenario::builtin("gotoh-fredsoe-2000").unwrap();
    let base = Scenario::from_toml(text, "paper").unwrap();
    let refined_text = Scenario::refine_text(text, "paper", 2).unwrap();
    let fine = Scenario::from_toml(&refined_text, "paper refined").unwrap();
    assert_eq!(fine.physics.d0, base.physics.d0 / 2.0);
    assert_eq!(fine.tank.wall_layers, 2 * base.tank.wall_layers);
    assert_eq!(
        (fine.tank.width, fine.tank.height),
        (base.tank.width, base.tank.height)
    );
    assert_eq!(fine.probes.len(), base.probes.len());
    for (a, b) in fine.blocks.iter().zip(&base.blocks) {
        assert_eq!(
            (a.x, a.y, a.solid_fraction, a.seed),
            (b.x, b.y, b.solid_fraction, b.seed)
        );
    }
    let comments = |t: &str| {
        t.lines()
            .filter(|l| l.trim_start().starts_with('#'))
            .count()
    };
    assert_eq!(comments(&refined_text), comments(text));
    use sediment_mps::solver::Kind;
    let (pb, pf) = (base.setup().state.particles, fine.setup().state.particles);
    for k in [Kind::Liquid, Kind::Solid] {
        assert_eq!(pf.count(k), 4 * pb.count(k), "{k:?}");
    }
    // The window's path gives the same scenario as the file's.
    let parsed = base.refined(2, "paper").unwrap();
    assert_eq!(parsed.setup().state.particles.pos, pf.pos);
    let msg = Scenario::refine_text(text, "paper", 0)
        .unwrap_err()
        .to_string();
    assert_mentions(&msg, &["paper", "--refine", "1 or more"]);
}

/// `run --refine 2` writes the refined scenario beside its outputs (so it repeats the run),
/// and refuses `--resume` with `--refine`.
#[test]
fn run_with_refine_writes_the_refined_scenario() {
    let dir = std::env::temp_dir().join(format!("sediment-mps-refine-{}", std::process::id()));
    let out = dir.join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args([
            "run",
            "hydrostatic",
            "--refine",
            "2",
            "--until",
            "0.002",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let copy = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    let sc = Scenario::from_toml(&copy, "copy").unwrap();
    assert_eq!(sc.physics.d0, 0.005);
    assert_eq!(sc.tank.wall_layers, 8);
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"liquid\": 2400"),
        "60 × 40 liquid particles: {summary}"
    );
    let refused = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["run", "--refine", "2", "--resume", "x.json", "--out"])
        .arg(dir.join("no"))
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert_mentions(
        &String::from_utf8_lossy(&refused.stderr),
        &["--refine", "--resume"],
    );
}

/// `check FILE | head -1`: the reader closes the pipe after one line; `check` stops quietly
/// with success instead of panicking on the broken pipe (as println! does).
#[test]
fn check_into_a_closed_pipe_is_not_a_panic() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_sediment-mps"))
        .args(["check", "gotoh-fredsoe-2000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the listing is written.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn bad_grains_are_named() {
    let with = |s: &str| format!("{GOOD}\n[sediment]\n{s}\n");
    Scenario::from_toml(&with("grain_diameter = 1e-4"), "case.toml").unwrap();
    let msg = error_of(&with("grain_diameter = 0.02"));
    assert_mentions(
        &msg,
        &["case.toml", "sediment.grain_diameter", "physics.d0", "0.02"],
    );
    let msg = error_of(&with("grain_diameter = -1e-4"));
    assert_mentions(&msg, &["case.toml", "sediment.grain_diameter", "-0.0001"]);
    let msg = error_of(&with("grain_diameter = 1e-4\nsettling = \"oseen\""));
    assert_mentions(&msg, &["case.toml", "settling", "oseen"]);
    let msg = error_of(&with("grain_diameter = 1e-4\nhindrance_exponent = 9.0"));
    assert_mentions(&msg, &["case.toml", "sediment.hindrance_exponent", "9"]);
    let msg = error_of(&with("grain_diameter = 1e-4\nsettling_velocity = 0.0"));
    assert_mentions(
        &msg,
        &["case.toml", "sediment.settling_velocity", "positive"],
    );
    let light = GOOD.replace("d0 = 0.01", "d0 = 0.01\ndensity_solid = 900.0");
    let msg = error_of(&format!("{light}\n[sediment]\ngrain_diameter = 1e-4\n"));
    assert_mentions(&msg, &["case.toml", "physics.density_solid", "900"]);
}
