//! What the renderer draws, described on the CPU in pixels: discs, coloured triangles
//! (lines, arrows, rectangles) and text. Figures, frames and the window all build one.

use bytemuck::{Pod, Zeroable};

pub type Rgba = [f32; 4];

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct Disc {
    pub center: [f32; 2],
    pub radius: f32,
    pub color: Rgba,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct FlatVertex {
    pub pos: [f32; 2],
    pub color: Rgba,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    Left,
    Center,
    Right,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Text {
    /// Baseline point in pixels; `anchor` says which end of the text it is.
    pub pos: [f32; 2],
    /// Font size (em) in pixels.
    pub size: f32,
    pub color: Rgba,
    pub anchor: Anchor,
    pub text: String,
}

/// A picture of `width` × `height` pixels. Later items are drawn over earlier ones within
/// each layer; the layers are: triangles under discs (`under`), shaded spheres (`spheres`:
/// the 3-D view's particles, given far to near so that nearer ones cover farther ones),
/// discs, triangles over discs (`over`), text.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    pub background: Rgba,
    pub under: Vec<FlatVertex>,
    /// Sprites shaded as spheres lit from the upper left and front.
    pub spheres: Vec<Disc>,
    pub discs: Vec<Disc>,
    pub over: Vec<FlatVertex>,
    pub texts: Vec<Text>,
}

pub const BLACK: Rgba = [0.0, 0.0, 0.0, 1.0];
pub const WHITE: Rgba = [1.0, 1.0, 1.0, 1.0];

fn quad(
    out: &mut Vec<FlatVertex>,
    a: [f32; 2],
    b: [f32; 2],
    c: [f32; 2],
    d: [f32; 2],
    color: Rgba,
) {
    for p in [a, b, c, a, c, d] {
        out.push(FlatVertex { pos: p, color });
    }
}

impl Scene {
    pub fn new(width: u32, height: u32, background: Rgba) -> Self {
        Self {
            width,
            height,
            background,
            ..Default::default()
        }
    }

    /// An axis-aligned rectangle under the discs.
    pub fn rect_under(&mut self, min: [f32; 2], max: [f32; 2], color: Rgba) {
        quad(
            &mut self.under,
            min,
            [max[0], min[1]],
            max,
            [min[0], max[1]],
            color,
        );
    }

    /// An axis-aligned rectangle over the discs.
    pub fn rect(&mut self, min: [f32; 2], max: [f32; 2], color: Rgba) {
        quad(
            &mut self.over,
            min,
            [max[0], min[1]],
            max,
            [min[0], max[1]],
            color,
        );
    }

    /// A quadrilateral a, b, c, d (in order round it) under the discs.
    pub fn quad_under(&mut self, a: [f32; 2], b: [f32; 2], c: [f32; 2], d: [f32; 2], color: Rgba) {
        quad(&mut self.under, a, b, c, d, color);
    }

    /// A straight line of `width` pixels under the spheres and discs.
    pub fn line_under(&mut self, a: [f32; 2], b: [f32; 2], width: f32, color: Rgba) {
        let over = std::mem::take(&mut self.over);
        self.line(a, b, width, color);
        let drawn = std::mem::replace(&mut self.over, over);
        self.under.extend(drawn);
    }

    /// A straight line of `width` pixels over the discs.
    pub fn line(&mut self, a: [f32; 2], b: [f32; 2], width: f32, color: Rgba) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            return;
        }
        let (nx, ny) = (-dy / len * 0.5 * width, dx / len * 0.5 * width);
        quad(
            &mut self.over,
            [a[0] + nx, a[1] + ny],
            [b[0] + nx, b[1] + ny],
            [b[0] - nx, b[1] - ny],
            [a[0] - nx, a[1] - ny],
            color,
        );
    }

    pub fn polyline(&mut self, points: &[[f32; 2]], width: f32, color: Rgba) {
        for w in points.windows(2) {
            self.line(w[0], w[1], width, color);
        }
    }

    /// An arrow from `a` to `b` with a head of `head` pixels.
    pub fn arrow(&mut self, a: [f32; 2], b: [f32; 2], width: f32, head: f32, color: Rgba) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let head = head.min(0.6 * len);
        let base = [b[0] - ux * head, b[1] - uy * head];
        self.line(a, base, width, color);
        let (nx, ny) = (-uy * 0.5 * head, ux * 0.5 * head);
        for p in [
            b,
            [base[0] + nx, base[1] + ny],
            [base[0] - nx, base[1] - ny],
        ] {
            self.over.push(FlatVertex { pos: p, color });
        }
    }

    /// A sprite shaded as a sphere of `radius` pixels (drawn in the order given).
    pub fn sphere(&mut self, center: [f32; 2], radius: f32, color: Rgba) {
        self.spheres.push(Disc {
            center,
            radius,
            color,
        });
    }

    pub fn disc(&mut self, center: [f32; 2], radius: f32, color: Rgba) {
        self.discs.push(Disc {
            center,
            radius,
            color,
        });
    }

    pub fn text(
        &mut self,
        pos: [f32; 2],
        size: f32,
        color: Rgba,
        anchor: Anchor,
        text: impl Into<String>,
    ) {
        self.texts.push(Text {
            pos,
            size,
            color,
            anchor,
            text: text.into(),
        });
    }
}

/// The viridis colour map (matplotlib), by nine stops: for speed, pressure, concentration.
pub fn viridis(t: f32) -> Rgba {
    const STOPS: [[f32; 3]; 9] = [
        [0.267, 0.004, 0.329], // #440154
        [0.282, 0.157, 0.471], // #482878
        [0.243, 0.286, 0.537], // #3e4989
        [0.192, 0.408, 0.557], // #31688e
        [0.149, 0.510, 0.557], // #26828e
        [0.122, 0.620, 0.537], // #1f9e89
        [0.208, 0.718, 0.475], // #35b779
        [0.431, 0.808, 0.345], // #6ece58
        [0.992, 0.906, 0.145], // #fde725
    ];
    let t = t.clamp(0.0, 1.0) * 8.0;
    let i = (t.floor() as usize).min(7);
    let f = t - i as f32;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    [
        a[0] + f * (b[0] - a[0]),
        a[1] + f * (b[1] - a[1]),
        a[2] + f * (b[2] - a[2]),
        1.0,
    ]
}
