// Copies a texture onto the viewport, pixel for pixel: the window's particle view is
// rendered into a texture only when its scene changes, and every paint in between (most of
// them: the display refreshes faster than the solver makes frames) only copies it.

@group(0) @binding(0) var source: texture_2d<f32>;

struct BlitOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_blit(@builtin(vertex_index) vi: u32) -> BlitOut {
    // One triangle that covers the viewport.
    let x = f32((vi << 1u) & 2u);
    let y = f32(vi & 2u);
    var out: BlitOut;
    out.clip = vec4<f32>(2.0 * x - 1.0, 1.0 - 2.0 * y, 0.0, 1.0);
    out.uv = vec2<f32>(x, y);
    return out;
}

@fragment
fn fs_blit(in: BlitOut) -> @location(0) vec4<f32> {
    // A plain texel fetch: on a software renderer much cheaper than a filtered sample.
    let size = vec2<f32>(textureDimensions(source));
    let texel = vec2<i32>(min(in.uv * size, size - vec2<f32>(1.0)));
    return textureLoad(source, texel, 0);
}
