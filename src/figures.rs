//! The paper's figures from solver frames: snapshot panels (Figs. 1–2) built as renderer
//! scenes, the concentration series (Fig. 4), the eddies, and video frames. The collector
//! is a consumer of the solver stream like every other output.

use crate::analysis::{
    Eddy, EddyParams, EddyTracker, TrackerParams, VelocityGrid, detect_eddies, write_eddies_csv,
};
use crate::plot::{Series, concentration_figure, write_series_csv};
use crate::render::scene::{Anchor, BLACK, Rgba, Scene, WHITE, viridis};
use crate::render::{Gpu, Renderer};
use crate::solver::Kind;
use crate::stream::{Consumer, Frame, RunEnd};
use anyhow::Context;
use glam::DVec2;
use std::path::PathBuf;

/// What colours the particles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorMode {
    /// Sediment brown, water light blue.
    #[default]
    Phase,
    Speed,
    Pressure,
    Concentration,
}

impl ColorMode {
    pub const ALL: [ColorMode; 4] = [
        ColorMode::Phase,
        ColorMode::Speed,
        ColorMode::Pressure,
        ColorMode::Concentration,
    ];
    pub fn label(self) -> &'static str {
        match self {
            ColorMode::Phase => "phase",
            ColorMode::Speed => "speed (m/s)",
            ColorMode::Pressure => "pressure (Pa)",
            ColorMode::Concentration => "concentration (–)",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct DrawOptions {
    pub color: ColorMode,
    pub water_particles: bool,
    pub vectors: bool,
    pub surface: bool,
    pub eddies: bool,
    /// Vectors slower than this fraction of `reference_speed` are hidden (the paper: 5 %
    /// of the largest speed over all times).
    pub hide_below: f64,
    /// The largest speed over all times (m/s): sets the hiding threshold and the arrow scale.
    pub reference_speed: f64,
    /// Spacing of the vector grid (m).
    pub vector_spacing: f64,
    pub d0: f64,
    /// Inner width of the tank (m): the water surface is drawn up to it.
    pub tank_width: f64,
}

impl Default for DrawOptions {
    fn default() -> Self {
        Self {
            color: ColorMode::Phase,
            water_particles: true,
            vectors: true,
            surface: true,
            eddies: true,
            hide_below: 0.05,
            reference_speed: 1.0,
            vector_spacing: 0.02,
            d0: 0.01,
            tank_width: f64::INFINITY,
        }
    }
}

/// Maps a world rectangle (m) onto a pixel rectangle, y up in the world and down on screen.
#[derive(Clone, Copy, Debug)]
pub struct PanelView {
    pub world_min: DVec2,
    pub world_max: DVec2,
    /// Top-left pixel of the world rectangle.
    pub origin: [f32; 2],
    /// Pixels per metre.
    pub scale: f32,
}

impl PanelView {
    pub fn px(&self, p: DVec2) -> [f32; 2] {
        [
            self.origin[0] + ((p.x - self.world_min.x) as f32) * self.scale,
            self.origin[1] + ((self.world_max.y - p.y) as f32) * self.scale,
        ]
    }
    pub fn size_px(&self) -> [f32; 2] {
        let d = self.world_max - self.world_min;
        [d.x as f32 * self.scale, d.y as f32 * self.scale]
    }
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.world_min.x
            && p.x <= self.world_max.x
            && p.y >= self.world_min.y
            && p.y <= self.world_max.y
    }
}

const SEDIMENT: Rgba = [0.55, 0.33, 0.14, 1.0];
const WATER: Rgba = [0.55, 0.75, 1.0, 0.55];
const WALL: Rgba = [0.55, 0.55, 0.55, 1.0];
const SURFACE: Rgba = [0.0, 0.25, 0.75, 1.0];
const VECTOR: Rgba = [0.05, 0.05, 0.05, 0.9];
const EDDY: Rgba = [0.85, 0.05, 0.05, 1.0];

/// The water surface: for each d0-wide column the top of the highest fluid particle, with
/// a 3-point median to drop single spray particles.
pub fn water_surface(frame: &Frame, d0: f64, x_max: f64) -> Vec<DVec2> {
    let bins = (x_max / d0).ceil() as usize;
    let mut top = vec![f64::NAN; bins];
    for (i, p) in frame.pos.iter().enumerate() {
        if frame.kind[i].is_fluid() && p.x >= 0.0 && p.x < x_max {
            let b = ((p.x / d0) as usize).min(bins - 1);
            if top[b].is_nan() || p.y > top[b] {
                top[b] = p.y;
            }
        }
    }
    let mut out = Vec::new();
    for b in 0..bins {
        let mut w: Vec<f64> = [b.wrapping_sub(1), b, b + 1]
            .iter()
            .filter_map(|&k| top.get(k).copied())
            .filter(|v| !v.is_nan())
            .collect();
        if top[b].is_nan() || w.is_empty() {
            continue;
        }
        w.sort_by(f64::total_cmp);
        out.push(DVec2::new((b as f64 + 0.5) * d0, w[w.len() / 2] + 0.5 * d0));
    }
    out
}

/// A round speed near half of `v` for the reference arrow.
fn round_speed(v: f64) -> f64 {
    let target = (0.5 * v).max(1e-3);
    let p = 10f64.powf(target.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .filter(|s| *s <= target * 1.5)
        .fold(p, f64::max)
}

/// Value range of a colour mode over the fluid particles of a frame.
fn color_range(frame: &Frame, mode: ColorMode, opts: &DrawOptions) -> (f64, f64) {
    match mode {
        ColorMode::Phase => (0.0, 1.0),
        ColorMode::Speed => (0.0, opts.reference_speed.max(1e-6)),
        ColorMode::Concentration => (0.0, 1.0),
        ColorMode::Pressure => {
            let pmax = (0..frame.pos.len())
                .filter(|&i| frame.kind[i].is_fluid())
                .map(|i| frame.pressure[i])
                .fold(0.0, f64::max);
            (0.0, pmax.max(1.0))
        }
    }
}

/// Draws one frame into `view`: walls, particles, vectors, surface, eddy labels, time,
/// scale bar, reference arrow and axis ticks in cm.
pub fn draw_panel(
    scene: &mut Scene,
    view: &PanelView,
    frame: &Frame,
    eddies: &[(&str, &Eddy)],
    opts: &DrawOptions,
) {
    let [w, h] = view.size_px();
    let o = view.origin;
    scene.rect_under(o, [o[0] + w, o[1] + h], WHITE);
    let r = (0.5 * opts.d0) as f32 * view.scale;
    let (lo, hi) = color_range(frame, opts.color, opts);
    for (i, p) in frame.pos.iter().enumerate() {
        if !view.contains(*p) {
            continue;
        }
        let kind = frame.kind[i];
        let color = match (kind, opts.color) {
            (Kind::Wall, _) => WALL,
            (Kind::Liquid, ColorMode::Phase) if !opts.water_particles => continue,
            (Kind::Liquid, ColorMode::Phase) => WATER,
            (Kind::Solid, ColorMode::Phase) => SEDIMENT,
            (_, mode) => {
                let v = match mode {
                    ColorMode::Speed => frame.vel[i].length(),
                    ColorMode::Pressure => frame.pressure[i],
                    _ => frame.concentration[i],
                };
                viridis(((v - lo) / (hi - lo)) as f32)
            }
        };
        scene.disc(view.px(*p), r, color);
    }
    // Sediment over water, so that a dense water layer does not hide it.
    if opts.color == ColorMode::Phase {
        let solid: Vec<_> = scene
            .discs
            .iter()
            .filter(|d| d.color == SEDIMENT)
            .copied()
            .collect();
        scene.discs.retain(|d| d.color != SEDIMENT);
        scene.discs.extend(solid);
    }
    let reference = round_speed(opts.reference_speed);
    // Arrow length: the reference speed spans two grid spacings.
    let px_per_speed = 2.0 * opts.vector_spacing as f32 * view.scale / reference as f32;
    if opts.vectors {
        let grid = VelocityGrid::from_frame(
            frame,
            opts.vector_spacing,
            2.1 * opts.d0,
            view.world_min.max(DVec2::ZERO),
            view.world_max,
        );
        let threshold = opts.hide_below * opts.reference_speed;
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                if let Some(v) = grid.velocity(i, j) {
                    let x = grid.node_position(i, j);
                    if v.length() < threshold || !view.contains(x) {
                        continue;
                    }
                    let a = view.px(x);
                    let b = [
                        a[0] + v.x as f32 * px_per_speed,
                        a[1] - v.y as f32 * px_per_speed,
                    ];
                    scene.arrow(a, b, 1.2, 5.0, VECTOR);
                }
            }
        }
    }
    if opts.surface {
        let line: Vec<[f32; 2]> =
            water_surface(frame, opts.d0, view.world_max.x.min(opts.tank_width))
                .into_iter()
                .filter(|p| view.contains(*p))
                .map(|p| view.px(p))
                .collect();
        scene.polyline(&line, 2.0, SURFACE);
    }
    if opts.eddies {
        for (name, e) in eddies {
            let c = view.px(e.centre);
            let rad = (e.radius as f32 * view.scale).max(6.0);
            ring(scene, c, rad, 2.0, EDDY);
            scene.text(
                [c[0], c[1] - rad - 6.0],
                30.0,
                EDDY,
                Anchor::Center,
                name.replace('\'', "′"),
            );
        }
    }
    // Time (above the panel, clear of the walls), scale bar (10 cm), reference arrow.
    scene.text(
        [o[0], o[1] - 10.0],
        24.0,
        BLACK,
        Anchor::Left,
        format!("t = {:.2} s", frame.time),
    );
    let bar = 0.10 * view.scale;
    let (bx, by) = (o[0] + w - bar - 20.0, o[1] + 26.0);
    scene.line([bx, by], [bx + bar, by], 3.0, BLACK);
    scene.text(
        [bx + 0.5 * bar, by - 8.0],
        16.0,
        BLACK,
        Anchor::Center,
        "10 cm",
    );
    if opts.vectors {
        let len = reference as f32 * px_per_speed;
        let (ax, ay) = (bx - len - 60.0, by);
        scene.arrow([ax, ay], [ax + len, ay], 1.5, 6.0, VECTOR);
        scene.text(
            [ax + 0.5 * len, ay - 8.0],
            16.0,
            BLACK,
            Anchor::Center,
            format!("{reference} m/s"),
        );
    }
    // Axes in cm.
    scene.line([o[0], o[1] + h], [o[0] + w, o[1] + h], 1.0, BLACK);
    scene.line([o[0], o[1]], [o[0], o[1] + h], 1.0, BLACK);
    let cm = |v: f64| (v * 100.0).round() as i64;
    let mut x = (view.world_min.x * 10.0).ceil() / 10.0;
    while x <= view.world_max.x + 1e-9 {
        let p = view.px(DVec2::new(x, view.world_min.y));
        scene.line(p, [p[0], p[1] + 6.0], 1.0, BLACK);
        scene.text(
            [p[0], p[1] + 22.0],
            14.0,
            BLACK,
            Anchor::Center,
            format!("{}", cm(x)),
        );
        x += 0.1;
    }
    let mut y = (view.world_min.y * 10.0).ceil() / 10.0;
    while y <= view.world_max.y + 1e-9 {
        let p = view.px(DVec2::new(view.world_min.x, y));
        scene.line([p[0] - 6.0, p[1]], p, 1.0, BLACK);
        scene.text(
            [p[0] - 9.0, p[1] + 5.0],
            14.0,
            BLACK,
            Anchor::Right,
            format!("{}", cm(y)),
        );
        y += 0.1;
    }
    if opts.color != ColorMode::Phase {
        color_bar(
            scene,
            [o[0] + w - 230.0, o[1] + 48.0],
            200.0,
            lo,
            hi,
            opts.color.label(),
        );
    }
}

fn ring(scene: &mut Scene, c: [f32; 2], r: f32, width: f32, color: Rgba) {
    let n = 32;
    let pts: Vec<[f32; 2]> = (0..=n)
        .map(|k| {
            let a = k as f32 / n as f32 * std::f32::consts::TAU;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect();
    scene.polyline(&pts, width, color);
}

fn color_bar(scene: &mut Scene, at: [f32; 2], width: f32, lo: f64, hi: f64, label: &str) {
    let steps = 50;
    for k in 0..steps {
        let x0 = at[0] + width * k as f32 / steps as f32;
        let x1 = at[0] + width * (k + 1) as f32 / steps as f32;
        scene.rect(
            [x0, at[1]],
            [x1, at[1] + 12.0],
            viridis((k as f32 + 0.5) / steps as f32),
        );
    }
    scene.text(
        [at[0], at[1] + 30.0],
        14.0,
        BLACK,
        Anchor::Left,
        format!("{lo:.3}"),
    );
    scene.text(
        [at[0] + width, at[1] + 30.0],
        14.0,
        BLACK,
        Anchor::Right,
        format!("{hi:.3}"),
    );
    scene.text(
        [at[0] + 0.5 * width, at[1] + 30.0],
        14.0,
        BLACK,
        Anchor::Center,
        label,
    );
}

/// The world rectangle of the paper's panels: the tank with its walls, up to `top`.
fn tank_view(width_m: f64, top: f64, px_width: u32, origin: [f32; 2]) -> PanelView {
    let world_min = DVec2::new(-0.04, -0.04);
    let world_max = DVec2::new(width_m + 0.04, top);
    let scale = (px_width as f32 - origin[0] - 20.0) / (world_max.x - world_min.x) as f32;
    PanelView {
        world_min,
        world_max,
        origin,
        scale,
    }
}

/// The top of the drawn world: the tank's walls, but no more than 0.5 m (the paper's tank
/// is 0.6 m high to hold the hopper; what happens happens below 0.5 m).
fn view_top(tank_height: f64) -> f64 {
    tank_height.min(0.5)
}

/// A snapshot figure: one panel per frame, stacked.
pub fn snapshot_figure(
    panels: &[(&Frame, Vec<(&str, &Eddy)>)],
    tank: [f64; 2],
    title: &str,
    opts: &DrawOptions,
) -> Scene {
    let width = 1600u32;
    let (tank_width, top) = (tank[0], view_top(tank[1]));
    let probe = tank_view(tank_width, top, width, [70.0, 0.0]);
    let panel_h = probe.size_px()[1] + 50.0;
    let height = (60.0 + panel_h * panels.len() as f32) as u32;
    let mut scene = Scene::new(width, height + 40, [0.96, 0.96, 0.96, 1.0]);
    scene.text(
        [width as f32 / 2.0, 36.0],
        26.0,
        BLACK,
        Anchor::Center,
        title,
    );
    for (k, (frame, eddies)) in panels.iter().enumerate() {
        let view = tank_view(tank_width, top, width, [70.0, 100.0 + k as f32 * panel_h]);
        draw_panel(&mut scene, &view, frame, eddies, opts);
    }
    scene.text(
        [width as f32 / 2.0, height as f32 + 30.0],
        16.0,
        BLACK,
        Anchor::Center,
        "x (cm)",
    );
    scene
}

/// One video frame.
pub fn frame_scene(
    frame: &Frame,
    eddies: &[(&str, &Eddy)],
    tank: [f64; 2],
    opts: &DrawOptions,
) -> Scene {
    let width = 1280u32;
    let view = tank_view(tank[0], view_top(tank[1]), width, [60.0, 40.0]);
    let height = (view.size_px()[1] + 80.0) as u32;
    let mut scene = Scene::new(width, height, [0.96, 0.96, 0.96, 1.0]);
    draw_panel(&mut scene, &view, frame, eddies, opts);
    scene
}

/// The grid and thresholds of eddy detection on solver frames. The MPS velocity carries
/// particle-scale noise; the paper's eddies are 5–10 cm across. So the velocity is
/// averaged over 4 d0 (about 50 particles) onto a 2 d0 grid, and an eddy needs at least
/// 6 cells (an equivalent radius of 2.8 d0). Chosen once for that scale, not per result.
#[derive(Clone, Debug)]
pub struct EddySettings {
    /// Grid spacing (m): d0.
    pub spacing: f64,
    pub re: f64,
    pub detection: EddyParams,
    pub tracking: TrackerParams,
}

impl EddySettings {
    pub fn for_d0(d0: f64, axis: f64) -> Self {
        Self {
            spacing: 2.0 * d0,
            re: 4.0 * d0,
            detection: EddyParams {
                min_cells: 6,
                ..EddyParams::default()
            },
            tracking: TrackerParams {
                x_axis: axis,
                ..TrackerParams::default()
            },
        }
    }
    /// The settings for a scenario's tank (its centre line is the pairs' axis), with the
    /// upper corner of the region searched.
    pub fn for_scenario(scenario: &crate::scenario::Scenario) -> (Self, DVec2) {
        let tank = &scenario.tank;
        (
            Self::for_d0(scenario.physics.d0, 0.5 * tank.width),
            DVec2::new(tank.width, tank.height),
        )
    }

    pub fn detect(&self, frame: &Frame, upper: DVec2) -> Vec<Eddy> {
        let grid = VelocityGrid::from_frame(frame, self.spacing, self.re, DVec2::ZERO, upper);
        detect_eddies(&grid, &self.detection)
    }
}

/// What `figures` makes and where.
pub struct FigureSpec {
    pub out: PathBuf,
    pub fig1_times: Vec<f64>,
    pub fig2_times: Vec<f64>,
    /// Video frames every 1/fps s of simulated time, if set.
    pub frames_fps: Option<f64>,
    pub tank_width: f64,
    pub tank_height: f64,
    pub d0: f64,
    pub axis: f64,
    /// Simulated time between the stream's frames (s).
    pub frame_interval: f64,
}

impl FigureSpec {
    /// The paper's figures (Figs. 1, 2 at its times, Fig. 4) of `scenario` into `out`.
    pub fn paper(
        scenario: &crate::scenario::Scenario,
        out: PathBuf,
        frames_fps: Option<f64>,
        frame_interval: f64,
    ) -> Self {
        FigureSpec {
            out,
            fig1_times: vec![0.2, 0.3, 0.4, 0.5],
            fig2_times: vec![0.6, 0.7, 0.8],
            frames_fps,
            tank_width: scenario.tank.width,
            tank_height: scenario.tank.height,
            d0: scenario.physics.d0,
            axis: 0.5 * scenario.tank.width,
            frame_interval,
        }
    }
}

/// The figures of a finished run, from its output folder (`run --particles`): its frames
/// go through the same collector as a live run's. Returns the files written.
pub fn from_finished_run(
    dir: &std::path::Path,
    out: PathBuf,
    frames_fps: Option<f64>,
    progress: bool,
) -> anyhow::Result<Vec<PathBuf>> {
    let run = crate::replay::FinishedRun::open(dir)?;
    crate::output::prepare_output_dir(&out)?;
    let spec = FigureSpec::paper(&run.scenario, out, frames_fps, run.scenario.output.interval);
    let mut collector = FigureCollector::new(spec)?;
    let n = run.frames.len();
    for k in 0..n {
        collector.on_frame(&run.frame(k)?)?;
        if progress && (k + 1) % (n / 10).max(1) == 0 {
            eprintln!("read {} of {n} frames", k + 1);
        }
    }
    collector.write_figures()
}

/// The consumer that gathers what the figures need while the solver runs: the eddies of
/// every frame, the frames at the figures' times, the probe series and the largest speed;
/// and renders the video frames as they come.
pub struct FigureCollector {
    spec: FigureSpec,
    eddies: EddySettings,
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
        let eddies = EddySettings::for_d0(spec.d0, spec.axis);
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
            tracker: EddyTracker::new(eddies.tracking),
            eddies,
            spec,
            kept: Vec::new(),
            series: Vec::new(),
            max_speed: 0.0,
            gpu,
            renderer,
            video,
        })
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
            d0: self.spec.d0,
            tank_width: self.spec.tank_width,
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
                let near = |f: &&Frame| (f.time - t).abs() <= 0.5 * self.spec.frame_interval + 1e-9;
                let Some(frame) = self
                    .kept
                    .iter()
                    .filter(near)
                    .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
                else {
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
            let scene = snapshot_figure(
                &panels,
                [self.spec.tank_width, self.spec.tank_height],
                title,
                &opts,
            );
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
    fn on_frame(&mut self, f: &Frame) -> anyhow::Result<()> {
        let upper = DVec2::new(self.spec.tank_width, self.spec.tank_height);
        let eddies = self.eddies.detect(f, upper);
        self.tracker.push(f.time, eddies);
        let grid = VelocityGrid::from_frame(f, 0.02, 2.1 * self.spec.d0, DVec2::ZERO, upper);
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
        if self.wanted(f.time, self.spec.frame_interval) {
            self.kept.push(f.clone());
        }
        if let Some((every, count)) = self.video
            && f.time >= count as f64 * every - 1e-9
        {
            let named = self.tracker.named();
            let eddies = named.last().map(|n| n.eddies.clone()).unwrap_or_default();
            let opts = self.draw_options(self.max_speed.max(1e-3));
            let scene = frame_scene(
                f,
                &eddies,
                [self.spec.tank_width, self.spec.tank_height],
                &opts,
            );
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
