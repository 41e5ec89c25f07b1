//! The app's shell driven headless: the menu bar lists what it should and shows the
//! shortcuts that work, the toolbar reaches every window in one click at 1024x700, the
//! windows open in the dock beside the panes without covering their labels, and the
//! Shadows window opens at a light that shadows the default map.

use crate::app::NdfApp;
use crate::app::jobs::data::Source;
use crate::app::jobs::shadows::START_ELEVATION;
use crate::app::panels::shell::{
    SC_COLOUR, SC_COST, SC_ENV, SC_HEAT, SC_PARALLAX, SC_SHADOWS, SC_SHIMMER,
};
use crate::app::settings::Settings;
use crate::app::tests::{
    TestApp, harness, label_text, picture_harness, settle, sized_harness, small_settings,
    vulkan_setup,
};
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use ndfscope_core::lobes::Shading;
use ndfscope_core::methods::METHODS;

/// Whether a window is open.
type IsOpen = fn(&NdfApp) -> bool;

/// A menu's items: each one's text and its shortcut.
type Items = Vec<(&'static str, Option<egui::KeyboardShortcut>)>;

/// The toolbar's toggles, with the flag of the window each shows.
fn toolbar_windows() -> Vec<(&'static str, IsOpen)> {
    vec![
        ("Inspector", |a| a.inspector.open),
        ("Error plot", |a| a.plot.open),
        ("Cost curve", |a| a.cost.open),
        ("Shadows", |a| a.shadows.open),
        ("Colour", |a| a.colour.open),
        ("Environment", |a| a.env.open),
        ("Shimmer", |a| a.shimmer.open),
        ("Parallax", |a| a.parallax.open),
        ("Shortcuts", |a| a.help.open),
    ]
}

/// The toolbar's toggle labelled `label` (a toggle: a node with a toggled state, which
/// the dock's headings of the same name are not).
fn toggle<'h>(h: &'h Harness<'_, TestApp>, label: &'h str) -> egui_kittest::Node<'h> {
    h.query_all_by_label(label)
        .find(|n| n.accesskit_node().toggled().is_some())
        .unwrap_or_else(|| panic!("no toggle labelled {label}"))
}

/// The labels of the items shown now that start with `text` (a menu item's label is
/// its text, then its shortcut).
fn items(h: &Harness<'_, TestApp>, text: &str) -> Vec<String> {
    h.query_all_by_label_contains(text)
        .map(|n| n.accesskit_node().label().unwrap_or_default().to_string())
        .filter(|l| l.starts_with(text))
        .collect()
}

/// Open the menu `name` (a click on the menu bar's button).
fn open_menu(h: &mut Harness<'_, TestApp>, name: &str) {
    // The menu bar's button: the topmost node of the name (the side panel has a "View"
    // heading).
    h.query_all_by_label(name)
        .min_by(|a, b| a.rect().top().total_cmp(&b.rect().top()))
        .unwrap_or_else(|| panic!("no menu {name}"))
        .click();
    h.step();
    h.step();
}

fn close_menu(h: &mut Harness<'_, TestApp>) {
    h.key_press(egui::Key::Escape);
    h.step();
    h.step();
}

/// At 1024x700 every window's toggle is on the screen, and one click opens its window
/// (the dock's windows with their header); a second click closes it.
#[test]
fn every_window_is_one_click_away_at_1024x700() {
    let size = egui::vec2(1024.0, 700.0);
    let mut h = sized_harness(small_settings(), size);
    settle(&mut h);
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, size);
    for (label, open) in toolbar_windows() {
        let r = toggle(&h, label).rect();
        assert!(
            screen.contains_rect(r),
            "{label} at {r:?} is off the screen"
        );
        assert!(!open(h.state()), "{label} starts closed");
        toggle(&h, label).click();
        h.step();
        h.step();
        assert!(open(h.state()), "one click opens {label}");
        toggle(&h, label).click();
        h.step();
        h.step();
        assert!(!open(h.state()), "a second click closes {label}");
    }
    // The dock's windows show under their header, with a close button.
    toggle(&h, "Environment").click();
    h.step();
    h.step();
    h.get_by_label("Environment light");
    h.get_by_label("close Environment light").click();
    h.step();
    assert!(!h.state().env.open);
}

/// Each menu lists its items, each item with a shortcut shows it.
#[test]
fn each_menu_lists_its_items() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let ctx = h.ctx.clone();
    let shortcut = |s: &egui::KeyboardShortcut| crate::app::panels::shell::shortcut_text(&ctx, s);
    use crate::app::panels::shell as sc;
    let menus: [(&str, Items); 4] = [
        (
            "File",
            vec![
                ("Open…", Some(sc::SC_OPEN)),
                ("Open recent", None),
                ("Colour map…", None),
                ("Roughness map…", None),
                ("Height map…", None),
                ("Save PNG", Some(sc::SC_SAVE)),
                ("Save EXR", Some(sc::SC_EXR)),
                ("Export for engine…", Some(sc::SC_EXPORT)),
                ("Quit", Some(sc::SC_QUIT)),
            ],
        ),
        (
            "View",
            vec![
                ("Texel-aligned", Some(sc::SC_VIEW)),
                ("Perspective", Some(sc::SC_VIEW)),
                ("Shape", None),
                ("Coarser MIP level", Some(sc::SC_NEXT)),
                ("Finer MIP level", Some(sc::SC_PREV)),
                ("Play", Some(sc::SC_PLAY)),
                ("Previous frame", Some(sc::SC_FRAME_PREV)),
                ("Next frame", Some(sc::SC_FRAME_NEXT)),
                ("Camera path", None),
                ("Error heatmaps", Some(sc::SC_HEAT)),
                ("Aspect", None),
                ("Draw panes on the GPU", None),
            ],
        ),
        (
            "Windows",
            vec![
                ("Inspector", Some(sc::SC_INSPECTOR)),
                ("Error plot", Some(sc::SC_PLOT)),
                ("Cost curve", Some(sc::SC_COST)),
                ("Shadows", Some(sc::SC_SHADOWS)),
                ("Colour", Some(sc::SC_COLOUR)),
                ("Environment", Some(sc::SC_ENV)),
                ("Shimmer", Some(sc::SC_SHIMMER)),
                ("Parallax", Some(sc::SC_PARALLAX)),
            ],
        ),
        ("Help", vec![("Shortcuts", Some(sc::SC_HELP))]),
    ];
    for (menu, want) in menus {
        let before: Vec<usize> = want.iter().map(|(t, _)| items(&h, t).len()).collect();
        open_menu(&mut h, menu);
        for ((text, key), n) in want.iter().zip(before) {
            let now = items(&h, text);
            assert_eq!(now.len(), n + 1, "{menu} lists {text} once: {now:?}");
            if let Some(k) = key {
                let full = format!("{text} {}", shortcut(k));
                assert!(now.contains(&full), "{menu}: {now:?} has no '{full}'");
            }
        }
        if menu == "Help" {
            // One item per method, each opening its explanation.
            for m in METHODS {
                assert!(
                    h.query_all_by_label(m.info.name).count() >= 1,
                    "Help lists no {}",
                    m.info.name
                );
            }
            let last = METHODS.len() - 1;
            let name = METHODS[last].info.name;
            let n = h.query_all_by_label(name).count();
            // The menu's item, a button (the side panel's pane of the name is a
            // checkbox).
            h.query_all_by_label(name)
                .find(|n| n.accesskit_node().role() == egui::accesskit::Role::Button)
                .expect("the method's menu item")
                .click();
            h.step();
            h.step();
            assert_eq!(h.state().method_info.method, Some(last));
            // Its explanation is in the dock, under its name.
            assert!(h.query_all_by_label(name).count() >= n.min(2));
            h.get_by_label(&format!("close {name}")).click();
            h.step();
            assert_eq!(h.state().method_info.method, None);
        } else {
            close_menu(&mut h);
        }
    }
}

/// The shortcut a menu item shows does what the item does: each window's key from the
/// Windows menu, and the heatmaps' from the View menu, read back from the item's text.
#[test]
fn the_shortcuts_the_menus_show_work() {
    let mut h = harness(small_settings());
    settle(&mut h);
    let windows: [(&str, egui::KeyboardShortcut, IsOpen); 6] = [
        ("Cost curve", SC_COST, |a| a.cost.open),
        ("Shadows", SC_SHADOWS, |a| a.shadows.open),
        ("Colour", SC_COLOUR, |a| a.colour.open),
        ("Environment", SC_ENV, |a| a.env.open),
        ("Shimmer", SC_SHIMMER, |a| a.shimmer.open),
        ("Parallax", SC_PARALLAX, |a| a.parallax.open),
    ];
    for (text, sc, open) in windows {
        open_menu(&mut h, "Windows");
        let shown = items(&h, text)
            .into_iter()
            .find_map(|l| l.strip_prefix(&format!("{text} ")).map(str::to_string))
            .unwrap_or_else(|| panic!("no shortcut shown for {text}"));
        close_menu(&mut h);
        let key = egui::Key::from_name(&shown).unwrap_or_else(|| panic!("'{shown}' is a key"));
        assert_eq!(key, sc.logical_key);
        assert!(!open(h.state()));
        h.key_press(key);
        h.step();
        h.step();
        assert!(open(h.state()), "{shown} opens {text}");
        h.key_press(key);
        h.step();
        assert!(!open(h.state()), "{shown} closes {text}");
    }
    open_menu(&mut h, "View");
    let shown = items(&h, "Error heatmaps")
        .into_iter()
        .find_map(|l| l.strip_prefix("Error heatmaps ").map(str::to_string))
        .expect("the heatmaps' shortcut");
    close_menu(&mut h);
    assert_eq!(egui::Key::from_name(&shown), Some(SC_HEAT.logical_key));
    assert!(!h.state().settings.heatmap);
    h.key_press(SC_HEAT.logical_key);
    h.step();
    assert!(h.state().settings.heatmap);
    // And the menu item does the same.
    open_menu(&mut h, "View");
    h.get_by_label_contains("Error heatmaps ").click();
    h.step();
    assert!(!h.state().settings.heatmap);
    // Ctrl+Shift+E opens the engine export (Ctrl+E alone saves the EXR).
    h.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::E,
    );
    h.step();
    h.step();
    assert!(h.state().export_dialog.open);
    h.get_by_label("Export for engine");
}

/// On the default map with the default light (60 degrees: nothing in shadow), the
/// Shadows window opens at a grazing light: part of the bricks in shadow and a large
/// independence floor; the light can go back.
#[test]
fn the_shadows_window_opens_where_the_relief_shadows_itself() {
    let settings = Settings {
        reference_cap: 128,
        ..Default::default()
    };
    assert_eq!(settings.shading.light, Shading::default().light);
    let mut h = harness(settings);
    settle(&mut h);
    toggle(&h, "Shadows").click();
    settle(&mut h);
    let app = h.state();
    let l = app.settings.shading.light;
    let e = l.z.asin().to_degrees();
    assert!((e - START_ELEVATION).abs() < 1e-3, "{e}");
    let d = Shading::default().light;
    assert!(
        (l.y.atan2(l.x) - d.y.atan2(d.x)).abs() < 1e-5,
        "the azimuth stays"
    );
    let o = match &app.shadows.result {
        Some(Ok(o)) => o,
        Some(Err(e)) => panic!("{e}"),
        None => panic!("no shadows measured"),
    };
    assert_eq!(o.key.figures.shading.light, l);
    let f = &o.figures;
    assert!(f.lit_fraction < 0.95, "lit {}", f.lit_fraction);
    assert!(f.independence_floor > 0.1, "floor {}", f.independence_floor);
    h.get_by_label_contains(&format!("lit fraction {:.3}", f.lit_fraction));
    h.get_by_label("back to 60°").click();
    h.step();
    h.step();
    assert_eq!(h.state().settings.shading.light, d);
}

/// The window to open in the dock and check: the Shadows window on the first view.
fn first_view_with_shadows(setup: Option<egui_wgpu::WgpuSetup>) -> Harness<'static, TestApp> {
    let settings = Settings {
        reference_cap: 128,
        ..Default::default()
    };
    let mut h = picture_harness(settings, egui::vec2(1280.0, 800.0), setup);
    settle(&mut h);
    toggle(&h, "Shadows").click();
    settle(&mut h);
    h
}

/// At 1280x800 a window opens docked beside the panes: every pane's label is whole on
/// the screen, left of the dock, and no floating window covers it.
#[test]
fn a_window_leaves_the_pane_labels_visible_at_1280x800() {
    let h = first_view_with_shadows(None);
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 800.0));
    let dock = h
        .query_all_by_label("Shadows")
        .find(|n| n.accesskit_node().toggled().is_none())
        .expect("the dock's header")
        .rect();
    let windows: Vec<egui::Rect> = h.ctx.memory(|m| {
        m.areas()
            .visible_layer_ids()
            .into_iter()
            .filter(|l| l.order == egui::Order::Middle)
            .filter_map(|l| m.area_rect(l.id))
            .collect()
    });
    let mut names: Vec<&str> = h
        .state()
        .settings
        .pane_sources()
        .iter()
        .map(|s| s.name())
        .collect();
    names.push(Source::GroundTruth.name());
    for name in names {
        let r = h.get_by_label_contains(&format!(" — {name}")).rect();
        assert!(screen.contains_rect(r), "{name}: {r:?}");
        assert!(
            r.right() <= dock.left(),
            "{name}'s label {r:?} under the dock {dock:?}"
        );
        for w in &windows {
            assert!(
                !w.intersects(r),
                "a window {w:?} covers {name}'s label {r:?}"
            );
        }
        assert!(label_text(&h, name).contains(" — "));
    }
}

#[test]
fn snapshot_of_a_docked_window_at_1280x800() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut h = first_view_with_shadows(Some(setup));
    h.remove_cursor();
    h.step();
    h.snapshot("app_dock_1280x800");
}

/// The menu bar (its File menu open, with the shortcuts) and the toolbar at 1024x700.
#[test]
fn snapshot_of_the_menu_bar_and_toolbar_at_1024x700() {
    let Some(setup) = vulkan_setup() else {
        ndfscope_core::skip::skip("no software Vulkan adapter (lavapipe) for the snapshot");
        return;
    };
    let mut h = picture_harness(small_settings(), egui::vec2(1024.0, 700.0), Some(setup));
    settle(&mut h);
    open_menu(&mut h, "File");
    h.remove_cursor();
    h.step();
    h.snapshot("app_menu_1024x700");
}
