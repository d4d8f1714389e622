//! The map as the 3D city reads it, from a small OSM XML fixture: route relations and ferry
//! ways are not landmarks, `building:part` areas replace the outline they lie in, and roads
//! and parks come with an extract read with every tag.

use super::{read_osm_bytes, tag_interest, CityMap, LandmarkFilter, LoadOptions, OsmKind};
use std::path::Path;

/// A ferry line (a `route=ferry` way and the `type=route` relation holding it, named as the
/// San Francisco extract names them), a pier that is a place, a building with two parts
/// (the lower one lifted by `building:min_level`), and a plain house.
const FIXTURE: &str = r#"<?xml version='1.0' encoding='UTF-8'?>
<osm version="0.6">
  <node id="1" lat="37.7950" lon="-122.3930"/>
  <node id="2" lat="37.7700" lon="-122.2800"/>
  <node id="10" lat="37.7900" lon="-122.4000"/>
  <node id="11" lat="37.7900" lon="-122.3990"/>
  <node id="12" lat="37.7910" lon="-122.3990"/>
  <node id="13" lat="37.7910" lon="-122.4000"/>
  <node id="14" lat="37.7900" lon="-122.3995"/>
  <node id="15" lat="37.7910" lon="-122.3995"/>
  <node id="20" lat="37.7920" lon="-122.4000"/>
  <node id="21" lat="37.7920" lon="-122.3998"/>
  <node id="22" lat="37.7922" lon="-122.3998"/>
  <node id="23" lat="37.7922" lon="-122.4000"/>
  <node id="30" lat="37.7955" lon="-122.3935">
    <tag k="name" v="Pier 1"/><tag k="man_made" v="pier"/>
  </node>
  <way id="100">
    <nd ref="1"/><nd ref="2"/>
    <tag k="route" v="ferry"/>
    <tag k="name" v="Alameda Main Street - San Francisco Ferry Building"/>
  </way>
  <way id="200">
    <nd ref="10"/><nd ref="11"/><nd ref="12"/><nd ref="13"/><nd ref="10"/>
    <tag k="building" v="office"/><tag k="name" v="Two Part Tower"/><tag k="height" v="60"/>
  </way>
  <way id="201">
    <nd ref="10"/><nd ref="14"/><nd ref="15"/><nd ref="13"/><nd ref="10"/>
    <tag k="building:part" v="yes"/><tag k="height" v="60"/>
  </way>
  <way id="202">
    <nd ref="14"/><nd ref="11"/><nd ref="12"/><nd ref="15"/><nd ref="14"/>
    <tag k="building:part" v="yes"/><tag k="building:levels" v="5"/>
    <tag k="building:min_level" v="2"/>
  </way>
  <way id="300">
    <nd ref="20"/><nd ref="21"/><nd ref="22"/><nd ref="23"/><nd ref="20"/>
    <tag k="building" v="house"/>
  </way>
  <way id="400">
    <nd ref="10"/><nd ref="20"/>
    <tag k="highway" v="primary"/>
  </way>
  <way id="401">
    <nd ref="11"/><nd ref="21"/>
    <tag k="highway" v="service"/><tag k="width" v="3 m"/>
  </way>
  <way id="500">
    <nd ref="20"/><nd ref="21"/><nd ref="22"/><nd ref="23"/><nd ref="20"/>
    <tag k="leisure" v="park"/>
  </way>
  <relation id="900">
    <member type="way" ref="100" role=""/>
    <tag k="type" v="route"/><tag k="route" v="ferry"/>
    <tag k="name" v="Alameda Main Street - San Francisco Ferry Building"/>
  </relation>
</osm>
"#;

fn city() -> CityMap {
    city_with(&tag_interest(&LandmarkFilter::default()))
}

fn city_with(interest: &super::TagInterest) -> CityMap {
    let osm = read_osm_bytes(FIXTURE.as_bytes(), Path::new("fixture.osm"), interest).unwrap();
    CityMap::from_osm(&osm, &LoadOptions::default()).unwrap()
}

#[test]
fn ferry_routes_are_not_landmarks_but_the_pier_is() {
    let city = city();
    let names: Vec<&str> = city.landmarks.iter().map(|l| l.name.as_str()).collect();
    assert!(
        !names.iter().any(|n| n.contains("Ferry Building")),
        "{names:?}"
    );
    assert!(names.contains(&"Pier 1"), "{names:?}");
    assert!(names.contains(&"Two Part Tower"), "{names:?}");
}

#[test]
fn building_parts_replace_the_outline_they_lie_in() {
    let city = city();
    let ids: Vec<i64> = city.buildings.iter().map(|b| b.osm_id).collect();
    assert_eq!(
        ids,
        [201, 202, 300],
        "the outline 200 is replaced by its parts"
    );
    let part = |id| city.buildings.iter().find(|b| b.osm_id == id).unwrap();
    assert_eq!(part(201).part_of, Some((OsmKind::Way, 200)));
    assert_eq!(part(201).name.as_deref(), Some("Two Part Tower"));
    assert_eq!((part(201).min_height_m, part(201).height_m), (0.0, 60.0));
    assert_eq!((part(202).min_height_m, part(202).height_m), (6.0, 15.0));
    // No tags but `building`: the default two storeys, on the ground, part of nothing.
    assert_eq!((part(300).min_height_m, part(300).height_m), (0.0, 6.0));
    assert_eq!(part(300).part_of, None);
}

#[test]
fn roads_and_parks_come_with_every_tag_read() {
    let full = city_with(&super::TagInterest::All);
    let roads: Vec<(i64, &str, f64)> = full
        .roads
        .iter()
        .map(|r| (r.osm_id, r.class.as_str(), r.width_m))
        .collect();
    assert_eq!(roads, [(400, "primary", 12.0), (401, "service", 3.0)]);
    assert_eq!(full.areas.len(), 1);
    assert_eq!(full.areas[0].kind, super::AreaKind::Park);
    // A map read for landmarks has no highway tags, so no roads.
    assert!(city().roads.is_empty());
}
