//! Rerun recordings (`.rrd`, rerun 0.36 SDK): a consumer of the solver stream. Open one
//! with `rerun FILE`.
//!
//! - timelines `sim_time` (s) and `step`; particles at the output rate, scalars every step;
//! - `particles`: Points2D with a class id per phase (an AnnotationContext names and colours
//!   them), radii d0/2, and per particle `speed` and every scalar field of the particle
//!   schema (`pressure`, `number_density`, `concentration`, `free_surface`);
//! - `particles/velocity`: Arrows2D (optional); `walls`: at the first frame and again
//!   whenever the wall particles change (a gate opens), at every frame where bodies move,
//!   with each wall particle's `body` (its index among the scenario's bodies, −1 for the
//!   fixed walls);
//! - `probes/<name>`, `solver/v_max`, `solver/dt`, `solver/ppe_iterations`: Scalars;
//! - `eddies`: labelled points (A, A', B, B' once named);
//! - a blueprint: the particles beside the concentration and solver plots.

use crate::analysis::EddySettings;
use crate::analysis::EddyTracker;
use crate::schema::{Field, FieldType};
use crate::solver::{Kind, StepStats};
use crate::space::Vector;
use crate::stream::{Consumer, Frame, PressureSample, RunEnd, RunHeader};
use anyhow::Context;
use glam::{DVec2, DVec3};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial2DView, Spatial3DView,
    TimeSeriesView, Vertical,
};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

/// The SDK under the names the `rerun` crate gives it (it re-exports `re_sdk` and the
/// archetypes of `re_sdk_types`), so that this file reads like Rerun's documentation.
mod rerun {
    pub use re_sdk::*;
    pub use re_sdk_types::archetypes::{
        AnnotationContext, Arrows2D, Arrows3D, Points2D, Points3D, Scalars,
    };
    pub use re_sdk_types::datatypes::Rgba32;
    pub use re_sdk_types::{AnyValues, components};
}

#[derive(Clone, Copy, Debug, Default)]
pub struct RrdOptions {
    /// Velocity arrows on the particles.
    pub arrows: bool,
    /// Eddy detection on every frame (the figures' settings, from the run header).
    pub eddies: bool,
}

/// A Rerun recording of a run in 2-D (`V = DVec2`, Points2D and eddies) or 3-D
/// (`DVec3`, Points3D), under the same entity paths and scalars.
pub struct RrdRecorder<V = DVec2> {
    rec: rerun::RecordingStream,
    path: PathBuf,
    opts: RrdOptions,
    /// From the run header: d0, and the eddy settings with the tank's size.
    d0: f64,
    eddies: Option<(EddySettings, DVec2)>,
    tracker: Option<EddyTracker>,
    /// How many wall particles the logged `walls` has: walls are logged again, at the
    /// frame's time, when a gate opens and its particles leave.
    walls_logged: Option<usize>,
    /// The scenario has bodies that move: walls are logged at every frame.
    moving_walls: bool,
    /// The wall pressure probes' names, logged as `pressure_probes/<name>` after every step.
    pressure_probes: Vec<String>,
    dimension: PhantomData<V>,
}

const LIQUID: u16 = 0;
const SOLID: u16 = 1;
const WALL: u16 = 2;

fn class(kind: Kind) -> u16 {
    match kind {
        Kind::Liquid => LIQUID,
        Kind::Solid => SOLID,
        Kind::Wall => WALL,
    }
}

impl RrdRecorder<DVec2> {
    /// Creates the file (so that a bad path fails before the run) and logs the static parts,
    /// for a 2-D run.
    pub fn create(path: &Path, opts: RrdOptions) -> anyhow::Result<Self> {
        let view = Spatial2DView::new("Particles")
            .with_origin("/")
            .with_contents(["/particles/**", "/walls", "/eddies"]);
        Self::open(path, opts, view.into())
    }
}

impl RrdRecorder<DVec3> {
    /// The same for a 3-D run: the particles in a 3-D view, with the same entity paths and
    /// scalars as in 2-D (no eddies: they are sought in 2-D runs only).
    pub fn create(path: &Path, opts: RrdOptions) -> anyhow::Result<Self> {
        let opts = RrdOptions {
            eddies: false,
            ..opts
        };
        let view = Spatial3DView::new("Particles")
            .with_origin("/")
            .with_contents(["/particles/**", "/walls"]);
        Self::open(path, opts, view.into())
    }
}

impl<V: Vector> RrdRecorder<V> {
    fn open(path: &Path, opts: RrdOptions, particles: ContainerLike) -> anyhow::Result<Self> {
        // Fail early, with the path, where the SDK would only report later.
        std::fs::File::create(path)
            .with_context(|| format!("cannot create the recording {}", path.display()))?;
        let rec = rerun::RecordingStreamBuilder::new("sediment-mps")
            .save(path)
            .with_context(|| format!("cannot create the recording {}", path.display()))?;
        let ctx = rerun::AnnotationContext::new([
            (LIQUID, "liquid", rerun::Rgba32::from_rgb(140, 190, 255)),
            (SOLID, "solid", rerun::Rgba32::from_rgb(140, 84, 36)),
            (WALL, "wall", rerun::Rgba32::from_rgb(140, 140, 140)),
        ]);
        rec.log_static("/", &ctx)?;
        let blueprint = Blueprint::new(Horizontal::new([
            particles,
            Vertical::new([
                TimeSeriesView::new("Concentration at the probes")
                    .with_origin("/probes")
                    .into(),
                TimeSeriesView::new("Solver").with_origin("/solver").into(),
            ])
            .into(),
        ]));
        blueprint.send(&rec, BlueprintActivation::default())?;
        Ok(Self {
            rec,
            path: path.to_path_buf(),
            opts,
            d0: 0.0,
            eddies: None,
            tracker: None,
            walls_logged: None,
            moving_walls: false,
            pressure_probes: Vec::new(),
            dimension: PhantomData,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes and closes the recording (a recording stopped before the run's end).
    pub fn finish(self) -> anyhow::Result<()> {
        self.flush()
    }

    fn flush(&self) -> anyhow::Result<()> {
        self.rec
            .flush_blocking()
            .with_context(|| format!("cannot finish the recording {}", self.path.display()))
    }

    fn set_time(&self, step: u64, time: f64) {
        self.rec.set_time_sequence("step", step as i64);
        self.rec.set_duration_secs("sim_time", time);
    }

    /// `solver/v_max`, `solver/dt` and `solver/ppe_iterations` of a step.
    fn log_step(&self, s: &StepStats) -> anyhow::Result<()> {
        self.set_time(s.step, s.time);
        self.rec
            .log("solver/v_max", &rerun::Scalars::new([s.v_max]))?;
        self.rec.log("solver/dt", &rerun::Scalars::new([s.dt]))?;
        self.rec.log(
            "solver/ppe_iterations",
            &rerun::Scalars::new([s.ppe_iterations as f64]),
        )?;
        Ok(())
    }

    /// `probes/<name>`: each probe's concentration in the frame.
    fn log_probes(&self, f: &Frame<V>) -> anyhow::Result<()> {
        for probe in &f.probes {
            self.rec.log(
                format!("probes/{}", probe.name),
                &rerun::Scalars::new([probe.concentration]),
            )?;
        }
        Ok(())
    }
}

/// Per particle `idx`: the speed, and every scalar or flag field of the particle schema.
fn particle_fields<V: Vector>(f: &Frame<V>, idx: &[usize]) -> rerun::AnyValues {
    let mut fields = rerun::AnyValues::default().with_component::<rerun::components::Scalar>(
        "speed",
        idx.iter().map(|&i| f.vel[i].length()),
    );
    for field in Field::ALL {
        if matches!(field.field_type(), FieldType::Scalar | FieldType::Flag) {
            let values = f.values(field);
            fields = fields.with_component::<rerun::components::Scalar>(
                field.name(),
                idx.iter().map(|&i| values.components(i).0[0]),
            );
        }
    }
    fields
}

impl Consumer for RrdRecorder {
    fn on_start(&mut self, header: &RunHeader) -> anyhow::Result<()> {
        self.d0 = header.d0();
        self.moving_walls = header.params.bodies.iter().any(|b| b.moves());
        self.pressure_probes = header
            .pressure_probes
            .iter()
            .map(|p| p.name.clone())
            .collect();
        if self.opts.eddies {
            let (settings, upper) = EddySettings::for_run(header);
            self.tracker = Some(EddyTracker::new(settings.tracking));
            self.eddies = Some((settings, upper));
        }
        Ok(())
    }

    fn on_step(&mut self, s: &StepStats) -> anyhow::Result<()> {
        self.log_step(s)
    }

    fn on_pressures(&mut self, s: &PressureSample) -> anyhow::Result<()> {
        self.set_time(s.step, s.time);
        for (name, p) in self.pressure_probes.iter().zip(&s.pressure) {
            self.rec.log(
                format!("pressure_probes/{name}"),
                &rerun::Scalars::new([*p]),
            )?;
        }
        Ok(())
    }

    fn on_frame(&mut self, f: &Frame) -> anyhow::Result<()> {
        self.set_time(f.step, f.time);
        let radius = 0.5 * self.d0 as f32;
        let pts = |pred: &dyn Fn(Kind) -> bool| -> (Vec<[f32; 2]>, Vec<u16>, Vec<usize>) {
            let idx: Vec<usize> = (0..f.pos.len()).filter(|&i| pred(f.kind[i])).collect();
            (
                idx.iter()
                    .map(|&i| [f.pos[i].x as f32, f.pos[i].y as f32])
                    .collect(),
                idx.iter().map(|&i| class(f.kind[i])).collect(),
                idx,
            )
        };
        let walls = f.kind.iter().filter(|&&k| k == Kind::Wall).count();
        if self.walls_logged != Some(walls) || self.moving_walls {
            let (p, c, idx) = pts(&|k| k == Kind::Wall);
            let walls_now = rerun::Points2D::new(p)
                .with_class_ids(c)
                .with_radii([radius]);
            // Which body each wall particle belongs to (its index in the scenario's
            // bodies, gates after them), −1 for the fixed walls.
            let body = rerun::AnyValues::default().with_component::<rerun::components::Scalar>(
                "body",
                idx.iter().map(|&i| match f.body_of(i) {
                    crate::solver::NO_BODY => -1.0,
                    b => f64::from(b),
                }),
            );
            self.rec
                .log("walls", &[&walls_now as &dyn rerun::AsComponents, &body])?;
            self.walls_logged = Some(walls);
        }
        let (p, c, idx) = pts(&|k| k.is_fluid());
        let n = p.len();
        let points = rerun::Points2D::new(p.clone())
            .with_class_ids(c)
            .with_radii(std::iter::repeat_n(radius, n));
        let fields = particle_fields(f, &idx);
        self.rec
            .log("particles", &[&points as &dyn rerun::AsComponents, &fields])?;
        if self.opts.arrows {
            let v: Vec<[f32; 2]> = idx
                .iter()
                .map(|&i| [f.vel[i].x as f32 * 0.05, f.vel[i].y as f32 * 0.05])
                .collect();
            self.rec.log(
                "particles/velocity",
                &rerun::Arrows2D::from_vectors(v).with_origins(p),
            )?;
        }
        self.log_probes(f)?;
        if let (Some((settings, upper)), Some(tracker)) = (&self.eddies, &mut self.tracker) {
            let found = settings.detect(f, *upper);
            let tracked = tracker.push(f.time, found).eddies.clone();
            let labels: Vec<String> = tracked
                .iter()
                .map(|t| {
                    tracker
                        .name_of(t.id)
                        .map_or_else(|| format!("eddy {}", t.id), |n| n.replace('\'', "′"))
                })
                .collect();
            let centres: Vec<[f32; 2]> = tracked
                .iter()
                .map(|t| [t.eddy.centre.x as f32, t.eddy.centre.y as f32])
                .collect();
            let radii: Vec<f32> = tracked.iter().map(|t| t.eddy.radius as f32).collect();
            self.rec.log(
                "eddies",
                &rerun::Points2D::new(centres)
                    .with_radii(radii)
                    .with_labels(labels)
                    .with_colors([rerun::Rgba32::from_rgb(220, 20, 20)]),
            )?;
        }
        Ok(())
    }

    fn on_end(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.flush()
    }
}

/// A recording a window starts and stops while its run goes on: the 2-D and the 3-D
/// recorder, fed from the window's consumer.
pub trait Recording<V: Vector>: Consumer<V> {
    fn path(&self) -> &Path;
    fn finish(self: Box<Self>) -> anyhow::Result<()>;
}

impl<V: Vector> Recording<V> for RrdRecorder<V>
where
    RrdRecorder<V>: Consumer<V>,
{
    fn path(&self) -> &Path {
        &self.path
    }
    fn finish(self: Box<Self>) -> anyhow::Result<()> {
        self.flush()
    }
}

/// Takes the recording out of `slot` and finishes it: its path, or `None` where none was
/// going (it had ended with the run).
pub fn finish_recording<V: Vector>(
    slot: &std::sync::Mutex<Option<Box<dyn Recording<V>>>>,
) -> anyhow::Result<Option<PathBuf>> {
    match slot.lock().unwrap().take() {
        Some(rec) => {
            let path = rec.path().to_path_buf();
            rec.finish()?;
            Ok(Some(path))
        }
        None => Ok(None),
    }
}

/// The particles and walls as Points3D under the 2-D recording's entity paths, with the
/// same per-particle fields and scalars.
impl Consumer<DVec3> for RrdRecorder<DVec3> {
    fn on_start(&mut self, header: &RunHeader<DVec3>) -> anyhow::Result<()> {
        self.d0 = header.d0();
        Ok(())
    }

    fn on_step(&mut self, s: &StepStats) -> anyhow::Result<()> {
        self.log_step(s)
    }

    fn on_frame(&mut self, f: &Frame<DVec3>) -> anyhow::Result<()> {
        let this = self;
        this.set_time(f.step, f.time);
        let radius = 0.5 * this.d0 as f32;
        let at = |i: usize| {
            let p = f.pos[i];
            [p.x as f32, p.y as f32, p.z as f32]
        };
        let walls = f.kind.iter().filter(|&&k| k == Kind::Wall).count();
        if this.walls_logged != Some(walls) {
            let idx: Vec<usize> = (0..f.pos.len())
                .filter(|&i| f.kind[i] == Kind::Wall)
                .collect();
            let walls_now = rerun::Points3D::new(idx.iter().map(|&i| at(i)))
                .with_class_ids(idx.iter().map(|_| WALL))
                .with_radii([radius]);
            this.rec.log("walls", &walls_now)?;
            this.walls_logged = Some(walls);
        }
        let idx: Vec<usize> = (0..f.pos.len()).filter(|&i| f.kind[i].is_fluid()).collect();
        let p: Vec<[f32; 3]> = idx.iter().map(|&i| at(i)).collect();
        let points = rerun::Points3D::new(p.clone())
            .with_class_ids(idx.iter().map(|&i| class(f.kind[i])))
            .with_radii(std::iter::repeat_n(radius, idx.len()));
        let fields = particle_fields(f, &idx);
        this.rec
            .log("particles", &[&points as &dyn rerun::AsComponents, &fields])?;
        if this.opts.arrows {
            let v: Vec<[f32; 3]> = idx
                .iter()
                .map(|&i| (f.vel[i] * 0.05).as_vec3().to_array())
                .collect();
            this.rec.log(
                "particles/velocity",
                &rerun::Arrows3D::from_vectors(v).with_origins(p),
            )?;
        }
        this.log_probes(f)
    }

    fn on_end(&mut self, _end: &RunEnd<DVec3>) -> anyhow::Result<()> {
        self.flush()
    }
}
