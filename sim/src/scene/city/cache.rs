//! The built scene on disk, so a city is built once per extract, region and builder
//! version. A hand-written little-endian binary of the mesh's arrays: a cached load is a few
//! bulk copies, where `ron` (the one serde format in the tree) would print and parse
//! millions of floats as text, several times larger and slower; bincode and the like are not
//! in the tree. Layout: magic, format version, the key, the frame and bounds, the arrays
//! (each a u32 length then its elements), the buildings, then an FNV-1a checksum of all
//! before it.

use super::mesh::CityMesh;
use super::{CityError, CityScene, SceneBuilding};
use aerie_agent::io::Outputs;
use aerie_agent::outdoor::map::{OsmKind, Region};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"AERIECTY";
const FORMAT_VERSION: u32 = 1;

/// FNV-1a, 64 bits: the extract's content hash and the file's checksum. Not cryptographic;
/// it only has to tell extracts and damaged files apart.
#[derive(Clone, Copy)]
pub struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    pub fn bytes(mut self, bytes: &[u8]) -> Self {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
        self
    }

    pub fn finish(self) -> u64 {
        self.0
    }
}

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
            .fold(Fnv::default(), |h, w| h.bytes(&w.to_le_bytes()))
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

fn kind_code(k: OsmKind) -> u8 {
    match k {
        OsmKind::Node => 0,
        OsmKind::Way => 1,
        OsmKind::Relation => 2,
    }
}

struct Writer(Vec<u8>);

impl Writer {
    fn u32(&mut self, v: u32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn f32s(&mut self, values: &[f32]) {
        self.u32(values.len() as u32);
        for v in values {
            self.0.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// The scene as bytes, under `key`.
pub fn to_bytes(scene: &CityScene, key: &CacheKey) -> Vec<u8> {
    let m = &scene.mesh;
    let mut w = Writer(Vec::with_capacity(
        28 * m.positions.len() + 4 * m.indices.len() + 256,
    ));
    w.0.extend_from_slice(MAGIC);
    w.u32(FORMAT_VERSION);
    w.u64(key.content_hash);
    w.u32(key.builder_version);
    for word in key.region_words() {
        w.u64(word);
    }
    scene.origin_lat_lon.iter().for_each(|&v| w.f64(v));
    scene.bounds_en.iter().flatten().for_each(|&v| w.f64(v));
    w.f32s(m.positions.as_flattened());
    w.f32s(m.normals.as_flattened());
    w.u32(m.colours.len() as u32);
    w.0.extend_from_slice(m.colours.as_flattened());
    w.u32(m.indices.len() as u32);
    for i in &m.indices {
        w.u32(*i);
    }
    w.u32(scene.buildings.len() as u32);
    for b in &scene.buildings {
        w.u64(b.osm_id as u64);
        w.0.push(kind_code(b.kind));
        for v in [
            b.vertices.start,
            b.vertices.end,
            b.indices.start,
            b.indices.end,
        ] {
            w.u32(v);
        }
        w.0.extend_from_slice(&b.min_height_m.to_le_bytes());
        w.0.extend_from_slice(&b.height_m.to_le_bytes());
    }
    let sum = Fnv::default().bytes(&w.0).finish();
    w.u64(sum);
    w.0
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.bytes.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn u8(&mut self) -> Option<u8> {
        self.take(1).map(|b| b[0])
    }
    fn u32(&mut self) -> Option<u32> {
        self.take(4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    fn u64(&mut self) -> Option<u64> {
        self.take(8)
            .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    fn f32(&mut self) -> Option<f32> {
        self.u32().map(f32::from_bits)
    }
    fn f64(&mut self) -> Option<f64> {
        self.u64().map(f64::from_bits)
    }
    fn len(&mut self, element_size: usize) -> Option<usize> {
        let n = self.u32()? as usize;
        // A length past the end is damage, refused before anything is allocated.
        (n.checked_mul(element_size)? <= self.bytes.len() - self.at).then_some(n)
    }
    fn triples(&mut self) -> Option<Vec<[f32; 3]>> {
        let n = self.len(4)?;
        n.is_multiple_of(3).then_some(())?;
        let raw = self.take(4 * n)?;
        Some(
            raw.chunks_exact(12)
                .map(|c| {
                    let f = |k: usize| {
                        f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().expect("4 bytes"))
                    };
                    [f(0), f(1), f(2)]
                })
                .collect(),
        )
    }
}

fn kind_of(code: u8) -> Option<OsmKind> {
    match code {
        0 => Some(OsmKind::Node),
        1 => Some(OsmKind::Way),
        2 => Some(OsmKind::Relation),
        _ => None,
    }
}

/// Why bytes are not a scene of `key`, in words.
fn parse(bytes: &[u8], key: &CacheKey) -> Result<CityScene, &'static str> {
    let body = bytes.len().checked_sub(8).ok_or("it is truncated")?;
    let stored_sum = u64::from_le_bytes(bytes[body..].try_into().map_err(|_| "it is truncated")?);
    if Fnv::default().bytes(&bytes[..body]).finish() != stored_sum {
        return Err("its checksum does not match (a damaged or partial file)");
    }
    let mut r = Reader {
        bytes: &bytes[..body],
        at: 0,
    };
    if r.take(8) != Some(MAGIC.as_slice()) {
        return Err("it is not a city scene file");
    }
    let damaged = "its contents are inconsistent";
    if r.u32() != Some(FORMAT_VERSION) {
        return Err("it was written in another format version");
    }
    let stored_key = (r.u64(), r.u32(), [r.u64(), r.u64(), r.u64()]);
    let wanted = key.region_words().map(Some);
    if stored_key != (Some(key.content_hash), Some(key.builder_version), wanted) {
        return Err("it was built from another extract, region or builder version");
    }
    let origin_lat_lon = [r.f64().ok_or(damaged)?, r.f64().ok_or(damaged)?];
    let mut bounds = [0.0; 4];
    for v in &mut bounds {
        *v = r.f64().ok_or(damaged)?;
    }
    let positions = r.triples().ok_or(damaged)?;
    let normals = r.triples().ok_or(damaged)?;
    let colour_count = r.len(4).ok_or(damaged)?;
    let colours = r
        .take(4 * colour_count)
        .ok_or(damaged)?
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3]])
        .collect::<Vec<_>>();
    let index_count = r.len(4).ok_or(damaged)?;
    let indices: Vec<u32> = r
        .take(4 * index_count)
        .ok_or(damaged)?
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().expect("4 bytes")))
        .collect();
    let n = positions.len();
    if normals.len() != n
        || colours.len() != n
        || !indices.len().is_multiple_of(3)
        || indices.iter().any(|&i| i as usize >= n)
    {
        return Err(damaged);
    }
    let building_count = r.len(33).ok_or(damaged)?;
    let mut buildings = Vec::with_capacity(building_count);
    for _ in 0..building_count {
        let osm_id = r.u64().ok_or(damaged)? as i64;
        let kind = kind_of(r.u8().ok_or(damaged)?).ok_or(damaged)?;
        let [v0, v1, i0, i1] = [r.u32(), r.u32(), r.u32(), r.u32()];
        let (v0, v1, i0, i1) = (
            v0.ok_or(damaged)?,
            v1.ok_or(damaged)?,
            i0.ok_or(damaged)?,
            i1.ok_or(damaged)?,
        );
        let in_range = v0 <= v1
            && v1 as usize <= n
            && i0 <= i1
            && i1 as usize <= indices.len()
            && (i1 - i0).is_multiple_of(3);
        let own_vertices = in_range
            && indices[i0 as usize..i1 as usize]
                .iter()
                .all(|&i| (v0..v1).contains(&i));
        if !own_vertices {
            return Err(damaged);
        }
        buildings.push(SceneBuilding {
            osm_id,
            kind,
            vertices: v0..v1,
            indices: i0..i1,
            min_height_m: r.f32().ok_or(damaged)?,
            height_m: r.f32().ok_or(damaged)?,
        });
    }
    if r.at != body {
        return Err(damaged);
    }
    Ok(CityScene {
        origin_lat_lon,
        bounds_en: [[bounds[0], bounds[1]], [bounds[2], bounds[3]]],
        mesh: CityMesh {
            positions,
            normals,
            colours,
            indices,
        },
        buildings,
    })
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

/// Writes the scene atomically (a temporary file renamed into place), never over an input.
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
