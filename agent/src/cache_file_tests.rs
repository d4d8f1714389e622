use super::*;
use crate::io::Outputs;
use serde::Deserialize;

const FORMAT: FileFormat = FileFormat {
    magic: *b"AERIETST",
    version: 3,
};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Sample {
    name: String,
    vectors: Vec<[f32; 3]>,
    ids: Vec<u64>,
}

fn sample(n: usize) -> Sample {
    Sample {
        name: format!("sample {n}"),
        vectors: (0..n).map(|i| [i as f32, -0.5, f32::MAX]).collect(),
        ids: (0..n as u64).map(|i| i * 1_000_003).collect(),
    }
}

#[test]
fn a_value_round_trips() {
    let value = sample(100);
    let bytes = FORMAT.encode(&value);
    assert_eq!(&bytes[..8], b"AERIETST");
    assert_eq!(FORMAT.decode::<Sample>(&bytes), Ok(value));
}

#[test]
fn every_truncation_is_detected() {
    let bytes = FORMAT.encode(&sample(20));
    for len in 0..bytes.len() {
        let err = FORMAT.decode::<Sample>(&bytes[..len]).unwrap_err();
        assert!(
            matches!(
                err,
                FormatError::Truncated { .. } | FormatError::NotThisKind { .. }
            ),
            "{len} bytes: {err}"
        );
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(
        FORMAT.decode::<Sample>(&longer),
        Err(FormatError::TrailingBytes(1))
    );
}

#[test]
fn a_flipped_bit_anywhere_is_detected() {
    let bytes = FORMAT.encode(&sample(20));
    for at in 0..bytes.len() {
        let mut damaged = bytes.clone();
        damaged[at] ^= 0x10;
        assert!(FORMAT.decode::<Sample>(&damaged).is_err(), "byte {at}");
    }
    let mut payload_damage = bytes.clone();
    *payload_damage.last_mut().unwrap() ^= 1;
    assert_eq!(
        FORMAT.decode::<Sample>(&payload_damage),
        Err(FormatError::Checksum)
    );
}

#[test]
fn another_kind_or_version_is_refused_by_name() {
    let bytes = FORMAT.encode(&sample(2));
    let other_kind = FileFormat {
        magic: *b"AERIEXXX",
        ..FORMAT
    };
    let err = other_kind.decode::<Sample>(&bytes).unwrap_err();
    assert!(err.to_string().contains("not a AERIEXXX file"), "{err}");
    let newer = FileFormat {
        version: 4,
        ..FORMAT
    };
    assert_eq!(
        newer.decode::<Sample>(&bytes),
        Err(FormatError::OtherVersion {
            found: 3,
            expected: 4
        })
    );
}

#[test]
fn two_threads_writing_one_cache_file_both_succeed_and_it_loads() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("one-key.bin");
    let values = [sample(5000), sample(7000)];
    std::thread::scope(|s| {
        for value in &values {
            let path = &path;
            s.spawn(move || {
                for _ in 0..20 {
                    Outputs::default()
                        .write(path, &FORMAT.encode(value))
                        .unwrap();
                }
            });
        }
    });
    let loaded = FORMAT
        .decode::<Sample>(&std::fs::read(&path).unwrap())
        .unwrap();
    assert!(values.contains(&loaded));
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(left.len(), 1, "no temporary file is left behind");
}
