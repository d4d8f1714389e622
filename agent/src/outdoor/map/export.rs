//! What leaves the map for others: the name -> tags object the language side reads, and
//! GeoJSON of the same landmarks (and of buildings) for the planner, viewers and `sim`.

use super::{Building, CityMap, Geometry, Landmark, OsmKind};
use crate::text::atom_name;
use serde_json::{json, Value};
use std::collections::{BTreeMap, BTreeSet};

/// For each landmark (same order), the name the name -> tags export gives it, such that no
/// two exported names are the same formula atom ([`atom_name`]):
///
/// - a name that no other spelling shares as an atom is kept; landmarks with exactly that
///   name (a chain) share it, and a formula naming it means any of them;
/// - spellings that differ but are the same atom (`Gregory's Coffee`, `Gregory’s coffee`)
///   each get their street, `Gregory's Coffee (5th Avenue)`, from the `addr:street` of the
///   first landmark spelled so, or, without a street or when that still clashes, their OSM
///   object, `Gregory's Coffee (node 42)`.
pub fn export_names(landmarks: &[Landmark]) -> Vec<String> {
    let mut spellings: BTreeMap<String, BTreeSet<&str>> = BTreeMap::new();
    for l in landmarks {
        spellings
            .entry(atom_name(&l.name))
            .or_default()
            .insert(&l.name);
    }
    let mut taken: BTreeSet<String> = spellings.keys().cloned().collect();
    // Spelling -> its disambiguated name, decided once per spelling in a stable order.
    let mut renamed: BTreeMap<&str, String> = BTreeMap::new();
    for names in spellings.values().filter(|names| names.len() > 1) {
        for &name in names {
            let first = landmarks
                .iter()
                .find(|l| l.name == name)
                .expect("the spelling came from a landmark");
            let by_street = first
                .tags
                .get("addr:street")
                .map(|street| format!("{name} ({street})"));
            let by_object = format!("{name} ({} {})", kind_word(first.kind), first.osm_id);
            let chosen = by_street
                .filter(|n| !taken.contains(&atom_name(n)))
                .unwrap_or(by_object);
            taken.insert(atom_name(&chosen));
            renamed.insert(name, chosen);
        }
    }
    landmarks
        .iter()
        .map(|l| {
            renamed
                .get(l.name.as_str())
                .cloned()
                .unwrap_or_else(|| l.name.clone())
        })
        .collect()
}

fn kind_word(kind: OsmKind) -> &'static str {
    match kind {
        OsmKind::Node => "node",
        OsmKind::Way => "way",
        OsmKind::Relation => "relation",
    }
}

/// `{"Taipan Bakery": {"shop": "bakery", ...}, ...}`, keyed by [`export_names`], so no two
/// keys are the same atom. A chain (one name, several landmarks) keeps the tags of the first
/// in (name, OSM type, id) order; the geometry export lists them all.
pub fn name_to_tags(city: &CityMap) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut out = BTreeMap::new();
    for (l, name) in city.landmarks.iter().zip(export_names(&city.landmarks)) {
        out.entry(name).or_insert_with(|| l.tags.clone());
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
        "properties": {
            "name": b.name,
            "osm_type": b.kind,
            "osm_id": b.osm_id,
            "height_m": b.height_m,
            "min_height_m": b.min_height_m,
            // The outline a `building:part` replaces, as `[type, id]`.
            "part_of": b.part_of,
        },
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

/// A FeatureCollection of building footprints with `height_m` and `min_height_m` (and the
/// outline a part replaces), for the 3D city.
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

    fn shop(name: &str, id: i64, street: Option<&str>) -> Landmark {
        Landmark {
            name: name.into(),
            kind: OsmKind::Node,
            osm_id: id,
            tags: street
                .map(|s| BTreeMap::from([("addr:street".to_string(), s.to_string())]))
                .unwrap_or_default(),
            geometry: Geometry::Point([0.0, 0.0]),
        }
    }

    #[test]
    fn spellings_that_are_one_atom_get_their_street_or_object() {
        let names = export_names(&[
            shop("Gregory's Coffee", 1, Some("5th Avenue")),
            shop("Gregory\u{2019}s coffee", 2, Some("Broadway")),
            shop("In Travel", 3, None),
            shop("in travel", 4, Some("Rua Nova")),
            shop("Starbucks", 5, Some("Market Street")),
            shop("Starbucks", 6, Some("Mission Street")),
            // Same street as its twin spelling: the street alone would clash again.
            shop("CVS", 7, Some("Main Street")),
            shop("cvs", 8, Some("Main Street")),
        ]);
        assert_eq!(
            names,
            [
                "Gregory's Coffee (5th Avenue)",
                "Gregory\u{2019}s coffee (Broadway)",
                "In Travel (node 3)",
                "in travel (Rua Nova)",
                "Starbucks",
                "Starbucks",
                "CVS (Main Street)",
                "cvs (node 8)",
            ]
        );
        let atoms: BTreeSet<String> = names.iter().map(|n| atom_name(n)).collect();
        assert_eq!(atoms.len(), 7, "only the chain shares an atom: {atoms:?}");
    }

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
