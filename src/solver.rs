//! The solid–liquid two-phase MPS solver of Gotoh & Fredsøe (2000): one semi-implicit
//! time step k → k+1 (SPEC.md §3, eqs. 4–13) over state passed in explicitly.
//!
//! The solver knows nothing of scenarios files, rendering or output: it is given its
//! parameters and a [`State`], and `step` advances the state or says why it cannot.

use crate::geometry::{CellList, NeighborList};
use crate::kernel::{KernelSet, weight};
use crate::linalg::{PcgError, PcgReport, PcgSettings, solve_pcg};
use crate::mixture::{concentration_and_viscous_laplacian, concentration_at, mixture_viscosity};
use crate::operators::{self, DIM};
use crate::pipeline::{Stage, StageTimers};
use glam::DVec2;
use nalgebra_sparse::CsrMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// What a particle is. Fluid particles (liquid or solid phase) come first in the arrays,
/// wall particles after them, so fluid indices never change when a gate opens.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[repr(u8)]
pub enum Kind {
    Liquid = 0,
    Solid = 1,
    /// A fixed wall particle. Whether it is a pressure wall (solved with the fluid) or a
    /// dummy wall (number density only) is decided every step by whether fluid touches it.
    Wall = 2,
}

impl Kind {
    #[inline]
    pub fn is_fluid(self) -> bool {
        self != Kind::Wall
    }
    pub fn name(self) -> &'static str {
        match self {
            Kind::Liquid => "liquid",
            Kind::Solid => "solid",
            Kind::Wall => "wall",
        }
    }
}

/// A wall block that disappears at a given time (the hopper's split bottom).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gate {
    pub open_at: f64,
    pub open: bool,
}

/// Particle data, one array per field.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    pub pos: Vec<DVec2>,
    pub vel: Vec<DVec2>,
    pub pressure: Vec<f64>,
    pub kind: Vec<Kind>,
    /// Index into [`State::gates`] for gate wall particles, [`NO_GATE`] otherwise.
    pub gate: Vec<u32>,
    /// n* of the last step (number-density radius).
    pub number_density: Vec<f64>,
    /// Local solid concentration c of eq. (22) of the last step (viscous radius).
    pub concentration: Vec<f64>,
    /// n* < β n0 in the last step: p = 0 was imposed.
    pub free_surface: Vec<bool>,
}

pub const NO_GATE: u32 = u32::MAX;

impl Particles {
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Appends one particle at rest.
    pub fn push(&mut self, pos: DVec2, kind: Kind, gate: u32) {
        self.pos.push(pos);
        self.vel.push(DVec2::ZERO);
        self.pressure.push(0.0);
        self.kind.push(kind);
        self.gate.push(gate);
        self.number_density.push(0.0);
        self.concentration
            .push(if kind == Kind::Solid { 1.0 } else { 0.0 });
        self.free_surface.push(false);
    }
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }
    pub fn fluid_count(&self) -> usize {
        self.kind.iter().take_while(|k| k.is_fluid()).count()
    }
    /// Keeps the particles for which `keep(i)` holds, in order.
    fn retain(&mut self, keep: impl Fn(usize) -> bool) {
        let idx: Vec<usize> = (0..self.len()).filter(|&i| keep(i)).collect();
        fn pick<T: Copy>(v: &mut Vec<T>, idx: &[usize]) {
            *v = idx.iter().map(|&i| v[i]).collect();
        }
        pick(&mut self.pos, &idx);
        pick(&mut self.vel, &idx);
        pick(&mut self.pressure, &idx);
        pick(&mut self.kind, &idx);
        pick(&mut self.gate, &idx);
        pick(&mut self.number_density, &idx);
        pick(&mut self.concentration, &idx);
        pick(&mut self.free_surface, &idx);
    }
}

/// Everything that evolves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub time: f64,
    pub step: u64,
    pub particles: Particles,
    pub gates: Vec<Gate>,
}

/// The switches that MPS codes add where the paper is silent. Each is a scenario
/// parameter; the defaults are documented in `assets/scenarios/README.md`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stabilization {
    /// Set negative pressures to zero after the solve (Koshizuka's sample code).
    pub negative_pressure_clamp: bool,
    /// γ: the PPE source term is multiplied by γ ∈ (0, 1]; 1 is the paper's scheme.
    pub source_relaxation: f64,
    /// κ in 1/Pa: adds (ρ_i κ / Δt²) p_i to the PPE (weak compressibility); 0 = off.
    pub compressibility: f64,
    /// Which density the PPE uses; see [`PpeDensity`].
    pub ppe_density: PpeDensity,
    /// Fluid particles closer than this (in d0) and approaching collide inelastically;
    /// 0 = off.
    pub collision_distance: f64,
    /// Coefficient of restitution of those collisions.
    pub collision_restitution: f64,
}

/// How the pressure Poisson equation (11) sees the two phases' densities.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PpeDensity {
    /// Eq. (11) as printed: ⟨∇²p⟩_i = −(ρ_i/Δt²)(n*_i − n0)/n0 with particle i's own density.
    /// The default: the paper's scheme.
    #[default]
    Own,
    /// The variable-density form ⟨∇·(∇p/ρ)⟩_i = −(1/Δt²)(n*_i − n0)/n0, with the density
    /// of each pair taken as (ρ_i + ρ_j)/2. Identical to (11) wherever one phase fills the
    /// neighbourhood; an option for strongly different densities.
    PairMean,
}

/// The solver's parameters (SI units; radii in multiples of d0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub d0: f64,
    pub gravity: DVec2,
    /// Kinematic viscosity ν of the liquid.
    pub viscosity: f64,
    pub density_liquid: f64,
    pub density_solid: f64,
    pub re_number_density: f64,
    pub re_gradient: f64,
    pub re_viscous: f64,
    pub re_ppe_laplacian: f64,
    /// β of the free-surface test (24).
    pub surface_beta: f64,
    /// α_dt of the time-step rule (13).
    pub courant: f64,
    pub max_dt: f64,
    /// A step shorter than this is taken as a blow-up.
    pub min_dt: f64,
    /// A fluid speed above this (m/s) is taken as a blow-up.
    pub max_speed: f64,
    pub stabilization: Stabilization,
    pub ppe_tolerance: f64,
    pub ppe_max_iterations: usize,
    pub ppe_preconditioner: crate::linalg::Preconditioner,
    /// Particles must stay inside this box (lower-left, upper-right corners).
    pub domain: [DVec2; 2],
}

impl Params {
    /// The density of a particle's phase; walls count as liquid (they bound it).
    #[inline]
    pub fn density(&self, kind: Kind) -> f64 {
        match kind {
            Kind::Solid => self.density_solid,
            _ => self.density_liquid,
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepStats {
    pub step: u64,
    /// Time at the end of the step.
    pub time: f64,
    pub dt: f64,
    /// Largest fluid speed at the start of the step (the one that set Δt).
    pub v_max: f64,
    pub ppe_iterations: usize,
    pub ppe_residual: f64,
    pub ppe_unknowns: usize,
    pub free_surface: usize,
    pub liquid: usize,
    pub solid: usize,
    pub wall: usize,
}

/// Why a step failed. The state given to `step` may be partly advanced when this is
/// returned; the caller keeps the last good state.
#[derive(Clone, Debug, thiserror::Error)]
pub enum SolverError {
    #[error(
        "step {step} at t = {time:.6} s: a {kind} particle (#{index}) is not finite (NaN or infinite {what})"
    )]
    NotFinite {
        step: u64,
        time: f64,
        index: usize,
        kind: &'static str,
        what: &'static str,
    },
    #[error(
        "step {step} at t = {time:.6} s: a {kind} particle (#{index}) left the domain at ({x:.4}, {y:.4}) m"
    )]
    LeftDomain {
        step: u64,
        time: f64,
        index: usize,
        kind: &'static str,
        x: f64,
        y: f64,
    },
    #[error(
        "step {step} at t = {time:.6} s: fluid speed {speed:.3} m/s exceeds the limit {limit} m/s (limits.max_speed)"
    )]
    TooFast {
        step: u64,
        time: f64,
        speed: f64,
        limit: f64,
    },
    #[error(
        "step {step} at t = {time:.6} s: time step {dt:.3e} s is below the minimum {min_dt:.3e} s (time.min_dt)"
    )]
    StepTooSmall {
        step: u64,
        time: f64,
        dt: f64,
        min_dt: f64,
    },
    #[error(
        "step {step} at t = {time:.6} s: pressure Poisson equation ({unknowns} unknowns): {source}"
    )]
    Ppe {
        step: u64,
        time: f64,
        unknowns: usize,
        source: PcgError,
    },
}

/// Reused buffers of one solver.
#[derive(Default)]
struct Workspace {
    cells: CellList,
    neighbors: NeighborList,
    vel_star: Vec<DVec2>,
    pos_star: Vec<DVec2>,
    /// Row of each particle in the PPE, or `u32::MAX` (Dirichlet or dummy wall).
    unknown: Vec<u32>,
    /// Pressure walls: walls with a fluid particle within the gradient radius.
    pressure_wall: Vec<bool>,
    rhs: Vec<f64>,
    x: Vec<f64>,
    /// The last step's PPE matrix, kept for inspection and benchmarks.
    matrix: Option<CsrMatrix<f64>>,
}

const NONE: u32 = u32::MAX;

/// PPE rows of one parallel chunk: entries per row, columns, values, sources.
type RowChunk = (Vec<usize>, Vec<usize>, Vec<f64>, Vec<f64>);

pub struct Solver {
    pub params: Params,
    pub kernels: KernelSet,
    pub timers: StageTimers,
    work: Workspace,
}

impl Solver {
    pub fn new(params: Params) -> Self {
        let kernels = KernelSet::new(
            params.d0,
            params.re_number_density,
            params.re_gradient,
            params.re_viscous,
            params.re_ppe_laplacian,
        );
        Self {
            params,
            kernels,
            timers: StageTimers::default(),
            work: Workspace::default(),
        }
    }

    /// Opens the gates whose time has come: their wall particles are removed.
    pub fn open_gates(&self, state: &mut State) -> bool {
        let mut opened = false;
        for g in state.gates.iter_mut() {
            if !g.open && state.time >= g.open_at - 1e-12 {
                g.open = true;
                opened = true;
            }
        }
        if opened {
            let gates = state.gates.clone();
            let gate = state.particles.gate.clone();
            state
                .particles
                .retain(|i| gate[i] == NO_GATE || !gates[gate[i] as usize].open);
        }
        opened
    }

    /// The time-step rule (13): Δt = min(α_dt d0 / v_max, Δt_max).
    pub fn time_step(&self, v_max: f64) -> f64 {
        let p = &self.params;
        if v_max > 0.0 {
            (p.courant * p.d0 / v_max).min(p.max_dt)
        } else {
            p.max_dt
        }
    }

    /// Advances `state` by one step.
    pub fn step(&mut self, state: &mut State) -> Result<StepStats, SolverError> {
        self.open_gates(state);
        let n = state.particles.len();
        let n_fluid = state.particles.fluid_count();
        let p = self.params.clone();
        let k = self.kernels;
        let (step, time) = (state.step, state.time);

        let v_max = state.particles.vel[..n_fluid]
            .iter()
            .map(|v| v.length())
            .fold(0.0, f64::max);
        if v_max > p.max_speed {
            return Err(SolverError::TooFast {
                step,
                time,
                speed: v_max,
                limit: p.max_speed,
            });
        }
        let dt = self.time_step(v_max);
        if dt < p.min_dt {
            return Err(SolverError::StepTooSmall {
                step,
                time,
                dt,
                min_dt: p.min_dt,
            });
        }
        // The explicit step needs every radius (the viscous one is the largest); the
        // pressure stages at r* only the number-density, gradient and PPE radii, so the
        // second search is made with those, which keeps its lists short.
        let re_max = k.max_re();
        let re_pressure = k.number_density.re.max(k.gradient.re).max(k.ppe.re);

        // Neighbours at r_k, of the fluid particles only: the explicit step moves nothing
        // else.
        {
            let work = &mut self.work;
            let pos = &state.particles.pos;
            self.timers.time(Stage::Neighbours, || {
                work.cells
                    .search_first(pos, re_max, n_fluid, &mut work.neighbors)
            });
        }

        // Explicit step (5)–(6): viscous and gravity terms, then r*.
        let Workspace {
            neighbors: nb,
            vel_star,
            pos_star,
            ..
        } = &mut self.work;
        self.timers.time(Stage::ExplicitStep, || {
            let parts = &mut state.particles;
            let nb = &*nb;
            let ratio = p.density_solid / p.density_liquid;
            let kind = &parts.kind;
            let (pos, vel) = (&parts.pos, &parts.vel);
            // Eq. (22)'s concentration c_i, then u* = u + Δt (ν_mix(c_i) ∇²u + g), in one
            // pass: both use the viscous radius.
            vel_star.clear();
            vel_star.extend_from_slice(vel);
            parts.concentration[..n_fluid]
                .par_iter_mut()
                .zip(vel_star[..n_fluid].par_iter_mut())
                .enumerate()
                .for_each(|(i, (c, u))| {
                    let own = if kind[i] == Kind::Solid { 1.0 } else { 0.0 };
                    let (ci, lap) = concentration_and_viscous_laplacian(
                        i,
                        nb.of(i),
                        pos,
                        vel,
                        |j| kind[j].is_fluid().then(|| kind[j] == Kind::Solid),
                        own,
                        &k.viscous,
                    );
                    *c = ci;
                    let nu = mixture_viscosity(p.viscosity, ratio, ci);
                    *u += dt * (nu * lap + p.gravity);
                });
            pos_star.clear();
            pos_star.extend_from_slice(pos);
            for i in 0..n_fluid {
                pos_star[i] += dt * vel_star[i];
            }
            if p.stabilization.collision_distance > 0.0 {
                collide(pos_star, vel_star, kind, nb, n_fluid, dt, &p);
            }
        });
        check_particles(
            &self.work.pos_star,
            &self.work.vel_star,
            &state.particles.kind,
            &p,
            step,
            time,
        )?;

        // Neighbours at r*.
        {
            let work = &mut self.work;
            self.timers.time(Stage::Neighbours, || {
                work.cells
                    .search(&work.pos_star, re_pressure, &mut work.neighbors)
            });
        }

        // PPE assembly (11), (24).
        let matrix = self.timers.time(Stage::PpeAssembly, || {
            let parts = &mut state.particles;
            let work = &mut self.work;
            let nb = &work.neighbors;
            let pos = &work.pos_star;
            let kind = &parts.kind;
            parts
                .number_density
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, nd)| {
                    *nd = operators::number_density(i, nb.of(i), pos, &k.number_density);
                });
            let threshold = p.surface_beta * k.number_density.n0;
            for i in 0..n {
                parts.free_surface[i] = parts.number_density[i] < threshold;
            }
            let re_g2 = k.gradient.re * k.gradient.re;
            work.pressure_wall.clear();
            work.pressure_wall.extend((0..n).map(|i| {
                kind[i] == Kind::Wall
                    && nb.of(i).iter().any(|&j| {
                        kind[j as usize].is_fluid()
                            && (pos[j as usize] - pos[i]).length_squared() <= re_g2
                    })
            }));
            work.unknown.clear();
            work.unknown.resize(n, NONE);
            let mut row_ids: Vec<usize> = (0..n)
                .filter(|&i| {
                    (kind[i].is_fluid() || work.pressure_wall[i]) && !parts.free_surface[i]
                })
                .collect();
            // Unknowns numbered column by column (columns d0 wide, each bottom to top),
            // not in particle order: IC(0) drops less with a lexicographic numbering, and
            // the particles' order drifts from their places as they move (measured on the
            // paper's case to 0.45 s: 41.8 → 35.4 IC(0) iterations per step); and the
            // envelope Cholesky factor's envelope is then about twice the water depth.
            number_by_columns(&mut row_ids, pos, p.d0);
            for (r, &i) in row_ids.iter().enumerate() {
                work.unknown[i] = r as u32;
            }
            let rows = row_ids.len();
            let coef = 2.0 * DIM / (k.ppe.lambda0 * k.ppe.n0);
            let in_pressure = |j: usize| kind[j].is_fluid() || work.pressure_wall[j];
            // One row per unknown; built in parallel per fixed chunk, joined in order.
            let built: Vec<RowChunk> = row_ids
                .par_chunks(256)
                .map(|chunk| {
                    let mut counts = Vec::with_capacity(chunk.len());
                    let mut cols = Vec::with_capacity(chunk.len() * 32);
                    let mut vals = Vec::with_capacity(chunk.len() * 32);
                    let mut rhs = Vec::with_capacity(chunk.len());
                    let mut entries: Vec<(u32, f64)> = Vec::with_capacity(32);
                    for &i in chunk {
                        let rho = p.density(kind[i]);
                        let row_i = work.unknown[i] as usize;
                        let start = cols.len();
                        // Own: the row as printed, scaled by ρ_i. PairMean: divided by the
                        // pair's density, so the source and κ terms lose their ρ.
                        let scale = match p.stabilization.ppe_density {
                            PpeDensity::Own => rho,
                            PpeDensity::PairMean => 1.0,
                        };
                        let mut diag = scale * p.stabilization.compressibility / (dt * dt);
                        entries.clear();
                        for &j in nb.of(i) {
                            let j = j as usize;
                            if !in_pressure(j) {
                                continue; // dummy wall: left out of the pressure terms
                            }
                            let w = weight((pos[j] - pos[i]).length(), k.ppe.re);
                            if w == 0.0 {
                                continue;
                            }
                            let a = match p.stabilization.ppe_density {
                                PpeDensity::Own => coef * w,
                                PpeDensity::PairMean => coef * w * 2.0 / (rho + p.density(kind[j])),
                            };
                            diag += a;
                            let row_j = work.unknown[j];
                            if row_j != NONE {
                                entries.push((row_j, -a));
                            }
                        }
                        entries.push((row_i as u32, diag));
                        // Columns in ascending order, as compressed rows require; the
                        // neighbour lists come in cell order. Columns are distinct, so the
                        // order is the same for any sort.
                        entries.sort_unstable_by_key(|e| e.0);
                        cols.extend(entries.iter().map(|e| e.0 as usize));
                        vals.extend(entries.iter().map(|e| e.1));
                        counts.push(cols.len() - start);
                        let n_star = parts.number_density[i];
                        rhs.push(
                            p.stabilization.source_relaxation * scale / (dt * dt)
                                * (n_star - k.number_density.n0)
                                / k.number_density.n0,
                        );
                    }
                    (counts, cols, vals, rhs)
                })
                .collect();
            let mut offsets = Vec::with_capacity(rows + 1);
            offsets.push(0usize);
            let (mut cols, mut vals) = (Vec::new(), Vec::new());
            work.rhs.clear();
            for (counts, c, v, r) in built {
                for cnt in counts {
                    offsets.push(offsets.last().unwrap() + cnt);
                }
                cols.extend(c);
                vals.extend(v);
                work.rhs.extend(r);
            }
            work.x.clear();
            work.x
                .extend(row_ids.iter().map(|&i| parts.pressure[i].max(0.0)));
            CsrMatrix::try_from_csr_data(rows, rows, offsets, cols, vals)
                .expect("PPE rows are built sorted with their diagonal")
        });

        // PPE solve.
        let settings = PcgSettings {
            tolerance: p.ppe_tolerance,
            max_iterations: p.ppe_max_iterations,
            preconditioner: p.ppe_preconditioner,
        };
        let report: PcgReport = {
            let work = &mut self.work;
            let (rhs, x) = (&work.rhs, &mut work.x);
            self.timers
                .time(Stage::PpeSolve, || solve_pcg(&matrix, rhs, x, &settings))
                .map_err(|source| SolverError::Ppe {
                    step,
                    time,
                    unknowns: matrix.nrows(),
                    source,
                })?
        };

        // Correction (8), (12).
        self.timers.time(Stage::Correction, || {
            let parts = &mut state.particles;
            let work = &self.work;
            for i in 0..n {
                let row = work.unknown[i];
                let mut pi = if row != NONE {
                    work.x[row as usize]
                } else {
                    0.0
                };
                if p.stabilization.negative_pressure_clamp && pi < 0.0 {
                    pi = 0.0;
                }
                parts.pressure[i] = pi;
            }
            let nb = &work.neighbors;
            let pos = &work.pos_star;
            let kind = &parts.kind;
            let pressure = &parts.pressure;
            let in_pressure = |j: usize| kind[j].is_fluid() || work.pressure_wall[j];
            let re_g2 = k.gradient.re * k.gradient.re;
            let grads: Vec<DVec2> = (0..n_fluid)
                .into_par_iter()
                .map(|i| {
                    // p̂_i = min over the gradient neighbourhood, i included.
                    let p_hat = nb
                        .of(i)
                        .iter()
                        .map(|&j| j as usize)
                        .filter(|&j| in_pressure(j) && (pos[j] - pos[i]).length_squared() <= re_g2)
                        .map(|j| pressure[j])
                        .fold(pressure[i], f64::min);
                    operators::gradient(i, nb.of(i), pos, pressure, p_hat, &k.gradient)
                })
                .collect();
            for i in 0..n_fluid {
                let rho = p.density(kind[i]);
                let u_new = work.vel_star[i] - dt / rho * grads[i];
                parts.pos[i] = work.pos_star[i] + dt * (u_new - work.vel_star[i]);
                parts.vel[i] = u_new;
            }
        });
        check_particles(
            &state.particles.pos,
            &state.particles.vel,
            &state.particles.kind,
            &p,
            step,
            time,
        )?;

        state.time += dt;
        state.step += 1;
        self.timers.count_step();
        let unknowns = matrix.nrows();
        self.work.matrix = Some(matrix);
        let parts = &state.particles;
        Ok(StepStats {
            step: state.step,
            time: state.time,
            dt,
            v_max,
            ppe_iterations: report.iterations,
            ppe_residual: report.relative_residual,
            ppe_unknowns: unknowns,
            free_surface: parts.free_surface[..n_fluid].iter().filter(|&&f| f).count(),
            liquid: parts.count(Kind::Liquid),
            solid: parts.count(Kind::Solid),
            wall: parts.count(Kind::Wall),
        })
    }

    /// The pressure Poisson system A p = b of the last step.
    pub fn last_ppe_system(&self) -> Option<(&CsrMatrix<f64>, &[f64])> {
        self.work
            .matrix
            .as_ref()
            .map(|m| (m, self.work.rhs.as_slice()))
    }

    /// Solid concentration (22) at a point, over the fluid particles within the viscous radius.
    pub fn concentration_at_point(&self, state: &State, x: DVec2) -> f64 {
        let parts = &state.particles;
        concentration_at(
            x,
            0..parts.fluid_count(),
            &parts.pos,
            |j| Some(parts.kind[j] == Kind::Solid),
            self.kernels.viscous.re,
        )
        .unwrap_or(0.0)
    }
}

/// Inelastic collisions of too-close fluid particles (Koshizuka's sample code): an
/// approaching pair closer than `collision_distance` loses the normal part of its relative velocity
/// times (1 + e). Walls are immovable. Velocities are read from a copy, so the result does
/// not depend on the order of the pairs.
fn collide(
    pos: &mut [DVec2],
    vel: &mut [DVec2],
    kind: &[Kind],
    nb: &NeighborList,
    n_fluid: usize,
    dt: f64,
    p: &Params,
) {
    let distance = p.stabilization.collision_distance * p.d0;
    let restitution = p.stabilization.collision_restitution;
    let d2 = distance * distance;
    let mass = |k: Kind| p.density(k);
    let (pos_r, vel_r) = (&*pos, &*vel);
    let new_vel: Vec<DVec2> = (0..n_fluid)
        .into_par_iter()
        .map(|i| {
            let mut v = vel_r[i];
            let mi = mass(kind[i]);
            for &j in nb.of(i) {
                let j = j as usize;
                let rij = pos_r[j] - pos_r[i];
                let r2 = rij.length_squared();
                if r2 >= d2 || r2 == 0.0 {
                    continue;
                }
                let e = rij / r2.sqrt();
                let approach = (vel_r[i] - vel_r[j]).dot(e);
                if approach > 0.0 {
                    let reduced = if kind[j].is_fluid() {
                        let mj = mass(kind[j]);
                        mi * mj / (mi + mj)
                    } else {
                        mi
                    };
                    v -= (1.0 + restitution) * reduced / mi * approach * e;
                }
            }
            v
        })
        .collect();
    for ((p, v), nv) in pos.iter_mut().zip(vel.iter_mut()).zip(&new_vel) {
        *p += dt * (*nv - *v);
        *v = *nv;
    }
}

fn check_particles(
    pos: &[DVec2],
    vel: &[DVec2],
    kind: &[Kind],
    p: &Params,
    step: u64,
    time: f64,
) -> Result<(), SolverError> {
    let [lo, hi] = p.domain;
    for (i, (x, v)) in pos.iter().zip(vel).enumerate() {
        if !x.is_finite() || !v.is_finite() {
            let what = if x.is_finite() {
                "velocity"
            } else {
                "position"
            };
            return Err(SolverError::NotFinite {
                step,
                time,
                index: i,
                kind: kind[i].name(),
                what,
            });
        }
        if x.x < lo.x || x.y < lo.y || x.x > hi.x || x.y > hi.y {
            return Err(SolverError::LeftDomain {
                step,
                time,
                index: i,
                kind: kind[i].name(),
                x: x.x,
                y: x.y,
            });
        }
    }
    Ok(())
}

/// Sorts `ids` column by column (columns `d0` wide, from the left), each column from the
/// bottom up; ties by index, so the order depends on the positions only. A counting sort
/// over the columns, then a short sort inside each.
fn number_by_columns(ids: &mut [usize], pos: &[DVec2], d0: f64) {
    if ids.is_empty() {
        return;
    }
    let x0 = ids.iter().map(|&i| pos[i].x).fold(f64::INFINITY, f64::min);
    let col = |i: usize| ((pos[i].x - x0) / d0) as usize;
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
            .sort_unstable_by(|&a, &b| pos[a].y.total_cmp(&pos[b].y).then(a.cmp(&b)));
    }
    ids.copy_from_slice(&out);
}
