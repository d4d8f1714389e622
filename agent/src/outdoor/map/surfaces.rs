//! What lies flat on the ground of the 3D city: roads (a centre line and a width) and areas
//! (water, parks, squares), from OSM ways. Only an extract read with every tag
//! ([`super::TagInterest::All`]) has them: a map read for landmarks keeps no highway tags.

use super::heights::parse_height_m;
use super::osm::{tag, OsmData, Tags, Way};
use super::Polygon;

/// A road's carriageway as a ribbon: its centre line in `[lat, lon]` and its width.
#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    pub osm_id: i64,
    /// The `highway` value (`primary`, `residential`, `footway`...).
    pub class: String,
    pub width_m: f64,
    pub line: Vec<[f64; 2]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum AreaKind {
    Water,
    Park,
    Square,
}

/// A flat coloured area.
#[derive(Debug, Clone, PartialEq)]
pub struct Area {
    pub osm_id: i64,
    pub kind: AreaKind,
    pub polygon: Polygon,
}

/// Width by highway class when no `width` tag says: two lanes of about 3.5 m for a main
/// road plus margins, narrower down the hierarchy, about 2 m for paths (typical widths of the
/// classes in US and European cities; OSM2World uses similar defaults).
pub fn default_road_width_m(class: &str) -> Option<f64> {
    let w = match class.strip_suffix("_link").unwrap_or(class) {
        "motorway" => 15.0,
        "trunk" => 14.0,
        "primary" => 12.0,
        "secondary" => 10.0,
        "tertiary" => 8.0,
        "residential" | "unclassified" | "living_street" | "road" => 6.0,
        "pedestrian" | "busway" => 6.0,
        "service" => 4.0,
        "track" | "cycleway" | "bridleway" => 2.5,
        "footway" | "path" | "steps" | "corridor" => 2.0,
        // Not roads on the ground: planned or gone, or a line that is no carriageway.
        "construction" | "proposed" | "abandoned" | "platform" | "elevator" | "raceway" => {
            return None
        }
        _ => 4.0,
    };
    Some(w)
}

/// The `width` tag where it reads as metres, else the class's width.
pub fn road_width_m(tags: &Tags, class: &str) -> Option<f64> {
    let by_class = default_road_width_m(class)?;
    Some(
        tag(tags, "width")
            .and_then(parse_height_m)
            .unwrap_or(by_class),
    )
}

/// Which flat area a closed way's tags make, if any.
pub fn area_kind(tags: &Tags) -> Option<AreaKind> {
    let is = |k: &str, values: &[&str]| tag(tags, k).is_some_and(|v| values.contains(&v));
    if is("natural", &["water", "bay"])
        || is("waterway", &["riverbank", "dock"])
        || is("landuse", &["reservoir", "basin"])
    {
        Some(AreaKind::Water)
    } else if is(
        "leisure",
        &["park", "garden", "pitch", "playground", "dog_park"],
    ) || is(
        "landuse",
        &[
            "grass",
            "recreation_ground",
            "village_green",
            "forest",
            "meadow",
            "cemetery",
        ],
    ) || is("natural", &["wood", "grassland", "scrub"])
    {
        Some(AreaKind::Park)
    } else if is("place", &["square"])
        || (is("highway", &["pedestrian"]) && is("area", &["yes"]))
        || tag(tags, "area:highway").is_some()
    {
        Some(AreaKind::Square)
    } else {
        None
    }
}

fn is_closed(way: &Way) -> bool {
    way.refs.len() >= 4 && way.refs.first() == way.refs.last()
}

/// Every road and area of an extract's ways, in way order. Tunnels are left out (they are
/// under the ground), as are ways cut by the extract's edge.
pub fn extract(osm: &OsmData) -> (Vec<Road>, Vec<Area>) {
    let (mut roads, mut areas) = (Vec::new(), Vec::new());
    for w in &osm.ways {
        if w.tags.is_empty() || tag(&w.tags, "building").is_some() {
            continue;
        }
        let kind = is_closed(w).then(|| area_kind(&w.tags)).flatten();
        let class = tag(&w.tags, "highway").filter(|_| kind.is_none());
        let underground = tag(&w.tags, "tunnel").is_some_and(|v| v != "no")
            || tag(&w.tags, "layer")
                .and_then(|l| l.parse::<i32>().ok())
                .is_some_and(|l| l < 0);
        if (kind.is_none() && class.is_none()) || underground {
            continue;
        }
        let Some(coords) = osm.way_coords(w) else {
            continue;
        };
        if let Some(kind) = kind {
            areas.push(Area {
                osm_id: w.id,
                kind,
                polygon: Polygon::simple(coords[..coords.len() - 1].to_vec()),
            });
        } else if let Some(class) = class {
            if let (Some(width_m), true) = (road_width_m(&w.tags, class), coords.len() >= 2) {
                roads.push(Road {
                    osm_id: w.id,
                    class: class.to_string(),
                    width_m,
                    line: coords,
                });
            }
        }
    }
    (roads, areas)
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::outdoor::map::osm::tags_of as tags;

    #[test]
    fn width_follows_the_class_unless_tagged() {
        assert_eq!(road_width_m(&tags(&[]), "primary"), Some(12.0));
        assert_eq!(road_width_m(&tags(&[]), "primary_link"), Some(12.0));
        assert_eq!(road_width_m(&tags(&[]), "footway"), Some(2.0));
        assert_eq!(
            road_width_m(&tags(&[("width", "7.5 m")]), "primary"),
            Some(7.5)
        );
        assert_eq!(
            road_width_m(&tags(&[("width", "wide")]), "service"),
            Some(4.0)
        );
        assert_eq!(road_width_m(&tags(&[]), "proposed"), None);
    }

    #[test]
    fn water_parks_and_squares_are_told_apart() {
        assert_eq!(
            area_kind(&tags(&[("natural", "water")])),
            Some(AreaKind::Water)
        );
        assert_eq!(
            area_kind(&tags(&[("leisure", "park")])),
            Some(AreaKind::Park)
        );
        assert_eq!(
            area_kind(&tags(&[("place", "square")])),
            Some(AreaKind::Square)
        );
        assert_eq!(
            area_kind(&tags(&[("highway", "pedestrian"), ("area", "yes")])),
            Some(AreaKind::Square)
        );
        assert_eq!(area_kind(&tags(&[("highway", "pedestrian")])), None);
        assert_eq!(area_kind(&tags(&[("amenity", "parking")])), None);
    }
}
