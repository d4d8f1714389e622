//! A matte (Lambert) material for the scene when shadows are off: base colour (times an
//! optional texture and the vertex colours) lit by one sun and an even ambient term, under an
//! optional distance haze (the city's). On lavapipe bevy's PBR shader
//! costs about 110 ns a pixel even unlit, which held the onboard camera under 50 frames per
//! second; this shader does the little a matte room needs. With shadows on, the scene uses
//! bevy's `StandardMaterial`, which samples the shadow maps.

use bevy::asset::uuid_handle;
use bevy::pbr::{Material, MaterialPlugin};
use bevy::prelude::*;
use bevy::render::render_resource::{AsBindGroup, ShaderType};
use bevy::shader::{Shader, ShaderRef};

const SHADER: Handle<Shader> = uuid_handle!("6f0f4a52-3f8e-4c1b-9a47-2b5d1f3ac0e1");

/// What the shader reads; see `shaders/lambert.wgsl`.
#[derive(ShaderType, Debug, Clone, Copy)]
pub struct LambertParams {
    /// Linear RGBA.
    pub color: Vec4,
    /// xyz: unit vector towards the sun in bevy's world frame; w: the sun's strength.
    pub sun: Vec4,
    /// x: the ambient light's strength.
    pub ambient: Vec4,
    /// rgb: the distance haze's colour (linear).
    pub fog_colour: Vec4,
    /// x: where the haze starts, y: where it hides everything (metres); y = 0: no haze.
    pub fog_range: Vec4,
}

#[derive(Asset, TypePath, AsBindGroup, Debug, Clone)]
pub struct LambertMaterial {
    #[uniform(0)]
    pub params: LambertParams,
    #[texture(1)]
    #[sampler(2)]
    pub texture: Option<Handle<Image>>,
}

impl Material for LambertMaterial {
    fn fragment_shader() -> ShaderRef {
        ShaderRef::Handle(SHADER)
    }
}

/// Registers the material and its shader (built into the binary, no asset folder needed).
pub fn add_to(app: &mut App) {
    app.add_plugins(MaterialPlugin::<LambertMaterial>::default());
    let shader = Shader::from_wgsl(
        include_str!("shaders/lambert.wgsl"),
        "aerie_sim/shaders/lambert.wgsl",
    );
    let _ = app
        .world_mut()
        .resource_mut::<Assets<Shader>>()
        .insert(SHADER.id(), shader);
}
