//! The paper's figures: [`panel`] draws one panel of particles as a renderer scene (the
//! window draws with it too), [`collector`] is the consumer of the solver stream that
//! makes Figs. 1, 2 and 4, the eddy table and the video frames. `figures --from-run`
//! replays a finished run through the same collector ([`crate::replay`]). [`body_motion`]
//! draws the moving bodies' paths (plotters, no GPU), for `run` as well.

pub mod body_motion;
pub mod collector;
pub mod panel;
pub mod view3d;

pub use collector::{FigureCollector, FigureSpec};
pub use panel::{ColorMode, DrawOptions, PanelView, draw_panel, frame_scene, snapshot_figure};
pub use view3d::{OrbitCamera, View3dFigures, View3dOptions, draw_view3d, view3d_figure};
