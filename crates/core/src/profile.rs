//! Where a step's time goes, per particle: each stage's µs per particle-step over a stretch
//! of steps of any scenario (what `sediment-mps profile` prints). The measure that compares
//! resolutions and codes: a step's cost divided by the particles it moved.

use crate::pipeline::{Stage, StageTimers};
use crate::scenario::Scenario;
use crate::solver::{Solver, SolverError};
use crate::space::Vector;
use serde::Serialize;
use std::time::Instant;

/// What to time.
#[derive(Clone, Debug)]
pub struct ProfileOptions {
    /// Simulated time to run to, untimed, before the timed steps (the state the steps
    /// start from; 0 = the initial state).
    pub from: f64,
    /// Timed steps.
    pub steps: usize,
    /// Steps between the reorderings of the particle arrays into cell order, in place of
    /// the solver's (0 = never: the arrays keep the order they were built in).
    pub reorder_every: Option<u32>,
    /// Shuffle the particle arrays (fluid and walls apart, by a fixed pseudo-random
    /// permutation) before the timed steps: the worst order, which a long run's mixing
    /// tends towards, to measure what the ordering by cell is worth.
    pub shuffle: bool,
}

/// One stage's share of the timed steps.
#[derive(Clone, Debug, Serialize)]
pub struct StageProfile {
    pub stage: &'static str,
    pub ms_per_step: f64,
    pub us_per_particle_step: f64,
    /// Fraction of the time of all stages.
    pub share: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct ProfileReport {
    pub scenario: String,
    /// 2 or 3.
    pub dimensions: usize,
    pub threads: usize,
    /// Simulated time of the first timed step.
    pub from_time: f64,
    pub steps: usize,
    /// Particles per timed step (walls included), on the mean.
    pub particles: f64,
    /// PPE unknowns per step, on the mean.
    pub unknowns: f64,
    pub ppe_iterations: f64,
    /// The preconditioner of the last step's PPE (`auto` resolved).
    pub preconditioner: String,
    /// Every stage together.
    pub ms_per_step: f64,
    pub us_per_particle_step: f64,
    /// Wall time of the timed steps, the time outside the stages included.
    pub wall_seconds: f64,
    pub stages: Vec<StageProfile>,
}

/// Runs `scenario` to `opts.from` untimed, then times `opts.steps` steps stage by stage.
/// Runs on the calling thread's rayon pool.
pub fn profile(scenario: &Scenario, opts: &ProfileOptions) -> Result<ProfileReport, SolverError> {
    if scenario.dimensions == 3 {
        profile_in::<glam::DVec3>(scenario, opts)
    } else {
        profile_in::<glam::DVec2>(scenario, opts)
    }
}

/// [`profile`] in `V`'s dimensions (the scenario's).
fn profile_in<V: Vector>(
    scenario: &Scenario,
    opts: &ProfileOptions,
) -> Result<ProfileReport, SolverError> {
    let setup = scenario.setup_in::<V>();
    let mut params = setup.params;
    if let Some(k) = opts.reorder_every {
        params.reorder_every = k;
    }
    let mut solver = Solver::new(params);
    let mut state = setup.state;
    while state.time < opts.from - 1e-12 {
        solver.step(&mut state)?;
    }
    let from_time = state.time;
    if opts.shuffle {
        let n_fluid = state.particles.fluid_count();
        let order = shuffled(n_fluid, state.particles.len());
        state.particles.permute(&order);
    }
    solver.timers = StageTimers::default();
    let (mut particle_steps, mut unknowns, mut iterations) = (0.0, 0.0, 0.0);
    let wall = Instant::now();
    for _ in 0..opts.steps {
        let stats = solver.step(&mut state)?;
        // The particles the step moved (a gate that opened at its start is gone).
        particle_steps += (stats.liquid + stats.solid + stats.wall) as f64;
        unknowns += stats.ppe_unknowns as f64;
        iterations += stats.ppe_iterations as f64;
    }
    let wall_seconds = wall.elapsed().as_secs_f64();
    let steps = opts.steps.max(1) as f64;
    let particle_steps = particle_steps.max(1.0);
    let t = &solver.timers;
    let total: f64 = Stage::ALL.iter().map(|&s| t.total(s).as_secs_f64()).sum();
    let stages = Stage::ALL
        .iter()
        .map(|&s| {
            let secs = t.total(s).as_secs_f64();
            StageProfile {
                stage: s.name(),
                ms_per_step: 1e3 * secs / steps,
                us_per_particle_step: 1e6 * secs / particle_steps,
                share: if total > 0.0 { secs / total } else { 0.0 },
            }
        })
        .collect();
    let preconditioner = solver
        .last_ppe_system()
        .map(|(a, _)| format!("{:?}", solver.params.ppe_preconditioner.for_system(a)))
        .unwrap_or_else(|| "none".into());
    Ok(ProfileReport {
        scenario: scenario.name.clone(),
        dimensions: V::DIM,
        threads: rayon::current_num_threads(),
        from_time,
        steps: opts.steps,
        particles: particle_steps / steps,
        unknowns: unknowns / steps,
        ppe_iterations: iterations / steps,
        preconditioner,
        ms_per_step: 1e3 * total / steps,
        us_per_particle_step: 1e6 * total / particle_steps,
        wall_seconds,
        stages,
    })
}

/// A fixed pseudo-random order of `0..n` that keeps `0..n_fluid` first (Fisher–Yates
/// over each part, with a fixed LCG).
fn shuffled(n_fluid: usize, n: usize) -> Vec<u32> {
    let mut order: Vec<u32> = (0..n as u32).collect();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = |bound: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % bound
    };
    for (lo, hi) in [(0, n_fluid), (n_fluid, n)] {
        for i in (lo + 1..hi).rev() {
            let j = lo + next(i - lo + 1);
            order.swap(i, j);
        }
    }
    order
}

impl ProfileReport {
    /// The report as a plain-text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{} ({}-D): {} steps from t = {:.4} s on {} thread(s), {:.0} particles, {:.0} PPE unknowns, \
             {:.1} PCG iterations per step ({})\n",
            self.scenario,
            self.dimensions,
            self.steps,
            self.from_time,
            self.threads,
            self.particles,
            self.unknowns,
            self.ppe_iterations,
            self.preconditioner
        );
        s += &format!(
            "{:20} {:>12} {:>22} {:>7}\n",
            "stage", "ms per step", "µs per particle-step", "share"
        );
        for st in &self.stages {
            s += &format!(
                "{:20} {:>12.3} {:>22.3} {:>6.1}%\n",
                st.stage,
                st.ms_per_step,
                st.us_per_particle_step,
                100.0 * st.share
            );
        }
        s += &format!(
            "{:20} {:>12.3} {:>22.3} {:>6.1}%\n",
            "step", self.ms_per_step, self.us_per_particle_step, 100.0
        );
        s
    }
}
