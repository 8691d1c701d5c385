//! Scenarios are data: TOML files (schema in `assets/scenarios/README.md`) that say what
//! the tank holds and how the model is set. This module reads and checks them and builds
//! the solver's parameters and initial state. Every error names the file, the field and
//! what is wrong with it.

use crate::linalg::Preconditioner;
use crate::solver::{
    FreeMotion, FreeSurfacePressure, PpeDensity, PressureGradient, Projection, WallPressure,
};
use glam::DVec2;
use serde::{Deserialize, Serialize};

mod build;
mod parse;
pub mod scheme;
mod validate;

pub use build::Setup;
pub use parse::Tweaks;
pub use validate::available_memory;

/// The paper's case, embedded so that the main command works from any folder.
pub const GOTOH_FREDSOE_2000: &str =
    include_str!("../../../../assets/scenarios/gotoh-fredsoe-2000.toml");

/// The scenarios shipped in `assets/scenarios/`, by name (all but the million-particle
/// `still-tank-1m.toml`, a benchmark of speed run from its file).
pub const BUILTIN: &[(&str, &str)] = &[
    ("gotoh-fredsoe-2000", GOTOH_FREDSOE_2000),
    (
        "hydrostatic",
        include_str!("../../../../assets/scenarios/hydrostatic.toml"),
    ),
    (
        "hydrostatic-3d",
        include_str!("../../../../assets/scenarios/hydrostatic-3d.toml"),
    ),
    (
        "dam-break",
        include_str!("../../../../assets/scenarios/dam-break.toml"),
    ),
    (
        "kleefsman-2005-3d",
        include_str!("../../../../assets/scenarios/kleefsman-2005-3d.toml"),
    ),
    (
        "lobovsky-2014-h300",
        include_str!("../../../../assets/scenarios/lobovsky-2014-h300.toml"),
    ),
    (
        "barge-dump",
        include_str!("../../../../assets/scenarios/barge-dump.toml"),
    ),
    (
        "hopper-doors",
        include_str!("../../../../assets/scenarios/hopper-doors.toml"),
    ),
    (
        "lock-exchange",
        include_str!("../../../../assets/scenarios/lock-exchange.toml"),
    ),
    (
        "quartz-front",
        include_str!("../../../../assets/scenarios/quartz-front.toml"),
    ),
    (
        "rayleigh-taylor",
        include_str!("../../../../assets/scenarios/rayleigh-taylor.toml"),
    ),
    (
        "floating-box",
        include_str!("../../../../assets/scenarios/floating-box.toml"),
    ),
    (
        "dam-break-benchmark",
        include_str!("../../../../assets/scenarios/dam-break-benchmark.toml"),
    ),
    (
        "dam-break-3d",
        include_str!("../../../../assets/scenarios/dam-break-3d.toml"),
    ),
    (
        "dam-break-periodic-3d",
        include_str!("../../../../assets/scenarios/dam-break-periodic-3d.toml"),
    ),
    (
        "floating-box-periodic-3d",
        include_str!("../../../../assets/scenarios/floating-box-periodic-3d.toml"),
    ),
    (
        "gotoh-fredsoe-2000-grains",
        include_str!("../../../../assets/scenarios/gotoh-fredsoe-2000-grains.toml"),
    ),
    (
        "settling-column",
        include_str!("../../../../assets/scenarios/settling-column.toml"),
    ),
    (
        "dump-sand-and-silt",
        include_str!("../../../../assets/scenarios/dump-sand-and-silt.toml"),
    ),
    (
        "particle-cloud",
        include_str!("../../../../assets/scenarios/particle-cloud.toml"),
    ),
    (
        "gotoh-fredsoe-2000-3d",
        include_str!("../../../../assets/scenarios/gotoh-fredsoe-2000-3d.toml"),
    ),
    (
        "gotoh-fredsoe-2000-3d-grains",
        include_str!("../../../../assets/scenarios/gotoh-fredsoe-2000-3d-grains.toml"),
    ),
    (
        "barge-dump-grains",
        include_str!("../../../../assets/scenarios/barge-dump-grains.toml"),
    ),
    (
        "hopper-doors-grains",
        include_str!("../../../../assets/scenarios/hopper-doors-grains.toml"),
    ),
];

/// The text of the built-in scenario `name`, if there is one.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{file}: cannot read the scenario: {cause}")]
    Io { file: String, cause: std::io::Error },
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    #[error("{file}: field `{field}`: {problem}")]
    Invalid {
        file: String,
        field: String,
        problem: String,
    },
}

/// The built-in scenario that commands run when none is named: the paper's case.
pub const DEFAULT: &str = "gotoh-fredsoe-2000";

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// 2 (the default: a vertical slice, x across and y up) or 3 (a tank with a
    /// `tank.breadth` along z, y still up).
    #[serde(default = "two", skip_serializing_if = "is_two")]
    pub dimensions: u32,
    pub physics: Physics,
    /// The grains of the solid phase; none is the paper's model (no interphase drag).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sediment: Option<Sediment>,
    #[serde(default)]
    pub time: Time,
    #[serde(default)]
    pub stabilization: StabilizationSpec,
    #[serde(default)]
    pub ppe: PpeSpec,
    #[serde(default)]
    pub limits: Limits,
    pub tank: Tank,
    #[serde(default)]
    pub blocks: Vec<FluidBlock>,
    #[serde(default)]
    pub walls: Vec<WallBlock>,
    #[serde(default)]
    pub gates: Vec<GateBlock>,
    #[serde(default)]
    pub probes: Vec<Probe>,
    #[serde(default)]
    pub bodies: Vec<BodyBlock>,
    #[serde(default)]
    pub pressure_probes: Vec<PressureProbe>,
    #[serde(default)]
    pub output: Output,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Particle size d0 (m), both phases.
    pub d0: f64,
    /// Gravity (m/s²): [gx, gy], or [gx, gy, gz] in 3-D (gz 0 where not given).
    #[serde(default = "default_gravity")]
    pub gravity: Vec<f64>,
    /// Kinematic viscosity ν of the liquid (m²/s).
    #[serde(default = "default_viscosity")]
    pub viscosity: f64,
    #[serde(default = "default_rho_l")]
    pub density_liquid: f64,
    #[serde(default = "default_rho_s")]
    pub density_solid: f64,
    #[serde(default = "default_re_small")]
    pub re_number_density: f64,
    #[serde(default = "default_re_small")]
    pub re_gradient: f64,
    #[serde(default = "default_re_large")]
    pub re_viscous: f64,
    #[serde(default = "default_re_large")]
    pub re_ppe_laplacian: f64,
    #[serde(default = "default_beta")]
    pub surface_beta: f64,
}

/// `[sediment]`: the grains a solid particle stands for. With them the solid phase slips
/// through the liquid at the grains' settling velocity, hindered by the concentration
/// (Richardson & Zaki 1954), through an implicit interphase drag; without them it is the
/// paper's model, whose parcels sink at a speed set by d0.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Sediment {
    /// Grain diameter D (m): smaller than d0, a parcel holds many grains.
    pub grain_diameter: f64,
    /// The law that gives one grain's settling velocity in still water.
    #[serde(default)]
    pub settling: crate::grains::SettlingLaw,
    /// A measured settling velocity w_s0 (m/s) in place of the law's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settling_velocity: Option<f64>,
    /// Richardson & Zaki's n in place of their value for the grain Reynolds number.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hindrance_exponent: Option<f64>,
    /// `[[sediment.classes]]`: more grain classes beside the main grains above, each
    /// taking its `fraction` of every block's solid particles (the main grains the rest),
    /// with the same settling law.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub classes: Vec<GrainClassSpec>,
}

/// A grain class of `[[sediment.classes]]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GrainClassSpec {
    pub name: String,
    /// Grain diameter D (m), smaller than d0.
    pub grain_diameter: f64,
    /// The share of every block's solid particles in this class, in (0, 1); the classes'
    /// shares sum to less than 1, the main grains taking the rest.
    pub fraction: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settling_velocity: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hindrance_exponent: Option<f64>,
}

impl Sediment {
    /// The main grains as the solver uses them, in a liquid of `physics`.
    pub fn grains(&self, physics: &Physics) -> crate::grains::Grains {
        self.grains_of(
            self.grain_diameter,
            self.settling_velocity,
            self.hindrance_exponent,
            physics,
        )
    }

    /// The other classes as the solver uses them.
    pub fn grain_classes(&self, physics: &Physics) -> Vec<crate::grains::GrainClass> {
        self.classes
            .iter()
            .map(|c| crate::grains::GrainClass {
                name: c.name.clone(),
                fraction: c.fraction,
                grains: self.grains_of(
                    c.grain_diameter,
                    c.settling_velocity,
                    c.hindrance_exponent,
                    physics,
                ),
            })
            .collect()
    }

    /// Grains of diameter `d` by the settling law, or with the settling velocity and
    /// hindrance exponent given.
    fn grains_of(
        &self,
        d: f64,
        settling_velocity: Option<f64>,
        hindrance_exponent: Option<f64>,
        physics: &Physics,
    ) -> crate::grains::Grains {
        let r = physics.density_solid / physics.density_liquid - 1.0;
        let g = physics.gravity.iter().map(|g| g * g).sum::<f64>().sqrt();
        let w = settling_velocity
            .unwrap_or_else(|| self.settling.settling_velocity(d, r, g, physics.viscosity));
        let n = hindrance_exponent
            .unwrap_or_else(|| crate::grains::richardson_zaki_exponent(w * d / physics.viscosity));
        crate::grains::Grains {
            diameter: d,
            settling_velocity: w,
            hindrance_exponent: n,
        }
    }
}

impl Physics {
    /// The largest of the four influence radii (in d0): how far any particle sees.
    pub fn largest_re(&self) -> f64 {
        self.re_number_density
            .max(self.re_gradient)
            .max(self.re_viscous)
            .max(self.re_ppe_laplacian)
    }
}

fn two() -> u32 {
    2
}
fn is_two(d: &u32) -> bool {
    *d == 2
}

fn default_gravity() -> Vec<f64> {
    vec![0.0, -9.81]
}
fn default_viscosity() -> f64 {
    1.0e-6
}
fn default_rho_l() -> f64 {
    1000.0
}
fn default_rho_s() -> f64 {
    2650.0
}
fn default_re_small() -> f64 {
    2.1
}
fn default_re_large() -> f64 {
    3.1
}
fn default_beta() -> f64 {
    0.97
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Time {
    /// Simulated time at which the run starts (s); negative to let the tank settle before
    /// the gates open at t = 0.
    pub start: f64,
    /// Default end time (s); `--until` overrides it.
    pub end: f64,
    /// α_dt of (13).
    pub courant: f64,
    pub max_dt: f64,
    pub min_dt: f64,
}

impl Default for Time {
    fn default() -> Self {
        Self {
            start: 0.0,
            end: 1.0,
            courant: 0.1,
            max_dt: 1.0e-3,
            min_dt: 1.0e-7,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilizationSpec {
    /// The named scheme whose preset fills every setting the file does not write
    /// (`assets/schemes/`); none: [`scheme::DEFAULT_SCHEME`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scheme: Option<String>,
    pub negative_pressure_clamp: bool,
    pub source_relaxation: f64,
    pub compressibility: f64,
    pub ppe_density: PpeDensity,
    pub collision_distance: f64,
    pub collision_restitution: f64,
    pub pressure_gradient: PressureGradient,
    pub shifting: f64,
    pub divergence_source: f64,
    pub wall_pressure: WallPressure,
    pub free_surface_pressure: FreeSurfacePressure,
    pub pressure_repulsion: f64,
    pub dynamic_stabilization: f64,
    pub space_potential_particles: bool,
    pub projection: Projection,
    pub constraint_weight: crate::solver::ConstraintWeight,
    pub packing: crate::kernel::Packing,
    pub pressure_courant: f64,
}

impl StabilizationSpec {
    /// The pressure-gradient model with its repulsion; `None` where `pressure_repulsion`
    /// or `space_potential_particles` is set on a model that has no p̂ repulsion.
    pub fn gradient(&self) -> Option<crate::solver::Gradient> {
        let repulsion = crate::solver::Repulsion {
            factor: self.pressure_repulsion,
            space_potential_particles: self.space_potential_particles,
        };
        crate::solver::Gradient::of(self.pressure_gradient, repulsion)
    }
}

impl Default for StabilizationSpec {
    fn default() -> Self {
        Self {
            scheme: None,
            negative_pressure_clamp: true,
            source_relaxation: 0.2,
            compressibility: 0.45e-9,
            ppe_density: PpeDensity::Own,
            collision_distance: 0.5,
            collision_restitution: 0.2,
            pressure_gradient: PressureGradient::MinNeighbour,
            shifting: 0.0,
            divergence_source: 0.0,
            wall_pressure: WallPressure::Solved,
            free_surface_pressure: FreeSurfacePressure::Zero,
            pressure_repulsion: 1.0,
            dynamic_stabilization: 0.0,
            space_potential_particles: false,
            projection: Projection::Poisson,
            constraint_weight: crate::solver::ConstraintWeight::Paper,
            packing: crate::kernel::Packing::Square,
            pressure_courant: 0.0,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpeSpec {
    pub tolerance: f64,
    pub max_iterations: usize,
    pub preconditioner: Preconditioner,
}

impl Default for PpeSpec {
    fn default() -> Self {
        Self {
            tolerance: 1.0e-8,
            max_iterations: 2000,
            preconditioner: Preconditioner::IncompleteCholesky,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// A fluid speed above this (m/s) stops the run as a blow-up.
    pub max_speed: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self { max_speed: 50.0 }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Inner width (m); the tank's inside is 0 ≤ x ≤ width.
    pub width: f64,
    /// Height of the side walls (m) from the bottom at y = 0; particles above it have left.
    pub height: f64,
    /// Inner breadth (m) along z of a 3-D tank (`dimensions = 3`): its inside is
    /// 0 ≤ z ≤ breadth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub breadth: Option<f64>,
    /// The breadth is a period instead of walled (3-D): what leaves at z = breadth comes
    /// back at z = 0, and every particle sees its neighbours' nearest images. A slab of a
    /// few columns is then a 2-D flow computed by the 3-D solver. The breadth must be a
    /// whole number of d0 and more than twice the largest radius.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub periodic_breadth: bool,
    /// Layers of wall particles at the sides and the bottom; must exceed the largest re.
    #[serde(default = "default_layers")]
    pub wall_layers: u32,
}

fn default_layers() -> u32 {
    4
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BlockPhase {
    Liquid,
    Solid,
    /// Solid and liquid particles at random lattice sites in the given solid fraction.
    Mixture,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FluidBlock {
    pub phase: BlockPhase,
    /// [x_min, x_max] (m).
    pub x: [f64; 2],
    /// [y_min, y_max] (m).
    pub y: [f64; 2],
    /// [z_min, z_max] (m) in 3-D; the tank's whole breadth by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<[f64; 2]>,
    /// For `mixture`: fraction of the block's particles that are solid.
    pub solid_fraction: Option<f64>,
    /// For `mixture`: seed of the random placement.
    pub seed: Option<u64>,
    /// For `liquid` or `solid`: a cosine interface through the block, with `phase` below
    /// it and the other phase (liquid ↔ solid) above it (a Rayleigh–Taylor set-up).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface: Option<Interface>,
}

/// y = `y` + `amplitude` cos(2π x / `wavelength`) (m).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interface {
    pub y: f64,
    pub amplitude: f64,
    pub wavelength: f64,
    /// false: each lattice site takes the phase of its side of the cosine (amplitudes of
    /// several d0). true: the phases meet on the flat line y, and the block's particles
    /// are moved by a divergence-free displacement (so the number density stays n0 to
    /// first order; [`Interface::interface_displacement`]): the interface lies on the
    /// cosine at any amplitude up to d0/2, such as the 1 % of a wavelength a
    /// Rayleigh–Taylor growth test needs.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub displaced: bool,
}

impl Interface {
    pub fn height(&self, x: f64) -> f64 {
        self.y + self.amplitude * (std::f64::consts::TAU * x / self.wavelength).cos()
    }

    /// ξ(r) that puts the flat line y0 on y0 + a cos(kx): the divergence-free field of the
    /// stream function ψ = −(a/k) sin(kx) (1 + k|y − y0|) e^{−k|y − y0|},
    /// ξ = (a k (y − y0) sin kx, a cos kx (1 + k|y − y0|)) e^{−k|y − y0|}. Smooth across y0
    /// (ξ_x = 0 there: the rows on either side do not slide past each other, which the
    /// eigenmode's vortex sheet would make them do), decaying over a wavelength, and
    /// ξ_x = 0 on walls at whole half-wavelengths. Not linear theory's flow (that one is
    /// irrotational in each layer, ∝ e^{−k|y − y0|}), but away from the interface each layer
    /// is uniform, so only the interface's shape is the initial condition.
    pub fn interface_displacement(&self, p: DVec2) -> DVec2 {
        let k = std::f64::consts::TAU / self.wavelength;
        let dy = p.y - self.y;
        let decay = self.amplitude * (-k * dy.abs()).exp();
        let (sin, cos) = (k * p.x).sin_cos();
        DVec2::new(k * dy * sin, cos * (1.0 + k * dy.abs())) * decay
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallBlock {
    pub x: [f64; 2],
    pub y: [f64; 2],
    /// [z_min, z_max] (m) in 3-D; the tank's whole breadth by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<[f64; 2]>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GateBlock {
    pub x: [f64; 2],
    pub y: [f64; 2],
    /// [z_min, z_max] (m) in 3-D; the tank's whole breadth by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<[f64; 2]>,
    /// Time (s) at which the gate's wall particles are removed.
    pub open_at: f64,
}

/// `[[bodies]]`: blocks of wall particles that move as one rigid body, either with a
/// prescribed `motion` or `free`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyBlock {
    pub name: String,
    /// The body's wall blocks where it starts (on the d0 lattice, inside the tank).
    pub blocks: Vec<WallBlock>,
    /// Prescribed: rows [t, dx, dy] of the displacement (m) from the blocks' place at time
    /// t (s), linear between rows, held outside them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<Vec<[f64; 3]>>,
    /// Prescribed: rows [t, angle] of the body's rotation (degrees, right-handed about
    /// `axis`: anticlockwise in 2-D) about its `pivot` at time t (s), linear between rows,
    /// held outside them (a door that swings open about its hinge).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<Vec<[f64; 2]>>,
    /// The point (m) a `rotation` turns the body about, where it starts: [x, y], or
    /// [x, y, z] in 3-D (z: the middle of the blocks' z ranges where not given); it moves
    /// with the `motion` table.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pivot: Option<Vec<f64>>,
    /// 3-D: the axis a `rotation` turns the body about, [ax, ay, az] (any length but
    /// zero); z where not given, the only axis in 2-D.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// Free: `"heave"`, `"planar"` or, in 3-D, `"rigid"` (every translation and rotation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free: Option<FreeMotion>,
    /// A free body's mass per metre of depth (kg/m); in 3-D its mass (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// A planar body's moment of inertia about its centre of mass per metre of depth (kg m);
    /// in 3-D about the z axis through it (kg m²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment_of_inertia: Option<f64>,
    /// A rigid body's (3-D) principal moments of inertia (kg m²) about axes through its
    /// centre of mass along x, y and z as it stands in the scenario.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub principal_moments: Option<[f64; 3]>,
    /// A free body's centre of mass (m): [x, y], or [x, y, z] in 3-D; the blocks' centroid
    /// by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_of_mass: Option<Vec<f64>>,
    /// A free body is held at rest before this time (s), while the water settles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub release_at: Option<f64>,
    /// A free body's fictitious mass (kg/m) that keeps a light body's coupling to the
    /// fluid stable ([`crate::solver::BodyMotion::Free`]); 0 by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fictitious_mass: Option<f64>,
    /// The body leaves at this time (s): its particles are removed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leave_at: Option<f64>,
}

impl BodyBlock {
    /// The unit axis of its `rotation`: `axis` normalised, z where not given.
    pub fn unit_axis(&self) -> [f64; 3] {
        self.axis
            .map_or(glam::DVec3::Z, |a| glam::DVec3::from(a).normalize())
            .to_array()
    }

    /// The blocks' centroid (area-weighted).
    pub fn centroid(&self) -> DVec2 {
        let (mut sum, mut area) = (DVec2::ZERO, 0.0);
        for b in &self.blocks {
            let a = (b.x[1] - b.x[0]) * (b.y[1] - b.y[0]);
            sum += a * DVec2::new(0.5 * (b.x[0] + b.x[1]), 0.5 * (b.y[0] + b.y[1]));
            area += a;
        }
        sum / area
    }
}

/// The default sensor radius of a pressure probe, in d0. Within 1.2 d0 of a point on a flat
/// wall's face lie first-layer wall particles only: the one behind the point (0.5 d0 away)
/// and its two neighbours along the wall (1.12 d0) where the point faces a particle, the
/// two either side (0.71 d0) where it lies between two; the second layer (1.5 d0 and more)
/// and the next particles along the wall (1.58 d0 and more) lie outside it by 0.3 d0 or
/// more, so the count does not hinge on rounding. A sensor 2–3 d0 wide, reading the
/// pressure half a particle inside the wall.
pub const PRESSURE_PROBE_RADIUS: f64 = 1.2;

/// `[[pressure_probes]]`: a point on a wall's or a body's face where the wall pressure is
/// read every step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureProbe {
    pub name: String,
    pub x: f64,
    pub y: f64,
    /// z (m) in 3-D; the tank's mid-breadth by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
    /// Sensor radius in d0 ([`PRESSURE_PROBE_RADIUS`] by default).
    #[serde(default = "default_probe_radius")]
    pub radius: f64,
    /// The body the probe sits on (it moves with it); the fixed walls by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body: Option<String>,
}

fn default_probe_radius() -> f64 {
    PRESSURE_PROBE_RADIUS
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    pub name: String,
    pub x: f64,
    pub y: f64,
    /// z (m) in 3-D; the tank's mid-breadth by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// Simulated time between frames (s): probe samples and the frames consumers get.
    pub interval: f64,
}

impl Default for Output {
    fn default() -> Self {
        Self { interval: 0.01 }
    }
}
