//! The number-density constraint projection: the pressure is the Lagrange multiplier of
//! n_k(r) ≤ n0, solved with the matrix that is the constraint's own discrete response to
//! the correction it drives (Suzuki, Koshizuka & Oka 2007, Comput. Methods Appl. Mech.
//! Eng. 196, Hamiltonian MPS; the same construction as implicit incompressible SPH,
//! Ihmsen et al. 2014, IEEE TVCG 20, and divergence-free SPH, Bender & Koschier 2017,
//! IEEE TVCG 23).
//!
//! With g_{k,i} = ∂n_k/∂r_i (n_k the number density (19) at r*), the correction moves
//! every fluid particle by
//!
//!   δr_i = −(Δt² / (ρ_i C)) Σ_k p_k g_{k,i} = −(Δt² / (ρ_i C)) Σ_j (p_i + p_j) |w'(r_ij)| ê_ij,
//!
//! pairwise antisymmetric (momentum kept) and repulsive wherever p ≥ 0; C = Σ |w'(r)| r / D
//! over the lattice makes it (Δt²/ρ) ∇p for a linear p on the lattice. The pressure solves
//! the linearised constraint under that correction, K p = b with
//!
//!   K_kl = (Δt² / (C n0)) Σ_i (1/ρ_i) g_{k,i} · g_{l,i},   b_k = (n*_k − n0) / n0,
//!
//! symmetric and positive semi-definite, so a pressure's answer to a density error cannot
//! push the number density the wrong way, at the surface and the walls as inside. The
//! free surface is the inequality: p ≥ 0 and n_k ≤ n0 after the correction, with
//! p_k (n0 − n_k) = 0 (the KKT conditions of min ½ pᵀKp − bᵀp over p ≥ 0), found by a
//! block active set on PCG solves. No β test and no Dirichlet rows: a particle short of
//! n0 is inactive, pulls on nothing, and is pushed by its neighbours' pressures only.
//!
//! Constraint rows: the fluid particles. The walls count in every n_k and do not move
//! (1/ρ = 0 in K); a wall particle gets no row, because over a flat bed the rows of its
//! layers outnumber the vertical displacements they act on, and K would have a null
//! space of pressures that exert no force. A fluid particle is pushed off a wall by its
//! own pressure, p_i |w'| ê per wall neighbour; a wall particle's pressure, for sensors
//! and bodies, is read from the fluid's (see `wall_pressures`).

use super::{ConstraintWeight, Kind, NONE, Particles, PpeSystem, Predicted, StepContext};
use crate::geometry::NeighborList;
use crate::kernel::Packing;
use crate::kernel::{LatticeConstants, weight};
use crate::linalg::{PcgError, PcgReport, PcgSettings, Preconditioner, solve_pcg_phases, spmv};
use crate::pipeline::{Stage, StageTimers};
use crate::space::{Periodicity, Vector};
use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// A relative shift ε K_kk on the diagonal. A pressure mode that exerts no force (K's
/// null space: a corner wall row whose fluid neighbours are all constrained by others)
/// is then resolved to its least-norm value, so wall sensors read no free constant; it
/// changes the number density's answer by ε of a row's own response.
const DIAGONAL_SHIFT: f64 = 1e-8;

/// An inactive constraint is added when the correction would leave n_k above n0 by more
/// than this fraction of n0 (a tenth of what gravity compresses the bed by in one
/// step of 1 ms at d0 = 1 cm).
const ADD_TOLERANCE: f64 = 1e-5;

/// Rounds of the active set; the last round's negative pressures are set to zero.
const MAX_ROUNDS: usize = 40;

/// w(r) and |w'(r)| of the constraint's weight.
#[inline]
fn weight_and_slope(cw: ConstraintWeight, r: f64, re: f64) -> (f64, f64) {
    match cw {
        ConstraintWeight::Paper => (weight(r, re), slope(r, re)),
        ConstraintWeight::Power(n) => {
            if r >= re {
                (0.0, 0.0)
            } else {
                let s = 1.0 - r / re;
                let below = s.powi(n as i32 - 1);
                (below * s, n as f64 * below / re)
            }
        }
    }
}

/// The constraint's reference number density n0 and its normalisation C = Σ_j |w'(r_j)|
/// r_j / D: the sums of its weight over the packing's lattice within re.
/// Σ_j |w'| ê (ê·∇p) r = C ∇p there, so the correction is (Δt²/ρ) ∇p for a linear p.
#[derive(Clone, Copy, Debug)]
pub(super) struct Reference {
    pub n0: f64,
    pub c: f64,
}

impl Reference {
    pub(super) fn new(
        cw: ConstraintWeight,
        packing: Packing,
        dim: usize,
        lattice: &LatticeConstants,
        d0: f64,
    ) -> Self {
        // With the paper's weight on the square lattice these are the number density's n0
        // and C to the last bit (the same distances, summed in the same order).
        let re = lattice.re;
        let (mut n0, mut c) = (0.0, 0.0);
        for r in packing.neighbour_distances(dim, d0, re) {
            let (w, s) = weight_and_slope(cw, r, re);
            n0 += w;
            c += s * r;
        }
        Self {
            n0,
            c: c / dim as f64,
        }
    }
}

/// |w'(r)| of the weight (18), with the weight's own clamp at r = re/100.
#[inline]
fn slope(r: f64, re: f64) -> f64 {
    if r >= re {
        0.0
    } else {
        let r = r.max(1e-2 * re);
        re / (r * r)
    }
}

/// What the projection did: the PCG iterations of all rounds, the last residual, and the
/// time spent building preconditioners.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ProjectionReport {
    pub pcg: PcgReport,
    pub setup: Duration,
}

/// One number-density neighbour j of a particle i: g = |w'(r_ij)| ê_ij (the change of n_i
/// as i moves towards j) and w = w(r_ij).
#[derive(Clone, Copy, Debug)]
struct Pair<V> {
    j: usize,
    g: V,
    w: f64,
    r: f64,
}

/// The pairs of particle i's number-density neighbours, in neighbour-list order.
fn pairs<V: Vector>(
    i: usize,
    nb: &NeighborList,
    pos: &[V],
    per: Periodicity,
    re: f64,
    cw: ConstraintWeight,
) -> Vec<Pair<V>> {
    nb.of(i)
        .iter()
        .filter_map(|&j| {
            let j = j as usize;
            let rij = per.delta(pos[j], pos[i]);
            let r = rij.length();
            (r < re && j != i).then(|| {
                let (w, s) = weight_and_slope(cw, r, re);
                Pair {
                    j,
                    g: rij * (s / r.max(1e-12)),
                    w,
                    r,
                }
            })
        })
        .collect()
}

/// Projects u*, r* onto the number-density constraint: writes n*, the diagnostic
/// free-surface flags (n* < β n0), every particle's pressure and the fluid's u_{k+1},
/// r_{k+1} into `parts`; returns K (over every constraint row) for inspection.
pub(super) fn project<V: Vector>(
    cx: StepContext<V>,
    parts: &mut Particles<V>,
    nb: &NeighborList,
    star: &Predicted<V>,
    ppe: &mut PpeSystem,
    timers: &mut StageTimers,
) -> Result<(ProjectionReport, CsrMatrix<f64>), PcgError> {
    let assembly = Instant::now();
    let StepContext {
        p,
        k,
        dt,
        n_fluid,
        per,
    } = cx;
    let lattice = &k.number_density;
    let cw = p.stabilization.constraint_weight;
    let reference = Reference::new(cw, p.stabilization.packing, V::DIM, lattice, p.d0);
    let (re, n0) = (lattice.re, reference.n0);
    let pos = &star.pos;
    let n = parts.len();

    // n* and the β test's flags (for display only: the inequality replaces it), and |w'| ê
    // of every pair at r*.
    super::ppe_assembly::number_density_and_free_surface(parts, nb, pos, cx);
    let kind = &parts.kind;
    let pair_lists: Vec<Vec<Pair<V>>> = (0..n)
        .into_par_iter()
        .map(|i| pairs(i, nb, pos, per, re, cw))
        .collect();

    // The rows: the fluid particles. (Walls get no row: with one, the x-uniform pressures
    // of a flat bed outnumber the vertical displacements they act on, and K is singular.)
    let mut rows: Vec<usize> = (0..n_fluid).collect();
    super::ppe_assembly::number_by_columns(&mut rows, pos, p.d0);
    ppe.unknown.clear();
    ppe.unknown.resize(n, NONE);
    for (r, &i) in rows.iter().enumerate() {
        ppe.unknown[i] = r as u32;
    }

    // 1/ρ_i (0 for walls: they do not move); g_{i,i} = Σ_j |w'| ê_ij.
    let inv_rho: Vec<f64> = (0..n)
        .map(|i| {
            if kind[i].is_fluid() {
                1.0 / p.density(kind[i])
            } else {
                0.0
            }
        })
        .collect();
    let self_grad: Vec<V> = pair_lists
        .par_iter()
        .map(|list| list.iter().fold(V::ZERO, |s, q| s + q.g))
        .collect();
    let walls = WallWeights::new(kind, &pair_lists);
    // Pressure walls: those with fluid within re (a weight of their own).
    ppe.pressure_wall.clear();
    ppe.pressure_wall
        .extend(walls.total.iter().map(|&t| t > 0.0));
    let unknown = &ppe.unknown;
    let jac = constraint_rows(&rows, &pair_lists, &self_grad, kind, &walls);
    let cols = columns(&jac, n);
    let c = reference.c;
    let scale = dt * dt / (c * n0);
    let matrix = assemble(
        &jac,
        &cols,
        &inv_rho,
        scale,
        p.stabilization.compressibility,
    );
    // The walls' known part p_w⁰ = Σ_k a_wk ρ_k g·(r_w − r_k) and the push δr⁰ it gives the
    // fluid beside them, applied before the constraint is solved.
    let wall_offset = walls.hydrostatic(kind, &pair_lists, pos, per, p);
    let push: Vec<V> = (0..n)
        .into_par_iter()
        .map(|m| {
            if inv_rho[m] == 0.0 {
                return V::ZERO;
            }
            let f = pair_lists[m]
                .iter()
                .fold(V::ZERO, |s, q| s + q.g * wall_offset[q.j]);
            -f * (dt * dt * inv_rho[m] / c)
        })
        .collect();
    // b_k = (c_k + J_k·δr⁰) / n0, c_k = (n_k − n0) + Σ_w a_wk (n_w − n0).
    // n* of the constraint's weight: the paper's is the number density (19) itself.
    let own: Vec<f64>;
    let nd = if cw == ConstraintWeight::Paper {
        &parts.number_density
    } else {
        own = pair_lists
            .par_iter()
            .map(|l| l.iter().map(|q| q.w).sum())
            .collect();
        &own
    };
    ppe.rhs.clear();
    ppe.rhs
        .par_extend(rows.par_iter().zip(&jac).map(|(&k, row)| {
            let walls_part: f64 = walls
                .of_fluid(k, &pair_lists)
                .map(|(w, a)| a * (nd[w] - n0))
                .sum();
            let pushed: f64 = row.iter().map(|&(m, g)| g.dot(push[m])).sum();
            (nd[k] - n0 + walls_part + pushed) / n0
        }));

    timers.add(Stage::PpeAssembly, assembly.elapsed());
    let solve = Instant::now();
    let (x, report) = active_set(
        &matrix,
        &ppe.rhs,
        rows.iter().map(|&i| parts.pressure[i]),
        p,
    )?;
    timers.add(Stage::PpePreconditioner, report.setup);
    timers.add(
        Stage::PpeSolve,
        solve.elapsed().saturating_sub(report.setup),
    );
    let correction = Instant::now();

    // The pressures: the multiplier λ_k (in Pa by K's scale) acts through C on the lattice
    // but through C_k = Σ_j |w'(r_kj)| r_kj / D on particle k's own neighbourhood, so the
    // pressure its pair forces exert (their virial) is p_k = λ_k C_k / C. A wall's
    // multiplier is λ_w = Σ_k a_wk λ_k + p_w⁰, what the correction uses; sensors and
    // bodies read p_w = λ_w C_w / C.
    let virial: Vec<f64> = pair_lists
        .par_iter()
        .map(|list| list.iter().map(|q| q.g.length() * q.r).sum::<f64>() / (V::DIM as f64 * c))
        .collect();
    for (i, pr) in parts.pressure.iter_mut().enumerate() {
        *pr = match unknown[i] {
            NONE => 0.0,
            r => x[r as usize] * virial[i],
        };
    }
    let wall_p: Vec<(usize, f64)> = (n_fluid..n)
        .into_par_iter()
        .filter(|&w| walls.total[w] > 0.0)
        .map(|w| {
            let mean: f64 = pair_lists[w]
                .iter()
                .filter(|q| kind[q.j].is_fluid())
                .map(|q| q.w * x[unknown[q.j] as usize])
                .sum::<f64>()
                / walls.total[w];
            (w, (mean + wall_offset[w]) * virial[w])
        })
        .collect();
    for (w, pw) in wall_p {
        parts.pressure[w] = pw;
    }
    ppe.x.clear();
    ppe.x.extend_from_slice(&x);

    // The correction δr_m = δr⁰_m − (Δt²/(ρ_m C)) Σ_k p_k ∂c_k/∂r_m: over fluid pairs
    // (p_i + p_j) |w'| ê_ij, over a wall pair (p_i + p_w).
    let deltas: Vec<V> = (0..n_fluid)
        .into_par_iter()
        .map(|m| {
            let f = cols[m].iter().fold(V::ZERO, |s, &(r, g)| s + g * x[r]);
            push[m] - f * (dt * dt * inv_rho[m] / c)
        })
        .collect();
    for (i, d) in deltas.into_iter().enumerate() {
        parts.pos[i] = star.pos[i] + d;
        parts.vel[i] = star.vel[i] + d / dt;
    }
    per.wrap_all(&mut parts.pos[..n_fluid]);
    timers.add(Stage::Correction, correction.elapsed());
    Ok((report, matrix))
}

/// The wall particles' weights a_wk = w(r_wk) / Σ_i w(r_wi) over their fluid neighbours i
/// within re: a wall's pressure is the weighted mean of theirs, p_w = Σ_k a_wk p_k (Adami,
/// Hu & Adams 2012 without the hydrostatic term, which would not be linear in p).
struct WallWeights {
    /// Σ_i w(r_wi) of each particle (0 for fluid particles and dry walls).
    total: Vec<f64>,
}

impl WallWeights {
    fn new<V: Vector>(kind: &[Kind], pair_lists: &[Vec<Pair<V>>]) -> Self {
        let total = (0..kind.len())
            .map(|w| {
                if kind[w] != Kind::Wall {
                    return 0.0;
                }
                pair_lists[w]
                    .iter()
                    .filter(|q| kind[q.j].is_fluid())
                    .map(|q| q.w)
                    .sum()
            })
            .collect();
        Self { total }
    }

    /// p_w⁰ = max(0, Σ_k a_wk ρ_k g·(r_w − r_k)) of each wall with fluid within re (0 for
    /// the others): the hydrostatic part of the walls' pressures (Adami, Hu & Adams 2012),
    /// known before the solve, so that the bed carries the weight of the fluid over it.
    fn hydrostatic<V: Vector>(
        &self,
        kind: &[Kind],
        pair_lists: &[Vec<Pair<V>>],
        pos: &[V],
        per: Periodicity,
        p: &super::Params<V>,
    ) -> Vec<f64> {
        (0..kind.len())
            .into_par_iter()
            .map(|w| {
                if self.total[w] == 0.0 {
                    return 0.0;
                }
                let sum: f64 = pair_lists[w]
                    .iter()
                    .filter(|q| kind[q.j].is_fluid())
                    .map(|q| {
                        q.w * p.density(kind[q.j]) * p.gravity.dot(per.delta(pos[w], pos[q.j]))
                    })
                    .sum();
                (sum / self.total[w]).max(0.0)
            })
            .collect()
    }

    /// The walls w within re of fluid particle k, with a_wk.
    fn of_fluid<'a, V: Vector>(
        &'a self,
        k: usize,
        pair_lists: &'a [Vec<Pair<V>>],
    ) -> impl Iterator<Item = (usize, f64)> + 'a {
        pair_lists[k].iter().filter_map(move |q| {
            let total = self.total[q.j];
            (total > 0.0).then(|| (q.j, q.w / total))
        })
    }
}

/// J: each row k's entries (mover m, ∂c_k/∂r_m), c_k = n_k + Σ_w a_wk n_w, ascending in m.
/// ∂n_k/∂r_k = g_{k,k}; ∂n_l/∂r_m = |w'| ê from m towards l, minus l's pair entry for m.
fn constraint_rows<V: Vector>(
    rows: &[usize],
    pair_lists: &[Vec<Pair<V>>],
    self_grad: &[V],
    kind: &[Kind],
    walls: &WallWeights,
) -> Vec<Vec<(usize, V)>> {
    rows.par_iter()
        .map(|&k| {
            let mut entries: Vec<(usize, V)> = vec![(k, self_grad[k])];
            for q in &pair_lists[k] {
                if kind[q.j].is_fluid() {
                    entries.push((q.j, -q.g));
                }
            }
            for (w, a) in walls.of_fluid(k, pair_lists) {
                for q in &pair_lists[w] {
                    if kind[q.j].is_fluid() {
                        entries.push((q.j, -q.g * a));
                    }
                }
            }
            entries.sort_by_key(|e| e.0);
            let mut merged: Vec<(usize, V)> = Vec::with_capacity(entries.len());
            for (m, g) in entries {
                match merged.last_mut() {
                    Some(last) if last.0 == m => last.1 += g,
                    _ => merged.push((m, g)),
                }
            }
            merged
        })
        .collect()
}

/// Jᵀ by movers: each particle's (row, ∂c_row/∂r_m), ascending in row.
fn columns<V: Vector>(jac: &[Vec<(usize, V)>], n: usize) -> Vec<Vec<(usize, V)>> {
    let mut cols: Vec<Vec<(usize, V)>> = vec![Vec::new(); n];
    for (r, row) in jac.iter().enumerate() {
        for &(m, g) in row {
            cols[m].push((r, g));
        }
    }
    cols
}

/// The preconditioner of K: IC(0), the scenarios' default, is taken as `auto` (the envelope
/// Cholesky factor while its envelope is narrow, multigrid above), because K's two-ring
/// stencil with positive off-diagonal entries is no M-matrix and IC(0) stalls on it
/// (hydrostatic.toml: relative residual 8e-4 after 2000 iterations in the first step);
/// measured on the same column for 2 s on one thread: envelope 9.5 s, multigrid 30 s,
/// MIC(0) 50 s.
fn preconditioner(asked: Preconditioner) -> Preconditioner {
    match asked {
        Preconditioner::IncompleteCholesky => Preconditioner::Auto,
        other => other,
    }
}

/// The KKT conditions of min ½ pᵀKp − bᵀp over p ≥ 0 by a block active set: the rows with
/// a positive pressure last step (`last`, in row order) or a compressed n* start active;
/// each round solves K p = b on the active rows (PCG), then drops every negative pressure
/// and adds every inactive row the correction would leave compressed by more than
/// [`ADD_TOLERANCE`], until neither changes.
fn active_set<V>(
    matrix: &CsrMatrix<f64>,
    rhs: &[f64],
    last: impl Iterator<Item = f64>,
    p: &super::Params<V>,
) -> Result<(Vec<f64>, ProjectionReport), PcgError> {
    let m = rhs.len();
    let mut x: Vec<f64> = last.map(|v| v.max(0.0)).collect();
    let mut active: Vec<bool> = (0..m).map(|r| rhs[r] > 0.0 || x[r] > 0.0).collect();
    let settings = PcgSettings {
        tolerance: p.ppe_tolerance,
        max_iterations: p.ppe_max_iterations,
        preconditioner: preconditioner(p.ppe_preconditioner),
    };
    let mut report = ProjectionReport::default();
    let mut kx = vec![0.0; m];
    for _ in 0..MAX_ROUNDS {
        let (sub, index) = principal_submatrix(matrix, &active);
        let b: Vec<f64> = index.iter().map(|&r| rhs[r]).collect();
        let mut xs: Vec<f64> = index.iter().map(|&r| x[r]).collect();
        let (pcg, setup) = solve_pcg_phases(&sub, &b, &mut xs, &settings)?;
        report.pcg.iterations += pcg.iterations;
        report.pcg.relative_residual = pcg.relative_residual;
        report.setup += setup;
        x.iter_mut().for_each(|v| *v = 0.0);
        for (s, &r) in index.iter().enumerate() {
            x[r] = xs[s];
        }
        spmv(matrix, &x, &mut kx);
        let mut changed = false;
        for r in 0..m {
            if active[r] && x[r] < 0.0 {
                active[r] = false;
                changed = true;
            } else if !active[r] && rhs[r] - kx[r] > ADD_TOLERANCE {
                active[r] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    x.iter_mut().for_each(|v| *v = v.max(0.0));
    Ok((x, report))
}

/// K = scale · J M⁻¹ Jᵀ + κ I (CSR, sorted columns): row r sums over its movers m and their
/// rows l, (1/ρ_m) ∂c_r/∂r_m · ∂c_l/∂r_m, in a fixed order (the same bits on any thread
/// count), with the diagonal shifted by [`DIAGONAL_SHIFT`]. κ, the water's compressibility
/// (1/Pa), is the constraint's compliance: the rows then leave (n − n0)/n0 = κ p, and a
/// uniform pressure, which exerts no force on a full lattice (K's null space in a closed
/// box), compresses the water and has its level fixed.
fn assemble<V: Vector>(
    jac: &[Vec<(usize, V)>],
    cols: &[Vec<(usize, V)>],
    inv_rho: &[f64],
    scale: f64,
    compressibility: f64,
) -> CsrMatrix<f64> {
    let m = jac.len();
    // Each row accumulated densely in a scratch row (touched columns listed in the order
    // first met, then sorted): the sum per entry runs in the same order as a stable sort
    // and merge would, at a fraction of the cost.
    let built: Vec<Vec<(usize, f64)>> = jac
        .par_iter()
        .enumerate()
        .map_init(
            || (vec![0.0; m], vec![false; m], Vec::new()),
            |(acc, seen, touched), (r, row)| {
                for &(mover, g) in row {
                    let w = inv_rho[mover] * scale;
                    if w == 0.0 {
                        continue;
                    }
                    for &(l, h) in &cols[mover] {
                        if !seen[l] {
                            seen[l] = true;
                            touched.push(l);
                        }
                        acc[l] += w * g.dot(h);
                    }
                }
                touched.sort_unstable();
                let merged: Vec<(usize, f64)> = touched
                    .iter()
                    .map(|&c| {
                        let v = std::mem::take(&mut acc[c]);
                        seen[c] = false;
                        (
                            c,
                            if c == r {
                                v * (1.0 + DIAGONAL_SHIFT) + compressibility
                            } else {
                                v
                            },
                        )
                    })
                    .collect();
                touched.clear();
                merged
            },
        )
        .collect();
    let mut offsets = Vec::with_capacity(jac.len() + 1);
    let (mut cols_out, mut vals) = (Vec::new(), Vec::new());
    offsets.push(0);
    for row in built {
        for (c, v) in row {
            cols_out.push(c);
            vals.push(v);
        }
        offsets.push(cols_out.len());
    }
    CsrMatrix::try_from_csr_data(jac.len(), jac.len(), offsets, cols_out, vals)
        .expect("the projection's matrix is well formed")
}

/// The rows and columns of `a` where `keep` holds, and their indices in `a`.
fn principal_submatrix(a: &CsrMatrix<f64>, keep: &[bool]) -> (CsrMatrix<f64>, Vec<usize>) {
    let index: Vec<usize> = (0..a.nrows()).filter(|&r| keep[r]).collect();
    let mut new_of = vec![usize::MAX; a.nrows()];
    for (s, &r) in index.iter().enumerate() {
        new_of[r] = s;
    }
    let (ao, ac, av) = (a.row_offsets(), a.col_indices(), a.values());
    let mut offsets = Vec::with_capacity(index.len() + 1);
    let (mut cols, mut vals) = (Vec::new(), Vec::new());
    offsets.push(0);
    for &r in &index {
        for e in ao[r]..ao[r + 1] {
            let c = new_of[ac[e]];
            if c != usize::MAX {
                cols.push(c);
                vals.push(av[e]);
            }
        }
        offsets.push(cols.len());
    }
    let sub = CsrMatrix::try_from_csr_data(index.len(), index.len(), offsets, cols, vals)
        .expect("a principal submatrix is well formed");
    (sub, index)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::LatticeConstants;

    #[test]
    fn the_normalisation_gives_a_linear_pressures_gradient_on_the_lattice() {
        // Σ_j (p_i + p_j) |w'| ê_ij / C = ∇p for p = a·x on the square and cubic lattices,
        // to rounding (the lattice's second moment is isotropic).
        for dim in [2usize, 3] {
            let d0 = 0.01;
            let lat = LatticeConstants::lattice(dim, d0, 2.1 * d0);
            let reference = Reference::new(ConstraintWeight::Paper, Packing::Square, dim, &lat, d0);
            assert_eq!(reference.n0, lat.n0, "{dim}-D: the number density's own n0");
            let c = reference.c;
            let grad = glam::DVec3::new(3.0, -7.0, if dim == 3 { 2.0 } else { 0.0 });
            let p = |x: glam::DVec3| 100.0 + grad.dot(x);
            let mut f = glam::DVec3::ZERO;
            let reach = 3;
            let depth = if dim == 3 { reach } else { 0 };
            for i in -reach..=reach {
                for j in -reach..=reach {
                    for k in -depth..=depth {
                        let r = glam::DVec3::new(i as f64, j as f64, k as f64) * d0;
                        let len = r.length();
                        if len > 0.0 && len < lat.re {
                            f += r / len * slope(len, lat.re) * (p(glam::DVec3::ZERO) + p(r));
                        }
                    }
                }
            }
            let err = (f / c - grad).length() / grad.length();
            assert!(err < 1e-12, "{dim}-D: relative error {err:e}");
        }
    }

    #[test]
    fn a_principal_submatrix_keeps_the_chosen_rows_and_columns() {
        let a = CsrMatrix::try_from_csr_data(
            3,
            3,
            vec![0, 2, 5, 7],
            vec![0, 1, 0, 1, 2, 1, 2],
            vec![4.0, -1.0, -1.0, 4.0, -1.0, -1.0, 4.0],
        )
        .unwrap();
        let (sub, index) = principal_submatrix(&a, &[true, false, true]);
        assert_eq!(index, vec![0, 2]);
        assert_eq!(sub.nnz(), 2);
        assert_eq!(sub.values(), &[4.0, 4.0]);
    }

    /// n_k at `pos` by the O(N²) sum of the weight (18): the reference the matrix is
    /// differentiated from.
    fn number_density_brute(pos: &[glam::DVec2], k: usize, re: f64) -> f64 {
        (0..pos.len())
            .filter(|&j| j != k)
            .map(|j| crate::kernel::weight((pos[j] - pos[k]).length(), re))
            .sum()
    }

    #[test]
    fn the_matrix_is_the_number_densitys_response_to_the_correction() {
        // A disordered 6 × 5 block of fluid, a third of it solid, on two rows of wall:
        // K_kl must equal (Δt²/(C n0)) Σ_m (1/ρ_m) ∂c_k/∂r_m · ∂c_l/∂r_m, c_k = n_k +
        // Σ_w a_wk n_w, with the derivatives taken by central differences of the O(N²)
        // number density (truncation ~h² ≈ 1e-14 relative; the tolerance 1e-6 leaves room
        // for the differences' rounding and the 1e-8 diagonal shift).
        let d0 = 0.01;
        let re = 2.1 * d0;
        let mut seed = 12345u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut pos = Vec::new();
        let mut kind = Vec::new();
        for iy in 0..5 {
            for ix in 0..6 {
                pos.push(glam::DVec2::new(
                    (ix as f64 + 0.3 * rand()) * d0,
                    (iy as f64 + 0.3 * rand()) * d0,
                ));
                kind.push(if ix % 3 == 0 {
                    Kind::Solid
                } else {
                    Kind::Liquid
                });
            }
        }
        for iy in [-1, -2] {
            for ix in -2..8 {
                pos.push(glam::DVec2::new(ix as f64 * d0, iy as f64 * d0));
                kind.push(Kind::Wall);
            }
        }
        let n = pos.len();
        let nb = crate::geometry::reference_search(&pos, re);
        let pair_lists: Vec<_> = (0..n)
            .map(|i| pairs(i, &nb, &pos, Periodicity::NONE, re, ConstraintWeight::Paper))
            .collect();
        let self_grad: Vec<glam::DVec2> = pair_lists
            .iter()
            .map(|l| l.iter().fold(glam::DVec2::ZERO, |s, q| s + q.g))
            .collect();
        let rho = |k: Kind| if k == Kind::Solid { 2650.0 } else { 1000.0 };
        let inv_rho: Vec<f64> = kind
            .iter()
            .map(|&k| if k.is_fluid() { 1.0 / rho(k) } else { 0.0 })
            .collect();
        let rows: Vec<usize> = (0..n).filter(|&i| kind[i].is_fluid()).collect();
        let walls = WallWeights::new(&kind, &pair_lists);
        let jac = constraint_rows(&rows, &pair_lists, &self_grad, &kind, &walls);
        let cols = columns(&jac, n);
        let lattice = LatticeConstants::lattice(2, d0, re);
        let dt = 1e-3;
        let c = Reference::new(ConstraintWeight::Paper, Packing::Square, 2, &lattice, d0).c;
        let scale = dt * dt / (c * lattice.n0);
        let dense = nalgebra::DMatrix::from(&assemble(&jac, &cols, &inv_rho, scale, 0.0));
        // The reference: a_wk = w(r_wk) / Σ_fluid w, and ∂c_k/∂r_m by central differences.
        let w_of = |a: usize, b: usize| crate::kernel::weight((pos[a] - pos[b]).length(), re);
        let a_wk = |w: usize, k: usize| {
            let total: f64 = rows.iter().map(|&i| w_of(w, i)).sum();
            if total > 0.0 { w_of(w, k) / total } else { 0.0 }
        };
        let constraint = |at: &[glam::DVec2], k: usize| {
            let mut c = number_density_brute(at, k, re);
            for w in (0..n).filter(|&w| kind[w] == Kind::Wall) {
                let a = a_wk(w, k);
                if a > 0.0 {
                    c += a * number_density_brute(at, w, re);
                }
            }
            c
        };
        let h = 1e-7 * d0;
        let mut jac_fd = nalgebra::DMatrix::<f64>::zeros(rows.len(), 2 * n);
        for m in 0..n {
            for axis in 0..2 {
                let mut plus = pos.clone();
                let mut minus = pos.clone();
                plus[m][axis] += h;
                minus[m][axis] -= h;
                for (r, &k) in rows.iter().enumerate() {
                    jac_fd[(r, 2 * m + axis)] =
                        (constraint(&plus, k) - constraint(&minus, k)) / (2.0 * h);
                }
            }
        }
        let weights = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            2 * n,
            (0..2 * n).map(|c| inv_rho[c / 2] * scale),
        ));
        let reference = &jac_fd * weights * jac_fd.transpose();
        let err = (&dense - &reference).abs().max() / reference.abs().max();
        assert!(
            err < 1e-6,
            "largest difference {err:e} of the largest entry"
        );
        // And it is symmetric positive semi-definite: its least eigenvalue ≥ −1e-12 of its largest.
        let eig = reference.symmetric_eigen().eigenvalues;
        assert!(eig.min() > -1e-12 * eig.max());
    }
}
