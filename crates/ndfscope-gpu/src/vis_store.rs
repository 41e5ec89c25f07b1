//! A horizon-map visibility method's stored values on the GPU, for every light at once:
//! the panes lit as `Light::Shadowed` evaluate V^ at their taps with the method's own
//! WGSL (`VisMethod::wgsl`, `vis_eval(e, a)` over `VIS_COMMON_WGSL`), composed into the
//! method pass after `shaders/pane_vis_eval.wgsl`, which defines `vis_load` over the
//! buffer uploaded here. A light change then only rewrites the pane's uniforms (the
//! light's elevation and fractional azimuth index, `vis::light_index`, in
//! `PaneUniforms::vis_elevation` and `vis_azimuth`): no V^ is made again on the CPU.
//!
//! Two read-only storage buffers (bindings 5 and 6 of the method pass):
//! - `vis_stored`: the stored values of every level (`vis::stored_levels`: level 0
//!   encoded from the horizon map and the normals, the levels above reduced), level k at
//!   float offset `offsets[k]`, texel (x, y) of a level of width w at
//!   `offsets[k] + (y w + x) floats`;
//! - `vis_table` (u32): `[floats, K, E, levels, esm_c bits, vsm_bleeding bits, 0, 0,
//!   offsets[0], .., offsets[levels - 1]]`.
//!
//! Only horizon-map methods are stored this way. A shadow-map method's stored values
//! are a shadow map of the surface rendered along the light (`ShadowMap::new`), and its
//! receiver depths and light-space coordinates are per light too; with them made on the
//! CPU for each light anyway, evaluating the last step on the GPU would save nothing of
//! the light change and would need, for shadow-pcf, a loop over every level-0 texel of
//! a level-k footprint (4^k of them, past lavapipe's 65535 loop iterations an
//! invocation at level 8). So a shadow-map method's panes read its V^ pyramid made on
//! the CPU for the light (`GpuRenderer::set_visibility`), as before.
//!
//! Memory: level 0 is stored whole, `floats` x W x H f32 (horizon-table's default
//! K E = 128 floats: 128 MiB at 512 x 512) and the levels above add a third. A store
//! larger than [`VIS_STORE_LIMIT`] (or than the device binds in one storage buffer) is
//! refused before anything is made, with a message saying so; the caller then uploads
//! the V^ pyramid of the light instead.

use ndfscope_core::planes::Planes;
use ndfscope_core::shadows::heights::Heights;
use ndfscope_core::shadows::vis::{
    HorizonSettings, ShadowMapSettings, VisKind, VisMethod, horizon_or_make, light_index,
    stored_bytes, stored_levels,
};
use wgpu::util::DeviceExt;

/// The largest store uploaded: 256 MiB, every level (at the default settings, square
/// maps up to about 627 texels a side for horizon-table, 886 for horizon-msm, 1254 for
/// horizon-vsm, 1773 for horizon-linear, 3172 for smith: of the powers of two, 512,
/// 512, 1024, 1024 and 2048).
pub const VIS_STORE_LIMIT: u64 = 256 << 20;

/// Floats of `vis_table` before the offsets.
const TABLE_HEADER: usize = 8;

/// One horizon-map method's stored pyramid on the GPU.
pub(crate) struct GpuVisStore {
    pub method: &'static VisMethod,
    pub settings: HorizonSettings,
    stored: wgpu::Buffer,
    table: wgpu::Buffer,
}

/// Whether a store of `bytes` fits under [`VIS_STORE_LIMIT`] and the device's
/// `binding_limit` (its largest storage buffer binding and buffer): an error saying
/// why not.
pub(crate) fn check_size(id: &str, bytes: u64, binding_limit: u64) -> Result<(), String> {
    let limit = VIS_STORE_LIMIT.min(binding_limit);
    if bytes > limit {
        return Err(format!(
            "{id}'s stored values take {} MiB at every level, more than the {} MiB the GPU \
             panes hold for a visibility method ({}); upload its V^ for the light instead",
            bytes.div_ceil(1 << 20),
            limit >> 20,
            if limit < VIS_STORE_LIMIT {
                "the most this device binds in one storage buffer"
            } else {
                "ndfscope_gpu::VIS_STORE_LIMIT"
            }
        ));
    }
    Ok(())
}

impl GpuVisStore {
    /// Method `m`'s store for the map of `heights` (its `normals`, row-major, and the
    /// horizon map of `hs`, made here when None), or an error: not a horizon-map method,
    /// or larger than [`check_size`] allows (checked before anything is made).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        m: &'static VisMethod,
        hs: &HorizonSettings,
        ss: &ShadowMapSettings,
        heights: &Heights,
        normals: &[glam::Vec3],
        horizon: Option<&Planes>,
    ) -> Result<GpuVisStore, String> {
        let VisKind::Horizon(hm) = &m.kind else {
            return Err(format!(
                "{} is a shadow-map method: its V^ is made on the CPU for each light \
                 (upload it with set_visibility)",
                m.id
            ));
        };
        let (w, h) = (heights.width, heights.height);
        let bytes = stored_bytes(hm, hs, (w, h));
        let lim = device.limits();
        let binding = lim.max_storage_buffer_binding_size.min(lim.max_buffer_size);
        check_size(m.id, bytes, binding)?;
        let floats = (hm.floats)(hs);
        let stored = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(m.id),
            size: bytes.max(4),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut table = vec![
            floats as u32,
            hs.azimuths as u32,
            hs.thresholds as u32,
            0,
            ss.esm_c.to_bits(),
            ss.vsm_bleeding.to_bits(),
            0,
            0,
        ];
        let horizon = horizon_or_make(horizon, heights, hs);
        let mut at = 0u64;
        stored_levels(hm, hs, &horizon, normals, |_, level| {
            table.push((at / 4) as u32);
            queue.write_buffer(&stored, at, bytemuck::cast_slice(&level.data));
            at += (level.data.len() * 4) as u64;
        });
        debug_assert_eq!(at, bytes);
        table[3] = (table.len() - TABLE_HEADER) as u32;
        let table = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vis table"),
            contents: bytemuck::cast_slice(&table),
            usage: wgpu::BufferUsages::STORAGE,
        });
        Ok(GpuVisStore {
            method: m,
            settings: *hs,
            stored,
            table,
        })
    }

    /// The arguments of `vis_eval` for the light `l` (unit, tangent frame): its
    /// elevation and fractional azimuth index (`vis::light_index`).
    pub fn args(&self, l: glam::Vec3) -> (f32, f32) {
        light_index(&self.settings, l)
    }

    /// Bindings 5 (`vis_stored`) and 6 (`vis_table`) of the method pass.
    pub fn resources(&self) -> [(u32, wgpu::BindingResource<'_>); 2] {
        [
            (5, self.stored.as_entire_binding()),
            (6, self.table.as_entire_binding()),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndfscope_core::shadows::vis::VIS_METHODS;

    /// A store over the limit is refused with a message that says what and why: the
    /// horizon-map method storing the most (horizon-table's K E = 128 floats at the
    /// default settings) fits at 512 x 512 and not at 1024 x 1024; a device binding less
    /// lowers the limit; every horizon-map method fits at 512 x 512.
    #[test]
    fn a_store_over_the_limit_is_refused_with_a_reason() {
        let hs = HorizonSettings::default();
        let (id, most) = VIS_METHODS
            .iter()
            .filter_map(|m| Some((m.id, m.horizon()?)))
            .max_by_key(|(_, h)| (h.floats)(&hs))
            .unwrap();
        assert!((most.floats)(&hs) >= 96, "{id}");
        let fits = |side: usize, binding: u64| {
            check_size(id, stored_bytes(most, &hs, (side, side)), binding)
        };
        assert!(fits(512, 1 << 30).is_ok());
        let e = fits(1024, 1 << 30).unwrap_err();
        assert!(e.contains(id) && e.contains("256 MiB"), "{e}");
        let e = fits(512, 128 << 20).unwrap_err();
        assert!(e.contains("128 MiB") && e.contains("device"), "{e}");
        for m in VIS_METHODS.iter().filter_map(|m| m.horizon()) {
            assert!(check_size("m", stored_bytes(m, &hs, (512, 512)), 1 << 30).is_ok());
        }
    }
}
