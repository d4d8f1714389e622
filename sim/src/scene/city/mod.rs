//! The outdoor twin's city, from an OSM extract: buildings as prisms (`prism`, Simple 3D
//! Buildings heights from the agent's map) on a ground plane (`build`), in the scene's ENU
//! metres (x east, y north, z up, the room frame's axes); one triangle mesh of our own
//! (`mesh`) that the renderer converts to bevy's, the same buildings as rapier colliders
//! (`colliders`), and the built scene cached on disk (`cache`) keyed by the extract's
//! content, the region and the builder's version. Roads (ribbons) and water, parks and
//! squares (flat areas) lie on the ground; only buildings collide. Drawing it: landmark
//! markers (`pins`), the mesh cut into tiles the cameras cull (`tiles`), and the bevy scene
//! with its sky, sun, drone and cameras (`draw`, used by `render::Renderer::city`).

pub mod build;
pub mod cache;
pub mod colliders;
pub mod draw;
pub mod mesh;
pub mod pins;
pub mod prism;
pub mod source;
pub mod tiles;

pub use build::{build_scene, BUILDER_VERSION};
pub use cache::CacheKey;
pub use colliders::{building_colliders, BuildingShape};
pub use mesh::CityMesh;
pub use pins::{city_pins, pin_tints, task_tint, tint_share, LandmarkPin, PinKind, PinShape};
pub use source::CitySource;

use aerie_agent::io::{OutputError, Outputs};
use aerie_agent::outdoor::map::{MapError, OsmKind, Region};
use indicatif::ProgressBar;
use std::ops::Range;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum CityError {
    #[error("cannot read {path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Map(#[from] MapError),
    #[error(
        "the region around {center:?} (half-size {half_size_m} m) lies outside {path}, whose \
         nodes span latitude {:.5}..{:.5}, longitude {:.5}..{:.5}",
        file_bounds[0][0], file_bounds[1][0], file_bounds[0][1], file_bounds[1][1]
    )]
    RegionOutsideFile {
        path: PathBuf,
        center: [f64; 2],
        half_size_m: f64,
        file_bounds: [[f64; 2]; 2],
    },
    #[error("the cached scene {path} is unusable: {why}")]
    BadCache { path: PathBuf, why: String },
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// One building's place in the scene's mesh: its vertices and triangles are contiguous, so
/// its collider is a slice of the mesh.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SceneBuilding {
    pub osm_id: i64,
    pub kind: OsmKind,
    pub vertices: Range<u32>,
    /// Into [`CityMesh::indices`] (three a triangle).
    pub indices: Range<u32>,
    pub min_height_m: f32,
    pub height_m: f32,
}

/// A city ready to draw and to collide with (and to cache: `cache`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CityScene {
    /// The ENU frame's origin, `[lat, lon]`.
    pub origin_lat_lon: [f64; 2],
    /// The region, `[[min_e, min_n], [max_e, max_n]]` metres.
    pub bounds_en: [[f64; 2]; 2],
    /// Every building, then the ground plane.
    pub mesh: CityMesh,
    pub buildings: Vec<SceneBuilding>,
}

/// Whether a scene came from the cache.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Provenance {
    Built,
    Cached,
}

/// How [`load_or_build`] uses the cache folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CachePolicy {
    /// Read a fresh scene from the folder, else build and write it there.
    Use(PathBuf),
    /// Build even if the folder has one (a cold build), then write it there.
    Rebuild(PathBuf),
    /// Build and write nothing.
    Off,
}

/// The scene of `region` of the extract at `path`: from the cache when a fresh one is there,
/// else built (with `progress`) and cached. A stale or damaged cache file is rebuilt over.
pub fn load_or_build(
    path: &Path,
    region: Option<Region>,
    policy: &CachePolicy,
    progress: &ProgressBar,
) -> Result<(CityScene, Provenance), CityError> {
    let source = CitySource::read(path)?;
    let key = CacheKey {
        content_hash: source.content_hash,
        region,
        builder_version: BUILDER_VERSION,
    };
    if let CachePolicy::Use(dir) = policy {
        if let Ok(scene) = cache::read(&dir.join(key.file_name()), &key) {
            return Ok((scene, Provenance::Cached));
        }
    }
    let city = source.city_map(region)?;
    let scene = build_scene(&city, progress);
    if let CachePolicy::Use(dir) | CachePolicy::Rebuild(dir) = policy {
        // The extract is the one input: the cache never lands on it.
        cache::write(
            &dir.join(key.file_name()),
            &scene,
            &key,
            &Outputs::new([path]),
        )?;
    }
    Ok((scene, Provenance::Built))
}

#[cfg(test)]
mod draw_tests;
#[cfg(test)]
mod tests;
