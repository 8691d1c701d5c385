//! sediment-mps: the solid–liquid two-phase MPS model of Gotoh & Fredsøe (2000) for
//! sediment dumped into water.
//!
//! The library does the work; the `sediment-mps` binary is a thin CLI over it.
//! - [`kernel`], [`operators`], [`mixture`]: the MPS weight function and models.
//! - [`geometry`]: neighbour search (cell list, and the O(N²) reference).
//! - [`linalg`]: sparse matrix and ICCG for the pressure Poisson equation.
//! - [`solver`]: the state and one time step; [`pipeline`]: its named, timed stages.
//! - [`scenario`]: TOML scenarios; [`simulation`]: the solver thread; [`stream`]: how
//!   consumers receive its frames; [`output`], [`headless`]: the headless run.
//! - [`render`], [`figures`], [`plot`]: the wgpu renderer and the paper's figures;
//!   [`viewer`]: the live window; [`rrd`], [`vtk`]: recordings for Rerun and ParaView.

pub mod analysis;
pub mod checkpoint;
pub mod figures;
pub mod geometry;
pub mod headless;
pub mod kernel;
pub mod linalg;
pub mod mixture;
pub mod operators;
pub mod output;
pub mod pipeline;
pub mod plot;
pub mod render;
pub mod replay;
pub mod rrd;
pub mod scenario;
pub mod simulation;
pub mod solver;
pub mod stream;
pub mod viewer;
pub mod vtk;
