//! The pressure Poisson equation's linear algebra: a symmetric positive definite matrix in
//! compressed-row storage (nalgebra-sparse's `CsrMatrix`) and a preconditioned conjugate
//! gradient with an incomplete Cholesky IC(0) preconditioner (ICCG, the MPS standard) or a
//! Jacobi one.
//!
//! Everything here is sequential and runs in a fixed order, so the result is bit-identical
//! on any number of threads.

use nalgebra_sparse::CsrMatrix;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Preconditioner {
    /// Incomplete Cholesky with the sparsity of the matrix itself.
    #[default]
    IncompleteCholesky,
    /// Modified incomplete Cholesky MIC(0) (Gustafsson 1978): the fill that IC(0) drops is
    /// added to the diagonal (times 0.97), keeping A's row sums. Fewer iterations on a
    /// regular Poisson grid (tests: 18 vs 25), but more on the paper's PPE (measured: 58 vs
    /// 38 per step), so IC(0) stays the default.
    ModifiedIncompleteCholesky,
    /// The diagonal.
    Jacobi,
    /// The complete Cholesky factor L Lᵀ = A in A's envelope (profile, "skyline") storage:
    /// row i of L is stored densely from its first nonzero column to the diagonal, which
    /// holds all of the factor's fill. Its cost is Σ wᵢ²/2 for envelope widths wᵢ, so it
    /// pays where the unknowns are numbered with a narrow envelope (the solver numbers the
    /// PPE's column by column); PCG then stops after one or two iterations.
    EnvelopeCholesky,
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
    #[error(
        "Cholesky factor broke down at row {row} (pivot {pivot:.3e}): the matrix is not positive definite"
    )]
    FactorBreakdown { row: usize, pivot: f64 },
}

/// The lower triangle L of an IC(0) factorisation A ≈ L Lᵀ, in compressed rows with the
/// diagonal stored last in each row.
struct IncompleteCholesky {
    offsets: Vec<usize>,
    /// Column indices as u32: less to stream through per iteration.
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl IncompleteCholesky {
    fn factor(a: &CsrMatrix<f64>) -> Self {
        let n = a.nrows();
        let (ao, ac, av) = (a.row_offsets(), a.col_indices(), a.values());
        let mut offsets = Vec::with_capacity(n + 1);
        let mut cols: Vec<u32> = Vec::with_capacity(av.len() / 2 + n);
        let mut vals: Vec<f64> = Vec::with_capacity(av.len() / 2 + n);
        offsets.push(0);
        for i in 0..n {
            let row_start = cols.len();
            let mut diag = 0.0;
            for idx in ao[i]..ao[i + 1] {
                let k = ac[idx];
                if k > i {
                    break;
                }
                if k == i {
                    diag = av[idx];
                    break;
                }
                // L_ik = (a_ik − Σ_{j<k} L_ij L_kj) / L_kk over the common pattern.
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
            // IC(0) cannot break down on the M-matrices of the PPE; should rounding make a
            // pivot non-positive anyway, fall back to the diagonal for that row.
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

/// MIC(0) in its row-wise (IKJ) form: L unit lower and U upper, stored in one compressed
/// row copy of A; for a symmetric A, M = L U is symmetric.
struct ModifiedIncompleteCholesky {
    offsets: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<f64>,
    diag: Vec<usize>,
}

impl ModifiedIncompleteCholesky {
    /// Fraction of the dropped fill moved to the diagonal (Bridson's 0.97: 1 can make
    /// pivots vanish).
    const TAU: f64 = 0.97;
    /// A pivot smaller than this fraction of a_ii falls back to a_ii.
    const SAFETY: f64 = 0.25;

    fn factor(a: &CsrMatrix<f64>) -> Self {
        let n = a.nrows();
        let offsets = a.row_offsets().to_vec();
        let cols: Vec<u32> = a.col_indices().iter().map(|&c| c as u32).collect();
        let mut vals = a.values().to_vec();
        let diag: Vec<usize> = (0..n)
            .map(|i| {
                (offsets[i]..offsets[i + 1])
                    .find(|&p| cols[p] as usize == i)
                    .expect("PPE rows have a diagonal")
            })
            .collect();
        // Position of column j in the current row, or usize::MAX.
        let mut at = vec![usize::MAX; n];
        for i in 0..n {
            let (s, e) = (offsets[i], offsets[i + 1]);
            for p in s..e {
                at[cols[p] as usize] = p;
            }
            let a_ii = vals[diag[i]];
            for p in s..diag[i] {
                let k = cols[p] as usize;
                let l_ik = vals[p] / vals[diag[k]];
                vals[p] = l_ik;
                for q in diag[k] + 1..offsets[k + 1] {
                    let j = cols[q] as usize;
                    let update = l_ik * vals[q];
                    match at[j] {
                        usize::MAX => vals[diag[i]] -= Self::TAU * update,
                        pos => vals[pos] -= update,
                    }
                }
            }
            if vals[diag[i]] < Self::SAFETY * a_ii {
                vals[diag[i]] = a_ii;
            }
            for p in s..e {
                at[cols[p] as usize] = usize::MAX;
            }
        }
        Self {
            offsets,
            cols,
            vals,
            diag,
        }
    }

    fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        for i in 0..n {
            let mut acc = r[i];
            for p in self.offsets[i]..self.diag[i] {
                acc -= self.vals[p] * z[self.cols[p] as usize];
            }
            z[i] = acc;
        }
        for i in (0..n).rev() {
            let mut acc = z[i];
            for p in self.diag[i] + 1..self.offsets[i + 1] {
                acc -= self.vals[p] * z[self.cols[p] as usize];
            }
            z[i] = acc / self.vals[self.diag[i]];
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
    Mic(ModifiedIncompleteCholesky),
    Jacobi(Vec<f64>),
}

impl Precond {
    fn apply(&self, r: &[f64], z: &mut [f64]) {
        match self {
            Precond::Ic(ic) => ic.apply(r, z),
            Precond::Envelope(ch) => ch.apply(r, z),
            Precond::Mic(mic) => mic.apply(r, z),
            Precond::Jacobi(inv) => {
                for ((z, r), d) in z.iter_mut().zip(r).zip(inv) {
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

/// Solves A x = b for a symmetric positive definite A, starting from the `x` it is given
/// (the solver passes the last step's pressure: a warm start).
pub fn solve_pcg(
    a: &CsrMatrix<f64>,
    b: &[f64],
    x: &mut [f64],
    settings: &PcgSettings,
) -> Result<PcgReport, PcgError> {
    let n = b.len();
    assert_eq!(a.nrows(), n);
    assert_eq!(x.len(), n);
    let b_norm = dot(b, b).sqrt();
    if n == 0 || b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(PcgReport {
            iterations: 0,
            relative_residual: 0.0,
        });
    }
    let precond = match settings.preconditioner {
        Preconditioner::IncompleteCholesky => Precond::Ic(IncompleteCholesky::factor(a)),
        Preconditioner::EnvelopeCholesky => Precond::Envelope(EnvelopeCholesky::factor(a)?),
        Preconditioner::ModifiedIncompleteCholesky => {
            Precond::Mic(ModifiedIncompleteCholesky::factor(a))
        }
        Preconditioner::Jacobi => Precond::Jacobi(a.diagonal_as_csr().triplet_iter().fold(
            vec![1.0; n],
            |mut d, (i, _, v)| {
                d[i] = if *v != 0.0 { 1.0 / v } else { 1.0 };
                d
            },
        )),
    };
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
    precond.apply(&r, &mut z);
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
        precond.apply(&r, &mut z);
        let rz_new = dot(&r, &z);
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
}
