//! Cache files: a serde value as postcard bytes behind a fixed header that says what the file
//! is and catches a damaged, truncated or foreign one before anything is decoded.
//!
//! Layout (header little-endian): magic (8 bytes, one per kind of file), format version
//! (u32), payload length (u64), CRC-32 of the payload (u32), then the payload. A reader that
//! gets a [`FormatError`] treats the file as absent and rebuilds it; writers go through
//! [`crate::io::Outputs`], whose uniquely named temporaries and atomic rename let two
//! processes write one cache file at once without either seeing half of the other's.

use serde::{de::DeserializeOwned, Serialize};

const HEADER_BYTES: usize = 8 + 4 + 8 + 4;

/// What one kind of cache file starts with. Bump `version` whenever the payload's type
/// changes shape: an older file then fails with [`FormatError::OtherVersion`] and is rebuilt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FileFormat {
    pub magic: [u8; 8],
    pub version: u32,
}

/// Why bytes are not a file of a [`FileFormat`].
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum FormatError {
    #[error("it is not a {expected} file (it starts with {found:?})")]
    NotThisKind { expected: String, found: Vec<u8> },
    #[error("it was written in format version {found}; this build reads version {expected}")]
    OtherVersion { found: u32, expected: u32 },
    #[error("it is truncated ({found} bytes where its header promises {expected})")]
    Truncated { found: u64, expected: u64 },
    #[error("it has {0} bytes past the end its header gives")]
    TrailingBytes(u64),
    #[error("its checksum does not match (a damaged file)")]
    Checksum,
    #[error("its payload does not decode: {0}")]
    Payload(String),
}

impl FileFormat {
    /// The file's bytes: header, then `value` as postcard.
    pub fn encode<T: Serialize + ?Sized>(&self, value: &T) -> Vec<u8> {
        let payload = postcard::to_stdvec(value)
            .expect("postcard serialises every value of a derived Serialize into a Vec");
        let mut bytes = Vec::with_capacity(HEADER_BYTES + payload.len());
        bytes.extend_from_slice(&self.magic);
        bytes.extend_from_slice(&self.version.to_le_bytes());
        bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        bytes
    }

    /// The value in a file's bytes, once the header, the length and the checksum agree.
    pub fn decode<T: DeserializeOwned>(&self, bytes: &[u8]) -> Result<T, FormatError> {
        let truncated = || FormatError::Truncated {
            found: bytes.len() as u64,
            expected: HEADER_BYTES as u64,
        };
        let magic = bytes.get(..8).ok_or_else(truncated)?;
        if magic != self.magic {
            return Err(FormatError::NotThisKind {
                expected: String::from_utf8_lossy(&self.magic).into_owned(),
                found: magic.to_vec(),
            });
        }
        let header = bytes.get(..HEADER_BYTES).ok_or_else(truncated)?;
        let u32_at =
            |at: usize| u32::from_le_bytes(header[at..at + 4].try_into().expect("4 bytes"));
        let version = u32_at(8);
        if version != self.version {
            return Err(FormatError::OtherVersion {
                found: version,
                expected: self.version,
            });
        }
        let length = u64::from_le_bytes(header[12..20].try_into().expect("8 bytes"));
        let checksum = u32_at(20);
        let payload = &bytes[HEADER_BYTES..];
        let found = payload.len() as u64;
        if found < length {
            return Err(FormatError::Truncated {
                found: bytes.len() as u64,
                expected: HEADER_BYTES as u64 + length,
            });
        }
        if found > length {
            return Err(FormatError::TrailingBytes(found - length));
        }
        if crc32fast::hash(payload) != checksum {
            return Err(FormatError::Checksum);
        }
        let (value, rest) = postcard::take_from_bytes::<T>(payload)
            .map_err(|e| FormatError::Payload(e.to_string()))?;
        if !rest.is_empty() {
            return Err(FormatError::Payload(format!(
                "{} bytes left over after the value",
                rest.len()
            )));
        }
        Ok(value)
    }
}

#[cfg(test)]
#[path = "cache_file_tests.rs"]
mod tests;
