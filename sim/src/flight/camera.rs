//! The onboard camera as the vehicle sees it: something that photographs the scene from the
//! drone's pose. The offscreen renderer implements it one layer up (`crate::render`), so the
//! vehicle and the sitl can hold a camera without knowing how it draws.

use crate::flight::controller::BodyState;
use aerie_agent::flying::vehicle::Image;

/// Something that photographs the scene from the drone's pose (the offscreen renderer).
pub trait OnboardCamera {
    fn capture(&mut self, body: &BodyState) -> Result<Image, String>;
    /// Width and height of its images.
    fn size(&self) -> [u32; 2];
}
