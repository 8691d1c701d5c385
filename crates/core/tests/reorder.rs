//! The particle arrays in cell order (`Params::reorder_every`): the reordering moves
//! particles in memory and nothing else. Against a run that never reorders, the results
//! differ by rounding only; on one and two threads they are the same bits; the frames
//! show the particles in id order, as before the reordering existed.

use sediment_mps_core::Frame;
use sediment_mps_core::scenario::{Scenario, builtin};
use sediment_mps_core::solver::{Solver, State};

/// The dam break (its column collapses from the first step, so the particles move and
/// mix), `steps` steps reordering every `every`, on `threads` threads.
fn dam_break(every: u32, steps: usize, threads: usize) -> State {
    let sc = Scenario::from_toml(builtin("dam-break").unwrap(), "dam-break").unwrap();
    let setup = sc.setup();
    let mut params = setup.params;
    params.reorder_every = every;
    let mut solver = Solver::new(params);
    let mut state = setup.state;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        for _ in 0..steps {
            solver.step(&mut state).unwrap();
        }
    });
    state
}

/// 100 steps reordering every 20 and every step, against never: in id order the
/// positions agree within 1e-12 m and the velocities within 1e-9 m/s. The tolerance: sums
/// taken in another order differ in their last bits, and the PCG's stopping test at a
/// relative residual of 1e-8 may then stop an iteration apart; that moves a particle by far
/// less than 1e-12 m in 100 steps of Δt ≤ 1e-3 s (measured: 1.4e-16 m and 4e-14 m/s),
/// while a particle put in another's place would be off by d0 = 1 cm.
#[test]
fn reordering_changes_the_results_by_rounding_only() {
    let plain = dam_break(0, 100, 2);
    assert!(plain.particles.is_in_id_order());
    for every in [20, 1] {
        let sorted = dam_break(every, 100, 2);
        assert!(
            !sorted.particles.is_in_id_order(),
            "every {every}: the arrays were never reordered"
        );
        let s = sorted.particles.in_id_order();
        assert_eq!(s.id, plain.particles.id);
        assert_eq!(s.kind, plain.particles.kind);
        let (mut dx, mut dv) = (0.0f64, 0.0f64);
        for i in 0..s.len() {
            dx = dx.max((s.pos[i] - plain.particles.pos[i]).length());
            dv = dv.max((s.vel[i] - plain.particles.vel[i]).length());
        }
        eprintln!("reordering every {every}: positions within {dx:.2e} m, velocities {dv:.2e} m/s");
        assert!(
            dx <= 1e-12 && dv <= 1e-9,
            "every {every}: {dx:e} m, {dv:e} m/s"
        );
        // The velocities moved: the comparison is not of a still state.
        let moving = plain
            .particles
            .vel
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max);
        assert!(moving > 0.1, "{moving} m/s");
    }
}

/// One and two threads, reordering every 7 steps: the same arrays, bit for bit.
#[test]
fn reordering_is_the_same_on_one_and_two_threads() {
    let (a, b) = (dam_break(7, 30, 1), dam_break(7, 30, 2));
    assert!(!a.particles.is_in_id_order());
    assert!(a == b, "one and two threads differ");
}

/// A frame lists the particles in id order whatever the arrays' order, and each id's
/// place is found by `index_of_id`.
#[test]
fn frames_list_the_particles_in_id_order() {
    let s = dam_break(20, 25, 2);
    let frame = Frame::from_particles(s.time, s.step, &s.particles);
    let sorted = s.particles.in_id_order();
    assert_eq!(frame.pos, sorted.pos);
    assert_eq!(frame.kind, sorted.kind);
    let at = s.particles.index_of_id();
    for (k, &id) in sorted.id.iter().enumerate() {
        let i = at[id as usize] as usize;
        assert_eq!(s.particles.pos[i], frame.pos[k]);
    }
    // Cell order: particle i's successor is mostly a near neighbour (within 3 d0 = 3 cm)
    // once the arrays are sorted, however the dam break has mixed them.
    let near = s.particles.pos[..s.particles.fluid_count()]
        .windows(2)
        .filter(|w| (w[1] - w[0]).length() <= 0.03)
        .count();
    let fluid = s.particles.fluid_count();
    assert!(near * 10 >= fluid * 8, "{near} of {fluid}");
}
