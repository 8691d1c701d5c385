//! The paper's figures as a consumer of the solver stream: it gathers the eddies of every
//! frame, the frames at the figures' times and the probe series while the solver runs,
//! renders the video frames as they come, and draws Figs. 1, 2 and 4 at the end.

use super::panel::{DrawOptions, frame_scene, snapshot_figure};
use crate::analysis::{EddySettings, EddyTracker, VelocityGrid, nearest_in_time, write_eddies_csv};
use crate::plot::{Series, concentration_figure, write_series_csv};
use crate::render::{Gpu, Renderer};
use crate::stream::{Consumer, Frame, RunEnd, RunHeader};
use anyhow::Context;
use glam::DVec2;
use std::path::PathBuf;
use std::sync::Arc;

/// What `figures` makes and where. The tank, d0 and the frame interval come from the
/// run header.
pub struct FigureSpec {
    pub out: PathBuf,
    pub fig1_times: Vec<f64>,
    pub fig2_times: Vec<f64>,
    /// Video frames every 1/fps s of simulated time, if set.
    pub frames_fps: Option<f64>,
}

impl FigureSpec {
    /// The paper's figures (Figs. 1, 2 at its times, Fig. 4) into `out`.
    pub fn paper(out: PathBuf, frames_fps: Option<f64>) -> Self {
        FigureSpec {
            out,
            fig1_times: vec![0.2, 0.3, 0.4, 0.5],
            fig2_times: vec![0.6, 0.7, 0.8],
            frames_fps,
        }
    }
}

/// The consumer that gathers what the figures need while the solver runs: the eddies of
/// every frame, the frames at the figures' times, the probe series and the largest speed;
/// and renders the video frames as they come.
pub struct FigureCollector {
    spec: FigureSpec,
    /// From the run header: the run, and its eddy settings.
    run: Option<(Arc<RunHeader>, EddySettings)>,
    pub tracker: EddyTracker,
    kept: Vec<Frame>,
    series: Vec<Series>,
    pub max_speed: f64,
    /// Made before the run, so that a machine with no adapter fails at once.
    gpu: Gpu,
    renderer: Renderer,
    /// Video: seconds between frames, frames written.
    video: Option<(f64, usize)>,
}

impl FigureCollector {
    pub fn new(spec: FigureSpec) -> anyhow::Result<Self> {
        let gpu = Gpu::headless()?;
        let renderer = Renderer::new(&gpu, crate::render::OFFSCREEN_FORMAT);
        let video = match spec.frames_fps {
            Some(fps) => {
                std::fs::create_dir_all(spec.out.join("frames")).with_context(|| {
                    format!("cannot create {}", spec.out.join("frames").display())
                })?;
                Some((1.0 / fps, 0))
            }
            None => None,
        };
        Ok(Self {
            tracker: EddyTracker::new(Default::default()),
            run: None,
            spec,
            kept: Vec::new(),
            series: Vec::new(),
            max_speed: 0.0,
            gpu,
            renderer,
            video,
        })
    }

    fn header(&self) -> anyhow::Result<&RunHeader> {
        match &self.run {
            Some((h, _)) => Ok(h),
            None => anyhow::bail!("the figures got a frame before the run header"),
        }
    }

    fn tank(&self) -> [f64; 2] {
        self.run
            .as_ref()
            .map_or([0.0, 0.0], |(h, _)| [h.tank.x, h.tank.y])
    }

    fn wanted(&self, t: f64, dt_frame: f64) -> bool {
        self.spec
            .fig1_times
            .iter()
            .chain(&self.spec.fig2_times)
            .any(|&w| (t - w).abs() <= 0.5 * dt_frame + 1e-9)
    }

    /// How the figures and frames of this case are drawn, with vectors scaled to `reference_speed`.
    fn draw_options(&self, reference_speed: f64) -> DrawOptions {
        DrawOptions {
            reference_speed,
            d0: self.run.as_ref().map_or(0.0, |(h, _)| h.d0()),
            tank_width: self.tank()[0],
            ..Default::default()
        }
    }

    /// The probe series gathered so far.
    pub fn series(&self) -> &[Series] {
        &self.series
    }

    /// Writes fig1.png, fig2.png, fig4.png, fig4.csv and eddies.csv into the output folder.
    pub fn write_figures(&self) -> anyhow::Result<Vec<PathBuf>> {
        let out = &self.spec.out;
        let mut written = Vec::new();
        let (gpu, renderer) = (&self.gpu, &self.renderer);
        let named = self.tracker.named();
        let opts = self.draw_options(self.max_speed);
        let frame_interval = self.run.as_ref().map_or(0.0, |(h, _)| h.frame_interval);
        for (file, times, title) in [
            (
                "fig1.png",
                &self.spec.fig1_times,
                "Fig. 1: sediment, induced flow and water surface",
            ),
            (
                "fig2.png",
                &self.spec.fig2_times,
                "Fig. 2: sediment, induced flow and water surface",
            ),
        ] {
            let mut panels = Vec::new();
            for &t in times {
                // The frame nearest t, if one lies within half a frame interval of it.
                let near = |f: &&Frame| (f.time - t).abs() <= 0.5 * frame_interval + 1e-9;
                let Some(frame) = nearest_in_time(&self.kept, |f| f.time, t).filter(near) else {
                    continue;
                };
                let eddies = named
                    .iter()
                    .find(|n| n.time == frame.time)
                    .map(|n| n.eddies.clone())
                    .unwrap_or_default();
                panels.push((frame, eddies));
            }
            if panels.is_empty() {
                continue;
            }
            let scene = snapshot_figure(&panels, self.tank(), title, &opts);
            let path = out.join(file);
            renderer
                .render_to_image(gpu, &scene)?
                .save(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            written.push(path);
        }
        let path = out.join("fig4.csv");
        write_series_csv(&path, &self.series)?;
        written.push(path);
        let path = out.join("fig4.png");
        concentration_figure(
            &path,
            &self.series,
            "Fig. 4: sediment concentration near the bottom",
            1000,
            560,
        )?;
        written.push(path);
        let path = out.join("eddies.csv");
        write_eddies_csv(&path, &self.tracker)?;
        written.push(path);
        Ok(written)
    }
}

impl Consumer for FigureCollector {
    fn on_start(&mut self, header: &RunHeader) -> anyhow::Result<()> {
        let (eddies, _) = EddySettings::for_run(header);
        self.tracker = EddyTracker::new(eddies.tracking);
        self.run = Some((Arc::new(header.clone()), eddies));
        Ok(())
    }

    fn on_frame(&mut self, f: &Frame) -> anyhow::Result<()> {
        let (d0, frame_interval, upper) = {
            let h = self.header()?;
            (h.d0(), h.frame_interval, h.tank)
        };
        let eddies = match &self.run {
            Some((_, settings)) => settings.detect(f, upper),
            None => Vec::new(),
        };
        self.tracker.push(f.time, eddies);
        let grid = VelocityGrid::from_frame(f, 0.02, 2.1 * d0, DVec2::ZERO, upper);
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                if let Some(v) = grid.velocity(i, j) {
                    self.max_speed = self.max_speed.max(v.length());
                }
            }
        }
        if self.series.is_empty() {
            self.series = f
                .probes
                .iter()
                .map(|p| Series {
                    name: p.name.clone(),
                    points: Vec::new(),
                })
                .collect();
        }
        for (s, p) in self.series.iter_mut().zip(&f.probes) {
            s.points.push((f.time, p.concentration));
        }
        if self.wanted(f.time, frame_interval) {
            self.kept.push(f.clone());
        }
        if let Some((every, count)) = self.video
            && f.time >= count as f64 * every - 1e-9
        {
            let named = self.tracker.named();
            let eddies = named.last().map(|n| n.eddies.clone()).unwrap_or_default();
            let opts = self.draw_options(self.max_speed.max(1e-3));
            let scene = frame_scene(f, &eddies, self.tank(), &opts);
            let path = self
                .spec
                .out
                .join("frames")
                .join(format!("frame_{count:05}.png"));
            self.renderer
                .render_to_image(&self.gpu, &scene)?
                .save(&path)
                .with_context(|| format!("cannot write {}", path.display()))?;
            self.video = Some((every, count + 1));
        }
        Ok(())
    }

    /// The figures are drawn at the end, when the eddies have their final names.
    fn on_end(&mut self, _end: &RunEnd) -> anyhow::Result<()> {
        self.write_figures().map(|_| ())
    }
}
