//! `sediment-mps check`: a scenario checked, with its particle counts and the numerical
//! settings a run will use and where each came from (the file or its scheme).

use crate::scenario::Scenario;

/// The check's listing of scenario `spec` (a file or a built-in name), at `refine` times
/// its resolution where given.
pub fn report(spec: &str, refine: Option<u32>) -> anyhow::Result<String> {
    let (sc, file) = Scenario::load(spec)?;
    let (sc, file) = match refine {
        Some(k) => (sc.refined(k, &file)?, format!("{file} with --refine {k}")),
        None => (sc, file),
    };
    use crate::solver::Kind;
    let kinds = [Kind::Liquid, Kind::Solid, Kind::Wall];
    let counts = if sc.dimensions == 3 {
        let p = sc.setup_in::<glam::DVec3>().state.particles;
        kinds.map(|k| p.count(k))
    } else {
        let p = sc.setup().state.particles;
        kinds.map(|k| p.count(k))
    };
    let count = |k: Kind| counts[k as usize];
    use std::fmt::Write;
    let mut out = String::new();
    writeln!(
        out,
        "{file}: {:?} is valid ({}-D): {} liquid, {} solid, {} wall particles",
        sc.name,
        sc.dimensions,
        count(Kind::Liquid),
        count(Kind::Solid),
        count(Kind::Wall)
    )?;
    let (text, label) = Scenario::load_text(spec)?;
    writeln!(out, "numerical settings (field = value  [source]):")?;
    for s in crate::scenario::scheme::resolved_settings(&text, &label)? {
        writeln!(out, "  {:40} = {:24} [{}]", s.field, s.value, s.source)?;
    }
    if refine.is_some() {
        writeln!(
            out,
            "  (tank.wall_layers above is the file's; --refine multiplies it)"
        )?;
    }
    Ok(out)
}
