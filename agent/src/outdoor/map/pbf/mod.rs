//! `.osm.pbf` reading. The file is a sequence of frames (a length, a `BlobHeader`, a `Blob`
//! of zlib-compressed protobuf); workers on every core each take the next frame, inflate it
//! and decode it in place, and the blocks are merged in file order so the result never
//! depends on scheduling.
//!
//! Why not `osmpbf`'s decoder: it parses each block into owned protobuf messages (a `Vec`
//! per way, per tag list, per string) before anything can be skipped, which was half of the
//! ingest time. This reader borrows from the inflated buffer and copies out only what the
//! map keeps; `osmpbf` stays as the oracle its tests compare against.

mod block;
mod wire;

use super::osm::{OsmData, TagInterest};
use super::MapError;
use block::Chunk;
use flate2::{Decompress, FlushDecompress, Status};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;
use std::sync::Mutex;
use wire::{Fields, WireError};

/// The format's limits (OSM wiki, "PBF Format"): a header under 64 KiB, a blob under 32 MiB.
const MAX_HEADER_BYTES: usize = 64 * 1024;
const MAX_BLOB_BYTES: usize = 32 * 1024 * 1024;

/// Features a file may require that this reader understands.
const SUPPORTED_FEATURES: &[&str] = &["OsmSchema-V0.6", "DenseNodes", "HistoricalInformation"];

/// Frames in file order, each read into a caller's buffer.
struct Frames<R> {
    reader: R,
    index: usize,
    done: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Header,
    Data,
}

impl<R: Read> Frames<R> {
    /// Reads the next frame's blob into `blob`; `None` at a clean end of file.
    fn next_into(&mut self, blob: &mut Vec<u8>) -> Result<Option<(usize, Kind)>, BlobError> {
        self.next_frame(blob).map_err(|message| BlobError {
            index: self.index,
            message,
        })
    }

    fn next_frame(&mut self, blob: &mut Vec<u8>) -> Result<Option<(usize, Kind)>, String> {
        if self.done {
            return Ok(None);
        }
        let index = self.index;
        let mut len = [0u8; 4];
        match read_full(&mut self.reader, &mut len) {
            Ok(0) => {
                self.done = true;
                return Ok(None);
            }
            Ok(4) => {}
            Ok(_) => return Err(format!("the file ends inside the length of blob {index}")),
            Err(e) => return Err(format!("reading blob {index}: {e}")),
        }
        let header_len = u32::from_be_bytes(len) as usize;
        if header_len > MAX_HEADER_BYTES {
            return Err(format!(
                "blob {index} claims a {header_len}-byte header, over the format's \
                 {MAX_HEADER_BYTES} (is this a PBF file?)"
            ));
        }
        let mut header = vec![0u8; header_len];
        self.read_exact(&mut header, index, "header")?;
        let (kind, size) = blob_header(&header).map_err(|e| format!("blob {index}: {e}"))?;
        if size > MAX_BLOB_BYTES {
            return Err(format!(
                "blob {index} claims {size} bytes, over the format's {MAX_BLOB_BYTES}"
            ));
        }
        // Read what is there rather than allocating the claimed size up front: a header may
        // claim 32 MiB in a file of a few bytes.
        blob.clear();
        let got = (&mut self.reader)
            .take(size as u64)
            .read_to_end(blob)
            .map_err(|e| format!("reading blob {index}: {e}"))?;
        if got != size {
            return Err(format!(
                "truncated: the file ends {got} bytes into the {size}-byte data of blob {index}"
            ));
        }
        self.index += 1;
        Ok(Some((index, kind)))
    }

    fn read_exact(&mut self, buf: &mut [u8], index: usize, part: &str) -> Result<(), String> {
        match read_full(&mut self.reader, buf) {
            Ok(n) if n == buf.len() => Ok(()),
            Ok(n) => Err(format!(
                "truncated: the file ends {n} bytes into the {}-byte {part} of blob {index}",
                buf.len()
            )),
            Err(e) => Err(format!("reading blob {index}: {e}")),
        }
    }
}

/// Reads until `buf` is full or the file ends; returns how much was read.
fn read_full(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut got = 0;
    while got < buf.len() {
        match r.read(&mut buf[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(got)
}

/// A `BlobHeader`'s type and data size.
fn blob_header(data: &[u8]) -> Result<(Kind, usize), WireError> {
    let (mut kind, mut size) = (None, None);
    for field in Fields::new(data) {
        match field? {
            (1, v) => kind = Some(v.bytes("blob type")?),
            (3, v) => size = Some(v.varint("blob size")? as usize),
            _ => {}
        }
    }
    let kind = match kind {
        Some(b"OSMHeader") => Kind::Header,
        Some(b"OSMData") => Kind::Data,
        Some(other) => {
            return Err(WireError(format!(
                "unknown blob type {:?}",
                String::from_utf8_lossy(other)
            )))
        }
        None => return Err(WireError("the blob header has no type".into())),
    };
    Ok((
        kind,
        size.ok_or_else(|| WireError("the blob header has no size".into()))?,
    ))
}

/// Inflates a `Blob` into `out` (or borrows it, when stored raw).
fn blob_payload<'a>(
    blob: &'a [u8],
    inflater: &mut Decompress,
    out: &'a mut Vec<u8>,
) -> Result<&'a [u8], WireError> {
    let (mut raw, mut raw_size, mut zlib) = (None, None, None);
    for field in Fields::new(blob) {
        match field? {
            (1, v) => raw = Some(v.bytes("raw data")?),
            (2, v) => raw_size = Some(v.varint("raw size")? as usize),
            (3, v) => zlib = Some(v.bytes("zlib data")?),
            (n @ 4..=7, _) => {
                let name = ["lzma", "bzip2", "lz4", "zstd"][n as usize - 4];
                return Err(WireError(format!(
                    "it is {name}-compressed; only zlib and uncompressed blobs are supported \
                     (recompress with `osmium cat -o out.osm.pbf`)"
                )));
            }
            _ => {}
        }
    }
    if let Some(raw) = raw {
        return Ok(raw);
    }
    let zlib = zlib.ok_or_else(|| WireError("the blob holds no data".into()))?;
    let size = raw_size.ok_or_else(|| WireError("a compressed blob without its size".into()))?;
    if size > MAX_BLOB_BYTES {
        return Err(WireError(format!(
            "it inflates to {size} bytes, over {MAX_BLOB_BYTES}"
        )));
    }
    out.clear();
    out.reserve(size);
    inflater.reset(true);
    let status = inflater
        .decompress_vec(zlib, out, FlushDecompress::Finish)
        .map_err(|e| WireError(format!("bad zlib data: {e}")))?;
    if status != Status::StreamEnd || out.len() != size {
        return Err(WireError(format!(
            "zlib data inflates to {} bytes, not the {size} its header says",
            out.len()
        )));
    }
    Ok(out)
}

/// Checks an `OSMHeader` block's required features.
fn check_header(data: &[u8]) -> Result<(), WireError> {
    for field in Fields::new(data) {
        if let (4, v) = field? {
            let feature = String::from_utf8_lossy(v.bytes("required feature")?);
            if !SUPPORTED_FEATURES.contains(&feature.as_ref()) {
                return Err(WireError(format!(
                    "the file requires feature {feature:?}, which this reader does not support"
                )));
            }
        }
    }
    Ok(())
}

/// What went wrong, and in which blob, so that the first error in file order is reported
/// whichever worker met it.
#[derive(Debug)]
struct BlobError {
    index: usize,
    message: String,
}

impl BlobError {
    fn unplaced(message: &str) -> Self {
        BlobError {
            index: usize::MAX,
            message: message.into(),
        }
    }
}

/// One worker's reusable buffers.
struct Worker {
    blob: Vec<u8>,
    inflated: Vec<u8>,
    inflater: Decompress,
}

impl Worker {
    fn run<R: Read>(
        &mut self,
        frames: &Mutex<Frames<R>>,
        interest: &TagInterest,
    ) -> Result<Vec<(usize, Chunk)>, BlobError> {
        let mut done = Vec::new();
        loop {
            // The lock covers only reading the frame's bytes, not inflating or decoding them.
            let next = frames
                .lock()
                .map_err(|_| BlobError::unplaced("reader poisoned"))?
                .next_into(&mut self.blob)?;
            let Some((index, kind)) = next else {
                return Ok(done);
            };
            let at = |e: WireError| BlobError {
                index,
                message: format!("blob {index}: {e}"),
            };
            let payload =
                blob_payload(&self.blob, &mut self.inflater, &mut self.inflated).map_err(at)?;
            let mut chunk = Chunk::default();
            match kind {
                Kind::Header => check_header(payload).map_err(at)?,
                Kind::Data => block::decode(payload, interest, &mut chunk).map_err(at)?,
            }
            done.push((index, chunk));
        }
    }
}

/// Reads a whole `.osm.pbf` file.
pub fn read_pbf(path: &Path, interest: &TagInterest) -> Result<OsmData, MapError> {
    let file = File::open(path).map_err(|source| MapError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get().min(8));
    read_frames(BufReader::with_capacity(1 << 16, file), workers, interest).map_err(|what| {
        MapError::Malformed {
            path: path.to_path_buf(),
            what,
        }
    })
}

/// Reads `.osm.pbf` bytes held in memory on the calling thread; `origin` names them in errors.
pub fn read_pbf_bytes(
    bytes: &[u8],
    origin: &Path,
    interest: &TagInterest,
) -> Result<OsmData, MapError> {
    read_frames(bytes, 1, interest).map_err(|what| MapError::Malformed {
        path: origin.to_path_buf(),
        what,
    })
}

/// Decodes one uncompressed `PrimitiveBlock`, for checking the block decoder on its own.
pub fn decode_block(data: &[u8], interest: &TagInterest) -> Result<OsmData, String> {
    let mut c = Chunk::default();
    block::decode(data, interest, &mut c).map_err(|e| e.to_string())?;
    Ok(OsmData::from_columns(
        c.node_ids,
        c.node_lat_lon,
        c.tagged_nodes,
        c.ways,
        c.relations,
    ))
}

/// Frames decoded by `workers` threads (the caller's own when one), merged in file order.
fn read_frames<R: Read + Send>(
    reader: R,
    workers: usize,
    interest: &TagInterest,
) -> Result<OsmData, String> {
    let frames = Mutex::new(Frames {
        reader,
        index: 0,
        done: false,
    });
    let worker = || {
        Worker {
            blob: Vec::new(),
            inflated: Vec::new(),
            inflater: Decompress::new(true),
        }
        .run(&frames, interest)
    };
    let results: Vec<Result<Vec<(usize, Chunk)>, BlobError>> = if workers <= 1 {
        vec![worker()]
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..workers).map(|_| s.spawn(worker)).collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(BlobError::unplaced("a decoder thread panicked")))
                })
                .collect()
        })
    };
    let mut chunks = Vec::new();
    let mut first_error: Option<BlobError> = None;
    for r in results {
        match r {
            Ok(c) => chunks.extend(c),
            Err(e) if first_error.as_ref().is_none_or(|f| e.index < f.index) => {
                first_error = Some(e)
            }
            Err(_) => {}
        }
    }
    if let Some(e) = first_error {
        return Err(e.message);
    }
    if chunks.is_empty() {
        return Err("no OSM blocks (empty file?)".into());
    }
    chunks.sort_by_key(|c| c.0);
    let total = |f: fn(&Chunk) -> usize| chunks.iter().map(|(_, c)| f(c)).sum::<usize>();
    let mut all = Chunk {
        node_ids: Vec::with_capacity(total(|c| c.node_ids.len())),
        node_lat_lon: Vec::with_capacity(total(|c| c.node_ids.len())),
        tagged_nodes: Vec::with_capacity(total(|c| c.tagged_nodes.len())),
        ways: Vec::with_capacity(total(|c| c.ways.len())),
        relations: Vec::with_capacity(total(|c| c.relations.len())),
    };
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
