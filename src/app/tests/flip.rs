//! FLIP in the texel-aligned view's labels (settings.flip): off by default; on, every
//! method pane's label gives the FLIP that src/cli/flip.rs computes of the pane's own
//! image against the ground truth's, both tone-mapped as shown.

use crate::app::jobs::data::Source;
use crate::app::settings::default_panes;
use crate::app::tests::{harness, label_text, settle, small_settings};

#[test]
fn flip_is_in_the_labels_when_asked_for() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let first = default_panes().next().expect("a default pane").info.name;
    assert!(!label_text(&h, first).contains("FLIP"), "off by default");
    h.state_mut().settings.flip = true;
    settle(&mut h);
    let app = h.state();
    let r = app.work.rendered.as_ref().expect("rendered");
    let gt = r
        .panes
        .iter()
        .find(|p| p.source == Source::GroundTruth)
        .and_then(|p| p.planes.clone())
        .expect("the ground truth's image");
    let exposure = app.settings.exposure;
    let reference = crate::cli::flip::ldr(&gt, exposure);
    let mut methods = 0;
    for p in &r.panes {
        let Source::Method(_) = p.source else {
            assert!(p.flip.is_none(), "the ground truth has no FLIP of its own");
            continue;
        };
        let f = p.flip.expect("a method pane's FLIP");
        let img = p.planes.as_ref().expect("the pane's image");
        let map = crate::cli::flip::error_map(
            &reference,
            &crate::cli::flip::ldr(img, exposure),
            img.width,
            img.height,
        );
        assert_eq!(f, crate::cli::flip::mean(&map, None), "{}", p.source.name());
        assert!((0.0..=1.0).contains(&f));
        let text = label_text(&h, p.source.name());
        assert!(text.contains(&format!("FLIP {f:.3}")), "{text}");
        methods += 1;
    }
    assert_eq!(methods, 3);
    // At level 1 of the tiles some default method differs visibly from the truth.
    let worst = r.panes.iter().filter_map(|p| p.flip).fold(0.0, f64::max);
    assert!(worst > 0.0, "every FLIP is 0");
}
