//! sediment-mps: the solid–liquid two-phase MPS model of Gotoh & Fredsøe (2000) for
//! sediment dumped into water, with its consumers: data files, recordings, figures and
//! the live window.
//!
//! The workspace has one crate per layer:
//! - `sediment-mps-core` (its modules re-exported here): the solver,
//!   scenarios, the stream and the analysis. It knows nothing of rendering.
//! - `sediment-mps-render` ([`render`]): the wgpu renderer, one `render(&TextureView)` for
//!   the window and the offscreen figures.
//! - this crate: the consumers of the solver's stream ([`output`]: CSV, VTK, Rerun;
//!   [`figures`]: the paper's figures and the replay of a run), the headless run
//!   ([`headless`]), and the live window ([`viewer`], behind the default `window` feature).
//!   The `sediment-mps` binary is a thin CLI over it.

pub use sediment_mps_core::{
    analysis, checkpoint, geometry, kernel, linalg, mixture, operators, pipeline, scenario, schema,
    simulation, solver, space, stream, validation,
};
pub use sediment_mps_render as render;

pub mod check;
pub mod convergence;
pub mod dimension;
pub mod ensemble;
pub mod figures;
pub mod headless;
pub mod output;
pub mod plot;
pub mod replay;
pub mod rrd;
pub mod status;
pub mod sweep;
pub mod tables;
pub mod validate;
#[cfg(feature = "window")]
pub mod viewer;
pub mod vtk;
pub mod wiring;
