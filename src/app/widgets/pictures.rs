//! A row of labelled pictures made in the background (the Colour and Environment
//! windows): tone-mapped radiance or heatmaps, each with a label and a tooltip, loaded
//! as textures once per result.

use crate::app::jobs::data::DataId;
use egui::{ColorImage, RichText};
pub use ndfscope_core::export::color::auto_exposure;
use ndfscope_core::export::color::tonemap_rgb;
use ndfscope_core::planes::Planes;

/// One picture with its label and what it shows.
#[derive(Clone)]
pub struct Picture {
    pub label: String,
    pub tip: String,
    pub image: ColorImage,
}

impl Picture {
    /// A radiance image tone-mapped at `exposure` stops.
    pub fn radiance(img: &Planes, exposure: f32, label: &str, tip: impl Into<String>) -> Self {
        Picture {
            label: label.to_string(),
            tip: tip.into(),
            image: ColorImage::from_rgb([img.width, img.height], &tonemap_rgb(&img.data, exposure)),
        }
    }
}

/// The textures of one result's pictures, remade when the result changes.
#[derive(Default)]
pub struct Textures(Option<(DataId, Vec<egui::TextureHandle>)>);

impl Textures {
    /// `pictures` of result `id` in rows of `per_row`, each `aspect` wide per unit of
    /// height.
    pub fn row(
        &mut self,
        ui: &mut egui::Ui,
        name: &str,
        id: DataId,
        pictures: &[Picture],
        per_row: usize,
        aspect: f32,
    ) {
        if self.0.as_ref().is_none_or(|(i, _)| *i != id) {
            let tex = pictures
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    ui.ctx().load_texture(
                        format!("{name}-{i}"),
                        p.image.clone(),
                        egui::TextureOptions::NEAREST,
                    )
                })
                .collect();
            self.0 = Some((id, tex));
        }
        let Some((_, tex)) = &self.0 else { return };
        let n = per_row.max(1) as f32;
        let side = ((ui.available_width() - 8.0 * n) / n).clamp(48.0, 150.0);
        for (chunk, texs) in pictures
            .chunks(per_row.max(1))
            .zip(tex.chunks(per_row.max(1)))
        {
            ui.horizontal(|ui| {
                for (p, t) in chunk.iter().zip(texs) {
                    ui.vertical(|ui| {
                        ui.set_width(side * aspect);
                        ui.add(
                            egui::Image::new(t).fit_to_exact_size(egui::vec2(side * aspect, side)),
                        )
                        .on_hover_text(&p.tip);
                        ui.label(RichText::new(&p.label).small());
                    });
                }
            });
        }
    }
}
