//! The floor's procedural pattern, the one source of truth for its pixels: the twin paints its
//! floor with it (`aerie-sim` wraps it in a bevy image) and the localiser builds its floor map
//! from it, as PiDrone's map is built from the printed mat it flies over.

use crate::indoor::world::{colour_rgb, Column, World};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Floor texture pixels per metre: 4 mm texels, finer than the onboard camera resolves at
/// flight height, so it always sees texture. A floor too big for the adapter's largest
/// texture at this density gets fewer texels per metre instead (see [`floor_texels`]).
pub const FLOOR_TEXELS_PER_M: f64 = 256.0;
/// Share of the room colour in the floor tint. Kept low so a floor never looks like a box of
/// the same colour: box pixels are saturated, floor pixels are not.
const ROOM_TINT: f32 = 0.3;
/// Brightness of a `plain_floor` texel: flat mid-grey, untinted.
const PLAIN_GREY: f32 = 0.5;
/// Bumped whenever the generator changes a pixel, so floor maps built from an older pattern
/// are known to be stale (it is part of the map's world fingerprint).
pub const FLOOR_GENERATOR_VERSION: u32 = 2;

/// The floor pattern as RGBA8 (sRGB) texels, row 0 along the far (+y) edge of the grid and
/// column 0 along its x = 0 edge.
#[derive(Debug, Clone, PartialEq)]
pub struct FloorTexture {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    pub metres_per_texel_x: f64,
    pub metres_per_texel_y: f64,
}

impl FloorTexture {
    /// Room-frame floor point (metres) of a texel's centre.
    pub fn texel_centre_m(&self, px: u32, py: u32) -> [f64; 2] {
        [
            (px as f64 + 0.5) * self.metres_per_texel_x,
            (self.height as f64 - py as f64 - 0.5) * self.metres_per_texel_y,
        ]
    }
}

/// Texels along a floor of `length_m`: [`FLOOR_TEXELS_PER_M`] where that fits in `max_side`
/// (wgpu panics on a bigger texture), else `max_side`; never zero. Computed in `f64` and
/// clamped, so no world size overflows it.
pub fn floor_texels(length_m: f64, max_side: u32) -> u32 {
    (length_m * FLOOR_TEXELS_PER_M)
        .round()
        .clamp(1.0, f64::from(max_side.max(1))) as u32
}

/// The floor pattern: grey blocks of random brightness at two scales with dark speckles,
/// seeded by the world so every run (and the localiser's map) sees the same floor, tinted
/// by the room each texel lies in; `plain_floor` columns flat mid-grey. At most `max_side`
/// texels along either side.
pub fn floor_texture(world: &World, max_side: u32) -> FloorTexture {
    let side = world.geometry.cell_side_m;
    let (width_m, depth_m) = (world.size.x as f64 * side, world.size.y as f64 * side);
    let tex_w = floor_texels(width_m, max_side);
    let tex_h = floor_texels(depth_m, max_side);
    let mut rng = ChaCha8Rng::seed_from_u64(world.floor_texture_seed);
    let coarse = 32u32;
    let fine = 8u32;
    let grid = |rng: &mut ChaCha8Rng, cell: u32| -> Vec<f32> {
        let n = tex_w.div_ceil(cell) as usize * tex_h.div_ceil(cell) as usize;
        (0..n).map(|_| rng.random::<f32>()).collect()
    };
    let big = grid(&mut rng, coarse);
    let small = grid(&mut rng, fine);
    let tints: Vec<[f32; 3]> = world
        .rooms
        .iter()
        .map(|r| {
            let c = colour_rgb(&r.colour).unwrap_or([1.0; 3]);
            c.map(|v| (1.0 - ROOM_TINT) + ROOM_TINT * v)
        })
        .collect();
    let mut data = Vec::with_capacity(tex_w as usize * tex_h as usize * 4);
    for py in 0..tex_h {
        for px in 0..tex_w {
            let at = |cell: u32| {
                (py / cell) as usize * tex_w.div_ceil(cell) as usize + (px / cell) as usize
            };
            let (b, s) = (big[at(coarse)], small[at(fine)]);
            // Drawn for every texel, plain or not, so a plain patch leaves the rest of the
            // pattern exactly as it was.
            let speck = rng.random::<f32>() < 0.02;
            let grey = if speck {
                0.05
            } else {
                0.25 + 0.45 * b + 0.3 * s
            };
            // The texture stretches over the whole floor, whatever its density.
            let x = (px as f64 + 0.5) * width_m / tex_w as f64;
            let y = (tex_h as f64 - py as f64 - 0.5) * depth_m / tex_h as f64;
            let column = Column {
                x: (x / side) as i32,
                y: (y / side) as i32,
            };
            let (grey, tint) = if world.is_plain_floor(column) {
                (PLAIN_GREY, [1.0; 3])
            } else {
                (grey, world.room_of(column).map_or([1.0; 3], |r| tints[r]))
            };
            for t in tint {
                data.push(((grey * t).clamp(0.0, 1.0) * 255.0) as u8);
            }
            data.push(255);
        }
    }
    FloorTexture {
        width: tex_w,
        height: tex_h,
        rgba: data,
        metres_per_texel_x: width_m / tex_w as f64,
        metres_per_texel_y: depth_m / tex_h as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a over the demo room's pixels, as the twin's generator painted them before it
    /// moved here (checked texel for texel against the old code on both shipped worlds at
    /// sides 8192, 100 and 64): the move (and `plain_floor`) must not change a single texel of existing worlds.
    #[test]
    fn the_demo_floor_is_the_pattern_the_twin_painted_before_the_move() {
        let texture = floor_texture(&World::demo_room(), 8192);
        assert_eq!((texture.width, texture.height), (512, 512));
        assert_eq!(crate::hash::fnv1a(&texture.rgba), DEMO_FLOOR_FNV1A);
    }

    const DEMO_FLOOR_FNV1A: u64 = 11642539494579859741;

    #[test]
    fn a_plain_patch_is_flat_and_leaves_the_rest_unchanged() {
        let textured = floor_texture(&World::demo_room(), 8192);
        let mut world = World::demo_room();
        world.plain_floor.push(crate::indoor::world::Rect {
            min: Column { x: 1, y: 1 },
            max: Column { x: 1, y: 1 },
        });
        let plain = floor_texture(&world, 8192);
        let mut changed = 0;
        for py in 0..plain.height {
            for px in 0..plain.width {
                let [x, y] = plain.texel_centre_m(px, py);
                let i = ((py * plain.width + px) * 4) as usize;
                let inside = (0.5..1.0).contains(&x) && (0.5..1.0).contains(&y);
                if inside {
                    assert_eq!(&plain.rgba[i..i + 4], &[127, 127, 127, 255]);
                    changed += 1;
                } else {
                    assert_eq!(plain.rgba[i..i + 4], textured.rgba[i..i + 4]);
                }
            }
        }
        assert_eq!(changed, 128 * 128);
    }
}
