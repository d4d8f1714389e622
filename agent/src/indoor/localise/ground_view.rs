//! A frame resampled onto the floor: a top-down grey image of the heading frame at the floor
//! map's pixels per metre, columns along the heading (+x) and rows towards the right (-y),
//! exactly as the map's texture lies at yaw 0. Height (range finder) and tilt are undone
//! here, once, so features seen at any flight height or attitude have the scale and shape
//! the map stored them at, and a keypoint's pixel is its floor position by a scale and a
//! shift. Only yaw is left for the descriptors (steered BRIEF) and the fit to find.

use super::camera::{apply_homography, CameraModel, ViewPose};
use super::gray::GrayImage;
use super::orb::BORDER_PX;

pub struct GroundView {
    pub image: GrayImage,
    /// Heading-frame floor point of pixel (0, 0)'s centre.
    origin_m: [f64; 2],
    metres_per_px: f64,
    /// Summed-area table of pixels the camera did not see, `(w + 1) x (h + 1)`.
    unseen: Vec<u32>,
}

impl GroundView {
    /// Resamples `frame` (bilinear) at `pixels_per_m`, cropped around the middle of the view
    /// to at most `max_side_m` a side (seen from high up, the whole view would cost far more
    /// pixels than the features it is read for need). `None` when the camera cannot see the
    /// floor from this pose.
    pub fn new(
        frame: &GrayImage,
        camera: &CameraModel,
        pose: &ViewPose,
        pixels_per_m: f64,
        max_side_m: f64,
    ) -> Option<Self> {
        let corners = [
            [0.0, 0.0],
            [camera.width as f64 - 1.0, 0.0],
            [0.0, camera.height as f64 - 1.0],
            [camera.width as f64 - 1.0, camera.height as f64 - 1.0],
        ];
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for c in corners {
            let p = camera.pixel_to_floor(c, pose)?;
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let metres_per_px = 1.0 / pixels_per_m;
        let max_side_px = (max_side_m * pixels_per_m).clamp(1.0, 4096.0);
        let side = |extent: f64| (extent * pixels_per_m).ceil().clamp(1.0, max_side_px) as u32;
        let (w, h) = (side(hi[0] - lo[0]), side(hi[1] - lo[1]));
        let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        // Column c is x = origin_x + c m; row r is y = origin_y - r m.
        let origin_m = [
            centre[0] - 0.5 * (w as f64 - 1.0) * metres_per_px,
            centre[1] + 0.5 * (h as f64 - 1.0) * metres_per_px,
        ];
        let homography = camera.floor_homography(pose);
        let mut image = GrayImage::new(w, h);
        let mut seen = vec![false; w as usize * h as usize];
        for r in 0..h {
            let y = origin_m[1] - r as f64 * metres_per_px;
            for c in 0..w {
                let x = origin_m[0] + c as f64 * metres_per_px;
                let (u, v, depth) = apply_homography(&homography, [x, y]);
                if depth <= 1e-9 {
                    continue;
                }
                let i = r as usize * w as usize + c as usize;
                if let Some(value) = frame.sample_bilinear((u / depth) as f32, (v / depth) as f32) {
                    image.pixels[i] = (value + 0.5) as u8;
                    seen[i] = true;
                }
            }
        }
        let stride = w as usize + 1;
        let mut unseen = vec![0u32; stride * (h as usize + 1)];
        for r in 0..h as usize {
            let mut row = 0u32;
            for c in 0..w as usize {
                row += u32::from(!seen[r * w as usize + c]);
                unseen[(r + 1) * stride + c + 1] = unseen[r * stride + c + 1] + row;
            }
        }
        Some(Self {
            image,
            origin_m,
            metres_per_px,
            unseen,
        })
    }

    /// Heading-frame floor point of a pixel.
    pub fn floor_point(&self, x: u32, y: u32) -> [f64; 2] {
        [
            self.origin_m[0] + x as f64 * self.metres_per_px,
            self.origin_m[1] - y as f64 * self.metres_per_px,
        ]
    }

    /// The pixel nearest a heading-frame floor point, if inside the view.
    pub fn pixel_of(&self, floor: [f64; 2]) -> Option<(u32, u32)> {
        let x = ((floor[0] - self.origin_m[0]) / self.metres_per_px).round();
        let y = ((self.origin_m[1] - floor[1]) / self.metres_per_px).round();
        let inside = x >= 0.0
            && y >= 0.0
            && x < f64::from(self.image.width)
            && y < f64::from(self.image.height);
        inside.then_some((x as u32, y as u32))
    }

    /// Whether every pixel a feature at `(x, y)` reads (its disc and tests, plus the FAST
    /// circle) was seen by the camera: the edge of the seen area is no corner of the floor.
    pub fn patch_seen(&self, x: u32, y: u32) -> bool {
        let r = BORDER_PX;
        if x < r || y < r || x + r >= self.image.width || y + r >= self.image.height {
            return false;
        }
        let stride = self.image.width as usize + 1;
        let (x0, y0, x1, y1) = (
            (x - r) as usize,
            (y - r) as usize,
            (x + r + 1) as usize,
            (y + r + 1) as usize,
        );
        let t = &self.unseen;
        t[y1 * stride + x1] + t[y0 * stride + x0] == t[y0 * stride + x1] + t[y1 * stride + x0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_level_view_maps_pixels_to_the_floor_at_the_asked_scale() {
        let camera = CameraModel::twin_downward();
        let mut frame = GrayImage::new(320, 240);
        // A bright spot at the image centre, which is straight below the body.
        for y in 118..122 {
            for x in 158..162 {
                frame.pixels[y * 320 + x] = 255;
            }
        }
        let pose = ViewPose {
            body_height_m: 0.5,
            roll_rad: 0.0,
            pitch_rad: 0.0,
        };
        let view = GroundView::new(&frame, &camera, &pose, 256.0, 4.0).unwrap();
        // 0.46 m below the lens the view is 0.644 m along the heading, 0.859 m across.
        assert_eq!((view.image.width, view.image.height), (165, 220));
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        for y in 0..view.image.height {
            for x in 0..view.image.width {
                let v = f64::from(view.image.get(x, y));
                let p = view.floor_point(x, y);
                sx += v * p[0];
                sy += v * p[1];
                n += v;
            }
        }
        assert!((sx / n).abs() < 0.002 && (sy / n).abs() < 0.002);
        assert!(view.patch_seen(80, 110));
        assert!(!view.patch_seen(5, 110));
    }

    #[test]
    fn under_tilt_the_corners_of_the_view_are_unseen() {
        let camera = CameraModel::twin_downward();
        let mut frame = GrayImage::new(320, 240);
        frame.pixels.fill(200);
        let pose = ViewPose {
            body_height_m: 0.5,
            roll_rad: 0.15,
            pitch_rad: 0.1,
        };
        let view = GroundView::new(&frame, &camera, &pose, 256.0, 4.0).unwrap();
        let (w, h) = (view.image.width, view.image.height);
        assert!(view.patch_seen(w / 2, h / 2));
        let blind_corners = [(16, 16), (w - 17, 16), (16, h - 17), (w - 17, h - 17)]
            .iter()
            .filter(|&&(x, y)| !view.patch_seen(x, y))
            .count();
        assert!(blind_corners >= 2, "{blind_corners}");
        // Cropped to half a metre around the middle.
        let cropped = GroundView::new(&frame, &camera, &pose, 256.0, 0.5).unwrap();
        assert_eq!((cropped.image.width, cropped.image.height), (128, 128));
        let middle = cropped.floor_point(64, 64);
        let full_middle = view.floor_point(w / 2, h / 2);
        assert!(
            (middle[0] - full_middle[0]).abs() < 0.01 && (middle[1] - full_middle[1]).abs() < 0.01
        );
    }
}
