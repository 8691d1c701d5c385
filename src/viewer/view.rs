//! What the window does differently in two and three dimensions, in one trait: the camera
//! and how the pointer moves it, what the side panel's *View* section sets, where a click
//! puts a probe, how a frame is painted, and which eddies a run has. The
//! window ([`super::ViewerApp`]), its feed, history, plots, recording and restart are
//! written once over `V: View`.

use super::session::ViewFrame;
use crate::analysis::{Eddy, EddySettings};
use crate::dimension::Dimension;
use crate::figures::view3d::{MAX_PITCH, OrbitCamera, Projector, View3dOptions, draw_view3d};
use crate::figures::{ColorMode, DrawOptions, PanelView, draw_panel};
use crate::render::scene::Scene;
use crate::scenario::{Probe, Scenario};
use crate::stream::{Frame, RunHeader};
use eframe::egui;
use glam::{DVec2, DVec3};

/// A dimension the window shows: [`DVec2`] (a panel to pan and zoom) or [`DVec3`] (an
/// orbit camera and a section plane).
pub trait View: Dimension {
    /// Where the view looks from.
    type Camera: Copy + PartialEq + std::fmt::Debug;
    /// What the side panel's *View* section sets: colours, layers, a section.
    type Look: Clone + PartialEq;
    /// "2-D" or "3-D", in the top bar.
    const NAME: &'static str;

    /// The look a scenario opens with.
    fn look(scenario: &Scenario) -> Self::Look;
    /// The look kept over a restart, fitted to the new scenario's particles and tank.
    fn refit(look: &mut Self::Look, scenario: &Scenario);
    /// The side panel's *View* section.
    fn look_controls(ui: &mut egui::Ui, look: &mut Self::Look, scenario: &Scenario);

    /// The camera that shows the whole tank in a view of `size` physical pixels.
    fn fit(scenario: &Scenario, size: [f32; 2]) -> Self::Camera;
    /// A drag of `drag` pixels and a zoom by `zoom` (> 1 nearer) about pixel `pointer`.
    fn navigate(
        camera: &mut Self::Camera,
        drag: [f32; 2],
        zoom: f64,
        pointer: [f32; 2],
        size: [f32; 2],
    );
    /// The probe a click at pixel `px` adds: the point under it, or why there is none.
    fn probe_at(
        camera: &Self::Camera,
        look: &Self::Look,
        scenario: &Scenario,
        px: [f32; 2],
        size: [f32; 2],
    ) -> Result<Probe, String>;
    /// The particle view of one frame.
    fn paint(scene: &mut Scene, view: &Painting<'_, Self>);

    /// The eddy search of a run's frames, where the dimension has one.
    fn eddy_search(header: &RunHeader<Self>) -> Option<(EddySettings, DVec2)>;
    fn find_eddies(settings: &EddySettings, upper: DVec2, frame: &Frame<Self>) -> Vec<Eddy>;
}

/// What a paint of the view draws, and how.
pub struct Painting<'a, V: View> {
    pub shown: &'a ViewFrame<V>,
    /// The named eddies' names (A, A′, B, B′, or empty), in the order of `shown.eddies`.
    pub names: &'a [String],
    pub look: &'a V::Look,
    pub camera: &'a V::Camera,
    /// The view's size in physical pixels.
    pub size: [f32; 2],
    /// The speed at the top of the speed scale and the vectors' (m/s).
    pub reference_speed: f64,
    pub scenario: &'a Scenario,
    /// The run's probes, with their z.
    pub probes: &'a [Probe],
}

/// Where the 2-D view looks: the world point at the centre of the panel and the zoom.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub centre: DVec2,
    /// Physical pixels per metre.
    pub scale: f64,
}

/// Pixel margins of the panel inside the view, room for the time and the axes' ticks.
const MARGIN: [f32; 4] = [56.0, 44.0, 14.0, 34.0]; // left, top, right, bottom

impl Camera {
    /// The whole tank in a view of `size` physical pixels.
    pub fn fit(scenario: &Scenario, size: [f32; 2]) -> Camera {
        let (w, h) = (
            scenario.tank.width + 0.1,
            scenario.tank.height.min(0.5) + 0.06,
        );
        let avail = [
            (size[0] - MARGIN[0] - MARGIN[2]).max(10.0),
            (size[1] - MARGIN[1] - MARGIN[3]).max(10.0),
        ];
        Camera {
            centre: DVec2::new(0.5 * scenario.tank.width, 0.5 * h - 0.05),
            scale: (avail[0] as f64 / w).min(avail[1] as f64 / h),
        }
    }

    /// The panel for a view of `size` physical pixels.
    pub fn panel(&self, size: [f32; 2]) -> PanelView {
        let w = ((size[0] - MARGIN[0] - MARGIN[2]).max(10.0)) as f64 / self.scale;
        let h = ((size[1] - MARGIN[1] - MARGIN[3]).max(10.0)) as f64 / self.scale;
        PanelView {
            world_min: self.centre - DVec2::new(0.5 * w, 0.5 * h),
            world_max: self.centre + DVec2::new(0.5 * w, 0.5 * h),
            origin: [MARGIN[0], MARGIN[1]],
            scale: self.scale as f32,
        }
    }

    /// The world point under a pixel of the view.
    pub fn world(&self, size: [f32; 2], px: [f32; 2]) -> DVec2 {
        let p = self.panel(size);
        DVec2::new(
            p.world_min.x + ((px[0] - p.origin[0]) / p.scale) as f64,
            p.world_max.y - ((px[1] - p.origin[1]) / p.scale) as f64,
        )
    }
}

impl View for DVec2 {
    type Camera = Camera;
    type Look = DrawOptions;
    const NAME: &'static str = "2-D";

    fn look(scenario: &Scenario) -> DrawOptions {
        let mut look = DrawOptions {
            eddies: true,
            ..DrawOptions::default()
        };
        Self::refit(&mut look, scenario);
        look
    }

    fn refit(look: &mut DrawOptions, scenario: &Scenario) {
        look.d0 = scenario.physics.d0;
        look.vector_spacing = 2.0 * scenario.physics.d0;
        look.tank_width = scenario.tank.width;
    }

    fn look_controls(ui: &mut egui::Ui, look: &mut DrawOptions, _scenario: &Scenario) {
        ui.horizontal_wrapped(|ui| {
            for mode in ColorMode::ALL {
                ui.radio_value(&mut look.color, mode, mode.name());
            }
        });
        ui.checkbox(&mut look.vectors, "velocity vectors");
        ui.checkbox(&mut look.surface, "water surface");
        ui.checkbox(&mut look.eddies, "eddies");
        ui.checkbox(&mut look.water_particles, "water particles");
        ui.label("Drag to pan, scroll to zoom, click to add a probe.");
    }

    fn fit(scenario: &Scenario, size: [f32; 2]) -> Camera {
        Camera::fit(scenario, size)
    }

    fn navigate(camera: &mut Camera, drag: [f32; 2], zoom: f64, pointer: [f32; 2], size: [f32; 2]) {
        camera.centre -= DVec2::new(drag[0] as f64, -drag[1] as f64) / camera.scale;
        if zoom != 1.0 {
            // Zoom about the pointer: the world point under it stays put.
            let before = camera.world(size, pointer);
            camera.scale = (camera.scale * zoom).clamp(50.0, 50_000.0);
            let after = camera.world(size, pointer);
            camera.centre += before - after;
        }
    }

    fn probe_at(
        camera: &Camera,
        _look: &DrawOptions,
        _scenario: &Scenario,
        px: [f32; 2],
        size: [f32; 2],
    ) -> Result<Probe, String> {
        let at = camera.world(size, px);
        Ok(Probe {
            name: String::new(),
            x: at.x,
            y: at.y,
            z: None,
        })
    }

    fn paint(scene: &mut Scene, view: &Painting<'_, DVec2>) {
        let Painting {
            shown,
            names,
            camera,
            size,
            ..
        } = *view;
        let mut draw = view.look.clone();
        draw.reference_speed = view.reference_speed;
        // The named eddies only (A, A′, B, B′), as in the figures.
        let eddies: Vec<(&str, &Eddy)> = names
            .iter()
            .zip(&shown.eddies)
            .filter(|(n, _)| !n.is_empty())
            .map(|(n, t)| (n.as_str(), &t.eddy))
            .collect();
        let panel = camera.panel(size);
        draw_panel(scene, &panel, &shown.frame, &eddies, &draw);
        for p in &shown.frame.probes {
            super::probe_marker(scene, panel.px(DVec2::new(p.x, p.y)), p);
        }
    }

    fn eddy_search(header: &RunHeader) -> Option<(EddySettings, DVec2)> {
        Some(EddySettings::for_run(header))
    }

    fn find_eddies(settings: &EddySettings, upper: DVec2, frame: &Frame) -> Vec<Eddy> {
        settings.detect(frame, upper)
    }
}

/// What the 3-D view shows: the colour, and the section plane where one is shown.
#[derive(Clone, Debug, PartialEq)]
pub struct Look3d {
    pub color: ColorMode,
    /// The section plane is shown, at z = `section_z` (m).
    pub section: bool,
    pub section_z: f64,
}

/// The tank's inner width, height and breadth (m).
pub fn tank_of(scenario: &Scenario) -> DVec3 {
    let t = &scenario.tank;
    DVec3::new(t.width, t.height, t.breadth.unwrap_or(0.0))
}

impl Look3d {
    /// The plane a click places a probe in: the section plane where it is shown, else the
    /// mid-breadth (where a probe without a z stands).
    pub fn probe_plane_z(&self, scenario: &Scenario) -> f64 {
        if self.section {
            self.section_z
        } else {
            0.5 * tank_of(scenario).z
        }
    }
}

impl View for DVec3 {
    type Camera = OrbitCamera;
    type Look = Look3d;
    const NAME: &'static str = "3-D";

    fn look(scenario: &Scenario) -> Look3d {
        Look3d {
            color: ColorMode::Phase,
            section: false,
            section_z: 0.5 * tank_of(scenario).z,
        }
    }

    fn refit(look: &mut Look3d, scenario: &Scenario) {
        look.section_z = look.section_z.clamp(0.0, tank_of(scenario).z);
    }

    fn look_controls(ui: &mut egui::Ui, look: &mut Look3d, scenario: &Scenario) {
        ui.horizontal_wrapped(|ui| {
            for mode in ColorMode::ALL {
                ui.radio_value(&mut look.color, mode, mode.name());
            }
        });
        ui.checkbox(&mut look.section, "section plane");
        ui.add_enabled(
            look.section,
            egui::Slider::new(&mut look.section_z, 0.0..=tank_of(scenario).z)
                .text("z (m)")
                .fixed_decimals(3),
        );
        ui.label(if look.section {
            "What lies in front of the plane is cut away."
        } else {
            "The water's surface over the sediment."
        });
        ui.label(
            "Drag to orbit, scroll to zoom, click to add a probe in the section plane (the \
             mid-breadth without one).",
        );
    }

    fn fit(scenario: &Scenario, size: [f32; 2]) -> OrbitCamera {
        let tank = tank_of(scenario);
        OrbitCamera::for_tank(tank, tank.y.min(0.5), (size[0] / size[1].max(1.0)) as f64)
    }

    fn navigate(
        camera: &mut OrbitCamera,
        drag: [f32; 2],
        zoom: f64,
        _pointer: [f32; 2],
        _size: [f32; 2],
    ) {
        camera.yaw -= 0.008 * drag[0] as f64;
        camera.pitch = (camera.pitch + 0.008 * drag[1] as f64).clamp(-0.3, MAX_PITCH);
        camera.distance = (camera.distance / zoom).clamp(0.05, 100.0);
    }

    /// Where the line of sight through `px` meets the probe plane, if inside the tank.
    fn probe_at(
        camera: &OrbitCamera,
        look: &Look3d,
        scenario: &Scenario,
        px: [f32; 2],
        size: [f32; 2],
    ) -> Result<Probe, String> {
        let (o, d) = Projector::new(camera, [0.0, 0.0], size).ray(px);
        let z = look.probe_plane_z(scenario);
        let t = (z - o.z) / d.z;
        let p = o + t * d;
        let tank = tank_of(scenario);
        let inside = d.z.abs() > 1e-9
            && t > 0.0
            && (0.0..=tank.x).contains(&p.x)
            && (0.0..=tank.y).contains(&p.y);
        if !inside {
            return Err(format!(
                "no probe: the click meets the plane z = {:.1} cm outside the tank",
                100.0 * z
            ));
        }
        Ok(Probe {
            name: String::new(),
            x: p.x,
            y: p.y,
            z: Some(z),
        })
    }

    fn paint(scene: &mut Scene, view: &Painting<'_, DVec3>) {
        let Painting {
            shown,
            look,
            camera,
            size,
            reference_speed,
            scenario,
            probes,
            ..
        } = *view;
        let tank = tank_of(scenario);
        let opts = View3dOptions {
            color: look.color,
            section_z: look.section.then_some(look.section_z),
            d0: scenario.physics.d0,
            tank,
            reference_speed,
        };
        let f = &shown.frame;
        draw_view3d(scene, [0.0, 0.0], size, f, camera, &opts);
        let proj = Projector::new(camera, [0.0, 0.0], size);
        for p in &f.probes {
            let z = probes
                .iter()
                .find(|q| q.name == p.name)
                .and_then(|q| q.z)
                .unwrap_or(0.5 * tank.z);
            if let Some((c, _)) = proj.project(DVec3::new(p.x, p.y, z)) {
                super::probe_marker(scene, c, p);
            }
        }
    }

    /// Eddies are sought in 2-D runs only.
    fn eddy_search(_header: &RunHeader<DVec3>) -> Option<(EddySettings, DVec2)> {
        None
    }

    fn find_eddies(_: &EddySettings, _: DVec2, _: &Frame<DVec3>) -> Vec<Eddy> {
        Vec::new()
    }
}
