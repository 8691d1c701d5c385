// The renderer's pipelines: instanced discs (particles), the same discs shaded as spheres
// (the 3-D view's particles), coloured triangles (lines, arrows, rectangles) and text
// quads sampled from a glyph atlas. Every position is in
// pixels, origin at the top left, y down; `viewport` turns them into clip space.

struct Globals {
    viewport: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

fn to_clip(p: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(2.0 * p.x / globals.viewport.x - 1.0, 1.0 - 2.0 * p.y / globals.viewport.y, 0.0, 1.0);
}

// ---- discs ----
struct DiscOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) local: vec2<f32>,
    @location(1) color: vec4<f32>,
    @location(2) radius: f32,
};

@vertex
fn vs_disc(@builtin(vertex_index) vi: u32,
           @location(0) center: vec2<f32>,
           @location(1) radius: f32,
           @location(2) color: vec4<f32>) -> DiscOut {
    // Two triangles covering the disc, one pixel larger for the antialiased rim.
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0));
    let r = radius + 1.0;
    let local = corners[vi] * r;
    var out: DiscOut;
    out.clip = to_clip(center + local);
    out.local = local;
    out.color = color;
    out.radius = radius;
    return out;
}

@fragment
fn fs_disc(in: DiscOut) -> @location(0) vec4<f32> {
    let d = length(in.local);
    let coverage = clamp(in.radius + 0.5 - d, 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    return vec4<f32>(in.color.rgb, in.color.a * coverage);
}

// ---- spheres: a disc sprite shaded as the sphere it stands for ----
// The normal at a pixel is that of a unit sphere under the disc; one light from the upper
// left and in front, plus ambient light, and a small highlight, so that overlapping
// particles of one colour still read as separate bodies and the surface's relief shows.
const LIGHT: vec3<f32> = vec3<f32>(-0.45, 0.6, 0.66);

@fragment
fn fs_sphere(in: DiscOut) -> @location(0) vec4<f32> {
    let d = length(in.local);
    let coverage = clamp(in.radius + 0.5 - d, 0.0, 1.0);
    if (coverage <= 0.0) {
        discard;
    }
    // Screen y is down; the normal's y is up.
    let q = vec2<f32>(in.local.x, -in.local.y) / max(in.radius, 0.5);
    let n = vec3<f32>(q, sqrt(max(1.0 - dot(q, q), 0.0)));
    let l = normalize(LIGHT);
    let diffuse = max(dot(n, l), 0.0);
    let h = normalize(l + vec3<f32>(0.0, 0.0, 1.0));
    let highlight = pow(max(dot(n, h), 0.0), 24.0) * 0.25;
    let rgb = in.color.rgb * (0.35 + 0.65 * diffuse) + vec3<f32>(highlight);
    return vec4<f32>(min(rgb, vec3<f32>(1.0)), in.color.a * coverage);
}

// ---- coloured triangles ----
struct FlatOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_flat(@location(0) pos: vec2<f32>, @location(1) color: vec4<f32>) -> FlatOut {
    var out: FlatOut;
    out.clip = to_clip(pos);
    out.color = color;
    return out;
}

@fragment
fn fs_flat(in: FlatOut) -> @location(0) vec4<f32> {
    return in.color;
}

// ---- text ----
@group(0) @binding(1) var atlas: texture_2d<f32>;
@group(0) @binding(2) var atlas_sampler: sampler;

struct TextOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
};

@vertex
fn vs_text(@location(0) pos: vec2<f32>, @location(1) uv: vec2<f32>, @location(2) color: vec4<f32>) -> TextOut {
    var out: TextOut;
    out.clip = to_clip(pos);
    out.uv = uv;
    out.color = color;
    return out;
}

@fragment
fn fs_text(in: TextOut) -> @location(0) vec4<f32> {
    let a = textureSample(atlas, atlas_sampler, in.uv).r;
    return vec4<f32>(in.color.rgb, in.color.a * a);
}
