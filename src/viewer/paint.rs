//! The particle view inside egui: an egui-wgpu paint callback that hands a [`Scene`] to
//! the same [`Renderer`] that draws the figures and frames offscreen.

use crate::render::scene::Scene;
use crate::render::{Gpu, PreparedScene, Renderer};
use eframe::egui;
use eframe::egui_wgpu::{self, CallbackResources, CallbackTrait, ScreenDescriptor, wgpu};
use std::sync::Arc;

/// Lives in egui-wgpu's callback resources for the window's lifetime.
pub struct ViewRenderer {
    renderer: Renderer,
    /// The scene last uploaded: a paint of the same scene draws its buffers again.
    prepared: Option<(Arc<Scene>, PreparedScene)>,
}

/// Puts the renderer into egui-wgpu's resources, built for its device and target format.
pub fn install(render_state: &egui_wgpu::RenderState) {
    let info = render_state.adapter.get_info();
    let gpu = Gpu {
        device: render_state.device.clone(),
        queue: render_state.queue.clone(),
        adapter: format!("{} ({:?})", info.name, info.backend).into(),
    };
    let renderer = Renderer::new(&gpu, render_state.target_format);
    render_state
        .renderer
        .write()
        .callback_resources
        .insert(ViewRenderer {
            renderer,
            prepared: None,
        });
}

/// One frame's particle view; `scene` is in physical pixels of the callback's rectangle.
pub struct SceneCallback {
    pub scene: Arc<Scene>,
}

impl CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(view) = resources.get_mut::<ViewRenderer>() {
            let same = matches!(&view.prepared, Some((s, _)) if Arc::ptr_eq(s, &self.scene));
            if !same {
                let prepared = view.renderer.prepare(device, queue, &self.scene);
                view.prepared = Some((self.scene.clone(), prepared));
            }
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(ViewRenderer {
            renderer,
            prepared: Some((_, prepared)),
        }) = resources.get::<ViewRenderer>()
        {
            renderer.draw(pass, prepared);
        }
    }
}
