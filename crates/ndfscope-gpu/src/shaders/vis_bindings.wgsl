// The bindings of the visibility passes (src/vis.rs): a batch of stored texels
// (`floats` each), one argument pair per texel, one result per texel. It defines what
// a visibility method's WGSL reads: vis_load and the settings.

struct VisUniform {
    floats: u32,
    azimuths: u32,
    thresholds: u32,
    count: u32,
    esm_c: f32,
    vsm_bleeding: f32,
    pad0: u32,
    pad1: u32,
}

@group(0) @binding(0) var<uniform> vu: VisUniform;
@group(0) @binding(1) var<storage, read> stored: array<f32>;
@group(0) @binding(2) var<storage, read> args: array<vec2f>;
@group(0) @binding(3) var<storage, read_write> result: array<f32>;

var<private> vis_base: u32;

fn vis_load(i: u32) -> f32 {
    return stored[vis_base + i];
}

fn vis_azimuths() -> u32 {
    return vu.azimuths;
}

fn vis_thresholds() -> u32 {
    return vu.thresholds;
}

fn vis_esm_c() -> f32 {
    return vu.esm_c;
}

fn vis_vsm_bleeding() -> f32 {
    return vu.vsm_bleeding;
}
