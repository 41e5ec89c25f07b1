//! Inspection of one texel (i, j) at level k: the normals of its footprint, their NDF as
//! a histogram on a hemisphere grid, each method's NDF and effective specular lobe on the
//! same grid, and summary numbers. The app's lobe inspector and the `lobe` command only
//! draw these.
//!
//! The grid: an n x n square over the Lambert azimuthal equal-area projection of the
//! upper hemisphere onto the unit disk, p = d.xy / sqrt(1 + d.z) (so d.z = 1 - |p|^2).
//! Equal area: every whole cell covers the same solid angle, 8 / n^2 sr. Cells whose
//! centre lies outside the disk are not part of the hemisphere and hold NaN.
//!
//! Densities are per steradian. The histogram puts each footprint normal's weight into
//! its cell and divides by the cell's solid angle (cells cut by the rim use the part
//! inside). Methods' NDFs are point values at cell centres, widened by a blur of
//! variance 2 / n^2 (about half a cell) so that a delta (the linear method's single
//! normal) shows as a cell-sized spot instead of vanishing between centres.

use crate::lobes::Shading;
use crate::lobes::brdf::blinn_phong;
use crate::methods::{Baked, Stat};
use crate::numerics::sym3;
use crate::render::Prepared;
use glam::{Vec2, Vec3};

/// The hemisphere grid.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct HemiGrid {
    pub n: usize,
}

impl HemiGrid {
    pub fn new(n: usize) -> Self {
        HemiGrid { n: n.max(2) }
    }

    /// Disk point of cell (cx, cy), row 0 at +y (top of the picture).
    pub fn cell_centre(&self, cx: usize, cy: usize) -> Vec2 {
        let s = 2.0 / self.n as f32;
        Vec2::new(-1.0 + (cx as f32 + 0.5) * s, 1.0 - (cy as f32 + 0.5) * s)
    }

    /// Direction of a disk point (None outside the disk).
    pub fn direction(p: Vec2) -> Option<Vec3> {
        let r2 = p.length_squared();
        if r2 > 1.0 {
            return None;
        }
        let z = 1.0 - r2;
        let xy = p * (1.0 + z).sqrt();
        Some(Vec3::new(xy.x, xy.y, z).normalize())
    }

    /// Disk point of an upper-hemisphere direction.
    pub fn project(d: Vec3) -> Vec2 {
        let d = d.normalize();
        Vec2::new(d.x, d.y) / (1.0 + d.z.max(0.0)).sqrt()
    }

    /// Cell index holding direction d.
    pub fn cell_of(&self, d: Vec3) -> (usize, usize) {
        let p = Self::project(d);
        let f = |v: f32| (((v + 1.0) * 0.5 * self.n as f32) as usize).min(self.n - 1);
        (f(p.x), f(-p.y))
    }

    /// Solid angle of a whole cell.
    pub fn cell_solid_angle(&self) -> f32 {
        8.0 / (self.n * self.n) as f32
    }

    /// Centre directions of every cell (None outside the disk), row-major.
    pub fn directions(&self) -> Vec<Option<Vec3>> {
        (0..self.n * self.n)
            .map(|i| Self::direction(self.cell_centre(i % self.n, i / self.n)))
            .collect()
    }

    /// Fraction of each cell inside the disk (8x8 sub-samples).
    pub fn inside_fraction(&self) -> Vec<f32> {
        let s = 2.0 / self.n as f32;
        (0..self.n * self.n)
            .map(|i| {
                let c = self.cell_centre(i % self.n, i / self.n);
                let mut k = 0;
                for a in 0..8 {
                    for b in 0..8 {
                        let p = c + Vec2::new(
                            (a as f32 + 0.5) / 8.0 - 0.5,
                            (b as f32 + 0.5) / 8.0 - 0.5,
                        ) * s;
                        if p.length_squared() <= 1.0 {
                            k += 1;
                        }
                    }
                }
                k as f32 / 64.0
            })
            .collect()
    }

    /// The blur variance used for methods' NDFs on this grid.
    pub fn blur(&self) -> f32 {
        2.0 / (self.n * self.n) as f32
    }
}

/// One method's view of the texel.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MethodView {
    pub id: String,
    /// NDF density per cell (NaN outside the hemisphere).
    pub ndf: Vec<f32>,
    /// Effective specular lobe f_A(h) per cell.
    pub lobe: Vec<f32>,
    /// f_A at the shading half vector, and D_A at the light.
    pub specular_at_h: f32,
    pub diffuse_at_l: f32,
    pub stats: Vec<Stat>,
}

/// Everything about one texel.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Inspection {
    pub level: usize,
    pub texel: [usize; 2],
    pub grid: HemiGrid,
    /// Number of level-0 texels under the texel.
    pub footprint_count: usize,
    /// The level-0 rectangle the footprint spans: [x0, y0, x1, y1) (unwrapped).
    pub footprint_rect: [usize; 4],
    /// Weighted mean normal E[n], its length r, and the eigenvalues of E[n n^T] - E[n]E[n]^T
    /// (under 1e-12, f64 rounding, read as 0).
    pub mean_normal: [f32; 3],
    pub r: f32,
    pub covariance_eigenvalues: [f32; 3],
    /// Histogram of the footprint's normals (density per sr), NaN outside.
    pub histogram: Vec<f32>,
    /// The ground truth's effective specular lobe sum_x w_x s(n_x, h) per cell.
    pub ground_truth_lobe: Vec<f32>,
    pub ground_truth_at_h: f32,
    pub methods: Vec<MethodView>,
}

/// Inspect texel (i, j) at level k of `prepared`, with every baked method in `bakes`.
pub fn inspect(
    prepared: &Prepared,
    bakes: &[&Baked],
    shading: &Shading,
    k: usize,
    i: usize,
    j: usize,
    grid: HemiGrid,
) -> crate::Result<Inspection> {
    prepared.check_level(k)?;
    let (w, h) = prepared.level_size(k);
    if i >= w || j >= h {
        return Err(crate::Error::invalid(format!(
            "texel {i},{j} is outside level {k}, which is {w}x{h}"
        )));
    }
    let fp = &prepared.footprints;
    let normals: Vec<(Vec3, f32)> = fp
        .texels(k, i, j)
        .map(|(x, y, wt)| (prepared.map.at(x, y), wt))
        .collect();
    let mut m1 = glam::DVec3::ZERO;
    let mut m2 = [0.0f64; 6];
    for &(n, wt) in &normals {
        let n = n.as_dvec3();
        let wt = wt as f64;
        m1 += n * wt;
        m2[0] += wt * n.x * n.x;
        m2[1] += wt * n.y * n.y;
        m2[2] += wt * n.z * n.z;
        m2[3] += wt * n.x * n.y;
        m2[4] += wt * n.x * n.z;
        m2[5] += wt * n.y * n.z;
    }
    let eig = sym3::eigenvalues_desc([
        m2[0] - m1.x * m1.x,
        m2[1] - m1.y * m1.y,
        m2[2] - m1.z * m1.z,
        m2[3] - m1.x * m1.y,
        m2[4] - m1.x * m1.z,
        m2[5] - m1.y * m1.z,
    ]);

    let dirs = grid.directions();
    let inside = grid.inside_fraction();
    let omega = grid.cell_solid_angle();
    let mut histogram: Vec<f32> = dirs
        .iter()
        .map(|d| if d.is_some() { 0.0 } else { f32::NAN })
        .collect();
    for &(n, wt) in &normals {
        let (cx, cy) = grid.cell_of(n);
        let idx = cy * grid.n + cx;
        if histogram[idx].is_nan() {
            histogram[idx] = 0.0;
        }
        histogram[idx] += wt;
    }
    for (v, f) in histogram.iter_mut().zip(&inside) {
        if !v.is_nan() {
            *v /= omega * f.max(1.0 / 64.0);
        }
    }
    let (l, hv) = (shading.l(), shading.h());
    // Each texel's own base lobe (under GGX, its own roughness).
    let alphas: Vec<f32> = fp
        .texels(k, i, j)
        .map(|(x, y, _)| {
            crate::lobes::ggx::alpha_from_roughness(prepared.roughness_at(x, y, shading.roughness))
        })
        .collect();
    let gt_at = |hd: Vec3| -> f32 {
        match shading.lobe {
            crate::lobes::Lobe::BlinnPhong => normals
                .iter()
                .map(|&(n, wt)| wt * blinn_phong(n.dot(hd), shading.alpha))
                .sum(),
            crate::lobes::Lobe::Ggx => normals
                .iter()
                .zip(&alphas)
                .map(|(&(n, wt), &a)| wt * crate::lobes::ggx::lobe(n.dot(hd), a))
                .sum(),
        }
    };
    let ground_truth_lobe = dirs.iter().map(|d| d.map_or(f32::NAN, gt_at)).collect();
    let blur = grid.blur();
    let mut methods = Vec::new();
    for b in bakes {
        let eval = b.method.evaluator(shading.alpha);
        let mut p = vec![0.0; b.channels()];
        b.params(k, i, j, &mut p);
        // The texel's own work once, then every cell of the grid.
        let texel = eval.prepare(&p);
        methods.push(MethodView {
            id: b.method.info().id.to_string(),
            ndf: dirs
                .iter()
                .map(|d| d.map_or(f32::NAN, |d| texel.ndf(d, blur)))
                .collect(),
            lobe: dirs
                .iter()
                .map(|d| d.map_or(f32::NAN, |d| texel.specular(d)))
                .collect(),
            specular_at_h: texel.specular(hv),
            diffuse_at_l: texel.diffuse(l),
            stats: eval.stats(&p),
        });
    }
    let rx = fp.x[k]
        .taps(i)
        .map(|t| t.0 as usize)
        .fold((usize::MAX, 0), |a, x| (a.0.min(x), a.1.max(x + 1)));
    let ry = fp.y[k]
        .taps(j)
        .map(|t| t.0 as usize)
        .fold((usize::MAX, 0), |a, y| (a.0.min(y), a.1.max(y + 1)));
    Ok(Inspection {
        level: k,
        texel: [i, j],
        grid,
        footprint_count: normals.len(),
        footprint_rect: [rx.0, ry.0, rx.1, ry.1],
        mean_normal: m1.as_vec3().to_array(),
        r: m1.length() as f32,
        // The covariance is positive semi-definite: an eigenvalue under 1e-12 is f64
        // rounding, shown as 0.
        covariance_eigenvalues: eig.map(|e| if e < 1e-12 { 0.0 } else { e as f32 }),
        histogram,
        ground_truth_lobe,
        ground_truth_at_h: gt_at(hv),
        methods,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_round_trip_and_equal_area() {
        let g = HemiGrid::new(32);
        for d in [
            Vec3::Z,
            Vec3::new(0.3, -0.2, 0.9).normalize(),
            Vec3::new(0.99, 0.0, 0.05).normalize(),
        ] {
            let back = HemiGrid::direction(HemiGrid::project(d)).unwrap();
            assert!((back - d).length() < 1e-5, "{d} -> {back}");
        }
        // The whole cells plus partial ones cover the hemisphere: 2 pi sr.
        let total: f32 = g.inside_fraction().iter().sum::<f32>() * g.cell_solid_angle();
        assert!((total - 2.0 * std::f32::consts::PI).abs() < 0.02, "{total}");
    }
}
