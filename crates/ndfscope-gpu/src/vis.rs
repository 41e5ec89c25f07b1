//! The visibility methods' WGSL on the GPU: a method's `vis_eval` (its file beside its
//! Rust file, `VisMethod::wgsl`) run over a batch of stored texels and arguments in one
//! compute pass, composed as `shaders/vis_bindings.wgsl` + the core's
//! `VIS_COMMON_WGSL` + the method's WGSL + `vis_call` for its kind + the entry
//! (`shaders/vis_entry.wgsl`). tests/gpu.rs holds it to the
//! CPU's `eval` on every method; the uniform block is `uniforms::VisUniform`, tested
//! against the WGSL with the others.

use ndfscope_core::shadows::vis::{
    HorizonSettings, ShadowMapSettings, VIS_COMMON_WGSL, VisKind, VisMethod,
};

use crate::context::GpuContext;
use crate::pipelines::{bind_group, layouts};
use crate::uniforms::VisUniform;

const BINDINGS_WGSL: &str = include_str!("shaders/vis_bindings.wgsl");
const ENTRY_WGSL: &str = include_str!("shaders/vis_entry.wgsl");

/// The composed WGSL of method `m`'s evaluation pass (entry `vis_main`).
pub fn vis_shader_source(m: &VisMethod) -> String {
    let call = match m.kind {
        VisKind::Horizon(_) => "fn vis_call(a: vec2f) -> f32 { return vis_eval(a.x, a.y); }",
        VisKind::ShadowMap(_) => "fn vis_call(a: vec2f) -> f32 { return vis_eval(a.x); }",
    };
    format!(
        "{BINDINGS_WGSL}\n{VIS_COMMON_WGSL}\n{}\n{call}\n{ENTRY_WGSL}",
        m.wgsl
    )
}

/// A storage buffer holding `data` (at least 4 bytes: wgpu refuses empty bindings).
fn storage_buffer(
    ctx: &GpuContext,
    label: &str,
    data: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    let size = (data.len().max(4) as u64).next_multiple_of(4);
    let buf = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST | usage,
        mapped_at_creation: false,
    });
    if !data.is_empty() {
        ctx.queue.write_buffer(&buf, 0, data);
    }
    buf
}

fn storage_layout(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// V^ of `count = args.len()` texels by method `m` on the GPU: texel i's stored values
/// are `stored[i * floats..(i + 1) * floats]` (floats = the horizon-map method's own,
/// or the shadow-map method's per shadow-map texel), its arguments `args[i]`
/// (elevation and fractional azimuth index; or the tested depth and 0).
pub fn evaluate_vis(
    ctx: &GpuContext,
    m: &VisMethod,
    hs: &HorizonSettings,
    ss: &ShadowMapSettings,
    stored: &[f32],
    args: &[[f32; 2]],
) -> Vec<f32> {
    let floats = match &m.kind {
        VisKind::Horizon(h) => (h.floats)(hs),
        VisKind::ShadowMap(s) => s.floats,
    };
    assert_eq!(stored.len(), floats * args.len(), "{} stored values", m.id);
    let device = &ctx.device;
    let src = vis_shader_source(m);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(m.id),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let entries = [
        crate::pipelines::uniform_entry(0),
        storage_layout(1, true),
        storage_layout(2, true),
        storage_layout(3, false),
    ];
    let (group_layout, pipeline_layout) = layouts(device, "vis", &entries);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(m.id),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some("vis_main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let u = VisUniform {
        floats: floats as u32,
        azimuths: hs.azimuths as u32,
        thresholds: hs.thresholds as u32,
        count: args.len() as u32,
        esm_c: ss.esm_c,
        vsm_bleeding: ss.vsm_bleeding,
        ..Default::default()
    };
    let ubuf = crate::pipelines::uniform_buffer::<VisUniform>(device, "vis uniform");
    ctx.queue.write_buffer(&ubuf, 0, bytemuck::bytes_of(&u));
    let none = wgpu::BufferUsages::empty();
    let sbuf = storage_buffer(ctx, "vis stored", bytemuck::cast_slice(stored), none);
    let abuf = storage_buffer(ctx, "vis args", bytemuck::cast_slice(args), none);
    let out_bytes = (args.len() * 4) as u64;
    let rbuf = storage_buffer(
        ctx,
        "vis result",
        &vec![0u8; out_bytes as usize],
        wgpu::BufferUsages::COPY_SRC,
    );
    let read = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("vis readback"),
        size: out_bytes.max(4),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let group = bind_group(
        device,
        "vis",
        &group_layout,
        &[
            (0, ubuf.as_entire_binding()),
            (1, sbuf.as_entire_binding()),
            (2, abuf.as_entire_binding()),
            (3, rbuf.as_entire_binding()),
        ],
    );
    let mut enc = device.create_command_encoder(&Default::default());
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups((args.len() as u32).div_ceil(64).max(1), 1, 1);
    }
    enc.copy_buffer_to_buffer(&rbuf, 0, &read, 0, out_bytes.max(4));
    ctx.queue.submit([enc.finish()]);
    let slice = read.slice(..);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    let _ = device.poll(wgpu::PollType::wait_indefinitely());
    let out = {
        let data = slice.get_mapped_range().expect("mapped after the wait");
        bytemuck::cast_slice::<u8, f32>(&data)[..args.len()].to_vec()
    };
    read.unmap();
    out
}
