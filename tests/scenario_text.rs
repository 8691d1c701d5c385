//! The scenario `run` (and `profile`) build from their options: `--refine K` with
//! `--scheme NAME` is the scheme's case at K times the resolution, its wall layers
//! multiplied as `Scenario::refined` multiplies them (the scheme's preset used to replace
//! the refined layers when it was applied after the refinement).

use sediment_mps::headless::scenario_text;
use sediment_mps::scenario::Scenario;

#[test]
fn refine_with_a_scheme_multiplies_the_schemes_wall_layers() {
    let (text, file) =
        scenario_text("gotoh-fredsoe-2000", None, Some(2), Some("quiet-4d0")).unwrap();
    let refined_run = Scenario::from_toml(&text, &file).unwrap();
    let (coarse, file) =
        scenario_text("gotoh-fredsoe-2000", None, None, Some("quiet-4d0")).unwrap();
    let coarse = Scenario::from_toml(&coarse, &file).unwrap();
    let refined = coarse.refined(2, &file).unwrap();
    // quiet-4d0 has 6 wall layers; at half the d0 the walls keep their thickness: 12.
    assert_eq!(coarse.tank.wall_layers, 6);
    assert_eq!(refined_run.tank.wall_layers, 12);
    assert_eq!(refined_run.tank.wall_layers, refined.tank.wall_layers);
    assert_eq!(refined_run.physics.d0, refined.physics.d0);
    assert!((refined_run.physics.d0 - 0.005).abs() < 1e-15);
}
