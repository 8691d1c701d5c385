//! The PPE's assembly is parallel (rows built in fixed chunks of 256, joined in order; the
//! number densities per particle), and must give the same matrix on any thread count.

use sediment_mps_core::linalg::Preconditioner;
use sediment_mps_core::scenario::{GOTOH_FREDSOE_2000, Scenario};
use sediment_mps_core::solver::{Kind, Solver};

/// The bits of one run: the last PPE's row offsets, columns, values and source, and the
/// particles' positions.
type Bits = (Vec<usize>, Vec<usize>, Vec<u64>, Vec<u64>, Vec<u64>);

/// The paper's case at d0 = 5 mm (about 15 k unknowns: some 60 chunks of rows), a few
/// steps with the multigrid preconditioner, on `threads` rayon threads.
fn run(threads: usize) -> Bits {
    let base = Scenario::from_toml(GOTOH_FREDSOE_2000, "gotoh-fredsoe-2000").unwrap();
    let setup = base.refined(2, "gotoh-fredsoe-2000").unwrap().setup();
    let mut params = setup.params;
    params.ppe_preconditioner = Preconditioner::AlgebraicMultigrid;
    let mut solver = Solver::new(params);
    let mut state = setup.state;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        for _ in 0..3 {
            solver.step(&mut state).unwrap();
        }
    });
    let (a, rhs) = solver.last_ppe_system().unwrap();
    assert!(a.nrows() > 10_000, "{} unknowns only", a.nrows());
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let pos: Vec<f64> = state
        .particles
        .pos
        .iter()
        .flat_map(|p| [p.x, p.y])
        .collect();
    (
        a.row_offsets().to_vec(),
        a.col_indices().to_vec(),
        bits(a.values()),
        bits(rhs),
        bits(&pos),
    )
}

/// One and two threads: the same PPE matrix and source, bit for bit, and the same
/// particles after three steps.
#[test]
fn one_and_two_threads_assemble_bit_identical_ppe_matrices() {
    let (one, two) = (run(1), run(2));
    assert_eq!(one.0, two.0, "row offsets differ");
    assert!(one.1 == two.1, "columns differ");
    assert!(one.2 == two.2, "matrix values differ");
    assert!(one.3 == two.3, "sources differ");
    assert!(one.4 == two.4, "positions differ");
}

/// The free-surface test (24) on wall particles. A wall particle's number density is cut
/// short by the wall's own outer side if the wall is thinner than the layers its pressure
/// walls reach (floor(re_gradient)) plus those their number density needs behind them
/// (floor(re_number_density)); the test then takes the deep pressure walls for the free
/// surface and holds them at p = 0 inside the wall. The closed Rayleigh–Taylor box with
/// `re_gradient = 4` in 4 layers had 88 such at the first step and lost a particle through
/// its lid's corner at 0.11 s. So such a scenario is refused, naming the field and the
/// layers it needs; with them (6, the tank's walls and the lid) no pressure wall of the
/// closed box is on the free surface.
#[test]
fn walls_thinner_than_their_pressure_walls_need_are_refused_and_thick_ones_have_no_free_surface() {
    let rt = include_str!("../../../assets/scenarios/rayleigh-taylor.toml")
        .replace("[physics]", "[physics]\nre_gradient = 4.0");
    let err = Scenario::from_toml(&rt, "rt.toml").unwrap_err().to_string();
    for part in [
        "rt.toml",
        "tank.wall_layers",
        "re_gradient = 4",
        "at least 6",
    ] {
        assert!(
            err.contains(part),
            "the error does not name {part:?}: {err}"
        );
    }
    let thick = rt
        .replace("height = 0.42", "height = 0.43\nwall_layers = 6")
        .replace("y = [0.4, 0.42]", "y = [0.4, 0.43]");
    let setup = Scenario::from_toml(&thick, "rt.toml").unwrap().setup();
    let mut solver = Solver::new(setup.params);
    let mut state = setup.state;
    solver.step(&mut state).unwrap();
    let parts = &state.particles;
    let re_g = solver.kernels.gradient.re;
    let pressure_wall = |i: usize| {
        parts.kind[i] == Kind::Wall
            && (0..parts.len())
                .any(|j| parts.kind[j].is_fluid() && (parts.pos[j] - parts.pos[i]).length() <= re_g)
    };
    let walls: Vec<usize> = (0..parts.len()).filter(|&i| pressure_wall(i)).collect();
    let on_surface = walls.iter().filter(|&&i| parts.free_surface[i]).count();
    assert!(walls.len() > 500, "{} pressure walls", walls.len());
    assert_eq!(
        on_surface,
        0,
        "{on_surface} of {} pressure walls of the closed box on the free surface",
        walls.len()
    );
}
