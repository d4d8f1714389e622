//! ORB features (Rublee et al. 2011), single scale: FAST-9 corners with non-maximum
//! suppression, ranked by the Harris response and spread over the image by buckets, each
//! oriented by its intensity centroid and described by 256 rotation-steered BRIEF tests on a
//! blurred image.
//!
//! Single scale on purpose: the localiser resamples every frame onto the floor at the map's
//! pixels per metre first (the range finder gives the height, `ground_view`), so the scale
//! a feature is seen at hardly changes and a pyramid would only cost time.
//!
//! Written here rather than taken from imageproc 0.27 (not a dependency of the agent):
//! its `corners_fast9` and `oriented_fast` give corners and angles but its BRIEF is not
//! steered, so rotation (the drone yaws freely) would still need our own descriptor, and
//! taking the crate for 16-pixel circle tests would add a dependency for the easy half. What
//! is taken from the paper: the FAST-9 segment test, Harris ranking, the intensity centroid
//! over a radius-15 disc, and 256 point pairs drawn from an isotropic Gaussian (sigma = patch
//! / 5) — here from ChaCha8 with a fixed seed instead of the paper's learnt table — steered
//! by the keypoint angle in 32 precomputed steps.

use super::gray::GrayImage;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// 256 binary tests.
pub type Descriptor = [u64; 4];

pub fn hamming(a: &Descriptor, b: &Descriptor) -> u32 {
    (a[0] ^ b[0]).count_ones()
        + (a[1] ^ b[1]).count_ones()
        + (a[2] ^ b[2]).count_ones()
        + (a[3] ^ b[3]).count_ones()
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbConfig {
    /// FAST intensity difference (0-255) a circle pixel must pass the centre by.
    pub fast_threshold: u8,
    /// Features kept at most.
    pub max_features: usize,
    /// Side of the square buckets features are spread over: each bucket first gets its
    /// share of `max_features`, the rest go to the strongest anywhere.
    pub bucket_px: u32,
}

impl Default for OrbConfig {
    fn default() -> Self {
        Self {
            fast_threshold: 12,
            max_features: 300,
            bucket_px: 32,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Keypoint {
    /// Pixel coordinates (pixel centres on integers).
    pub x: u32,
    pub y: u32,
    /// Direction of the intensity centroid, in image coordinates (x right, y down).
    pub angle_rad: f32,
    /// Harris response.
    pub score: f32,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feature {
    pub keypoint: Keypoint,
    pub descriptor: Descriptor,
}

/// Distance from the image edge a keypoint needs for its centroid disc (radius 15) and its
/// steered tests (radius 13, inside the disc) plus the blur.
pub const BORDER_PX: u32 = 16;
const CENTROID_RADIUS: i32 = 15;
const PATTERN_RADIUS: f64 = 13.0;
const ANGLE_STEPS: usize = 32;
const PATTERN_SEED: u64 = 0x0b1e_f00d_2011;

/// The 16 pixels of the radius-3 Bresenham circle, in order around it.
const CIRCLE: [(i32, i32); 16] = [
    (0, -3),
    (1, -3),
    (2, -2),
    (3, -1),
    (3, 0),
    (3, 1),
    (2, 2),
    (1, 3),
    (0, 3),
    (-1, 3),
    (-2, 2),
    (-3, 1),
    (-3, 0),
    (-3, -1),
    (-2, -2),
    (-1, -3),
];

/// Whether a 16-bit ring mask holds 9 contiguous set bits (wrapping around).
#[inline]
fn has_arc_of_nine(mask: u32) -> bool {
    let m = mask | (mask << 16);
    let mut run = m;
    for k in 1..9 {
        run &= m >> k;
    }
    run != 0
}

/// FAST-9 score of a pixel: the summed excess over the threshold of the circle pixels on the
/// corner's side, or 0 for no corner.
#[inline]
fn fast_score(img: &GrayImage, offsets: &[isize; 16], x: u32, y: u32, threshold: i32) -> u32 {
    let w = img.width as usize;
    let centre = y as usize * w + x as usize;
    let p = &img.pixels;
    let c = i32::from(p[centre]);
    let at = |k: usize| i32::from(p[(centre as isize + offsets[k]) as usize]);
    // Any arc of nine covers at least two of the four compass pixels.
    let compass = [at(0), at(4), at(8), at(12)];
    let brighter = compass.iter().filter(|&&v| v > c + threshold).count();
    let darker = compass.iter().filter(|&&v| v < c - threshold).count();
    if brighter < 2 && darker < 2 {
        return 0;
    }
    let (mut hi, mut lo) = (0u32, 0u32);
    let (mut hi_sum, mut lo_sum) = (0u32, 0u32);
    for k in 0..16 {
        let v = at(k);
        if v > c + threshold {
            hi |= 1 << k;
            hi_sum += (v - c - threshold) as u32;
        } else if v < c - threshold {
            lo |= 1 << k;
            lo_sum += (c - threshold - v) as u32;
        }
    }
    let mut score = 0;
    if has_arc_of_nine(hi) {
        score = hi_sum;
    }
    if has_arc_of_nine(lo) {
        score = score.max(lo_sum);
    }
    score
}

/// Harris response over a 7x7 window of central-difference gradients.
fn harris(img: &GrayImage, x: u32, y: u32) -> f32 {
    let w = img.width as usize;
    let p = &img.pixels;
    let (mut sxx, mut syy, mut sxy) = (0f32, 0f32, 0f32);
    for dy in -3i32..=3 {
        let row = (y as i32 + dy) as usize * w;
        for dx in -3i32..=3 {
            let i = row + (x as i32 + dx) as usize;
            let gx = f32::from(p[i + 1]) - f32::from(p[i - 1]);
            let gy = f32::from(p[i + w]) - f32::from(p[i - w]);
            sxx += gx * gx;
            syy += gy * gy;
            sxy += gx * gy;
        }
    }
    sxx * syy - sxy * sxy - 0.04 * (sxx + syy) * (sxx + syy)
}

/// Half-widths of the centroid disc, row by row.
fn disc_half_widths() -> &'static [i32; (2 * CENTROID_RADIUS + 1) as usize] {
    static WIDTHS: OnceLock<[i32; (2 * CENTROID_RADIUS + 1) as usize]> = OnceLock::new();
    WIDTHS.get_or_init(|| {
        let r = CENTROID_RADIUS;
        std::array::from_fn(|i| {
            let dy = i as i32 - r;
            (((r * r - dy * dy) as f64).sqrt()).floor() as i32
        })
    })
}

fn centroid_angle(img: &GrayImage, x: u32, y: u32) -> f32 {
    let w = img.width as usize;
    let (mut m10, mut m01) = (0i64, 0i64);
    for (i, &half) in disc_half_widths().iter().enumerate() {
        let dy = i as i32 - CENTROID_RADIUS;
        let row = (y as i32 + dy) as usize * w;
        let mut row_sum = 0i64;
        for dx in -half..=half {
            let v = i64::from(img.pixels[row + (x as i32 + dx) as usize]);
            m10 += i64::from(dx) * v;
            row_sum += v;
        }
        m01 += i64::from(dy) * row_sum;
    }
    (m01 as f32).atan2(m10 as f32)
}

/// The test pairs, rotated for each of `ANGLE_STEPS` angles and rounded to pixels.
type Pattern = [[(i8, i8, i8, i8); 256]; ANGLE_STEPS];

fn steered_patterns() -> &'static Pattern {
    static PATTERNS: OnceLock<Box<Pattern>> = OnceLock::new();
    PATTERNS.get_or_init(|| {
        let mut rng = ChaCha8Rng::seed_from_u64(PATTERN_SEED);
        let sigma = 31.0 / 5.0;
        let mut point = || loop {
            // Box-Muller: two normals, kept when inside the radius so any rotation fits.
            let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-12), rng.random::<f64>());
            let r = sigma * (-2.0 * u1.ln()).sqrt();
            let (dx, dy) = (
                r * (std::f64::consts::TAU * u2).cos(),
                r * (std::f64::consts::TAU * u2).sin(),
            );
            if dx.hypot(dy) <= PATTERN_RADIUS {
                return (dx, dy);
            }
        };
        let pairs: Vec<((f64, f64), (f64, f64))> = (0..256).map(|_| (point(), point())).collect();
        let mut out = Box::new([[(0i8, 0i8, 0i8, 0i8); 256]; ANGLE_STEPS]);
        for (step, rotated) in out.iter_mut().enumerate() {
            let a = step as f64 * std::f64::consts::TAU / ANGLE_STEPS as f64;
            let (s, c) = a.sin_cos();
            let rot =
                |(x, y): (f64, f64)| ((c * x - s * y).round() as i8, (s * x + c * y).round() as i8);
            for (slot, &(p, q)) in rotated.iter_mut().zip(&pairs) {
                let (a1, b1) = rot(p);
                let (a2, b2) = rot(q);
                *slot = (a1, b1, a2, b2);
            }
        }
        out
    })
}

fn describe(blurred: &GrayImage, kp: &Keypoint) -> Descriptor {
    let steps = ANGLE_STEPS as f32;
    let step = ((kp.angle_rad.rem_euclid(std::f32::consts::TAU) / std::f32::consts::TAU * steps)
        .round() as usize)
        % ANGLE_STEPS;
    let w = blurred.width as isize;
    let centre = kp.y as isize * w + kp.x as isize;
    let p = &blurred.pixels;
    let mut d = [0u64; 4];
    for (i, &(x1, y1, x2, y2)) in steered_patterns()[step].iter().enumerate() {
        let a = p[(centre + isize::from(y1) * w + isize::from(x1)) as usize];
        let b = p[(centre + isize::from(y2) * w + isize::from(x2)) as usize];
        if a < b {
            d[i / 64] |= 1 << (i % 64);
        }
    }
    d
}

/// ORB features of `image`, strongest first within the spread; `keep` may veto a corner
/// (a frame resampled onto the floor has pixels the camera never saw). `blurred` must be
/// `image.blurred()`; it is passed in so a caller that has it does not blur twice.
pub fn extract_with(
    image: &GrayImage,
    blurred: &GrayImage,
    config: &OrbConfig,
    keep: impl Fn(u32, u32) -> bool,
) -> Vec<Feature> {
    let (w, h) = (image.width, image.height);
    if w <= 2 * BORDER_PX || h <= 2 * BORDER_PX || config.max_features == 0 {
        return Vec::new();
    }
    let wi = w as isize;
    let offsets: [isize; 16] =
        std::array::from_fn(|k| CIRCLE[k].1 as isize * wi + CIRCLE[k].0 as isize);
    let threshold = i32::from(config.fast_threshold);
    // Scores over the keypoint area plus a one-pixel ring, for the 3x3 suppression.
    let (x0, x1, y0, y1) = (
        BORDER_PX - 1,
        w - BORDER_PX + 1,
        BORDER_PX - 1,
        h - BORDER_PX + 1,
    );
    let sw = (x1 - x0) as usize;
    let mut scores = vec![0u32; sw * (y1 - y0) as usize];
    for y in y0..y1 {
        for x in x0..x1 {
            scores[(y - y0) as usize * sw + (x - x0) as usize] =
                fast_score(image, &offsets, x, y, threshold);
        }
    }
    let mut candidates: Vec<Keypoint> = Vec::new();
    for y in (y0 + 1)..(y1 - 1) {
        for x in (x0 + 1)..(x1 - 1) {
            let i = (y - y0) as usize * sw + (x - x0) as usize;
            let s = scores[i];
            if s == 0 {
                continue;
            }
            // Ties go to the earlier pixel, so a plateau yields one corner.
            let neighbours = [
                i - sw - 1,
                i - sw,
                i - sw + 1,
                i - 1,
                i + 1,
                i + sw - 1,
                i + sw,
                i + sw + 1,
            ];
            let is_max = neighbours.iter().enumerate().all(|(k, &j)| {
                if k < 4 {
                    scores[j] < s
                } else {
                    scores[j] <= s
                }
            });
            if is_max && keep(x, y) {
                candidates.push(Keypoint {
                    x,
                    y,
                    angle_rad: 0.0,
                    score: harris(image, x, y),
                });
            }
        }
    }
    let chosen = spread(candidates, w, h, config);
    chosen
        .into_iter()
        .map(|mut keypoint| {
            keypoint.angle_rad = centroid_angle(image, keypoint.x, keypoint.y);
            Feature {
                descriptor: describe(blurred, &keypoint),
                keypoint,
            }
        })
        .collect()
}

/// [`extract_with`] over the whole image.
pub fn extract(image: &GrayImage, config: &OrbConfig) -> Vec<Feature> {
    extract_with(image, &image.blurred(), config, |_, _| true)
}

/// Keeps at most `max_features`: first each bucket's share by score, then the strongest of
/// the rest, so a strongly textured corner of the view cannot take every feature.
fn spread(mut candidates: Vec<Keypoint>, w: u32, h: u32, config: &OrbConfig) -> Vec<Keypoint> {
    candidates.sort_by(|a, b| {
        b.score
            .total_cmp(&a.score)
            .then(a.y.cmp(&b.y))
            .then(a.x.cmp(&b.x))
    });
    if candidates.len() <= config.max_features {
        return candidates;
    }
    let bucket = config.bucket_px.max(1);
    let (bw, bh) = (w.div_ceil(bucket) as usize, h.div_ceil(bucket) as usize);
    let share = config.max_features.div_ceil(bw * bh).max(1);
    let mut counts = vec![0usize; bw * bh];
    let mut kept = Vec::with_capacity(config.max_features);
    let mut rest = Vec::new();
    for kp in candidates {
        let b = (kp.y / bucket) as usize * bw + (kp.x / bucket) as usize;
        if counts[b] < share && kept.len() < config.max_features {
            counts[b] += 1;
            kept.push(kp);
        } else {
            rest.push(kp);
        }
    }
    let room = config.max_features - kept.len();
    kept.extend(rest.into_iter().take(room));
    kept
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker_with_dots(w: u32, h: u32) -> GrayImage {
        let mut img = GrayImage::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let block = ((x / 10) + (y / 13)) % 3;
                let v = 60 + 70 * block;
                let dot = (x * 7 + y * 13) % 97 == 0;
                img.pixels[(y * w + x) as usize] = if dot { 10 } else { v as u8 };
            }
        }
        img
    }

    #[test]
    fn the_arc_test_needs_nine_in_a_row_wrapping_around() {
        assert!(has_arc_of_nine(0b1_1111_1111));
        assert!(!has_arc_of_nine(0b1111_1111));
        // Five at the end and four at the start are nine around the ring.
        assert!(has_arc_of_nine(0b1111_0000_0001_1111));
        assert!(!has_arc_of_nine(0b1010_1010_1010_1010));
    }

    #[test]
    fn a_flat_image_has_no_features_and_a_dot_is_one_corner() {
        let mut img = GrayImage::new(64, 64);
        img.pixels.fill(128);
        assert!(extract(&img, &OrbConfig::default()).is_empty());
        for dy in 0..2 {
            for dx in 0..2 {
                img.pixels[(30 + dy) * 64 + 30 + dx] = 20;
            }
        }
        let features = extract(&img, &OrbConfig::default());
        assert!(
            !features.is_empty() && features.len() <= 4,
            "{}",
            features.len()
        );
        for f in &features {
            assert!((29..=32).contains(&f.keypoint.x) && (29..=32).contains(&f.keypoint.y));
        }
    }

    #[test]
    fn features_are_capped_spread_and_kept_off_the_border() {
        let img = checker_with_dots(200, 160);
        let config = OrbConfig {
            max_features: 60,
            ..OrbConfig::default()
        };
        let features = extract(&img, &config);
        assert_eq!(features.len(), 60);
        let mut left = 0;
        for f in &features {
            let k = f.keypoint;
            assert!(k.x >= BORDER_PX && k.y >= BORDER_PX);
            assert!(k.x < 200 - BORDER_PX && k.y < 160 - BORDER_PX);
            left += usize::from(k.x < 100);
        }
        assert!((15..=45).contains(&left), "{left} of 60 in the left half");
    }

    #[test]
    fn a_feature_turned_a_quarter_keeps_its_descriptor_and_turns_its_angle() {
        let img = checker_with_dots(120, 120);
        // The same picture turned 90 degrees clockwise: (x, y) -> (h - 1 - y, x).
        let mut turned = GrayImage::new(120, 120);
        for y in 0..120u32 {
            for x in 0..120u32 {
                turned.pixels[(x * 120 + (119 - y)) as usize] = img.get(x, y);
            }
        }
        let a = extract(&img, &OrbConfig::default());
        let b = extract(&turned, &OrbConfig::default());
        let mut close = 0;
        let mut compared = 0;
        for fa in &a {
            let (tx, ty) = (119 - fa.keypoint.y, fa.keypoint.x);
            if let Some(fb) = b.iter().find(|f| f.keypoint.x == tx && f.keypoint.y == ty) {
                compared += 1;
                let turn = (fb.keypoint.angle_rad - fa.keypoint.angle_rad)
                    .rem_euclid(std::f32::consts::TAU);
                assert!(
                    (turn - std::f32::consts::FRAC_PI_2).abs() < 0.05,
                    "turn {turn}"
                );
                close += usize::from(hamming(&fa.descriptor, &fb.descriptor) < 40);
            }
        }
        assert!(compared >= 10, "only {compared} corners found in both");
        assert!(
            close * 10 >= compared * 8,
            "{close} of {compared} descriptors close"
        );
    }

    #[test]
    fn hamming_counts_differing_bits() {
        assert_eq!(hamming(&[0; 4], &[u64::MAX, 1, 0, 3]), 64 + 1 + 2);
    }
}
