//! Photos the MAVLink way: the camera answers MAV_CMD_IMAGE_START_CAPTURE with
//! CAMERA_IMAGE_CAPTURED, whose `file_url` names the image. aerie reads `file://` URIs (the
//! image is on this machine: `aerie sitl`, or a companion computer's disk); anything else is
//! refused by name rather than guessed at (MAVLink FTP and HTTP are not implemented).

use crate::flying::vehicle::Image;
use std::path::{Path, PathBuf};

/// CAMERA_IMAGE_CAPTURED's `file_url` holds at most this many bytes.
pub const FILE_URL_MAX: usize = 205;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PhotoUriError {
    #[error("the photo's URI {0:?} is not a file:// URI (only files on this machine are read)")]
    NotAFile(String),
    #[error("the photo's URI {uri:?} is not a valid file:// URI: {why}")]
    Malformed { uri: String, why: String },
    #[error("the photo's path {path:?} is {len} bytes as a URI, over MAVLink's {FILE_URL_MAX}")]
    TooLong { path: PathBuf, len: usize },
    #[error("photo {path:?}: {why}")]
    Unreadable { path: PathBuf, why: String },
}

/// The `file://` URI of an absolute path, percent-encoding every byte outside RFC 3986's
/// unreserved set and `/`, and refusing one that would not fit CAMERA_IMAGE_CAPTURED.
pub fn file_uri(path: &Path) -> Result<String, PhotoUriError> {
    let bytes = path.as_os_str().as_encoded_bytes();
    let mut uri = String::from("file://");
    for &b in bytes {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            uri.push(char::from(b));
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    if !path.is_absolute() {
        return Err(PhotoUriError::Malformed {
            uri,
            why: "the path is not absolute".into(),
        });
    }
    if uri.len() > FILE_URL_MAX {
        return Err(PhotoUriError::TooLong {
            path: path.to_path_buf(),
            len: uri.len(),
        });
    }
    Ok(uri)
}

/// The local path a `file://` URI names (`file:///p` or `file://localhost/p`), decoded.
pub fn path_from_file_uri(uri: &str) -> Result<PathBuf, PhotoUriError> {
    let rest = uri
        .strip_prefix("file://")
        .ok_or_else(|| PhotoUriError::NotAFile(uri.to_string()))?;
    let rest = rest.strip_prefix("localhost").unwrap_or(rest);
    let malformed = |why: &str| PhotoUriError::Malformed {
        uri: uri.to_string(),
        why: why.to_string(),
    };
    if !rest.starts_with('/') {
        return Err(malformed("it names another host or no absolute path"));
    }
    let mut bytes = Vec::with_capacity(rest.len());
    let mut it = rest.bytes();
    while let Some(b) = it.next() {
        if b == b'%' {
            let hex: Vec<u8> = it.by_ref().take(2).collect();
            let byte = std::str::from_utf8(&hex)
                .ok()
                .filter(|h| h.len() == 2)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| malformed("a % is not followed by two hex digits"))?;
            bytes.push(byte);
        } else {
            bytes.push(b);
        }
    }
    let text = String::from_utf8(bytes).map_err(|_| malformed("the path is not UTF-8"))?;
    Ok(PathBuf::from(text))
}

/// Reads the image a CAMERA_IMAGE_CAPTURED names (PNG, or any format the `image` crate opens).
pub fn load_photo(uri: &str) -> Result<Image, PhotoUriError> {
    let path = path_from_file_uri(uri)?;
    let unreadable = |why: String| PhotoUriError::Unreadable {
        path: path.clone(),
        why,
    };
    let rgba = image::open(&path)
        .map_err(|e| unreadable(e.to_string()))?
        .to_rgba8();
    Ok(Image {
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_with_spaces_and_percent_signs_survives_the_round_trip() {
        let p = Path::new("/tmp/aerie sitl/100%/photo-0.png");
        let uri = file_uri(p).unwrap();
        assert_eq!(uri, "file:///tmp/aerie%20sitl/100%25/photo-0.png");
        assert_eq!(path_from_file_uri(&uri).unwrap(), p);
        assert_eq!(
            path_from_file_uri("file://localhost/tmp/a.png").unwrap(),
            Path::new("/tmp/a.png")
        );
    }

    #[test]
    fn uris_that_are_not_local_files_are_refused_by_name() {
        for (uri, why) in [
            ("http://10.0.0.2/photo.jpg", "not a file://"),
            ("/tmp/photo.png", "not a file://"),
            ("", "not a file://"),
            ("file://camera.local/photo.png", "another host"),
            ("file:///tmp/%zz.png", "two hex digits"),
        ] {
            let err = path_from_file_uri(uri).unwrap_err().to_string();
            assert!(err.contains(why), "{uri}: {err}");
        }
        let long = PathBuf::from(format!("/{}", "a".repeat(FILE_URL_MAX)));
        assert!(matches!(
            file_uri(&long),
            Err(PhotoUriError::TooLong { .. })
        ));
        assert!(file_uri(Path::new("relative.png")).is_err());
    }
}
