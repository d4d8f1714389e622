//! [`CityMap`] (the agent's buildings in `[lat, lon]`) to a [`CityScene`]: every building
//! extruded in the map's ENU metres, with a ground plane under the region.

use super::mesh::CityMesh;
use super::prism::{extrude, flat_area, ribbon, EnPolygon};
use super::{CityScene, SceneBuilding};
use aerie_agent::outdoor::map::{AreaKind, Building, CityMap, EnuFrame, Polygon};
use indicatif::ProgressBar;

/// The builder's version: part of the cache key, so a scene built by older code is rebuilt.
/// Bump it whenever the geometry or the colours change.
pub const BUILDER_VERSION: u32 = 3;

/// Grass-grey ground at z = 0 (no roof or drawn underside is ever there).
pub(crate) const GROUND: [u8; 4] = [150, 158, 140, 255];
/// Walls are one of a few stone and brick tones picked by OSM id, so neighbours differ.
pub(crate) const WALLS: [[u8; 4]; 4] = [
    [196, 190, 178, 255],
    [176, 170, 162, 255],
    [186, 160, 140, 255],
    [210, 204, 196, 255],
];
pub(crate) const ROOF: [u8; 4] = [120, 118, 116, 255];
pub(crate) const WATER: [u8; 4] = [90, 140, 190, 255];
pub(crate) const PARK: [u8; 4] = [110, 160, 90, 255];
pub(crate) const SQUARE: [u8; 4] = [200, 196, 186, 255];
pub(crate) const ROAD: [u8; 4] = [80, 80, 84, 255];
/// Flat things stand a little above the ground, roads above areas, so the depth test never
/// has to choose between two surfaces at one height.
const AREA_Z_M: f32 = 0.02;
const ROAD_Z_M: f32 = 0.04;
/// The ground reaches this far past the region, so the horizon is not a cliff.
const GROUND_MARGIN_M: f64 = 100.0;

fn polygon_en(frame: &EnuFrame, p: &Polygon) -> EnPolygon {
    let ring = |r: &[[f64; 2]]| r.iter().map(|&p| frame.to_en(p)).collect();
    EnPolygon {
        outer: ring(&p.outer),
        holes: p.holes.iter().map(|h| ring(h)).collect(),
    }
}

fn footprint_en(frame: &EnuFrame, b: &Building) -> Vec<EnPolygon> {
    b.footprint.iter().map(|p| polygon_en(frame, p)).collect()
}

/// Appends one building's solids; `None` when none of its polygons has an area.
fn add_building(frame: &EnuFrame, b: &Building, mesh: &mut CityMesh) -> Option<SceneBuilding> {
    let (first_vertex, first_index) = (mesh.vertex_count() as u32, mesh.indices.len() as u32);
    let wall = WALLS[b.osm_id.unsigned_abs() as usize % WALLS.len()];
    let mut any = false;
    for polygon in footprint_en(frame, b) {
        any |= extrude(&polygon, b.min_height_m, b.height_m, wall, ROOF, mesh);
    }
    any.then(|| SceneBuilding {
        osm_id: b.osm_id,
        kind: b.kind,
        vertices: first_vertex..mesh.vertex_count() as u32,
        indices: first_index..mesh.indices.len() as u32,
        min_height_m: b.min_height_m as f32,
        height_m: b.height_m as f32,
    })
}

/// Every building of `city` as a prism, then its areas and roads flat on the ground, then the
/// ground; `progress` counts buildings.
pub fn build_scene(city: &CityMap, progress: &ProgressBar) -> CityScene {
    progress.set_length(city.buildings.len() as u64);
    let mut mesh = CityMesh::default();
    let mut buildings = Vec::with_capacity(city.buildings.len());
    for (i, b) in city.buildings.iter().enumerate() {
        buildings.extend(add_building(&city.frame, b, &mut mesh));
        if i.is_multiple_of(256) {
            progress.set_position(i as u64);
        }
    }
    progress.set_position(city.buildings.len() as u64);
    for area in &city.areas {
        let colour = match area.kind {
            AreaKind::Water => WATER,
            AreaKind::Park => PARK,
            AreaKind::Square => SQUARE,
        };
        flat_area(
            &polygon_en(&city.frame, &area.polygon),
            AREA_Z_M,
            colour,
            &mut mesh,
        );
    }
    for road in &city.roads {
        let line: Vec<[f64; 2]> = road.line.iter().map(|&p| city.frame.to_en(p)).collect();
        ribbon(&line, road.width_m, ROAD_Z_M, ROAD, &mut mesh);
    }
    let [[x0, y0], [x1, y1]] = city.bounds_en;
    let m = GROUND_MARGIN_M;
    let (x0, y0, x1, y1) = (
        (x0 - m) as f32,
        (y0 - m) as f32,
        (x1 + m) as f32,
        (y1 + m) as f32,
    );
    mesh.push_quad(
        [[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]],
        [0.0, 0.0, 1.0],
        GROUND,
    );
    CityScene {
        origin_lat_lon: city.frame.origin_lat_lon,
        bounds_en: city.bounds_en,
        mesh,
        buildings,
    }
}
