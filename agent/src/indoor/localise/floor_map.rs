//! The floor map: ORB features of the world's floor texture, each with its room position,
//! built once per world the way PiDrone's map is built from the printed mat it flies over.
//!
//! The texture is resampled (nearest, as the twin's renderer samples it) to the pixels per
//! metre frames are resampled to (`ground_view`), so a feature looks the same in the map and
//! in a frame whatever the flight height. Features sit in a grid of cells for radius
//! queries around a prior.
//!
//! File (`.flm`, little-endian): magic `AERIEFLM`, format version (u32), the world's floor
//! fingerprint (u64), the parameters, the floor's extent, the features (x, y: f64, angle:
//! f32, descriptor: 4 x u64), then an FNV-1a checksum (u64) of everything before it.

use super::gray::GrayImage;
use super::orb::{self, Descriptor, OrbConfig};
use crate::hash::Fnv1a;
use crate::indoor::floor::{floor_texture, FLOOR_GENERATOR_VERSION};
use crate::indoor::world::World;
use crate::io::{OutputError, Outputs};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"AERIEFLM";
const FORMAT_VERSION: u32 = 1;
/// Side of the cells features are filed under for radius queries.
const CELL_SIDE_M: f64 = 0.25;
/// A floor with fewer features than this cannot be localised on.
const MIN_MAP_FEATURES: usize = 50;
/// Bytes of one feature in the file.
const FEATURE_BYTES: usize = 8 + 8 + 4 + 32;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapParams {
    /// Scale of the map image, and of every frame resampled onto the floor.
    pub pixels_per_m: f64,
    pub fast_threshold: u8,
    /// Feature density kept over the whole floor.
    pub features_per_m2: f64,
    pub bucket_px: u32,
    /// Largest texture side generated (the twin's adapter limit).
    pub max_texture_side: u32,
}

impl Default for MapParams {
    fn default() -> Self {
        Self {
            pixels_per_m: 256.0,
            fast_threshold: 12,
            features_per_m2: 1500.0,
            bucket_px: 32,
            max_texture_side: 8192,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapFeature {
    /// Room frame, metres.
    pub position_m: [f64; 2],
    /// ORB angle in the map image (x right = room +x, y down = room -y).
    pub angle_rad: f32,
    pub descriptor: Descriptor,
}

#[derive(Debug, thiserror::Error)]
pub enum MapError {
    #[error(
        "the floor of world {world:?} has no texture: the localiser needs a textured floor \
         (found {features} features, fewer than {MIN_MAP_FEATURES}); remove plain_floor \
         rectangles so some of the floor keeps its pattern"
    )]
    NoTexture { world: String, features: usize },
    #[error("cannot read floor map {path}: {reason}")]
    Io {
        path: PathBuf,
        reason: std::io::Error,
    },
    #[error("floor map {path} is corrupt: {reason}")]
    Corrupt { path: PathBuf, reason: String },
    #[error(
        "map {path} was built for another world (fingerprint {found:016x}, this world's is \
         {expected:016x}), rebuild it with aerie-agent localise map"
    )]
    OtherWorld {
        path: PathBuf,
        found: u64,
        expected: u64,
    },
    #[error(transparent)]
    Write(#[from] OutputError),
}

pub struct FloorMap {
    fingerprint: u64,
    params: MapParams,
    extent_m: [f64; 2],
    features: Vec<MapFeature>,
    /// The same descriptors, contiguous, for whole-map matching.
    descriptors: Vec<Descriptor>,
    cells: Vec<Vec<u32>>,
    cells_x: usize,
    cells_y: usize,
    /// Box tops over the floor (x0, y0, x1, y1, height), for the altitude over a box.
    box_tops: Vec<([f64; 4], f64)>,
}

impl std::fmt::Debug for FloorMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FloorMap")
            .field("fingerprint", &format_args!("{:016x}", self.fingerprint))
            .field("params", &self.params)
            .field("extent_m", &self.extent_m)
            .field("features", &self.features.len())
            .finish()
    }
}

/// A hash of everything that decides the floor's pixels, and the generator's version.
pub fn world_fingerprint(world: &World) -> u64 {
    let mut h = Fields::new();
    h.u64(u64::from(FLOOR_GENERATOR_VERSION));
    h.u64(world.size.x as u64);
    h.u64(world.size.y as u64);
    h.u64(world.geometry.cell_side_m.to_bits());
    h.u64(world.floor_texture_seed);
    h.u64(world.rooms.len() as u64);
    for room in &world.rooms {
        h.bytes(room.colour.as_bytes());
        h.u64(room.cells.len() as u64);
        for r in &room.cells {
            for v in [r.min.x, r.min.y, r.max.x, r.max.y] {
                h.u64(v as u64);
            }
        }
    }
    h.u64(world.plain_floor.len() as u64);
    for r in &world.plain_floor {
        for v in [r.min.x, r.min.y, r.max.x, r.max.y] {
            h.u64(v as u64);
        }
    }
    h.0.finish()
}

/// FNV-1a over fields, each followed by a 0xff terminator so ("ab", "c") and ("a", "bc")
/// differ: the fingerprint names the cached `.flm` files, so it never changes.
struct Fields(Fnv1a);
impl Fields {
    fn new() -> Self {
        Self(Fnv1a::default())
    }
    fn bytes(&mut self, b: &[u8]) {
        self.0 = self.0.bytes(b).bytes(&[0xff]);
    }
    fn u64(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
}

fn checksum(bytes: &[u8]) -> u64 {
    let mut h = Fields::new();
    h.bytes(bytes);
    h.0.finish()
}

/// The floor texture's grey values resampled (nearest) to `pixels_per_m`.
fn map_image(world: &World, params: &MapParams) -> (GrayImage, [f64; 2]) {
    let texture = floor_texture(world, params.max_texture_side);
    let gray = GrayImage::from_rgba(texture.width, texture.height, &texture.rgba)
        .expect("the generator fills every texel");
    let extent = [
        texture.width as f64 * texture.metres_per_texel_x,
        texture.height as f64 * texture.metres_per_texel_y,
    ];
    let w = (extent[0] * params.pixels_per_m).round().max(1.0) as u32;
    let h = (extent[1] * params.pixels_per_m).round().max(1.0) as u32;
    if (w, h) == (texture.width, texture.height) {
        return (gray, extent);
    }
    let mut out = GrayImage::new(w, h);
    for r in 0..h {
        let ty = ((r as f64 + 0.5) * texture.height as f64 / h as f64) as u32;
        for c in 0..w {
            let tx = ((c as f64 + 0.5) * texture.width as f64 / w as f64) as u32;
            out.pixels[(r * w + c) as usize] =
                gray.get(tx.min(texture.width - 1), ty.min(texture.height - 1));
        }
    }
    (out, extent)
}

fn box_tops(world: &World) -> Vec<([f64; 4], f64)> {
    world
        .boxes
        .iter()
        .map(|b| (world.box_top_m(b), world.geometry.box_height_m))
        .collect()
}

impl FloorMap {
    /// Extracts the map from the world's floor texture.
    pub fn build(world: &World, params: &MapParams) -> Result<Self, MapError> {
        let (image, extent_m) = map_image(world, params);
        let area = extent_m[0] * extent_m[1];
        let config = OrbConfig {
            fast_threshold: params.fast_threshold,
            max_features: (params.features_per_m2 * area).round() as usize,
            bucket_px: params.bucket_px,
        };
        let found = orb::extract(&image, &config);
        let (w, h) = (image.width as f64, image.height as f64);
        let features: Vec<MapFeature> = found
            .iter()
            .map(|f| MapFeature {
                position_m: [
                    (f.keypoint.x as f64 + 0.5) * extent_m[0] / w,
                    extent_m[1] - (f.keypoint.y as f64 + 0.5) * extent_m[1] / h,
                ],
                angle_rad: f.keypoint.angle_rad,
                descriptor: f.descriptor,
            })
            .collect();
        if features.len() < MIN_MAP_FEATURES {
            return Err(MapError::NoTexture {
                world: world.name.clone(),
                features: features.len(),
            });
        }
        Ok(Self::assemble(
            world_fingerprint(world),
            *params,
            extent_m,
            features,
            box_tops(world),
        ))
    }

    fn assemble(
        fingerprint: u64,
        params: MapParams,
        extent_m: [f64; 2],
        features: Vec<MapFeature>,
        box_tops: Vec<([f64; 4], f64)>,
    ) -> Self {
        let cells_x = (extent_m[0] / CELL_SIDE_M).ceil().max(1.0) as usize;
        let cells_y = (extent_m[1] / CELL_SIDE_M).ceil().max(1.0) as usize;
        let mut cells = vec![Vec::new(); cells_x * cells_y];
        for (i, f) in features.iter().enumerate() {
            let cx = ((f.position_m[0] / CELL_SIDE_M) as usize).min(cells_x - 1);
            let cy = ((f.position_m[1] / CELL_SIDE_M) as usize).min(cells_y - 1);
            cells[cy * cells_x + cx].push(i as u32);
        }
        let descriptors = features.iter().map(|f| f.descriptor).collect();
        Self {
            fingerprint,
            params,
            extent_m,
            features,
            descriptors,
            cells,
            cells_x,
            cells_y,
            box_tops,
        }
    }

    pub fn features(&self) -> &[MapFeature] {
        &self.features
    }
    pub fn descriptors(&self) -> &[Descriptor] {
        &self.descriptors
    }
    pub fn params(&self) -> &MapParams {
        &self.params
    }
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }
    /// Width (x) and depth (y) of the mapped floor.
    pub fn extent_m(&self) -> [f64; 2] {
        self.extent_m
    }

    /// Height of the box top under a room point, 0 over bare floor.
    pub fn surface_height_m(&self, p: [f64; 2]) -> f64 {
        self.box_tops
            .iter()
            .find(|(r, _)| p[0] >= r[0] && p[0] < r[2] && p[1] >= r[1] && p[1] < r[3])
            .map_or(0.0, |&(_, h)| h)
    }

    /// Heights of the box tops within `radius_m` of a room point (each box once).
    pub fn box_heights_near(&self, p: [f64; 2], radius_m: f64) -> Vec<f64> {
        self.box_tops
            .iter()
            .filter(|(r, _)| {
                let dx = (r[0] - p[0]).max(p[0] - r[2]).max(0.0);
                let dy = (r[1] - p[1]).max(p[1] - r[3]).max(0.0);
                dx.hypot(dy) <= radius_m
            })
            .map(|&(_, h)| h)
            .collect()
    }

    /// Calls `visit` with the index of every feature within `radius_m` of `centre`, cell
    /// by cell.
    fn for_each_within(&self, centre: [f64; 2], radius_m: f64, mut visit: impl FnMut(usize)) {
        let cell = |v: f64, n: usize| ((v / CELL_SIDE_M).floor().max(0.0) as usize).min(n - 1);
        let (x0, x1) = (
            cell(centre[0] - radius_m, self.cells_x),
            cell(centre[0] + radius_m, self.cells_x),
        );
        let (y0, y1) = (
            cell(centre[1] - radius_m, self.cells_y),
            cell(centre[1] + radius_m, self.cells_y),
        );
        let r2 = radius_m * radius_m;
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                for &i in &self.cells[cy * self.cells_x + cx] {
                    let p = self.features[i as usize].position_m;
                    if (p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2) <= r2 {
                        visit(i as usize);
                    }
                }
            }
        }
    }

    /// Indices of the features within `radius_m` of `centre`, in index order.
    pub fn within(&self, centre: [f64; 2], radius_m: f64) -> Vec<usize> {
        let mut out = Vec::new();
        self.for_each_within(centre, radius_m, |i| out.push(i));
        out.sort_unstable();
        out
    }

    /// The feature within `radius_m` of `centre` whose descriptor is nearest `descriptor`:
    /// its index, its distance and the second-nearest distance there (`u32::MAX` when it is
    /// alone). Ties go to the lower index.
    pub fn nearest_within(
        &self,
        descriptor: &Descriptor,
        centre: [f64; 2],
        radius_m: f64,
    ) -> Option<(usize, u32, u32)> {
        let mut best: Option<(usize, u32)> = None;
        let mut second = u32::MAX;
        self.for_each_within(centre, radius_m, |i| {
            let d = orb::hamming(descriptor, &self.descriptors[i]);
            match best {
                Some((bi, bd)) if d > bd || (d == bd && i > bi) => second = second.min(d),
                Some((_, bd)) => {
                    second = second.min(bd);
                    best = Some((i, d));
                }
                None => best = Some((i, d)),
            }
        });
        best.map(|(i, d)| (i, d, second))
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(96 + self.features.len() * FEATURE_BYTES);
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        b.extend_from_slice(&self.fingerprint.to_le_bytes());
        let p = &self.params;
        b.extend_from_slice(&p.pixels_per_m.to_le_bytes());
        b.push(p.fast_threshold);
        b.extend_from_slice(&p.features_per_m2.to_le_bytes());
        b.extend_from_slice(&p.bucket_px.to_le_bytes());
        b.extend_from_slice(&p.max_texture_side.to_le_bytes());
        b.extend_from_slice(&self.extent_m[0].to_le_bytes());
        b.extend_from_slice(&self.extent_m[1].to_le_bytes());
        b.extend_from_slice(&(self.features.len() as u64).to_le_bytes());
        for f in &self.features {
            b.extend_from_slice(&f.position_m[0].to_le_bytes());
            b.extend_from_slice(&f.position_m[1].to_le_bytes());
            b.extend_from_slice(&f.angle_rad.to_le_bytes());
            for word in f.descriptor {
                b.extend_from_slice(&word.to_le_bytes());
            }
        }
        let sum = checksum(&b);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// Reads a map file's bytes for `world`; `path` only names it in errors.
    pub fn from_bytes(bytes: &[u8], world: &World, path: &Path) -> Result<Self, MapError> {
        let corrupt = |reason: &str| MapError::Corrupt {
            path: path.to_path_buf(),
            reason: reason.to_string(),
        };
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(corrupt("it does not start with AERIEFLM (not a floor map)"));
        }
        if bytes.len() < MAGIC.len() + 8 + 4 + 8 {
            return Err(corrupt("it is truncated"));
        }
        let (body, sum) = bytes.split_at(bytes.len() - 8);
        let mut r = Reader {
            bytes: body,
            at: MAGIC.len(),
        };
        let version = r.u32().ok_or_else(|| corrupt("it is truncated"))?;
        if version != FORMAT_VERSION {
            return Err(corrupt(&format!(
                "format version {version}, this build reads {FORMAT_VERSION}; rebuild it with \
                 aerie-agent localise map"
            )));
        }
        if checksum(body).to_le_bytes() != sum {
            return Err(corrupt(
                "its checksum does not match (truncated or damaged)",
            ));
        }
        let truncated = || corrupt("it is truncated");
        let found = r.u64().ok_or_else(truncated)?;
        let expected = world_fingerprint(world);
        if found != expected {
            return Err(MapError::OtherWorld {
                path: path.to_path_buf(),
                found,
                expected,
            });
        }
        let params = MapParams {
            pixels_per_m: r.f64().ok_or_else(truncated)?,
            fast_threshold: r.u8().ok_or_else(truncated)?,
            features_per_m2: r.f64().ok_or_else(truncated)?,
            bucket_px: r.u32().ok_or_else(truncated)?,
            max_texture_side: r.u32().ok_or_else(truncated)?,
        };
        let extent_m = [
            r.f64().ok_or_else(truncated)?,
            r.f64().ok_or_else(truncated)?,
        ];
        let n = r.u64().ok_or_else(truncated)?;
        if n.checked_mul(FEATURE_BYTES as u64) != Some((body.len() - r.at) as u64) {
            return Err(corrupt(&format!(
                "it says {n} features but holds {} bytes of them",
                body.len() - r.at
            )));
        }
        let sane = |v: f64| v.is_finite() && v > 0.0 && v <= 1e4;
        if !sane(params.pixels_per_m) || !sane(extent_m[0]) || !sane(extent_m[1]) {
            return Err(corrupt("its scale or extent is not a positive size"));
        }
        let mut features = Vec::with_capacity(n as usize);
        for _ in 0..n {
            let position_m = [
                r.f64().ok_or_else(truncated)?,
                r.f64().ok_or_else(truncated)?,
            ];
            let angle_rad = r.f32().ok_or_else(truncated)?;
            let descriptor = [
                r.u64().ok_or_else(truncated)?,
                r.u64().ok_or_else(truncated)?,
                r.u64().ok_or_else(truncated)?,
                r.u64().ok_or_else(truncated)?,
            ];
            if !(position_m.iter().all(|v| v.is_finite()) && angle_rad.is_finite()) {
                return Err(corrupt("a feature's position or angle is not a number"));
            }
            features.push(MapFeature {
                position_m,
                angle_rad,
                descriptor,
            });
        }
        Ok(Self::assemble(
            found,
            params,
            extent_m,
            features,
            box_tops(world),
        ))
    }

    pub fn load(path: &Path, world: &World) -> Result<Self, MapError> {
        let bytes = std::fs::read(path).map_err(|reason| MapError::Io {
            path: path.to_path_buf(),
            reason,
        })?;
        Self::from_bytes(&bytes, world, path)
    }

    /// Writes the map atomically through `outputs` (never over one of its inputs).
    pub fn save(&self, path: &Path, outputs: &Outputs) -> Result<(), MapError> {
        outputs.write(path, &self.to_bytes())?;
        Ok(())
    }

    /// The cached map of `world` (`$AERIE_CACHE_DIR/floor-maps/<fingerprint>.flm`, else
    /// `~/.cache/aerie/floor-maps/`), built and cached when missing, stale or unreadable.
    pub fn for_world(world: &World) -> Result<Self, MapError> {
        Self::for_world_in(&crate::io::cache_root().join("floor-maps"), world)
    }

    /// [`FloorMap::for_world`] with the cache in `dir`.
    pub fn for_world_in(dir: &Path, world: &World) -> Result<Self, MapError> {
        let path = dir.join(format!("{:016x}.flm", world_fingerprint(world)));
        if let Ok(map) = Self::load(&path, world) {
            if map.params == MapParams::default() {
                return Ok(map);
            }
        }
        let map = Self::build(world, &MapParams::default())?;
        let outputs = Outputs::default();
        outputs.create_dir(dir)?;
        map.save(&path, &outputs)?;
        Ok(map)
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let s = self.bytes.get(self.at..self.at + N)?;
        self.at += N;
        s.try_into().ok()
    }
    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|b| b[0])
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn f32(&mut self) -> Option<f32> {
        self.take().map(f32::from_le_bytes)
    }
    fn f64(&mut self) -> Option<f64> {
        self.take().map(f64::from_le_bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::indoor::world::{Column, Rect};

    #[test]
    fn the_demo_map_is_thousands_of_features_spread_over_the_room() {
        let world = World::demo_room();
        let map = FloorMap::build(&world, &MapParams::default()).unwrap();
        let n = map.features().len();
        assert!((4000..=6500).contains(&n), "{n} features");
        // Every quarter-metre cell holds some, the ones at the floor's edge too.
        let sparsest = map.cells.iter().map(Vec::len).min().unwrap();
        let densest = map.cells.iter().map(Vec::len).max().unwrap();
        eprintln!("{n} features, {sparsest}..{densest} a cell");
        assert!(
            sparsest >= 40 && densest <= 200,
            "{sparsest}..{densest} a cell"
        );
        let near = map.within([1.0, 1.0], 0.2);
        assert!(near.iter().all(|&i| {
            let p = map.features()[i].position_m;
            (p[0] - 1.0).hypot(p[1] - 1.0) <= 0.2
        }));
        let brute = (0..n)
            .filter(|&i| {
                let p = map.features()[i].position_m;
                (p[0] - 1.0).hypot(p[1] - 1.0) <= 0.2
            })
            .count();
        assert_eq!(near.len(), brute);
        assert!(map.surface_height_m([0.25, 1.75]) > 0.19); // the red box at (0, 3)
        assert_eq!(map.surface_height_m([1.25, 1.25]), 0.0);
        assert_eq!(map.box_heights_near([0.6, 1.75], 0.2).len(), 1);
        assert!(map.box_heights_near([1.25, 1.25], 0.2).is_empty());
    }

    #[test]
    fn a_map_file_round_trips_and_refuses_damage_and_other_worlds() {
        let world = World::demo_room();
        let map = FloorMap::build(&world, &MapParams::default()).unwrap();
        let bytes = map.to_bytes();
        let path = Path::new("demo.flm");
        let back = FloorMap::from_bytes(&bytes, &world, path).unwrap();
        assert_eq!(back.features(), map.features());
        assert_eq!(back.params(), map.params());

        let mut damaged = bytes.clone();
        damaged[200] ^= 1;
        let err = FloorMap::from_bytes(&damaged, &world, path)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("is corrupt") && err.contains("checksum"),
            "{err}"
        );
        let err = FloorMap::from_bytes(&bytes[..bytes.len() / 2], &world, path)
            .unwrap_err()
            .to_string();
        assert!(err.contains("is corrupt"), "{err}");
        let err = FloorMap::from_bytes(b"PNG\x89", &world, path)
            .unwrap_err()
            .to_string();
        assert!(err.contains("not a floor map"), "{err}");

        let mut other = world.clone();
        other.floor_texture_seed += 1;
        let err = FloorMap::from_bytes(&bytes, &other, path)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("was built for another world") && err.contains("aerie-agent localise map"),
            "{err}"
        );
    }

    #[test]
    fn a_floor_with_no_texture_is_an_error_that_says_why() {
        let mut world = World::demo_room();
        world.plain_floor.push(Rect {
            min: Column { x: 0, y: 0 },
            max: Column { x: 3, y: 3 },
        });
        let err = FloorMap::build(&world, &MapParams::default())
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("the floor of world \"demo-room\" has no texture"),
            "{err}"
        );
    }

    #[test]
    fn for_world_builds_once_then_reads_the_cache() {
        let dir = tempfile::tempdir().unwrap();
        let world = World::demo_room();
        let built = FloorMap::for_world_in(dir.path(), &world).unwrap();
        let file = dir
            .path()
            .join(format!("{:016x}.flm", world_fingerprint(&world)));
        assert!(file.exists());
        let cached = FloorMap::for_world_in(dir.path(), &world).unwrap();
        assert_eq!(cached.features(), built.features());
    }
}
