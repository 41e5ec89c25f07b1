//! Lessons (a part of the app itself: each step sets NdfApp's state): the argument of the survey this tool follows, one step at a time. Each step
//! sets the app's state (map, view, panes, windows, playback, light) and shows a short
//! text that says what to look at, with Back and Next, in a strip above the panes.

use super::NdfApp;
use crate::app::settings::{Orbit, ShapeSettings, ViewMode};
use crate::app::windows::colour::{BRICK_COLOR, BRICK_NORMAL};
use egui::RichText;
use ndfscope_core::lobes::{Lobe, Shading};
use ndfscope_core::map::MapSpec;
use ndfscope_core::methods::{Base, fit, gaussian, linear, sh, vmf};
use ndfscope_core::render::paths::PathKind;
use ndfscope_core::rules::gsaa::tokuyoshi21;
use ndfscope_core::shapes::sphere;

/// One step: its title, its text, and what it sets.
pub struct Step {
    pub title: &'static str,
    pub text: &'static str,
    apply: fn(&mut NdfApp),
}

/// The shipped brick wall (the app's default map).
fn bricks(app: &mut NdfApp) {
    let (spec, _) = crate::app::settings::default_map();
    if app.settings.map != spec {
        app.open_spec(spec);
    }
}

/// The builtin V-grooves: every footprint holds exactly two facet normals.
fn vgrooves(app: &mut NdfApp) {
    let spec = MapSpec::new("builtin:vgrooves@256x256");
    if app.settings.map.spec != spec.spec {
        app.open_spec(spec);
    }
}

/// The 2k brick map with its grey base colour (mortar lighter than the bricks).
fn coloured_bricks(app: &mut NdfApp) {
    let mut spec = MapSpec::new(BRICK_NORMAL);
    spec.color = Some(BRICK_COLOR.into());
    spec.options.directx = true;
    if app.settings.map != spec {
        app.open_spec(spec);
    }
}

/// The builtin flat map: every normal the surface's own (the plain case of a shape).
fn flat(app: &mut NdfApp) {
    let spec = MapSpec::new("builtin:flat@256x256");
    if app.settings.map.spec != spec.spec {
        app.open_spec(spec);
    }
}

/// Set the shading's lobe and roughness, re-baking what they change.
fn lobe(app: &mut NdfApp, lobe: Lobe, roughness: f32) {
    let s = &mut app.settings.shading;
    if (s.lobe, s.roughness) != (lobe, roughness) {
        s.lobe = lobe;
        s.roughness = roughness;
        let base = Base::of(&app.settings.shading);
        app.work.rebake(&app.settings.methods, base);
    }
}

/// Show these methods' panes (and the reference's), no other.
fn panes(app: &mut NdfApp, ids: &[&str]) {
    app.settings.shown = ids.iter().map(|s| s.to_string()).collect();
    app.settings.show_ground_truth = true;
}

/// Close every window, pause, put the light, the specular and the lobe back where they
/// start, and the perspective view back on the plane.
fn reset(app: &mut NdfApp) {
    app.inspector.open = false;
    app.plot.open = false;
    app.cost.open = false;
    app.shadows.open = false;
    app.parallax.open = false;
    app.colour.open = false;
    app.env.open = false;
    app.shimmer.open = false;
    app.settings.motion.playing = false;
    app.settings.motion.frame = 0;
    let d = Shading::default();
    app.settings.shading.light = d.light;
    app.settings.shading.view = d.view;
    app.parallax.relief = crate::app::jobs::parallax::DEFAULT_RELIEF;
    app.settings.shading.kd = d.kd;
    app.settings.shading.ks = d.ks;
    lobe(app, d.lobe, d.roughness);
    // (The mesh read, if any, stays for View > Shape.)
    let sh = &mut app.settings.shape;
    *sh = ShapeSettings {
        mesh: sh.mesh.take(),
        loaded: sh.loaded.take(),
        ..ShapeSettings::default()
    };
}

/// The view's elevation of the parallax step, degrees: grazing, where the bricks'
/// relief hides and shifts most of what a pixel shows (docs/parallax.md's 15 degrees).
pub const LESSON_VIEW_ELEVATION: f32 = 15.0;

/// The steps, in the order of the argument.
pub static STEPS: [Step; 11] = [
    Step {
        title: "1. Aliasing in motion",
        text: "The brick wall slides under the camera. Look at linear MIP (averaged \
               normals) beside the supersampled reference: far away its highlights \
               flicker and crawl from frame to frame, and the distant wall is too dark. \
               That is aliasing, and it is what a still picture hides.",
        apply: |app| {
            reset(app);
            bricks(app);
            app.settings.view = ViewMode::Perspective;
            panes(app, &[linear::INFO.id]);
            app.settings.motion.set_kind(PathKind::Pan);
            app.settings.motion.playing = true;
        },
    },
    Step {
        title: "2. Supersampling works, but it is slow",
        text: "The cost curve: supersampling's error falls as samples are added (each \
               point is N samples a pixel, and its time). It always converges, which is \
               why it is the reference; but a clean distant wall needs hundreds of \
               samples a pixel. Each method is a point: how many samples it is worth, \
               in one lookup.",
        apply: |app| {
            reset(app);
            bricks(app);
            app.settings.view = ViewMode::Perspective;
            panes(app, &[linear::INFO.id, gaussian::INFO.id]);
            app.cost.open = true;
        },
    },
    Step {
        title: "3. Colour MIPs are linear",
        text: "Pure diffuse light on the brick map with its colour, level 3: linear MIP \
               and the ground truth agree to a few percent (the labels). The albedo enters \
               the shading linearly, so its MIP is right: averaging is what a colour map \
               needs.",
        apply: |app| {
            reset(app);
            coloured_bricks(app);
            app.settings.view = ViewMode::TexelAligned;
            app.settings.level = 3;
            app.settings.shading.kd = 1.0;
            app.settings.shading.ks = 0.0;
            panes(app, &[linear::INFO.id]);
        },
    },
    Step {
        title: "4. Normal MIPs are not",
        text: "V-grooves: each footprint holds two facet normals. Their average points \
               straight up, between the facets, where no facet is: linear MIP's pane is \
               lit where the ground truth's is dark. The inspector shows the texel's two \
               normals and the true lobe (two peaks) beside linear MIP's (one, between).",
        apply: |app| {
            reset(app);
            vgrooves(app);
            app.settings.view = ViewMode::TexelAligned;
            app.settings.level = 5;
            panes(app, &[linear::INFO.id]);
            inspect_vgrooves(app, [128.0, 128.0], 5);
        },
    },
    Step {
        title: "5. The NDF",
        text: "What the pixel needs is not one normal but the distribution of the normals \
               under it (the NDF, the inspector's histogram). Shading is the NDF seen \
               through the lobe, and a distribution filters linearly: average the \
               distributions, not the normals.",
        apply: |app| {
            reset(app);
            vgrooves(app);
            app.settings.view = ViewMode::TexelAligned;
            app.settings.level = 3;
            panes(app, &[linear::INFO.id]);
            inspect_vgrooves(app, [128.0, 128.0], 3);
            app.plot.open = true;
        },
    },
    Step {
        title: "6. The 3D Gaussian",
        text: "Olano & North store the first and second moments of the normals (9 \
               numbers), which filter linearly, and shade a Gaussian of normals. On the \
               V-grooves its NDF has the two peaks; look at its pane and its lobe in the \
               inspector beside linear MIP's.",
        apply: |app| {
            reset(app);
            vgrooves(app);
            app.settings.view = ViewMode::TexelAligned;
            app.settings.level = 5;
            panes(app, &[linear::INFO.id, gaussian::INFO.id]);
            inspect_vgrooves(app, [128.0, 128.0], 5);
        },
    },
    Step {
        title: "7. Spherical harmonics",
        text: "Han et al. project the NDF on spherical harmonics: any smooth \
               distribution, filtered exactly. A sharp lobe needs many bands: at order 7 \
               a shiny material rings and spreads (the brick wall's SH pane); a rough one \
               is right.",
        apply: |app| {
            reset(app);
            bricks(app);
            app.settings.view = ViewMode::Perspective;
            panes(app, &[gaussian::INFO.id, sh::INFO.id]);
        },
    },
    Step {
        title: "8. The limits: colour that follows the normals",
        text: "Every method filters colour on its own and shading on its own, then \
               multiplies. Where colour follows the relief (a lighter mortar on the \
               joints' walls) the mean of the product is not the product of the means: \
               the Colour window's independent floor, which no such method can beat, and \
               the methods that carry colour with the normals.",
        apply: |app| {
            reset(app);
            coloured_bricks(app);
            app.settings.view = ViewMode::TexelAligned;
            app.settings.level = 3;
            app.colour.open = true;
        },
    },
    Step {
        title: "9. Horizon and shadow maps",
        text: "Under a grazing light the relief shadows itself. Visibility does not filter \
               linearly either: horizon maps and shadow maps against the true lit fraction, \
               and the independence floor that filtering visibility apart from shading \
               leaves however good the visibility.",
        apply: |app| {
            reset(app);
            bricks(app);
            app.settings.view = ViewMode::TexelAligned;
            app.settings.level = 2;
            app.shadows.open = true;
        },
    },
    Step {
        title: "10. Curvature's share",
        text: "A flat map on a sphere under a GGX light: every texel's normal is the \
               surface's own, so no MIP changes anything, yet each pixel sees a patch whose \
               normal turns, and its highlight spreads. That is the geometric part (the \
               reference's tooltip: the same samples shaded in the frame at the pixel's \
               centre, against the truth). Engines widen the roughness for it from screen \
               derivatives of the normal (geometric specular AA): Fit's pane has \
               gsaa-tokuyoshi21 (alpha'^2 = alpha^2 + S / 2 pi), linear MIP none; compare \
               their total errors, and try the other rules in the side panel.",
        apply: |app| {
            reset(app);
            lobe(app, Lobe::Ggx, 0.2);
            flat(app);
            crate::app::panels::shape::choose(&mut app.settings, &sphere::INFO);
            app.settings.shape.orbit = Orbit::default();
            panes(app, &[linear::INFO.id, fit::INFO.id]);
            app.settings
                .shape
                .set_rule_of(fit::INFO.id, Some(Some(tokuyoshi21::RULE.id.into())));
        },
    },
    Step {
        title: "11. Parallax: what no NDF removes",
        text: "Seen at a grazing angle (here 15 degrees) a real relief hides its own far \
               side and the texture slides with the height. Every method shades the flat \
               base plane with the NDF of its area. The Parallax window marches each ray \
               from the eye over the bricks' heights: its floor, GT against that truth, is \
               the error of exact shading at the base points, and no NDF removes it. The \
               parallax methods move the point read (their coordinate error falls) yet \
               barely change the error: on the bricks masking (which) outweighs parallax \
               (where). Sweep the view's elevation, or the relief down to 0 (today).",
        apply: |app| {
            reset(app);
            bricks(app);
            app.settings.view = ViewMode::TexelAligned;
            app.settings.level = 3;
            let v = app.settings.shading.view;
            app.settings.shading.view =
                crate::app::windows::parallax::with_elevation(v, LESSON_VIEW_ELEVATION);
            panes(app, &[linear::INFO.id, gaussian::INFO.id, vmf::INFO.id]);
            app.parallax.open = true;
        },
    },
];

/// Which step is shown (None: no lesson).
#[derive(Default)]
pub struct Lessons {
    pub step: Option<usize>,
    /// A texel to inspect once the step's map has loaded: (its spec, position, level).
    pending: Option<(String, [f32; 2], usize)>,
}

/// Inspect the texel at `pos` of level `level` of the V-grooves, once they are loaded.
fn inspect_vgrooves(app: &mut NdfApp, pos: [f32; 2], level: usize) {
    app.lessons.pending = Some(("builtin:vgrooves@256x256".into(), pos, level));
    app.inspector.open = true;
}

impl NdfApp {
    /// Go to lesson step `i` (clamped): set the app's state and show its text.
    pub fn lesson(&mut self, i: usize) {
        let i = i.min(STEPS.len() - 1);
        (STEPS[i].apply)(self);
        self.lessons.step = Some(i);
    }
}

/// The strip above the panes with the step's title, its text, Back, Next and Close.
pub fn strip(app: &mut NdfApp, ui: &mut egui::Ui) {
    if let Some((spec, pos, level)) = app.lessons.pending.clone()
        && app
            .work
            .loaded
            .as_ref()
            .is_some_and(|l| l.spec.spec == spec)
    {
        app.select(pos, level);
        app.lessons.pending = None;
    }
    let Some(i) = app.lessons.step else {
        return;
    };
    let mut go = None;
    let mut close = false;
    egui::Panel::top("lesson").show(ui, |ui| {
        ui.horizontal(|ui| {
            ui.label(RichText::new(STEPS[i].title).strong());
            ui.label(format!("({} of {})", i + 1, STEPS.len()));
            if ui.add_enabled(i > 0, egui::Button::new("Back")).clicked() {
                go = Some(i - 1);
            }
            if ui
                .add_enabled(i + 1 < STEPS.len(), egui::Button::new("Next"))
                .clicked()
            {
                go = Some(i + 1);
            }
            if ui.button("Close").clicked() {
                close = true;
            }
        });
        ui.label(STEPS[i].text);
    });
    if let Some(j) = go {
        app.lesson(j);
    }
    if close {
        app.lessons.step = None;
    }
}
