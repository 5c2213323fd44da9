//! A small decoder of the OMG CDR encoding (XCDR1, plain), as ROS 2's
//! default middleware writes messages: a 4-byte encapsulation header
//! (`00 01` little-endian or `00 00` big-endian, then two option bytes),
//! then the fields in order, each primitive aligned to its own size
//! relative to the end of the header. Strings are a `u32` length that
//! counts the terminating NUL, then the bytes; sequences a `u32` count,
//! then the elements.
//!
//! [`CdrWriter`] writes the same encoding, little-endian, as ROS 2's
//! default middleware does on the machines this runs on.
//!
//! Every failure names the byte offset where it happened, counted from the
//! start of the message (the encapsulation header is bytes 0–3), and what
//! was being read. Lengths are checked against the bytes that remain before
//! anything is allocated.

/// The size of the encapsulation header in front of every message.
pub const ENCAPSULATION_LEN: usize = 4;

/// Why a CDR message could not be decoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CdrError {
    /// The message is shorter than its encapsulation header.
    #[error("CDR message of {len} bytes has no 4-byte encapsulation header")]
    NoHeader {
        /// The message's length.
        len: usize,
    },
    /// The encapsulation is not plain CDR (XCDR1) in either byte order.
    #[error(
        "CDR encapsulation {0:02x} {1:02x} is not plain CDR (00 01 little-endian or 00 00 big-endian)"
    )]
    Encapsulation(u8, u8),
    /// The message ended before a field.
    #[error("CDR ended at byte {offset} reading {reading}")]
    Ended {
        /// Where the field (after its padding) would have started.
        offset: usize,
        /// The field's type and name, e.g. `float32 angle_min`.
        reading: &'static str,
    },
    /// A string or sequence claims more elements than the bytes left could hold.
    #[error(
        "CDR length {count} at byte {offset} reading {reading} needs {needed} bytes, only {remaining} remain"
    )]
    TooLong {
        /// Where the length word starts.
        offset: usize,
        /// The length read.
        count: u32,
        /// The bytes the elements would take.
        needed: u64,
        /// The bytes left after the length word.
        remaining: usize,
        /// What was being read.
        reading: &'static str,
    },
    /// A string's length is 0 (it must count the NUL) or its last byte is not NUL.
    #[error("CDR string at byte {offset} reading {reading} is not NUL-terminated")]
    Unterminated {
        /// Where the string's length word starts.
        offset: usize,
        /// What was being read.
        reading: &'static str,
    },
    /// A string is not UTF-8.
    #[error("CDR string at byte {offset} reading {reading} is not UTF-8")]
    NotUtf8 {
        /// Where the string's bytes start.
        offset: usize,
        /// What was being read.
        reading: &'static str,
    },
}

/// Reads the fields of one CDR message in order.
#[derive(Clone, Debug)]
pub struct CdrReader<'a> {
    /// The whole message, header included.
    bytes: &'a [u8],
    /// The next byte to read, counted from the start of `bytes`.
    pos: usize,
    little_endian: bool,
}

impl<'a> CdrReader<'a> {
    /// A reader of `bytes`, a whole message with its encapsulation header.
    pub fn new(bytes: &'a [u8]) -> Result<CdrReader<'a>, CdrError> {
        let [zero, kind, _, _, ..] = *bytes else {
            return Err(CdrError::NoHeader { len: bytes.len() });
        };
        let little_endian = match (zero, kind) {
            (0, 1) => true,
            (0, 0) => false,
            _ => return Err(CdrError::Encapsulation(zero, kind)),
        };
        Ok(CdrReader {
            bytes,
            pos: ENCAPSULATION_LEN,
            little_endian,
        })
    }

    /// True when the message is little-endian.
    pub fn is_little_endian(&self) -> bool {
        self.little_endian
    }

    /// The offset of the next byte, counted from the start of the message.
    pub fn position(&self) -> usize {
        self.pos
    }

    fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.pos)
    }

    /// Skips the padding that aligns the next field to `size` bytes
    /// (relative to the end of the encapsulation header).
    fn align(&mut self, size: usize) {
        let rel = self.pos - ENCAPSULATION_LEN;
        self.pos += (size - rel % size) % size;
    }

    fn take<const N: usize>(&mut self, reading: &'static str) -> Result<[u8; N], CdrError> {
        self.align(N);
        let ended = CdrError::Ended {
            offset: self.pos,
            reading,
        };
        let end = self.pos.checked_add(N).ok_or(ended.clone())?;
        let slice = self.bytes.get(self.pos..end).ok_or(ended)?;
        self.pos = end;
        let mut out = [0u8; N];
        out.copy_from_slice(slice);
        if self.little_endian == cfg!(target_endian = "big") {
            out.reverse();
        }
        Ok(out)
    }

    /// A `uint32`.
    pub fn u32(&mut self, reading: &'static str) -> Result<u32, CdrError> {
        self.take::<4>(reading).map(u32::from_ne_bytes)
    }

    /// An `int32`.
    pub fn i32(&mut self, reading: &'static str) -> Result<i32, CdrError> {
        self.take::<4>(reading).map(i32::from_ne_bytes)
    }

    /// A `float32`.
    pub fn f32(&mut self, reading: &'static str) -> Result<f32, CdrError> {
        self.take::<4>(reading).map(f32::from_ne_bytes)
    }

    /// A `float64`.
    pub fn f64(&mut self, reading: &'static str) -> Result<f64, CdrError> {
        self.take::<8>(reading).map(f64::from_ne_bytes)
    }

    /// A length word, checked: `count` elements of `element_size` bytes
    /// must fit in what remains after it.
    fn length(&mut self, element_size: usize, reading: &'static str) -> Result<usize, CdrError> {
        let count = self.u32(reading)?;
        let offset = self.pos - 4;
        let needed = u64::from(count) * element_size as u64;
        let remaining = self.remaining();
        if needed > remaining as u64 {
            return Err(CdrError::TooLong {
                offset,
                count,
                needed,
                remaining,
                reading,
            });
        }
        Ok(count as usize)
    }

    /// A `string`: its length (with the NUL), its bytes, the NUL.
    pub fn string(&mut self, reading: &'static str) -> Result<String, CdrError> {
        let len = self.length(1, reading)?;
        let start = self.pos;
        let unterminated = CdrError::Unterminated {
            offset: start - 4,
            reading,
        };
        let with_nul = &self.bytes[start..start + len];
        let (&nul, text) = with_nul.split_last().ok_or(unterminated.clone())?;
        if nul != 0 {
            return Err(unterminated);
        }
        let text = std::str::from_utf8(text).map_err(|_| CdrError::NotUtf8 {
            offset: start,
            reading,
        })?;
        self.pos = start + len;
        Ok(text.to_string())
    }

    /// A `float32[]` sequence, appended to `out` (cleared first).
    pub fn f32_sequence(
        &mut self,
        out: &mut Vec<f32>,
        reading: &'static str,
    ) -> Result<(), CdrError> {
        out.clear();
        let count = self.length(4, reading)?;
        out.reserve(count);
        for _ in 0..count {
            out.push(self.f32(reading)?);
        }
        Ok(())
    }

    /// A sequence's element count, checked against the bytes left assuming
    /// each element takes at least `min_element_size` bytes.
    pub fn sequence_len(
        &mut self,
        min_element_size: usize,
        reading: &'static str,
    ) -> Result<usize, CdrError> {
        self.length(min_element_size, reading)
    }
}

/// Writes the fields of one CDR message (XCDR1, little-endian) in order:
/// the encapsulation header `00 01 00 00`, then each primitive aligned to
/// its own size relative to the end of the header, strings with their
/// NUL, sequences after a `u32` count.
///
/// A string or sequence longer than `u32::MAX` cannot be written in CDR;
/// no message of this project comes near (a map of 4 G cells).
#[derive(Clone, Debug)]
pub struct CdrWriter {
    bytes: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> CdrWriter {
        CdrWriter::with_capacity(256)
    }
}

impl CdrWriter {
    /// A message of about `capacity` bytes, its header written.
    pub fn with_capacity(capacity: usize) -> CdrWriter {
        let mut bytes = Vec::with_capacity(capacity.max(ENCAPSULATION_LEN));
        bytes.extend_from_slice(&[0, 1, 0, 0]);
        CdrWriter { bytes }
    }

    fn align(&mut self, size: usize) {
        let rel = self.bytes.len() - ENCAPSULATION_LEN;
        let pad = (size - rel % size) % size;
        self.bytes.resize(self.bytes.len() + pad, 0);
    }

    fn put<const N: usize>(&mut self, le: [u8; N]) -> &mut CdrWriter {
        self.align(N);
        self.bytes.extend_from_slice(&le);
        self
    }

    /// A `uint8` (or `byte`).
    pub fn u8(&mut self, v: u8) -> &mut CdrWriter {
        self.bytes.push(v);
        self
    }

    /// A `bool`: one byte, 0 or 1.
    pub fn bool(&mut self, v: bool) -> &mut CdrWriter {
        self.u8(u8::from(v))
    }

    /// A `uint16`.
    pub fn u16(&mut self, v: u16) -> &mut CdrWriter {
        self.put(v.to_le_bytes())
    }

    /// A `uint32`.
    pub fn u32(&mut self, v: u32) -> &mut CdrWriter {
        self.put(v.to_le_bytes())
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) -> &mut CdrWriter {
        self.put(v.to_le_bytes())
    }

    /// A `float32`.
    pub fn f32(&mut self, v: f32) -> &mut CdrWriter {
        self.put(v.to_le_bytes())
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) -> &mut CdrWriter {
        self.put(v.to_le_bytes())
    }

    /// A sequence's element count (or a string's length word).
    pub fn len(&mut self, count: usize) -> &mut CdrWriter {
        self.u32(u32::try_from(count).unwrap_or(u32::MAX))
    }

    /// A `string`: its length with the NUL, its bytes, the NUL.
    pub fn string(&mut self, s: &str) -> &mut CdrWriter {
        self.len(s.len() + 1);
        self.bytes.extend_from_slice(s.as_bytes());
        self.bytes.push(0);
        self
    }

    /// A `string[]`.
    pub fn strings<S: AsRef<str>>(&mut self, items: &[S]) -> &mut CdrWriter {
        self.len(items.len());
        for s in items {
            self.string(s.as_ref());
        }
        self
    }

    /// A `float32[]`.
    pub fn f32_sequence(&mut self, values: &[f32]) -> &mut CdrWriter {
        self.len(values.len());
        self.bytes.reserve(values.len() * 4);
        for v in values {
            self.bytes.extend_from_slice(&v.to_le_bytes());
        }
        self
    }

    /// A `uint8[]`.
    pub fn byte_sequence(&mut self, values: &[u8]) -> &mut CdrWriter {
        self.len(values.len());
        self.bytes.extend_from_slice(values);
        self
    }

    /// An `int8[]`: each value as its two's-complement byte.
    pub fn i8_sequence(&mut self, values: &[i8]) -> &mut CdrWriter {
        self.len(values.len());
        self.bytes.extend(values.iter().map(|&v| v as u8));
        self
    }

    /// The message so far, header included.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The whole message.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_float64_after_a_uint32_is_aligned_to_8_after_the_header() {
        // Header, u32 at 4..8, padding 8..12, f64 at 12..20.
        let mut bytes = vec![0, 1, 0, 0, 7, 0, 0, 0, 0xee, 0xee, 0xee, 0xee];
        bytes.extend_from_slice(&2.5f64.to_le_bytes());
        let mut r = CdrReader::new(&bytes).unwrap();
        assert_eq!(r.u32("a").unwrap(), 7);
        assert_eq!(r.f64("b").unwrap(), 2.5);
        assert_eq!(r.position(), 20);
    }

    #[test]
    fn the_writer_pads_as_the_reader_expects() {
        let mut w = CdrWriter::default();
        w.u8(9).u32(7).u8(1).f64(2.5).string("ab").u16(3);
        let bytes = w.into_bytes();
        // Header 0..4, u8 at 4, pad to 8, u32 8..12, u8 12, pad to 20,
        // f64 20..28, string length 28..32 and "ab\0" 32..35, pad, u16 36..38.
        assert_eq!(bytes.len(), 38);
        assert_eq!(&bytes[..5], &[0, 1, 0, 0, 9]);
        let mut r = CdrReader::new(&bytes).unwrap();
        r.align(1);
        r.pos += 1;
        assert_eq!(r.u32("a").unwrap(), 7);
        r.pos += 1;
        assert_eq!(r.f64("b").unwrap(), 2.5);
        assert_eq!(r.string("c").unwrap(), "ab");
        assert_eq!(&bytes[36..38], &3u16.to_le_bytes());
    }

    #[test]
    fn big_endian_is_read_as_such() {
        let bytes = [0, 0, 0, 0, 0, 0, 1, 2];
        assert_eq!(CdrReader::new(&bytes).unwrap().u32("x").unwrap(), 258);
    }

    #[test]
    fn other_encapsulations_are_refused() {
        assert_eq!(
            CdrReader::new(&[0, 7, 0, 0]).unwrap_err(),
            CdrError::Encapsulation(0, 7)
        );
        assert_eq!(
            CdrReader::new(&[0, 1]).unwrap_err(),
            CdrError::NoHeader { len: 2 }
        );
    }

    #[test]
    fn a_huge_sequence_length_is_an_error_not_an_allocation() {
        let mut bytes = vec![0, 1, 0, 0];
        bytes.extend_from_slice(&(1u32 << 31).to_le_bytes());
        let mut out = Vec::new();
        let err = CdrReader::new(&bytes)
            .unwrap()
            .f32_sequence(&mut out, "float32[] ranges")
            .unwrap_err();
        assert!(matches!(err, CdrError::TooLong { offset: 4, .. }), "{err}");
        assert_eq!(out.capacity(), 0);
    }

    #[test]
    fn a_string_must_end_in_nul() {
        let bytes = [0, 1, 0, 0, 2, 0, 0, 0, b'a', b'b'];
        let err = CdrReader::new(&bytes).unwrap().string("s").unwrap_err();
        assert_eq!(
            err,
            CdrError::Unterminated {
                offset: 4,
                reading: "s"
            }
        );
        let empty = [0, 1, 0, 0, 0, 0, 0, 0];
        assert!(CdrReader::new(&empty).unwrap().string("s").is_err());
    }
}
