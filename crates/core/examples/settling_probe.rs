//! Exploratory: a settling column's median solid height against time.
use sediment_mps_core::scenario::Scenario;
use sediment_mps_core::simulation::Simulation;
use sediment_mps_core::solver::Kind;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let d0: f64 = args[1].parse().unwrap();
    let c: f64 = args[2].parse().unwrap();
    let grains = args.get(3).map(|s| s.as_str()).unwrap_or("");
    let end: f64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(3.0);
    let sed = if grains.is_empty() || grains == "none" {
        String::new()
    } else {
        format!("[sediment]\ngrain_diameter = {grains}\n")
    };
    let text = format!(
        "name = \"col\"\n[physics]\nd0 = {d0}\nviscosity = 1e-6\ndensity_solid = 2650.0\n{sed}[time]\nend = {end}\n[tank]\nwidth = 0.2\nheight = 0.5\nwall_layers = 4\n[[blocks]]\nphase = \"mixture\"\nsolid_fraction = {c}\nseed = 1\nx = [0.0, 0.2]\ny = [0.0, 0.4]\n[output]\ninterval = 0.25\n"
    );
    let sc = Scenario::from_toml(&text, "col").unwrap();
    if let Some(g) = sc.setup().params.grains {
        eprintln!("{g:?}");
    }
    let r = Simulation::new(sc.setup()).run_collecting(2);
    eprintln!("{:?}", r.end.outcome);
    for f in &r.frames {
        let mut ys: Vec<f64> = f
            .pos
            .iter()
            .zip(&f.kind)
            .filter(|(_, k)| **k == Kind::Solid)
            .map(|(p, _)| p.y)
            .collect();
        ys.sort_by(f64::total_cmp);
        let q = |q: f64| ys[((q * (ys.len() - 1) as f64).round()) as usize];
        let rms = (f
            .vel
            .iter()
            .zip(&f.kind)
            .filter(|(_, k)| k.is_fluid())
            .map(|(v, _)| v.length_squared())
            .sum::<f64>()
            / f.kind.iter().filter(|k| k.is_fluid()).count() as f64)
            .sqrt();
        println!(
            "{:.2} q50 {:.4} q75 {:.4} q90 {:.4} rms {:.4}",
            f.time,
            q(0.5),
            q(0.75),
            q(0.9),
            rms
        );
    }
}
