//! The lobe inspector: the texel selected by a click, its footprint on the normal map,
//! the NDF histogram next to each method's NDF, the ground truth's effective specular
//! lobe next to each method's (one colour scale per row), a slice through the peak, a
//! rotatable 3D lobe and the numbers.

use crate::app::jobs::compute::{Inspected, Loaded};
use crate::app::jobs::data::DataId;
use crate::app::widgets;
use egui::{Color32, Rect, Stroke, TextureHandle, TextureOptions, Vec2, pos2, vec2};
use ndfscope_core::methods::METHODS;
use ndfscope_core::render::Prepared;

/// The texel the inspector looks at: a level-0 position and a level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Selection {
    pub pos: [f32; 2],
    pub level: usize,
}

impl Selection {
    /// The texel of the selection at its level ([0, 0] without a map).
    pub fn texel(&self, p: Option<&Prepared>) -> [usize; 2] {
        let Some(p) = p else { return [0, 0] };
        let (mw, mh) = (p.map.width, p.map.height);
        let (w, h) = p.level_size(self.level);
        let f = |pos: f32, n: usize, m: usize| {
            let t = (pos.rem_euclid(m as f32) * n as f32 / m as f32).floor() as usize;
            t.min(n - 1)
        };
        [f(self.pos[0], w, mw), f(self.pos[1], h, mh)]
    }
}

/// Textures made from the latest inspection and the map's thumbnail.
#[derive(Default)]
struct Tex {
    /// The inspection generation the NDF and lobe textures show.
    inspection: Option<u64>,
    /// The map the thumbnail shows.
    thumb_map: Option<DataId>,
    thumb: Option<TextureHandle>,
    ndf: Vec<TextureHandle>,
    lobe: Vec<TextureHandle>,
}

/// The inspector panel: its selection, the 3D view's rotation and its textures.
pub struct Inspector {
    pub open: bool,
    /// Show every method, not only those with a pane (their bakes are made for it).
    pub every_method: bool,
    pub selection: Option<Selection>,
    pub lobe_view: widgets::LobeView,
    tex: Tex,
}

impl Default for Inspector {
    fn default() -> Self {
        Inspector {
            open: false,
            every_method: false,
            selection: None,
            lobe_view: Default::default(),
            tex: Default::default(),
        }
    }
}

fn row_max(rows: &[&[f32]]) -> f32 {
    rows.iter()
        .flat_map(|r| r.iter())
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f32::max)
}

impl Inspector {
    /// `inspection` and its `generation` come from the background work.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        loaded: Option<&Loaded>,
        inspection: Option<&Result<Inspected, String>>,
        generation: u64,
    ) {
        show(self, ui, loaded, inspection, generation)
    }
}

fn show(
    app: &mut Inspector,
    ui: &mut egui::Ui,
    loaded: Option<&Loaded>,
    inspection: Option<&Result<Inspected, String>>,
    generation: u64,
) {
    ui.horizontal(|ui| {
        ui.heading("Lobe inspector");
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            if ui
                .button("close")
                .on_hover_text("fold the inspector away (I or a click on a pane opens it again)")
                .clicked()
            {
                app.open = false;
            }
        });
    });
    let Some(sel) = app.selection else {
        ui.label("Click a pane to inspect the texel under the pointer.");
        return;
    };
    let levels = loaded.map_or(1, |l| l.prepared.level_count());
    let texel = sel.texel(loaded.map(|l| &*l.prepared));
    ui.horizontal_wrapped(|ui| {
        ui.label(format!(
            "Texel ({}, {}) at level {}",
            texel[0], texel[1], sel.level
        ));
        let mut k = sel.level;
        if ui
            .add(egui::Slider::new(&mut k, 0..=levels - 1).text("level"))
            .on_hover_text("the same spot at another MIP level")
            .changed()
            && let Some(s) = &mut app.selection
        {
            s.level = k;
        }
        ui.checkbox(&mut app.every_method, "every method")
            .on_hover_text(
                "show every method, not only those with a pane (the others are baked for it)",
            );
    });
    let ctx = ui.ctx().clone();
    let opts = TextureOptions::NEAREST;
    if let Some(l) = loaded
        && app.tex.thumb_map != Some(l.map_id)
    {
        app.tex.thumb_map = Some(l.map_id);
        app.tex.thumb = Some(ctx.load_texture("thumb", l.thumb.clone(), TextureOptions::LINEAR));
    }
    let insp = match inspection {
        None => {
            ui.spinner();
            return;
        }
        Some(Err(e)) => {
            ui.colored_label(ui.visuals().error_fg_color, e);
            return;
        }
        Some(Ok(i)) => i,
    };
    let i = &insp.inspection;
    let n = i.grid.n;
    if app.tex.inspection != Some(generation) {
        app.tex.inspection = Some(generation);
        let mut ndf_rows: Vec<&[f32]> = vec![&i.histogram];
        ndf_rows.extend(i.methods.iter().map(|m| m.ndf.as_slice()));
        let mut lobe_rows: Vec<&[f32]> = vec![&i.ground_truth_lobe];
        lobe_rows.extend(i.methods.iter().map(|m| m.lobe.as_slice()));
        let (mn, ml) = (row_max(&ndf_rows), row_max(&lobe_rows));
        app.tex.ndf = ndf_rows
            .iter()
            .enumerate()
            .map(|(j, v)| {
                ctx.load_texture(format!("ndf-{j}"), widgets::density_image(v, n, mn), opts)
            })
            .collect();
        app.tex.lobe = lobe_rows
            .iter()
            .enumerate()
            .map(|(j, v)| {
                ctx.load_texture(format!("lobe-{j}"), widgets::density_image(v, n, ml), opts)
            })
            .collect();
    }

    // Footprint on the normal map.
    if let (Some(t), Some(l)) = (&app.tex.thumb, loaded) {
        let (mw, mh) = (l.prepared.map.width as f32, l.prepared.map.height as f32);
        let side = 112.0;
        let size = if mw >= mh {
            vec2(side, side * mh / mw)
        } else {
            vec2(side * mw / mh, side)
        };
        ui.horizontal(|ui| {
            let r = ui.add(egui::Image::new((t.id(), size))).rect;
            let [x0, y0, x1, y1] = i.footprint_rect.map(|v| v as f32);
            let fr = Rect::from_min_max(
                r.min + vec2(x0 / mw * size.x, y0 / mh * size.y),
                r.min + vec2(x1 / mw * size.x, y1 / mh * size.y),
            );
            let fr = fr.expand(if fr.width() < 3.0 { 1.5 } else { 0.0 });
            ui.painter_at(r).rect_stroke(
                fr,
                0.0,
                Stroke::new(1.5, Color32::from_rgb(0, 230, 255)),
                egui::StrokeKind::Outside,
            );
            ui.vertical(|ui| {
                ui.label(format!("footprint: {} texels", i.footprint_count));
                ui.label(format!(
                    "x {}..{}, y {}..{}",
                    i.footprint_rect[0],
                    i.footprint_rect[2],
                    i.footprint_rect[1],
                    i.footprint_rect[3]
                ));
                let m = i.mean_normal;
                ui.label(format!(
                    "mean normal ({:.3}, {:.3}, {:.3})",
                    m[0], m[1], m[2]
                ));
                ui.label(format!("r = |E[n]| = {:.4}", i.r));
                let e = i.covariance_eigenvalues;
                ui.label(format!(
                    "covariance eigenvalues {:.2e}, {:.2e}, {:.2e}",
                    e[0], e[1], e[2]
                ));
            });
        });
    }

    let names: Vec<&str> = insp
        .method_index
        .iter()
        .map(|&j| METHODS[j].info.id)
        .collect();
    lobe_grid(ui, &app.tex, &names);

    // Slice through the ground truth's peak (the grid row holding it).
    let peak = i
        .ground_truth_lobe
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(j, _)| j / n)
        .unwrap_or(n / 2);
    ui.label(egui::RichText::new("Slice through the peak").strong())
        .on_hover_text("f(h) along the row of the hemisphere grid through the ground truth's maximum; x = disk coordinate");
    let line = |v: &[f32]| -> Vec<[f64; 2]> {
        (0..n)
            .filter_map(|cx| {
                let y = v[peak * n + cx];
                y.is_finite()
                    .then(|| [i.grid.cell_centre(cx, peak).x as f64, y as f64])
            })
            .collect()
    };
    let gt_line = line(&i.ground_truth_lobe);
    let method_lines: Vec<(String, Vec<[f64; 2]>)> = i
        .methods
        .iter()
        .zip(&names)
        .map(|(m, name)| (name.to_string(), line(&m.lobe)))
        .collect();
    // The slice and the 3D lobe side by side, together never wider than the panel.
    let gap = ui.spacing().item_spacing.x;
    let side = ((ui.available_width() - gap) * 0.42).clamp(130.0, 190.0);
    let plot_w = (ui.available_width() - side - gap).max(120.0);
    ui.horizontal_top(|ui| {
        ui.vertical(|ui| {
            ui.set_width(plot_w);
            egui_plot::Plot::new("slice")
                .height(side)
                .legend(egui_plot::Legend::default())
                .allow_scroll(false)
                .show(ui, |p| {
                    p.line(
                        egui_plot::Line::new("ground truth", gt_line)
                            .width(2.5)
                            .color(Color32::WHITE),
                    );
                    for (name, pts) in method_lines {
                        p.line(egui_plot::Line::new(name, pts));
                    }
                })
                .response
                .widget_info(|| {
                    egui::WidgetInfo::labeled(egui::Role::Image, true, "slice through the peak")
                });
        });
        ui.vertical(|ui| {
            ui.set_width(side);
            // 3D lobe.
            ui.horizontal(|ui| {
                ui.label(egui::RichText::new("3D lobe").strong());
                let sel_name = match app.lobe_view.which {
                    None => "ground truth",
                    Some(j) => names.get(j).copied().unwrap_or("ground truth"),
                };
                egui::ComboBox::from_id_salt("lobe3d")
                    .width((ui.available_width() - 8.0).max(40.0))
                    .truncate()
                    .selected_text(sel_name)
                    .show_ui(ui, |ui| {
                        ui.selectable_value(&mut app.lobe_view.which, None, "ground truth");
                        for (j, name) in names.iter().enumerate() {
                            ui.selectable_value(&mut app.lobe_view.which, Some(j), *name);
                        }
                    })
                    .response
                    .widget_info(|| {
                        egui::WidgetInfo::labeled(egui::Role::ComboBox, true, "3D lobe shown")
                    });
            });
            let values = match app.lobe_view.which {
                Some(j) if j < i.methods.len() => &i.methods[j].lobe,
                _ => &i.ground_truth_lobe,
            };
            widgets::lobe_3d(ui, &mut app.lobe_view, values, n, side);
        });
    });

    // Numbers.
    ui.label(egui::RichText::new("Numbers").strong());
    ui.label(format!(
        "ground truth: f(h) = {:.4} at the shading half vector",
        i.ground_truth_at_h
    ));
    for (m, name) in i.methods.iter().zip(&names) {
        let st: Vec<String> = m
            .stats
            .iter()
            .map(|s| {
                let v: Vec<String> = s.values.iter().take(6).map(|x| format!("{x:.3}")).collect();
                let more = if s.values.len() > 6 { ", …" } else { "" };
                format!("{} = {}{more}", s.name, v.join(", "))
            })
            .collect();
        ui.add(
            egui::Label::new(format!(
                "{name}: f(h) = {:.4}, D(l) = {:.4}; {}",
                m.specular_at_h,
                m.diffuse_at_l,
                st.join("; ")
            ))
            .wrap(),
        );
    }
}

/// The NDFs (the footprint's histogram, then each method's) above the effective lobes
/// (the ground truth's, then each method's): one column a method, the cells as large as
/// the panel's width allows (at most 72 points), in blocks of at most seven columns.
fn lobe_grid(ui: &mut egui::Ui, tex: &Tex, names: &[&str]) {
    let cols = (names.len() + 1).min(7);
    let label_w = 34.0;
    let spacing = ui.spacing().item_spacing.x;
    let cell =
        ((ui.available_width() - label_w - spacing * cols as f32) / cols as f32).clamp(28.0, 72.0);
    let top = ui.cursor().min;
    ui.label(egui::RichText::new("NDF and effective specular lobe, one scale a row").strong())
        .on_hover_text(
            "top: the density of normals (the footprint's histogram, then each method's NDF); \
             bottom: the effective specular lobe f(h) (the exact ground truth, then each \
             method's). Equal-area projection of the upper hemisphere; √ colour scale \
             shared by each row.",
        );
    let columns: Vec<usize> = (0..=names.len()).collect();
    for (b, block) in columns.chunks(cols).enumerate() {
        egui::Grid::new(("lobe-grid", b))
            .spacing(vec2(spacing, 2.0))
            .show(ui, |ui| {
                ui.label("");
                for &j in block {
                    let cap = if j == 0 { "truth" } else { names[j - 1] };
                    ui.add_sized(
                        vec2(cell, 14.0),
                        egui::Label::new(egui::RichText::new(cap).small()).truncate(),
                    );
                }
                ui.end_row();
                for (row, textures) in [("NDF", &tex.ndf), ("lobe", &tex.lobe)] {
                    ui.add_sized(
                        vec2(label_w, cell),
                        egui::Label::new(egui::RichText::new(row).small()),
                    );
                    for &j in block {
                        match textures.get(j) {
                            Some(t) => ui.add(egui::Image::new((t.id(), Vec2::splat(cell)))),
                            None => {
                                ui.allocate_exact_size(Vec2::splat(cell), egui::Sense::hover())
                                    .1
                            }
                        };
                    }
                    ui.end_row();
                }
            });
    }
    let area = Rect::from_min_max(top, pos2(ui.max_rect().max.x, ui.cursor().min.y));
    ui.interact(
        area,
        ui.scope_id().with("lobe-grid-area"),
        egui::Sense::hover(),
    )
    .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, "lobe grid"));
}
