//! Runs a scenario and prints, at every frame, the fluid's rms and largest speed, where the
//! fastest particle is (phase, free surface or not) and the pressure range: the tool for a
//! fluid that should stay at rest (a hydrostatic column) or for finding where a run blows
//! up.
//!
//!     cargo run --release -p sediment-mps-core --example at_rest -- FILE [THREADS]

use sediment_mps_core::scenario::Scenario;
use sediment_mps_core::simulation::Simulation;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let spec = args
        .next()
        .unwrap_or_else(|| "assets/scenarios/hydrostatic.toml".into());
    let threads: usize = args.next().map_or(Ok(1), |t| t.parse())?;
    let (scenario, file) = Scenario::load(&spec)?;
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
        }
    }
    println!("{file}: {:?} at t = {:.3} s", run.end.outcome, run.end.time);
    Ok(())
}
