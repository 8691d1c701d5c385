//! `sediment-mps sweep`: bad sweep files are clear errors; a small grid runs one job per
//! point, writes a table of inputs and numbers, and a second run skips what is done.

use sediment_mps::status::Status;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sediment-mps-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn error_of(dir: &Path, text: &str) -> String {
    let file = dir.join("sweep.toml");
    std::fs::write(&file, text).unwrap();
    format!("{:#}", sediment_mps::sweep::load(&file).unwrap_err())
}

#[test]
fn bad_sweep_files_are_errors_naming_the_file_and_the_field() {
    let dir = scratch("bad");
    let head = "scenario = \"gotoh-fredsoe-2000\"\n";
    for (text, parts) in [
        (head.to_string(), vec!["sweep.toml", "nothing to sweep"]),
        (
            format!("{head}[grid]\n\"physics.d0\" = []\n"),
            vec!["grid.physics.d0", "empty"],
        ),
        (
            format!("{head}[grid]\n\"physics.density_solid\" = [-1.0]\n"),
            vec!["point 0", "physics.density_solid"],
        ),
        (
            format!("{head}[grid]\n\"blocks.7.solid_fraction\" = [0.3]\n"),
            vec!["point 0", "blocks.7.solid_fraction", "no blocks 7"],
        ),
        (
            format!("{head}sedes = [1]\n[grid]\n\"time.end\" = [0.1]\n"),
            vec!["sweep.toml", "sedes"],
        ),
        (
            "scenario = \"no-such-case\"\n[grid]\n\"time.end\" = [0.1]\n".to_string(),
            vec!["sweep.toml", "scenario", "no-such-case"],
        ),
    ] {
        let msg = error_of(&dir, &text);
        for p in parts {
            assert!(msg.contains(p), "{text:?}: {msg:?} does not mention {p:?}");
        }
    }
}

#[test]
fn a_small_sweep_runs_each_point_once_and_tabulates_it() {
    let dir = scratch("run");
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "scenario = \"gotoh-fredsoe-2000\"\nuntil = 0.05\n[[points]]\n\"physics.density_solid\" = 2000.0\n[[points]]\n\"physics.density_solid\" = 2650.0\n\"blocks.1.solid_fraction\" = 0.3\n",
    )
    .unwrap();
    let out = dir.join("out");
    let results = sediment_mps::sweep::run(&file, &out, 2, false, None).unwrap();
    assert_eq!(
        results
            .iter()
            .map(|(id, r)| (*id, r.status))
            .collect::<Vec<_>>(),
        vec![(0, Status::Completed), (1, Status::Completed)]
    );
    let table = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 3, "{table}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row1: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(row1[col("physics.density_solid")], "2650.0");
    assert_eq!(row1[col("blocks.1.solid_fraction")], "0.3");
    assert_eq!(row1[col("status")], "completed");
    // Point 0 has no solid-fraction input: its cell is empty, not copied from point 1.
    let row0: Vec<&str> = lines[1].split(',').collect();
    assert_eq!(row0[col("blocks.1.solid_fraction")], "");
    // The point's scenario is written beside its outputs and carries the input.
    let sc = std::fs::read_to_string(out.join("point-001/point-scenario.toml")).unwrap();
    assert!(sc.contains("density_solid = 2650.0") && sc.contains("solid_fraction = 0.3"));
    // Run again: nothing to do.
    let again = sediment_mps::sweep::run(&file, &out, 2, false, None).unwrap();
    assert!(
        again.iter().all(|(_, s)| s.status == Status::Skipped),
        "{again:?}"
    );
}

/// The points of a sweep file over the paper's case, as scenarios.
fn scenarios_of(dir: &Path, body: &str) -> Vec<sediment_mps::scenario::Scenario> {
    let file = dir.join("sweep.toml");
    std::fs::write(&file, format!("scenario = \"gotoh-fredsoe-2000\"\n{body}")).unwrap();
    let (points, _) = sediment_mps::sweep::load(&file).unwrap();
    points
        .iter()
        .map(|p| sediment_mps::scenario::Scenario::from_toml(&p.text, "point").unwrap())
        .collect()
}

fn close(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12
}

#[test]
fn the_water_depth_moves_the_water_surface_and_what_sits_on_it() {
    let dir = scratch("depth");
    let base = sediment_mps::scenario::Scenario::load("gotoh-fredsoe-2000")
        .unwrap()
        .0;
    let sc = scenarios_of(
        &dir,
        "[grid]\n\"derived.water_depth\" = [0.20, 0.14, 0.17]\n",
    );
    for (s, h) in sc.iter().zip([0.20, 0.14, 0.17]) {
        let dh = h - 0.17;
        // The water: its top at the new depth, its bottom and width unchanged.
        assert!(close(s.blocks[0].y, [0.0, h]), "{:?}", s.blocks[0].y);
        assert!(close(s.blocks[0].x, base.blocks[0].x));
        // The hopper's load and walls sit on the surface: raised or lowered with it.
        assert!(
            close(s.blocks[1].y, [0.17 + dh, 0.43 + dh]),
            "{:?}",
            s.blocks[1].y
        );
        for (w, bw) in s.walls.iter().zip(&base.walls) {
            assert!(close(w.y, [0.17 + dh, 0.46 + dh]), "{:?}", w.y);
            assert!(close(w.x, bw.x));
        }
        assert!(close(s.blocks[1].x, base.blocks[1].x));
        assert_eq!(s.blocks[1].solid_fraction, base.blocks[1].solid_fraction);
        // The probes near the bed stay; the tank too.
        for (p, bp) in s.probes.iter().zip(&base.probes) {
            assert_eq!((p.x, p.y), (bp.x, bp.y));
        }
        assert_eq!(s.tank.height, base.tank.height);
    }
    // Written as round numbers, not 0.17 + 0.03 = 0.20000000000000004.
    let file = dir.join("sweep.toml");
    let (points, _) = sediment_mps::sweep::load(&file).unwrap();
    assert!(
        points[0].text.contains("y = [0.0, 0.2]"),
        "{}",
        points[0].text
    );
}

#[test]
fn the_hopper_width_widens_the_load_and_its_walls_about_the_centre() {
    let dir = scratch("width");
    let base = sediment_mps::scenario::Scenario::load("gotoh-fredsoe-2000")
        .unwrap()
        .0;
    let sc = scenarios_of(
        &dir,
        "[grid]\n\"derived.hopper_width\" = [0.50, 0.20]\n\"derived.water_depth\" = [0.17, 0.20]\n",
    );
    assert_eq!(sc.len(), 4);
    // Grid order: hopper_width is the outer loop (the fields sort by name).
    for (s, w, h) in [
        (&sc[0], 0.50, 0.17),
        (&sc[1], 0.50, 0.20),
        (&sc[2], 0.20, 0.17),
        (&sc[3], 0.20, 0.20),
    ] {
        let dx = 0.5 * (w - 0.40);
        let dh = h - 0.17;
        assert!(
            close(s.blocks[1].x, [0.57 - dx, 0.97 + dx]),
            "{:?}",
            s.blocks[1].x
        );
        assert!(
            close(s.walls[0].x, [0.53 - dx, 0.57 - dx]),
            "{:?}",
            s.walls[0].x
        );
        assert!(
            close(s.walls[1].x, [0.97 + dx, 1.01 + dx]),
            "{:?}",
            s.walls[1].x
        );
        assert!(close(s.walls[0].y, [0.17 + dh, 0.46 + dh]));
        assert!(close(s.blocks[1].y, [0.17 + dh, 0.43 + dh]));
        // The water and the probes stay.
        assert!(close(s.blocks[0].x, base.blocks[0].x));
        assert!(close(s.blocks[0].y, [0.0, h]));
        for (p, bp) in s.probes.iter().zip(&base.probes) {
            assert_eq!((p.x, p.y), (bp.x, bp.y));
        }
        assert!((s.hopper_width().unwrap() - w).abs() < 1e-12);
    }
}

#[test]
fn bad_derived_values_are_errors_naming_the_point_and_the_field() {
    let dir = scratch("derived-bad");
    // A scenario with a wall beside the hopper, for an overlap.
    let text = format!(
        "{}\n[[walls]]\nx = [1.10, 1.14]\ny = [0.17, 0.30]\n",
        sediment_mps::scenario::builtin("gotoh-fredsoe-2000").unwrap()
    );
    std::fs::write(dir.join("walled.toml"), text).unwrap();
    let head = "scenario = \"gotoh-fredsoe-2000\"\n";
    for (text, parts) in [
        (
            format!("{head}[grid]\n\"derived.water_depth\" = [0.17, 0.175]\n"),
            vec!["point 1", "derived.water_depth", "whole number of d0"],
        ),
        (
            format!("{head}[grid]\n\"derived.hopper_width\" = [0.45]\n"),
            vec!["point 0", "derived.hopper_width", "whole number of d0"],
        ),
        (
            // The hopper's walls would rise out of the tank (0.60 m high).
            format!("{head}[grid]\n\"derived.water_depth\" = [0.40]\n"),
            vec!["point 0", "derived.water_depth", "outside the tank"],
        ),
        (
            format!("{head}[grid]\n\"derived.hopper_width\" = [1.60]\n"),
            vec!["point 0", "derived.hopper_width", "outside the tank"],
        ),
        (
            "scenario = \"walled.toml\"\n[grid]\n\"derived.hopper_width\" = [0.40, 0.60]\n"
                .to_string(),
            vec!["point 1", "derived.hopper_width", "overlaps"],
        ),
        (
            format!("{head}[grid]\n\"derived.water_depth\" = [-0.1]\n"),
            vec!["point 0", "derived.water_depth", "positive"],
        ),
        (
            format!("{head}[grid]\n\"derived.water_depth\" = [\"deep\"]\n"),
            vec!["point 0", "derived.water_depth", "number"],
        ),
        (
            format!("{head}[grid]\n\"derived.tank_width\" = [1.0]\n"),
            vec!["point 0", "derived.tank_width", "no such derived field"],
        ),
        (
            format!(
                "{head}[[points]]\n\"derived.water_depth\" = 0.2\n\"blocks.1.y\" = [0.17, 0.43]\n"
            ),
            vec!["point 0", "derived.water_depth", "blocks.1.y", "sets too"],
        ),
    ] {
        let msg = error_of(&dir, &text);
        for p in parts {
            assert!(msg.contains(p), "{text:?}: {msg:?} does not mention {p:?}");
        }
        assert!(msg.contains("sweep.toml"), "{msg:?}");
    }
}

/// A sweep over the grain size: `sediment.grain_diameter` adds the `[sediment]` table to
/// the paper's file (which has none) and each point gets its grains and their settling.
#[test]
fn a_sweep_varies_the_grain_size() {
    let dir = scratch("grains");
    let sc = scenarios_of(
        &dir,
        "[grid]\n\"sediment.grain_diameter\" = [5.0e-5, 2.0e-4]\n",
    );
    let w: Vec<f64> = sc
        .iter()
        .map(|s| s.setup().params.grains.expect("grains").settling_velocity)
        .collect();
    assert_eq!(sc[0].sediment.as_ref().unwrap().grain_diameter, 5.0e-5);
    assert_eq!(sc[1].sediment.as_ref().unwrap().grain_diameter, 2.0e-4);
    // Ferguson & Church's natural grains: 2.1 and 23.2 mm/s.
    assert!(
        (w[0] - 2.1e-3).abs() < 0.05e-3 && (w[1] - 23.2e-3).abs() < 0.1e-3,
        "{w:?}"
    );
}

/// A sweep over a grain class's share of the load (`sediment.classes.0.fraction`, a field
/// of an array of tables inside a table): each point's class takes its share of the solids.
#[test]
fn a_sweep_varies_a_grain_classs_fraction() {
    let dir = scratch("classes");
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "scenario = \"dump-sand-and-silt\"\n[grid]\n\"sediment.classes.0.fraction\" = [0.25, 0.5]\n",
    )
    .unwrap();
    let (points, _) = sediment_mps::sweep::load(&file).unwrap();
    for (p, f) in points.iter().zip([0.25, 0.5]) {
        let sc = sediment_mps::scenario::Scenario::from_toml(&p.text, "point").unwrap();
        assert_eq!(sc.sediment.as_ref().unwrap().classes[0].fraction, f);
        let parts = sc.setup().state.particles;
        let solids = parts.count(sediment_mps::solver::Kind::Solid);
        let silt = parts.grain_class.iter().filter(|&&c| c == 1).count();
        assert_eq!(silt, (f * solids as f64).round() as usize);
    }
    // An index past the classes is an error naming the sweep file and the field.
    std::fs::write(
        &file,
        "scenario = \"dump-sand-and-silt\"\n[grid]\n\"sediment.classes.3.fraction\" = [0.25]\n",
    )
    .unwrap();
    let msg = format!("{:#}", sediment_mps::sweep::load(&file).unwrap_err());
    assert!(
        msg.contains("sweep.toml")
            && msg.contains("sediment.classes.3.fraction")
            && msg.contains("has 1"),
        "{msg}"
    );
}
