//! One panel of particles drawn as a renderer scene: the phases or a field in colour, the
//! velocity vectors, the water surface and the named eddies. The paper's figures and the
//! live window draw with the same [`draw_panel`].

use crate::analysis::{Eddy, VelocityGrid};
use crate::render::scene::{Anchor, BLACK, Rgba, Scene, WHITE, viridis};
use crate::solver::Kind;
use crate::stream::Frame;
use glam::DVec2;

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
    /// The mode's name (the window's radio buttons).
    pub fn name(self) -> &'static str {
        match self {
            ColorMode::Phase => "phase",
            ColorMode::Speed => "speed",
            ColorMode::Pressure => "pressure",
            ColorMode::Concentration => "concentration",
        }
    }
    /// The name with the unit (colour bars).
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

/// The solids of grain class k ≥ 1 ([`sediment_mps_core::stream::Frame::grain_class`]),
/// apart from the main grains' brown: ochre, dark umber, clay red, olive, in turn.
const CLASS_COLOURS: [Rgba; 4] = [
    [0.88, 0.66, 0.24, 1.0],
    [0.30, 0.18, 0.08, 1.0],
    [0.72, 0.36, 0.30, 1.0],
    [0.50, 0.52, 0.22, 1.0],
];

/// The colour of a solid particle of grain class `class` in the phase mode, `main` for
/// the main grains.
pub fn sediment_colour(class: u8, main: Rgba) -> Rgba {
    match class {
        0 => main,
        k => CLASS_COLOURS[(k as usize - 1) % CLASS_COLOURS.len()],
    }
}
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

/// Value range of a colour mode over the fluid particles of a frame (2-D or 3-D), the speed
/// scale's top at `reference_speed`.
pub(crate) fn color_range<V: crate::space::Vector>(
    frame: &Frame<V>,
    mode: ColorMode,
    reference_speed: f64,
) -> (f64, f64) {
    match mode {
        ColorMode::Phase => (0.0, 1.0),
        ColorMode::Speed => (0.0, reference_speed.max(1e-6)),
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
    let (lo, hi) = color_range(frame, opts.color, opts.reference_speed);
    draw_particles(scene, view, frame, opts, (lo, hi));
    let reference = round_speed(opts.reference_speed);
    // Arrow length: the reference speed spans two grid spacings.
    let px_per_speed = 2.0 * opts.vector_spacing as f32 * view.scale / reference as f32;
    if opts.vectors {
        draw_vectors(scene, view, frame, opts, px_per_speed);
    }
    draw_surface_and_eddies(scene, view, frame, eddies, opts);
    draw_time_and_scales(scene, view, frame, opts, reference, px_per_speed);
    draw_axes(scene, view);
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

/// The particles as discs in the phase's colour or the chosen field's, sediment on top.
fn draw_particles(
    scene: &mut Scene,
    view: &PanelView,
    frame: &Frame,
    opts: &DrawOptions,
    (lo, hi): (f64, f64),
) {
    let r = (0.5 * opts.d0) as f32 * view.scale;
    for (i, p) in frame.pos.iter().enumerate() {
        if !view.contains(*p) {
            continue;
        }
        let kind = frame.kind[i];
        let color = match (kind, opts.color) {
            (Kind::Wall, _) => WALL,
            (Kind::Liquid, ColorMode::Phase) if !opts.water_particles => continue,
            (Kind::Liquid, ColorMode::Phase) => WATER,
            (Kind::Solid, ColorMode::Phase) => sediment_colour(frame.grain_class_of(i), SEDIMENT),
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
}

/// The velocity on a grid, as arrows (the paper hides those below 5 % of the largest speed).
fn draw_vectors(
    scene: &mut Scene,
    view: &PanelView,
    frame: &Frame,
    opts: &DrawOptions,
    px_per_speed: f32,
) {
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

fn draw_surface_and_eddies(
    scene: &mut Scene,
    view: &PanelView,
    frame: &Frame,
    eddies: &[(&str, &Eddy)],
    opts: &DrawOptions,
) {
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
}

fn draw_time_and_scales(
    scene: &mut Scene,
    view: &PanelView,
    frame: &Frame,
    opts: &DrawOptions,
    reference: f64,
    px_per_speed: f32,
) {
    let [w, _] = view.size_px();
    let o = view.origin;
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
}

/// The axes with ticks every 10 cm, labelled in cm.
fn draw_axes(scene: &mut Scene, view: &PanelView) {
    let [w, h] = view.size_px();
    let o = view.origin;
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

pub(crate) fn color_bar(
    scene: &mut Scene,
    at: [f32; 2],
    width: f32,
    lo: f64,
    hi: f64,
    label: &str,
) {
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
