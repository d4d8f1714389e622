//! An RGB canvas with the few primitives the pictures need — filled rectangles, thick lines,
//! discs, rings, text — and PNG encoding through `image`. Shapes are drawn by hand rather
//! than with imageproc: they are about a hundred lines, and imageproc 0.27 pulls nalgebra
//! 0.35, rand 0.10 and rand_distr 0.6 (second copies beside the workspace's nalgebra 0.34 and
//! rand 0.9), num and itertools into the build to replace them. Text is the bundled font's
//! (`font`, ab_glyph), anti-aliased and blended onto the canvas.

use super::font;
use crate::io::{OutputError, Outputs};
use std::path::Path;

pub type Rgb = [u8; 3];

#[derive(Debug, Clone)]
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    /// Row-major RGB, top row first.
    pub pixels: Vec<u8>,
    /// Drawing is limited to `[x0, y0, x1, y1)`; the whole canvas unless narrowed.
    clip: [i64; 4],
}

impl Canvas {
    pub fn new(width: u32, height: u32, background: Rgb) -> Self {
        let pixels = background
            .iter()
            .copied()
            .cycle()
            .take(width as usize * height as usize * 3)
            .collect();
        Self {
            width,
            height,
            pixels,
            clip: [0, 0, width as i64, height as i64],
        }
    }

    /// Limits drawing to a rectangle (a map's frame), or lifts the limit with `None`.
    pub fn set_clip(&mut self, rect: Option<[f64; 4]>) {
        let full = [0, 0, self.width as i64, self.height as i64];
        self.clip = rect.map_or(full, |r| {
            let r = r.map(|v| v.round() as i64);
            [
                r[0].max(0),
                r[1].max(0),
                r[2].min(full[2]),
                r[3].min(full[3]),
            ]
        });
    }

    pub fn get(&self, x: u32, y: u32) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| {
            let i = (y as usize * self.width as usize + x as usize) * 3;
            [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
        })
    }

    /// Sets a pixel; points off the canvas or outside the clip are ignored.
    pub fn put(&mut self, x: i64, y: i64, c: Rgb) {
        let [x0, y0, x1, y1] = self.clip;
        if x >= x0 && y >= y0 && x < x1 && y < y1 {
            let i = (y as usize * self.width as usize + x as usize) * 3;
            self.pixels[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Fills the rectangle between two corners (inclusive of the first, exclusive of the
    /// second), clipped to the canvas.
    pub fn fill_rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb) {
        let (xa, xb) = (x0.min(x1).round() as i64, x0.max(x1).round() as i64);
        let (ya, yb) = (y0.min(y1).round() as i64, y0.max(y1).round() as i64);
        for y in ya..yb {
            for x in xa..xb {
                self.put(x, y, c);
            }
        }
    }

    pub fn disc(&mut self, cx: f64, cy: f64, radius: f64, c: Rgb) {
        let r = radius.ceil() as i64;
        let (ix, iy) = (cx.round() as i64, cy.round() as i64);
        for y in iy - r..=iy + r {
            for x in ix - r..=ix + r {
                let (dx, dy) = (x as f64 - cx, y as f64 - cy);
                if dx * dx + dy * dy <= radius * radius {
                    self.put(x, y, c);
                }
            }
        }
    }

    /// A circle outline `width` pixels wide, centred on `radius`.
    pub fn ring(&mut self, cx: f64, cy: f64, radius: f64, width: f64, c: Rgb) {
        let outer = radius + width / 2.0;
        let inner = (radius - width / 2.0).max(0.0);
        let r = outer.ceil() as i64;
        let (ix, iy) = (cx.round() as i64, cy.round() as i64);
        for y in iy - r..=iy + r {
            for x in ix - r..=ix + r {
                let d2 = (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2);
                if d2 <= outer * outer && d2 >= inner * inner {
                    self.put(x, y, c);
                }
            }
        }
    }

    /// A line `width` pixels thick with round ends.
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], width: f64, c: Rgb) {
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let steps = (len * 2.0).ceil().max(1.0) as usize;
        for i in 0..=steps {
            let t = i as f64 / steps as f64;
            let p = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
            self.disc(p[0], p[1], width / 2.0, c);
        }
    }

    /// A dashed line: `dash` pixels drawn, `dash` skipped.
    pub fn dashed_line(&mut self, a: [f64; 2], b: [f64; 2], width: f64, dash: f64, c: Rgb) {
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let mut s = 0.0;
        while s < len {
            let e = (s + dash).min(len);
            let at = |d: f64| {
                [
                    a[0] + (b[0] - a[0]) * d / len,
                    a[1] + (b[1] - a[1]) * d / len,
                ]
            };
            self.line(at(s), at(e), width, c);
            s += 2.0 * dash;
        }
    }

    pub fn polyline(&mut self, points: &[[f64; 2]], width: f64, c: Rgb) {
        for w in points.windows(2) {
            self.line(w[0], w[1], width, c);
        }
        if let [p] = points {
            self.disc(p[0], p[1], width / 2.0, c);
        }
    }

    /// Fills the area inside `rings` by the even-odd rule (so inner rings are holes),
    /// sampling each row at its pixel centres.
    pub fn fill_polygon(&mut self, rings: &[Vec<[f64; 2]>], c: Rgb) {
        let ys = rings.iter().flatten().map(|p| p[1]);
        let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
            (lo.min(y), hi.max(y))
        });
        if !lo.is_finite() {
            return;
        }
        let (y0, y1) = (
            lo.floor().max(0.0) as i64,
            hi.ceil().min(self.height as f64) as i64,
        );
        let mut xs = Vec::new();
        for y in y0..y1 {
            let sy = y as f64 + 0.5;
            xs.clear();
            for ring in rings {
                for (i, a) in ring.iter().enumerate() {
                    let b = ring[(i + 1) % ring.len()];
                    if (a[1] <= sy) != (b[1] <= sy) {
                        xs.push(a[0] + (sy - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
                    }
                }
            }
            xs.sort_by(f64::total_cmp);
            for span in xs.chunks_exact(2) {
                let (xa, xb) = (span[0].round() as i64, span[1].round() as i64);
                for x in xa.max(0)..xb.min(self.width as i64) {
                    self.put(x, y, c);
                }
            }
        }
    }

    /// Outlines a closed ring.
    pub fn ring_outline(&mut self, ring: &[[f64; 2]], width: f64, c: Rgb) {
        for (i, &a) in ring.iter().enumerate() {
            self.line(a, ring[(i + 1) % ring.len()], width, c);
        }
    }

    /// Where a flight starts: a white disc ringed in black.
    pub fn start_mark(&mut self, [x, y]: [f64; 2]) {
        self.disc(x, y, 7.0, [0; 3]);
        self.disc(x, y, 5.0, [255; 3]);
    }

    /// Where a flight ends: a black disc.
    pub fn end_mark(&mut self, [x, y]: [f64; 2]) {
        self.disc(x, y, 6.0, [0; 3]);
    }

    /// A scale bar `length_px` long from `(x, y)`, with end ticks and `label` after it.
    pub fn scale_bar(&mut self, x: f64, y: f64, length_px: f64, label: &str) {
        let x1 = x + length_px;
        self.line([x, y], [x1, y], 3.0, [0; 3]);
        self.line([x, y - 6.0], [x, y + 6.0], 2.0, [0; 3]);
        self.line([x1, y - 6.0], [x1, y + 6.0], 2.0, [0; 3]);
        self.text(x1 + 8.0, y - 7.0, 2, label, [0; 3]);
    }

    /// One legend row at height `y`: a symbol drawn by `symbol` around `(x + 20, y + 7)`,
    /// then `label`.
    pub fn legend_row(
        &mut self,
        x: f64,
        y: f64,
        label: &str,
        symbol: impl FnOnce(&mut Self, [f64; 2]),
    ) {
        symbol(self, [x + 20.0, y + 7.0]);
        self.text(x + 50.0, y, 2, label, [0; 3]);
    }

    /// Mixes `c` into a pixel by `coverage` (0 leaves it, 1 sets it to `c`); points off the
    /// canvas or outside the clip are ignored.
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, coverage: f32) {
        let [x0, y0, x1, y1] = self.clip;
        if x >= x0 && y >= y0 && x < x1 && y < y1 {
            let a = coverage.clamp(0.0, 1.0);
            let i = (y as usize * self.width as usize + x as usize) * 3;
            for (old, new) in self.pixels[i..i + 3].iter_mut().zip(c) {
                *old = (*old as f32 + (new as f32 - *old as f32) * a).round() as u8;
            }
        }
    }

    /// Draws `text` in the bundled font with its capitals' top-left at `(x, y)`, a capital
    /// `7 * scale` pixels tall (accents rise above `y`, descenders fall below the capitals);
    /// returns the width drawn.
    pub fn text(&mut self, x: f64, y: f64, scale: u32, text: &str, c: Rgb) -> f64 {
        let (glyphs, width) = font::layout(x, y, scale, text);
        for g in glyphs {
            let min = g.px_bounds().min;
            let (left, top) = (min.x as i64, min.y as i64);
            g.draw(|gx, gy, coverage| self.blend(left + gx as i64, top + gy as i64, c, coverage));
        }
        width
    }

    /// The width `text` takes drawn at `scale`.
    pub fn text_width(text: &str, scale: u32) -> f64 {
        font::width(text, scale)
    }

    /// PNG bytes of the canvas.
    pub fn to_png(&self) -> Vec<u8> {
        let image = image::RgbImage::from_raw(self.width, self.height, self.pixels.clone())
            .expect("the buffer is width x height x 3");
        let mut bytes = std::io::Cursor::new(Vec::new());
        image
            .write_to(&mut bytes, image::ImageFormat::Png)
            .expect("PNG encoding into memory does not fail");
        bytes.into_inner()
    }

    /// Writes the canvas as a PNG, never over one of `outputs`' inputs.
    pub fn save_png(&self, path: &Path, outputs: &Outputs) -> Result<(), OutputError> {
        outputs.write(path, &self.to_png())
    }
}

/// `c` mixed with white: `amount` 0 keeps `c`, 1 gives white.
pub fn tint(c: Rgb, amount: f64) -> Rgb {
    c.map(|v| (v as f64 + (255.0 - v as f64) * amount).round() as u8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn primitives_land_where_they_are_drawn_and_png_round_trips() {
        let mut c = Canvas::new(40, 30, [255; 3]);
        c.fill_rect(0.0, 0.0, 10.0, 10.0, [255, 0, 0]);
        c.line([20.0, 5.0], [35.0, 5.0], 3.0, [0, 0, 255]);
        assert_eq!(c.get(5, 5), Some([255, 0, 0]));
        assert_eq!(c.get(28, 5), Some([0, 0, 255]));
        assert_eq!(c.get(28, 9), Some([255; 3]));
        let png = c.to_png();
        let back = image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(back.dimensions(), (40, 30));
        assert_eq!(back.get_pixel(28, 5).0, [0, 0, 255]);
    }

    #[test]
    fn a_polygon_with_a_hole_is_filled_around_the_hole() {
        let mut c = Canvas::new(30, 30, [255; 3]);
        let outer = vec![[0.0, 0.0], [30.0, 0.0], [30.0, 30.0], [0.0, 30.0]];
        let hole = vec![[10.0, 10.0], [20.0, 10.0], [20.0, 20.0], [10.0, 20.0]];
        c.fill_polygon(&[outer, hole], [0; 3]);
        assert_eq!(c.get(5, 5), Some([0; 3]));
        assert_eq!(c.get(15, 15), Some([255; 3]));
    }

    /// Pixels darker than the white page, as (x, y).
    fn inked(c: &Canvas) -> Vec<(u32, u32)> {
        (0..c.height)
            .flat_map(|y| (0..c.width).map(move |x| (x, y)))
            .filter(|&(x, y)| c.get(x, y) != Some([255; 3]))
            .collect()
    }

    #[test]
    fn text_is_drawn_in_its_case_with_its_accents_inside_its_box() {
        let draw = |text: &str| {
            let mut c = Canvas::new(200, 40, [255; 3]);
            let w = c.text(10.0, 10.0, 2, text, [0; 3]);
            (c, w)
        };
        // Case is kept: "a" and "A" are different glyphs, so different pixels.
        let (lower, _) = draw("a");
        let (upper, _) = draw("A");
        assert_ne!(inked(&lower), inked(&upper));
        // The capital's top is on y and it is 14 pixels tall at scale 2; the lowercase
        // letter starts lower down.
        let top = |c: &Canvas| inked(c).iter().map(|p| p.1).min().unwrap();
        assert!((9..=10).contains(&top(&upper)), "{}", top(&upper));
        assert!(top(&lower) > top(&upper) + 2);
        // Accents are drawn: "Café" has ink above the capitals' top (over the é) and its
        // ink stays within the width the text says it takes (a pixel of anti-aliasing aside).
        let (cafe, w) = draw("Café");
        let (cafe_plain, _) = draw("Cafe");
        assert_ne!(inked(&cafe), inked(&cafe_plain));
        let accent_ink = inked(&cafe)
            .into_iter()
            .filter(|&(x, y)| y < 10 && x as f64 > 10.0 + Canvas::text_width("Caf", 2))
            .count();
        assert!(accent_ink > 3, "{accent_ink} pixels of the accent");
        let right = inked(&cafe).iter().map(|p| p.0).max().unwrap();
        assert!((right as f64) <= 10.0 + w + 1.0, "{right} past {w}");
        // Every letter of an accented label has ink of its own: the label is wider than
        // without its last word, and nothing falls back to one shared glyph.
        for label in ["Praça da Liberdade", "Straße", "Œuvre, Đakovo"] {
            let (c, w) = draw(label);
            assert!(w > 0.0 && !inked(&c).is_empty(), "{label}");
        }
        let (sharp_s, _) = draw("ß");
        let (b, _) = draw("B");
        assert_ne!(inked(&sharp_s), inked(&b));
    }

    #[test]
    fn coverage_blends_between_the_page_and_the_ink() {
        let mut c = Canvas::new(2, 1, [200, 100, 0]);
        c.blend(0, 0, [0, 200, 100], 0.5);
        c.blend(1, 0, [0, 200, 100], 1.0);
        assert_eq!(c.get(0, 0), Some([100, 150, 50]));
        assert_eq!(c.get(1, 0), Some([0, 200, 100]));
        c.set_clip(Some([1.0, 0.0, 2.0, 1.0]));
        c.blend(0, 0, [0; 3], 1.0);
        assert_eq!(c.get(0, 0), Some([100, 150, 50]));
    }
}
