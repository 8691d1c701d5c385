//! The solid–liquid two-phase MPS solver of Gotoh & Fredsøe (2000): one semi-implicit
//! time step k → k+1 (SPEC.md §3, eqs. 4–13) over state passed in explicitly.
//!
//! The solver knows nothing of scenarios files, rendering or output: it is given its
//! parameters and a [`State`], and `step` advances the state or says why it cannot.
//!
//! `step` is a short driver; each stage of [`Stage`] is a function in a file of its own,
//! given the state and the solver's scratch buffers explicitly: `neighbours` (the
//! cell-list searches at r_k and r*), `explicit_step` (5)–(6) with `collision`,
//! `ppe_assembly` (11), (24), `ppe_solve` and `correction` (8), (12).

pub mod bodies;
mod collision;
mod constraint_projection;
mod correction;
mod dynamic_stabilization;
mod explicit_step;
mod interphase_drag;
mod neighbours;
mod ppe_assembly;
mod ppe_solve;
mod reorder;

use crate::geometry::{CellList, NeighborList};
use crate::kernel::KernelSet;
use crate::linalg::PcgError;
use crate::mixture::concentration_at;
use crate::pipeline::{Stage, StageTimers};
use crate::space::{Periodicity, Vector};
pub use bodies::{BodyMotion, BodySpec, BodyState, FreeMotion, NO_BODY};
use glam::DVec2;
use nalgebra_sparse::CsrMatrix;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// What a particle is. Fluid particles (liquid or solid phase) come first in the arrays,
/// wall particles after them, so fluid indices never change when a gate opens.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[repr(u8)]
pub enum Kind {
    Liquid = 0,
    Solid = 1,
    /// A wall particle: fixed, or of a moving body ([`Particles::body`]). Whether it is a
    /// pressure wall (solved with the fluid) or a dummy wall (number density only) is
    /// decided every step by whether fluid touches it.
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

/// Particle data, one array per field, in 2-D (`DVec2`, the default) or 3-D (`DVec3`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(bound(deserialize = "V: Vector"))]
pub struct Particles<V = DVec2> {
    pub pos: Vec<V>,
    pub vel: Vec<V>,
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
    /// Index into [`Params::bodies`] for the wall particles of a body, [`NO_BODY`] otherwise.
    #[serde(default)]
    pub body: Vec<u32>,
    /// Where a body's particle sits at zero displacement and angle (its place in the
    /// scenario); the particle's start position for the others.
    #[serde(default)]
    pub rest: Vec<V>,
    /// A body particle's exposed faces: the sum of the outward unit normals of its lattice
    /// faces that no particle of its body covers, at the body's rest orientation (zero
    /// inside a body and for the other particles); the body's pressure force is integrated
    /// over them ([`bodies::exposed_faces`]).
    #[serde(default)]
    pub face: Vec<V>,
    /// Each particle's number: its place in the arrays when the scenario was built. The
    /// solver puts the arrays into cell order from time to time ([`reorder`]); a particle
    /// keeps its id, and the frames list the particles in id order. (A checkpoint from
    /// before the reordering has none; loading it numbers its particles in their order.)
    #[serde(default)]
    pub id: Vec<u32>,
    /// A solid particle's grain class, its phase flag among the solids: 0 for the main
    /// grains (and every other particle), k for [`Params::grain_classes`]`[k − 1]`. (A
    /// checkpoint from before the classes has none: loading it gives every particle 0.)
    #[serde(default)]
    pub grain_class: Vec<u8>,
}

pub const NO_GATE: u32 = u32::MAX;

impl<V: Vector> Particles<V> {
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Appends one particle at rest.
    pub fn push(&mut self, pos: V, kind: Kind, gate: u32) {
        self.pos.push(pos);
        self.vel.push(V::ZERO);
        self.pressure.push(0.0);
        self.kind.push(kind);
        self.gate.push(gate);
        self.number_density.push(0.0);
        self.concentration
            .push(if kind == Kind::Solid { 1.0 } else { 0.0 });
        self.free_surface.push(false);
        self.body.push(NO_BODY);
        self.rest.push(pos);
        self.face.push(V::ZERO);
        self.id.push(self.id.len() as u32);
        self.grain_class.push(0);
    }
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }
    pub fn fluid_count(&self) -> usize {
        self.kind.iter().take_while(|k| k.is_fluid()).count()
    }
    /// Keeps the particles for which `keep(i)` holds, in order.
    fn retain(&mut self, keep: impl Fn(usize) -> bool) {
        let idx: Vec<u32> = (0..self.len())
            .filter(|&i| keep(i))
            .map(|i| i as u32)
            .collect();
        *self = self.picked(&idx);
    }

    /// Rearranges the particles so that the new `i`-th is the old `order[i]`-th (every
    /// field, ids included).
    pub fn permute(&mut self, order: &[u32]) {
        debug_assert_eq!(order.len(), self.len());
        *self = self.picked(order);
    }

    /// The particles `idx` (old indices), in that order: every field, so that a field
    /// added to the struct cannot be left behind.
    fn picked(&self, idx: &[u32]) -> Particles<V> {
        fn pick<T: Copy>(v: &[T], idx: &[u32]) -> Vec<T> {
            idx.iter().map(|&i| v[i as usize]).collect()
        }
        Particles {
            pos: pick(&self.pos, idx),
            vel: pick(&self.vel, idx),
            pressure: pick(&self.pressure, idx),
            kind: pick(&self.kind, idx),
            gate: pick(&self.gate, idx),
            number_density: pick(&self.number_density, idx),
            concentration: pick(&self.concentration, idx),
            free_surface: pick(&self.free_surface, idx),
            body: pick(&self.body, idx),
            rest: pick(&self.rest, idx),
            face: pick(&self.face, idx),
            id: pick(&self.id, idx),
            grain_class: pick(&self.grain_class, idx),
        }
    }

    /// Numbers the particles in their present order if they have no ids (a checkpoint
    /// from before ids, whose particles were in id order: [`crate::checkpoint`] calls it
    /// on loading, so that every state has its ids).
    pub fn number_if_unnumbered(&mut self) {
        if self.id.len() != self.len() {
            self.id = (0..self.len() as u32).collect();
        }
        if self.grain_class.len() != self.len() {
            self.grain_class = vec![0; self.len()];
        }
    }

    /// Whether the particles are in ascending id order.
    pub fn is_in_id_order(&self) -> bool {
        self.id.windows(2).all(|w| w[0] < w[1])
    }

    /// Where each id is in the arrays: `index_of_id()[id]` (`u32::MAX` for an id no longer
    /// there: a gate or body that left).
    pub fn index_of_id(&self) -> Vec<u32> {
        let top = self.id.iter().map(|&d| d as usize + 1).max().unwrap_or(0);
        let mut at = vec![u32::MAX; top];
        for (i, &d) in self.id.iter().enumerate() {
            at[d as usize] = i as u32;
        }
        at
    }

    /// The particles in ascending id order: what the frames show.
    pub fn in_id_order(&self) -> Particles<V> {
        if self.is_in_id_order() {
            return self.clone();
        }
        let mut order: Vec<u32> = (0..self.len() as u32).collect();
        order.sort_unstable_by_key(|&i| self.id[i as usize]);
        self.picked(&order)
    }
}

/// Everything that evolves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound(deserialize = "V: Vector", serialize = "V: Vector"))]
pub struct State<V: Vector = DVec2> {
    pub time: f64,
    pub step: u64,
    pub particles: Particles<V>,
    pub gates: Vec<Gate>,
    /// The state of each of [`Params::bodies`], in order.
    #[serde(default)]
    pub bodies: Vec<BodyState<V>>,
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
    /// Which pressure-gradient model corrects the velocities, with the settings only it
    /// reads; see [`Gradient`].
    #[serde(default)]
    pub gradient: Gradient,
    /// A of the particle shifting of Lind et al. (2012), δr_i = −A d0 |u_i| Δt ∇C_i, that
    /// keeps the particles evenly spaced; 0 = off (the paper's scheme).
    #[serde(default)]
    pub shifting: f64,
    /// The share of the PPE source taken from the velocity divergence −(ρ/Δt)∇·u*
    /// instead of the number density (Tanaka & Masunaga 2010's mixed source); 0 = the
    /// paper's number-density source only.
    #[serde(default)]
    pub divergence_source: f64,
    /// Which pressures the wall particles have in the pressure gradient; see [`WallPressure`].
    #[serde(default)]
    pub wall_pressure: WallPressure,
    /// The pressure imposed on the free-surface particles; see [`FreeSurfacePressure`].
    #[serde(default)]
    pub free_surface_pressure: FreeSurfacePressure,
    /// The threshold distance, in d0, of Dynamic Stabilization (Tsuruta, Khayyer & Gotoh
    /// 2013, Comput. Fluids 82): after the correction, every pair of particles closer
    /// than it is pushed back apart to it within the step, momentum kept; 0 = off.
    #[serde(default)]
    pub dynamic_stabilization: f64,
    /// How the pressure keeps the number density at n0; see [`Projection`].
    #[serde(default)]
    pub projection: Projection,
    /// The weight of the number-density constraint (the constraint projection only).
    #[serde(default)]
    pub constraint_weight: ConstraintWeight,
    /// The lattice the particles start on and the reference constants are taken from.
    #[serde(default)]
    pub packing: crate::kernel::Packing,
    /// α_p of a second time-step limit, Δt ≤ α_p d0 √(ρ_min / p_max) with p_max the
    /// largest fluid pressure of the last step; 0 = off. The pressure's geometric
    /// stiffness on the pair forces is applied explicitly, and its oscillation at
    /// ω ∝ √(p/ρ)/d0 is stable only while ω Δt stays below a bound (docs/step-map.md).
    #[serde(default)]
    pub pressure_courant: f64,
}

/// The weight w(r) in the number density of the constraint projection's n_k ≤ n0, written
/// `"paper"` or `"power-N"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(try_from = "String", into = "String")]
pub enum ConstraintWeight {
    /// The paper's weight (18), re/r − 1.
    #[default]
    Paper,
    /// (1 − r/re)^N, N from 2 to 12. Its radial stiffness −w''r/w' = (N − 1)(r/re)/(1 −
    /// r/re) is 5.2 for N = 6 at the triangular lattice's first neighbours (r/re = 0.51 at
    /// 2.1 d0), where the paper's weight has 2. Below 3 the pair force's turn, as a
    /// particle moves along the row under it, outweighs its change in length, and a
    /// particle resting in a hollow of that row rolls out of it (docs/step-map.md).
    Power(u8),
}

impl TryFrom<String> for ConstraintWeight {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        if s == "paper" {
            return Ok(Self::Paper);
        }
        match s.strip_prefix("power-").map(str::parse::<u8>) {
            Some(Ok(n)) if (2..=12).contains(&n) => Ok(Self::Power(n)),
            _ => Err(format!(
                "unknown constraint weight `{s}`: expected \"paper\" or \"power-N\" with N from 2 to 12"
            )),
        }
    }
}

impl From<ConstraintWeight> for String {
    fn from(w: ConstraintWeight) -> String {
        match w {
            ConstraintWeight::Paper => "paper".into(),
            ConstraintWeight::Power(n) => format!("power-{n}"),
        }
    }
}

/// How a step's pressure is found and applied.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Projection {
    /// The paper's pressure Poisson equation (11) with the MPS Laplacian, the free surface
    /// by the β test (24), and the pressure gradient of `pressure_gradient`; every other
    /// setting of [`Stabilization`] applies to it.
    #[default]
    Poisson,
    /// The number-density constraint n_k ≤ n0 solved consistently
    /// ([`constraint_projection`]): the matrix is the constraint's response to the
    /// correction it drives, the correction the constraint's own gradient (pairwise
    /// antisymmetric), p ≥ 0 by complementarity in place of the β test. It reads the
    /// number-density radius, the densities, the collisions of the explicit step, the
    /// PPE's tolerance and preconditioner, and of [`Stabilization`] the compressibility
    /// (its compliance), the constraint weight, the packing and the pressure Courant
    /// number; the other settings are the Poisson projection's and are not read.
    NumberDensityConstraint,
}

/// The pressure-gradient model of the correction, carrying the settings that only it
/// reads, so that a setting on a model that ignores it cannot be written (the scenario's
/// flat `pressure_gradient`, `pressure_repulsion` and `space_potential_particles` are
/// checked and built into it).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Gradient {
    /// [`PressureGradient::MinNeighbour`], the paper's scheme.
    #[default]
    MinNeighbour,
    /// [`PressureGradient::Cmps`].
    Cmps,
    /// [`PressureGradient::Plain`].
    Plain,
    /// [`PressureGradient::Corrected`].
    Corrected,
    /// [`PressureGradient::MinDynamic`] with its repulsion.
    MinDynamic(Repulsion),
    /// [`PressureGradient::CorrectedMinDynamic`] with its repulsion.
    CorrectedMinDynamic(Repulsion),
}

/// The p̂ repulsion (p_i − p̂_i) Σ r_ij w/r² of the `min-dynamic` gradients.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Repulsion {
    /// The factor on it; 1 is Koshizuka & Oka's full repulsion, 0 none. No shipped
    /// scenario changes it; the preset `quiet-calibrated` halves it, its one constant
    /// calibrated on the lock exchange (docs/schemes.md).
    pub factor: f64,
    /// Space potential particles (Tsuruta, Khayyer & Gotoh 2015, Int. J. Comput. Fluid
    /// Dyn. 29): a free-surface particle short of n0 gets one virtual neighbour at p = 0
    /// where its number density is missing, so that surface particles are pushed apart as
    /// interior ones are.
    pub space_potential_particles: bool,
}

impl Default for Repulsion {
    fn default() -> Self {
        Self {
            factor: 1.0,
            space_potential_particles: false,
        }
    }
}

impl Gradient {
    /// The model's name, as the scenario writes it.
    pub fn model(&self) -> PressureGradient {
        match self {
            Gradient::MinNeighbour => PressureGradient::MinNeighbour,
            Gradient::Cmps => PressureGradient::Cmps,
            Gradient::Plain => PressureGradient::Plain,
            Gradient::Corrected => PressureGradient::Corrected,
            Gradient::MinDynamic(_) => PressureGradient::MinDynamic,
            Gradient::CorrectedMinDynamic(_) => PressureGradient::CorrectedMinDynamic,
        }
    }

    /// The model `model` with `repulsion` where it has one; `None` where a repulsion other
    /// than the full one without space potential particles is given to a model that has none.
    pub fn of(model: PressureGradient, repulsion: Repulsion) -> Option<Gradient> {
        Some(match model {
            PressureGradient::MinDynamic => Gradient::MinDynamic(repulsion),
            PressureGradient::CorrectedMinDynamic => Gradient::CorrectedMinDynamic(repulsion),
            _ if repulsion != Repulsion::default() => return None,
            PressureGradient::MinNeighbour => Gradient::MinNeighbour,
            PressureGradient::Cmps => Gradient::Cmps,
            PressureGradient::Plain => Gradient::Plain,
            PressureGradient::Corrected => Gradient::Corrected,
        })
    }
}

/// The Dirichlet value of the PPE on the free-surface particles (24).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FreeSurfacePressure {
    /// p = 0 at the surface particles' centres (the paper's scheme). The water's top lies
    /// half a particle beyond them, so a still column reads ρ g d0/2 low everywhere.
    #[default]
    Zero,
    /// p = 0 at the water's top, half a particle beyond each surface particle along its
    /// outward normal n (from the number density's gradient), carried to the particle's
    /// centre with the hydrostatic gradient: p_s = max(0, −ρ g·n d0/2). The Dirichlet
    /// condition is put where the interface is, as the ghost-fluid method does between
    /// grid nodes (Gibou, Fedkiw, Cheng & Kang 2002, J. Comput. Phys. 176, 205–227), with
    /// the hydrostatic part of the gradient only: a surface that accelerates (a falling
    /// jet) is not carried, and one facing down gets 0.
    Hydrostatic,
    /// `Hydrostatic`, blended towards the pressure the particle's solved fluid neighbours
    /// carry to it, p_e = Σ_j (p_j + ρ_i g·(r_i − r_j)) w_ij / Σ_j w_ij (their last step's
    /// pressures, as Adami, Hu & Adams 2012 carry the fluid's to a wall), by how balanced
    /// its neighbourhood is: p = p_h + φ (p_e − p_h), φ = 1 − a/a_flat clamped to [0, 1],
    /// a = |Σ_j ê_ij w_ij| / Σ_j w_ij over the number-density neighbours and a_flat its
    /// value in the top row of a flat surface on the lattice (0.415 at re = 2.1 d0). A
    /// particle in a flat surface's top row (φ = 0) keeps the surface value; one that the
    /// free-surface test (24) flags inside the water, its n* just under β n0 from the
    /// particles' disorder but its neighbourhood full on every side (φ near 1), is no
    /// longer a hole at the surface's pressure in the water's.
    Blended,
}

/// The pressures of the pressure walls in the correction's gradient.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WallPressure {
    /// As solved with the fluid in the PPE (the paper's scheme).
    #[default]
    Solved,
    /// Extrapolated from the fluid around each wall particle with the hydrostatic term
    /// (Adami, Hu & Adams 2012).
    Extrapolated,
}

/// The pressure-gradient model of the correction step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum PressureGradient {
    /// (14) with p̂_i = min_j p_j (Koshizuka & Oka 1996): (D/n0) Σ (p_j − p̂_i) r_ij/r² w.
    /// Every pair force repulsive, but not antisymmetric: momentum is not conserved.
    #[default]
    MinNeighbour,
    /// Khayyer & Gotoh's (2008) corrected MPS: (D/n0) Σ (p_i + p_j − p̂_i − p̂_j) r_ij/r² w,
    /// whose pair forces are equal and opposite (momentum conserving).
    Cmps,
    /// (14) as printed, p̂_i = p_i: (D/n0) Σ (p_j − p_i) r_ij/r² w. Exact for a linear
    /// pressure on a regular lattice only; pair forces attract where p_j < p_i.
    Plain,
    /// The plain difference (p_j − p_i) with the corrective matrix of Khayyer & Gotoh
    /// (2011, J. Comput. Phys. 230, 3093–3118; Randles & Libersky 1996):
    /// C_i (1/n0) Σ (p_j − p_i) r_ij/r² w, C_i = [(1/n0) Σ w r_ij ⊗ r_ij / r²]⁻¹. Exact for
    /// any linear pressure on any arrangement, so a hydrostatic pressure exerts no
    /// spurious force on a disordered one.
    Corrected,
    /// (14) with p̂_i taken over the dynamic pressure: p̂_i = min(p_i, min_j (p_j − ρ_i g·r_ij)),
    /// (D/n0) Σ (p_j − p̂_i) r_ij/r² w. The repulsion (p_i − p̂_i) Σ r_ij/r² w that keeps
    /// the particles apart then acts on departures from a hydrostatic pressure only,
    /// instead of on the hydrostatic difference ρ g re across every neighbourhood, which
    /// makes a disordered arrangement stiff like an elastic solid of modulus ~ρ g d0.
    MinDynamic,
    /// The min-dynamic repulsion with the difference part corrected by the matrix of
    /// [`PressureGradient::Corrected`]: exact for a hydrostatic pressure on any arrangement.
    CorrectedMinDynamic,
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
#[serde(bound(deserialize = "V: Vector"))]
pub struct Params<V = DVec2> {
    pub d0: f64,
    pub gravity: V,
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
    pub domain: [V; 2],
    /// The moving bodies of wall particles (`[[bodies]]`), in the scenario's order.
    #[serde(default)]
    pub bodies: Vec<BodySpec<V>>,
    /// Steps between two reorderings of the particle arrays into cell order ([`reorder`];
    /// 0 = never). Not a scenario field: it changes where the particles sit in memory,
    /// not the model.
    #[serde(default = "default_reorder_every")]
    pub reorder_every: u32,
    /// The domain's z extent is a period (3-D, `tank.periodic_breadth`): what leaves at
    /// its top comes back at its bottom, and displacements are to the nearest image
    /// ([`Params::periodicity`]).
    #[serde(default)]
    pub periodic_z: bool,
    /// The grains of the solid phase and the interphase drag they bring
    /// ([`interphase_drag`]); `None` is the paper's model, without drag.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grains: Option<crate::grains::Grains>,
    /// The grain classes beside the main grains: class k ≥ 1 of
    /// [`Particles::grain_class`] is `grain_classes[k − 1]`; empty with one class.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grain_classes: Vec<crate::grains::GrainClass>,
}

impl<V: Vector> Params<V> {
    /// How displacements are measured: along z to the nearest image over the domain's z
    /// extent where it is periodic, plainly otherwise.
    pub fn periodicity(&self) -> Periodicity {
        if V::DIM == 3 && self.periodic_z {
            let [lo, hi] = self.domain;
            Periodicity::along_z(lo.axis(2), hi.axis(2) - lo.axis(2))
        } else {
            Periodicity::NONE
        }
    }
}

/// [`Params::reorder_every`] of every scenario.
pub const REORDER_EVERY: u32 = 20;

fn default_reorder_every() -> u32 {
    REORDER_EVERY
}

impl Params<glam::DVec3> {
    /// The parameters in the x–y plane (gravity and the domain without their z; no
    /// bodies: a 3-D run's bodies are logged and drawn from the 3-D stream itself, and the
    /// mid-plane's consumers draw its particles): what a 2-D consumer of a 3-D run's
    /// mid-plane reads ([`crate::stream::MidPlane`]).
    pub fn in_plane(&self) -> Params {
        Params {
            d0: self.d0,
            gravity: self.gravity.truncate(),
            viscosity: self.viscosity,
            density_liquid: self.density_liquid,
            density_solid: self.density_solid,
            re_number_density: self.re_number_density,
            re_gradient: self.re_gradient,
            re_viscous: self.re_viscous,
            re_ppe_laplacian: self.re_ppe_laplacian,
            surface_beta: self.surface_beta,
            courant: self.courant,
            max_dt: self.max_dt,
            min_dt: self.min_dt,
            max_speed: self.max_speed,
            stabilization: self.stabilization.clone(),
            ppe_tolerance: self.ppe_tolerance,
            ppe_max_iterations: self.ppe_max_iterations,
            ppe_preconditioner: self.ppe_preconditioner,
            domain: self.domain.map(|d| d.truncate()),
            bodies: Vec::new(),
            reorder_every: self.reorder_every,
            periodic_z: false,
            grains: self.grains,
            grain_classes: self.grain_classes.clone(),
        }
    }
}

impl<V> Params<V> {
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

impl StepStats {
    /// The step count, time and particle counts of `state`, the rest zero.
    fn counts<V: Vector>(state: &State<V>, n_fluid: usize) -> Self {
        let parts = &state.particles;
        StepStats {
            step: state.step,
            time: state.time,
            free_surface: parts.free_surface[..n_fluid].iter().filter(|&&f| f).count(),
            liquid: parts.count(Kind::Liquid),
            solid: parts.count(Kind::Solid),
            wall: parts.count(Kind::Wall),
            ..StepStats::default()
        }
    }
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
        "step {step} at t = {time:.6} s: a {kind} particle (#{index}) left the domain at ({at}) m"
    )]
    LeftDomain {
        step: u64,
        time: f64,
        index: usize,
        kind: &'static str,
        /// Its coordinates, to 0.1 mm: "x, y" or "x, y, z".
        at: String,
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
    #[error("step {step} at t = {time:.6} s: interphase drag: {source}")]
    Drag {
        step: u64,
        time: f64,
        source: PcgError,
    },
}

/// The provisional velocities u* and positions r* of the explicit step (5)–(6), which the
/// pressure stages read and the correction (8) starts from.
struct Predicted<V> {
    vel: Vec<V>,
    pos: Vec<V>,
}

impl<V> Default for Predicted<V> {
    fn default() -> Self {
        Self {
            vel: Vec::new(),
            pos: Vec::new(),
        }
    }
}

/// The pressure Poisson equation (11) of one step: who is an unknown, and A p = b.
#[derive(Default)]
struct PpeSystem {
    /// Row of each particle in the PPE, or `u32::MAX` (Dirichlet or dummy wall).
    unknown: Vec<u32>,
    /// Pressure walls: walls with a fluid particle within the gradient radius.
    pressure_wall: Vec<bool>,
    rhs: Vec<f64>,
    /// The solution p, warm-started from the last step's pressures.
    x: Vec<f64>,
    /// The Dirichlet pressure of each free-surface particle ([`FreeSurfacePressure`]);
    /// empty where it is zero for all.
    surface_pressure: Vec<f64>,
    /// The last step's PPE matrix, kept for inspection and benchmarks.
    matrix: Option<CsrMatrix<f64>>,
}

impl PpeSystem {
    /// Whether particle `j` takes part in the pressure terms: fluid or pressure wall; a
    /// dummy wall counts for the number density only.
    #[inline]
    fn in_pressure(&self, kind: &[Kind], j: usize) -> bool {
        kind[j].is_fluid() || self.pressure_wall[j]
    }
}

/// Reused buffers of one solver.
#[derive(Default)]
struct Workspace<V: Vector> {
    cells: CellList<V>,
    neighbors: NeighborList,
    star: Predicted<V>,
    ppe: PpeSystem,
}

const NONE: u32 = u32::MAX;

/// What every stage of one step is given besides the particles: the model, Δt of (13),
/// and the number of fluid particles (they come first in the arrays).
struct StepContext<'a, V> {
    p: &'a Params<V>,
    k: &'a KernelSet,
    dt: f64,
    n_fluid: usize,
    /// How displacements are measured ([`Params::periodicity`]).
    per: Periodicity,
}

// Copy whatever V is: the context holds references only.
impl<V> Clone for StepContext<'_, V> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<V> Copy for StepContext<'_, V> {}

/// The solver in 2-D (`Solver`, `Solver<DVec2>`) or 3-D (`Solver<DVec3>`): one code,
/// the dimension from the vector type.
pub struct Solver<V: Vector = DVec2> {
    pub params: Params<V>,
    pub kernels: KernelSet,
    pub timers: StageTimers,
    work: Workspace<V>,
}

impl<V: Vector> Solver<V> {
    pub fn new(params: Params<V>) -> Self {
        let kernels = KernelSet::of(
            params.stabilization.packing,
            V::DIM,
            params.d0,
            [
                params.re_number_density,
                params.re_gradient,
                params.re_viscous,
                params.re_ppe_laplacian,
            ],
        );
        let work = Workspace {
            cells: CellList::periodic(params.periodicity()),
            ..Workspace::default()
        };
        Self {
            params,
            kernels,
            timers: StageTimers::default(),
            work,
        }
    }

    /// Opens the gates whose time has come, and lets the bodies whose `leave_at` has come
    /// leave: their wall particles are removed.
    pub fn open_gates(&self, state: &mut State<V>) -> bool {
        let mut opened = false;
        let mut left = false;
        for (spec, st) in self.params.bodies.iter().zip(state.bodies.iter_mut()) {
            if let Some(t) = spec.leave_at
                && !st.left
                && state.time >= t - 1e-12
            {
                st.left = true;
                left = true;
            }
        }
        if left {
            let bodies: Vec<bool> = state.bodies.iter().map(|b| b.left).collect();
            let body = state.particles.body.clone();
            state
                .particles
                .retain(|i| body[i] == NO_BODY || !bodies[body[i] as usize]);
        }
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
        opened || left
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

    /// The largest fluid speed and Δt (13) at the start of a step, or why the step cannot
    /// be taken.
    fn speed_and_time_step(
        &self,
        state: &State<V>,
        n_fluid: usize,
    ) -> Result<(f64, f64), SolverError> {
        let p = &self.params;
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
        let mut dt = self.time_step(v_max);
        if p.stabilization.pressure_courant > 0.0 {
            let p_max = state.particles.pressure[..n_fluid]
                .iter()
                .fold(0.0, |a: f64, &b| a.max(b));
            if p_max > 0.0 {
                let rho = p.density_liquid.min(p.density_solid);
                dt = dt.min(p.stabilization.pressure_courant * p.d0 * (rho / p_max).sqrt());
            }
        }
        if dt < p.min_dt {
            return Err(SolverError::StepTooSmall {
                step,
                time,
                dt,
                min_dt: p.min_dt,
            });
        }
        Ok((v_max, dt))
    }

    // Over 100 lines: one time step, stage by stage as SPEC.md §3 lists them, each behind its timer; the stages' bodies are in their own files.
    /// Advances `state` by one step: the six stages of [`Stage`] in order, each timed.
    pub fn step(&mut self, state: &mut State<V>) -> Result<StepStats, SolverError> {
        self.open_gates(state);
        let n_fluid = state.particles.fluid_count();
        let (re_max, re_pressure) = neighbours::radii(&self.kernels);
        if reorder::due(&self.params, state.step) {
            // The cells of the first search, so that its candidates are read in order.
            let cells = &mut self.work.cells;
            self.timers.time(Stage::Neighbours, || {
                reorder::reorder(cells, &mut state.particles, n_fluid, re_max)
            });
        }
        let (step, time) = (state.step, state.time);
        let (v_max, dt) = self.speed_and_time_step(state, n_fluid)?;
        let Self {
            params,
            kernels,
            timers,
            work,
        } = self;
        let (p, k) = (&*params, &*kernels);
        let per = p.periodicity();
        let cx = StepContext {
            p,
            k,
            dt,
            n_fluid,
            per,
        };
        let Workspace {
            cells,
            neighbors: nb,
            star,
            ppe,
        } = work;

        // Neighbours at r_k, then the explicit step (5)–(6) to u* and r*.
        timers.time(Stage::Neighbours, || {
            neighbours::at_start(cells, nb, &state.particles.pos, re_max, n_fluid)
        });
        // Bodies: their particles get the step's velocity before the explicit step (the
        // viscous term's no-slip reads it) and stand at their predicted place in r*.
        let moving = !p.bodies.is_empty();
        let predicted = moving
            .then(|| bodies::start_step(&p.bodies, &state.bodies, &mut state.particles, time, dt));
        timers.time(Stage::ExplicitStep, || {
            explicit_step::explicit_step(cx, &mut state.particles, nb, star)
        });
        // The bodies' viscous forces from the same neighbours and velocities u_k (the
        // explicit step's no-slip), before the correction moves anything.
        let viscous = predicted.as_ref().map(|_| {
            bodies::viscous_forces(
                &p.bodies,
                &state.bodies,
                &state.particles,
                nb,
                p,
                &k.viscous,
                n_fluid,
            )
        });
        if let Some(pr) = &predicted {
            bodies::predicted_positions(&p.bodies, pr, &state.particles, &mut star.pos);
        }
        check_particles(&star.pos, &star.vel, &state.particles.kind, p, step, time)?;
        // Neighbours at r*; n*, the free surface (24) and the PPE (11) there.
        timers.time(Stage::Neighbours, || {
            neighbours::at_predicted(cells, nb, &star.pos, re_pressure)
        });
        let (report, matrix, extrapolated, wall_acceleration) =
            if p.stabilization.projection == Projection::NumberDensityConstraint {
                let (r, matrix) =
                    constraint_projection::project(cx, &mut state.particles, nb, star, ppe, timers)
                        .map_err(|source| SolverError::Ppe {
                            step,
                            time,
                            unknowns: ppe.rhs.len(),
                            source,
                        })?;
                (r.pcg, matrix, Vec::new(), Vec::new())
            } else {
                let matrix = timers.time(Stage::PpeAssembly, || {
                    ppe_assembly::assemble(cx, &mut state.particles, nb, &star.pos, &star.vel, ppe)
                });
                let solve_start = Instant::now();
                let (report, setup) =
                    ppe_solve::solve(p, &matrix, ppe).map_err(|source| SolverError::Ppe {
                        step,
                        time,
                        unknowns: matrix.nrows(),
                        source,
                    })?;
                timers.add(Stage::PpePreconditioner, setup);
                timers.add(Stage::PpeSolve, solve_start.elapsed().saturating_sub(setup));
                // The pressure gradient corrects u* and r* (8), (12); extrapolated wall pressures
                // carry the moving walls' accelerations.
                let wall_acceleration = match &predicted {
                    Some(pr) if p.stabilization.wall_pressure == WallPressure::Extrapolated => {
                        bodies::wall_accelerations(&p.bodies, pr, &state.particles, &star.pos)
                    }
                    _ => Vec::new(),
                };
                let extrapolated = timers.time(Stage::Correction, || {
                    correction::correct(cx, &mut state.particles, nb, star, ppe, &wall_acceleration)
                });
                (report, matrix, extrapolated, wall_acceleration)
            };
        if let Some(pr) = &predicted {
            let faces = bodies::FacePressure {
                extrapolated: &extrapolated,
                density: p.density(Kind::Liquid),
                gravity: p.gravity,
                wall_acceleration: &wall_acceleration,
            };
            let forces =
                bodies::pressure_forces(&p.bodies, pr, &state.particles, &star.pos, p.d0, faces);
            bodies::finish_step(
                &p.bodies,
                &mut state.bodies,
                pr,
                &forces,
                viscous.as_deref().unwrap_or_default(),
                &mut state.particles,
                p.gravity,
                time,
                dt,
            );
        }
        if let Some(main) = &p.grains {
            // Class k's grains at index k.
            let classes: Vec<&crate::grains::Grains> = std::iter::once(main)
                .chain(p.grain_classes.iter().map(|c| &c.grains))
                .collect();
            timers
                .time(Stage::InterphaseDrag, || {
                    interphase_drag::apply(cx, &classes, &mut state.particles, nb)
                })
                .map_err(|source| SolverError::Drag { step, time, source })?;
        }
        let parts = &state.particles;
        check_particles(&parts.pos, &parts.vel, &parts.kind, p, step, time)?;

        state.time += dt;
        state.step += 1;
        timers.count_step();
        let unknowns = matrix.nrows();
        ppe.matrix = Some(matrix);
        Ok(StepStats {
            dt,
            v_max,
            ppe_iterations: report.iterations,
            ppe_residual: report.relative_residual,
            ppe_unknowns: unknowns,
            ..StepStats::counts(state, n_fluid)
        })
    }

    /// The pressure Poisson system A p = b of the last step.
    pub fn last_ppe_system(&self) -> Option<(&CsrMatrix<f64>, &[f64])> {
        let ppe = &self.work.ppe;
        ppe.matrix.as_ref().map(|m| (m, ppe.rhs.as_slice()))
    }

    /// The last step's PPE row of each particle (`u32::MAX` for a particle that was not an
    /// unknown): what maps one step's unknowns onto the next's.
    pub fn last_ppe_rows(&self) -> &[u32] {
        &self.work.ppe.unknown
    }

    /// Solid concentration (22) at a point, over the fluid particles within the viscous radius.
    pub fn concentration_at_point(&self, state: &State<V>, x: V) -> f64 {
        let parts = &state.particles;
        concentration_at(
            x,
            0..parts.fluid_count(),
            &parts.pos,
            self.params.periodicity(),
            |j| Some(parts.kind[j] == Kind::Solid),
            self.kernels.viscous.re,
        )
        .unwrap_or(0.0)
    }
}

/// A particle that is not finite or has left the domain ends the step: a blow-up.
fn check_particles<V: Vector>(
    pos: &[V],
    vel: &[V],
    kind: &[Kind],
    p: &Params<V>,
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
        if (0..V::DIM).any(|k| x.axis(k) < lo.axis(k) || x.axis(k) > hi.axis(k)) {
            let at: Vec<String> = (0..V::DIM).map(|k| format!("{:.4}", x.axis(k))).collect();
            return Err(SolverError::LeftDomain {
                step,
                time,
                index: i,
                kind: kind[i].name(),
                at: at.join(", "),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod gradient_tests {
    use super::{Gradient, PressureGradient, Repulsion};

    #[test]
    fn a_repulsion_is_carried_by_the_min_dynamic_models_only() {
        let half = Repulsion {
            factor: 0.5,
            space_potential_particles: true,
        };
        assert_eq!(
            Gradient::of(PressureGradient::MinDynamic, half),
            Some(Gradient::MinDynamic(half))
        );
        assert_eq!(
            Gradient::of(PressureGradient::CorrectedMinDynamic, half).map(|g| g.model()),
            Some(PressureGradient::CorrectedMinDynamic)
        );
        for model in [
            PressureGradient::MinNeighbour,
            PressureGradient::Cmps,
            PressureGradient::Plain,
            PressureGradient::Corrected,
        ] {
            assert_eq!(Gradient::of(model, half), None, "{model:?}");
            let plain = Gradient::of(model, Repulsion::default()).unwrap();
            assert_eq!(plain.model(), model);
        }
    }
}
