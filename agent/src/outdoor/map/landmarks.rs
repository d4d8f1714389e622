//! Landmarks (named things a person might fly to) and buildings (footprints with heights for
//! the 3D city), pulled from raw OSM objects. Geometry stays in `[lat, lon]`; the partition
//! projects it into the map's ENU frame.

use super::osm::{tag, MemberKind, OsmData, Relation, Tags, Way};
use crate::geom::point_in_ring;
use std::collections::{BTreeMap, HashMap};

/// Which tagged objects count as landmarks. The default is the landmark-resolution study's: it has a `name` and
/// none of `highway`, `railway`, `place`, `boundary`, `waterway` — plus `route`: ferry and bus
/// lines (`route=ferry` ways, `type=route` relations) are journeys, not places to fly to.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarkFilter {
    /// Every one of these keys must be present.
    pub required_keys: Vec<String>,
    /// Any one of these keys excludes the object.
    pub excluded_keys: Vec<String>,
}

impl Default for LandmarkFilter {
    fn default() -> Self {
        LandmarkFilter {
            required_keys: vec!["name".into()],
            excluded_keys: [
                "highway", "railway", "place", "boundary", "waterway", "route",
            ]
            .map(String::from)
            .to_vec(),
        }
    }
}

impl LandmarkFilter {
    pub fn accepts(&self, tags: &Tags) -> bool {
        self.required_keys.iter().all(|k| tag(tags, k).is_some())
            && !self.excluded_keys.iter().any(|k| tag(tags, k).is_some())
    }
}

/// Where a landmark came from in OSM.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum OsmKind {
    Node,
    Way,
    Relation,
}

/// Shapes in `[lat, lon]` degrees. Rings are closed implicitly (first vertex not repeated).
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    Point([f64; 2]),
    Line(Vec<[f64; 2]>),
    Polygons(Vec<Polygon>),
}

/// One outer ring and the inner rings (courtyards, clearings) cut out of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    pub outer: Vec<[f64; 2]>,
    pub holes: Vec<Vec<[f64; 2]>>,
}

impl Polygon {
    pub fn simple(outer: Vec<[f64; 2]>) -> Self {
        Polygon {
            outer,
            holes: Vec::new(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Landmark {
    pub name: String,
    pub kind: OsmKind,
    pub osm_id: i64,
    pub tags: BTreeMap<String, String>,
    pub geometry: Geometry,
}

/// A solid of the 3D city: a whole building, or one `building:part` of a building whose
/// parts replace its outline (Simple 3D Buildings).
#[derive(Debug, Clone, PartialEq)]
pub struct Building {
    pub osm_id: i64,
    pub kind: OsmKind,
    pub name: Option<String>,
    pub footprint: Vec<Polygon>,
    /// The top of the roof above the ground ([`super::heights`]).
    pub height_m: f64,
    /// The base above the ground: 0 unless `min_height` or `building:min_level` lift it.
    pub min_height_m: f64,
    /// For a `building:part`, the outline it lies in (and replaces), if the extract has it.
    pub part_of: Option<(OsmKind, i64)>,
}

pub use super::heights::parse_height_m;

/// The top of a building from its tags (see [`super::heights`]), else `default_m`.
pub fn building_height_m(tags: &Tags, default_m: f64) -> f64 {
    super::heights::top_height_m(tags, default_m)
}

fn is_closed(way: &Way) -> bool {
    way.refs.len() >= 4 && way.refs.first() == way.refs.last()
}

/// Joins a multipolygon's ways of one role (`outer`, where an empty role counts as outer, or
/// `inner`) end to end into closed rings of node ids; pieces that cannot be closed (members
/// cut off by the extract) are dropped.
fn join_rings(rel: &Relation, ways: &HashMap<i64, &Way>, inner: bool) -> Vec<Vec<i64>> {
    let mut pieces: Vec<Vec<i64>> = rel
        .members
        .iter()
        .filter(|m| {
            m.kind == MemberKind::Way
                && if inner {
                    m.role == "inner"
                } else {
                    m.role == "outer" || m.role.is_empty()
                }
        })
        .filter_map(|m| ways.get(&m.id).map(|w| w.refs.clone()))
        .filter(|r| r.len() >= 2)
        .collect();
    let mut rings = Vec::new();
    while let Some(mut ring) = pieces.pop() {
        while ring.first() != ring.last() {
            let end = *ring.last().expect("pieces have two or more nodes");
            let Some(i) = pieces
                .iter()
                .position(|p| p.first() == Some(&end) || p.last() == Some(&end))
            else {
                break;
            };
            let mut next = pieces.swap_remove(i);
            if next.first() != Some(&end) {
                next.reverse();
            }
            ring.extend_from_slice(&next[1..]);
        }
        if ring.len() >= 4 && ring.first() == ring.last() {
            rings.push(ring);
        }
    }
    rings
}

/// A multipolygon's polygons: each inner ring goes to the outer ring around it (inner rings
/// inside none are dropped, as their outer was cut off by the extract).
fn multipolygon(osm: &OsmData, rel: &Relation, ways: &HashMap<i64, &Way>) -> Vec<Polygon> {
    let coords = |inner| -> Vec<Vec<[f64; 2]>> {
        join_rings(rel, ways, inner)
            .iter()
            .filter_map(|ids| ring_coords(osm, ids))
            .collect()
    };
    let mut polygons: Vec<Polygon> = coords(false).into_iter().map(Polygon::simple).collect();
    for hole in coords(true) {
        if let Some(p) = polygons
            .iter_mut()
            .find(|p| point_in_ring(hole[0], &p.outer))
        {
            p.holes.push(hole);
        }
    }
    polygons
}

fn ring_coords(osm: &OsmData, ids: &[i64]) -> Option<Vec<[f64; 2]>> {
    // Drop the repeated closing vertex.
    ids[..ids.len() - 1].iter().map(|&r| osm.node(r)).collect()
}

fn tag_map(tags: &Tags) -> BTreeMap<String, String> {
    tags.iter().cloned().collect()
}

fn make_building(
    (kind, osm_id, tags): (OsmKind, i64, &Tags),
    polygons: &[Polygon],
    default_height_m: f64,
) -> Building {
    let heights = super::heights::heights(tags, default_height_m);
    Building {
        osm_id,
        kind,
        name: tag(tags, "name").map(String::from),
        footprint: polygons.to_vec(),
        height_m: heights.height_m,
        min_height_m: heights.min_height_m,
        part_of: None,
    }
}

fn make_landmark((kind, osm_id, tags): (OsmKind, i64, &Tags), geometry: Geometry) -> Landmark {
    Landmark {
        name: tag(tags, "name").unwrap_or_default().to_string(),
        kind,
        osm_id,
        tags: tag_map(tags),
        geometry,
    }
}

/// All landmarks and buildings of an extract (no region cut yet), sorted by name then id.
pub fn extract(
    osm: &OsmData,
    filter: &LandmarkFilter,
    default_height_m: f64,
) -> (Vec<Landmark>, Vec<Building>) {
    let mut landmarks = Vec::new();
    let mut buildings = Vec::new();
    for n in &osm.tagged_nodes {
        if filter.accepts(&n.tags) {
            landmarks.push(make_landmark(
                (OsmKind::Node, n.id, &n.tags),
                Geometry::Point(n.lat_lon),
            ));
        }
    }
    let mut parts = Vec::new();
    for w in &osm.ways {
        let wanted = filter.accepts(&w.tags);
        let part = is_building_part(&w.tags) && is_closed(w);
        let building = !part && is_building(&w.tags) && is_closed(w);
        if !wanted && !building && !part {
            continue;
        }
        let Some(coords) = osm.way_coords(w) else {
            continue;
        };
        let geometry = if is_closed(w) {
            Geometry::Polygons(vec![Polygon::simple(coords[..coords.len() - 1].to_vec())])
        } else if coords.len() >= 2 {
            Geometry::Line(coords)
        } else {
            continue;
        };
        let source = (OsmKind::Way, w.id, &w.tags);
        if let Geometry::Polygons(polygons) = &geometry {
            if building {
                buildings.push(make_building(source, polygons, default_height_m));
            } else if part {
                parts.push(make_building(source, polygons, default_height_m));
            }
        }
        if wanted {
            landmarks.push(make_landmark(source, geometry));
        }
    }
    let ways_by_id: HashMap<i64, &Way> = osm.ways.iter().map(|w| (w.id, w)).collect();
    for r in &osm.relations {
        if tag(&r.tags, "type") != Some("multipolygon") {
            continue;
        }
        let wanted = filter.accepts(&r.tags);
        let part = is_building_part(&r.tags);
        let building = !part && is_building(&r.tags);
        if !wanted && !building && !part {
            continue;
        }
        let polygons = multipolygon(osm, r, &ways_by_id);
        if polygons.is_empty() {
            continue;
        }
        let source = (OsmKind::Relation, r.id, &r.tags);
        if building {
            buildings.push(make_building(source, &polygons, default_height_m));
        } else if part {
            parts.push(make_building(source, &polygons, default_height_m));
        }
        if wanted {
            landmarks.push(make_landmark(source, Geometry::Polygons(polygons)));
        }
    }
    landmarks.sort_by(|a, b| (&a.name, a.kind, a.osm_id).cmp(&(&b.name, b.kind, b.osm_id)));
    let mut buildings = parts_replace_outlines(buildings, parts);
    buildings.sort_by_key(|b| (b.kind, b.osm_id));
    (landmarks, buildings)
}

fn is_building(tags: &Tags) -> bool {
    tag(tags, "building").is_some_and(|v| v != "no") && !underground(tags)
}

fn is_building_part(tags: &Tags) -> bool {
    tag(tags, "building:part").is_some_and(|v| v != "no") && !underground(tags)
}

/// Underground structures are mapped as buildings too (a subway station under Broadway:
/// `building=train_station`, `location=underground`, `layer=-1`); nothing of them stands in
/// the street, so they are no solid of the city (they stay landmarks).
fn underground(tags: &Tags) -> bool {
    tag(tags, "location").is_some_and(|v| v == "underground")
        || tag(tags, "building").is_some_and(|v| v == "underground")
        // A negative layer alone may be a building under an overpass; without a height or
        // levels it is taken as below ground.
        || (tag(tags, "layer").and_then(|v| v.trim().parse::<i32>().ok()).is_some_and(|l| l < 0)
            && tag(tags, "height").is_none()
            && tag(tags, "building:levels").is_none())
}

/// A point inside a part, to find the outline it lies in: the mean of its outer ring's
/// vertices (a part's vertices often lie on the outline itself, where a point-in-ring test
/// could answer either way; parts are nearly always convex enough for their mean to be
/// inside).
fn inner_point(part: &Building) -> Option<[f64; 2]> {
    let ring = &part.footprint.first()?.outer;
    let n = ring.len() as f64;
    (n > 0.0).then(|| {
        let [a, b] = ring
            .iter()
            .fold([0.0, 0.0], |[a, b], p| [a + p[0], b + p[1]]);
        [a / n, b / n]
    })
}

fn inside_footprint(p: [f64; 2], footprint: &[Polygon]) -> bool {
    footprint.iter().any(|poly| {
        point_in_ring(p, &poly.outer) && !poly.holes.iter().any(|h| point_in_ring(p, h))
    })
}

/// Simple 3D Buildings: where `building:part` areas lie in a building's outline, the parts
/// are the building in 3D and the outline is dropped. A part inside no outline (its outline
/// cut off by the extract) stands on its own.
fn parts_replace_outlines(buildings: Vec<Building>, mut parts: Vec<Building>) -> Vec<Building> {
    if parts.is_empty() {
        return buildings;
    }
    let bboxes: Vec<Option<[[f64; 2]; 2]>> = buildings
        .iter()
        .map(|b| super::bbox(b.footprint.iter().flat_map(|p| p.outer.iter().copied())))
        .collect();
    let mut replaced = vec![false; buildings.len()];
    for part in &mut parts {
        let Some(p) = inner_point(part) else {
            continue;
        };
        let outline = buildings.iter().enumerate().position(|(i, b)| {
            bboxes[i].is_some_and(|[lo, hi]| {
                lo[0] <= p[0] && p[0] <= hi[0] && lo[1] <= p[1] && p[1] <= hi[1]
            }) && inside_footprint(p, &b.footprint)
        });
        if let Some(i) = outline {
            replaced[i] = true;
            let outline = &buildings[i];
            part.part_of = Some((outline.kind, outline.osm_id));
            if part.name.is_none() {
                part.name.clone_from(&outline.name);
            }
        }
    }
    buildings
        .into_iter()
        .zip(replaced)
        .filter(|(_, replaced)| !replaced)
        .map(|(b, _)| b)
        .chain(parts)
        .collect()
}

impl Geometry {
    /// Every vertex (a point has one).
    pub fn vertices(&self) -> Box<dyn Iterator<Item = [f64; 2]> + '_> {
        match self {
            Geometry::Point(p) => Box::new(std::iter::once(*p)),
            Geometry::Line(l) => Box::new(l.iter().copied()),
            Geometry::Polygons(polygons) => Box::new(
                polygons
                    .iter()
                    .flat_map(|p| p.outer.iter().chain(p.holes.iter().flatten()))
                    .copied(),
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::outdoor::map::osm::tags_of as tags;

    #[test]
    fn default_filter_is_the_studys_filter() {
        let f = LandmarkFilter::default();
        assert!(f.accepts(&tags(&[("name", "Taipan Bakery"), ("shop", "bakery")])));
        assert!(!f.accepts(&tags(&[("shop", "bakery")])));
        assert!(!f.accepts(&tags(&[
            ("name", "Thayer Street"),
            ("highway", "residential")
        ])));
        assert!(!f.accepts(&tags(&[("name", "Providence"), ("place", "city")])));
    }

    #[test]
    fn heights_fall_back_to_levels_then_default() {
        assert_eq!(building_height_m(&tags(&[("height", "12.5 m")]), 9.0), 12.5);
        assert!((building_height_m(&tags(&[("height", "100'")]), 9.0) - 30.48).abs() < 1e-9);
        assert_eq!(
            building_height_m(&tags(&[("building:levels", "4")]), 9.0),
            12.0
        );
        assert_eq!(building_height_m(&tags(&[("height", "tall")]), 9.0), 9.0);
    }

    #[test]
    fn multipolygon_ways_join_into_an_outer_ring_with_its_courtyard() {
        use super::super::osm::{Member, Relation};
        // A 3 x 3 square (nodes 1-4) with a small square courtyard (nodes 5-8) inside.
        let nodes: Vec<(i64, [f64; 2])> = [
            [0.0, 0.0],
            [3.0, 0.0],
            [3.0, 3.0],
            [0.0, 3.0],
            [1.0, 1.0],
            [2.0, 1.0],
            [2.0, 2.0],
            [1.0, 2.0],
        ]
        .into_iter()
        .enumerate()
        .map(|(i, p)| (i as i64 + 1, p))
        .collect();
        let w = |id, refs: Vec<i64>| Way {
            id,
            refs,
            tags: Vec::new(),
        };
        let member = |id, role: &str| Member {
            kind: MemberKind::Way,
            id,
            role: role.into(),
        };
        let rel = Relation {
            id: 9,
            members: vec![
                member(10, "outer"),
                member(11, "outer"),
                member(12, "inner"),
            ],
            tags: tags(&[
                ("type", "multipolygon"),
                ("name", "Quad"),
                ("leisure", "park"),
            ]),
        };
        // The second piece runs backwards, as OSM pieces often do.
        let osm = OsmData::new(
            nodes,
            vec![],
            vec![
                w(10, vec![1, 2, 3]),
                w(11, vec![1, 4, 3]),
                w(12, vec![5, 6, 7, 8, 5]),
            ],
            vec![rel],
        );
        let (lms, _) = extract(&osm, &LandmarkFilter::default(), 9.0);
        assert_eq!(lms.len(), 1);
        match &lms[0].geometry {
            Geometry::Polygons(polygons) => {
                assert_eq!(polygons.len(), 1);
                assert_eq!(polygons[0].outer.len(), 4);
                assert_eq!(
                    polygons[0].holes,
                    [vec![[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]]
                );
            }
            g => panic!("{g:?}"),
        }
    }
}
