// A matte surface under one sun and an even ambient light: what the onboard camera needs to
// see colours and floor texture, at a fraction of the PBR shader's cost on a CPU rasteriser.

#import bevy_pbr::forward_io::VertexOutput
#import bevy_pbr::mesh_view_bindings::view

struct Lambert {
    color: vec4<f32>,
    // xyz: unit vector towards the sun, in bevy's world frame; w: the sun's strength.
    sun: vec4<f32>,
    // x: the ambient light's strength.
    ambient: vec4<f32>,
    // rgb: the haze's colour (the sky's, linear); w unused.
    fog_colour: vec4<f32>,
    // x: where the haze starts, y: where it hides everything (metres); y = 0: no haze.
    fog_range: vec4<f32>,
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
    var rgb = painted.rgb * light;
    if material.fog_range.y > 0.0 {
        // Distance haze, so what the city's view range cuts off has faded into the sky first.
        let d = distance(in.world_position.xyz, view.world_position);
        let f = clamp((d - material.fog_range.x) / (material.fog_range.y - material.fog_range.x), 0.0, 1.0);
        rgb = mix(rgb, material.fog_colour.rgb, f);
    }
    return vec4<f32>(rgb, painted.a);
}
