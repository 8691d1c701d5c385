//! Smoothed-aggregation algebraic multigrid (Vaněk, Mandel & Brezina 1996) as a
//! preconditioner for the conjugate gradient.
//!
//! Setup, level by level: strongly connected unknowns (|a_ij| ≥ θ √(a_ii a_jj)) are
//! grouped into aggregates; the tentative prolongator T is the aggregates' indicator
//! (the constant, the Laplacian's near-null space, on each), smoothed by one damped
//! Jacobi step, P = (I − ω D⁻¹ A) T; the coarse matrix is the Galerkin product Pᵀ A P,
//! symmetric positive definite when A is. Coarsening stops at a few hundred unknowns,
//! which a dense Cholesky factor solves (where it stalls above 1500 unknowns, the last
//! level is smoothed instead).
//!
//! One application is a V-cycle from zero with the same Chebyshev polynomial smoother
//! (in D⁻¹A) before and after the coarse correction: the V-cycle is then a symmetric
//! positive definite operator, as CG requires. The smoother needs only products with A,
//! which run in parallel over rows; every row's sum is taken in the same order whatever
//! the thread count, and no step reduces across rows in parallel, so the bits do not
//! depend on the number of threads.

use super::PcgError;
use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;

/// Strength of connection θ: an off-diagonal |a_ij| below θ √(a_ii a_jj) is weak and
/// left out of the aggregation graph. On the PPE's MPS stencils (weights w = re/r − 1) a
/// lattice row's nearest ring stands at 0.17 of the diagonal and its diagonal ring at
/// 0.074 for re = 2.1 d0 (0.11 and 0.063 for 3.1 d0), so 0.08, the usual 2-D SA choice,
/// keeps only the nearest ring (cross-shaped aggregates of 5, coarsening by 6) and 0.05
/// keeps both (3 × 3 aggregates, coarsening by 9). Measured on the paper's PPE, each
/// solve from zero, the two interleaved (docs/pressure-solve.md): 0.05 costs one iteration
/// more than 0.08 (10 against 9) and takes 22–26 % less time in all (setup and
/// iterations) at 4 k, 15 k and 60 k unknowns; 0.03–0.06 differ little.
const STRENGTH: f64 = 0.05;
/// Levels stop coarsening at this many unknowns; the dense factor of the coarsest level
/// costs n³/6 to build and n² per V-cycle.
const COARSEST: usize = 200;
/// A level whose aggregation keeps more than this share of its unknowns is the coarsest
/// (coarsening has stalled: mostly isolated unknowns).
const STALL: f64 = 0.8;
/// A coarsest level above this many unknowns (a stalled coarsening) is not factored
/// (8 n² bytes, n³/6 operations) but smoothed: its unknowns are then mostly weakly
/// coupled, which the smoother resolves.
const DENSE_MAX: usize = 1500;
/// Levels at most.
const MAX_LEVELS: usize = 16;
/// The Chebyshev smoother's degree (products with A per pre- or post-smoothing).
/// Degree 3 saved one iteration in ten on the paper's PPE and cost half again per cycle.
const DEGREE: usize = 2;
/// The smoother damps the eigenvalues of D⁻¹A in [hi / RATIO, hi]; the coarse
/// correction handles the rest. (Measured with Gershgorin's bound for hi, 60 k unknowns:
/// 30 gave 17 iterations instead of 15, 4 no fewer.)
const RATIO: f64 = 10.0;
/// Power iterations for D⁻¹A's largest eigenvalue, and the factor on their estimate.
/// The Rayleigh quotient approaches λ_max from below; a degree-2 Chebyshev polynomial
/// for [hi / 10, hi] still contracts (|q(λ)| < 1) up to λ = hi + hi / 10, so the
/// smoother stays convergent, and the V-cycle SPD, while λ_max ≤ 1.21 × the estimate.
/// The estimate is taken no higher than Gershgorin's bound, which always holds λ_max.
/// Against Gershgorin's bound alone (2.0 where the estimate after 30 iterations is 1.45
/// on the paper's PPE): 10 → 8 iterations at 4 k unknowns, 15 → 10 at 60 k.
const POWER_ITERATIONS: usize = 15;
const POWER_SAFETY: f64 = 1.1;
/// Row-parallel products from this many rows on. The sequential `spmv`'s note measured
/// fork–join to cost more than it saves at 3.8 k unknowns; a gain above this size could
/// not be measured on the shared machine (docs/pressure-solve.md), only that the bits stay.
pub const PARALLEL_ROWS: usize = 16_384;
/// Rows per parallel task: fixed, so that the split does not depend on the thread count
/// (the rows' sums do not depend on the split anyway).
const CHUNK: usize = 2048;

/// Compressed rows with u32 column indices (half the index traffic of `usize`).
#[derive(Clone, Debug, Default)]
struct Csr {
    n_cols: usize,
    offsets: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl Csr {
    fn from_nalgebra(a: &CsrMatrix<f64>) -> Self {
        Self {
            n_cols: a.ncols(),
            offsets: a.row_offsets().to_vec(),
            cols: a.col_indices().iter().map(|&c| c as u32).collect(),
            vals: a.values().to_vec(),
        }
    }

    fn n_rows(&self) -> usize {
        self.offsets.len() - 1
    }

    fn nnz(&self) -> usize {
        self.vals.len()
    }

    #[inline]
    fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let (s, e) = (self.offsets[i], self.offsets[i + 1]);
        (&self.cols[s..e], &self.vals[s..e])
    }

    #[inline]
    fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (c, v) = self.row(i);
        let mut acc = 0.0;
        for (v, &c) in v.iter().zip(c) {
            acc += v * x[c as usize];
        }
        acc
    }

    /// y = f(i, (A x)_i) for every row i, in parallel over fixed chunks of rows on large
    /// matrices.
    #[inline]
    fn map_rows(&self, x: &[f64], y: &mut [f64], f: impl Fn(usize, f64) -> f64 + Sync) {
        let body = |first: usize, ys: &mut [f64]| {
            for (k, y) in ys.iter_mut().enumerate() {
                let i = first + k;
                *y = f(i, self.row_dot(i, x));
            }
        };
        if self.n_rows() >= PARALLEL_ROWS {
            y.par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(c, ys)| body(c * CHUNK, ys));
        } else {
            body(0, y);
        }
    }

    /// The diagonal (0 where a row has none).
    fn diagonal(&self) -> Vec<f64> {
        (0..self.n_rows())
            .map(|i| {
                let (c, v) = self.row(i);
                c.iter()
                    .position(|&c| c as usize == i)
                    .map_or(0.0, |k| v[k])
            })
            .collect()
    }

    /// Aᵀ, by a counting sort on the columns: each row's columns come out ascending.
    fn transpose(&self) -> Csr {
        let n = self.n_rows();
        let mut offsets = vec![0usize; self.n_cols + 1];
        for &c in &self.cols {
            offsets[c as usize + 1] += 1;
        }
        for c in 0..self.n_cols {
            offsets[c + 1] += offsets[c];
        }
        let mut fill = offsets.clone();
        let mut cols = vec![0u32; self.nnz()];
        let mut vals = vec![0.0; self.nnz()];
        for i in 0..n {
            let (c, v) = self.row(i);
            for (&c, &v) in c.iter().zip(v) {
                let at = &mut fill[c as usize];
                cols[*at] = i as u32;
                vals[*at] = v;
                *at += 1;
            }
        }
        Csr {
            n_cols: n,
            offsets,
            cols,
            vals,
        }
    }

    /// A B (Gustavson: row i of A B accumulates a_ik × row k of B in a dense row), each
    /// row's columns sorted. Rows are independent, so large products run in parallel
    /// over fixed chunks, joined in order.
    fn multiply(&self, b: &Csr) -> Csr {
        assert_eq!(self.n_cols, b.n_rows());
        let n = self.n_rows();
        let chunk_rows = |first: usize, last: usize| {
            let mut acc = vec![0.0; b.n_cols];
            let mut seen = vec![false; b.n_cols];
            let mut touched: Vec<u32> = Vec::new();
            let (mut counts, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
            for i in first..last {
                let (ac, av) = self.row(i);
                for (&k, &a) in ac.iter().zip(av) {
                    let (bc, bv) = b.row(k as usize);
                    for (&j, &v) in bc.iter().zip(bv) {
                        if !seen[j as usize] {
                            seen[j as usize] = true;
                            touched.push(j);
                        }
                        acc[j as usize] += a * v;
                    }
                }
                touched.sort_unstable();
                counts.push(touched.len());
                for &j in &touched {
                    cols.push(j);
                    vals.push(acc[j as usize]);
                    acc[j as usize] = 0.0;
                    seen[j as usize] = false;
                }
                touched.clear();
            }
            (counts, cols, vals)
        };
        let chunks: Vec<(Vec<usize>, Vec<u32>, Vec<f64>)> = if n >= PARALLEL_ROWS {
            (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|c| chunk_rows(c * CHUNK, ((c + 1) * CHUNK).min(n)))
                .collect()
        } else {
            vec![chunk_rows(0, n)]
        };
        let mut out = Csr {
            n_cols: b.n_cols,
            offsets: Vec::with_capacity(n + 1),
            ..Csr::default()
        };
        out.offsets.push(0);
        for (counts, cols, vals) in chunks {
            for c in counts {
                out.offsets.push(out.offsets.last().unwrap() + c);
            }
            out.cols.extend(cols);
            out.vals.extend(vals);
        }
        out
    }

    /// (A + Aᵀ) / 2 for a matrix whose pattern is symmetric: Pᵀ (A P) is symmetric in
    /// exact arithmetic only, and CG's preconditioner must be symmetric.
    fn symmetrised(&self) -> Csr {
        let t = self.transpose();
        debug_assert_eq!(t.offsets, self.offsets);
        let mut out = self.clone();
        for (v, w) in out.vals.iter_mut().zip(&t.vals) {
            *v = 0.5 * (*v + w);
        }
        out
    }
}

/// Gershgorin's bound on the spectral radius of D⁻¹A: max_i Σ_j |a_ij| / a_ii, never
/// below λ_max.
fn spectral_bound(a: &Csr, diag: &[f64]) -> f64 {
    (0..a.n_rows())
        .map(|i| a.row(i).1.iter().map(|v| v.abs()).sum::<f64>() / diag[i])
        .fold(0.0, f64::max)
}

/// λ_max of D⁻¹A by POWER_ITERATIONS power iterations: the Rayleigh quotient
/// vᵀAv / vᵀDv (the D inner product, in which D⁻¹A is symmetric). From a fixed start,
/// and with sequential sums, so the bits depend on A alone.
fn power_estimate(a: &Csr, diag: &[f64]) -> f64 {
    let n = a.n_rows();
    // Pseudo-random (a fixed LCG): some of every mode, the top ones included. (A periodic
    // start holds few modes: on the 5-point lattice it underestimated λ_max by a third.)
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut v: Vec<f64> = (0..n)
        .map(|_| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let mut w = vec![0.0; n];
    let mut estimate = 0.0;
    for _ in 0..POWER_ITERATIONS {
        a.map_rows(&v, &mut w, |i, av| av / diag[i]);
        let (mut num, mut den, mut norm) = (0.0, 0.0, 0.0);
        for ((v, w), d) in v.iter().zip(&w).zip(diag) {
            num += v * w * d;
            den += v * v * d;
            norm += w * w;
        }
        estimate = num / den;
        let scale = 1.0 / norm.sqrt();
        for (v, w) in v.iter_mut().zip(&w) {
            *v = w * scale;
        }
    }
    estimate
}

/// The top of a level's smoother interval (and P's ω = 4 / 3 hi).
#[derive(Clone, Copy, Debug)]
enum SmootherBound {
    /// POWER_SAFETY × the power-iteration estimate (times the factor), no higher than
    /// Gershgorin's bound: the default.
    Estimate(f64),
    /// Gershgorin's bound, which always holds λ_max.
    Gershgorin,
}

impl SmootherBound {
    fn of(self, a: &Csr, diag: &[f64]) -> f64 {
        let bound = spectral_bound(a, diag);
        match self {
            SmootherBound::Estimate(scale) => {
                bound.min(scale * POWER_SAFETY * power_estimate(a, diag))
            }
            SmootherBound::Gershgorin => bound,
        }
    }
}

const NOT_AGGREGATED: u32 = u32::MAX;

/// a_ij (j ≠ i) is a strong connection: |a_ij| ≥ θ √(a_ii a_jj).
#[inline]
fn is_strong(i: usize, j: usize, v: f64, diag: &[f64]) -> bool {
    j != i && v * v >= STRENGTH * STRENGTH * (diag[i] * diag[j]).abs()
}

/// Vaněk's three passes over the strength graph: (1) an unknown whose strong neighbours
/// are all free roots an aggregate of itself and them; (2) the rest join the aggregate of
/// their strongest neighbour from pass 1; (3) what is left groups with its free strong
/// neighbours. Unknowns with no strong neighbour stay out of every aggregate (the
/// smoother resolves them: their rows are dominated by the diagonal). Returns each
/// unknown's aggregate (or NOT_AGGREGATED) and the count.
fn aggregate(a: &Csr, diag: &[f64]) -> (Vec<u32>, usize) {
    let n = a.n_rows();
    let strong = |i: usize, j: usize, v: f64| is_strong(i, j, v, diag);
    let mut agg = vec![NOT_AGGREGATED; n];
    let mut count = 0u32;
    let mut has_strong = vec![false; n];
    for i in 0..n {
        let (c, v) = a.row(i);
        has_strong[i] = c.iter().zip(v).any(|(&j, &v)| strong(i, j as usize, v));
        if !has_strong[i] || agg[i] != NOT_AGGREGATED {
            continue;
        }
        let free = c
            .iter()
            .zip(v)
            .all(|(&j, &v)| !strong(i, j as usize, v) || agg[j as usize] == NOT_AGGREGATED);
        if free {
            agg[i] = count;
            for (&j, &v) in c.iter().zip(v) {
                if strong(i, j as usize, v) {
                    agg[j as usize] = count;
                }
            }
            count += 1;
        }
    }
    // Pass 2 reads pass 1's aggregates only, so the order of the rows does not chain.
    let first_pass = agg.clone();
    for i in 0..n {
        if agg[i] != NOT_AGGREGATED || !has_strong[i] {
            continue;
        }
        let (c, v) = a.row(i);
        let mut best = (0.0, NOT_AGGREGATED);
        for (&j, &v) in c.iter().zip(v) {
            let j = j as usize;
            if strong(i, j, v) && first_pass[j] != NOT_AGGREGATED && v.abs() > best.0 {
                best = (v.abs(), first_pass[j]);
            }
        }
        agg[i] = best.1;
    }
    for i in 0..n {
        if agg[i] != NOT_AGGREGATED || !has_strong[i] {
            continue;
        }
        agg[i] = count;
        let (c, v) = a.row(i);
        for (&j, &v) in c.iter().zip(v) {
            if strong(i, j as usize, v) && agg[j as usize] == NOT_AGGREGATED {
                agg[j as usize] = count;
            }
        }
        count += 1;
    }
    (agg, count as usize)
}

/// P = (I − ω D⁻¹ A) T with T the aggregates' indicator scaled to unit columns
/// (1/√|aggregate|) and ω = 4 / (3 ρ) for the estimate ρ of D⁻¹A's largest eigenvalue.
fn smoothed_prolongator(a: &Csr, diag: &[f64], agg: &[u32], n_agg: usize, rho: f64) -> Csr {
    let n = a.n_rows();
    let mut size = vec![0usize; n_agg];
    for &g in agg.iter().filter(|&&g| g != NOT_AGGREGATED) {
        size[g as usize] += 1;
    }
    let t: Vec<f64> = agg
        .iter()
        .map(|&g| {
            if g == NOT_AGGREGATED {
                0.0
            } else {
                1.0 / (size[g as usize] as f64).sqrt()
            }
        })
        .collect();
    let omega = 4.0 / (3.0 * rho);
    let mut p = Csr {
        n_cols: n_agg,
        offsets: Vec::with_capacity(n + 1),
        ..Csr::default()
    };
    p.offsets.push(0);
    let mut acc = vec![0.0; n_agg];
    let mut touched: Vec<u32> = Vec::new();
    let mut seen = vec![false; n_agg];
    for i in 0..n {
        let scale = omega / diag[i];
        let (c, v) = a.row(i);
        let mut add = |g: u32, x: f64| {
            if !seen[g as usize] {
                seen[g as usize] = true;
                touched.push(g);
            }
            acc[g as usize] += x;
        };
        if agg[i] != NOT_AGGREGATED {
            add(agg[i], t[i]);
        }
        for (&j, &v) in c.iter().zip(v) {
            let g = agg[j as usize];
            if g != NOT_AGGREGATED {
                add(g, -scale * v * t[j as usize]);
            }
        }
        touched.sort_unstable();
        for &g in &touched {
            p.cols.push(g);
            p.vals.push(acc[g as usize]);
            acc[g as usize] = 0.0;
            seen[g as usize] = false;
        }
        touched.clear();
        p.offsets.push(p.cols.len());
    }
    p
}

/// A dense Cholesky factor L Lᵀ of the coarsest level, rows of L packed.
struct DenseCholesky {
    n: usize,
    /// Row i of L at i(i+1)/2 .. i(i+1)/2 + i + 1.
    l: Vec<f64>,
}

impl DenseCholesky {
    fn factor(a: &Csr) -> Result<Self, PcgError> {
        let n = a.n_rows();
        let at = |i: usize| i * (i + 1) / 2;
        let mut l = vec![0.0; at(n)];
        for i in 0..n {
            let (c, v) = a.row(i);
            for (&j, &v) in c.iter().zip(v) {
                if (j as usize) <= i {
                    l[at(i) + j as usize] = v;
                }
            }
        }
        for i in 0..n {
            for j in 0..=i {
                let mut s = l[at(i) + j];
                for k in 0..j {
                    s -= l[at(i) + k] * l[at(j) + k];
                }
                if j < i {
                    l[at(i) + j] = s / l[at(j) + j];
                } else if s > 0.0 && s.is_finite() {
                    l[at(i) + i] = s.sqrt();
                } else {
                    return Err(PcgError::FactorBreakdown { row: i, pivot: s });
                }
            }
        }
        Ok(Self { n, l })
    }

    /// x = (L Lᵀ)⁻¹ b, in place.
    fn solve(&self, x: &mut [f64]) {
        let at = |i: usize| i * (i + 1) / 2;
        for i in 0..self.n {
            let row = &self.l[at(i)..at(i) + i];
            let s: f64 = row.iter().zip(&x[..i]).map(|(l, x)| l * x).sum();
            x[i] = (x[i] - s) / self.l[at(i) + i];
        }
        for i in (0..self.n).rev() {
            x[i] /= self.l[at(i) + i];
            let xi = x[i];
            for (xk, l) in x[..i].iter_mut().zip(&self.l[at(i)..at(i) + i]) {
                *xk -= l * xi;
            }
        }
    }
}

/// One level above the coarsest: its matrix, the smoother's data and the transfer to
/// the next level.
struct Level {
    a: Csr,
    inv_diag: Vec<f64>,
    /// The smoother's interval [hi / RATIO, hi] of D⁻¹A's spectrum (and P's ω = 4 / 3hi).
    hi: f64,
    p: Csr,
    /// Pᵀ, stored: restriction then runs over rows like every other product.
    r: Csr,
}

/// The vectors of one level's V-cycle.
struct Work {
    b: Vec<f64>,
    x: Vec<f64>,
    res: Vec<f64>,
    d: Vec<f64>,
}

impl Work {
    fn sized(n: usize) -> Self {
        Work {
            b: vec![0.0; n],
            x: vec![0.0; n],
            res: vec![0.0; n],
            d: vec![0.0; n],
        }
    }
}

/// The coarsest level's solve.
enum Coarsest {
    Dense(DenseCholesky),
    /// One Chebyshev smoothing from zero: p(D⁻¹A) D⁻¹, symmetric positive definite.
    Smoothed(Box<Level>),
}

impl Coarsest {
    fn of(a: Csr, bound: SmootherBound) -> Result<Self, PcgError> {
        if a.n_rows() <= DENSE_MAX {
            return Ok(Coarsest::Dense(DenseCholesky::factor(&a)?));
        }
        let diag = a.diagonal();
        if let Some(row) = diag.iter().position(|&d| d.is_nan() || d <= 0.0) {
            return Err(PcgError::FactorBreakdown {
                row,
                pivot: diag[row],
            });
        }
        let hi = bound.of(&a, &diag);
        Ok(Coarsest::Smoothed(Box::new(Level {
            inv_diag: diag.iter().map(|d| 1.0 / d).collect(),
            hi,
            a,
            p: Csr::default(),
            r: Csr::default(),
        })))
    }

    fn unknowns(&self) -> usize {
        match self {
            Coarsest::Dense(c) => c.n,
            Coarsest::Smoothed(l) => l.a.n_rows(),
        }
    }

    /// b ← A_c⁻¹ b (or its smoothed approximation), in place.
    fn solve(&self, w: &mut Work) {
        match self {
            Coarsest::Dense(c) => c.solve(&mut w.b),
            Coarsest::Smoothed(level) => {
                w.x.iter_mut().for_each(|x| *x = 0.0);
                chebyshev(level, w, true);
                w.b.copy_from_slice(&w.x);
            }
        }
    }
}

/// What a hierarchy is made of, for reports and benchmarks.
#[derive(Clone, Debug, PartialEq)]
pub struct AmgShape {
    /// Unknowns per level, finest first (the last is the dense coarsest).
    pub unknowns: Vec<usize>,
    /// Σ nnz(A_l) / nnz(A_0): the V-cycle's work per fine-level product.
    pub operator_complexity: f64,
}

/// A smoothed-aggregation hierarchy for one matrix, applied as CG's preconditioner.
pub struct Amg {
    levels: Vec<Level>,
    coarsest: Coarsest,
    coarsest_nnz: usize,
    work: Vec<Work>,
}

impl Amg {
    /// Builds the hierarchy of the symmetric positive definite `a` (symmetric pattern and
    /// values, as the PPE's are). Fails only where the coarsest level's dense factor
    /// (or diagonal) finds the matrix not positive definite.
    pub fn new(a: &CsrMatrix<f64>) -> Result<Self, PcgError> {
        Self::build(a, SmootherBound::Estimate(1.0))
    }

    /// The hierarchy with every smoother's interval topped by Gershgorin's bound on
    /// λ_max(D⁻¹A) instead of the power-iteration estimate: the bound always holds λ_max,
    /// so every smoother contracts on the whole spectrum and the V-cycle is symmetric
    /// positive definite, at some iterations' cost (the bound sits 1.3–1.4× above
    /// λ_max on the PPE). What the PCG falls back on where the estimate fell short.
    pub fn with_gershgorin_bounds(a: &CsrMatrix<f64>) -> Result<Self, PcgError> {
        Self::build(a, SmootherBound::Gershgorin)
    }

    /// The hierarchy with the estimate scaled by `scale` (below 1: a smoother interval
    /// short of λ_max, to test the fallback).
    #[cfg(test)]
    pub(crate) fn with_estimate_scaled(a: &CsrMatrix<f64>, scale: f64) -> Result<Self, PcgError> {
        Self::build(a, SmootherBound::Estimate(scale))
    }

    fn build(a: &CsrMatrix<f64>, bound: SmootherBound) -> Result<Self, PcgError> {
        let mut a = Csr::from_nalgebra(a);
        let mut levels = Vec::new();
        while a.n_rows() > COARSEST && levels.len() + 1 < MAX_LEVELS {
            let diag = a.diagonal();
            if diag.iter().any(|&d| d.is_nan() || d <= 0.0) {
                break; // not a positive diagonal: the dense factor reports it
            }
            let (agg, n_agg) = aggregate(&a, &diag);
            if n_agg == 0 || n_agg as f64 > STALL * a.n_rows() as f64 {
                break;
            }
            let rho = bound.of(&a, &diag);
            let p = smoothed_prolongator(&a, &diag, &agg, n_agg, rho);
            let r = p.transpose();
            let coarse = r.multiply(&a.multiply(&p)).symmetrised();
            levels.push(Level {
                inv_diag: diag.iter().map(|d| 1.0 / d).collect(),
                hi: rho,
                a: std::mem::replace(&mut a, coarse),
                p,
                r,
            });
        }
        let coarsest_nnz = a.nnz();
        let coarsest_unknowns = a.n_rows();
        let coarsest = Coarsest::of(a, bound)?;
        let mut work: Vec<Work> = levels.iter().map(|l| Work::sized(l.a.n_rows())).collect();
        work.push(Work::sized(coarsest_unknowns));
        Ok(Self {
            levels,
            coarsest,
            coarsest_nnz,
            work,
        })
    }

    pub fn shape(&self) -> AmgShape {
        let mut unknowns: Vec<usize> = self.levels.iter().map(|l| l.a.n_rows()).collect();
        unknowns.push(self.coarsest.unknowns());
        let nnz: usize = self.levels.iter().map(|l| l.a.nnz()).sum::<usize>() + self.coarsest_nnz;
        let fine = self.levels.first().map_or(self.coarsest_nnz, |l| l.a.nnz());
        AmgShape {
            unknowns,
            operator_complexity: nnz as f64 / fine.max(1) as f64,
        }
    }

    /// Carries this hierarchy over to `a`, a later step's matrix whose row i was row
    /// `old_row[i]` of the one it was built for (`u32::MAX`: a new unknown). The fine
    /// level takes `a` and its diagonal, and P's rows follow their unknowns (a new
    /// unknown's row is empty: the smoother alone treats it). With `galerkin`, the first
    /// coarse matrix is recomputed as Pᵀ a P (its diagonal too); otherwise, and for every
    /// deeper level, the old ones stay. Every choice is symmetric positive definite, so a
    /// valid preconditioner; a stale one is a weaker one. λ_max's estimate is kept.
    pub fn carried_over(&mut self, a: &CsrMatrix<f64>, old_row: &[u32], galerkin: bool) {
        let Some(fine) = self.levels.first_mut() else {
            // One level: nothing to carry over; it is rebuilt (kept where that fails).
            if let Ok(c) = Coarsest::of(Csr::from_nalgebra(a), SmootherBound::Estimate(1.0)) {
                self.coarsest = c;
                self.coarsest_nnz = a.nnz();
                self.work[0] = Work::sized(a.nrows());
            }
            return;
        };
        let n = a.nrows();
        fine.a = Csr::from_nalgebra(a);
        fine.inv_diag = fine.a.diagonal().iter().map(|d| 1.0 / d).collect();
        let old_p = std::mem::take(&mut fine.p);
        let mut p = Csr {
            n_cols: old_p.n_cols,
            offsets: Vec::with_capacity(n + 1),
            ..Csr::default()
        };
        p.offsets.push(0);
        for &o in old_row {
            if o != u32::MAX {
                let (c, v) = old_p.row(o as usize);
                p.cols.extend_from_slice(c);
                p.vals.extend_from_slice(v);
            }
            p.offsets.push(p.cols.len());
        }
        fine.r = p.transpose();
        fine.p = p;
        if galerkin {
            let coarse = fine.r.multiply(&fine.a.multiply(&fine.p)).symmetrised();
            match self.levels.get_mut(1) {
                Some(next) => {
                    next.inv_diag = coarse.diagonal().iter().map(|d| 1.0 / d).collect();
                    next.a = coarse;
                }
                None => {
                    if let Ok(c) = Coarsest::of(coarse, SmootherBound::Estimate(1.0)) {
                        self.coarsest = c;
                    }
                }
            }
        }
        let w = &mut self.work[0];
        for v in [&mut w.b, &mut w.x, &mut w.res, &mut w.d] {
            v.resize(n, 0.0);
        }
    }

    /// z = B r for the V-cycle B.
    pub fn apply(&mut self, r: &[f64], z: &mut [f64]) {
        let depth = self.levels.len();
        self.work[0].b.copy_from_slice(r);
        for l in 0..depth {
            let (upper, lower) = self.work.split_at_mut(l + 1);
            let (w, next) = (&mut upper[l], &mut lower[0]);
            let level = &self.levels[l];
            w.x.iter_mut().for_each(|x| *x = 0.0);
            chebyshev(level, w, true);
            let Work { b, x, res, .. } = w;
            level.a.map_rows(x, res, |i, ax| b[i] - ax);
            level.r.map_rows(res, &mut next.b, |_, v| v);
        }
        self.coarsest.solve(&mut self.work[depth]);
        for l in (0..depth).rev() {
            let (upper, lower) = self.work.split_at_mut(l + 1);
            let (w, next) = (&mut upper[l], &lower[0]);
            let level = &self.levels[l];
            // The coarse correction: x += P x_c (x_c is the next level's x, or the
            // coarsest's b, solved in place).
            let coarse = if l + 1 == depth { &next.b } else { &next.x };
            let Work { x, res, .. } = w;
            level.p.map_rows(coarse, res, |_, v| v);
            for (x, c) in x.iter_mut().zip(res.iter()) {
                *x += c;
            }
            chebyshev(level, w, false);
        }
        if depth == 0 {
            z.copy_from_slice(&self.work[0].b);
        } else {
            z.copy_from_slice(&self.work[0].x);
        }
    }
}

/// x ← x + p(D⁻¹A) D⁻¹ (b − A x), p the Chebyshev polynomial of degree DEGREE − 1 for
/// the interval [hi / RATIO, hi] (the three-term recurrence of Adams, Brezina, Hu &
/// Tuminaro 2003). `from_zero`: x is 0, so the first residual is b itself. The same
/// polynomial before and after the coarse correction keeps the V-cycle symmetric.
fn chebyshev(level: &Level, w: &mut Work, from_zero: bool) {
    let Work { b, x, res, d } = w;
    let (a, inv_diag) = (&level.a, &level.inv_diag);
    let (hi, lo) = (level.hi, level.hi / RATIO);
    let theta = 0.5 * (hi + lo);
    let delta = 0.5 * (hi - lo);
    let sigma = theta / delta;
    let mut rho = 1.0 / sigma;
    if from_zero {
        res.copy_from_slice(b);
    } else {
        a.map_rows(x, res, |i, ax| b[i] - ax);
    }
    for ((d, r), inv) in d.iter_mut().zip(res.iter()).zip(inv_diag) {
        *d = r * inv / theta;
    }
    for _ in 1..DEGREE {
        for (x, d) in x.iter_mut().zip(d.iter()) {
            *x += d;
        }
        // res = b − A x, afresh: one product, as r −= A d would be, without its drift.
        a.map_rows(x, res, |i, ax| b[i] - ax);
        let rho_new = 1.0 / (2.0 * sigma - rho);
        let (c_d, c_r) = (rho_new * rho, 2.0 * rho_new / delta);
        for ((d, r), inv) in d.iter_mut().zip(res.iter()).zip(inv_diag) {
            *d = c_d * *d + c_r * r * inv;
        }
        rho = rho_new;
    }
    for (x, d) in x.iter_mut().zip(d.iter()) {
        *x += d;
    }
}
