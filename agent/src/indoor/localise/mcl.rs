//! Monte Carlo localisation over the floor map: particles of (x, y, yaw) moved by visual
//! odometry (frame-to-frame ORB matches fitted rigidly on the floor), else by the vehicle's
//! own odometry, and weighted by one whole-frame fit against the map.
//!
//! The map is matched once per frame, not once per particle: the frame's features are
//! matched to the map features near the cloud and fitted (RANSAC) to one measured pose, and
//! each particle is weighed by a Gaussian on its distance to that pose, so a particle costs
//! a few multiplications and 1,000 of them are cheap. A run of bad updates (a textured frame
//! that fits nowhere near the cloud) matches the frame against the whole map and restarts
//! the cloud there; a plain patch (too few features to fit) only dead-reckons. One
//! hypothesis is kept at a time: the whole-map fit is the strongest consensus, and the
//! floor's pattern never repeats.

use super::camera::{body_height_from_range, CameraModel, ViewPose};
use super::floor_map::FloorMap;
use super::gray::GrayImage;
use super::ground_view::GroundView;
use super::matching::match_ratio;
use super::orb::{self, Descriptor, OrbConfig};
use super::rigid::{fit_ransac, wrap_angle, RansacConfig, RigidFit};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MclConfig {
    pub particles: usize,
    pub features_per_frame: usize,
    pub fast_threshold: u8,
    /// Lowe's ratio: nearest over second-nearest Hamming distance below this.
    pub ratio: f64,
    /// Matches further than this many bits are dropped.
    pub max_hamming: u32,
    /// Inliers a fit needs, to the map or to the previous frame.
    pub min_matches: usize,
    pub inlier_threshold_m: f64,
    pub ransac_iterations: u32,
    /// Lower bounds of the measurement's standard deviations (the fit's own spread is used
    /// when larger).
    pub sigma_xy_m: f64,
    pub sigma_yaw_rad: f64,
    /// Motion noise (standard deviation) per update: a floor plus a share of the motion.
    pub motion_noise_xy_m: f64,
    pub motion_noise_xy_per_m: f64,
    pub motion_noise_yaw_rad: f64,
    pub motion_noise_yaw_per_rad: f64,
    /// Noise per update when neither vision nor odometry says how the drone moved.
    pub unknown_motion_noise_xy_m: f64,
    pub unknown_motion_noise_yaw_rad: f64,
    /// Resample when the effective sample size falls below this share of the particles.
    pub ess_fraction: f64,
    /// Bad updates in a row before the whole map is searched.
    pub bad_updates_before_reinit: u32,
    /// A fit further than this (plus three spreads) from the cloud is a bad update.
    pub gate_xy_m: f64,
    pub gate_yaw_rad: f64,
    /// Past this spread the filter says it is lost and searches the whole map.
    pub lost_spread_m: f64,
    /// Radius, beyond the cloud's three spreads, around each feature's predicted place in
    /// which its map match is looked for.
    pub search_margin_m: f64,
    /// Match consecutive frames for the motion update (else odometry only).
    pub visual_odometry: bool,
    /// Side of the floor, around the middle of the view, that features are read from: the
    /// whole view at the first layer (0.64 x 0.86 m at 0.5 m), less of it higher up.
    pub max_view_m: f64,
}

impl Default for MclConfig {
    fn default() -> Self {
        Self {
            particles: 1000,
            features_per_frame: 300,
            fast_threshold: 12,
            ratio: 0.8,
            max_hamming: 70,
            min_matches: 10,
            inlier_threshold_m: 0.012,
            ransac_iterations: 200,
            sigma_xy_m: 0.01,
            sigma_yaw_rad: 0.01,
            motion_noise_xy_m: 0.002,
            motion_noise_xy_per_m: 0.05,
            motion_noise_yaw_rad: 0.003,
            motion_noise_yaw_per_rad: 0.05,
            unknown_motion_noise_xy_m: 0.03,
            unknown_motion_noise_yaw_rad: 0.05,
            ess_fraction: 0.5,
            bad_updates_before_reinit: 3,
            gate_xy_m: 0.1,
            gate_yaw_rad: 0.3,
            lost_spread_m: 0.3,
            search_margin_m: 0.1,
            visual_odometry: true,
            max_view_m: 1.25,
        }
    }
}

impl MclConfig {
    /// PiDrone's filter: 30 particles, 200 features, a 0.7 ratio test and 10 matches,
    /// weights with sigma 5 cm / 0.01 rad, re-initialised after 10 bad updates.
    pub fn pidrone() -> Self {
        Self {
            particles: 30,
            features_per_frame: 200,
            ratio: 0.7,
            min_matches: 10,
            sigma_xy_m: 0.05,
            sigma_yaw_rad: 0.01,
            bad_updates_before_reinit: 10,
            ..Self::default()
        }
    }
}

/// The vehicle's own dead-reckoned displacement since the previous input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Room frame.
    pub dx_m: f64,
    pub dy_m: f64,
    pub dyaw_rad: f64,
}

pub struct LocaliserInput<'a> {
    pub time_s: f64,
    pub image: &'a GrayImage,
    /// The downward range finder at the body centre (along body -z); `None` when it has no
    /// reading (the last height is kept).
    pub range_m: Option<f64>,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub odometry: Option<Motion>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The frame fitted the map near the cloud.
    Tracking,
    /// No usable fit this update (a plain patch, a blurred frame): moved by odometry only.
    DeadReckoning,
    /// The cloud was restarted from a whole-map fit: the estimate may have jumped.
    Relocalised,
    /// Not localised (never yet, or the spread passed `lost_spread_m`).
    Lost,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionSource {
    Visual,
    Odometry,
    Unknown,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    pub time_s: f64,
    /// Room frame; z is the body centre's height above the floor (range, tilt-corrected,
    /// plus the box under it).
    pub position_m: [f64; 3],
    pub yaw_rad: f64,
    /// Weighted RMS distance of the particles from the estimate.
    pub spread_m: f64,
    pub yaw_spread_rad: f64,
    /// Matches against the map that passed the ratio test, and the fit's inliers.
    pub matches: usize,
    pub inliers: usize,
    pub status: Status,
    pub motion: MotionSource,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LocaliseError {
    #[error("the camera frame is {}x{}, the localiser's camera is {}x{}", got.0, got.1, expected.0, expected.1)]
    FrameSize {
        expected: (u32, u32),
        got: (u32, u32),
    },
    #[error("no range reading yet: the localiser needs the height to read the floor")]
    NoHeight,
}

/// One frame's features on the floor, in the heading frame (see `camera`).
#[derive(Debug, Clone, Default)]
pub struct FrameFeatures {
    pub points_m: Vec<[f64; 2]>,
    pub descriptors: Vec<Descriptor>,
    /// Furthest feature from the point below the body.
    pub reach_m: f64,
    /// Height of the body centre above the floor (not a box top) the frame was read at.
    pub body_height_m: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Particle {
    x: f64,
    y: f64,
    yaw: f64,
}

pub struct Localiser {
    map: Arc<FloorMap>,
    camera: CameraModel,
    config: MclConfig,
    rng: ChaCha8Rng,
    particles: Vec<Particle>,
    log_weights: Vec<f64>,
    localised: bool,
    bad_updates: u32,
    previous: Option<FrameFeatures>,
    body_height_m: Option<f64>,
    /// Consecutive range readings far from the trusted height.
    height_jumps: u32,
}

/// Between two frames (1/20 s) the height changes by centimetres; a reading further than this
/// from the last trusted height is held back as a likely outlier...
const HEIGHT_GATE_M: f64 = 0.12;
/// ...until this many readings in a row say so (a real step: a box's edge, a climb).
const HEIGHT_JUMPS_TO_ACCEPT: u32 = 3;

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = rng.random::<f64>().max(1e-300);
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

impl Localiser {
    /// A filter that knows nothing yet: the first update searches the whole map.
    pub fn new(map: Arc<FloorMap>, camera: CameraModel, config: MclConfig, seed: u64) -> Self {
        let mut localiser = Self {
            map,
            camera,
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            particles: Vec::new(),
            log_weights: Vec::new(),
            localised: false,
            bad_updates: 0,
            previous: None,
            body_height_m: None,
            height_jumps: 0,
        };
        localiser.start_unknown();
        localiser
    }

    pub fn config(&self) -> &MclConfig {
        &self.config
    }

    /// Particles around a known pose, `spread_m` the standard deviation in x and y (yaw
    /// gets a tenth of it in radians per metre, at least 0.01 rad).
    pub fn start_at(&mut self, x: f64, y: f64, yaw: f64, spread_m: f64) {
        let n = self.config.particles.max(1);
        let yaw_spread = (spread_m * 0.1).max(0.01);
        self.particles = (0..n)
            .map(|_| Particle {
                x: x + spread_m * gaussian(&mut self.rng),
                y: y + spread_m * gaussian(&mut self.rng),
                yaw: wrap_angle(yaw + yaw_spread * gaussian(&mut self.rng)),
            })
            .collect();
        self.log_weights = vec![0.0; n];
        self.localised = true;
        self.bad_updates = 0;
    }

    /// Global localisation: particles all over the floor, any heading; the next frame is
    /// matched against the whole map.
    pub fn start_unknown(&mut self) {
        let n = self.config.particles.max(1);
        let [w, d] = self.map.extent_m();
        self.particles = (0..n)
            .map(|_| Particle {
                x: self.rng.random_range(0.0..w),
                y: self.rng.random_range(0.0..d),
                yaw: self
                    .rng
                    .random_range(-std::f64::consts::PI..std::f64::consts::PI),
            })
            .collect();
        self.log_weights = vec![0.0; n];
        self.localised = false;
        self.bad_updates = 0;
    }

    /// A range reading is trusted only when it is near the last height, or when readings have
    /// agreed on a new height for a few frames: an IR range finder's outliers (a reflection, a
    /// missed return) would otherwise jump the height, and with it the scale of every frame
    /// and the altitude the flight controller is sent.
    fn gate_height(&mut self, height_m: f64) -> f64 {
        let Some(previous) = self.body_height_m else {
            return height_m;
        };
        if (height_m - previous).abs() <= HEIGHT_GATE_M {
            self.height_jumps = 0;
            return height_m;
        }
        self.height_jumps += 1;
        if self.height_jumps >= HEIGHT_JUMPS_TO_ACCEPT {
            self.height_jumps = 0;
            height_m
        } else {
            previous
        }
    }

    /// The frame's features on the floor (the costly half of an update, separate so a bench
    /// can time it).
    pub fn frame_features(
        &mut self,
        input: &LocaliserInput,
    ) -> Result<FrameFeatures, LocaliseError> {
        let (w, h) = (self.camera.width, self.camera.height);
        let got = (input.image.width, input.image.height);
        if got != (w, h) || input.image.pixels.len() != w as usize * h as usize {
            return Err(LocaliseError::FrameSize {
                expected: (w, h),
                got,
            });
        }
        let reading = input
            .range_m
            .filter(|r| r.is_finite() && *r > 0.0)
            .map(|r| body_height_from_range(r, input.roll_rad, input.pitch_rad));
        if let Some(height) = reading {
            let floor_height = self.floor_height(height);
            self.body_height_m = Some(self.gate_height(floor_height));
        }
        let body_height_m = self.body_height_m.ok_or(LocaliseError::NoHeight)?;
        let pose = ViewPose {
            body_height_m,
            roll_rad: input.roll_rad,
            pitch_rad: input.pitch_rad,
        };
        let mut features = FrameFeatures {
            body_height_m,
            ..FrameFeatures::default()
        };
        let params = self.map.params();
        let Some(view) = GroundView::new(
            input.image,
            &self.camera,
            &pose,
            params.pixels_per_m,
            self.config.max_view_m,
        ) else {
            return Ok(features);
        };
        let config = OrbConfig {
            fast_threshold: self.config.fast_threshold,
            max_features: self.config.features_per_frame,
            bucket_px: params.bucket_px,
        };
        let blurred = view.image.blurred();
        for f in orb::extract_with(&view.image, &blurred, &config, |x, y| view.patch_seen(x, y)) {
            let p = view.floor_point(f.keypoint.x, f.keypoint.y);
            features.reach_m = features.reach_m.max(p[0].hypot(p[1]));
            features.points_m.push(p);
            features.descriptors.push(f.descriptor);
        }
        Ok(features)
    }

    /// The body's height above the floor from the range finder's height above whatever is
    /// below it. Over a box the range reads its top, so the floor (which the map is of) is
    /// the box's height further down; the world file says where boxes stand. Near a box's
    /// edge the estimate may be on the wrong side of it for a frame, so there the reading is
    /// read as floor or box top, whichever keeps the height nearest the last one: the range
    /// steps by a box's height in one frame, a drone does not.
    fn floor_height(&self, range_height: f64) -> f64 {
        const BOX_EDGE_MARGIN_M: f64 = 0.15;
        let cloud = self.summary();
        let at = [cloud.x, cloud.y];
        let under = if self.localised {
            self.map.surface_height_m(at)
        } else {
            0.0
        };
        let (Some(previous), true) = (self.body_height_m, self.localised) else {
            return range_height + under;
        };
        let near = self
            .map
            .box_heights_near(at, BOX_EDGE_MARGIN_M + cloud.spread_m);
        std::iter::once(0.0)
            .chain(near)
            .map(|surface| range_height + surface)
            .min_by(|a, b| (a - previous).abs().total_cmp(&(b - previous).abs()))
            .unwrap_or(range_height + under)
    }

    /// One filter step from a frame and what the vehicle knows of its motion.
    pub fn update(&mut self, input: &LocaliserInput) -> Result<Estimate, LocaliseError> {
        let features = self.frame_features(input)?;
        Ok(self.update_with_features(input, features))
    }

    fn ransac(&self) -> RansacConfig {
        RansacConfig {
            iterations: self.config.ransac_iterations,
            inlier_threshold_m: self.config.inlier_threshold_m,
            min_inliers: self.config.min_matches,
        }
    }

    /// The filter step after [`Localiser::frame_features`].
    pub fn update_with_features(
        &mut self,
        input: &LocaliserInput,
        features: FrameFeatures,
    ) -> Estimate {
        let motion = self.predict(&features, input.odometry);
        let mut status = None;
        let (mut matches, mut inliers) = (0, 0);
        let textured = features.points_m.len() >= self.config.min_matches;
        if !self.localised {
            if let Some((fit, m)) = self.fit_to_map(&features, Search::Anywhere) {
                self.restart_at(&fit);
                (matches, inliers) = (m, fit.inliers.len());
                status = Some(Status::Relocalised);
            }
        } else if textured {
            let cloud = self.summary();
            // Each feature is looked for where the cloud's pose puts it, as far off as the
            // cloud's spread (and its yaw spread at the feature's distance) allows.
            let search = Search::Guided {
                pose: [cloud.x, cloud.y, cloud.yaw],
                radius_m: self.config.search_margin_m + 3.0 * cloud.spread_m,
                radius_per_m: 3.0 * cloud.yaw_spread,
            };
            let fit = self.fit_to_map(&features, search);
            let near = fit.as_ref().filter(|(f, _)| {
                let d = (f.translation_m[0] - cloud.x).hypot(f.translation_m[1] - cloud.y);
                let dyaw = wrap_angle(f.yaw_rad - cloud.yaw).abs();
                d <= self.config.gate_xy_m + 3.0 * cloud.spread_m
                    && dyaw <= self.config.gate_yaw_rad + 3.0 * cloud.yaw_spread
            });
            if let Some((f, m)) = near {
                self.weigh(f);
                self.bad_updates = 0;
                (matches, inliers) = (*m, f.inliers.len());
                status = Some(Status::Tracking);
            } else {
                self.bad_updates += 1;
                if let Some((f, m)) = &fit {
                    (matches, inliers) = (*m, f.inliers.len());
                }
            }
            if self.bad_updates >= self.config.bad_updates_before_reinit {
                if let Some((f, m)) = self.fit_to_map(&features, Search::Anywhere) {
                    self.restart_at(&f);
                    (matches, inliers) = (m, f.inliers.len());
                    status = Some(Status::Relocalised);
                }
            }
        }
        self.resample_if_degenerate();
        let body_height_m = features.body_height_m;
        self.previous = Some(features);
        let cloud = self.summary();
        if cloud.spread_m > self.config.lost_spread_m {
            self.localised = false;
        }
        let status = match status {
            Some(s) => s,
            None if !self.localised => Status::Lost,
            None => Status::DeadReckoning,
        };
        Estimate {
            time_s: input.time_s,
            position_m: [cloud.x, cloud.y, body_height_m],
            yaw_rad: cloud.yaw,
            spread_m: cloud.spread_m,
            yaw_spread_rad: cloud.yaw_spread,
            matches,
            inliers,
            status,
            motion,
        }
    }

    /// Moves every particle by the frame-to-frame fit, else the odometry, with noise.
    fn predict(&mut self, features: &FrameFeatures, odometry: Option<Motion>) -> MotionSource {
        let previous = self.previous.take();
        let visual = match previous {
            Some(previous) if self.config.visual_odometry => {
                self.frame_to_frame(&previous, features)
            }
            _ => None,
        };
        let c = &self.config;
        let (source, step, dyaw) = match (visual, odometry) {
            (Some(fit), _) => (MotionSource::Visual, Some(fit.translation_m), fit.yaw_rad),
            (None, Some(m)) => (MotionSource::Odometry, None, m.dyaw_rad),
            (None, None) => (MotionSource::Unknown, None, 0.0),
        };
        let (sigma_xy, sigma_yaw) = match source {
            MotionSource::Unknown => (c.unknown_motion_noise_xy_m, c.unknown_motion_noise_yaw_rad),
            _ => {
                let dist = match (step, odometry) {
                    (Some(t), _) => t[0].hypot(t[1]),
                    (None, Some(m)) => m.dx_m.hypot(m.dy_m),
                    _ => 0.0,
                };
                (
                    c.motion_noise_xy_m + c.motion_noise_xy_per_m * dist,
                    c.motion_noise_yaw_rad + c.motion_noise_yaw_per_rad * dyaw.abs(),
                )
            }
        };
        for p in &mut self.particles {
            // Visual motion is in the previous heading frame: turn it by each particle's yaw.
            let (dx, dy) = match (step, odometry) {
                (Some(t), _) => {
                    let (s, co) = p.yaw.sin_cos();
                    (co * t[0] - s * t[1], s * t[0] + co * t[1])
                }
                (None, Some(m)) => (m.dx_m, m.dy_m),
                _ => (0.0, 0.0),
            };
            p.x += dx + sigma_xy * gaussian(&mut self.rng);
            p.y += dy + sigma_xy * gaussian(&mut self.rng);
            p.yaw = wrap_angle(p.yaw + dyaw + sigma_yaw * gaussian(&mut self.rng));
        }
        source
    }

    /// The current frame's heading frame in the previous one's: `previous = t + R current`.
    fn frame_to_frame(
        &mut self,
        previous: &FrameFeatures,
        current: &FrameFeatures,
    ) -> Option<RigidFit> {
        let found = match_ratio(
            &current.descriptors,
            &previous.descriptors,
            self.config.ratio,
            self.config.max_hamming,
        );
        let pairs: Vec<_> = found
            .iter()
            .map(|m| (current.points_m[m.query], previous.points_m[m.candidate]))
            .collect();
        let ransac = self.ransac();
        fit_ransac(&pairs, &ransac, &mut self.rng)
    }

    /// The body's pose in the room from the frame's features matched to the map, with the
    /// count of matches that passed the ratio test.
    fn fit_to_map(
        &mut self,
        features: &FrameFeatures,
        search: Search,
    ) -> Option<(RigidFit, usize)> {
        if features.points_m.len() < self.config.min_matches {
            return None;
        }
        let map = Arc::clone(&self.map);
        let (ratio, max_distance) = (self.config.ratio, self.config.max_hamming);
        let pairs: Vec<([f64; 2], [f64; 2])> = match search {
            Search::Anywhere => match_ratio(
                &features.descriptors,
                map.descriptors(),
                ratio,
                max_distance,
            )
            .iter()
            .map(|m| {
                (
                    features.points_m[m.query],
                    map.features()[m.candidate].position_m,
                )
            })
            .collect(),
            Search::Guided {
                pose,
                radius_m,
                radius_per_m,
            } => {
                let (s, c) = pose[2].sin_cos();
                features
                    .points_m
                    .iter()
                    .zip(&features.descriptors)
                    .filter_map(|(p, d)| {
                        let predicted =
                            [pose[0] + c * p[0] - s * p[1], pose[1] + s * p[0] + c * p[1]];
                        let radius = radius_m + radius_per_m * p[0].hypot(p[1]);
                        let (i, best, second) = map.nearest_within(d, predicted, radius)?;
                        let passes =
                            second == u32::MAX || f64::from(best) < ratio * f64::from(second);
                        (best <= max_distance && passes).then(|| (*p, map.features()[i].position_m))
                    })
                    .collect()
            }
        };
        let ransac = self.ransac();
        fit_ransac(&pairs, &ransac, &mut self.rng).map(|fit| (fit, pairs.len()))
    }

    /// Standard deviations of a fit's pose: its residual spread over the inliers' count,
    /// never below the configured floor.
    fn fit_sigmas(&self, fit: &RigidFit) -> (f64, f64) {
        let n = fit.inliers.len().max(1) as f64;
        let xy = (2.0 * fit.rms_m / n.sqrt()).max(self.config.sigma_xy_m);
        // The angle's error is the position error over the features' lever arm (~0.2 m).
        let yaw = (2.0 * fit.rms_m / n.sqrt() / 0.2).max(self.config.sigma_yaw_rad);
        (xy, yaw)
    }

    fn weigh(&mut self, fit: &RigidFit) {
        let (sxy, syaw) = self.fit_sigmas(fit);
        let [mx, my] = fit.translation_m;
        for (p, lw) in self.particles.iter().zip(&mut self.log_weights) {
            let d2 = (p.x - mx).powi(2) + (p.y - my).powi(2);
            let dyaw = wrap_angle(p.yaw - fit.yaw_rad);
            *lw += -0.5 * (d2 / (sxy * sxy) + dyaw * dyaw / (syaw * syaw));
        }
        let max = self
            .log_weights
            .iter()
            .cloned()
            .fold(f64::NEG_INFINITY, f64::max);
        for lw in &mut self.log_weights {
            *lw -= max;
        }
    }

    fn restart_at(&mut self, fit: &RigidFit) {
        let (sxy, _) = self.fit_sigmas(fit);
        self.start_at(fit.translation_m[0], fit.translation_m[1], fit.yaw_rad, sxy);
    }

    fn normalised_weights(&self) -> Vec<f64> {
        let w: Vec<f64> = self.log_weights.iter().map(|lw| lw.exp()).collect();
        let sum: f64 = w.iter().sum();
        let n = w.len() as f64;
        if !(sum > 0.0 && sum.is_finite()) {
            return vec![1.0 / n; w.len()];
        }
        w.into_iter().map(|v| v / sum).collect()
    }

    /// Low-variance (systematic) resampling when the effective sample size is low.
    fn resample_if_degenerate(&mut self) {
        let w = self.normalised_weights();
        let n = w.len();
        let ess = 1.0 / w.iter().map(|v| v * v).sum::<f64>();
        if ess >= self.config.ess_fraction * n as f64 {
            return;
        }
        let step = 1.0 / n as f64;
        let mut target = self.rng.random::<f64>() * step;
        let mut cumulative = w[0];
        let mut i = 0;
        let mut next = Vec::with_capacity(n);
        for _ in 0..n {
            while target > cumulative && i + 1 < n {
                i += 1;
                cumulative += w[i];
            }
            next.push(self.particles[i]);
            target += step;
        }
        self.particles = next;
        self.log_weights = vec![0.0; n];
    }

    fn summary(&self) -> Cloud {
        let w = self.normalised_weights();
        let (mut x, mut y, mut s, mut c) = (0.0, 0.0, 0.0, 0.0);
        for (p, &wi) in self.particles.iter().zip(&w) {
            x += wi * p.x;
            y += wi * p.y;
            s += wi * p.yaw.sin();
            c += wi * p.yaw.cos();
        }
        let yaw = s.atan2(c);
        let (mut var, mut var_yaw) = (0.0, 0.0);
        for (p, &wi) in self.particles.iter().zip(&w) {
            var += wi * ((p.x - x).powi(2) + (p.y - y).powi(2));
            var_yaw += wi * wrap_angle(p.yaw - yaw).powi(2);
        }
        Cloud {
            x,
            y,
            yaw,
            spread_m: var.sqrt(),
            yaw_spread: var_yaw.sqrt(),
        }
    }
}

/// Where the map is searched for a frame's features.
enum Search {
    /// The whole map (global localisation, recovery).
    Anywhere,
    /// Near where `pose` (x, y, yaw) puts each feature: within `radius_m` plus
    /// `radius_per_m` per metre of the feature's distance from the body.
    Guided {
        pose: [f64; 3],
        radius_m: f64,
        radius_per_m: f64,
    },
}

struct Cloud {
    x: f64,
    y: f64,
    yaw: f64,
    spread_m: f64,
    yaw_spread: f64,
}

#[cfg(test)]
mod tests;
