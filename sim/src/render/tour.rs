//! Poses to render along, for benches that must move the camera every frame (a still camera
//! would flatter any cache): a lap over a city, a lap of a room. Level flight, the nose along
//! the lap.

use crate::flight::controller::BodyState;
use crate::scene::city::CityScene;
use aerie_agent::indoor::world::World;
use rapier3d::glamx::{DQuat, DVec3};

/// The city lap's default altitude: a cruise altitude, over a low town's roofs and among a
/// city centre's towers.
pub const CITY_LAP_ALTITUDE_M: f64 = 40.0;

/// `n` poses on a circle about `centre` (radius `radius_m`, at `altitude_m`), counter-
/// clockwise, each heading along the circle.
pub fn lap(centre: [f64; 2], radius_m: f64, altitude_m: f64, n: usize) -> Vec<BodyState> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n.max(1) as f64;
            BodyState {
                position_m: DVec3::new(
                    centre[0] + radius_m * a.cos(),
                    centre[1] + radius_m * a.sin(),
                    altitude_m,
                ),
                velocity_m_s: DVec3::ZERO,
                attitude: DQuat::from_rotation_z(a + std::f64::consts::FRAC_PI_2),
                angular_velocity_rad_s: DVec3::ZERO,
            }
        })
        .collect()
}

/// A lap over `scene` at `altitude_m`: a third of the way out from its centre to its nearer
/// edge.
pub fn city_lap(scene: &CityScene, altitude_m: f64, n: usize) -> Vec<BodyState> {
    let [[x0, y0], [x1, y1]] = scene.bounds_en;
    let radius = ((x1 - x0).min(y1 - y0) / 6.0).max(1.0);
    lap([(x0 + x1) / 2.0, (y0 + y1) / 2.0], radius, altitude_m, n)
}

/// A lap of `world`'s room at the start cell's height, a quarter of the room across.
pub fn room_lap(world: &World, n: usize) -> Vec<BodyState> {
    let s = world.geometry.cell_side_m;
    let (w, d) = (world.size.x as f64 * s, world.size.y as f64 * s);
    let z = world.cell_centre_m(world.start)[2];
    lap([w / 2.0, d / 2.0], w.min(d) / 4.0, z, n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lap_heads_along_its_circle() {
        let poses = lap([10.0, 20.0], 5.0, 3.0, 4);
        assert_eq!(poses.len(), 4);
        // A quarter of the way round: due north of the centre, heading west.
        let p = &poses[1];
        assert!((p.position_m - DVec3::new(10.0, 25.0, 3.0)).length() < 1e-9);
        let nose = p.attitude * DVec3::X;
        assert!(
            (nose - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-9,
            "{nose:?}"
        );
    }
}
