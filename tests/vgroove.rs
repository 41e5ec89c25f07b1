//! Two-normal footprints, the V-groove of Han et al. (MATH.md): the ground truth has two
//! peaks; linear one sharp peak between them; lean one elongated lobe; vmf with K >= 2
//! two; the 3D Gaussian, whose centre lies inside the sphere, shows two on the sphere.

use glam::Vec3;
use ndfscope_core::lobes::Shading;
use ndfscope_core::map::{NormalMap, Surface};
use ndfscope_core::measure::inspect::{HemiGrid, inspect};
use ndfscope_core::methods::vmf::VMF_LOBES;
use ndfscope_core::methods::{METHODS, MethodSettings, VGroove};
use ndfscope_core::render::Prepared;

/// Columns alternate between facets tilted +-30 degrees about y.
fn vgroove() -> (NormalMap, Vec3, Vec3) {
    let t = 30f32.to_radians();
    let a = Vec3::new(t.sin(), 0.0, t.cos());
    let b = Vec3::new(-t.sin(), 0.0, t.cos());
    let raw = (0..16 * 16)
        .map(|i| if (i % 16) % 2 == 0 { a } else { b })
        .collect();
    (
        NormalMap::from_normals(16, 16, raw, "vgroove", "test"),
        a,
        b,
    )
}

#[test]
fn vgroove_peaks() {
    let (map, a, b) = vgroove();
    let p = Prepared::new(Surface {
        normals: map,
        albedo: None,
        roughness: None,
    });
    let settings = MethodSettings::with(&VMF_LOBES, 2);
    let bakes: Vec<_> = METHODS
        .iter()
        .map(|e| p.bake((e.make)(&settings), &|_| {}))
        .collect();
    let refs: Vec<_> = bakes.iter().collect();
    let s = Shading {
        alpha: 512.0,
        ..Shading::default()
    };
    let ins = inspect(&p, &refs, &s, 1, 0, 0, HemiGrid::new(32)).unwrap();
    assert_eq!(ins.footprint_count, 4);
    // The footprint NDF: two cells, half the weight each.
    let cells: Vec<f32> = ins.histogram.iter().copied().filter(|v| *v > 0.0).collect();
    assert_eq!(cells.len(), 2, "{cells:?}");
    assert!((cells[0] - cells[1]).abs() < 1e-3 * cells[0]);

    let mid = Vec3::Z;
    // Ground truth: two peaks, nothing between.
    let gt = |h: Vec3| -> f32 {
        [a, b]
            .iter()
            .map(|n| 0.5 * ndfscope_core::lobes::brdf::blinn_phong(n.dot(h), 512.0))
            .sum()
    };
    assert!(gt(a) > 100.0 * gt(mid).max(1e-9));
    for (e, baked) in METHODS.iter().zip(&bakes) {
        let eval = baked.method.evaluator(512.0);
        let mut par = vec![0.0; baked.channels()];
        baked.params(1, 0, 0, &mut par);
        let f = |h: Vec3| eval.specular(&par, h);
        let (fa, fb, fm) = (f(a), f(b), f(mid));
        let two_peaks = fa > fm && fb > fm && (fa - fb).abs() < 0.01 * fa.max(1e-6);
        let sway = |axis: Vec3| f((mid + axis * 15f32.to_radians().tan()).normalize());
        match e.info.expect.vgroove {
            // One sharp peak between the facets, where the ground truth is dark.
            VGroove::OnePeakBetween => {
                assert!(fm > fa && fm > fb, "{}: {fa} {fb} {fm}", e.id())
            }
            // One lobe, elongated across the groove (x) rather than along it (y).
            VGroove::ElongatedAcross => {
                assert!(fm >= fa && fm >= fb, "{}: {fa} {fb} {fm}", e.id());
                assert!(
                    sway(Vec3::X) > 10.0 * sway(Vec3::Y),
                    "lean: {} {}",
                    sway(Vec3::X),
                    sway(Vec3::Y)
                );
            }
            // Two lobes, at the facets, as the ground truth.
            VGroove::TwoPeaks => assert!(two_peaks, "{}: {fa} {fb} {fm}", e.id()),
            // Order 7 cannot resolve exponent 512: it must at least stay symmetric.
            VGroove::Symmetric => assert!(
                (fa - fb).abs() <= 1e-3 * fa.abs().max(1e-3),
                "{}: {fa} {fb}",
                e.id()
            ),
        }
    }
}
