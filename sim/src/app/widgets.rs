//! Small egui and bevy helpers the panels share: an ordered list with up, down and delete
//! buttons (markers, pins), and a photo from the twin as a bevy image.

use bevy::asset::RenderAssetUsages;
use bevy::prelude::*;
use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat};
use bevy_egui::egui;

/// What the user did to an ordered list (markers, pins).
#[derive(Default)]
pub struct ListEdit {
    pub swap: Option<(usize, usize)>,
    pub delete: Option<usize>,
    pub select: Option<usize>,
}

/// One row per item, each with up, down and delete buttons.
pub fn ordered_list(p: &mut egui::Ui, rows: &[String], selected: Option<usize>) -> ListEdit {
    let mut edit = ListEdit::default();
    let n = rows.len();
    for (i, text) in rows.iter().enumerate() {
        p.horizontal(|h| {
            if h.selectable_label(selected == Some(i), text).clicked() {
                edit.select = Some(i);
            }
            if h.add_enabled(i > 0, egui::Button::new("up")).clicked() {
                edit.swap = Some((i, i - 1));
            }
            if h.add_enabled(i + 1 < n, egui::Button::new("down"))
                .clicked()
            {
                edit.swap = Some((i, i + 1));
            }
            if h.button("delete").clicked() {
                edit.delete = Some(i);
            }
        });
    }
    edit
}

/// A photo from the twin as a bevy image, for the strip.
pub fn to_bevy_image(image: &aerie_agent::flying::vehicle::Image) -> Image {
    Image::new(
        Extent3d {
            width: image.width,
            height: image.height,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        image.rgba.clone(),
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    )
}
