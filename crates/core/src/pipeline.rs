//! The named stages of one time step and their wall-clock timers (as rapier's pipeline
//! counters): every run reports where its time went.

use serde::Serialize;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Cell-list neighbour searches (at r_k and at the provisional r*).
    Neighbours,
    /// Concentration, mixture viscosity, viscous and gravity terms, r*, collisions.
    ExplicitStep,
    /// Number density n*, free-surface test, pressure-wall selection, matrix and source.
    PpeAssembly,
    /// Building the conjugate gradient's preconditioner: the factor or the multigrid
    /// hierarchy, anew for every step's matrix.
    PpePreconditioner,
    /// The preconditioned conjugate gradient's iterations.
    PpeSolve,
    /// Pressure gradient and the velocity and position corrections.
    Correction,
    /// The implicit drag between the phases, where the solid phase has grains.
    InterphaseDrag,
}

impl Stage {
    pub const ALL: [Stage; 7] = [
        Stage::Neighbours,
        Stage::ExplicitStep,
        Stage::PpeAssembly,
        Stage::PpePreconditioner,
        Stage::PpeSolve,
        Stage::Correction,
        Stage::InterphaseDrag,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Neighbours => "neighbours",
            Stage::ExplicitStep => "explicit_step",
            Stage::PpeAssembly => "ppe_assembly",
            Stage::PpePreconditioner => "ppe_preconditioner",
            Stage::PpeSolve => "ppe_solve",
            Stage::Correction => "correction",
            Stage::InterphaseDrag => "interphase_drag",
        }
    }
}

/// Accumulated time per stage.
#[derive(Clone, Debug, Default)]
pub struct StageTimers {
    totals: [Duration; 7],
    steps: u64,
}

impl StageTimers {
    /// Runs `f` and adds its wall time to `stage`.
    #[inline]
    pub fn time<R>(&mut self, stage: Stage, f: impl FnOnce() -> R) -> R {
        let start = Instant::now();
        let r = f();
        self.totals[stage as usize] += start.elapsed();
        r
    }

    /// Adds `elapsed` to `stage` (for a stage timed inside another call).
    pub fn add(&mut self, stage: Stage, elapsed: Duration) {
        self.totals[stage as usize] += elapsed;
    }

    pub fn count_step(&mut self) {
        self.steps += 1;
    }

    pub fn total(&self, stage: Stage) -> Duration {
        self.totals[stage as usize]
    }

    pub fn report(&self) -> TimingReport {
        let steps = self.steps.max(1) as f64;
        let total: f64 = self.totals.iter().map(Duration::as_secs_f64).sum();
        TimingReport {
            steps: self.steps,
            total_seconds: total,
            ms_per_step: 1e3 * total / steps,
            stages: Stage::ALL
                .iter()
                .map(|&s| StageTiming {
                    stage: s.name(),
                    total_seconds: self.total(s).as_secs_f64(),
                    ms_per_step: 1e3 * self.total(s).as_secs_f64() / steps,
                    share: if total > 0.0 {
                        self.total(s).as_secs_f64() / total
                    } else {
                        0.0
                    },
                })
                .collect(),
        }
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct StageTiming {
    pub stage: &'static str,
    pub total_seconds: f64,
    pub ms_per_step: f64,
    /// Fraction of the time spent in all stages.
    pub share: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct TimingReport {
    pub steps: u64,
    pub total_seconds: f64,
    pub ms_per_step: f64,
    pub stages: Vec<StageTiming>,
}
