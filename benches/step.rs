//! One solver step of the paper's case, and the neighbour search alone.
//! `cargo bench --bench step`

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use sediment_mps::geometry::{CellList, NeighborList};
use sediment_mps::scenario::{GOTOH_FREDSOE_2000, Scenario};
use sediment_mps::solver::Solver;

fn paper_case_step(c: &mut Criterion) {
    let scenario = Scenario::from_toml(GOTOH_FREDSOE_2000, "gotoh-fredsoe-2000").unwrap();
    let setup = scenario.setup();
    let mut solver = Solver::new(setup.params);
    let mut state = setup.state;
    // 0.15 s into the dump: the column is falling through the water, the PPE is busy.
    while state.time < 0.15 {
        solver.step(&mut state).unwrap();
    }
    c.bench_function("paper case: one step at t = 0.15 s", |b| {
        b.iter_batched(
            || state.clone(),
            |mut s| solver.step(&mut s).unwrap(),
            BatchSize::LargeInput,
        )
    });
    let re = solver.kernels.max_re();
    let mut cells = CellList::default();
    let mut out = NeighborList::default();
    c.bench_function("paper case: cell-list neighbour search", |b| {
        b.iter(|| cells.search(&state.particles.pos, re, &mut out))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = paper_case_step
}
criterion_main!(benches);
