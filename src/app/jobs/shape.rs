//! The perspective view on a shape (docs/curved.md; MATH.md, "Curved surfaces and
//! geometric specular antialiasing"), the part of the background jobs that is the
//! shape's own: a method pane's image, with the geometric AA rule of its pane, and one
//! batch of the converging pixel reference, P and P0 in two independent halves with the
//! batch's edge pixels. Plain data in, plain data out: converge.rs accumulates the
//! batches as it does the plane's, compute.rs renders the panes.

use ndfscope_core::lobes::{Lobe, Shading};
use ndfscope_core::measure::curved::{
    Widen, method_lobes, own_image, shading_normal_spread, shape_reference, widened_image,
};
use ndfscope_core::measure::noisy::Noisy;
use ndfscope_core::methods::Baked;
use ndfscope_core::planes::Planes;
use ndfscope_core::render::Prepared;
use ndfscope_core::render::curved::{ShapeView, method_on_shape};
use ndfscope_core::rules::gsaa::gsaa_by_id;

/// A method's pane on the shape: `method_on_shape`, or with the geometric AA rule `rule`
/// (a gsaa id) every GGX lobe of its taps widened by the rule from the view's dN/dx
/// (`widened_image`, Godot's from the method's own shading normals); under Blinn-Phong,
/// or where a texel declares no GGX lobes, the method's own image.
pub fn method_image(
    p: &Prepared,
    baked: &Baked,
    s: &Shading,
    view: &ShapeView,
    rule: Option<&str>,
) -> Planes {
    let Some(rule) = rule.and_then(gsaa_by_id).filter(|_| s.lobe == Lobe::Ggx) else {
        return method_on_shape(p, baked, s, view);
    };
    let lobes = method_lobes(p, baked, s, view);
    let size = (view.cam.width, view.cam.height);
    let s_n = shading_normal_spread(&lobes, size.0);
    widened_image(&lobes, &s_n, size, s.ks, Widen::Rule(rule))
        .unwrap_or_else(|| own_image(&lobes, size))
}

/// Whether a geometric AA rule applies to `baked` under `s`: GGX, and its texels declare
/// their GGX lobes (linear, fit, the engines' rules, toksvig, vmf...; not the Gaussian
/// or SH methods, whose lobes are not GGX's).
pub fn takes_rules(baked: &Baked, s: &Shading) -> bool {
    if s.lobe != Lobe::Ggx {
        return false;
    }
    let eval = baked.method.evaluator(s.alpha);
    let mut par = vec![0.0f32; baked.channels()];
    baked.params(0, 0, 0, &mut par);
    eval.prepare(&par).ggx_lobes().is_some()
}

/// One batch of the pixel reference on the shape: two independent halves of P (each the
/// mean of `h` samples a pixel, `h` even) and of P0, the same samples shaded in the frame
/// at the pixel's centre, and the pixels that are edge pixels in this batch.
pub struct ShapeBatch {
    pub a: Planes,
    pub b: Planes,
    pub a0: Planes,
    pub b0: Planes,
    pub edge: Vec<bool>,
}

/// A batch of `h` samples a pixel in each half (rounded up to even), the halves drawn
/// with `seeds`.
pub fn batch(
    p: &Prepared,
    s: &Shading,
    view: &ShapeView,
    h: usize,
    seeds: (u64, u64),
) -> ShapeBatch {
    let h = h.max(2).next_multiple_of(2);
    // Each call is itself two halves of h / 2: its mean is one half of h samples.
    let ra = shape_reference(p, s, view, h, seeds.0);
    let rb = shape_reference(p, s, view, h, seeds.1);
    let edge = ra
        .edge
        .iter()
        .zip(&rb.edge)
        .map(|(x, y)| x.is_some() || y.is_some())
        .collect();
    ShapeBatch {
        a: ra.image.mean,
        b: rb.image.mean,
        a0: ra.centred.mean,
        b0: rb.centred.mean,
        edge,
    }
}

/// The samples a batch of `h` a half takes in each half.
pub fn batch_samples(h: usize) -> usize {
    h.max(2).next_multiple_of(2)
}

/// The geometric part (curvature's share, MATH.md): rel_rmse(P0 vs P) over `mask`,
/// debiased by P - P0's own halves, from the halves of P (`a`, `b`) and of P0 (`a0`,
/// `b0`).
pub fn geometric_part(a: &Planes, b: &Planes, a0: &Planes, b0: &Planes, mask: &[bool]) -> f64 {
    let diff = |x: &Planes, y: &Planes| {
        let mut d = x.clone();
        d.data.iter_mut().zip(&y.data).for_each(|(p, q)| *p -= q);
        d
    };
    let d = Noisy::from_halves(&diff(a, a0), &diff(b, b0));
    let g = Noisy::from_halves(a, b);
    ndfscope_core::measure::curved::debiased_rel_rms_of_difference(&d, &g, mask).rel_rmse
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndfscope_core::render::Perspective;
    use ndfscope_core::shapes::{Shape, sphere};

    fn setup() -> (Prepared, ShapeView) {
        let p = Prepared::new(
            ndfscope_core::map::open("builtin:flat@64x64", &Default::default()).unwrap(),
        );
        let cam = Perspective {
            width: 40,
            height: 30,
            elevation_deg: 20.0,
            ..Perspective::default()
        };
        let view = ShapeView {
            shape: Shape::new(&sphere::INFO),
            ..ShapeView::plane(cam)
        };
        (p, view)
    }

    /// A batch's halves are the core's reference at the same samples: their mean is
    /// shape_reference's own image of both seeds' samples, and the sphere's silhouette
    /// makes edge pixels (the background) but not every pixel.
    #[test]
    fn a_batch_is_the_cores_reference_in_two_halves() {
        let (p, view) = setup();
        let s = Shading {
            lobe: Lobe::Ggx,
            ..Shading::default()
        };
        let b = batch(&p, &s, &view, 3, (1, 2));
        assert_eq!(batch_samples(3), 4);
        let ra = shape_reference(&p, &s, &view, 4, 1);
        assert_eq!(b.a.data, ra.image.mean.data);
        assert_eq!(b.a0.data, ra.centred.mean.data);
        let edges = b.edge.iter().filter(|e| **e).count();
        assert!(edges > 0 && edges < b.edge.len(), "{edges}");
        let mask: Vec<bool> = b.edge.iter().map(|e| !e).collect();
        let g = geometric_part(&b.a, &b.b, &b.a0, &b.b0, &mask);
        assert!(g.is_finite() && g >= 0.0, "{g}");
    }

    /// Without a rule (or under Blinn-Phong) a pane is the core's method_on_shape; a rule
    /// widens a GGX method's highlight, so the image changes.
    #[test]
    fn a_rule_changes_a_ggx_pane_and_nothing_else() {
        let (p, view) = setup();
        let ggx = Shading {
            lobe: Lobe::Ggx,
            roughness: 0.2,
            ..Shading::default()
        };
        let e = &ndfscope_core::methods::fit::ENTRY;
        let baked = p.bake(
            e.build_for(&Default::default(), ndfscope_core::methods::Base::of(&ggx)),
            &|_| {},
        );
        let plain = method_image(&p, &baked, &ggx, &view, None);
        assert_eq!(plain.data, method_on_shape(&p, &baked, &ggx, &view).data);
        let id = ndfscope_core::rules::gsaa::tokuyoshi21::RULE.id;
        let ruled = method_image(&p, &baked, &ggx, &view, Some(id));
        assert_ne!(plain.data, ruled.data);
        let bp = Shading::default();
        assert_eq!(bp.lobe, Lobe::BlinnPhong);
        let bp_baked = p.bake(
            e.build_for(&Default::default(), ndfscope_core::methods::Base::of(&bp)),
            &|_| {},
        );
        assert_eq!(
            method_image(&p, &bp_baked, &bp, &view, Some(id)).data,
            method_on_shape(&p, &bp_baked, &bp, &view).data
        );
    }
}
