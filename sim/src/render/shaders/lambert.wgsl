// A matte surface under one sun and an even ambient light: what the onboard camera needs to
// see colours and floor texture, at a fraction of the PBR shader's cost on a CPU rasteriser.

#import bevy_pbr::forward_io::VertexOutput

struct Lambert {
    color: vec4<f32>,
    // xyz: unit vector towards the sun, in bevy's world frame; w: the sun's strength.
    sun: vec4<f32>,
    // x: the ambient light's strength.
    ambient: vec4<f32>,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(0) var<uniform> material: Lambert;
@group(#{MATERIAL_BIND_GROUP}) @binding(1) var base_texture: texture_2d<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(2) var base_sampler: sampler;

@fragment
fn fragment(in: VertexOutput) -> @location(0) vec4<f32> {
    let n = normalize(in.world_normal);
    let light = material.ambient.x + material.sun.w * max(dot(n, material.sun.xyz), 0.0);
#ifdef VERTEX_UVS_A
    let base = material.color * textureSample(base_texture, base_sampler, in.uv);
#else
    let base = material.color;
#endif
#ifdef VERTEX_COLORS
    // The city paints its walls, roofs and streets per vertex (one mesh, one material).
    let painted = base * in.color;
#else
    let painted = base;
#endif
    return vec4<f32>(painted.rgb * light, painted.a);
}
