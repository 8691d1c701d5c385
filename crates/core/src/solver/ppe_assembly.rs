//! PPE assembly (11), (24): the number density n* at r*, the free surface, the pressure
//! walls, and the pressure Poisson equation's matrix and source.

use super::{FreeSurfacePressure, Kind, NONE, Particles, PpeDensity, PpeSystem, StepContext};
use crate::geometry::NeighborList;
use crate::kernel::weight;
use crate::operators;
use crate::space::{Periodicity, Vector};
use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;

/// PPE rows of one parallel chunk: entries per row, columns, values, sources.
type RowChunk = (Vec<usize>, Vec<usize>, Vec<f64>, Vec<f64>);

/// Builds A p = b at r* (`pos`, with its neighbours `nb`): writes n* and the free-surface
/// flags into `parts`, and into `ppe` the pressure walls, the unknowns' numbering, the
/// source b and the warm start x (the last step's pressures); returns A.
pub(super) fn assemble<V: Vector>(
    cx: StepContext<V>,
    parts: &mut Particles<V>,
    nb: &NeighborList,
    pos: &[V],
    vel: &[V],
    ppe: &mut PpeSystem,
) -> CsrMatrix<f64> {
    let StepContext { p, k, per, .. } = cx;
    number_density_and_free_surface(parts, nb, pos, cx);
    select_pressure_walls(
        &mut ppe.pressure_wall,
        &parts.kind,
        nb,
        pos,
        per,
        k.gradient.re,
    );
    let row_ids = number_unknowns(ppe, parts, pos, p.d0);
    surface_pressures(&mut ppe.surface_pressure, &ppe.unknown, parts, nb, pos, cx);
    let rows = row_ids.len();
    let builder = RowBuilder {
        cx,
        kind: &parts.kind,
        number_density: &parts.number_density,
        ppe,
        nb,
        pos,
        vel,
        coef: 2.0 * operators::dim::<V>() / (k.ppe.lambda0 * k.ppe.n0),
    };
    // One row per unknown; built in parallel per fixed chunk, joined in order.
    let built: Vec<RowChunk> = row_ids
        .par_chunks(256)
        .map(|chunk| builder.chunk(chunk))
        .collect();
    let matrix = join_rows(built, rows, &mut ppe.rhs);
    ppe.x.clear();
    ppe.x
        .extend(row_ids.iter().map(|&i| parts.pressure[i].max(0.0)));
    matrix
}

/// n*_i at r*, and the free-surface test (24): n*_i < β n0 marks particle i as on the
/// free surface, where p = 0 is imposed.
pub(super) fn number_density_and_free_surface<V: Vector>(
    parts: &mut Particles<V>,
    nb: &NeighborList,
    pos: &[V],
    cx: StepContext<V>,
) {
    let StepContext { p, k, per, .. } = cx;
    parts
        .number_density
        .par_iter_mut()
        .enumerate()
        .for_each(|(i, nd)| {
            *nd = operators::number_density(i, nb.of(i), pos, per, &k.number_density);
        });
    let threshold = p.surface_beta * k.number_density.n0;
    for i in 0..parts.len() {
        parts.free_surface[i] = parts.number_density[i] < threshold;
    }
}

/// The free-surface particles' Dirichlet pressures ([`FreeSurfacePressure`]): with
/// `Hydrostatic`, p_s = max(0, −ρ_s g·n d0/2) with n = −Σ_j r_ij/|r_ij| w_ij normalised
/// over the number-density neighbours (pointing away from them: out of the water); with
/// `Blended`, that value moved towards p_e, the pressure the solved fluid neighbours
/// (`unknown`, numbered this step; their pressures from the last) carry to the particle
/// with ρ_i g, by φ = 1 − a/a_flat, a = |Σ_j ê_ij w_ij| / Σ_j w_ij from the same sum; left
/// empty (zero for all) with `Zero`.
fn surface_pressures<V: Vector>(
    out: &mut Vec<f64>,
    unknown: &[u32],
    parts: &Particles<V>,
    nb: &NeighborList,
    pos: &[V],
    cx: StepContext<V>,
) {
    let StepContext { p, k, per, .. } = cx;
    out.clear();
    let mode = p.stabilization.free_surface_pressure;
    if mode == FreeSurfacePressure::Zero {
        return;
    }
    let re = k.number_density.re;
    let flat = (mode == FreeSurfacePressure::Blended)
        .then(|| flat_surface_one_sidedness(V::DIM, p.d0, re));
    let (kind, surface) = (&parts.kind, &parts.free_surface);
    out.par_extend((0..parts.len()).into_par_iter().map(|i| {
        if !surface[i] || !kind[i].is_fluid() {
            return 0.0;
        }
        let (mut towards, mut total) = (V::ZERO, 0.0);
        for &j in nb.of(i) {
            let rij = per.delta(pos[j as usize], pos[i]);
            let r = rij.length();
            if r > 0.0 {
                let w = weight(r, re);
                towards += rij / r * w;
                total += w;
            }
        }
        let n = -towards.normalize_or_zero();
        let p_h = (-p.density(kind[i]) * p.gravity.dot(n) * 0.5 * p.d0).max(0.0);
        match flat {
            Some(flat) if total > 0.0 => {
                let phi = (1.0 - towards.length() / total / flat).clamp(0.0, 1.0);
                blend_towards_neighbours(i, p_h, phi, unknown, parts, nb, pos, cx)
            }
            _ => p_h,
        }
    }));
}

/// p_h + φ (p_e − p_h) for the free-surface particle i ([`FreeSurfacePressure::Blended`]),
/// p_e = Σ_j (p_j + ρ_i g·(r_i − r_j)) w_ij / Σ_j w_ij over its solved fluid neighbours;
/// p_h where φ = 0 or it has none.
#[allow(clippy::too_many_arguments)]
fn blend_towards_neighbours<V: Vector>(
    i: usize,
    p_h: f64,
    phi: f64,
    unknown: &[u32],
    parts: &Particles<V>,
    nb: &NeighborList,
    pos: &[V],
    cx: StepContext<V>,
) -> f64 {
    if phi == 0.0 {
        return p_h;
    }
    let StepContext { p, k, per, .. } = cx;
    let re = k.number_density.re;
    let rho = p.density(parts.kind[i]);
    let (mut sum, mut weights) = (0.0, 0.0);
    for &j in nb.of(i) {
        let j = j as usize;
        if !parts.kind[j].is_fluid() || unknown[j] == NONE {
            continue;
        }
        let rij = per.delta(pos[j], pos[i]);
        let w = weight(rij.length(), re);
        sum += w * (parts.pressure[j] - rho * p.gravity.dot(rij));
        weights += w;
    }
    if weights == 0.0 {
        return p_h;
    }
    p_h + phi * (sum / weights - p_h)
}

/// a_flat = |Σ_j ê_ij w_ij| / Σ_j w_ij of a particle in the top row of a flat surface on
/// the square (`dim` = 2) or cubic (3) lattice of spacing `d0` (its neighbours within `re`
/// in its own row or layer and below).
fn flat_surface_one_sidedness(dim: usize, d0: f64, re: f64) -> f64 {
    let reach = (re / d0).ceil() as i32;
    let depth = if dim == 3 { reach } else { 0 };
    let (mut towards, mut total) = (glam::DVec3::ZERO, 0.0);
    for ix in -reach..=reach {
        for iy in -reach..=0 {
            for iz in -depth..=depth {
                let r = glam::DVec3::new(ix as f64, iy as f64, iz as f64) * d0;
                let len = r.length();
                if len > 0.0 && len < re {
                    let w = weight(len, re);
                    towards += r / len * w;
                    total += w;
                }
            }
        }
    }
    towards.length() / total
}

/// Pressure walls: the walls with a fluid particle within the gradient radius `re_g`,
/// solved with the fluid; the other walls are dummy walls, which count for the number
/// density only.
fn select_pressure_walls<V: Vector>(
    pressure_wall: &mut Vec<bool>,
    kind: &[Kind],
    nb: &NeighborList,
    pos: &[V],
    per: Periodicity,
    re_g: f64,
) {
    let re_g2 = re_g * re_g;
    pressure_wall.clear();
    pressure_wall.extend((0..kind.len()).map(|i| {
        kind[i] == Kind::Wall
            && nb.of(i).iter().any(|&j| {
                kind[j as usize].is_fluid()
                    && per.delta(pos[j as usize], pos[i]).length_squared() <= re_g2
            })
    }));
}

/// The unknowns: fluid particles and pressure walls off the free surface. Writes their
/// rows into `ppe.unknown` and returns them in row order.
fn number_unknowns<V: Vector>(
    ppe: &mut PpeSystem,
    parts: &Particles<V>,
    pos: &[V],
    d0: f64,
) -> Vec<usize> {
    let n = parts.len();
    ppe.unknown.clear();
    ppe.unknown.resize(n, NONE);
    let mut row_ids: Vec<usize> = (0..n)
        .filter(|&i| ppe.in_pressure(&parts.kind, i) && !parts.free_surface[i])
        .collect();
    // Unknowns numbered column by column (columns d0 wide, each bottom to top),
    // not in particle order: IC(0) drops less with a lexicographic numbering, and
    // the particles' order drifts from their places as they move (measured on the
    // paper's case to 0.45 s: 41.8 → 35.4 IC(0) iterations per step); and the
    // envelope Cholesky factor's envelope is then about twice the water depth.
    number_by_columns(&mut row_ids, pos, d0);
    for (r, &i) in row_ids.iter().enumerate() {
        ppe.unknown[i] = r as u32;
    }
    row_ids
}

/// What a PPE row is built from.
struct RowBuilder<'a, V> {
    cx: StepContext<'a, V>,
    kind: &'a [Kind],
    number_density: &'a [f64],
    ppe: &'a PpeSystem,
    nb: &'a NeighborList,
    pos: &'a [V],
    /// u* (the divergence source).
    vel: &'a [V],
    /// 2d / (λ0 n0) of the Laplacian model.
    coef: f64,
}

impl<V: Vector> RowBuilder<'_, V> {
    /// The rows of the unknowns `chunk`, in order.
    fn chunk(&self, chunk: &[usize]) -> RowChunk {
        let mut counts = Vec::with_capacity(chunk.len());
        let mut cols = Vec::with_capacity(chunk.len() * 32);
        let mut vals = Vec::with_capacity(chunk.len() * 32);
        let mut rhs = Vec::with_capacity(chunk.len());
        let mut entries: Vec<(u32, f64)> = Vec::with_capacity(32);
        for &i in chunk {
            let start = cols.len();
            rhs.push(self.row(i, &mut entries));
            cols.extend(entries.iter().map(|e| e.0 as usize));
            vals.extend(entries.iter().map(|e| e.1));
            counts.push(cols.len() - start);
        }
        (counts, cols, vals, rhs)
    }

    /// Row i of (11): its entries (column, value) in ascending columns into `entries`;
    /// returns its source.
    fn row(&self, i: usize, entries: &mut Vec<(u32, f64)>) -> f64 {
        let StepContext { p, k, dt, per, .. } = self.cx;
        let (kind, pos) = (self.kind, self.pos);
        let rho = p.density(kind[i]);
        let row_i = self.ppe.unknown[i] as usize;
        // Own: the row as printed, scaled by ρ_i. PairMean: divided by the
        // pair's density, so the source and κ terms lose their ρ.
        let scale = match p.stabilization.ppe_density {
            PpeDensity::Own => rho,
            PpeDensity::PairMean => 1.0,
        };
        let mut diag = scale * p.stabilization.compressibility / (dt * dt);
        let mut surface_source = 0.0;
        entries.clear();
        for &j in self.nb.of(i) {
            let j = j as usize;
            if !self.ppe.in_pressure(kind, j) {
                continue; // dummy wall: left out of the pressure terms
            }
            let w = weight(per.delta(pos[j], pos[i]).length(), k.ppe.re);
            if w == 0.0 {
                continue;
            }
            let a = match p.stabilization.ppe_density {
                PpeDensity::Own => self.coef * w,
                PpeDensity::PairMean => self.coef * w * 2.0 / (rho + p.density(kind[j])),
            };
            diag += a;
            let row_j = self.ppe.unknown[j];
            if row_j != NONE {
                entries.push((row_j, -a));
            } else if let Some(&ps) = self.ppe.surface_pressure.get(j) {
                // A free-surface neighbour's known pressure moves to the source.
                surface_source += a * ps;
            }
        }
        entries.push((row_i as u32, diag));
        // Columns in ascending order, as compressed rows require; the
        // neighbour lists come in cell order. Columns are distinct, so the
        // order is the same for any sort.
        entries.sort_unstable_by_key(|e| e.0);
        let n_star = self.number_density[i];
        let density_source = p.stabilization.source_relaxation * scale / (dt * dt)
            * (n_star - k.number_density.n0)
            / k.number_density.n0;
        let alpha = p.stabilization.divergence_source;
        if alpha == 0.0 {
            return density_source + surface_source;
        }
        // Tanaka & Masunaga's mixed source: −(ρ/Δt) ∇·u* (the MPS divergence over the
        // gradient radius, walls at rest) plus the number-density term, which keeps the
        // particle density from drifting.
        let div = operators::divergence(i, self.nb.of(i), pos, per, self.vel, &k.gradient);
        density_source - alpha * scale / dt * div + surface_source
    }
}

/// Joins the chunks' rows, in order, into the matrix A (`rows` square) and the source `rhs`.
fn join_rows(built: Vec<RowChunk>, rows: usize, rhs: &mut Vec<f64>) -> CsrMatrix<f64> {
    let mut offsets = Vec::with_capacity(rows + 1);
    offsets.push(0usize);
    let (mut cols, mut vals) = (Vec::new(), Vec::new());
    rhs.clear();
    for (counts, c, v, r) in built {
        for cnt in counts {
            offsets.push(offsets.last().unwrap() + cnt);
        }
        cols.extend(c);
        vals.extend(v);
        rhs.extend(r);
    }
    CsrMatrix::try_from_csr_data(rows, rows, offsets, cols, vals)
        .expect("PPE rows are built sorted with their diagonal")
}

/// Sorts `ids` column by column (columns `d0` wide, from the left; in 3-D `d0` square,
/// x fastest, then z), each column from the bottom up; ties by index, so the order depends
/// on the positions only. A counting sort over the columns, then a short sort inside each.
pub(super) fn number_by_columns<V: Vector>(ids: &mut [usize], pos: &[V], d0: f64) {
    if ids.is_empty() {
        return;
    }
    let x0 = ids
        .iter()
        .map(|&i| pos[i].x())
        .fold(f64::INFINITY, f64::min);
    let across = |i: usize| ((pos[i].x() - x0) / d0) as usize;
    let (z0, columns_x) = if V::DIM == 3 {
        let z0 = ids
            .iter()
            .map(|&i| pos[i].axis(2))
            .fold(f64::INFINITY, f64::min);
        (z0, ids.iter().map(|&i| across(i)).max().unwrap_or(0) + 1)
    } else {
        (0.0, 0)
    };
    let col = |i: usize| {
        if V::DIM == 3 {
            ((pos[i].axis(2) - z0) / d0) as usize * columns_x + across(i)
        } else {
            across(i)
        }
    };
    let columns = ids.iter().map(|&i| col(i)).max().unwrap_or(0) + 1;
    let mut start = vec![0usize; columns + 1];
    for &i in ids.iter() {
        start[col(i) + 1] += 1;
    }
    for c in 0..columns {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut out = vec![0usize; ids.len()];
    for &i in ids.iter() {
        let c = col(i);
        out[fill[c]] = i;
        fill[c] += 1;
    }
    for c in 0..columns {
        out[start[c]..start[c + 1]]
            .sort_unstable_by(|&a, &b| pos[a].y().total_cmp(&pos[b].y()).then(a.cmp(&b)));
    }
    ids.copy_from_slice(&out);
}

#[cfg(test)]
mod tests {
    use super::flat_surface_one_sidedness;

    /// At re = 2.1 d0 the top row of a flat surface has its neighbours at (±1, 0), (±2, 0),
    /// (0, −1), (±1, −1), (0, −2) d0 with w = 1.1, 0.05, 1.1, 0.485, 0.05: |Σ ê w| =
    /// 1.1 + 2 · 0.485/√2 + 0.05 = 1.836 over Σ w = 4.420, 0.4154 (by hand).
    #[test]
    fn a_flat_surfaces_top_row_is_0_415_one_sided() {
        let w2 = 2.1 / 2f64.sqrt() - 1.0;
        let expected = (1.1 + 2.0 * w2 / 2f64.sqrt() + 0.05) / (2.3 + 1.1 + 2.0 * w2 + 0.05);
        let got = flat_surface_one_sidedness(2, 0.01, 0.021);
        assert!((got - expected).abs() < 1e-12, "{got} against {expected}");
        assert!((got - 0.4154).abs() < 1e-4);
    }
}
