//! Splitting a byte stream into lines, each with its number and byte
//! offset, whatever the reads' sizes.

/// The longest line taken; a longer one is reported and skipped, so that
/// a feed that never sends a newline cannot fill the memory.
pub const MAX_LINE_BYTES: usize = 4096;

/// One line of a stream.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    /// 1-based line number.
    pub number: u64,
    /// Byte offset of its first byte in the stream.
    pub offset: u64,
    /// Its text (without the newline), or why it has none.
    pub text: Result<String, LineTrouble>,
}

/// A line that has no text to parse.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum LineTrouble {
    /// Longer than [`MAX_LINE_BYTES`].
    TooLong,
    /// Not UTF-8.
    NotUtf8,
}

/// Collects bytes and hands out the complete lines.
#[derive(Clone, Debug, Default)]
pub struct LineSplitter {
    partial: Vec<u8>,
    partial_too_long: bool,
    number: u64,
    /// Where the current line starts in the stream.
    line_start: u64,
    /// Bytes of the current line seen so far (kept or dropped).
    line_len: u64,
}

impl LineSplitter {
    /// A splitter at the start of a stream.
    pub fn new() -> LineSplitter {
        LineSplitter::default()
    }

    /// Takes `bytes` and calls `line` for every line they complete; blank
    /// lines are skipped (they count).
    pub fn feed(&mut self, bytes: &[u8], mut line: impl FnMut(Line)) {
        let mut rest = bytes;
        while let Some(end) = rest.iter().position(|&b| b == b'\n') {
            self.take(&rest[..end]);
            let len = end_of_line(&self.partial);
            self.emit(len, &mut line);
            rest = &rest[end + 1..];
        }
        self.take(rest);
    }

    /// Hands out what is left as a last line (the stream ended without a
    /// final newline).
    pub fn finish(&mut self, mut line: impl FnMut(Line)) {
        if !self.partial.is_empty() || self.partial_too_long {
            self.emit(self.partial.len(), &mut line);
        }
    }

    fn take(&mut self, bytes: &[u8]) {
        self.line_len += bytes.len() as u64;
        if self.partial.len() + bytes.len() > MAX_LINE_BYTES {
            self.partial_too_long = true;
            self.partial.clear();
        }
        if !self.partial_too_long {
            self.partial.extend_from_slice(bytes);
        }
    }

    /// Ends the current line, `len` bytes of it in `partial` (a `\r` before
    /// the newline already dropped).
    fn emit(&mut self, len: usize, line: &mut impl FnMut(Line)) {
        self.number += 1;
        let bytes = std::mem::take(&mut self.partial);
        let start = self.line_start;
        self.line_start += std::mem::take(&mut self.line_len) + 1;
        let too_long = std::mem::take(&mut self.partial_too_long);
        let text = if too_long {
            Err(LineTrouble::TooLong)
        } else {
            String::from_utf8(bytes[..len].to_vec()).map_err(|_| LineTrouble::NotUtf8)
        };
        if text.as_ref().is_ok_and(|t| t.trim().is_empty()) {
            return;
        }
        line(Line {
            number: self.number,
            offset: start,
            text,
        });
    }
}

/// The length of the line in `partial` without a trailing `\r`.
fn end_of_line(partial: &[u8]) -> usize {
    match partial.last() {
        Some(b'\r') => partial.len() - 1,
        _ => partial.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(chunks: &[&[u8]]) -> Vec<Line> {
        let mut s = LineSplitter::new();
        let mut out = Vec::new();
        for c in chunks {
            s.feed(c, |l| out.push(l));
        }
        s.finish(|l| out.push(l));
        out
    }

    #[test]
    fn lines_keep_their_numbers_and_offsets_across_reads() {
        let lines = split(&[b"ab", b"c\r\n\nde", b"f\n", b"g"]);
        let got: Vec<(u64, u64, &str)> = lines
            .iter()
            .map(|l| (l.number, l.offset, l.text.as_deref().unwrap()))
            .collect();
        assert_eq!(got, [(1, 0, "abc"), (3, 6, "def"), (4, 10, "g")]);
    }

    #[test]
    fn an_endless_line_is_reported_once_and_skipped() {
        let long = vec![b'x'; MAX_LINE_BYTES + 10];
        let lines = split(&[&long, &long, b"\nok\n"]);
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].text, Err(LineTrouble::TooLong));
        assert_eq!(lines[1].text.as_deref(), Ok("ok"));
        assert_eq!(lines[1].offset, 2 * long.len() as u64 + 1);
    }

    #[test]
    fn bytes_that_are_not_text_are_named() {
        let lines = split(&[b"\xff\xfe\n"]);
        assert_eq!(lines[0].text, Err(LineTrouble::NotUtf8));
    }
}
