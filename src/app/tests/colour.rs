//! The Colour window (the limitation slide), driven headless.

use crate::app::settings::Settings;
use crate::app::tests::{harness, picture_harness, settle, small_settings, vulkan_setup};
use crate::app::windows::colour::slide_methods;
use egui_kittest::kittest::Queryable;
use ndfscope_core::map::MapSpec;

/// On the builtin tiles (dark grout where the normals tilt) the window shows the truth,
/// the floor, every carrier beside its base and the covariance, with a row of errors per
/// level; each carrier that declares it is closer to the truth than its base at every
/// level above 0, and the floor is exact at level 0 only.
#[test]
fn the_colour_window_measures_every_carrier_against_its_base() {
    let mut h = harness(small_settings());
    settle(&mut h);
    h.state_mut().colour.open = true;
    settle(&mut h);
    let app = h.state();
    let o = match &app.colour.result {
        Some(Ok(o)) => o,
        Some(Err(e)) => panic!("{e}"),
        None => panic!("nothing measured"),
    };
    let methods = slide_methods();
    assert_eq!(o.pictures.len(), 3 + methods.len());
    assert_eq!(o.rows.len(), 1 + methods.len());
    let levels = app.work.level_count();
    for r in &o.rows {
        assert_eq!(r.errors.len(), levels, "{}", r.label);
    }
    assert!(o.rows[0].errors[0] < 1e-6, "the floor is exact at level 0");
    assert!(
        o.rows[0].errors[2] > 1e-3,
        "the tiles' colour follows their relief"
    );
    for (i, m) in methods.iter().enumerate() {
        if !m.info.color.is_some_and(|c| c.below_base) {
            continue;
        }
        let (carrier, base) = (&o.rows[1 + i], &o.rows[i]);
        for k in 1..levels {
            assert!(
                carrier.errors[k] < base.errors[k],
                "{} level {k}: {} against {}",
                m.id(),
                carrier.errors[k],
                base.errors[k]
            );
        }
    }
    assert!(o.covariance_max > 0.0);
    h.get_by_label_contains("Relative RMSE against the coupled ground truth");
    h.get_by_label("covariance");
}

/// Without a colour map the window says so and offers the brick map with its colour.
#[test]
fn without_colour_the_window_offers_the_brick_map() {
    let s = Settings {
        map: MapSpec::builtin("bumps@64x64"),
        ..small_settings()
    };
    let mut h = harness(s);
    settle(&mut h);
    h.state_mut().colour.open = true;
    settle(&mut h);
    assert!(h.state().colour.result.is_none());
    h.get_by_label("Open the brick map with its grey base colour");
}

#[test]
fn snapshot_of_the_colour_window() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut s = small_settings();
    s.level = 2;
    let mut h = picture_harness(s, egui::vec2(1400.0, 1000.0), Some(setup));
    settle(&mut h);
    h.state_mut().colour.open = true;
    settle(&mut h);
    h.remove_cursor();
    h.step();
    h.snapshot("app_colour");
}
