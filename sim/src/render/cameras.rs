//! Cameras that start bevy on their first photo, so flights that take none never pay for
//! it: the indoor drone's downward camera (`LazyCamera`) and the outdoor drone's forward
//! camera over a city (`CityCamera`).

use crate::flight::camera::OnboardCamera;
use crate::flight::controller::BodyState;
use crate::render::{RenderConfig, Renderer, View};
use crate::scene::city::{CityScene, LandmarkPin};
use aerie_agent::flying::vehicle::Image as Photo;
use aerie_agent::indoor::world::World;
use std::sync::Arc;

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

    fn size(&self) -> [u32; 2] {
        [self.config.width, self.config.height]
    }
}

/// The outdoor drone's forward camera: its heading, pitched down 10 degrees, 70 degrees
/// across, over `scene` with `pins` marked; the renderer is made on the first photo. The
/// scene is shared (`Arc`) with whoever built the colliders from it, not copied.
pub struct CityCamera {
    scene: Arc<CityScene>,
    pins: Vec<LandmarkPin>,
    config: RenderConfig,
    renderer: Option<Renderer>,
}

impl CityCamera {
    pub fn new(scene: Arc<CityScene>, pins: Vec<LandmarkPin>, config: RenderConfig) -> Self {
        Self {
            scene,
            pins,
            config,
            renderer: None,
        }
    }

    /// The renderer, started if it was not (for the chase view or a bench beside photos).
    pub fn renderer(&mut self) -> Result<&mut Renderer, String> {
        if self.renderer.is_none() {
            let r =
                Renderer::city(&self.scene, &self.pins, self.config).map_err(|e| e.to_string())?;
            self.renderer = Some(r);
        }
        Ok(self.renderer.as_mut().expect("made above"))
    }
}

impl OnboardCamera for CityCamera {
    fn capture(&mut self, body: &BodyState) -> Result<Photo, String> {
        let r = self.renderer()?;
        r.set_pose(body);
        r.capture(View::Forward).map_err(|e| e.to_string())
    }

    fn size(&self) -> [u32; 2] {
        [self.config.width, self.config.height]
    }
}
