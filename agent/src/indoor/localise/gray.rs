//! Grey images: what every other piece of the localiser reads. Integer luma of the sRGB
//! values (no linearisation: features only compare intensities, and the twin's frames and the
//! floor texture are both sRGB), a binomial blur for descriptor tests, and bilinear sampling
//! for resampling a frame onto the floor.

use crate::flying::vehicle::Image;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GrayImage {
    pub width: u32,
    pub height: u32,
    /// Row-major, `width * height` values.
    pub pixels: Vec<u8>,
}

/// Rec. 601 luma in 8-bit fixed point (weights sum to 256).
fn luma(r: u8, g: u8, b: u8) -> u8 {
    ((77 * u32::from(r) + 150 * u32::from(g) + 29 * u32::from(b)) >> 8) as u8
}

impl GrayImage {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![0; width as usize * height as usize],
        }
    }

    /// From RGBA8 rows; `None` when `rgba` is not `width * height * 4` bytes.
    pub fn from_rgba(width: u32, height: u32, rgba: &[u8]) -> Option<Self> {
        if rgba.len() != width as usize * height as usize * 4 {
            return None;
        }
        let pixels = rgba
            .chunks_exact(4)
            .map(|p| luma(p[0], p[1], p[2]))
            .collect();
        Some(Self {
            width,
            height,
            pixels,
        })
    }

    /// From the vehicle's camera image (RGBA8, sRGB); `None` for an image whose buffer does
    /// not match its size.
    pub fn from_vehicle_image(image: &Image) -> Option<Self> {
        Self::from_rgba(image.width, image.height, &image.rgba)
    }

    #[inline]
    pub fn get(&self, x: u32, y: u32) -> u8 {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// Bilinear sample at continuous coordinates with pixel centres on integers; `None`
    /// outside `[0, width - 1] x [0, height - 1]`.
    #[inline]
    pub fn sample_bilinear(&self, x: f32, y: f32) -> Option<f32> {
        let (w, h) = (self.width as usize, self.height as usize);
        if !(x >= 0.0 && y >= 0.0 && x <= (w - 1) as f32 && y <= (h - 1) as f32) {
            return None;
        }
        let (x0, y0) = (x as usize, y as usize);
        let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let p = |xx: usize, yy: usize| f32::from(self.pixels[yy * w + xx]);
        let top = p(x0, y0) + (p(x1, y0) - p(x0, y0)) * fx;
        let bottom = p(x0, y1) + (p(x1, y1) - p(x0, y1)) * fx;
        Some(top + (bottom - top) * fy)
    }

    /// Separable 7-tap binomial blur (sigma about 1.2 px), edges clamped. BRIEF's tests read
    /// this rather than raw pixels so that a texel's edge falling one pixel over, or a little
    /// noise, flips few bits.
    pub fn blurred(&self) -> GrayImage {
        const TAPS: [u32; 7] = [1, 6, 15, 20, 15, 6, 1];
        let (w, h) = (self.width as usize, self.height as usize);
        if w == 0 || h == 0 {
            return self.clone();
        }
        let mut across = vec![0u16; w * h];
        for y in 0..h {
            let row = &self.pixels[y * w..(y + 1) * w];
            for x in 0..w {
                let mut sum = 0u32;
                for (k, tap) in TAPS.iter().enumerate() {
                    let xx = (x + k).saturating_sub(3).min(w - 1);
                    sum += tap * u32::from(row[xx]);
                }
                // Keeps 2 fractional bits (sum / 64 * 4) for the second pass.
                across[y * w + x] = (sum >> 4) as u16;
            }
        }
        let mut out = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut sum = 0u32;
                for (k, tap) in TAPS.iter().enumerate() {
                    let yy = (y + k).saturating_sub(3).min(h - 1);
                    sum += tap * u32::from(across[yy * w + x]);
                }
                out[y * w + x] = ((sum + 128) >> 8) as u8;
            }
        }
        GrayImage {
            width: self.width,
            height: self.height,
            pixels: out,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn luma_weighs_green_most_and_white_stays_white() {
        let img = GrayImage::from_rgba(3, 1, &[255, 0, 0, 255, 0, 255, 0, 255, 255, 255, 255, 255])
            .unwrap();
        assert_eq!(img.pixels, vec![76, 149, 255]);
        assert!(GrayImage::from_rgba(2, 2, &[0; 12]).is_none());
    }

    #[test]
    fn blur_keeps_a_flat_image_flat_and_spreads_a_dot() {
        let mut img = GrayImage::new(9, 9);
        img.pixels.fill(100);
        assert!(img.blurred().pixels.iter().all(|&p| p == 100));
        img.pixels.fill(0);
        img.pixels[4 * 9 + 4] = 255;
        let b = img.blurred();
        // 255 * (20 / 64)^2 = 24.9
        assert!((i32::from(b.get(4, 4)) - 25).abs() <= 1, "{}", b.get(4, 4));
        assert!(b.get(3, 4) > b.get(2, 4) && b.get(2, 4) > 0);
        assert_eq!(b.get(0, 0), 0);
    }

    #[test]
    fn bilinear_interpolates_between_pixel_centres() {
        let img = GrayImage {
            width: 2,
            height: 2,
            pixels: vec![0, 100, 100, 200],
        };
        assert_eq!(img.sample_bilinear(0.5, 0.5), Some(100.0));
        assert_eq!(img.sample_bilinear(1.0, 0.0), Some(100.0));
        assert_eq!(img.sample_bilinear(1.01, 0.0), None);
    }
}
