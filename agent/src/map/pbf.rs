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
    nodes: Vec<(i64, [f64; 2])>,
    tagged_nodes: Vec<TaggedNode>,
    ways: Vec<Way>,
    relations: Vec<Relation>,
}

fn tags_of<'a>(
    it: impl Iterator<Item = (&'a str, &'a str)> + Clone,
    interest: &TagInterest,
) -> Tags {
    if interest.wants(it.clone()) {
        it.map(|(k, v)| (k.to_string(), v.to_string())).collect()
    } else {
        Vec::new()
    }
}

fn add_element(chunk: &mut Chunk, element: Element<'_>, interest: &TagInterest) {
    match element {
        Element::Node(n) => {
            chunk.nodes.push((n.id(), [n.lat(), n.lon()]));
            if n.tags().len() > 0 && interest.wants(n.tags()) {
                chunk.tagged_nodes.push(TaggedNode {
                    id: n.id(),
                    lat_lon: [n.lat(), n.lon()],
                    tags: tags_of(n.tags(), &TagInterest::All),
                });
            }
        }
        Element::DenseNode(n) => {
            chunk.nodes.push((n.id(), [n.lat(), n.lon()]));
            if n.tags().next().is_some() && interest.wants(n.tags()) {
                chunk.tagged_nodes.push(TaggedNode {
                    id: n.id(),
                    lat_lon: [n.lat(), n.lon()],
                    tags: tags_of(n.tags(), &TagInterest::All),
                });
            }
        }
        Element::Way(w) => chunk.ways.push(Way {
            id: w.id(),
            refs: w.refs().collect(),
            tags: tags_of(w.tags(), interest),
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
            tags: tags_of(r.tags(), interest),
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
                                for element in block.elements() {
                                    add_element(&mut chunk, element, interest);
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
        all.nodes.extend(c.nodes);
        all.tagged_nodes.extend(c.tagged_nodes);
        all.ways.extend(c.ways);
        all.relations.extend(c.relations);
    }
    Ok(OsmData::new(
        all.nodes,
        all.tagged_nodes,
        all.ways,
        all.relations,
    ))
}
