//! One decompressed `PrimitiveBlock` (OSM's `osmformat.proto`) into the columns the map
//! store wants. Strings stay in the block's buffer until an object is known to be wanted;
//! only then are its tags copied out (and checked to be UTF-8).

use super::wire::{zigzag, Fields, Repeated, Values, WireError};
use crate::outdoor::map::osm::{Member, MemberKind, Relation, TagInterest, TaggedNode, Tags, Way};

/// What one block adds to the store, merged in file order by the caller.
#[derive(Default)]
pub struct Chunk {
    pub node_ids: Vec<i64>,
    pub node_lat_lon: Vec<[f64; 2]>,
    pub tagged_nodes: Vec<TaggedNode>,
    pub ways: Vec<Way>,
    pub relations: Vec<Relation>,
}

fn err(what: impl Into<String>) -> WireError {
    WireError(what.into())
}

/// The block's string table, with what each string means to a [`TagInterest`] worked out
/// once per block, so that deciding whether an object is wanted compares no strings per tag.
struct Strings<'a> {
    table: Vec<&'a [u8]>,
    /// Each string once checked to be UTF-8 (on first use; most are never used).
    checked: Vec<std::cell::OnceCell<Option<&'a str>>>,
    /// `None` for [`TagInterest::All`].
    classes: Option<Vec<Class>>,
    required: usize,
}

#[derive(Clone, Copy, Default)]
struct Class {
    required: Option<u8>,
    excluded: bool,
    building_key: bool,
    type_key: bool,
    no_value: bool,
    multipolygon_value: bool,
}

impl<'a> Strings<'a> {
    fn new(table: Vec<&'a [u8]>, interest: &TagInterest) -> Self {
        let TagInterest::Map(filter) = interest else {
            return Strings {
                checked: vec![Default::default(); table.len()],
                table,
                classes: None,
                required: 0,
            };
        };
        let classes = table
            .iter()
            .map(|&s| Class {
                required: filter
                    .required_keys
                    .iter()
                    .position(|k| k.as_bytes() == s)
                    .map(|i| (i % 64) as u8),
                excluded: filter.excluded_keys.iter().any(|k| k.as_bytes() == s),
                building_key: s == b"building" || s == b"building:part",
                type_key: s == b"type",
                no_value: s == b"no",
                multipolygon_value: s == b"multipolygon",
            })
            .collect();
        Strings {
            checked: vec![Default::default(); table.len()],
            table,
            classes: Some(classes),
            required: filter.required_keys.len().min(64),
        }
    }

    /// Same rule as [`TagInterest::wants`], on string-table indices.
    fn wants(&self, tags: &[(u32, u32)]) -> bool {
        let Some(classes) = &self.classes else {
            return true;
        };
        let class = |i: u32| classes.get(i as usize).copied().unwrap_or_default();
        let (mut seen, mut excluded) = (0u64, false);
        for &(k, v) in tags {
            let (k, v) = (class(k), class(v));
            if (k.building_key && !v.no_value) || (k.type_key && v.multipolygon_value) {
                return true;
            }
            if let Some(i) = k.required {
                seen |= 1 << i;
            }
            excluded |= k.excluded;
        }
        seen.count_ones() as usize == self.required && !excluded
    }

    fn text(&self, i: u32) -> Result<String, WireError> {
        let (Some(bytes), Some(checked)) =
            (self.table.get(i as usize), self.checked.get(i as usize))
        else {
            return Err(err(format!(
                "string index {i} is past the end of the string table ({} strings)",
                self.table.len()
            )));
        };
        checked
            .get_or_init(|| std::str::from_utf8(bytes).ok())
            .map(str::to_owned)
            .ok_or_else(|| err(format!("string {i} of the string table is not UTF-8")))
    }

    fn tags(&self, raw: &[(u32, u32)]) -> Result<Tags, WireError> {
        raw.iter()
            .map(|&(k, v)| Ok((self.text(k)?, self.text(v)?)))
            .collect()
    }

    /// The tags of an object if it is wanted, else none.
    fn tags_if_wanted(&self, raw: &[(u32, u32)]) -> Result<Tags, WireError> {
        if self.wants(raw) {
            self.tags(raw)
        } else {
            Ok(Vec::new())
        }
    }
}

/// How a block turns stored integers into degrees.
#[derive(Clone, Copy)]
struct Grid {
    granularity: i64,
    lat_offset: i64,
    lon_offset: i64,
}

impl Grid {
    // The same arithmetic as osmpbf's, so the two readers agree to the bit, but checked: a
    // corrupt block's stored integers can overflow `i64` (osmpbf panics in a debug build and
    // wraps in release), and a coordinate off the globe is no coordinate.
    #[inline]
    fn lat_lon(&self, id: i64, lat: i64, lon: i64) -> Result<[f64; 2], WireError> {
        let nanodegrees = |offset: i64, v: i64| {
            self.granularity
                .checked_mul(v)
                .and_then(|g| g.checked_add(offset))
        };
        match (
            nanodegrees(self.lat_offset, lat),
            nanodegrees(self.lon_offset, lon),
        ) {
            (Some(a), Some(b)) if a.abs() <= 90_000_000_000 && b.abs() <= 180_000_000_000 => {
                Ok([1e-9 * a as f64, 1e-9 * b as f64])
            }
            _ => Err(err(format!(
                "node {id}'s coordinates (stored {lat}, {lon} at granularity {} with offsets \
                 {}, {}) are off the globe",
                self.granularity, self.lat_offset, self.lon_offset
            ))),
        }
    }
}

/// Decodes one `PrimitiveBlock` into `chunk`.
pub fn decode(data: &[u8], interest: &TagInterest, chunk: &mut Chunk) -> Result<(), WireError> {
    let mut table = Vec::new();
    let mut groups = Vec::new();
    let mut grid = Grid {
        granularity: 100,
        lat_offset: 0,
        lon_offset: 0,
    };
    // Fields may come in any order; groups are decoded once the table and the grid are known.
    for field in Fields::new(data) {
        match field? {
            (1, v) => {
                for s in Fields::new(v.bytes("stringtable")?) {
                    if let (1, s) = s? {
                        table.push(s.bytes("string")?);
                    }
                }
            }
            (2, v) => groups.push(v.bytes("primitivegroup")?),
            (17, v) => grid.granularity = v.varint("granularity")? as i32 as i64,
            (19, v) => grid.lat_offset = v.varint("lat_offset")? as i64,
            (20, v) => grid.lon_offset = v.varint("lon_offset")? as i64,
            _ => {}
        }
    }
    let strings = Strings::new(table, interest);
    let mut scratch = Vec::new();
    for group in groups {
        for field in Fields::new(group) {
            match field? {
                (1, v) => node(v.bytes("node")?, &strings, grid, &mut scratch, chunk)?,
                (2, v) => dense(v.bytes("dense")?, &strings, grid, &mut scratch, chunk)?,
                (3, v) => chunk
                    .ways
                    .push(way(v.bytes("way")?, &strings, &mut scratch)?),
                (4, v) => {
                    chunk
                        .relations
                        .push(relation(v.bytes("relation")?, &strings, &mut scratch)?)
                }
                // Changesets (5) carry nothing a map uses.
                _ => {}
            }
        }
    }
    Ok(())
}

/// Pairs of parallel `keys` and `vals` lists into `out`.
fn key_value_pairs(
    keys: Repeated<'_>,
    vals: Repeated<'_>,
    out: &mut Vec<(u32, u32)>,
) -> Result<(), WireError> {
    out.clear();
    let (mut keys, mut vals) = (keys.into_values()?, vals.into_values()?);
    loop {
        match (keys.next_value()?, vals.next_value()?) {
            (Some(k), Some(v)) => out.push((k as u32, v as u32)),
            (None, None) => return Ok(()),
            _ => {
                return Err(err(
                    "an object has different numbers of tag keys and values",
                ))
            }
        }
    }
}

fn node(
    data: &[u8],
    strings: &Strings<'_>,
    grid: Grid,
    raw: &mut Vec<(u32, u32)>,
    chunk: &mut Chunk,
) -> Result<(), WireError> {
    let (mut id, mut lat, mut lon) = (0, 0, 0);
    let (mut keys, mut vals) = (Repeated::default(), Repeated::default());
    for field in Fields::new(data) {
        match field? {
            (1, v) => id = zigzag(v.varint("node id")?),
            (2, v) => keys.push(v, "node keys")?,
            (3, v) => vals.push(v, "node vals")?,
            (8, v) => lat = zigzag(v.varint("node lat")?),
            (9, v) => lon = zigzag(v.varint("node lon")?),
            _ => {}
        }
    }
    key_value_pairs(keys, vals, raw)?;
    push_node(chunk, strings, id, grid.lat_lon(id, lat, lon)?, raw)
}

/// A node's coordinates, and its tags too if it has wanted ones.
fn push_node(
    chunk: &mut Chunk,
    strings: &Strings<'_>,
    id: i64,
    lat_lon: [f64; 2],
    raw_tags: &[(u32, u32)],
) -> Result<(), WireError> {
    chunk.node_ids.push(id);
    chunk.node_lat_lon.push(lat_lon);
    if !raw_tags.is_empty() && strings.wants(raw_tags) {
        chunk.tagged_nodes.push(TaggedNode {
            id,
            lat_lon,
            tags: strings.tags(raw_tags)?,
        });
    }
    Ok(())
}

fn dense(
    data: &[u8],
    strings: &Strings<'_>,
    grid: Grid,
    raw: &mut Vec<(u32, u32)>,
    chunk: &mut Chunk,
) -> Result<(), WireError> {
    let (mut ids, mut lats, mut lons, mut keys_vals) = Default::default();
    for field in Fields::new(data) {
        let (n, v) = field?;
        let list: &mut Repeated = match n {
            1 => &mut ids,
            8 => &mut lats,
            9 => &mut lons,
            10 => &mut keys_vals,
            // Metadata (5) is not needed.
            _ => continue,
        };
        list.push(v, "dense nodes")?;
    }
    let (mut ids, mut lats, mut lons): (Values, Values, Values) =
        (ids.into_values()?, lats.into_values()?, lons.into_values()?);
    let mut keys_vals = keys_vals.into_values()?;
    let has_tags = keys_vals.len_hint() > 0;
    let count = ids.len_hint();
    chunk.node_ids.reserve(count);
    chunk.node_lat_lon.reserve(count);
    let (mut id, mut lat, mut lon) = (0i64, 0i64, 0i64);
    while let Some(d_id) = ids.next_value()? {
        let (Some(d_lat), Some(d_lon)) = (lats.next_value()?, lons.next_value()?) else {
            return Err(err("dense nodes have fewer coordinates than ids"));
        };
        // Deltas wrap like the writer's did; a corrupt file must not panic in debug builds.
        id = id.wrapping_add(zigzag(d_id));
        lat = lat.wrapping_add(zigzag(d_lat));
        lon = lon.wrapping_add(zigzag(d_lon));
        raw.clear();
        if has_tags {
            dense_node_tags(&mut keys_vals, raw)?;
        }
        push_node(chunk, strings, id, grid.lat_lon(id, lat, lon)?, raw)?;
    }
    if lats.next_value()?.is_some() || lons.next_value()?.is_some() {
        return Err(err("dense nodes have more coordinates than ids"));
    }
    Ok(())
}

/// One dense node's tags: key, value pairs ended by a 0 (the list is absent when no node in
/// the group has any).
fn dense_node_tags(keys_vals: &mut Values<'_>, raw: &mut Vec<(u32, u32)>) -> Result<(), WireError> {
    loop {
        match keys_vals.next_value()? {
            Some(0) => return Ok(()),
            Some(k) => {
                let v = keys_vals
                    .next_value()?
                    .ok_or_else(|| err("a dense node's tag has a key and no value"))?;
                raw.push((k as u32, v as u32));
            }
            None => return Err(err("dense node tags end before the nodes do")),
        }
    }
}

/// A list of zigzag deltas, summed.
fn deltas(list: Repeated<'_>) -> Result<Vec<i64>, WireError> {
    let mut values = list.into_values()?;
    let mut out = Vec::with_capacity(values.len_hint());
    let mut at = 0i64;
    while let Some(d) = values.next_value()? {
        at = at.wrapping_add(zigzag(d));
        out.push(at);
    }
    Ok(out)
}

fn way(data: &[u8], strings: &Strings<'_>, raw: &mut Vec<(u32, u32)>) -> Result<Way, WireError> {
    let mut id = 0;
    let (mut keys, mut vals, mut refs) = Default::default();
    for field in Fields::new(data) {
        match field? {
            (1, v) => id = v.varint("way id")? as i64,
            (2, v) => Repeated::push(&mut keys, v, "way keys")?,
            (3, v) => Repeated::push(&mut vals, v, "way vals")?,
            (8, v) => Repeated::push(&mut refs, v, "way refs")?,
            _ => {}
        }
    }
    key_value_pairs(keys, vals, raw)?;
    Ok(Way {
        id,
        refs: deltas(refs)?,
        tags: strings.tags_if_wanted(raw)?,
    })
}

fn relation(
    data: &[u8],
    strings: &Strings<'_>,
    raw: &mut Vec<(u32, u32)>,
) -> Result<Relation, WireError> {
    let mut id = 0;
    let (mut keys, mut vals, mut roles, mut ids, mut types) = Default::default();
    for field in Fields::new(data) {
        match field? {
            (1, v) => id = v.varint("relation id")? as i64,
            (2, v) => Repeated::push(&mut keys, v, "relation keys")?,
            (3, v) => Repeated::push(&mut vals, v, "relation vals")?,
            (8, v) => Repeated::push(&mut roles, v, "relation roles")?,
            (9, v) => Repeated::push(&mut ids, v, "relation member ids")?,
            (10, v) => Repeated::push(&mut types, v, "relation member types")?,
            _ => {}
        }
    }
    key_value_pairs(keys, vals, raw)?;
    let member_ids = deltas(ids)?;
    let (mut roles, mut types) = (roles.into_values()?, types.into_values()?);
    let mut members = Vec::with_capacity(member_ids.len());
    for member in member_ids {
        let (Some(role), Some(kind)) = (roles.next_value()?, types.next_value()?) else {
            return Err(err(format!(
                "relation {id} has fewer member roles or types than members"
            )));
        };
        let kind = match kind {
            0 => MemberKind::Node,
            1 => MemberKind::Way,
            2 => MemberKind::Relation,
            k => {
                return Err(err(format!(
                    "relation {id} has a member of unknown type {k}"
                )))
            }
        };
        members.push(Member {
            kind,
            id: member,
            role: strings.text(role as u32)?,
        });
    }
    Ok(Relation {
        id,
        members,
        tags: strings.tags_if_wanted(raw)?,
    })
}
