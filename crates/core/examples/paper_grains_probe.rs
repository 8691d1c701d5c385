//! Exploratory: the paper's case with and without grains, suspended mass above 2 cm.
use sediment_mps_core::scenario::{GOTOH_FREDSOE_2000, Scenario};
use sediment_mps_core::simulation::Simulation;
use sediment_mps_core::solver::Kind;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let refine: u32 = args[1].parse().unwrap();
    let grains = args[2].as_str();
    let sed = if grains == "none" {
        String::new()
    } else {
        format!("\n[sediment]\ngrain_diameter = {grains}\n")
    };
    let text = format!("{GOTOH_FREDSOE_2000}{sed}");
    let sc = Scenario::from_toml(&text, "paper")
        .unwrap()
        .refined(refine, "paper")
        .unwrap();
    let setup = sc.setup();
    let d0 = setup.params.d0;
    let r = Simulation::new(setup).run_collecting(
        std::env::var("THREADS")
            .ok()
            .and_then(|t| t.parse().ok())
            .unwrap_or(2),
    );
    eprintln!("{:?}", r.end.outcome);
    for f in r
        .frames
        .iter()
        .filter(|f| ((f.time * 100.0).round() as i64) % 10 == 0)
    {
        let solid: Vec<_> = f
            .pos
            .iter()
            .zip(&f.kind)
            .filter(|(_, k)| **k == Kind::Solid)
            .map(|(p, _)| *p)
            .collect();
        let total = solid.len() as f64 * d0 * d0 * 2650.0;
        let above = solid.iter().filter(|p| p.y > 0.02).count() as f64 * d0 * d0 * 2650.0;
        let above5 = solid.iter().filter(|p| p.y > 0.05).count() as f64 * d0 * d0 * 2650.0;
        // Concentration in two fixed windows beside the hopper, 5–15 cm above the bed.
        let win = |x0: f64, x1: f64| {
            solid
                .iter()
                .filter(|p| p.x > x0 && p.x < x1 && p.y > 0.05 && p.y < 0.15)
                .count() as f64
                * d0
                * d0
                / ((x1 - x0) * 0.10)
        };
        println!(
            "{:.2} total {:.2} kg/m above2cm {:.3} above5cm {:.3} c[0.37,0.57] {:.4} c[0.97,1.17] {:.4}",
            f.time,
            total,
            above,
            above5,
            win(0.37, 0.57),
            win(0.97, 1.17)
        );
    }
}
