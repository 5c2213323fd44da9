//! Telling a CARMEN log from other files, and reading one gzipped or not.

use std::io::{BufRead, BufReader};

use flate2::bufread::MultiGzDecoder;

/// The first two bytes of a gzip stream.
pub const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// The first eight bytes of an MCAP file.
pub const MCAP_MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// The message words this reader knows (and the ones CARMEN logs declare).
pub const KNOWN_MESSAGES: [&str; 14] = [
    "PARAM",
    "SYNC",
    "ODOM",
    "TRUEPOS",
    "FLASER",
    "RLASER",
    "ROBOTLASER1",
    "ROBOTLASER2",
    "RAWLASER1",
    "RAWLASER2",
    "RAWLASER3",
    "RAWLASER4",
    "NMEAGGA",
    "NMEARMC",
];

/// Whether a file that starts with `first_bytes` looks like a CARMEN log: a
/// gzip stream (CARMEN logs are usually gzipped; what is inside is not
/// checked), or text whose first non-empty line is a comment (`#`) or starts
/// with a known message word (`PARAM`, `ODOM`, `FLASER`, `ROBOTLASER1`,
/// `RAWLASER1`..`4`, `SYNC`, `TRUEPOS`, ...). An MCAP file is not one.
/// A few hundred bytes are plenty.
pub fn looks_like_carmen(first_bytes: &[u8]) -> bool {
    if first_bytes.starts_with(&GZIP_MAGIC) {
        return true;
    }
    if first_bytes.starts_with(MCAP_MAGIC) {
        return false;
    }
    let text = first_bytes
        .strip_prefix(b"\xef\xbb\xbf")
        .unwrap_or(first_bytes);
    let Some(line) = text
        .split(|&b| b == b'\n')
        .map(|l| l.trim_ascii())
        .find(|l| !l.is_empty())
    else {
        return false;
    };
    if line.starts_with(b"#") {
        return true;
    }
    let word = line
        .split(|b| b.is_ascii_whitespace())
        .next()
        .unwrap_or_default();
    KNOWN_MESSAGES.iter().any(|k| k.as_bytes() == word)
}

/// `reader` as text: decompressed as it is read when it starts with the
/// gzip magic, as it is otherwise. Errors while peeking show up again on
/// the first read.
pub(crate) fn text_reader<R: BufRead + Send + 'static>(mut reader: R) -> Box<dyn BufRead + Send> {
    let gzipped = reader
        .fill_buf()
        .map(|head| head.starts_with(&GZIP_MAGIC))
        .unwrap_or(false);
    if gzipped {
        Box::new(BufReader::new(MultiGzDecoder::new(reader)))
    } else {
        Box::new(reader)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mcap_is_not_carmen() {
        assert!(!looks_like_carmen(b"\x89MCAP0\r\n\x01\x02"));
    }

    #[test]
    fn gzip_and_carmen_text_are() {
        assert!(looks_like_carmen(&[0x1f, 0x8b, 0x08, 0x00]));
        assert!(looks_like_carmen(b"# CARMEN Logfile\n"));
        assert!(looks_like_carmen(b"\n\nFLASER 180 1.0"));
        assert!(looks_like_carmen(b"ROBOTLASER1 0 -1.5"));
    }

    #[test]
    fn other_text_is_not() {
        assert!(!looks_like_carmen(b""));
        assert!(!looks_like_carmen(b"FLASERX 1"));
        assert!(!looks_like_carmen(b"{\"json\": 1}"));
        assert!(!looks_like_carmen(b"\n  \n"));
    }
}
