//! The offscreen renderer: a bevy App without a window, pumped by hand, that draws the scene
//! into an image and copies it back to the CPU (a screenshot of the image target). It renders
//! only when asked — physics never waits for it — and only the camera being captured is
//! active. On a machine without a GPU it runs on Mesa's lavapipe.

use crate::controller::BodyState;
use crate::scene::{self, SceneEntities, SceneOptions};
use crate::vehicle::OnboardCamera;
use aerie_agent::vehicle::Image as Photo;
use aerie_agent::world::World;
use bevy::app::SubApps;
use bevy::camera::RenderTarget;
use bevy::image::Image;
use bevy::prelude::*;
use bevy::render::render_resource::PollType;
use bevy::render::renderer::RenderDevice;
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::render::RenderPlugin;
use bevy::window::ExitCondition;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderConfig {
    pub width: u32,
    pub height: u32,
    pub msaa: bool,
    pub shadows: bool,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            msaa: false,
            shadows: false,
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

/// Frames to pump before giving up on a screenshot.
const MAX_FRAMES_PER_CAPTURE: usize = 20;
/// Frames drawn before the first capture.
const WARM_UP_FRAMES: usize = 3;
/// The onboard camera sits this far below the body centre.
const CAMERA_BELOW_M: f32 = 0.04;

pub struct Renderer {
    apps: SubApps,
    scene: SceneEntities,
    target: Handle<Image>,
    captured: Arc<Mutex<Vec<Image>>>,
    frames: usize,
}

impl Renderer {
    /// Builds the scene for `world`. Fails with `NoAdapter` where there is no Vulkan device.
    pub fn new(world: &World, cfg: RenderConfig) -> Result<Self, RenderError> {
        // bevy panics when it finds no adapter; turn that into an error that says what to
        // install, rather than a backtrace.
        let built = quietly_catch(|| {
            let mut app = App::new();
            app.add_plugins(
                DefaultPlugins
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
                    .disable::<bevy::log::LogPlugin>(),
            );
            app.finish();
            app.cleanup();
            std::mem::take(app.sub_apps_mut())
        });
        let mut apps = built.map_err(|e| RenderError::NoAdapter(panic_text(&e)))?;
        let target = apps
            .main
            .world_mut()
            .resource_mut::<Assets<Image>>()
            .add(scene::render_target(cfg.width, cfg.height));
        let opts = SceneOptions {
            shadows: cfg.shadows,
            msaa: cfg.msaa,
        };
        let scene = scene::build(
            apps.main.world_mut(),
            world,
            RenderTarget::Image(target.clone().into()),
            &opts,
        );
        Ok(Self {
            apps,
            scene,
            target,
            captured: Arc::new(Mutex::new(Vec::new())),
            frames: 0,
        })
    }

    /// Frames rendered so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Moves the drone model and the cameras to a body pose (room frame).
    pub fn set_pose(&mut self, body: &BodyState) {
        let w = self.apps.main.world_mut();
        // bevy and rapier each link their own build of glam; cross over through arrays.
        let p = Vec3::from_array(body.position_m.as_vec3().to_array());
        let q = Quat::from_array(body.attitude.as_quat().to_array());
        let pose = Transform::from_translation(p).with_rotation(q);
        *w.get_mut::<Transform>(self.scene.drone).expect("drone") = pose;
        let mount = Transform::from_xyz(0.0, 0.0, -CAMERA_BELOW_M).looking_to(-Vec3::Z, Vec3::X);
        *w.get_mut::<Transform>(self.scene.onboard_camera)
            .expect("camera") = pose.mul_transform(mount);
        let nose = Transform::from_xyz(0.1, 0.0, 0.0).looking_to(Vec3::X, Vec3::Z);
        *w.get_mut::<Transform>(self.scene.forward_camera)
            .expect("camera") = pose.mul_transform(nose);
        *w.get_mut::<Transform>(self.scene.chase_camera)
            .expect("camera") = scene::chase_camera_transform(p);
    }

    /// Renders one frame from `view` and reads it back.
    pub fn capture(&mut self, view: View) -> Result<Photo, RenderError> {
        self.select(view);
        // The very first frames compile pipelines and may draw nothing.
        while self.frames < WARM_UP_FRAMES {
            self.update();
        }
        self.request();
        for _ in 0..MAX_FRAMES_PER_CAPTURE {
            self.update();
            if let Some(image) = self.captured.lock().expect("capture lock").pop() {
                return to_photo(image);
            }
        }
        Err(RenderError::NoImage(MAX_FRAMES_PER_CAPTURE))
    }

    /// Renders `n` frames from `view`, each read back, pipelining the read-backs; returns how
    /// many images arrived (the render bench).
    pub fn render_frames(&mut self, view: View, n: usize) -> usize {
        self.select(view);
        let mut got = 0;
        // Request a frame each update for `n` updates, then only pump until the last arrives.
        for i in 0..n + MAX_FRAMES_PER_CAPTURE {
            if got >= n {
                break;
            }
            if i < n {
                self.request();
            }
            self.update();
            got += self
                .captured
                .lock()
                .expect("capture lock")
                .drain(..)
                .count();
        }
        got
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

    /// Asks for a copy of the target after the next frame.
    fn request(&mut self) {
        let w = self.apps.main.world_mut();
        let sink = self.captured.clone();
        w.spawn(Screenshot::image(self.target.clone())).observe(
            move |ev: On<ScreenshotCaptured>| {
                sink.lock().expect("capture lock").push(ev.image.clone());
            },
        );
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
}

/// A renderer made on the first photo, so flights that take none never start bevy.
pub struct LazyCamera {
    world: World,
    config: RenderConfig,
    renderer: Option<Renderer>,
}

impl LazyCamera {
    pub fn new(world: World, config: RenderConfig) -> Self {
        Self {
            world,
            config,
            renderer: None,
        }
    }
}

impl OnboardCamera for LazyCamera {
    fn capture(&mut self, body: &BodyState) -> Result<Photo, String> {
        if self.renderer.is_none() {
            self.renderer =
                Some(Renderer::new(&self.world, self.config).map_err(|e| e.to_string())?);
        }
        OnboardCamera::capture(self.renderer.as_mut().expect("made above"), body)
    }
}

fn to_photo(image: Image) -> Result<Photo, RenderError> {
    let rgba = image
        .try_into_dynamic()
        .map_err(|e| RenderError::BadImage(e.to_string()))?
        .to_rgba8();
    Ok(Photo {
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
    })
}

/// `catch_unwind` that keeps this thread's panic off stderr (its message goes into the error
/// instead); panics on other threads still reach the previous hook.
fn quietly_catch<T>(f: impl FnOnce() -> T) -> std::thread::Result<T> {
    type Hook = dyn Fn(&std::panic::PanicHookInfo<'_>) + Send + Sync;
    let previous: Arc<Hook> = Arc::from(std::panic::take_hook());
    let me = std::thread::current().id();
    let others = previous.clone();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().id() != me {
            others(info)
        }
    }));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    drop(std::panic::take_hook());
    std::panic::set_hook(Box::new(move |info| previous(info)));
    result
}

fn panic_text(e: &Box<dyn std::any::Any + Send>) -> String {
    e.downcast_ref::<String>()
        .cloned()
        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "bevy panicked while starting the renderer".into())
}
