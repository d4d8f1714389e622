//! Reading photos: which of the world's box colours an image shows, by counting pixels. The
//! scenario checks use it so "photographed the red box" is a fact about the rendered image,
//! not a flag set by the planner.

use crate::model::colour::hsv;
use aerie_agent::flying::vehicle::Image;
use aerie_agent::indoor::world::{colour_rgb, World};

/// A pixel matches a colour when its hue is this close (degrees)...
const HUE_TOLERANCE_DEG: f64 = 25.0;
/// ...and it is this saturated and bright. The floor's room tint stays well below this.
const MIN_SATURATION: f64 = 0.5;
const MIN_VALUE: f64 = 0.12;

fn linear_to_srgb_u8(v: f32) -> u8 {
    let s = if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Share of the image's pixels that show colour `word` (0 for a word outside the world
/// palette, which no valid world can paint).
pub fn colour_share(image: &Image, word: &str) -> f64 {
    let Some(rgb) = colour_rgb(word) else {
        return 0.0;
    };
    let (hue, sat, _) = hsv(rgb.map(linear_to_srgb_u8));
    if sat < MIN_SATURATION {
        return 0.0;
    }
    let matching = image
        .pixels()
        .filter(|p| {
            let (h, s, v) = hsv([p[0], p[1], p[2]]);
            let d = (h - hue).abs();
            s >= MIN_SATURATION && v >= MIN_VALUE && d.min(360.0 - d) <= HUE_TOLERANCE_DEG
        })
        .count();
    matching as f64 / (image.width as f64 * image.height as f64)
}

/// The box whose colour covers most of the image, with its share, if any covers `min_share`.
pub fn dominant_box(world: &World, image: &Image, min_share: f64) -> Option<(usize, f64)> {
    world
        .boxes
        .iter()
        .enumerate()
        .map(|(i, b)| (i, colour_share(image, &b.colour)))
        .filter(|(_, share)| *share >= min_share)
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// Writes an image as PNG.
pub fn save_png(image: &Image, path: &std::path::Path) -> Result<(), image::ImageError> {
    image::save_buffer(
        path,
        &image.rgba,
        image.width,
        image.height,
        image::ExtendedColorType::Rgba8,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(rgb: [u8; 3], n: u32) -> Image {
        Image {
            width: n,
            height: 1,
            rgba: (0..n).flat_map(|_| [rgb[0], rgb[1], rgb[2], 255]).collect(),
        }
    }

    #[test]
    fn saturated_pixels_count_for_their_hue_only() {
        let red = solid([220, 30, 25], 4);
        assert_eq!(colour_share(&red, "red"), 1.0);
        assert_eq!(colour_share(&red, "green"), 0.0);
        assert_eq!(colour_share(&red, "blue"), 0.0);
    }

    #[test]
    fn every_palette_colour_is_photographable_and_told_apart() {
        use aerie_agent::indoor::world::PALETTE;
        for c in PALETTE {
            let patch = solid(c.rgb.map(linear_to_srgb_u8), 4);
            for other in PALETTE {
                let want = if other.word == c.word { 1.0 } else { 0.0 };
                assert_eq!(
                    colour_share(&patch, other.word),
                    want,
                    "a {} patch read as {}",
                    c.word,
                    other.word
                );
            }
        }
    }

    #[test]
    fn a_pale_room_tint_is_not_a_box() {
        // A 30 % red tint over mid grey, as the floor texture makes it.
        let floor = solid([170, 120, 118], 4);
        assert_eq!(colour_share(&floor, "red"), 0.0);
    }
}
