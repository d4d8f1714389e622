//! OSM XML (`.osm`, API 0.6) reading with quick-xml's streaming reader. A file that stops
//! before `</osm>` is reported as truncated rather than silently read in part.

use super::osm::{Member, MemberKind, OsmData, Relation, TagInterest, TaggedNode, Tags, Way};
use super::MapError;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::io::BufRead;
use std::path::Path;

/// The object whose children (`tag`, `nd`, `member`) are being read.
enum Open {
    None,
    Node {
        id: i64,
        lat_lon: [f64; 2],
        tags: Tags,
    },
    Way(Way),
    Relation(Relation),
}

struct Parsed {
    nodes: Vec<(i64, [f64; 2])>,
    tagged_nodes: Vec<TaggedNode>,
    ways: Vec<Way>,
    relations: Vec<Relation>,
}

fn attr(e: &BytesStart<'_>, key: &[u8]) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| format!("bad attribute: {err}"))?;
        if a.key.as_ref() == key {
            let v = a
                .unescape_value()
                .map_err(|err| format!("bad attribute value: {err}"))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn required<T: std::str::FromStr>(e: &BytesStart<'_>, key: &str) -> Result<T, String> {
    let element = String::from_utf8_lossy(e.name().as_ref()).into_owned();
    let raw = attr(e, key.as_bytes())?.ok_or_else(|| format!("<{element}> without `{key}`"))?;
    raw.parse()
        .map_err(|_| format!("<{element}> has {key}={raw:?}, not a number"))
}

fn close(open: Open, out: &mut Parsed, interest: &TagInterest) {
    let wanted = |tags: &Tags| interest.wants(tags.iter().map(|(k, v)| (k.as_str(), v.as_str())));
    match open {
        Open::None => {}
        Open::Node { id, lat_lon, tags } => {
            out.nodes.push((id, lat_lon));
            if !tags.is_empty() && wanted(&tags) {
                out.tagged_nodes.push(TaggedNode { id, lat_lon, tags });
            }
        }
        Open::Way(mut w) => {
            if !wanted(&w.tags) {
                w.tags = Vec::new();
            }
            out.ways.push(w)
        }
        Open::Relation(mut r) => {
            if !wanted(&r.tags) {
                r.tags = Vec::new();
            }
            out.relations.push(r)
        }
    }
}

/// Handles one start (or empty) element; `is_empty` says the element closes itself.
fn start(
    e: &BytesStart<'_>,
    open: &mut Open,
    out: &mut Parsed,
    interest: &TagInterest,
) -> Result<(), String> {
    match e.name().as_ref() {
        b"node" => {
            close(std::mem::replace(open, Open::None), out, interest);
            *open = Open::Node {
                id: required(e, "id")?,
                lat_lon: [required(e, "lat")?, required(e, "lon")?],
                tags: Vec::new(),
            };
        }
        b"way" => {
            close(std::mem::replace(open, Open::None), out, interest);
            *open = Open::Way(Way {
                id: required(e, "id")?,
                refs: Vec::new(),
                tags: Vec::new(),
            });
        }
        b"relation" => {
            close(std::mem::replace(open, Open::None), out, interest);
            *open = Open::Relation(Relation {
                id: required(e, "id")?,
                members: Vec::new(),
                tags: Vec::new(),
            });
        }
        b"tag" => {
            let k = attr(e, b"k")?.ok_or("<tag> without `k`")?;
            let v = attr(e, b"v")?.ok_or("<tag> without `v`")?;
            match open {
                Open::Node { tags, .. } => tags.push((k, v)),
                Open::Way(w) => w.tags.push((k, v)),
                Open::Relation(r) => r.tags.push((k, v)),
                Open::None => {} // changeset tags and the like
            }
        }
        b"nd" => {
            if let Open::Way(w) = open {
                w.refs.push(required(e, "ref")?);
            }
        }
        b"member" => {
            if let Open::Relation(r) = open {
                let kind = match attr(e, b"type")?.as_deref() {
                    Some("node") => MemberKind::Node,
                    Some("way") => MemberKind::Way,
                    Some("relation") => MemberKind::Relation,
                    other => return Err(format!("<member> has type {other:?}")),
                };
                r.members.push(Member {
                    kind,
                    id: required(e, "ref")?,
                    role: attr(e, b"role")?.unwrap_or_default(),
                });
            }
        }
        _ => {}
    }
    Ok(())
}

/// Reads a whole OSM XML file.
pub fn read_xml(path: &Path, interest: &TagInterest) -> Result<OsmData, MapError> {
    let reader = Reader::from_file(path).map_err(|e| match e {
        quick_xml::Error::Io(io) => MapError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(io.kind(), io.to_string()),
        },
        other => MapError::Malformed {
            path: path.to_path_buf(),
            what: other.to_string(),
        },
    })?;
    // A syntax error at the very end of the file means the file was cut short.
    let file_len = std::fs::metadata(path).map_or(u64::MAX, |m| m.len());
    parse_xml(reader, file_len, path, interest)
}

/// Reads OSM XML held in memory; `origin` names it in errors.
pub fn read_xml_bytes(
    bytes: &[u8],
    origin: &Path,
    interest: &TagInterest,
) -> Result<OsmData, MapError> {
    parse_xml(
        Reader::from_reader(bytes),
        bytes.len() as u64,
        origin,
        interest,
    )
}

fn parse_xml<R: BufRead>(
    mut reader: Reader<R>,
    file_len: u64,
    path: &Path,
    interest: &TagInterest,
) -> Result<OsmData, MapError> {
    let mut out = Parsed {
        nodes: Vec::new(),
        tagged_nodes: Vec::new(),
        ways: Vec::new(),
        relations: Vec::new(),
    };
    let mut open = Open::None;
    let mut seen_root = false;
    let mut closed_root = false;
    let mut buf = Vec::new();
    loop {
        let pos = reader.buffer_position();
        let fail = |what: String| MapError::Malformed {
            path: path.to_path_buf(),
            what: format!("{what} (near byte {pos})"),
        };
        match reader.read_event_into(&mut buf) {
            Ok(Event::Start(e)) => {
                if e.name().as_ref() == b"osm" {
                    seen_root = true;
                }
                start(&e, &mut open, &mut out, interest).map_err(fail)?;
            }
            Ok(Event::Empty(e)) => {
                start(&e, &mut open, &mut out, interest).map_err(fail)?;
                if matches!(e.name().as_ref(), b"node" | b"way" | b"relation") {
                    close(std::mem::replace(&mut open, Open::None), &mut out, interest);
                }
            }
            Ok(Event::End(e)) => match e.name().as_ref() {
                b"node" | b"way" | b"relation" => {
                    close(std::mem::replace(&mut open, Open::None), &mut out, interest)
                }
                b"osm" => closed_root = true,
                _ => {}
            },
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) if reader.buffer_position() >= file_len => {
                return Err(fail(format!("the file is truncated: {e}")))
            }
            Err(e) => return Err(fail(e.to_string())),
        }
        buf.clear();
    }
    if !seen_root {
        return Err(MapError::Malformed {
            path: path.to_path_buf(),
            what: "no <osm> element: not an OSM XML file".into(),
        });
    }
    if !closed_root {
        return Err(MapError::Malformed {
            path: path.to_path_buf(),
            what: "ends before </osm>: the file is truncated".into(),
        });
    }
    Ok(OsmData::new(
        out.nodes,
        out.tagged_nodes,
        out.ways,
        out.relations,
    ))
}
