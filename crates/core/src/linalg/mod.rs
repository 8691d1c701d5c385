//! The pressure Poisson equation's linear algebra: a symmetric positive definite matrix in
//! compressed-row storage (nalgebra-sparse's `CsrMatrix`) and a preconditioned conjugate
//! gradient with an incomplete Cholesky IC(0) preconditioner (ICCG, the MPS standard), a
//! complete one in envelope storage, smoothed-aggregation algebraic multigrid ([`amg`]) or
//! a Jacobi one.
//!
//! Everything here runs in a fixed order (the multigrid's row-parallel products included:
//! each row is summed the same way on any split), so the result is bit-identical on any
//! number of threads.

pub mod amg;

use nalgebra_sparse::CsrMatrix;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Preconditioner {
    /// Incomplete Cholesky with the sparsity of the matrix itself.
    #[default]
    IncompleteCholesky,
    /// Modified incomplete Cholesky MIC(0) (Gustafsson 1978): the fill that IC(0) drops is
    /// added to the diagonal (times 0.97), keeping A's row sums nearly; the same factor
    /// L Lᵀ and triangular solves as IC(0) otherwise. Fewer iterations on a regular
    /// Poisson grid (tests: 18 vs 25) and on the paper's PPE (measured to t = 1 s with the
    /// unknowns numbered by columns: 21.5 vs 33.0 per step).
    ModifiedIncompleteCholesky,
    /// The diagonal.
    Jacobi,
    /// The complete Cholesky factor L Lᵀ = A in A's envelope (profile, "skyline") storage:
    /// row i of L is stored densely from its first nonzero column to the diagonal, which
    /// holds all of the factor's fill. Its cost is Σ wᵢ²/2 for envelope widths wᵢ, so it
    /// pays where the unknowns are numbered with a narrow envelope (the solver numbers the
    /// PPE's column by column); PCG then stops after one or two iterations.
    EnvelopeCholesky,
    /// Smoothed-aggregation algebraic multigrid ([`amg::Amg`]), one V-cycle per
    /// iteration: the iteration count barely grows with the number of unknowns, so the
    /// solve's cost grows about linearly with it.
    #[serde(alias = "amg")]
    AlgebraicMultigrid,
    /// By the matrix, each step: the envelope Cholesky factor while its envelope is
    /// narrow ([`envelope_profile`] below [`AUTO_ENVELOPE_PROFILE`]), multigrid otherwise.
    Auto,
}

/// `auto`'s crossover: the envelope Cholesky factor costs about Σ_i b_i² (b_i: how far
/// left of the diagonal row i's first entry lies), multigrid about a fixed multiple of
/// the matrix's entries, so their ratio decides. Measured (docs/pressure-solve.md; each PPE
/// from zero, back to back), envelope / multigrid time against Σ b_i² / nnz: 0.33–0.61 at
/// 123–191 (barge, hydrostatic column, the paper's case at 1 cm later in the run), 0.94
/// at 351 (the paper's case at 1 cm, t = 0), 1.07 at 508 (Martin & Moyce's column at 1/20
/// of its width), 1.9–2.0 at 1166–1346 (Lobovský's tank; the paper's case at 5 mm),
/// 2.6–3.2 at 2000 (Martin & Moyce at 1/40; the speed benchmark's dam break).
pub const AUTO_ENVELOPE_PROFILE: f64 = 400.0;

/// Σ_i b_i² / nnz(A) for a matrix with sorted columns, b_i = i − (row i's first column),
/// what the envelope factor's work per matrix entry grows with.
pub fn envelope_profile(a: &CsrMatrix<f64>) -> f64 {
    let (ao, ac) = (a.row_offsets(), a.col_indices());
    let sum: f64 = (0..a.nrows())
        .filter(|&i| ao[i] < ao[i + 1])
        .map(|i| {
            let b = i.saturating_sub(ac[ao[i]]) as f64;
            b * b
        })
        .sum();
    sum / a.nnz().max(1) as f64
}

impl Preconditioner {
    /// The preconditioner used for the system `a` (resolves [`Self::Auto`]).
    pub fn for_system(self, a: &CsrMatrix<f64>) -> Preconditioner {
        match self {
            Preconditioner::Auto if envelope_profile(a) < AUTO_ENVELOPE_PROFILE => {
                Preconditioner::EnvelopeCholesky
            }
            Preconditioner::Auto => Preconditioner::AlgebraicMultigrid,
            other => other,
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub struct PcgSettings {
    /// Stop when ‖b − A x‖ ≤ tolerance · ‖b‖.
    pub tolerance: f64,
    pub max_iterations: usize,
    pub preconditioner: Preconditioner,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PcgReport {
    pub iterations: usize,
    /// ‖b − A x‖ / ‖b‖ at exit (0 when b = 0).
    pub relative_residual: f64,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PcgError {
    #[error(
        "conjugate gradient did not converge: relative residual {relative_residual:.3e} after {iterations} iterations"
    )]
    NotConverged {
        iterations: usize,
        relative_residual: f64,
    },
    #[error("conjugate gradient broke down (pᵀAp = {0:.3e}): the matrix is not positive definite")]
    Breakdown(f64),
    #[error("the preconditioner is not positive definite (rᵀ M⁻¹ r = {0:.3e})")]
    PreconditionerBreakdown(f64),
    #[error(
        "Cholesky factor broke down at row {row} (pivot {pivot:.3e}): the matrix is not positive definite"
    )]
    FactorBreakdown { row: usize, pivot: f64 },
}

/// How an incomplete Cholesky factorisation treats the fill that falls outside A's
/// pattern: IC(0) drops it, MIC(0) (Gustafsson 1978) adds it to the diagonal.
#[derive(Clone, Copy, Debug)]
struct Fill {
    /// Fraction of the dropped fill moved to the diagonal: 0 for IC(0); MIC(0) moves
    /// Bridson's 0.97 (1 can make pivots vanish), which keeps A's row sums nearly.
    to_diagonal: f64,
    /// A pivot not above this fraction of |a_ii| is not used: the row falls back to the
    /// diagonal (see [`IncompleteCholesky::factor`]).
    min_pivot: f64,
}

impl Fill {
    /// IC(0): the fill is dropped. It cannot break down on the M-matrices of the PPE;
    /// should rounding make a pivot non-positive anyway, that row falls back.
    const DROP: Fill = Fill {
        to_diagonal: 0.0,
        min_pivot: 1e-12,
    };
    /// MIC(0): moving the fill to the diagonal can make pivots small, so a pivot below a
    /// quarter of a_ii falls back.
    const MODIFIED: Fill = Fill {
        to_diagonal: 0.97,
        min_pivot: 0.25,
    };
}

/// The lower triangle L of an incomplete Cholesky factorisation A ≈ L Lᵀ with A's
/// sparsity (IC(0), or MIC(0) by its [`Fill`]), in compressed rows with the diagonal
/// stored last in each row.
struct IncompleteCholesky {
    offsets: Vec<usize>,
    /// Column indices as u32: less to stream through per iteration.
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl IncompleteCholesky {
    /// Row by row (the IKJ form) over a copy of A, whose lower part becomes row i of L and
    /// whose upper part row i of Lᵀ: once L_ik is known, row k of Lᵀ updates the rest of
    /// row i. So each L_ij = (a_ij − Σ_{k<j} L_ik L_jk) / L_jj is built by subtracting its
    /// terms in ascending k over the common pattern, and L_ii = √(a_ii − Σ_{k<i} L_ik²)
    /// with the sum taken first: the arithmetic, and the bits, of the left-looking IC(0).
    /// A's pattern and values must be symmetric (the PPE's are, bit for bit).
    ///
    /// IC(0) needs only the columns left of i, so the rows of Lᵀ are copied from the
    /// finished rows of L. MIC(0) also needs the fill at (i, j) right of the diagonal,
    /// L_ik L_jk with j > i, before row j of L exists: it builds the rows of Lᵀ by the same
    /// updates, L_ij^T = (a_ij − Σ_{k<i} L_ik L_jk) / L_ii, which give the bits that row j
    /// later gets for L_ji. The fill outside the pattern on either side of the diagonal is
    /// summed, and `fill.to_diagonal` of it subtracted from the pivot.
    ///
    /// A pivot not above `fill.min_pivot` |a_ii| falls back to the diagonal for that row:
    /// L_ii = √|a_ii| and the row's off-diagonal entries dropped (left out of the later
    /// rows too).
    fn factor(a: &CsrMatrix<f64>, fill: Fill) -> Self {
        let n = a.nrows();
        let (ao, ac, av) = (a.row_offsets(), a.col_indices(), a.values());
        let modified = fill.to_diagonal != 0.0;
        // The first entry of each row right of the diagonal; the next one of them that a
        // finished row of L is copied into.
        let upper: Vec<usize> = (0..n)
            .map(|i| ao[i] + ac[ao[i]..ao[i + 1]].partition_point(|&c| c <= i))
            .collect();
        let mut next_upper = upper.clone();
        let mut w = av.to_vec();
        let mut l_diag = vec![0.0; n];
        let mut fell_back = vec![false; n];
        // Position of column j in the current row, or usize::MAX.
        let mut at = vec![usize::MAX; n];
        let mut offsets = Vec::with_capacity(n + 1);
        let mut cols: Vec<u32> = Vec::with_capacity(av.len() / 2 + n);
        let mut vals: Vec<f64> = Vec::with_capacity(av.len() / 2 + n);
        offsets.push(0);
        for i in 0..n {
            let (s, e) = (ao[i], ao[i + 1]);
            for p in s..e {
                at[ac[p]] = p;
            }
            let lower = s + ac[s..e].partition_point(|&c| c < i);
            let a_ii = if lower < upper[i] { av[lower] } else { 0.0 };
            // Σ L_ik² as an iterator's sum (from −0.0), and the dropped fill.
            let (mut sum_sq, mut dropped) = (-0.0, 0.0);
            for p in s..lower {
                let k = ac[p];
                let l_ik = w[p] / l_diag[k];
                w[p] = l_ik;
                sum_sq += l_ik * l_ik;
                for q in upper[k]..ao[k + 1] {
                    let j = ac[q];
                    if j >= i {
                        if !modified {
                            break;
                        }
                        if j == i {
                            continue; // the pivot's own sum
                        }
                    } else if fell_back[j] {
                        continue; // a dropped row of L
                    }
                    let update = l_ik * w[q];
                    match at[j] {
                        usize::MAX => dropped += update,
                        pos => w[pos] -= update,
                    }
                }
            }
            let pivot = a_ii - sum_sq - fill.to_diagonal * dropped;
            let l_ii = if pivot > fill.min_pivot * a_ii.abs() {
                cols.extend(ac[s..lower].iter().map(|&k| k as u32));
                vals.extend_from_slice(&w[s..lower]);
                pivot.sqrt()
            } else {
                fell_back[i] = true;
                w[upper[i]..e].copy_from_slice(&av[upper[i]..e]);
                a_ii.abs().max(f64::MIN_POSITIVE).sqrt()
            };
            l_diag[i] = l_ii;
            cols.push(i as u32);
            vals.push(l_ii);
            offsets.push(cols.len());
            if modified {
                for v in &mut w[upper[i]..e] {
                    *v /= l_ii;
                }
            }
            // Row i of L into the rows of Lᵀ above it (for MIC(0), the bits they have).
            for p in s..lower {
                let k = ac[p];
                debug_assert_eq!(ac[next_upper[k]], i, "a symmetric pattern");
                w[next_upper[k]] = w[p];
                next_upper[k] += 1;
            }
            for p in s..e {
                at[ac[p]] = usize::MAX;
            }
        }
        Self {
            offsets,
            cols,
            vals,
        }
    }

    /// z = (L Lᵀ)⁻¹ r. The loops run over row slices (no index checks inside a row); the
    /// arithmetic and its order are those of plain index loops. (Multiplying by stored
    /// reciprocals of L_ii saved 15 % of the solve with the unknowns in particle order, and
    /// 2–5 % once they are numbered by columns (measured): not worth the changed bits.)
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        // Forward: L y = r.
        for i in 0..n {
            let (s, e) = (self.offsets[i], self.offsets[i + 1] - 1);
            let mut acc = r[i];
            for (v, &c) in self.vals[s..e].iter().zip(&self.cols[s..e]) {
                acc -= v * z[c as usize];
            }
            z[i] = acc / self.vals[e];
        }
        // Backward: Lᵀ x = y, column-oriented over the rows of L.
        for i in (0..n).rev() {
            let (s, e) = (self.offsets[i], self.offsets[i + 1] - 1);
            z[i] /= self.vals[e];
            let zi = z[i];
            for (v, &c) in self.vals[s..e].iter().zip(&self.cols[s..e]) {
                z[c as usize] -= v * zi;
            }
        }
    }
}

/// The complete Cholesky factor in envelope storage (see
/// [`Preconditioner::EnvelopeCholesky`]).
struct EnvelopeCholesky {
    /// First column of each row's envelope.
    first: Vec<usize>,
    /// Start of each row in `vals`; row i holds L[i, first[i]..=i].
    start: Vec<usize>,
    vals: Vec<f64>,
}

impl EnvelopeCholesky {
    fn factor(a: &CsrMatrix<f64>) -> Result<Self, PcgError> {
        let n = a.nrows();
        let (ao, ac, av) = (a.row_offsets(), a.col_indices(), a.values());
        let first: Vec<usize> = (0..n)
            .map(|i| ac[ao[i]..ao[i + 1]].first().map_or(i, |&c| c.min(i)))
            .collect();
        let mut start = Vec::with_capacity(n + 1);
        start.push(0);
        for i in 0..n {
            start.push(start[i] + i - first[i] + 1);
        }
        let mut vals = vec![0.0; start[n]];
        for i in 0..n {
            for idx in ao[i]..ao[i + 1] {
                let c = ac[idx];
                if c <= i {
                    vals[start[i] + c - first[i]] = av[idx];
                }
            }
        }
        factor_rows(&first, &start, &mut vals)?;
        Ok(Self { first, start, vals })
    }

    /// z = (L Lᵀ)⁻¹ r.
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        for i in 0..n {
            let (fi, si, ei) = (self.first[i], self.start[i], self.start[i + 1] - 1);
            let dot = dot4(&self.vals[si..ei], &z[fi..i]);
            z[i] = (r[i] - dot) / self.vals[ei];
        }
        for i in (0..n).rev() {
            let (fi, si, ei) = (self.first[i], self.start[i], self.start[i + 1] - 1);
            z[i] /= self.vals[ei];
            let zi = z[i];
            for (zk, l) in z[fi..i].iter_mut().zip(&self.vals[si..ei]) {
                *zk -= l * zi;
            }
        }
    }
}

/// Σ aᵢbᵢ with four running sums (lanes i mod 4), then (s₀ + s₁) + (s₂ + s₃) + the tail:
/// a single running sum makes each multiply-add wait for the one before. [`dot4_avx2`]
/// does exactly these operations four lanes at a time (Rust fuses no multiply-add), so
/// both give the same bits.
#[inline(always)]
fn dot4(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ra.iter().zip(rb) {
        tail += x * y;
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + tail
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn dot4_avx2(a: &[f64], b: &[f64]) -> f64 {
    use std::arch::x86_64::*;
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut k = 0;
    let mut acc = _mm256_setzero_pd();
    while k + 4 <= n {
        // SAFETY: k + 4 <= n = the length of both slices.
        let (x, y) = unsafe {
            (
                _mm256_loadu_pd(a.as_ptr().add(k)),
                _mm256_loadu_pd(b.as_ptr().add(k)),
            )
        };
        acc = _mm256_add_pd(acc, _mm256_mul_pd(x, y));
        k += 4;
    }
    let mut lanes = [0.0f64; 4];
    // SAFETY: `lanes` holds four f64.
    unsafe { _mm256_storeu_pd(lanes.as_mut_ptr(), acc) };
    let mut tail = 0.0;
    for (x, y) in a[k..].iter().zip(&b[k..]) {
        tail += x * y;
    }
    ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) + tail
}

/// The row loop of [`EnvelopeCholesky::factor`], built twice: for generic x86-64 and,
/// chosen at run time, with AVX2 (four lanes per instruction); the same bits either way.
fn factor_rows(first: &[usize], start: &[usize], vals: &mut [f64]) -> Result<(), PcgError> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2 (checked just above).
        return unsafe { factor_rows_avx2(first, start, vals) };
    }
    factor_rows_body(first, start, vals, dot4)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn factor_rows_avx2(first: &[usize], start: &[usize], vals: &mut [f64]) -> Result<(), PcgError> {
    // The closure inherits this function's AVX2, so `dot4_avx2` inlines into the loop.
    factor_rows_body(first, start, vals, |a, b| dot4_avx2(a, b))
}

#[inline(always)]
fn factor_rows_body(
    first: &[usize],
    start: &[usize],
    vals: &mut [f64],
    dot: impl Fn(&[f64], &[f64]) -> f64,
) -> Result<(), PcgError> {
    let n = first.len();
    let mut inv_diag = vec![0.0; n];
    // L_ij = (a_ij − Σ_{k<j} L_ik L_jk) / L_jj for j < i, then L_ii, row by row; the rows
    // j that row i reads lie just before it, in cache. (Measured slower: column by column,
    // and two rows interleaved.)
    for i in 0..n {
        let (fi, si) = (first[i], start[i]);
        let (done, row) = vals.split_at_mut(si);
        let row = &mut row[..i - fi + 1];
        for j in fi..i {
            let (fj, sj) = (first[j], start[j]);
            let k0 = fi.max(fj);
            let d = dot(&row[k0 - fi..j - fi], &done[sj + k0 - fj..sj + j - fj]);
            row[j - fi] = (row[j - fi] - d) * inv_diag[j];
        }
        let pivot = row[i - fi] - dot(&row[..i - fi], &row[..i - fi]);
        if !(pivot > 0.0 && pivot.is_finite()) {
            return Err(PcgError::FactorBreakdown { row: i, pivot });
        }
        row[i - fi] = pivot.sqrt();
        inv_diag[i] = 1.0 / row[i - fi];
    }
    Ok(())
}

enum Precond {
    Ic(IncompleteCholesky),
    Envelope(EnvelopeCholesky),
    Multigrid(Box<amg::Amg>),
    Jacobi(Vec<f64>),
}

impl Precond {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) {
        match self {
            Precond::Ic(ic) => ic.apply(r, z),
            Precond::Envelope(ch) => ch.apply(r, z),
            Precond::Multigrid(mg) => mg.apply(r, z),
            Precond::Jacobi(inv) => {
                for ((z, r), d) in z.iter_mut().zip(r).zip(inv.iter()) {
                    *z = r * d;
                }
            }
        }
    }
}

/// y = A x. Sequential: at the PPE's few thousand rows a parallel split costs more in
/// fork–join than it saves (measured).
pub fn spmv(a: &CsrMatrix<f64>, x: &[f64], y: &mut [f64]) {
    let (ao, ac, av) = (a.row_offsets(), a.col_indices(), a.values());
    for (i, yi) in y.iter_mut().enumerate() {
        let (s, e) = (ao[i], ao[i + 1]);
        let mut acc = 0.0;
        for (v, &c) in av[s..e].iter().zip(&ac[s..e]) {
            acc += v * x[c];
        }
        *yi = acc;
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// x += α p and r −= α q in one pass; returns the new rᵀr. Sequential: at a few thousand
/// unknowns a parallel split costs more than it saves.
fn update_and_norm(x: &mut [f64], r: &mut [f64], p: &[f64], q: &[f64], alpha: f64) -> f64 {
    let mut rr = 0.0;
    for i in 0..x.len() {
        x[i] += alpha * p[i];
        r[i] -= alpha * q[i];
        rr += r[i] * r[i];
    }
    rr
}

/// ‖b‖, or None (with x set to 0, the solution) where b = 0 or the system is empty.
fn rhs_norm(a: &CsrMatrix<f64>, b: &[f64], x: &mut [f64]) -> Option<f64> {
    assert_eq!(a.nrows(), b.len());
    assert_eq!(x.len(), b.len());
    let b_norm = dot(b, b).sqrt();
    if b.is_empty() || b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return None;
    }
    Some(b_norm)
}

/// Solves A x = b for a symmetric positive definite A, starting from the `x` it is given
/// (the solver passes the last step's pressure: a warm start).
pub fn solve_pcg(
    a: &CsrMatrix<f64>,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
) -> Result<PcgReport, PcgError> {
    solve_pcg_phases(a, b, x, settings).map(|(report, _)| report)
}

/// [`solve_pcg`], with the time spent building the preconditioner (the factor or the
/// multigrid hierarchy) returned beside the report, so that the two phases are timed apart.
pub fn solve_pcg_phases(
    a: &CsrMatrix<f64>,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
) -> Result<(PcgReport, Duration), PcgError> {
    let Some(b_norm) = rhs_norm(a, b, x) else {
        return Ok((PcgReport::default(), Duration::ZERO));
    };
    let n = b.len();
    let setup = Instant::now();
    let mut precond = match settings.preconditioner.for_system(a) {
        Preconditioner::IncompleteCholesky => {
            Precond::Ic(IncompleteCholesky::factor(a, Fill::DROP))
        }
        Preconditioner::ModifiedIncompleteCholesky => {
            Precond::Ic(IncompleteCholesky::factor(a, Fill::MODIFIED))
        }
        Preconditioner::EnvelopeCholesky => Precond::Envelope(EnvelopeCholesky::factor(a)?),
        Preconditioner::AlgebraicMultigrid => Precond::Multigrid(Box::new(amg::Amg::new(a)?)),
        Preconditioner::Auto => unreachable!("resolved by for_system"),
        Preconditioner::Jacobi => Precond::Jacobi(a.diagonal_as_csr().triplet_iter().fold(
            vec![1.0; n],
            |mut d, (i, _, v)| {
                d[i] = if *v != 0.0 { 1.0 / v } else { 1.0 };
                d
            },
        )),
    };
    let mut setup = setup.elapsed();
    let Precond::Multigrid(first) = precond else {
        let report = iterate(a, b, x, settings, b_norm, |r, z| precond.apply(r, z))?;
        return Ok((report, setup));
    };
    let (report, rebuilt) = multigrid_with_fallback(a, b, x, settings, b_norm, *first)?;
    setup += rebuilt;
    Ok((report, setup))
}

/// PCG with the multigrid hierarchy `first`; where its V-cycle turns out indefinite
/// (rᵀ M⁻¹ r ≤ 0: a smoother interval from a power-iteration estimate that fell short of
/// λ_max, seen once at d0 = 5 mm on the paper's case after 4 233 steps), the hierarchy is
/// rebuilt with Gershgorin's bounds, which make it positive definite, and the solve starts
/// again from the given x. Returns the report (the iterations of both tries) and the time
/// the rebuild took. The same system always takes the same path, so the bits stay a
/// function of the state.
fn multigrid_with_fallback(
    a: &CsrMatrix<f64>,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
    b_norm: f64,
    mut first: amg::Amg,
) -> Result<(PcgReport, Duration), PcgError> {
    let start = x.to_vec();
    let mut cycles = 0;
    let tried = iterate(a, b, x, settings, b_norm, |r, z| {
        cycles += 1;
        first.apply(r, z)
    });
    match tried {
        Err(PcgError::PreconditionerBreakdown(_)) => {
            x.copy_from_slice(&start);
            let rebuild = Instant::now();
            let mut safe = amg::Amg::with_gershgorin_bounds(a)?;
            let rebuilt = rebuild.elapsed();
            let mut report = iterate(a, b, x, settings, b_norm, |r, z| safe.apply(r, z))?;
            // The failed try's iterations: one per V-cycle after the first.
            report.iterations += cycles - 1;
            Ok((report, rebuilt))
        }
        other => other.map(|report| (report, Duration::ZERO)),
    }
}

/// [`solve_pcg`] with a multigrid hierarchy built beforehand, perhaps for another matrix
/// of the same size: any symmetric positive definite hierarchy is a valid preconditioner,
/// a stale one only a weaker one. (For measuring what reusing a hierarchy saves;
/// `settings.preconditioner` is not read.)
pub fn solve_pcg_with_multigrid(
    a: &CsrMatrix<f64>,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
    hierarchy: &mut amg::Amg,
) -> Result<PcgReport, PcgError> {
    let Some(b_norm) = rhs_norm(a, b, x) else {
        return Ok(PcgReport::default());
    };
    iterate(a, b, x, settings, b_norm, |r, z| hierarchy.apply(r, z))
}

/// The PCG iterations from `x`, with z = M⁻¹ r by `precondition`.
fn iterate(
    a: &CsrMatrix<f64>,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
    b_norm: f64,
    mut precondition: impl FnMut(&[f64], &mut [f64]),
) -> Result<PcgReport, PcgError> {
    let n = b.len();
    let mut r = vec![0.0; n];
    spmv(a, x, &mut r);
    for (ri, bi) in r.iter_mut().zip(b) {
        *ri = bi - *ri;
    }
    let target = settings.tolerance * b_norm;
    let mut r_norm = dot(&r, &r).sqrt();
    if r_norm <= target {
        return Ok(PcgReport {
            iterations: 0,
            relative_residual: r_norm / b_norm,
        });
    }
    let mut z = vec![0.0; n];
    precondition(&r, &mut z);
    let mut p = z.clone();
    let mut q = vec![0.0; n];
    let mut rz = dot(&r, &z);
    for it in 1..=settings.max_iterations {
        spmv(a, &p, &mut q);
        let pq = dot(&p, &q);
        if pq <= 0.0 || !pq.is_finite() {
            return Err(PcgError::Breakdown(pq));
        }
        let alpha = rz / pq;
        r_norm = update_and_norm(x, &mut r, &p, &q, alpha).sqrt();
        if r_norm <= target {
            return Ok(PcgReport {
                iterations: it,
                relative_residual: r_norm / b_norm,
            });
        }
        precondition(&r, &mut z);
        let rz_new = dot(&r, &z);
        // rᵀ M⁻¹ r > 0 for a positive definite preconditioner: a check on the multigrid
        // cycle's (the others are positive definite by construction).
        if rz_new <= 0.0 || !rz_new.is_finite() {
            return Err(PcgError::PreconditionerBreakdown(rz_new));
        }
        let beta = rz_new / rz;
        rz = rz_new;
        for (pi, zi) in p.iter_mut().zip(&z) {
            *pi = zi + beta * *pi;
        }
    }
    Err(PcgError::NotConverged {
        iterations: settings.max_iterations,
        relative_residual: r_norm / b_norm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 dot product gives the generic one's bits, for every tail length.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_avx2_dot_product_has_the_generic_ones_bits() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this processor: nothing to compare");
            return;
        }
        let mut state = 7u64;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e3
        };
        for n in 0..40 {
            let a: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let b: Vec<f64> = (0..n).map(|_| rnd()).collect();
            // SAFETY: the processor has AVX2 (checked above).
            let fast = unsafe { dot4_avx2(&a, &b) };
            assert_eq!(fast.to_bits(), dot4(&a, &b).to_bits(), "n = {n}");
        }
    }

    /// A random symmetric matrix with a symmetric pattern: about `degree` entries per row
    /// within `band` of the diagonal, a diagonal of `dominance` times the row's Σ|a_ij|
    /// (below 1 some IC(0) pivots fail), off-diagonals negative or, with `mixed`, of either
    /// sign.
    fn random_symmetric(
        n: usize,
        band: usize,
        dominance: f64,
        mixed: bool,
        seed: u64,
    ) -> CsrMatrix<f64> {
        let mut state = seed;
        let mut rnd = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut entries = std::collections::BTreeMap::new();
        for i in 0..n {
            for _ in 0..6 {
                let j = i + 1 + (rnd() * band as f64) as usize;
                let v = if mixed { rnd() - 0.3 } else { -rnd() };
                if j < n {
                    entries.insert((i, j), v);
                    entries.insert((j, i), v);
                }
            }
        }
        let mut coo = nalgebra_sparse::CooMatrix::new(n, n);
        let mut row_sum = vec![0.0f64; n];
        for (&(i, j), &v) in &entries {
            coo.push(i, j, v);
            row_sum[i] += v.abs();
        }
        for (i, s) in row_sum.iter().enumerate() {
            coo.push(i, i, dominance * s + 1e-3);
        }
        CsrMatrix::from(&coo)
    }

    /// IC(0) as it was factored before it shared its code with MIC(0): left-looking, each
    /// L_ik a merge over the common pattern of rows i and k; a failed pivot drops the row.
    fn left_looking_ic0(a: &CsrMatrix<f64>) -> IncompleteCholesky {
        let n = a.nrows();
        let (ao, ac, av) = (a.row_offsets(), a.col_indices(), a.values());
        let (mut offsets, mut cols, mut vals) = (vec![0], Vec::<u32>::new(), Vec::new());
        for i in 0..n {
            let row_start = cols.len();
            let mut diag = 0.0;
            for idx in ao[i]..ao[i + 1] {
                let k = ac[idx];
                if k >= i {
                    diag = if k == i { av[idx] } else { 0.0 };
                    break;
                }
                let (ks, ke) = (offsets[k], offsets[k + 1] - 1);
                let mut s = av[idx];
                let (mut p, mut q) = (row_start, ks);
                while p < cols.len() && q < ke {
                    match cols[p].cmp(&cols[q]) {
                        std::cmp::Ordering::Less => p += 1,
                        std::cmp::Ordering::Greater => q += 1,
                        std::cmp::Ordering::Equal => {
                            s -= vals[p] * vals[q];
                            p += 1;
                            q += 1;
                        }
                    }
                }
                cols.push(k as u32);
                vals.push(s / vals[ke]);
            }
            let sum_sq: f64 = vals[row_start..].iter().map(|v| v * v).sum();
            let pivot = diag - sum_sq;
            let l_ii = if pivot > 1e-12 * diag.abs() {
                pivot.sqrt()
            } else {
                vals.truncate(row_start);
                cols.truncate(row_start);
                diag.abs().max(f64::MIN_POSITIVE).sqrt()
            };
            cols.push(i as u32);
            vals.push(l_ii);
            offsets.push(cols.len());
        }
        IncompleteCholesky {
            offsets,
            cols,
            vals,
        }
    }

    /// The shared factorisation gives IC(0) the left-looking form's bits, also where
    /// pivots fail and rows fall back to the diagonal.
    #[test]
    fn ic0_has_the_left_looking_factors_bits() {
        let mut fallbacks = 0;
        for seed in 0..60 {
            let n = 40 + 7 * seed as usize;
            let dominance = [1.0, 0.6, 0.3][seed as usize % 3];
            let a = random_symmetric(n, 30, dominance, seed % 2 == 0, seed);
            let (shared, reference) = (
                IncompleteCholesky::factor(&a, Fill::DROP),
                left_looking_ic0(&a),
            );
            assert_eq!(shared.offsets, reference.offsets, "seed {seed}");
            assert_eq!(shared.cols, reference.cols, "seed {seed}");
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert!(bits(&shared.vals) == bits(&reference.vals), "seed {seed}");
            fallbacks += (0..n)
                .filter(|&i| reference.offsets[i + 1] - reference.offsets[i] == 1)
                .filter(|&i| a.row_offsets()[i + 1] - a.row_offsets()[i] > 1)
                .count();
        }
        assert!(
            fallbacks > 0,
            "no row fell back: the fallback is not tested"
        );
    }

    /// The row sums L Lᵀ 1 = L (Lᵀ 1) of a factor.
    fn row_sums(l: &IncompleteCholesky) -> Vec<f64> {
        let n = l.offsets.len() - 1;
        let mut lt_one = vec![0.0; n];
        for i in 0..n {
            for p in l.offsets[i]..l.offsets[i + 1] {
                lt_one[l.cols[p] as usize] += l.vals[p];
            }
        }
        (0..n)
            .map(|i| {
                (l.offsets[i]..l.offsets[i + 1])
                    .map(|p| l.vals[p] * lt_one[l.cols[p] as usize])
                    .sum()
            })
            .collect()
    }

    /// With all of the dropped fill moved to the diagonal, on both sides of it, L Lᵀ keeps
    /// A's row sums, which IC(0) does not.
    #[test]
    fn mic0_with_all_the_fill_keeps_the_row_sums() {
        let a = random_symmetric(120, 15, 1.0, false, 3);
        let n = a.nrows();
        let mut a_one = vec![0.0; n];
        spmv(&a, &vec![1.0; n], &mut a_one);
        let error = |l: &IncompleteCholesky| {
            let sums = row_sums(l);
            (0..n)
                .map(|i| (sums[i] - a_one[i]).abs())
                .fold(0.0, f64::max)
        };
        let all = Fill {
            to_diagonal: 1.0,
            min_pivot: 0.0,
        };
        let mic = error(&IncompleteCholesky::factor(&a, all));
        let ic = error(&IncompleteCholesky::factor(&a, Fill::DROP));
        assert!(
            mic < 1e-12,
            "MIC(0) with all the fill: row sums off by {mic:e}"
        );
        assert!(
            ic > 1e-3,
            "IC(0): row sums off by only {ic:e}: nothing dropped"
        );
    }

    /// The 5-point Laplacian of an `nx` × `ny` grid with Dirichlet walls (SPD).
    fn laplacian(nx: usize, ny: usize) -> CsrMatrix<f64> {
        let n = nx * ny;
        let mut coo = nalgebra_sparse::CooMatrix::new(n, n);
        for y in 0..ny {
            for x in 0..nx {
                let i = y * nx + x;
                coo.push(i, i, 4.0);
                if x > 0 {
                    coo.push(i, i - 1, -1.0);
                }
                if x + 1 < nx {
                    coo.push(i, i + 1, -1.0);
                }
                if y > 0 {
                    coo.push(i, i - nx, -1.0);
                }
                if y + 1 < ny {
                    coo.push(i, i + nx, -1.0);
                }
            }
        }
        CsrMatrix::from(&coo)
    }

    /// A hierarchy whose smoother intervals fall far short of λ_max (a third of the
    /// estimate) is indefinite, and PCG stops on it; the fallback then rebuilds it with
    /// Gershgorin's bounds and solves to the tolerance from the same start, counting both
    /// tries' iterations. The default hierarchy needs no fallback.
    #[test]
    fn an_indefinite_multigrid_cycle_falls_back_to_gershgorin_bounds() {
        let a = laplacian(60, 60);
        let n = a.nrows();
        let b: Vec<f64> = (0..n)
            .map(|i| ((i * 7919) % 101) as f64 / 101.0 - 0.4)
            .collect();
        let settings = PcgSettings {
            tolerance: 1e-8,
            max_iterations: 500,
            preconditioner: Preconditioner::AlgebraicMultigrid,
        };
        let b_norm = dot(&b, &b).sqrt();
        let mut bad = amg::Amg::with_estimate_scaled(&a, 0.3).unwrap();
        let mut x = vec![0.0; n];
        let alone = iterate(&a, &b, &mut x, &settings, b_norm, |r, z| bad.apply(r, z));
        assert!(
            matches!(alone, Err(PcgError::PreconditionerBreakdown(_))),
            "the short interval must break the cycle: {alone:?}"
        );
        let bad = amg::Amg::with_estimate_scaled(&a, 0.3).unwrap();
        let mut x = vec![0.0; n];
        let (report, _) = multigrid_with_fallback(&a, &b, &mut x, &settings, b_norm, bad).unwrap();
        let mut r = vec![0.0; n];
        spmv(&a, &x, &mut r);
        let res = r
            .iter()
            .zip(&b)
            .map(|(ax, b)| (b - ax).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(res <= 1e-8 * b_norm, "residual {res:e}");
        // The Gershgorin hierarchy alone, from zero: the fallback's iterations include more.
        let mut safe = amg::Amg::with_gershgorin_bounds(&a).unwrap();
        let mut x = vec![0.0; n];
        let own = iterate(&a, &b, &mut x, &settings, b_norm, |r, z| safe.apply(r, z)).unwrap();
        assert!(
            report.iterations > own.iterations,
            "{report:?} against {own:?}"
        );
        // The default build converges with no fallback, to the same tolerance.
        let mut x = vec![0.0; n];
        let (plain, setup) = solve_pcg_phases(&a, &b, &mut x, &settings).unwrap();
        assert!(
            plain.relative_residual <= 1e-8 && plain.iterations < 30,
            "{plain:?}"
        );
        assert!(setup > Duration::ZERO);
    }
}
