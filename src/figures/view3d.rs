//! The 3-D view: a frame of a 3-D run seen through a perspective camera, the particles as
//! sprites shaded as spheres, drawn far to near. Two ways to look: the water's surface
//! (the top liquid particle of each d0 column, translucent, over the sediment and the
//! hold's walls), or a section (everything behind a plane z = const, the cut face in the
//! colour mode's colours, as the 2-D panels show a slice). The offscreen figures and the
//! window draw with the same [`draw_view3d`] into the same renderer's scenes.

use super::panel::{ColorMode, color_bar, color_range};
use crate::render::scene::{Anchor, BLACK, Rgba, Scene, viridis};
use crate::solver::Kind;
use crate::stream::Frame;
use glam::{DMat4, DVec3, DVec4};

/// An orbit camera about `target`: `yaw` turns about the vertical (0: looking along −z
/// from the front, z > breadth, so that x runs to the right and y up as in the 2-D
/// panels), `pitch` raises it (rad), `distance` from the target (m),
/// `fov_y` the vertical field of view (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target: DVec3,
    pub yaw: f64,
    pub pitch: f64,
    pub distance: f64,
    pub fov_y: f64,
}

/// The highest pitch the orbit allows, short of looking straight down (the up vector).
pub const MAX_PITCH: f64 = 1.5;

impl OrbitCamera {
    pub fn eye(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * DVec3::new(cp * sy, sp, cp * cy)
    }

    /// World to clip space for a viewport of aspect ratio `aspect` (width / height).
    pub fn view_projection(&self, aspect: f64) -> (DMat4, DMat4) {
        let view = DMat4::look_at_rh(self.eye(), self.target, DVec3::Y);
        let near = (0.02 * self.distance).max(1e-4);
        let projection = DMat4::perspective_rh(self.fov_y, aspect, near, 100.0 * self.distance);
        (view, projection)
    }

    /// The camera that shows a tank of inner size `tank` (width, height, breadth) from the
    /// front and a little to the left and above, drawn up to `top` (m), filling about 90 % of
    /// a viewport of aspect `aspect`.
    pub fn for_tank(tank: DVec3, top: f64, aspect: f64) -> Self {
        let mut cam = OrbitCamera {
            target: DVec3::new(0.5 * tank.x, 0.35 * top, 0.5 * tank.z),
            yaw: -0.45,
            pitch: 0.5,
            distance: 1.0,
            fov_y: 30f64.to_radians(),
        };
        cam.fit(tank, top, aspect);
        cam
    }

    /// Moves the camera along its line of sight until the tank's box fills about 90 % of
    /// the viewport in its tighter direction.
    pub fn fit(&mut self, tank: DVec3, top: f64, aspect: f64) {
        self.distance = 0.6 * tank.x.max(tank.z).max(top) / (0.5 * self.fov_y).tan();
        for _ in 0..4 {
            let Some([w, h]) = self.extent(tank, top, aspect) else {
                self.distance *= 1.5;
                continue;
            };
            // Clip space spans 2 across; the projected size scales as 1 / distance.
            self.distance *= (w / 1.8).max(h / 1.8);
        }
    }

    /// The projected box's size in clip units, or `None` with a corner behind the camera.
    fn extent(&self, tank: DVec3, top: f64, aspect: f64) -> Option<[f64; 2]> {
        let (v, p) = self.view_projection(aspect);
        let m = p * v;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for c in box_corners(tank, top) {
            let q = m * c.extend(1.0);
            if q.w <= 0.0 {
                return None;
            }
            for k in 0..2 {
                let v = q[k] / q.w;
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            }
        }
        Some([hi[0] - lo[0], hi[1] - lo[1]])
    }
}

fn box_corners(tank: DVec3, top: f64) -> [DVec3; 8] {
    std::array::from_fn(|k| {
        DVec3::new(
            if k & 1 == 0 { 0.0 } else { tank.x },
            if k & 2 == 0 { 0.0 } else { top },
            if k & 4 == 0 { 0.0 } else { tank.z },
        )
    })
}

/// What the 3-D view shows.
#[derive(Clone, Debug, PartialEq)]
pub struct View3dOptions {
    pub color: ColorMode,
    /// The section: only what lies at z ≤ this (m) is drawn, the cut face towards the
    /// camera in front; `None` shows the water's surface.
    pub section_z: Option<f64>,
    pub d0: f64,
    /// The tank's inner width, height and breadth (m).
    pub tank: DVec3,
    /// The speed at the top of the speed colour scale (m/s).
    pub reference_speed: f64,
}

/// Maps the world through a camera onto a pixel rectangle.
pub struct Projector {
    m: DMat4,
    origin: [f32; 2],
    size: [f32; 2],
    /// Pixels per metre at unit view depth.
    focal: f64,
}

impl Projector {
    pub fn new(camera: &OrbitCamera, origin: [f32; 2], size: [f32; 2]) -> Self {
        let aspect = (size[0] / size[1].max(1.0)) as f64;
        let (v, p) = camera.view_projection(aspect);
        Self {
            m: p * v,
            origin,
            size,
            focal: 0.5 * size[1] as f64 / (0.5 * camera.fov_y).tan(),
        }
    }

    /// The line of sight through pixel `px`: a point on it at the near plane and its unit
    /// direction away from the camera.
    pub fn ray(&self, px: [f32; 2]) -> (DVec3, DVec3) {
        let x = 2.0 * ((px[0] - self.origin[0]) / self.size[0]) as f64 - 1.0;
        let y = 1.0 - 2.0 * ((px[1] - self.origin[1]) / self.size[1]) as f64;
        let inverse = self.m.inverse();
        // glam's perspective_rh maps the near plane to depth 0, the far plane to 1.
        let near = inverse.project_point3(DVec3::new(x, y, 0.0));
        let far = inverse.project_point3(DVec3::new(x, y, 1.0));
        (near, (far - near).normalize())
    }

    /// A point's pixel and its depth along the line of sight (m); `None` behind the camera.
    pub fn project(&self, p: DVec3) -> Option<([f32; 2], f64)> {
        let q: DVec4 = self.m * p.extend(1.0);
        if q.w <= 1e-9 {
            return None;
        }
        let (x, y) = (q.x / q.w, q.y / q.w);
        Some((
            [
                self.origin[0] + (0.5 * (x + 1.0)) as f32 * self.size[0],
                self.origin[1] + (0.5 * (1.0 - y)) as f32 * self.size[1],
            ],
            q.w,
        ))
    }
}

const SEDIMENT: Rgba = [0.62, 0.38, 0.16, 1.0];
const SURFACE_WATER: Rgba = [0.45, 0.68, 1.0, 0.55];
const SECTION_WATER: Rgba = [0.62, 0.8, 1.0, 1.0];
const WALL: Rgba = [0.62, 0.62, 0.62, 1.0];
const BED: Rgba = [0.86, 0.84, 0.78, 1.0];
const EDGE: Rgba = [0.25, 0.25, 0.25, 0.8];

/// The particles the view shows: index and colour.
fn shown(frame: &Frame<DVec3>, opts: &View3dOptions, (lo, hi): (f64, f64)) -> Vec<(usize, Rgba)> {
    let d0 = opts.d0;
    let t = opts.tank;
    let inside =
        |p: DVec3| p.x > 0.0 && p.x < t.x && p.z > 0.0 && p.z < t.z && p.y > 0.0 && p.y.is_finite();
    let field = |i: usize| {
        let v = match opts.color {
            ColorMode::Speed => frame.vel[i].length(),
            ColorMode::Pressure => frame.pressure[i],
            _ => frame.concentration[i],
        };
        viridis(((v - lo) / (hi - lo)) as f32)
    };
    let colour = |i: usize, water: Rgba| match (frame.kind[i], opts.color) {
        (Kind::Wall, _) => WALL,
        (Kind::Solid, ColorMode::Phase) => {
            super::panel::sediment_colour(frame.grain_class_of(i), SEDIMENT)
        }
        (Kind::Liquid, ColorMode::Phase) => water,
        (Kind::Liquid, _) if water[3] < 1.0 => {
            let [r, g, b, _] = field(i);
            [r, g, b, water[3]]
        }
        _ => field(i),
    };
    let n = frame.pos.len();
    match opts.section_z {
        Some(z) => (0..n)
            .filter(|&i| frame.pos[i].z <= z && inside(frame.pos[i]))
            .map(|i| (i, colour(i, SECTION_WATER)))
            .collect(),
        None => {
            // The water's surface: the solver's free-surface particles and the top liquid
            // particle of each d0 column over the bed.
            let (nx, nz) = (
                (t.x / d0).ceil().max(1.0) as usize,
                (t.z / d0).ceil().max(1.0) as usize,
            );
            let mut top = vec![None::<usize>; nx * nz];
            for i in 0..n {
                let p = frame.pos[i];
                if frame.kind[i] != Kind::Liquid || !inside(p) {
                    continue;
                }
                let cell = |v: f64, m: usize| ((v / d0) as usize).min(m - 1);
                let k = cell(p.z, nz) * nx + cell(p.x, nx);
                if top[k].is_none_or(|j| frame.pos[j].y < p.y) {
                    top[k] = Some(i);
                }
            }
            (0..n)
                .filter(|&i| frame.kind[i] != Kind::Liquid && inside(frame.pos[i]))
                .map(|i| (i, colour(i, SURFACE_WATER)))
                .chain(
                    top.into_iter()
                        .flatten()
                        .map(|i| (i, colour(i, SURFACE_WATER))),
                )
                .collect()
        }
    }
}

/// Draws `frame` through `camera` into the pixel rectangle at `origin` of `size`: the bed,
/// the tank's edges, the particles the options show (far to near), the time, and a colour
/// bar for a field.
pub fn draw_view3d(
    scene: &mut Scene,
    origin: [f32; 2],
    size: [f32; 2],
    frame: &Frame<DVec3>,
    camera: &OrbitCamera,
    opts: &View3dOptions,
) {
    let proj = Projector::new(camera, origin, size);
    let t = opts.tank;
    let top = t.y.min(0.5);
    let corner = |x: f64, y: f64, z: f64| proj.project(DVec3::new(x, y, z)).map(|p| p.0);
    // The front of the box: the breadth, or the cut.
    let z1 = opts.section_z.unwrap_or(t.z).clamp(0.0, t.z);
    if let (Some(a), Some(b), Some(c), Some(d)) = (
        corner(0.0, 0.0, 0.0),
        corner(t.x, 0.0, 0.0),
        corner(t.x, 0.0, z1),
        corner(0.0, 0.0, z1),
    ) {
        scene.quad_under(a, b, c, d, BED);
    }
    // The tank's edges (from the cut, for a section).
    let edges = [
        ([0.0, 0.0, 0.0], [t.x, 0.0, 0.0]),
        ([0.0, 0.0, z1], [t.x, 0.0, z1]),
        ([0.0, top, z1], [t.x, top, z1]),
        ([0.0, top, 0.0], [t.x, top, 0.0]),
        ([0.0, 0.0, 0.0], [0.0, 0.0, z1]),
        ([t.x, 0.0, 0.0], [t.x, 0.0, z1]),
        ([0.0, top, 0.0], [0.0, top, z1]),
        ([t.x, top, 0.0], [t.x, top, z1]),
        ([0.0, 0.0, 0.0], [0.0, top, 0.0]),
        ([t.x, 0.0, 0.0], [t.x, top, 0.0]),
        ([0.0, 0.0, z1], [0.0, top, z1]),
        ([t.x, 0.0, z1], [t.x, top, z1]),
    ];
    for (a, b) in edges {
        let (Some(a), Some(b)) = (corner(a[0], a[1], a[2]), corner(b[0], b[1], b[2])) else {
            continue;
        };
        scene.line_under(a, b, 1.2, EDGE);
    }
    let range = color_range(frame, opts.color, opts.reference_speed);
    let mut sprites: Vec<([f32; 2], f64, Rgba)> = shown(frame, opts, range)
        .into_iter()
        .filter(|(i, _)| frame.pos[*i].y <= top)
        .filter_map(|(i, c)| proj.project(frame.pos[i]).map(|(px, depth)| (px, depth, c)))
        .collect();
    // Far to near; ties (none in practice) by position, so the order is deterministic.
    sprites.sort_by(|a, b| {
        b.1.total_cmp(&a.1)
            .then(a.0[0].total_cmp(&b.0[0]))
            .then(a.0[1].total_cmp(&b.0[1]))
    });
    let r_world = 0.5 * opts.d0;
    for (px, depth, c) in sprites {
        let r = ((r_world * proj.focal / depth) as f32).max(0.6);
        scene.sphere(px, r, c);
    }
    let label = match opts.section_z {
        Some(z) => format!(
            "t = {:.2} s, section at z = {:.0} cm",
            frame.time,
            z * 100.0
        ),
        None => format!("t = {:.2} s, the water's surface", frame.time),
    };
    scene.text(
        [origin[0] + 16.0, origin[1] + 28.0],
        22.0,
        BLACK,
        Anchor::Left,
        label,
    );
    if opts.color != ColorMode::Phase {
        color_bar(
            scene,
            [origin[0] + size[0] - 230.0, origin[1] + 16.0],
            200.0,
            range.0,
            range.1,
            opts.color.label(),
        );
    }
}

/// The 3-D views of several frames in a grid of `columns`, under a title.
pub fn view3d_figure(
    frames: &[&Frame<DVec3>],
    columns: usize,
    title: &str,
    opts: &View3dOptions,
) -> Scene {
    let columns = columns.clamp(1, frames.len().max(1));
    let rows = frames.len().div_ceil(columns).max(1);
    let (panel_w, panel_h) = (800.0f32, 440.0f32);
    let width = (panel_w * columns as f32) as u32;
    let height = (60.0 + panel_h * rows as f32) as u32;
    let mut scene = Scene::new(width, height, [0.97, 0.97, 0.97, 1.0]);
    // A long scenario name over a single panel: the title shrinks to fit the width.
    let fit = (width as f32 - 24.0) / crate::render::text_width(title, 26.0).max(1.0);
    scene.text(
        [width as f32 / 2.0, 38.0],
        26.0 * fit.min(1.0),
        BLACK,
        Anchor::Center,
        title,
    );
    let camera = OrbitCamera::for_tank(opts.tank, opts.tank.y.min(0.5), (panel_w / panel_h) as f64);
    for (k, frame) in frames.iter().enumerate() {
        let origin = [
            panel_w * (k % columns) as f32,
            60.0 + panel_h * (k / columns) as f32,
        ];
        draw_view3d(&mut scene, origin, [panel_w, panel_h], frame, &camera, opts);
    }
    scene
}

/// The paper's snapshot times the 3-D views are drawn at (s): from the load's fall to the
/// surge at the walls.
pub const VIEW3D_TIMES: [f64; 4] = [0.2, 0.4, 0.6, 0.8];

/// The consumer of a 3-D run that draws its perspective views: `view3d.png` (the water's
/// surface) and `view3d_section.png` (the section at mid-breadth) at [`VIEW3D_TIMES`] (those
/// the run reaches; the last frame if it reaches none), and with `frames_fps` a surface
/// view every 1/fps s of simulated time into `frames/view3d_NNNNN.png`.
pub struct View3dFigures {
    out: std::path::PathBuf,
    header: Option<std::sync::Arc<crate::stream::RunHeader<DVec3>>>,
    kept: Vec<Frame<DVec3>>,
    last: Option<Frame<DVec3>>,
    max_speed: f64,
    gpu: crate::render::Gpu,
    renderer: crate::render::Renderer,
    video: Option<(f64, usize)>,
}

impl View3dFigures {
    /// Made before the run, so that a machine with no adapter fails at once.
    pub fn new(out: &std::path::Path, frames_fps: Option<f64>) -> anyhow::Result<Self> {
        use anyhow::Context;
        let gpu = crate::render::Gpu::headless()?;
        let renderer = crate::render::Renderer::new(&gpu, crate::render::OFFSCREEN_FORMAT);
        let video = match frames_fps {
            Some(fps) => {
                let dir = out.join("frames");
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                Some((1.0 / fps, 0))
            }
            None => None,
        };
        Ok(Self {
            out: out.to_path_buf(),
            header: None,
            kept: Vec::new(),
            last: None,
            max_speed: 0.0,
            gpu,
            renderer,
            video,
        })
    }

    fn options(&self, section_z: Option<f64>) -> View3dOptions {
        let h = self.header.as_deref();
        View3dOptions {
            color: ColorMode::Phase,
            section_z,
            d0: h.map_or(0.01, |h| h.d0()),
            tank: h.map_or(DVec3::ONE, |h| h.tank),
            reference_speed: self.max_speed.max(1e-3),
        }
    }

    fn save(&self, scene: &Scene, path: &std::path::Path) -> anyhow::Result<()> {
        use anyhow::Context;
        self.renderer
            .render_to_image(&self.gpu, scene)?
            .save(path)
            .with_context(|| format!("cannot write {}", path.display()))
    }
}

impl crate::stream::Consumer<DVec3> for View3dFigures {
    fn on_start(&mut self, header: &crate::stream::RunHeader<DVec3>) -> anyhow::Result<()> {
        self.header = Some(std::sync::Arc::new(header.clone()));
        Ok(())
    }

    fn on_frame(&mut self, f: &Frame<DVec3>) -> anyhow::Result<()> {
        let interval = self.header.as_ref().map_or(0.0, |h| h.frame_interval);
        for (i, v) in f.vel.iter().enumerate() {
            if f.kind[i].is_fluid() {
                self.max_speed = self.max_speed.max(v.length());
            }
        }
        if VIEW3D_TIMES
            .iter()
            .any(|&t| (f.time - t).abs() <= 0.5 * interval + 1e-9)
        {
            self.kept.push(f.clone());
        }
        if let Some((every, count)) = self.video
            && f.time >= count as f64 * every - 1e-9
        {
            let opts = self.options(None);
            let scene = view3d_figure(
                &[f],
                1,
                &self
                    .header
                    .as_ref()
                    .map_or(String::new(), |h| h.scenario.clone()),
                &opts,
            );
            let path = self
                .out
                .join("frames")
                .join(format!("view3d_{count:05}.png"));
            self.save(&scene, &path)?;
            self.video = Some((every, count + 1));
        }
        self.last = Some(f.clone());
        Ok(())
    }

    fn on_end(&mut self, _end: &crate::stream::RunEnd<DVec3>) -> anyhow::Result<()> {
        let mut frames: Vec<&Frame<DVec3>> = self.kept.iter().collect();
        if frames.is_empty() {
            frames.extend(self.last.as_ref());
        }
        if frames.is_empty() {
            return Ok(());
        }
        let breadth = self.header.as_ref().map_or(0.0, |h| h.tank.z);
        let name = self
            .header
            .as_ref()
            .map_or(String::new(), |h| h.scenario.clone());
        for (file, section, title) in [
            (
                "view3d.png",
                None,
                format!("{name}: the water's surface and the sediment"),
            ),
            (
                "view3d_section.png",
                Some(0.5 * breadth),
                format!("{name}: the section at mid-breadth"),
            ),
        ] {
            let scene = view3d_figure(&frames, 2, &title, &self.options(section));
            self.save(&scene, &self.out.join(file))?;
        }
        Ok(())
    }
}
