//! Maps are data: an OSM extract (`.osm.pbf` or `.osm` XML) becomes landmarks (name, tags,
//! geometry), buildings (footprint, height) and a local ENU frame around a region.
//!
//! ```no_run
//! use aerie_agent::outdoor::map::{load, LoadOptions, Region};
//! let opts = LoadOptions { region: Some(Region::square([41.8268, -71.4025], 300.0)), ..Default::default() };
//! let city = load("assets/maps/providence-college-hill.osm".as_ref(), &opts).unwrap();
//! let json = aerie_agent::outdoor::map::export::name_to_tags(&city);
//! ```

pub mod export;
pub mod heights;
pub mod landmarks;
pub mod osm;
mod pbf;
pub mod surfaces;
#[cfg(test)]
mod tests_city;
mod xml;

pub use crate::geom::EnuFrame;
pub use landmarks::{Building, Geometry, Landmark, LandmarkFilter, OsmKind, Polygon};
pub use osm::{OsmData, TagInterest};
pub use surfaces::{Area, AreaKind, Road};

use std::io::Read;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum MapError {
    // The reason is the source, so `{:#}` chains print it once.
    #[error("cannot read {path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a readable OSM file: {what}")]
    Malformed { path: PathBuf, what: String },
    #[error("the region has a half-size of {half_size_m} m; it must be a positive number")]
    BadRegion { half_size_m: f64 },
    #[error("the extract has no nodes, so there is no map to build")]
    NoNodes,
}

/// A square on the ground: `center` `[lat, lon]` and half the side in metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Region {
    pub center: [f64; 2],
    pub half_size_m: f64,
}

impl Region {
    pub fn square(center: [f64; 2], half_size_m: f64) -> Self {
        Region {
            center,
            half_size_m,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct LoadOptions {
    /// `None` takes the whole file (framed at the centre of its nodes' bounding box).
    pub region: Option<Region>,
    pub filter: LandmarkFilter,
    /// Height of a building tagged with neither `height` nor `building:levels`
    /// ([`heights::DEFAULT_HEIGHT_M`], two storeys, unless set).
    pub default_building_height_m: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            region: None,
            filter: LandmarkFilter::default(),
            default_building_height_m: heights::DEFAULT_HEIGHT_M,
        }
    }
}

/// The landmarks and buildings of one region, with the frame they are planned in.
#[derive(Debug, Clone)]
pub struct CityMap {
    pub frame: EnuFrame,
    /// The square planned over, `[[min_e, min_n], [max_e, max_n]]` in the frame.
    pub bounds_en: [[f64; 2]; 2],
    pub landmarks: Vec<Landmark>,
    pub buildings: Vec<Building>,
    /// Roads and flat areas (water, parks, squares): empty unless the extract was read with
    /// every tag ([`TagInterest::All`]), as the 3D city reads it.
    pub roads: Vec<Road>,
    pub areas: Vec<Area>,
}

/// Reads an extract into raw OSM objects (every tag kept), picking the reader by extension
/// or content.
pub fn read_osm(path: &Path) -> Result<OsmData, MapError> {
    read_osm_with(path, &TagInterest::All)
}

/// The tags a map built with `filter` needs: landmarks', buildings' and multipolygons'.
pub fn tag_interest(filter: &LandmarkFilter) -> TagInterest {
    TagInterest::Map(filter.clone())
}

/// [`read_osm`], keeping only the tags `interest` asks for.
pub fn read_osm_with(path: &Path, interest: &TagInterest) -> Result<OsmData, MapError> {
    let mut head = [0u8; 64];
    let n = std::fs::File::open(path)
        .and_then(|mut f| f.read(&mut head))
        .map_err(|source| MapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    if osm::is_pbf(path, &head[..n]) {
        pbf::read_pbf(path, interest)
    } else {
        xml::read_xml(path, interest)
    }
}

/// [`read_osm_with`] on an extract held in memory; `origin` names it in errors and, by its
/// extension, may pick the reader as a path would.
pub fn read_osm_bytes(
    bytes: &[u8],
    origin: &Path,
    interest: &TagInterest,
) -> Result<OsmData, MapError> {
    if osm::is_pbf(origin, &bytes[..bytes.len().min(64)]) {
        pbf::read_pbf_bytes(bytes, origin, interest)
    } else {
        xml::read_xml_bytes(bytes, origin, interest)
    }
}

/// Decodes one uncompressed PBF `PrimitiveBlock` (no frame, no blob around it): the block
/// decoder on its own, for the fuzz targets and tests.
pub fn decode_pbf_block(data: &[u8], interest: &TagInterest) -> Result<OsmData, String> {
    pbf::decode_block(data, interest)
}

/// Reads an extract and cuts out the region's landmarks and buildings.
pub fn load(path: &Path, opts: &LoadOptions) -> Result<CityMap, MapError> {
    let osm = read_osm_with(path, &tag_interest(&opts.filter))?;
    CityMap::from_osm(&osm, opts).map_err(|e| match e {
        MapError::NoNodes => MapError::Malformed {
            path: path.to_path_buf(),
            what: "it holds no nodes".into(),
        },
        e => e,
    })
}

fn bbox(points: impl Iterator<Item = [f64; 2]>) -> Option<[[f64; 2]; 2]> {
    points.fold(None, |acc, p| {
        let [[a, b], [c, d]] = acc.unwrap_or([p, p]);
        Some([[a.min(p[0]), b.min(p[1])], [c.max(p[0]), d.max(p[1])]])
    })
}

fn overlaps(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> bool {
    a[0][0] <= b[1][0] && b[0][0] <= a[1][0] && a[0][1] <= b[1][1] && b[0][1] <= a[1][1]
}

impl CityMap {
    pub fn from_osm(osm: &OsmData, opts: &LoadOptions) -> Result<CityMap, MapError> {
        if let Some(r) = opts.region {
            if !(r.half_size_m.is_finite() && r.half_size_m > 0.0) {
                return Err(MapError::BadRegion {
                    half_size_m: r.half_size_m,
                });
            }
        }
        if osm.node_count() == 0 {
            return Err(MapError::NoNodes);
        }
        let (landmarks, buildings) =
            landmarks::extract(osm, &opts.filter, opts.default_building_height_m);
        let (roads, areas) = surfaces::extract(osm);
        let (frame, bounds_en) = match opts.region {
            Some(r) => {
                let h = r.half_size_m;
                (EnuFrame::new(r.center), [[-h, -h], [h, h]])
            }
            None => {
                let ll =
                    bbox((0..osm.node_count()).map(|i| osm.node_at(i))).ok_or(MapError::NoNodes)?;
                let frame =
                    EnuFrame::new([(ll[0][0] + ll[1][0]) / 2.0, (ll[0][1] + ll[1][1]) / 2.0]);
                // Projected nodes, not projected corners: lines of latitude curve in ENU.
                let en = bbox((0..osm.node_count()).map(|i| frame.to_en(osm.node_at(i))))
                    .ok_or(MapError::NoNodes)?;
                (frame, en)
            }
        };
        if opts.region.is_none() {
            return Ok(CityMap {
                frame,
                bounds_en,
                landmarks,
                buildings,
                roads,
                areas,
            });
        }
        let inside = |g: &Geometry| {
            bbox(g.vertices().map(|p| frame.to_en(p))).is_some_and(|b| overlaps(b, bounds_en))
        };
        let landmarks = landmarks
            .into_iter()
            .filter(|l| inside(&l.geometry))
            .collect();
        let buildings = buildings
            .into_iter()
            .filter(|b| {
                bbox(
                    b.footprint
                        .iter()
                        .flat_map(|p| &p.outer)
                        .map(|&p| frame.to_en(p)),
                )
                .is_some_and(|bb| overlaps(bb, bounds_en))
            })
            .collect();
        let meets = |points: &mut dyn Iterator<Item = &[f64; 2]>| {
            bbox(points.map(|&p| frame.to_en(p))).is_some_and(|bb| overlaps(bb, bounds_en))
        };
        let roads = roads
            .into_iter()
            .filter(|r| meets(&mut r.line.iter()))
            .collect();
        let areas = areas
            .into_iter()
            .filter(|a| meets(&mut a.polygon.outer.iter()))
            .collect();
        Ok(CityMap {
            frame,
            bounds_en,
            landmarks,
            buildings,
            roads,
            areas,
        })
    }
}
