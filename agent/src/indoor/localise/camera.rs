//! The downward camera: pinhole, square pixels, principal point at the image centre, fixed
//! below the body looking along body -z, image top towards the nose (body +x) and image right
//! towards the right side (body -y).
//!
//! Floor points are given in the *heading frame*: origin on the floor straight below the body
//! centre, x along the heading, y to the left, z up — the room frame turned by yaw only. A
//! floor point `p` there is `body_xy + R(yaw) p` in the room. Attitude is Z-Y-X Tait-Bryan
//! (`VehicleState::attitude_rad`), so the body's tilt in the heading frame is
//! `R_y(pitch) R_x(roll)`. Pixel coordinates put pixel centres on integers.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraModel {
    pub width: u32,
    pub height: u32,
    /// Full vertical field of view (bevy's `fov` is vertical).
    pub vertical_fov_rad: f64,
    /// Distance of the optical centre below the body centre, along body -z.
    pub mount_below_body_m: f64,
}

/// The body's tilt (roll about x, then pitch about y, in Z-Y-X order) and the height of its
/// centre above the floor straight below it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewPose {
    pub body_height_m: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
}

/// A 3x3 matrix, row-major.
type Mat3 = [[f64; 3]; 3];

fn tilt(roll: f64, pitch: f64) -> Mat3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    // R_y(pitch) * R_x(roll)
    [
        [cp, sp * sr, sp * cr],
        [0.0, cr, -sr],
        [-sp, cp * sr, cp * cr],
    ]
}

fn mul(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn mul_transposed(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

/// Height of the body centre above the surface below it, from a range finder at the body
/// centre pointing along body -z: the beam leaves tilted, so it reads long.
pub fn body_height_from_range(range_m: f64, roll_rad: f64, pitch_rad: f64) -> f64 {
    range_m * roll_rad.cos() * pitch_rad.cos()
}

impl CameraModel {
    /// The twin's onboard downward camera.
    pub fn twin_downward() -> Self {
        Self {
            width: 320,
            height: 240,
            vertical_fov_rad: 70f64.to_radians(),
            mount_below_body_m: 0.04,
        }
    }

    pub fn focal_px(&self) -> f64 {
        0.5 * self.height as f64 / (0.5 * self.vertical_fov_rad).tan()
    }

    pub fn principal_point(&self) -> [f64; 2] {
        [
            0.5 * (self.width as f64 - 1.0),
            0.5 * (self.height as f64 - 1.0),
        ]
    }

    /// Optical centre in the heading frame.
    fn optical_centre(&self, pose: &ViewPose, r: &Mat3) -> [f64; 3] {
        let below = mul(r, [0.0, 0.0, -self.mount_below_body_m]);
        [below[0], below[1], pose.body_height_m + below[2]]
    }

    /// The ray through a pixel, in body axes.
    fn ray_in_body(&self, pixel: [f64; 2]) -> [f64; 3] {
        let [cx, cy] = self.principal_point();
        let f = self.focal_px();
        // Image up is body +x, image right is body -y, the view is along body -z.
        [-(pixel[1] - cy) / f, -(pixel[0] - cx) / f, -1.0]
    }

    /// The optical centre (heading frame, z above the floor) and the direction of a pixel's
    /// ray, for drawing a scene with more than the floor in it.
    pub fn ray(&self, pixel: [f64; 2], pose: &ViewPose) -> ([f64; 3], [f64; 3]) {
        let r = tilt(pose.roll_rad, pose.pitch_rad);
        (
            self.optical_centre(pose, &r),
            mul(&r, self.ray_in_body(pixel)),
        )
    }

    /// Where a pixel's ray meets the floor, in the heading frame; `None` when the ray does
    /// not go down to it.
    pub fn pixel_to_floor(&self, pixel: [f64; 2], pose: &ViewPose) -> Option<[f64; 2]> {
        let r = tilt(pose.roll_rad, pose.pitch_rad);
        let c = self.optical_centre(pose, &r);
        let d = mul(&r, self.ray_in_body(pixel));
        if d[2] >= -1e-9 || c[2] <= 0.0 {
            return None;
        }
        let s = -c[2] / d[2];
        Some([c[0] + s * d[0], c[1] + s * d[1]])
    }

    /// The pixel a heading-frame floor point is seen at; `None` behind the camera. The
    /// pixel may lie outside the image.
    pub fn floor_to_pixel(&self, floor: [f64; 2], pose: &ViewPose) -> Option<[f64; 2]> {
        let h = self.floor_homography(pose);
        let (u, v, w) = apply_homography(&h, floor);
        (w > 1e-9).then(|| [u / w, v / w])
    }

    /// The homography taking heading-frame floor points `(x, y, 1)` to homogeneous pixels
    /// `(u w, v w, w)`, `w` being the depth along the optical axis: resampling a frame onto
    /// the floor evaluates it per pixel, far cheaper than a ray each.
    pub fn floor_homography(&self, pose: &ViewPose) -> Mat3 {
        let r = tilt(pose.roll_rad, pose.pitch_rad);
        let c = self.optical_centre(pose, &r);
        // Body-axes vector from the optical centre to (x, y, 0) is affine in (x, y).
        let col_x = mul_transposed(&r, [1.0, 0.0, 0.0]);
        let col_y = mul_transposed(&r, [0.0, 1.0, 0.0]);
        let off = mul_transposed(&r, [-c[0], -c[1], -c[2]]);
        let body = |row: usize| [col_x[row], col_y[row], off[row]];
        let (xb, yb, zb) = (body(0), body(1), body(2));
        let [cx, cy] = self.principal_point();
        let f = self.focal_px();
        // w = -z_b; u = cx - f y_b / w; v = cy - f x_b / w.
        let w = zb.map(|v| -v);
        let u: [f64; 3] = std::array::from_fn(|k| cx * w[k] - f * yb[k]);
        let v: [f64; 3] = std::array::from_fn(|k| cy * w[k] - f * xb[k]);
        [u, v, w]
    }
}

/// `h (x, y, 1)` as `(u w, v w, w)`.
#[inline]
pub fn apply_homography(h: &Mat3, p: [f64; 2]) -> (f64, f64, f64) {
    let r = |row: &[f64; 3]| row[0] * p[0] + row[1] * p[1] + row[2];
    (r(&h[0]), r(&h[1]), r(&h[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn level(h: f64) -> ViewPose {
        ViewPose {
            body_height_m: h,
            roll_rad: 0.0,
            pitch_rad: 0.0,
        }
    }

    #[test]
    fn the_image_centre_looks_straight_down_and_the_top_towards_the_nose() {
        let cam = CameraModel::twin_downward();
        let centre = cam
            .pixel_to_floor(cam.principal_point(), &level(0.5))
            .unwrap();
        assert!(centre[0].abs() < 1e-12 && centre[1].abs() < 1e-12);
        // The top edge's middle: 35 degrees ahead at 0.46 m below the lens.
        let top = cam.pixel_to_floor([159.5, -0.5], &level(0.5)).unwrap();
        assert!(
            (top[0] - 0.46 * 35f64.to_radians().tan()).abs() < 1e-9,
            "{top:?}"
        );
        assert!(top[1].abs() < 1e-12);
        // The right edge is the drone's right: negative y.
        let right = cam.pixel_to_floor([319.0, 119.5], &level(0.5)).unwrap();
        assert!(right[1] < -0.3 && right[0].abs() < 1e-12);
    }

    #[test]
    fn pixel_to_floor_and_back_round_trip_under_tilt() {
        let cam = CameraModel::twin_downward();
        let pose = ViewPose {
            body_height_m: 0.63,
            roll_rad: 0.12,
            pitch_rad: -0.2,
        };
        for &pixel in &[[0.0, 0.0], [319.0, 239.0], [100.5, 30.25], [250.0, 200.0]] {
            let floor = cam.pixel_to_floor(pixel, &pose).unwrap();
            let back = cam.floor_to_pixel(floor, &pose).unwrap();
            assert!(
                (back[0] - pixel[0]).abs() < 1e-9 && (back[1] - pixel[1]).abs() < 1e-9,
                "{pixel:?} -> {floor:?} -> {back:?}"
            );
        }
        // Pitching the nose down (positive pitch about y) turns the belly, and the view,
        // backwards.
        let nose_down = ViewPose {
            pitch_rad: 0.2,
            ..level(0.5)
        };
        let seen = cam
            .pixel_to_floor(cam.principal_point(), &nose_down)
            .unwrap();
        assert!(seen[0] < -0.05, "{seen:?}");
        // Rolling right side down (positive roll about x) turns the view to the left.
        let roll_right = ViewPose {
            roll_rad: 0.2,
            ..level(0.5)
        };
        let seen = cam
            .pixel_to_floor(cam.principal_point(), &roll_right)
            .unwrap();
        assert!(seen[1] > 0.05, "{seen:?}");
    }

    #[test]
    fn a_tilted_range_reading_is_corrected_to_the_height() {
        let h = body_height_from_range(0.5 / (0.1f64.cos() * 0.2f64.cos()), 0.1, 0.2);
        assert!((h - 0.5).abs() < 1e-12);
    }
}
