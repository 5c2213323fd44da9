// Shaders for both layers of a figure.
//
// 2D: positions in pixels (y down), a colour, and a texture coordinate into
// either the font atlas (white texels for plain fills) or the map image.
// 3D: world positions, a face normal (zero for unlit geometry) and a colour.

struct Screen {
    size: vec2<f32>,
    pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> screen: Screen;
@group(0) @binding(1) var image: texture_2d<f32>;
@group(0) @binding(2) var image_sampler: sampler;

struct Out2 {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) colour: vec4<f32>,
};

@vertex
fn vs_2d(@location(0) pos: vec2<f32>, @location(1) uv: vec2<f32>, @location(2) colour: vec4<f32>) -> Out2 {
    var out: Out2;
    out.position = vec4<f32>(pos.x / screen.size.x * 2.0 - 1.0, 1.0 - pos.y / screen.size.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    out.colour = colour;
    return out;
}

@fragment
fn fs_2d(in: Out2) -> @location(0) vec4<f32> {
    return in.colour * textureSample(image, image_sampler, in.uv);
}

struct World {
    view_proj: mat4x4<f32>,
    // xyz: unit vector towards the light.
    light: vec4<f32>,
    // x: ambient share of the light; y: the share of their distance by
    // which lines and see-through surfaces are pulled towards the eye.
    params: vec4<f32>,
    // xyz: the eye.
    eye: vec4<f32>,
};

@group(0) @binding(0) var<uniform> world: World;

struct Out3 {
    @builtin(position) position: vec4<f32>,
    @location(0) colour: vec4<f32>,
};

fn shade(normal: vec3<f32>, colour: vec4<f32>) -> vec4<f32> {
    if dot(normal, normal) < 0.25 {
        return colour;
    }
    let ambient = world.params.x;
    let lit = ambient + (1.0 - ambient) * max(dot(normalize(normal), world.light.xyz), 0.0);
    return vec4<f32>(colour.rgb * lit, colour.a);
}

@vertex
fn vs_3d(@location(0) pos: vec3<f32>, @location(1) normal: vec4<f32>, @location(2) colour: vec4<f32>) -> Out3 {
    var out: Out3;
    out.position = world.view_proj * vec4<f32>(pos, 1.0);
    out.colour = shade(normal.xyz, colour);
    return out;
}

@vertex
fn vs_pulled(@location(0) pos: vec3<f32>, @location(1) normal: vec4<f32>, @location(2) colour: vec4<f32>) -> Out3 {
    var out: Out3;
    // Pull lines and see-through surfaces slightly towards the eye, so that
    // where they lie on a map surface they win everywhere, not in stripes.
    let pulled = world.eye.xyz + (pos - world.eye.xyz) * (1.0 - world.params.y);
    out.position = world.view_proj * vec4<f32>(pulled, 1.0);
    out.colour = shade(normal.xyz, colour);
    return out;
}

@fragment
fn fs_3d(in: Out3) -> @location(0) vec4<f32> {
    return in.colour;
}
