//! The extract a city comes from: its bytes (hashed for the cache key) and the agent's
//! [`CityMap`] of a region of it, refusing a region that misses the file.

use super::CityError;
use aerie_agent::hash::fnv1a;
use aerie_agent::outdoor::map::{
    self, CityMap, EnuFrame, LandmarkFilter, LoadOptions, Region, TagInterest,
};
use std::path::{Path, PathBuf};

/// An extract read into memory.
pub struct CitySource {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
    /// FNV-1a of the bytes: the cache key's content hash.
    pub content_hash: u64,
}

impl CitySource {
    pub fn read(path: &Path) -> Result<Self, CityError> {
        let bytes = std::fs::read(path).map_err(|source| CityError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let content_hash = fnv1a(&bytes);
        Ok(CitySource {
            path: path.to_path_buf(),
            bytes,
            content_hash,
        })
    }

    /// The map of `region` (or of the whole file). A region whose square lies wholly outside
    /// the bounding box of the file's nodes is refused, with those bounds.
    pub fn city_map(&self, region: Option<Region>) -> Result<CityMap, CityError> {
        let filter = LandmarkFilter::default();
        // Every tag: roads and areas need the highway, leisure and natural tags that a map
        // read for landmarks drops.
        let osm = map::read_osm_bytes(&self.bytes, &self.path, &TagInterest::All)?;
        if let Some(r) = region {
            let bounds = (0..osm.node_count()).map(|i| osm.node_at(i)).fold(
                None,
                |acc: Option<[[f64; 2]; 2]>, p| {
                    let [lo, hi] = acc.unwrap_or([p, p]);
                    Some([
                        [lo[0].min(p[0]), lo[1].min(p[1])],
                        [hi[0].max(p[0]), hi[1].max(p[1])],
                    ])
                },
            );
            if let Some(file_bounds) = bounds {
                if r.half_size_m.is_finite() && r.half_size_m > 0.0 && !overlaps(r, file_bounds) {
                    return Err(CityError::RegionOutsideFile {
                        path: self.path.clone(),
                        center: r.center,
                        half_size_m: r.half_size_m,
                        file_bounds,
                    });
                }
            }
        }
        let opts = LoadOptions {
            region,
            filter,
            ..LoadOptions::default()
        };
        CityMap::from_osm(&osm, &opts).map_err(CityError::from)
    }
}

/// Whether the region's square meets the `[[min_lat, min_lon], [max_lat, max_lon]]` box.
fn overlaps(r: Region, [lo, hi]: [[f64; 2]; 2]) -> bool {
    let frame = EnuFrame::new(r.center);
    let h = r.half_size_m;
    let corners = [[-h, -h], [h, -h], [h, h], [-h, h]].map(|[e, n]| frame.to_wgs84([e, n, 0.0]));
    let (lat0, lat1) = corners
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), c| (a.min(c[0]), b.max(c[0])));
    let (lon0, lon1) = corners
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), c| (a.min(c[1]), b.max(c[1])));
    lat0 <= hi[0] && lo[0] <= lat1 && lon0 <= hi[1] && lo[1] <= lon1
}
