//! The offscreen renderer: a bevy App without a window, pumped by hand, that draws the scene
//! into an image and copies it back to the CPU. It renders only when asked — physics never
//! waits for it — and only the camera being captured is active. On a machine without a GPU it
//! runs on Mesa's lavapipe.
//!
//! The copy back is ours, not bevy's screenshot: one read-back buffer made once and reused,
//! filled and mapped right after the frame that drew the image, so the image is the pose just
//! set and the copy costs a few percent of a frame (`aerie bench render` measures it).

use crate::flight::camera::OnboardCamera;
use crate::flight::controller::BodyState;
use crate::gpu::adapter;
use crate::scene::city::{self, CityScene, LandmarkPin};
pub use crate::scene::indoor::Shading;
use crate::scene::indoor::{self, SceneEntities, SceneOptions};
use aerie_agent::flying::vehicle::Image as Photo;
use aerie_agent::indoor::world::World;
use bevy::app::{AppLabel, SubApps};
use bevy::camera::RenderTarget;
use bevy::image::Image;
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::{
    Buffer, BufferDescriptor, BufferUsages, CommandEncoderDescriptor, Extent3d, MapMode, PollType,
    TexelCopyBufferInfo, TexelCopyBufferLayout,
};
use bevy::render::renderer::{RenderDevice, RenderQueue};
use bevy::render::texture::GpuImage;
use bevy::render::{RenderApp, RenderPlugin};
use bevy::window::ExitCondition;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderConfig {
    pub width: u32,
    pub height: u32,
    pub msaa: bool,
    /// Needs `shading: pbr`.
    pub shadows: bool,
    #[serde(default)]
    pub shading: Shading,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            msaa: false,
            shadows: false,
            shading: Shading::Matte,
        }
    }
}

impl RenderConfig {
    /// Shadows and 4x MSAA, in bevy's PBR: the slower, fuller picture.
    pub fn with_shadows(self) -> Self {
        Self {
            msaa: true,
            shadows: true,
            shading: Shading::Pbr,
            ..self
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no GPU or Vulkan adapter was found ({0}); on Debian install mesa-vulkan-drivers and \
         libvulkan1 for the lavapipe software renderer"
    )]
    NoAdapter(String),
    #[error("the renderer produced no image after {0} frames")]
    NoImage(usize),
    #[error("the rendered image could not be read: {0}")]
    BadImage(String),
    #[error("shadows need the PBR shading (matte surfaces do not sample shadow maps)")]
    ShadowsNeedPbr,
    #[error("a {0}x{1} image has no pixels")]
    EmptyImage(u32, u32),
    #[error(
        "a {width}x{height} image is larger than the adapter's largest texture ({max} a side)"
    )]
    TooLarge { width: u32, height: u32, max: u32 },
}

/// Which camera to capture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// Under the drone, looking straight down, image top towards the drone's nose.
    Onboard,
    /// On the drone's nose, looking ahead.
    Forward,
    /// Above and behind the drone, looking at it.
    Chase,
}

/// Frames to pump before giving up on an image (the target reaches the GPU a frame or two
/// after it is made).
const MAX_FRAMES_PER_CAPTURE: usize = 20;
/// Frames drawn before the first capture.
const WARM_UP_FRAMES: usize = 3;
/// Bytes per RGBA8 pixel.
const PIXEL_BYTES: u32 = 4;

/// What a renderer draws, which decides where its cameras sit on the drone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Drawn {
    /// The indoor room (`scene::indoor`).
    Room,
    /// A city from OSM with its landmark pins (`scene::city::draw`).
    City,
}

pub struct Renderer {
    apps: SubApps,
    drawn: Drawn,
    scene: SceneEntities,
    target: Handle<Image>,
    size: [u32; 2],
    /// Where the target is copied to be mapped; made on the first capture.
    readback: Option<Buffer>,
    frames: usize,
}

impl Renderer {
    /// Builds the scene for `world`. Fails with `NoAdapter` where there is no Vulkan device.
    pub fn new(world: &World, cfg: RenderConfig) -> Result<Self, RenderError> {
        Self::start(cfg, Drawn::Room, |app_world, target, opts| {
            indoor::build(app_world, world, target, opts)
        })
    }

    /// Builds `scene` with `pins` marked. The forward view is the drone's camera for photos
    /// (its heading, pitched down 10 degrees, 70 degrees across); the chase view looks at the
    /// drone from behind and above.
    pub fn city(
        scene: &CityScene,
        pins: &[LandmarkPin],
        cfg: RenderConfig,
    ) -> Result<Self, RenderError> {
        let aspect = cfg.width as f32 / cfg.height.max(1) as f32;
        Self::start(cfg, Drawn::City, |app_world, target, opts| {
            city::draw::build(app_world, scene, pins, target, opts, aspect)
        })
    }

    /// Checks `cfg`, starts bevy and builds the scene with `build`.
    fn start(
        cfg: RenderConfig,
        drawn: Drawn,
        build: impl FnOnce(&mut bevy::prelude::World, RenderTarget, &SceneOptions) -> SceneEntities,
    ) -> Result<Self, RenderError> {
        if cfg.shadows && cfg.shading != Shading::Pbr {
            return Err(RenderError::ShadowsNeedPbr);
        }
        if cfg.width == 0 || cfg.height == 0 {
            return Err(RenderError::EmptyImage(cfg.width, cfg.height));
        }
        // bevy panics when it finds no adapter: ask first, so that is an error that says what
        // to install rather than a backtrace.
        let facts = adapter().map_err(RenderError::NoAdapter)?;
        let max = facts.max_texture_side;
        if cfg.width > max || cfg.height > max {
            return Err(RenderError::TooLarge {
                width: cfg.width,
                height: cfg.height,
                max,
            });
        }
        // Anything else bevy panics on while starting still becomes an error; the default hook
        // prints its message (no process-wide hook is swapped, which raced in parallel tests).
        let built = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut app = App::new();
            let plugins = DefaultPlugins
                .set(WindowPlugin {
                    primary_window: None,
                    exit_condition: ExitCondition::DontExit,
                    ..default()
                })
                .set(RenderPlugin {
                    synchronous_pipeline_compilation: true,
                    ..default()
                })
                // Frames are rendered one at a time, on demand, so pipelining gains nothing
                // and would put the image one frame behind the pose.
                .disable::<bevy::render::pipelined_rendering::PipelinedRenderingPlugin>()
                // Several renderers may live in one process (tests); the first sets the logger.
                .disable::<bevy::log::LogPlugin>();
            // winit allows one event loop per process, and the window (`--features window`)
            // needs it; the offscreen renderer has no use for one.
            #[cfg(feature = "window")]
            let plugins = plugins.disable::<bevy::winit::WinitPlugin>();
            app.add_plugins(plugins);
            crate::scene::lambert::add_to(&mut app);
            app.finish();
            app.cleanup();
            std::mem::take(app.sub_apps_mut())
        }));
        let mut apps = built.map_err(|e| RenderError::NoAdapter(panic_text(&e)))?;
        let target = apps
            .main
            .world_mut()
            .resource_mut::<Assets<Image>>()
            .add(indoor::render_target(cfg.width, cfg.height));
        let opts = SceneOptions {
            shadows: cfg.shadows,
            msaa: cfg.msaa,
            shading: cfg.shading,
        };
        let scene = build(
            apps.main.world_mut(),
            RenderTarget::Image(target.clone().into()),
            &opts,
        );
        Ok(Self {
            apps,
            drawn,
            scene,
            target,
            size: [cfg.width, cfg.height],
            readback: None,
            frames: 0,
        })
    }

    /// Frames rendered so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Moves the drone model and the cameras to a body pose (room or scene frame).
    pub fn set_pose(&mut self, body: &BodyState) {
        let w = self.apps.main.world_mut();
        match self.drawn {
            Drawn::Room => indoor::place(w, &self.scene, body),
            Drawn::City => city::draw::place(w, &self.scene, body),
        }
    }

    /// Renders one frame from `view` and reads it back.
    pub fn capture(&mut self, view: View) -> Result<Photo, RenderError> {
        self.select(view);
        // The very first frames compile pipelines and may draw nothing.
        while self.frames < WARM_UP_FRAMES {
            self.update();
        }
        for _ in 0..MAX_FRAMES_PER_CAPTURE {
            self.update();
            if let Some(photo) = self.read_back()? {
                return Ok(photo);
            }
        }
        Err(RenderError::NoImage(MAX_FRAMES_PER_CAPTURE))
    }

    /// Renders `n` frames from `view`, each read back to the CPU (the render bench).
    pub fn render_frames(&mut self, view: View, n: usize) -> Result<(), RenderError> {
        for _ in 0..n {
            self.capture(view)?;
        }
        Ok(())
    }

    /// Renders `n` frames from `view` and reads none back: the bench's baseline, what the
    /// frames cost without the copy to the CPU.
    pub fn render_only(&mut self, view: View, n: usize) {
        self.select(view);
        for _ in 0..n {
            self.update();
        }
    }

    /// Copies the target as the last frame left it into the read-back buffer and maps it;
    /// `None` while the target is not on the GPU yet.
    fn read_back(&mut self) -> Result<Option<Photo>, RenderError> {
        let [width, height] = self.size;
        let padded_row = RenderDevice::align_copy_bytes_per_row((width * PIXEL_BYTES) as usize);
        let render = self
            .apps
            .sub_apps
            .get(&RenderApp.intern())
            .expect("the render plugin adds its sub-app")
            .world();
        let Some(gpu_image) = render
            .resource::<RenderAssets<GpuImage>>()
            .get(&self.target)
        else {
            return Ok(None);
        };
        let device = render.resource::<RenderDevice>();
        let queue = render.resource::<RenderQueue>();
        let buffer = self
            .readback
            .get_or_insert_with(|| {
                device.create_buffer(&BufferDescriptor {
                    label: Some("onboard camera read-back"),
                    size: (padded_row * height as usize) as u64,
                    usage: BufferUsages::COPY_DST | BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                })
            })
            .clone();
        let mut encoder = device.create_command_encoder(&CommandEncoderDescriptor {
            label: Some("read back the camera image"),
        });
        encoder.copy_texture_to_buffer(
            gpu_image.texture.as_image_copy(),
            TexelCopyBufferInfo {
                buffer: &buffer,
                layout: TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row as u32),
                    rows_per_image: None,
                },
            },
            Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        let slice = buffer.slice(..);
        let mapped = Arc::new(AtomicBool::new(false));
        let done = mapped.clone();
        slice.map_async(MapMode::Read, move |r| {
            done.store(r.is_ok(), Ordering::Release)
        });
        let _ = device.wgpu_device().poll(PollType::Wait {
            submission_index: None,
            timeout: None,
        });
        if !mapped.load(Ordering::Acquire) {
            return Err(RenderError::BadImage(
                "the read-back buffer did not map".into(),
            ));
        }
        let row = (width * PIXEL_BYTES) as usize;
        let mut rgba = Vec::with_capacity(row * height as usize);
        {
            let bytes = slice.get_mapped_range();
            for r in bytes.chunks_exact(padded_row) {
                rgba.extend_from_slice(&r[..row]);
            }
        }
        buffer.unmap();
        Ok(Some(Photo {
            width,
            height,
            rgba,
        }))
    }

    /// Makes `view`'s camera the only active one.
    fn select(&mut self, view: View) {
        let on = match view {
            View::Onboard => self.scene.onboard_camera,
            View::Forward => self.scene.forward_camera,
            View::Chase => self.scene.chase_camera,
        };
        let all = [
            self.scene.onboard_camera,
            self.scene.forward_camera,
            self.scene.chase_camera,
        ];
        let w = self.apps.main.world_mut();
        for camera in all {
            w.get_mut::<Camera>(camera).expect("camera").is_active = camera == on;
        }
    }

    fn update(&mut self) {
        self.apps.update();
        self.frames += 1;
        // Wait for the GPU so a frame's cost is paid inside the frame that made it.
        let _ = self
            .apps
            .main
            .world()
            .resource::<RenderDevice>()
            .wgpu_device()
            .poll(PollType::Wait {
                submission_index: None,
                timeout: None,
            });
    }
}

impl OnboardCamera for Renderer {
    fn capture(&mut self, body: &BodyState) -> Result<Photo, String> {
        self.set_pose(body);
        Renderer::capture(self, View::Onboard).map_err(|e| e.to_string())
    }

    fn size(&self) -> [u32; 2] {
        self.size
    }
}

fn panic_text(e: &Box<dyn std::any::Any + Send>) -> String {
    e.downcast_ref::<String>()
        .cloned()
        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "bevy panicked while starting the renderer".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_configs_are_refused_before_bevy_starts() {
        let world = World::demo_room();
        let shadows = RenderConfig {
            shadows: true,
            ..RenderConfig::default()
        };
        assert!(matches!(
            Renderer::new(&world, shadows),
            Err(RenderError::ShadowsNeedPbr)
        ));
        let empty = RenderConfig {
            width: 0,
            ..RenderConfig::default()
        };
        assert!(matches!(
            Renderer::new(&world, empty),
            Err(RenderError::EmptyImage(0, 240))
        ));
    }

    #[test]
    fn an_image_wider_than_the_largest_texture_is_refused_before_allocating() {
        let world = World::demo_room();
        let huge = RenderConfig {
            width: 100_000,
            ..RenderConfig::default()
        };
        match Renderer::new(&world, huge) {
            Err(RenderError::TooLarge { width, max, .. }) => assert!(width > max),
            // Without an adapter the renderer cannot start at all; say so, not pass.
            Err(RenderError::NoAdapter(why)) => panic!("this test needs an adapter: {why}"),
            Err(other) => panic!("{other}"),
            Ok(_) => panic!("a 100000-pixel-wide image was accepted"),
        }
    }
}
