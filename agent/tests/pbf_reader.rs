//! The `.osm.pbf` reader against an independent one (`osmpbf`), object by object, and on
//! hand-written files that use the format's rarer corners and its broken ones.

use aerie_agent::outdoor::map::osm::{Member, MemberKind, Relation, TaggedNode, Way};
use aerie_agent::outdoor::map::{self, LoadOptions, OsmData, TagInterest};
use osmpbf::{Element, ElementReader, RelMemberType};
use std::path::{Path, PathBuf};

fn shipped_and_shared_pbfs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = vec![root.join("assets/maps/monaco.osm.pbf")];
    // The shared extracts sit beside the project on development machines; CI may lack them.
    if let Ok(dir) = std::fs::read_dir(root.join("../shared/data/osm")) {
        let mut more: Vec<_> = dir
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.to_string_lossy().ends_with(".osm.pbf"))
            .collect();
        more.sort();
        files.extend(more);
    }
    files
}

/// The same file through `osmpbf`, every tag kept.
fn oracle(path: &Path) -> OsmData {
    let tags = |it: &mut dyn Iterator<Item = (&str, &str)>| {
        it.map(|(k, v)| (k.to_string(), v.to_string()))
            .collect::<Vec<_>>()
    };
    let (mut nodes, mut tagged, mut ways, mut relations) = (vec![], vec![], vec![], vec![]);
    let mut node = |id: i64, lat_lon: [f64; 2], t: Vec<(String, String)>| {
        nodes.push((id, lat_lon));
        if !t.is_empty() {
            tagged.push(TaggedNode {
                id,
                lat_lon,
                tags: t,
            });
        }
    };
    ElementReader::from_path(path)
        .unwrap()
        .for_each(|e| match e {
            Element::Node(n) => node(n.id(), [n.lat(), n.lon()], tags(&mut n.tags())),
            Element::DenseNode(n) => node(n.id(), [n.lat(), n.lon()], tags(&mut n.tags())),
            Element::Way(w) => ways.push(Way {
                id: w.id(),
                refs: w.refs().collect(),
                tags: tags(&mut w.tags()),
            }),
            Element::Relation(r) => relations.push(Relation {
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
                        role: m.role().unwrap().to_string(),
                    })
                    .collect(),
                tags: tags(&mut r.tags()),
            }),
        })
        .unwrap();
    OsmData::new(nodes, tagged, ways, relations)
}

fn assert_same(ours: &OsmData, theirs: &OsmData, file: &Path) {
    assert_eq!(ours.node_count(), theirs.node_count(), "{}", file.display());
    for i in 0..ours.node_count() {
        // Bit-for-bit: both readers do the same integer arithmetic.
        assert_eq!(ours.node_at(i), theirs.node_at(i), "node {i}");
    }
    assert_eq!(ours.tagged_nodes, theirs.tagged_nodes);
    assert_eq!(ours.ways, theirs.ways);
    assert_eq!(ours.relations, theirs.relations);
}

#[test]
fn every_object_matches_osmpbf() {
    for file in shipped_and_shared_pbfs() {
        let ours = map::read_osm(&file).unwrap();
        let theirs = oracle(&file);
        assert!(theirs.ways.len() > 1000, "{}", file.display());
        assert_same(&ours, &theirs, &file);
    }
}

#[test]
fn map_tags_only_keeps_exactly_the_wanted_objects_tags() {
    let file = &shipped_and_shared_pbfs()[0];
    let interest = map::tag_interest(&LoadOptions::default().filter);
    let lean = map::read_osm_with(file, &interest).unwrap();
    let full = oracle(file);
    let wants = |tags: &Vec<(String, String)>| {
        interest.wants(tags.iter().map(|(k, v)| (k.as_str(), v.as_str())))
    };
    let expected: Vec<_> = full
        .tagged_nodes
        .iter()
        .filter(|n| wants(&n.tags))
        .cloned()
        .collect();
    assert!(!expected.is_empty() && expected.len() < full.tagged_nodes.len());
    assert_eq!(lean.tagged_nodes, expected);
    for (l, f) in lean.ways.iter().zip(&full.ways) {
        assert_eq!((l.id, &l.refs), (f.id, &f.refs));
        let keep = if wants(&f.tags) {
            f.tags.clone()
        } else {
            vec![]
        };
        assert_eq!(l.tags, keep, "way {}", f.id);
    }
    assert_eq!(lean.ways.len(), full.ways.len());
}

// ---- hand-written files ---------------------------------------------------------------

fn varint(mut v: u64, out: &mut Vec<u8>) {
    while v >= 0x80 {
        out.push(v as u8 | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn zz(v: i64) -> u64 {
    ((v << 1) ^ (v >> 63)) as u64
}

fn field_varint(n: u32, v: u64, out: &mut Vec<u8>) {
    varint((n as u64) << 3, out);
    varint(v, out);
}

fn field_bytes(n: u32, b: &[u8], out: &mut Vec<u8>) {
    varint(((n as u64) << 3) | 2, out);
    varint(b.len() as u64, out);
    out.extend_from_slice(b);
}

fn packed(vs: &[u64]) -> Vec<u8> {
    let mut out = vec![];
    for &v in vs {
        varint(v, &mut out);
    }
    out
}

/// One frame: length, `BlobHeader`, `Blob`.
fn frame(kind: &str, blob: &[u8]) -> Vec<u8> {
    let mut header = vec![];
    field_bytes(1, kind.as_bytes(), &mut header);
    field_varint(3, blob.len() as u64, &mut header);
    let mut out = (header.len() as u32).to_be_bytes().to_vec();
    out.extend(header);
    out.extend_from_slice(blob);
    out
}

fn raw_blob(payload: &[u8]) -> Vec<u8> {
    let mut blob = vec![];
    field_bytes(1, payload, &mut blob);
    blob
}

fn header_block(features: &[&str]) -> Vec<u8> {
    let mut h = vec![];
    for f in features {
        field_bytes(4, f.as_bytes(), &mut h);
    }
    frame("OSMHeader", &raw_blob(&h))
}

/// A block with a plain (non-dense) node, a way with unpacked refs and a relation, on a
/// coarser grid with offsets.
fn rare_corners_block() -> Vec<u8> {
    let mut strings = vec![];
    for s in ["", "name", "Kiosk", "type", "multipolygon", "outer"] {
        field_bytes(1, s.as_bytes(), &mut strings);
    }
    let mut node = vec![];
    field_varint(1, zz(7), &mut node);
    field_bytes(2, &packed(&[1]), &mut node);
    field_bytes(3, &packed(&[2]), &mut node);
    field_varint(8, zz(4_000_000), &mut node);
    field_varint(9, zz(-700_000), &mut node);
    let mut way = vec![];
    field_varint(1, 70, &mut way);
    for d in [7, 1, -1] {
        // Unpacked: one varint field per ref delta.
        field_varint(8, zz(d), &mut way);
    }
    let mut rel = vec![];
    field_varint(1, 700, &mut rel);
    field_bytes(2, &packed(&[3]), &mut rel);
    field_bytes(3, &packed(&[4]), &mut rel);
    field_bytes(8, &packed(&[5]), &mut rel);
    field_bytes(9, &packed(&[zz(70)]), &mut rel);
    field_bytes(10, &packed(&[1]), &mut rel);
    let mut group = vec![];
    field_bytes(1, &node, &mut group);
    field_bytes(3, &way, &mut group);
    field_bytes(4, &rel, &mut group);
    let mut block = vec![];
    // Groups before the string table and the grid: field order is free.
    field_bytes(2, &group, &mut block);
    field_bytes(1, &strings, &mut block);
    field_varint(17, 1000, &mut block);
    field_varint(19, 5_000_000_000, &mut block);
    field_varint(20, 0, &mut block);
    frame("OSMData", &raw_blob(&block))
}

fn write(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.path().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn rare_but_valid_encodings_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let mut file = header_block(&["OsmSchema-V0.6", "DenseNodes"]);
    file.extend(rare_corners_block());
    let osm = map::read_osm(&write(&dir, "rare.osm.pbf", &file)).unwrap();
    assert_eq!(osm.node_count(), 1);
    let [lat, lon] = osm.node_at(0);
    assert!((lat - 9.0).abs() < 1e-9, "{lat}"); // 5e9 + 1000 * 4e6 nanodegrees
    assert!((lon + 0.7).abs() < 1e-9, "{lon}");
    assert_eq!(osm.tagged_nodes[0].tags, [("name".into(), "Kiosk".into())]);
    assert_eq!(osm.ways[0].refs, [7, 8, 7]);
    assert_eq!(
        osm.relations[0].members,
        [Member {
            kind: MemberKind::Way,
            id: 70,
            role: "outer".into()
        }]
    );
    assert_eq!(
        osm.relations[0].tags,
        [("type".into(), "multipolygon".into())]
    );
    // The same bytes under the map's filter: the kiosk is a landmark, the multipolygon kept.
    let lean = map::read_osm_with(
        &dir.path().join("rare.osm.pbf"),
        &TagInterest::Map(Default::default()),
    )
    .unwrap();
    assert_eq!(lean.tagged_nodes.len(), 1);
    assert_eq!(lean.relations[0].tags.len(), 1);
}

fn error_of(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> String {
    let err = map::read_osm(&write(dir, name, bytes)).unwrap_err();
    let text = err.to_string();
    assert!(text.contains(name), "{text}");
    text
}

#[test]
fn broken_files_say_what_and_where() {
    let dir = tempfile::tempdir().unwrap();
    let good = {
        let mut f = header_block(&["OsmSchema-V0.6"]);
        f.extend(rare_corners_block());
        f
    };

    let cut = error_of(&dir, "cut.osm.pbf", &good[..good.len() - 3]);
    assert!(cut.contains("truncated") && cut.contains("blob 1"), "{cut}");

    let mut lzma = vec![];
    field_bytes(4, b"xx", &mut lzma);
    let mut f = header_block(&[]);
    f.extend(frame("OSMData", &lzma));
    let e = error_of(&dir, "lzma.osm.pbf", &f);
    assert!(e.contains("blob 1") && e.contains("lzma"), "{e}");

    let mut zlib = vec![];
    field_varint(2, 100, &mut zlib);
    field_bytes(3, b"definitely not deflate", &mut zlib);
    let e = error_of(&dir, "zlib.osm.pbf", &frame("OSMData", &zlib));
    assert!(e.contains("blob 0") && e.contains("zlib"), "{e}");

    let e = error_of(
        &dir,
        "feature.osm.pbf",
        &header_block(&["OsmSchema-V0.6", "Fancy"]),
    );
    assert!(e.contains("Fancy"), "{e}");

    let e = error_of(&dir, "junk.osm.pbf", b"this is not a protobuf file at all");
    assert!(e.contains("is this a PBF file"), "{e}");

    let e = error_of(&dir, "empty.osm.pbf", b"");
    assert!(e.contains("no OSM blocks"), "{e}");

    // A string index past the table's end in an otherwise good file.
    let bad_index = {
        let mut node = vec![];
        field_varint(1, zz(1), &mut node);
        field_bytes(2, &packed(&[9]), &mut node);
        field_bytes(3, &packed(&[9]), &mut node);
        let mut group = vec![];
        field_bytes(1, &node, &mut group);
        let mut block = vec![];
        field_bytes(2, &group, &mut block);
        frame("OSMData", &raw_blob(&block))
    };
    let e = error_of(&dir, "index.osm.pbf", &bad_index);
    assert!(e.contains("string index 9"), "{e}");
}

/// A block of one plain node at `(lat, lon)` on a grid of `granularity` nanodegrees.
fn one_node_block(granularity: u64, lat: i64, lon: i64) -> Vec<u8> {
    let mut node = vec![];
    field_varint(1, zz(1), &mut node);
    field_varint(8, zz(lat), &mut node);
    field_varint(9, zz(lon), &mut node);
    let mut group = vec![];
    field_bytes(1, &node, &mut group);
    let mut block = vec![];
    field_bytes(1, &[], &mut block);
    field_bytes(2, &group, &mut block);
    field_varint(17, granularity, &mut block);
    block
}

#[test]
fn granularity_times_latitude_overflowing_i64_is_an_error_not_a_panic() {
    // i32::MAX * (i64::MAX / 1000) overflows i64: osmpbf's arithmetic would panic here.
    let block = one_node_block(i32::MAX as u64, i64::MAX / 1000, 0);
    let e = map::decode_pbf_block(&block, &TagInterest::All).unwrap_err();
    assert!(e.contains("off the globe"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let mut file = header_block(&["OsmSchema-V0.6"]);
    file.extend(frame("OSMData", &raw_blob(&block)));
    let e = error_of(&dir, "overflow.osm.pbf", &file);
    assert!(e.contains("blob 1") && e.contains("off the globe"), "{e}");
}

#[test]
fn a_node_off_the_globe_is_an_error() {
    // 100 degrees north at the default 100-nanodegree grid.
    let block = one_node_block(100, 1_000_000_000, 0);
    let e = map::decode_pbf_block(&block, &TagInterest::All).unwrap_err();
    assert!(e.contains("node 1") && e.contains("off the globe"), "{e}");
    let ok = map::decode_pbf_block(
        &one_node_block(100, 418_268_000, -714_025_000),
        &TagInterest::All,
    )
    .unwrap();
    assert_eq!(ok.node_count(), 1);
}

#[test]
fn a_blob_claiming_more_bytes_than_the_file_holds_is_truncated() {
    // A header claiming 30 MiB of data, followed by three bytes.
    let mut header = vec![];
    field_bytes(1, b"OSMData", &mut header);
    field_varint(3, 30 << 20, &mut header);
    let mut file = (header.len() as u32).to_be_bytes().to_vec();
    file.extend(header);
    file.extend(b"abc");
    let e = map::read_osm_bytes(&file, Path::new("claim.osm.pbf"), &TagInterest::All)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("claim.osm.pbf") && e.contains("truncated"),
        "{e}"
    );
}
