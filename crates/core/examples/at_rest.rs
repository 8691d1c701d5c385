//! Runs a scenario and prints, at every frame, the fluid's rms and largest speed, where the
//! fastest particle is (phase, free surface or not) and the pressure range: the tool for a
//! fluid that should stay at rest (a hydrostatic column) or for finding where a run blows
//! up. Also the free-surface count, how deep the deepest surface particle lies, the
//! pressure against ρ g (top − y) below 3 d0 under the top, and (with a third argument N)
//! the N fastest particles.
//!
//!     cargo run --release -p sediment-mps-core --example at_rest -- FILE [THREADS] [N]

use sediment_mps_core::scenario::Scenario;
use sediment_mps_core::simulation::Simulation;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let spec = args
        .next()
        .unwrap_or_else(|| "assets/scenarios/hydrostatic.toml".into());
    let threads: usize = args.next().map_or(Ok(1), |t| t.parse())?;
    let list_fastest: usize = args.next().map_or(Ok(0), |t| t.parse())?;
    let (scenario, file) = Scenario::load(&spec)?;
    let d0 = scenario.physics.d0;
    let rho_g = scenario.physics.density_liquid * scenario.physics.gravity[1].abs();
    let run = Simulation::new(scenario.setup()).run_collecting(threads);
    for f in &run.frames {
        let fluid: Vec<usize> = (0..f.pos.len()).filter(|&i| f.kind[i].is_fluid()).collect();
        let rms = (fluid
            .iter()
            .map(|&i| f.vel[i].length_squared())
            .sum::<f64>()
            / fluid.len().max(1) as f64)
            .sqrt();
        let fastest = fluid
            .iter()
            .copied()
            .max_by(|&a, &b| f.vel[a].length().total_cmp(&f.vel[b].length()));
        let p_max = fluid.iter().map(|&i| f.pressure[i]).fold(0.0, f64::max);
        // rms speed in three bands of height: is the noise at the surface or everywhere?
        let top = fluid.iter().map(|&i| f.pos[i].y).fold(0.0, f64::max);
        let band = |lo: f64, hi: f64| {
            let v: Vec<f64> = fluid
                .iter()
                .filter(|&&i| f.pos[i].y >= lo * top && f.pos[i].y < hi * top)
                .map(|&i| f.vel[i].length_squared())
                .collect();
            (v.iter().sum::<f64>() / v.len().max(1) as f64).sqrt()
        };
        let bands = [
            band(0.0, 1.0 / 3.0),
            band(1.0 / 3.0, 2.0 / 3.0),
            band(2.0 / 3.0, 1.1),
        ];
        // The free surface: how many particles are flagged, and how deep the deepest one
        // lies under the top (flags inside the water put p = 0 there).
        let surface: Vec<usize> = fluid
            .iter()
            .copied()
            .filter(|&i| f.free_surface[i])
            .collect();
        let deepest = surface
            .iter()
            .map(|&i| top - f.pos[i].y)
            .fold(0.0, f64::max);
        // The pressure against ρ g (top − y) below 3 d0 under the top (the liquid's ρ).
        let (mut ps, mut hs) = (0.0, 0.0);
        for &i in &fluid {
            let depth = top - f.pos[i].y;
            if depth > 3.0 * d0 {
                ps += f.pressure[i];
                hs += rho_g * depth;
            }
        }
        if let Some(i) = fastest {
            println!(
                "t = {:.3} s step {}: rms {:.4} m/s, max {:.4} m/s at ({:.3}, {:.3}) {:?}{}, p max {:.0} Pa; rms bottom/middle/top third {:.4}/{:.4}/{:.4}",
                f.time,
                f.step,
                rms,
                f.vel[i].length(),
                f.pos[i].x,
                f.pos[i].y,
                f.kind[i],
                if f.free_surface[i] { " (surface)" } else { "" },
                p_max,
                bands[0],
                bands[1],
                bands[2]
            );
            println!(
                "    surface {} (deepest {:.1} d0 under the top), p / rho g depth below 3 d0: {:.3}",
                surface.len(),
                deepest / d0,
                ps / hs.max(1e-30)
            );
        }
        if list_fastest > 0 {
            let mut by_speed = fluid.clone();
            by_speed.sort_by(|&a, &b| f.vel[b].length().total_cmp(&f.vel[a].length()));
            for &i in by_speed.iter().take(list_fastest) {
                println!(
                    "      #{i} ({:.4}, {:.4}) u ({:+.4}, {:+.4}) p {:.0} Pa, n {:.3}{}",
                    f.pos[i].x,
                    f.pos[i].y,
                    f.vel[i].x,
                    f.vel[i].y,
                    f.pressure[i],
                    f.number_density[i],
                    if f.free_surface[i] { " surface" } else { "" }
                );
            }
        }
    }
    println!("{file}: {:?} at t = {:.3} s", run.end.outcome, run.end.time);
    Ok(())
}
