//! `.osm.pbf` reading with `osmpbf`: blobs are decoded on all cores (scoped threads pulling
//! from one reader) and merged in file order so the result never depends on scheduling.

use super::osm::{Member, MemberKind, OsmData, Relation, TagInterest, TaggedNode, Tags, Way};
use super::MapError;
use osmpbf::{BlobDecode, BlobReader, Element, RelMemberType};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;
use std::sync::Mutex;

#[derive(Default)]
struct Chunk {
    node_ids: Vec<i64>,
    node_lat_lon: Vec<[f64; 2]>,
    tagged_nodes: Vec<TaggedNode>,
    ways: Vec<Way>,
    relations: Vec<Relation>,
}

/// What each string of a block's string table means to a [`TagInterest`], worked out once
/// per block so that deciding whether an object is wanted compares no strings (and checks
/// no UTF-8) per tag.
struct StringClasses {
    /// `None` for [`TagInterest::All`].
    table: Option<Vec<Class>>,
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

impl StringClasses {
    fn new(strings: &[Vec<u8>], interest: &TagInterest) -> Self {
        let TagInterest::Map(filter) = interest else {
            return StringClasses {
                table: None,
                required: 0,
            };
        };
        let table = strings
            .iter()
            .map(|s| Class {
                required: filter
                    .required_keys
                    .iter()
                    .position(|k| k.as_bytes() == s.as_slice())
                    .map(|i| (i % 64) as u8),
                excluded: filter
                    .excluded_keys
                    .iter()
                    .any(|k| k.as_bytes() == s.as_slice()),
                building_key: s == b"building",
                type_key: s == b"type",
                no_value: s == b"no",
                multipolygon_value: s == b"multipolygon",
            })
            .collect();
        StringClasses {
            table: Some(table),
            required: filter.required_keys.len().min(64),
        }
    }

    /// Same rule as [`TagInterest::wants`], on string-table indices.
    fn wants(&self, tags: impl Iterator<Item = (usize, usize)>) -> bool {
        let Some(table) = &self.table else {
            return true;
        };
        let class = |i: usize| table.get(i).copied().unwrap_or_default();
        let (mut seen, mut excluded) = (0u64, false);
        for (k, v) in tags {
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
}

fn tags_of<'a>(it: impl Iterator<Item = (&'a str, &'a str)>) -> Tags {
    it.map(|(k, v)| (k.to_string(), v.to_string())).collect()
}

fn add_element(chunk: &mut Chunk, element: Element<'_>, classes: &StringClasses) {
    let idx = |(k, v): (u32, u32)| (k as usize, v as usize);
    match element {
        Element::Node(n) => {
            chunk.node_ids.push(n.id());
            chunk.node_lat_lon.push([n.lat(), n.lon()]);
            if n.raw_tags().len() > 0 && classes.wants(n.raw_tags().map(idx)) {
                chunk.tagged_nodes.push(TaggedNode {
                    id: n.id(),
                    lat_lon: [n.lat(), n.lon()],
                    tags: tags_of(n.tags()),
                });
            }
        }
        Element::DenseNode(n) => {
            chunk.node_ids.push(n.id());
            chunk.node_lat_lon.push([n.lat(), n.lon()]);
            let mut raw = n
                .raw_tags()
                .map(|(k, v)| (k as usize, v as usize))
                .peekable();
            if raw.peek().is_some() && classes.wants(raw) {
                chunk.tagged_nodes.push(TaggedNode {
                    id: n.id(),
                    lat_lon: [n.lat(), n.lon()],
                    tags: tags_of(n.tags()),
                });
            }
        }
        Element::Way(w) => chunk.ways.push(Way {
            id: w.id(),
            refs: w.refs().collect(),
            tags: if classes.wants(w.raw_tags().map(idx)) {
                tags_of(w.tags())
            } else {
                Vec::new()
            },
        }),
        Element::Relation(r) => chunk.relations.push(Relation {
            id: r.id(),
            members: r
                .members()
                .map(|m| Member {
                    kind: match m.member_type {
                        RelMemberType::Node => MemberKind::Node,
                        RelMemberType::Way => MemberKind::Way,
                        RelMemberType::Relation => MemberKind::Relation,
                    },
                    id: m.member_id,
                    role: m.role().unwrap_or("").to_string(),
                })
                .collect(),
            tags: if classes.wants(r.raw_tags().map(idx)) {
                tags_of(r.tags())
            } else {
                Vec::new()
            },
        }),
    }
}

/// Reads a whole `.osm.pbf` file.
pub fn read_pbf(path: &Path, interest: &TagInterest) -> Result<OsmData, MapError> {
    let bad = |what: String| MapError::Malformed {
        path: path.to_path_buf(),
        what,
    };
    let file = File::open(path).map_err(|source| MapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let blobs = Mutex::new(BlobReader::new(BufReader::new(file)).enumerate());
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().min(8));
    let results: Vec<Result<Vec<(usize, Chunk)>, String>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                s.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        // The lock covers only reading the next blob's bytes, not decoding it.
                        let next = blobs.lock().map_err(|_| "reader poisoned")?.next();
                        let Some((index, blob)) = next else {
                            return Ok(done);
                        };
                        let blob = blob.map_err(|e| format!("blob {index}: {e}"))?;
                        match blob.decode().map_err(|e| format!("blob {index}: {e}"))? {
                            BlobDecode::OsmData(block) => {
                                let mut chunk = Chunk::default();
                                let classes = StringClasses::new(block.raw_stringtable(), interest);
                                for element in block.elements() {
                                    add_element(&mut chunk, element, &classes);
                                }
                                done.push((index, chunk));
                            }
                            BlobDecode::OsmHeader(_) => done.push((index, Chunk::default())),
                            BlobDecode::Unknown(kind) => {
                                return Err(format!("blob {index} has unknown type {kind:?}"))
                            }
                        }
                    }
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err("a decoder thread panicked".into()))
            })
            .collect()
    });
    let mut chunks = Vec::new();
    for r in results {
        chunks.extend(r.map_err(bad)?);
    }
    if chunks.is_empty() {
        return Err(bad("no OSM blocks (empty file?)".into()));
    }
    chunks.sort_by_key(|c| c.0);
    let mut all = Chunk::default();
    for (_, c) in chunks {
        all.node_ids.extend(c.node_ids);
        all.node_lat_lon.extend(c.node_lat_lon);
        all.tagged_nodes.extend(c.tagged_nodes);
        all.ways.extend(c.ways);
        all.relations.extend(c.relations);
    }
    Ok(OsmData::from_columns(
        all.node_ids,
        all.node_lat_lon,
        all.tagged_nodes,
        all.ways,
        all.relations,
    ))
}
