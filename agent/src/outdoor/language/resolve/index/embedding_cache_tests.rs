use super::*;

fn encoder_id() -> EncoderId {
    EncoderId {
        version: ENCODER_VERSION,
        weights_sha256: crate::outdoor::language::encoder::pinned::WEIGHTS_SHA256.to_string(),
    }
}

fn embeddings(texts: &[&str], fill: f32) -> Embeddings {
    Embeddings {
        encoder: encoder_id(),
        texts: texts.iter().map(|t| t.to_string()).collect(),
        vectors: texts.iter().map(|_| vec![fill; EMBEDDING_DIM]).collect(),
    }
}

#[test]
fn the_key_names_the_encoder_version_the_weights_and_the_texts() {
    let dir = Path::new("/cache");
    let texts = vec!["cafe".to_string(), "library".to_string()];
    let id = encoder_id();
    let path = file_in(dir, &id, &texts);
    let newer = EncoderId {
        version: id.version + 1,
        ..id.clone()
    };
    let other_weights = EncoderId {
        weights_sha256: "0".repeat(64),
        ..id.clone()
    };
    assert_ne!(path, file_in(dir, &newer, &texts));
    assert_ne!(path, file_in(dir, &other_weights, &texts));
    assert_ne!(path, file_in(dir, &id, &texts[..1]));
    // Texts are ended, not joined: ("ab", "c") is not ("a", "bc").
    let split = |a: &str, b: &str| file_in(dir, &id, &[a.to_string(), b.to_string()]);
    assert_ne!(split("ab", "c"), split("a", "bc"));
    assert_eq!(path, file_in(dir, &id, &texts), "the key is stable");
}

#[test]
fn a_stored_file_loads_only_for_its_own_encoder_and_texts() {
    let dir = tempfile::tempdir().unwrap();
    let stored = embeddings(&["cafe", "library"], 0.25);
    let path = file_in(dir.path(), &stored.encoder, &stored.texts);
    store(&path, &stored).unwrap();
    let id = encoder_id();
    assert_eq!(
        load(&path, &id, &stored.texts),
        Some(stored.vectors.clone())
    );
    let newer = EncoderId {
        version: id.version + 1,
        ..id.clone()
    };
    assert_eq!(load(&path, &newer, &stored.texts), None);
    assert_eq!(load(&path, &id, &stored.texts[..1]), None);
}

#[test]
fn a_truncated_or_damaged_file_is_not_loaded() {
    let dir = tempfile::tempdir().unwrap();
    let stored = embeddings(&["cafe"], 0.5);
    let path = dir.path().join("x.emb");
    store(&path, &stored).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
    assert_eq!(load(&path, &stored.encoder, &stored.texts), None);
    let mut damaged = bytes.clone();
    damaged[bytes.len() - 5] ^= 0x40;
    std::fs::write(&path, &damaged).unwrap();
    assert_eq!(load(&path, &stored.encoder, &stored.texts), None);
    // The old format (bare little-endian floats) is not read either.
    std::fs::write(&path, vec![0u8; EMBEDDING_DIM * 4]).unwrap();
    assert_eq!(load(&path, &stored.encoder, &stored.texts), None);
}

#[test]
fn two_threads_writing_one_key_both_succeed_and_it_loads() {
    let dir = tempfile::tempdir().unwrap();
    let stored = embeddings(&["cafe", "library", "museum"], 0.125);
    let path = file_in(&dir.path().join("new"), &stored.encoder, &stored.texts);
    std::thread::scope(|s| {
        let writers: Vec<_> = (0..2)
            .map(|_| {
                s.spawn(|| {
                    for _ in 0..25 {
                        store(&path, &stored)?;
                    }
                    Ok::<_, OutputError>(())
                })
            })
            .collect();
        for w in writers {
            w.join().unwrap().unwrap();
        }
    });
    assert_eq!(
        load(&path, &stored.encoder, &stored.texts),
        Some(stored.vectors.clone())
    );
    let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "no temporary file left: {names:?}");
}
