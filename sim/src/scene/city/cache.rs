//! The built scene on disk, so a city is built once per extract, region and builder
//! version: an [`aerie_agent::cache_file`] (magic, format version, length and CRC-32, then
//! postcard) holding the key it was built under and the scene, checked for consistency on
//! read. A damaged, truncated, stale or foreign file is an error naming why, and the caller
//! builds the scene again over it.

use super::{CityError, CityScene};
use aerie_agent::cache_file::FileFormat;
use aerie_agent::hash::Fnv1a;
use aerie_agent::io::Outputs;
use aerie_agent::outdoor::map::Region;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Version 2: postcard behind the shared header. Version 1, a hand-written layout, had its
/// version in the same place, so an old file is refused as "format version 1" and rebuilt.
const FORMAT: FileFormat = FileFormat {
    magic: *b"AERIECTY",
    version: 2,
};

/// What a cached scene was built from: it is stale unless all three match.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CacheKey {
    pub content_hash: u64,
    pub region: Option<Region>,
    pub builder_version: u32,
}

impl CacheKey {
    fn region_words(&self) -> [u64; 3] {
        match self.region {
            Some(r) => [
                r.center[0].to_bits(),
                r.center[1].to_bits(),
                r.half_size_m.to_bits(),
            ],
            // NaN bits: no real region has them.
            None => [u64::MAX; 3],
        }
    }

    /// `<content>-<region>-v<builder>.city`, one file per key.
    pub fn file_name(&self) -> String {
        let region = self
            .region_words()
            .iter()
            .fold(Fnv1a::default(), |h, &w| h.u64(w))
            .finish();
        format!(
            "{:016x}-{region:016x}-v{}.city",
            self.content_hash, self.builder_version
        )
    }
}

/// `$AERIE_CACHE_DIR/city/`, else `~/.cache/aerie/city/`.
pub fn default_cache_dir() -> PathBuf {
    aerie_agent::io::cache_root().join("city")
}

/// The key as stored in the file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct StoredKey {
    content_hash: u64,
    builder_version: u32,
    region_words: [u64; 3],
}

impl From<&CacheKey> for StoredKey {
    fn from(key: &CacheKey) -> Self {
        Self {
            content_hash: key.content_hash,
            builder_version: key.builder_version,
            region_words: key.region_words(),
        }
    }
}

/// What a file holds, to write (borrowing the scene) and to read (owning it): postcard
/// writes both the same.
#[derive(Serialize)]
struct StoredRef<'a> {
    key: StoredKey,
    scene: &'a CityScene,
}

#[derive(Deserialize)]
struct Stored {
    key: StoredKey,
    scene: CityScene,
}

/// The scene as bytes, under `key`.
pub fn to_bytes(scene: &CityScene, key: &CacheKey) -> Vec<u8> {
    FORMAT.encode(&StoredRef {
        key: key.into(),
        scene,
    })
}

/// Why a decoded scene cannot be drawn or collided with, if it cannot: every index and
/// every building's ranges must fall inside the mesh.
fn inconsistency(scene: &CityScene) -> Option<&'static str> {
    let m = &scene.mesh;
    let n = m.positions.len();
    let damaged = Some("its contents are inconsistent");
    if m.normals.len() != n
        || m.colours.len() != n
        || !m.indices.len().is_multiple_of(3)
        || m.indices.iter().any(|&i| i as usize >= n)
    {
        return damaged;
    }
    let own_vertices = |b: &super::SceneBuilding| {
        let (v, i) = (&b.vertices, &b.indices);
        v.start <= v.end
            && v.end as usize <= n
            && i.start <= i.end
            && i.end as usize <= m.indices.len()
            && (i.end - i.start).is_multiple_of(3)
            && m.indices[i.start as usize..i.end as usize]
                .iter()
                .all(|x| v.contains(x))
    };
    if !scene.buildings.iter().all(own_vertices) {
        return damaged;
    }
    None
}

/// Why bytes are not a scene of `key`, in words.
fn parse(bytes: &[u8], key: &CacheKey) -> Result<CityScene, String> {
    let stored: Stored = FORMAT.decode(bytes).map_err(|e| e.to_string())?;
    if stored.key != StoredKey::from(key) {
        return Err("it was built from another extract, region or builder version".into());
    }
    match inconsistency(&stored.scene) {
        Some(why) => Err(why.into()),
        None => Ok(stored.scene),
    }
}

/// The cached scene at `path` if it is one of `key`'s; a missing, stale or damaged file is
/// an error naming why (the caller rebuilds).
pub fn read(path: &Path, key: &CacheKey) -> Result<CityScene, CityError> {
    let bytes = std::fs::read(path).map_err(|source| CityError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&bytes, key).map_err(|why| CityError::BadCache {
        path: path.to_path_buf(),
        why,
    })
}

/// Writes the scene atomically (a uniquely named temporary file renamed into place, so two
/// processes building one key each leave a whole file), never over an input.
pub fn write(
    path: &Path,
    scene: &CityScene,
    key: &CacheKey,
    outputs: &Outputs,
) -> Result<(), CityError> {
    if let Some(dir) = path.parent() {
        outputs.create_dir(dir)?;
    }
    outputs.write(path, &to_bytes(scene, key))?;
    Ok(())
}
