//! Can the multigrid hierarchy be reused between steps? Runs the paper's case at d0 / K
//! and solves each step's PPE (from zero, tolerance 1e-8) with a hierarchy rebuilt every
//! `k` steps and carried over in between (`Amg::carried_over`: the new fine matrix, P's
//! rows following their particles, coarse levels kept, or the first one recomputed by
//! Galerkin), against one built afresh every step.
//!
//!     cargo run --release -p sediment-mps-core --example multigrid_reuse -- [K] [STEPS] [FROM]
//!
//! FROM: the time (s) to run to first, uncounted (0.15 s: the column is sinking through
//! the water, the particles move most).

use nalgebra_sparse::CsrMatrix;
use sediment_mps_core::linalg::amg::Amg;
use sediment_mps_core::linalg::{PcgSettings, Preconditioner, solve_pcg_with_multigrid};
use sediment_mps_core::scenario::{GOTOH_FREDSOE_2000, Scenario};
use sediment_mps_core::solver::Solver;
use std::time::Instant;

/// A way of getting each step's hierarchy, and what it cost.
struct Variant {
    every: u64,
    galerkin: bool,
    hierarchy: Option<Amg>,
    /// The particle → row map the hierarchy's fine level is numbered by.
    rows: Vec<u32>,
    iterations: usize,
    seconds: f64,
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let refine: u32 = args.next().map_or(Ok(2), |a| a.parse())?;
    let steps: u64 = args.next().map_or(Ok(20), |a| a.parse())?;
    let from: f64 = args.next().map_or(Ok(0.0), |a| a.parse())?;
    let base = Scenario::from_toml(GOTOH_FREDSOE_2000, "gotoh-fredsoe-2000")?;
    let setup = base.refined(refine, "gotoh-fredsoe-2000")?.setup();
    let mut params = setup.params;
    params.ppe_preconditioner = Preconditioner::AlgebraicMultigrid;
    // The last step's PPE rows map onto this step's by particle index: keep the order.
    params.reorder_every = 0;
    let mut solver = Solver::new(params);
    let mut state = setup.state;
    while state.time < from {
        solver.step(&mut state)?;
    }
    let first = state.time;
    let mut variants: Vec<Variant> = [(1, false), (2, false), (5, false), (10, false)]
        .into_iter()
        .chain([(2, true), (5, true), (10, true)])
        .map(|(every, galerkin)| Variant {
            every,
            galerkin,
            hierarchy: None,
            rows: Vec::new(),
            iterations: 0,
            seconds: 0.0,
        })
        .collect();
    let settings = PcgSettings {
        tolerance: 1e-8,
        max_iterations: 2000,
        preconditioner: Preconditioner::AlgebraicMultigrid,
    };
    let mut unknowns = 0;
    for step in 0..steps {
        let before = state.particles.len();
        solver.step(&mut state)?;
        let (a, b): (CsrMatrix<f64>, Vec<f64>) = {
            let (a, b) = solver.last_ppe_system().unwrap();
            (a.clone(), b.to_vec())
        };
        unknowns += a.nrows();
        let rows = solver.last_ppe_rows().to_vec();
        // Row → particle of this step's numbering.
        let mut particle_of = vec![0usize; a.nrows()];
        for (q, &r) in rows.iter().enumerate() {
            if r != u32::MAX {
                particle_of[r as usize] = q;
            }
        }
        for v in &mut variants {
            let start = Instant::now();
            let renumbered = state.particles.len() != before;
            match &mut v.hierarchy {
                Some(h) if step % v.every != 0 && !renumbered => {
                    let old_row: Vec<u32> = particle_of.iter().map(|&q| v.rows[q]).collect();
                    h.carried_over(&a, &old_row, v.galerkin);
                }
                _ => v.hierarchy = Some(Amg::new(&a)?),
            }
            v.rows.clone_from(&rows);
            let mut x = vec![0.0; a.nrows()];
            let h = v.hierarchy.as_mut().unwrap();
            v.iterations += solve_pcg_with_multigrid(&a, &b, &mut x, &settings, h)?.iterations;
            v.seconds += start.elapsed().as_secs_f64();
        }
    }
    println!(
        "paper's case, refine {refine}: {steps} steps from t = {first:.4} to {:.4} s, {:.0} unknowns per step",
        state.time,
        unknowns as f64 / steps as f64
    );
    for v in &variants {
        println!(
            "rebuilt every {:>2} steps{}: {:.1} PCG iterations per step, {:.1} ms per step (setup + solve)",
            v.every,
            if v.galerkin {
                ", first coarse level recomputed"
            } else if v.every > 1 {
                ", coarse levels kept"
            } else {
                ""
            },
            v.iterations as f64 / steps as f64,
            v.seconds * 1e3 / steps as f64
        );
    }
    Ok(())
}
