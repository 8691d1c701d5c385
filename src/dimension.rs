//! What the app does differently in two and three dimensions, in one trait. The run path,
//! its summary, progress and figures are written once over `V: Dimension`; a 2-D run and a
//! 3-D one differ only in what is listed here.

use crate::analysis::BedArea;
use crate::output::{Analyses, BedAreaLog, DepositLog, PlaneAnalyses, SurgeLog};
use crate::rrd::{Recording, RrdOptions, RrdRecorder};
use crate::space::Vector;
use crate::stream::Consumer;
use crate::wiring::Wiring;
use glam::{DVec2, DVec3};
use std::path::Path;

/// A consumer that a caller adds to a run, with its name for error messages.
pub type ExtraConsumer<V = DVec2> = (&'static str, Box<dyn Consumer<V>>);

/// A dimension the app runs in: [`DVec2`] or [`DVec3`].
pub trait Dimension: Vector {
    /// The analyses that `summary.json` holds of this dimension's frames.
    type Analyses: Analyses<Self>;

    /// The series only this dimension writes beside steps.csv, probes.csv and
    /// pressure_probes.csv (`resumed`: appended to the first part's).
    fn attach_series(
        wiring: &mut Wiring<Self>,
        out: &Path,
        resumed: bool,
        scenario: &str,
    ) -> anyhow::Result<()>;

    /// The Rerun recording of a run, or of what the window records of one (created at
    /// once, so that a bad path fails first).
    fn recorder(path: &Path, arrows: bool) -> anyhow::Result<Box<dyn Recording<Self>>>;

    /// What `figures` draws of a run into `out`, and how it says so.
    fn figures(out: &Path, frames_fps: Option<f64>) -> anyhow::Result<Vec<ExtraConsumer<Self>>>;
    const FIGURES: &'static str;
}

impl Dimension for DVec2 {
    type Analyses = PlaneAnalyses;

    /// `surge.csv`, and `bed.csv`, `suspended.csv` and `turbidity.csv` along the bed.
    fn attach_series(
        wiring: &mut Wiring,
        out: &Path,
        resumed: bool,
        _scenario: &str,
    ) -> anyhow::Result<()> {
        wiring.attach(
            "surge.csv",
            Box::new(SurgeLog::create(&out.join("surge.csv"), resumed)?),
        );
        wiring.attach(
            "bed.csv and suspended.csv",
            Box::new(DepositLog::create(out, resumed)?),
        );
        Ok(())
    }

    fn recorder(path: &Path, arrows: bool) -> anyhow::Result<Box<dyn Recording<DVec2>>> {
        let opts = RrdOptions {
            arrows,
            eddies: true,
        };
        Ok(Box::new(RrdRecorder::<DVec2>::create(path, opts)?))
    }

    /// Figs. 1, 2 and 4, the eddy table and the video frames.
    fn figures(out: &Path, frames_fps: Option<f64>) -> anyhow::Result<Vec<ExtraConsumer>> {
        let spec = crate::figures::FigureSpec::paper(out.to_path_buf(), frames_fps);
        Ok(vec![(
            "figures",
            Box::new(crate::figures::FigureCollector::new(spec)?),
        )])
    }
    const FIGURES: &'static str = "figures and data";
}

impl Dimension for DVec3 {
    type Analyses = BedArea;

    /// The bed-area series ([`BedAreaLog`]).
    fn attach_series(
        wiring: &mut Wiring<DVec3>,
        out: &Path,
        resumed: bool,
        scenario: &str,
    ) -> anyhow::Result<()> {
        wiring.attach(
            "bed-area series",
            Box::new(BedAreaLog::create(out, resumed, scenario)?),
        );
        Ok(())
    }

    fn recorder(path: &Path, arrows: bool) -> anyhow::Result<Box<dyn Recording<DVec3>>> {
        let opts = RrdOptions {
            arrows,
            eddies: false,
        };
        Ok(Box::new(RrdRecorder::<DVec3>::create(path, opts)?))
    }

    /// The 2-D figures of the mid-plane, drawn as a 2-D run's are, and the 3-D views.
    fn figures(out: &Path, frames_fps: Option<f64>) -> anyhow::Result<Vec<ExtraConsumer<DVec3>>> {
        let spec = crate::figures::FigureSpec::paper(out.to_path_buf(), frames_fps);
        let collector = crate::figures::FigureCollector::new(spec)?;
        let views = crate::figures::View3dFigures::new(out, frames_fps)?;
        let plane = crate::stream::MidPlane::new(Box::new(collector));
        Ok(vec![
            ("figures of the mid-plane", Box::new(plane)),
            ("3-D views", Box::new(views)),
        ])
    }
    const FIGURES: &'static str = "figures of the mid-plane and data";
}
