//! The labels' typeface: DejaVu Sans, bundled in the binary (`assets/fonts/`, its licence
//! beside it) so the pictures need no font on the machine, laid out and rasterised by
//! `ab_glyph`. Labels keep their case and accents ("Café de Paris", "Straße"); a character
//! the font lacks is drawn as its empty box.
//!
//! Sizes are the old bitmap font's: at `scale` 1 a capital is 7 pixels tall, its top on the
//! text's `y`, so callers that placed 5 x 7 capitals place these the same way.

use ab_glyph::{Font, FontRef, OutlinedGlyph, PxScale, ScaleFont};
use std::sync::OnceLock;

/// DejaVu Sans (Bitstream Vera licence, see `assets/fonts/DejaVuSans-LICENSE.txt`).
const DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Height of a capital, in pixels, at scale 1 (the old bitmap font's glyph height).
pub const CAP_HEIGHT: u32 = 7;

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(DEJAVU_SANS).expect("the bundled font parses"))
}

/// The font size at which a capital is `CAP_HEIGHT * scale` pixels tall.
fn px_scale(scale: u32) -> PxScale {
    static CAP_OVER_HEIGHT: OnceLock<f32> = OnceLock::new();
    let ratio = *CAP_OVER_HEIGHT.get_or_init(|| {
        let f = font();
        let h = f.outline(f.glyph_id('H')).expect("the font has H").bounds;
        (h.max.y - h.min.y).abs() / f.height_unscaled()
    });
    PxScale::from((CAP_HEIGHT * scale) as f32 / ratio)
}

/// The glyphs of `text` with its capitals' top-left at `(x, y)`, outlined at `scale`, and the
/// width of the whole line (advances and kerning). Whitespace has no outline.
pub fn layout(x: f64, y: f64, scale: u32, text: &str) -> (Vec<OutlinedGlyph>, f64) {
    let f = font().as_scaled(px_scale(scale));
    // The baseline on a pixel row keeps horizontal strokes crisp.
    let baseline = (y + (CAP_HEIGHT * scale) as f64).round() as f32;
    let mut caret = x as f32;
    let mut previous = None;
    let mut glyphs = Vec::new();
    for ch in text.chars() {
        let mut glyph = f.scaled_glyph(ch);
        if let Some(p) = previous {
            caret += f.kern(p, glyph.id);
        }
        previous = Some(glyph.id);
        glyph.position = ab_glyph::point(caret, baseline);
        caret += f.h_advance(glyph.id);
        glyphs.extend(f.outline_glyph(glyph));
    }
    (glyphs, caret as f64 - x)
}

/// The width `text` takes at `scale`, as `layout` places it.
pub fn width(text: &str, scale: u32) -> f64 {
    let f = font().as_scaled(px_scale(scale));
    let mut previous = None;
    let mut w = 0.0;
    for ch in text.chars() {
        let id = f.glyph_id(ch);
        if let Some(p) = previous {
            w += f.kern(p, id);
        }
        previous = Some(id);
        w += f.h_advance(id);
    }
    w as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capitals_are_seven_pixels_tall_per_scale_and_case_keeps_its_shape() {
        for scale in [1, 2, 3] {
            let (glyphs, _) = layout(0.0, 0.0, scale, "H");
            let b = glyphs[0].px_bounds();
            let tall = b.max.y - b.min.y;
            assert!(
                (tall - (CAP_HEIGHT * scale) as f32).abs() <= 1.0,
                "scale {scale}: {tall}"
            );
        }
        // Lowercase is its own, smaller glyph, not the capital.
        let (upper, _) = layout(0.0, 0.0, 2, "A");
        let (lower, _) = layout(0.0, 0.0, 2, "a");
        assert_ne!(upper[0].glyph().id, lower[0].glyph().id);
        assert!(lower[0].px_bounds().min.y > upper[0].px_bounds().min.y);
        // Accented and non-ASCII Latin letters have glyphs of their own.
        let f = font();
        for ch in ['é', 'ç', 'ß', 'Ö', 'ł', 'œ'] {
            assert_ne!(f.glyph_id(ch).0, 0, "{ch}");
        }
    }

    #[test]
    fn width_is_what_layout_advances() {
        let text = "Praça da Liberdade";
        let (_, laid) = layout(10.0, 0.0, 2, text);
        assert!((laid - width(text, 2)).abs() < 1e-3);
        assert!(width("iii", 1) < width("WWW", 1));
        assert_eq!(width("", 2), 0.0);
    }
}
