//! What leaves the map for others: the name -> tags object the language side reads, and
//! GeoJSON of the same landmarks (and of buildings) for the planner, viewers and `sim`.

use super::{Building, CityMap, Geometry, Landmark};
use serde_json::{json, Value};
use std::collections::BTreeMap;

/// `{"Taipan Bakery": {"shop": "bakery", ...}, ...}`. A name shared by several landmarks (a
/// chain) keeps the tags of the first in (name, OSM type, id) order; the geometry export
/// lists them all.
pub fn name_to_tags(city: &CityMap) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut out = BTreeMap::new();
    for l in &city.landmarks {
        out.entry(l.name.clone()).or_insert_with(|| l.tags.clone());
    }
    out
}

fn lon_lat(p: [f64; 2]) -> Value {
    json!([p[1], p[0]])
}

fn ring(r: &[[f64; 2]]) -> Value {
    // GeoJSON rings repeat their first vertex.
    Value::Array(r.iter().chain(r.first()).map(|&p| lon_lat(p)).collect())
}

pub fn geometry_json(g: &Geometry) -> Value {
    match g {
        Geometry::Point(p) => json!({"type": "Point", "coordinates": lon_lat(*p)}),
        Geometry::Line(l) => json!({
            "type": "LineString",
            "coordinates": l.iter().map(|&p| lon_lat(p)).collect::<Vec<_>>(),
        }),
        Geometry::Polygons(polygons) => json!({
            "type": "MultiPolygon",
            "coordinates": polygons
                .iter()
                .map(|p| std::iter::once(&p.outer).chain(&p.holes).map(|r| ring(r)).collect::<Vec<_>>())
                .collect::<Vec<_>>(),
        }),
    }
}

pub fn landmark_feature(l: &Landmark) -> Value {
    json!({
        "type": "Feature",
        "geometry": geometry_json(&l.geometry),
        "properties": {"name": l.name, "osm_type": l.kind, "osm_id": l.osm_id, "tags": l.tags},
    })
}

fn building_feature(b: &Building) -> Value {
    json!({
        "type": "Feature",
        "geometry": geometry_json(&Geometry::Polygons(b.footprint.clone())),
        "properties": {"name": b.name, "osm_type": b.kind, "osm_id": b.osm_id, "height_m": b.height_m},
    })
}

/// A FeatureCollection of every landmark (chains included), with the frame's origin.
pub fn landmarks_geojson(city: &CityMap) -> Value {
    json!({
        "type": "FeatureCollection",
        "attribution": "© OpenStreetMap contributors, ODbL",
        "enu_origin_lat_lon": city.frame.origin_lat_lon,
        "bounds_enu_m": city.bounds_en,
        "features": city.landmarks.iter().map(landmark_feature).collect::<Vec<_>>(),
    })
}

/// A FeatureCollection of building footprints with `height_m`, for the 3D city.
pub fn buildings_geojson(city: &CityMap) -> Value {
    json!({
        "type": "FeatureCollection",
        "attribution": "© OpenStreetMap contributors, ODbL",
        "enu_origin_lat_lon": city.frame.origin_lat_lon,
        "features": city.buildings.iter().map(building_feature).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::outdoor::map::Polygon;

    #[test]
    fn a_polygon_with_a_courtyard_is_one_multipolygon_part_of_closed_rings() {
        let square = |a: f64, b: f64| vec![[a, a], [a, b], [b, b], [b, a]];
        let g = Geometry::Polygons(vec![Polygon {
            outer: square(0.0, 3.0),
            holes: vec![square(1.0, 2.0)],
        }]);
        let json = geometry_json(&g);
        let parts = json["coordinates"].as_array().unwrap();
        assert_eq!(parts.len(), 1);
        let rings = parts[0].as_array().unwrap();
        assert_eq!(rings.len(), 2, "outer ring, then the hole");
        for r in rings {
            let r = r.as_array().unwrap();
            assert_eq!((r.len(), &r[0]), (5, &r[4]), "GeoJSON rings close");
        }
        // GeoJSON is [lon, lat].
        assert_eq!(rings[1][2], json!([2.0, 2.0]));
        assert_eq!(rings[0][1], json!([3.0, 0.0]));
    }
}
