//! The raw OSM objects an extract holds, as read by the PBF or the XML reader: node
//! coordinates, tagged nodes, ways and relations. Nothing here knows what a landmark is.

use std::path::Path;

/// Tags of one object, in file order.
pub type Tags = Vec<(String, String)>;

#[derive(Debug, Clone, PartialEq)]
pub struct TaggedNode {
    pub id: i64,
    pub lat_lon: [f64; 2],
    pub tags: Tags,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Way {
    pub id: i64,
    pub refs: Vec<i64>,
    pub tags: Tags,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemberKind {
    Node,
    Way,
    Relation,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    pub kind: MemberKind,
    pub id: i64,
    pub role: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Relation {
    pub id: i64,
    pub members: Vec<Member>,
    pub tags: Tags,
}

/// Everything an extract holds that the map needs.
#[derive(Debug, Clone, Default)]
pub struct OsmData {
    /// Every node's id, sorted, beside its `[lat, lon]` in `node_lat_lon`.
    node_ids: Vec<i64>,
    node_lat_lon: Vec<[f64; 2]>,
    pub tagged_nodes: Vec<TaggedNode>,
    pub ways: Vec<Way>,
    pub relations: Vec<Relation>,
}

impl OsmData {
    /// Builds the store from nodes in any order (duplicates keep the last one read).
    pub fn new(
        mut nodes: Vec<(i64, [f64; 2])>,
        tagged_nodes: Vec<TaggedNode>,
        ways: Vec<Way>,
        relations: Vec<Relation>,
    ) -> Self {
        // Extracts are nearly always sorted already; checking first keeps the common case linear.
        if !nodes.windows(2).all(|w| w[0].0 < w[1].0) {
            nodes.sort_by_key(|n| n.0);
            nodes.dedup_by(|later, earlier| {
                if later.0 == earlier.0 {
                    earlier.1 = later.1;
                    true
                } else {
                    false
                }
            });
        }
        let (node_ids, node_lat_lon) = nodes.into_iter().unzip();
        OsmData {
            node_ids,
            node_lat_lon,
            ..OsmData::from_objects(tagged_nodes, ways, relations)
        }
    }

    fn from_objects(
        tagged_nodes: Vec<TaggedNode>,
        ways: Vec<Way>,
        relations: Vec<Relation>,
    ) -> Self {
        OsmData {
            node_ids: Vec::new(),
            node_lat_lon: Vec::new(),
            tagged_nodes,
            ways,
            relations,
        }
    }

    /// Like [`OsmData::new`] from node ids and coordinates in two columns (what the PBF reader
    /// builds, saving a copy when the ids come sorted, as they nearly always do).
    pub fn from_columns(
        node_ids: Vec<i64>,
        node_lat_lon: Vec<[f64; 2]>,
        tagged_nodes: Vec<TaggedNode>,
        ways: Vec<Way>,
        relations: Vec<Relation>,
    ) -> Self {
        if node_ids.windows(2).all(|w| w[0] < w[1]) {
            OsmData {
                node_ids,
                node_lat_lon,
                ..OsmData::from_objects(tagged_nodes, ways, relations)
            }
        } else {
            let nodes = node_ids.into_iter().zip(node_lat_lon).collect();
            OsmData::new(nodes, tagged_nodes, ways, relations)
        }
    }

    pub fn node_count(&self) -> usize {
        self.node_ids.len()
    }

    /// `[lat, lon]` of the `i`-th node in id order.
    pub fn node_at(&self, i: usize) -> [f64; 2] {
        self.node_lat_lon[i]
    }

    /// `[lat, lon]` of a node, if the extract has it.
    pub fn node(&self, id: i64) -> Option<[f64; 2]> {
        self.node_ids
            .binary_search(&id)
            .ok()
            .map(|i| self.node_lat_lon[i])
    }

    /// A way's coordinates, or `None` if any node is missing (cut at the extract's edge).
    pub fn way_coords(&self, way: &Way) -> Option<Vec<[f64; 2]>> {
        way.refs.iter().map(|&r| self.node(r)).collect()
    }
}

/// Which objects keep their tags when a file is read; the rest keep only ids, coordinates,
/// node lists and members. Copying every tag of every object is most of the allocation work
/// of an ingest, and a map needs the tags of few of them.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum TagInterest {
    #[default]
    All,
    /// What a map needs: landmarks (`filter` accepts them), buildings (`building=*` or
    /// `building:part=*`, but not `no`) and multipolygons (`type=multipolygon`), in one pass over the tags.
    Map(super::LandmarkFilter),
}

impl TagInterest {
    pub fn wants<'a>(&self, tags: impl Iterator<Item = (&'a str, &'a str)>) -> bool {
        let TagInterest::Map(filter) = self else {
            return true;
        };
        let mut required_seen = 0u64;
        let mut excluded = false;
        for (k, v) in tags {
            if ((k == "building" || k == "building:part") && v != "no")
                || (k == "type" && v == "multipolygon")
            {
                return true;
            }
            if let Some(i) = filter.required_keys.iter().position(|r| r == k) {
                required_seen |= 1 << (i % 64);
            }
            excluded |= filter.excluded_keys.iter().any(|x| x == k);
        }
        let all_required =
            required_seen.count_ones() as usize == filter.required_keys.len().min(64);
        all_required && !excluded
    }
}

/// Looks a tag up by key.
/// Tags from `key, value` pairs (the tests write their OSM objects this way).
#[cfg(test)]
pub(crate) fn tags_of(kv: &[(&str, &str)]) -> Tags {
    kv.iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

pub fn tag<'a>(tags: &'a Tags, key: &str) -> Option<&'a str> {
    tags.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

/// Which reader a path needs: PBF by extension, XML by extension or by a leading `<`.
pub fn is_pbf(path: &Path, first_bytes: &[u8]) -> bool {
    let name = path.to_string_lossy().to_ascii_lowercase();
    if name.ends_with(".pbf") {
        return true;
    }
    if name.ends_with(".osm") || name.ends_with(".xml") {
        return false;
    }
    first_bytes
        .iter()
        .find(|b| !b.is_ascii_whitespace())
        .is_none_or(|&b| b != b'<')
}
