//! The protobuf wire format, read in place: fields of a message as borrowed slices, and packed
//! repeated varints as iterators. Only what the OSM PBF schema uses (varint, length-delimited,
//! and skipping the fixed-width types); nothing is copied or allocated.

use std::fmt;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WireError(pub String);

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

fn truncated(what: &str) -> WireError {
    WireError(format!("truncated {what}"))
}

/// One field's value as it lies on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Value<'a> {
    Varint(u64),
    Bytes(&'a [u8]),
    /// A fixed-width value (wire types 1 and 5), which no field we read uses.
    Fixed,
}

impl<'a> Value<'a> {
    /// The field as a length-delimited payload (a string, bytes, a message or a packed list).
    pub fn bytes(self, field: &str) -> Result<&'a [u8], WireError> {
        match self {
            Value::Bytes(b) => Ok(b),
            _ => Err(WireError(format!("{field} is not length-delimited"))),
        }
    }

    pub fn varint(self, field: &str) -> Result<u64, WireError> {
        match self {
            Value::Varint(v) => Ok(v),
            _ => Err(WireError(format!("{field} is not a varint"))),
        }
    }
}

/// Decodes a varint at the start of `buf`, returning it and its length.
#[inline]
fn varint(buf: &[u8]) -> Option<(u64, usize)> {
    // Most varints in OSM data are one or two bytes; the loop handles the rest.
    let &b0 = buf.first()?;
    if b0 < 0x80 {
        return Some((b0 as u64, 1));
    }
    let mut value = (b0 & 0x7f) as u64;
    for (i, &b) in buf.iter().enumerate().skip(1).take(9) {
        value |= ((b & 0x7f) as u64) << (7 * i);
        if b < 0x80 {
            return Some((value, i + 1));
        }
    }
    None
}

#[inline]
pub fn zigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// The fields of one message, in wire order.
pub struct Fields<'a> {
    buf: &'a [u8],
}

impl<'a> Fields<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Fields { buf }
    }
}

impl<'a> Iterator for Fields<'a> {
    type Item = Result<(u32, Value<'a>), WireError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.buf.is_empty() {
            return None;
        }
        Some(self.field())
    }
}

impl<'a> Fields<'a> {
    fn field(&mut self) -> Result<(u32, Value<'a>), WireError> {
        let (key, n) = varint(self.buf).ok_or_else(|| truncated("field key"))?;
        self.buf = &self.buf[n..];
        let number = (key >> 3) as u32;
        let skip = |buf: &mut &'a [u8], len: usize| -> Result<&'a [u8], WireError> {
            if buf.len() < len {
                return Err(truncated(&format!("field {number}")));
            }
            let (head, rest) = buf.split_at(len);
            *buf = rest;
            Ok(head)
        };
        let value = match key & 7 {
            0 => {
                let (v, n) = varint(self.buf).ok_or_else(|| truncated("varint"))?;
                self.buf = &self.buf[n..];
                Value::Varint(v)
            }
            1 => {
                skip(&mut self.buf, 8)?;
                Value::Fixed
            }
            2 => {
                let (len, n) = varint(self.buf).ok_or_else(|| truncated("length"))?;
                self.buf = &self.buf[n..];
                Value::Bytes(skip(&mut self.buf, len as usize)?)
            }
            5 => {
                skip(&mut self.buf, 4)?;
                Value::Fixed
            }
            t => {
                return Err(WireError(format!(
                    "field {number} has wire type {t}, which protobuf does not define"
                )))
            }
        };
        Ok((number, value))
    }
}

/// Packed repeated varints. A field written unpacked (one varint per field) is accepted too,
/// as protobuf parsers must: see [`Repeated`].
#[derive(Clone)]
pub struct Packed<'a> {
    buf: &'a [u8],
}

impl<'a> Packed<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Packed { buf }
    }

    /// How many varints remain (counts terminating bytes; no decoding).
    pub fn count(&self) -> usize {
        self.buf.iter().filter(|&&b| b < 0x80).count()
    }

    /// The next varint; `Err` on a cut-off one, `Ok(None)` at the end.
    #[inline]
    pub fn next_varint(&mut self) -> Result<Option<u64>, WireError> {
        if self.buf.is_empty() {
            return Ok(None);
        }
        let (v, n) = varint(self.buf).ok_or_else(|| truncated("packed varint"))?;
        self.buf = &self.buf[n..];
        Ok(Some(v))
    }
}

/// A repeated varint field gathered from a message: packed payloads and single varints in
/// wire order, decoded on the way out. The common case (one packed payload) allocates nothing.
#[derive(Default)]
pub struct Repeated<'a> {
    first: Option<&'a [u8]>,
    /// Further packed payloads, then unpacked values: rare (no writer we know emits them).
    more: Vec<&'a [u8]>,
    single: Vec<u64>,
}

impl<'a> Repeated<'a> {
    pub fn push(&mut self, v: Value<'a>, field: &str) -> Result<(), WireError> {
        match v {
            Value::Bytes(b) if self.first.is_none() => self.first = Some(b),
            Value::Bytes(b) => self.more.push(b),
            Value::Varint(x) => self.single.push(x),
            Value::Fixed => return Err(WireError(format!("{field} is fixed-width"))),
        }
        Ok(())
    }

    /// The values as one packed list where they came as one, else decoded in wire order
    /// (packed payloads first: a writer mixing both forms is not one we know of).
    pub fn into_values(self) -> Result<Values<'a>, WireError> {
        match (self.first, self.more.is_empty() && self.single.is_empty()) {
            (None, _) => Ok(Values::Owned(self.single.into_iter())),
            (Some(only), true) => Ok(Values::Packed(Packed::new(only))),
            (Some(first), false) => {
                let mut all = Vec::new();
                for b in std::iter::once(first).chain(self.more) {
                    let mut p = Packed::new(b);
                    while let Some(v) = p.next_varint()? {
                        all.push(v);
                    }
                }
                all.extend(self.single);
                Ok(Values::Owned(all.into_iter()))
            }
        }
    }
}

pub enum Values<'a> {
    Packed(Packed<'a>),
    Owned(std::vec::IntoIter<u64>),
}

impl Values<'_> {
    #[inline]
    pub fn next_value(&mut self) -> Result<Option<u64>, WireError> {
        match self {
            Values::Packed(p) => p.next_varint(),
            Values::Owned(it) => Ok(it.next()),
        }
    }

    pub fn len_hint(&self) -> usize {
        match self {
            Values::Packed(p) => p.count(),
            Values::Owned(it) => it.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn encode(mut v: u64, out: &mut Vec<u8>) {
        while v >= 0x80 {
            out.push((v as u8) | 0x80);
            v >>= 7;
        }
        out.push(v as u8);
    }

    #[test]
    fn varints_round_trip_at_every_length() {
        for v in [0, 1, 127, 128, 300, 1 << 35, u64::MAX] {
            let mut buf = Vec::new();
            encode(v, &mut buf);
            assert_eq!(varint(&buf), Some((v, buf.len())), "{v}");
            assert_eq!(varint(&buf[..buf.len() - 1]), None, "{v} cut");
        }
    }

    #[test]
    fn zigzag_matches_protobuf() {
        assert_eq!(zigzag(0), 0);
        assert_eq!(zigzag(1), -1);
        assert_eq!(zigzag(2), 1);
        assert_eq!(zigzag(3), -2);
        assert_eq!(zigzag(u64::MAX), i64::MIN);
    }

    #[test]
    fn fields_and_a_cut_message() {
        // field 1 varint 150, field 2 bytes "hi", field 3 fixed32.
        let msg = [0x08, 0x96, 0x01, 0x12, 0x02, b'h', b'i', 0x1d, 1, 2, 3, 4];
        let got: Vec<_> = Fields::new(&msg).collect::<Result<_, _>>().unwrap();
        assert_eq!(
            got,
            vec![
                (1, Value::Varint(150)),
                (2, Value::Bytes(b"hi")),
                (3, Value::Fixed)
            ]
        );
        let err = Fields::new(&msg[..5]).nth(1).unwrap().unwrap_err();
        assert!(err.0.contains("field 2"), "{err}");
    }

    #[test]
    fn repeated_accepts_packed_and_unpacked() {
        let mut r = Repeated::default();
        r.push(Value::Bytes(&[1, 2]), "x").unwrap();
        r.push(Value::Varint(3), "x").unwrap();
        let mut v = r.into_values().unwrap();
        let mut got = Vec::new();
        while let Some(x) = v.next_value().unwrap() {
            got.push(x);
        }
        assert_eq!(got, vec![1, 2, 3]);
    }
}
