//! A file's name and text, and the mapping from byte offsets to lines and columns.

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::{Error, Errors, Reader};

/// The most syntax errors reported for one file; the parser's recovery
/// after the first few tends to produce echoes of the same mistake.
const MAX_SYNTAX_ERRORS: usize = 8;

/// A file's path and its text: the source of every line and column.
#[derive(Clone, Debug)]
pub struct Document {
    path: PathBuf,
    text: String,
    /// Byte offset of the start of each line.
    line_starts: Vec<usize>,
}

impl Document {
    /// A document from text already in memory; `path` is only used in messages.
    pub fn new(path: impl Into<PathBuf>, text: impl Into<String>) -> Document {
        let text = text.into();
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Document {
            path: path.into(),
            text,
            line_starts,
        }
    }

    /// A document from raw bytes, which must be UTF-8 (TOML requires it).
    ///
    /// Invalid UTF-8 is an error at the line and column of the first bad byte.
    pub fn from_bytes(path: impl Into<PathBuf>, bytes: Vec<u8>) -> Result<Document, Error> {
        let path = path.into();
        match String::from_utf8(bytes) {
            Ok(text) => Ok(Document::new(path, text)),
            Err(err) => {
                let bad = err.utf8_error().valid_up_to();
                let bytes = err.into_bytes();
                // The valid prefix is a str: count lines and columns in it.
                let prefix = String::from_utf8_lossy(&bytes[..bad]).into_owned();
                let doc = Document::new(path, prefix);
                Err(doc.error_at(
                    bad..bad,
                    format!("the file is not valid UTF-8 (byte {bad} is not part of a character)"),
                ))
            }
        }
    }

    /// Reads a document from a file.
    ///
    /// A file that cannot be read is an error for the file as a whole (line 0).
    pub fn read(path: &Path) -> Result<Document, Error> {
        let bytes = std::fs::read(path).map_err(|err| Error {
            path: path.to_path_buf(),
            line: 0,
            column: 0,
            message: format!("cannot read the file: {err}"),
        })?;
        Document::from_bytes(path, bytes)
    }

    /// The path used in messages.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The whole text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The 1-based line and column (in characters) of a byte offset.
    ///
    /// Offsets past the end map to the end; an offset inside a multi-byte
    /// character maps to that character.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.line_starts.partition_point(|&start| start <= offset);
        let start = self.line_starts[line - 1];
        let column = self.text[start..offset].chars().count() + 1;
        (line, column)
    }

    /// An error at the start of a byte span.
    pub fn error_at(&self, span: Range<usize>, message: impl Into<String>) -> Error {
        let (line, column) = self.line_column(span.start);
        Error {
            path: self.path.clone(),
            line,
            column,
            message: message.into(),
        }
    }

    /// The source text of a span, for quoting in messages: at most `max_chars`
    /// characters, on one line, with an ellipsis when cut.
    pub fn snippet(&self, span: Range<usize>, max_chars: usize) -> String {
        let text = self
            .text
            .get(span.start.min(self.text.len())..span.end.min(self.text.len()))
            .unwrap_or("");
        let line = text.lines().next().unwrap_or("");
        let mut out: String = line.chars().take(max_chars).collect();
        if out.len() < text.len() {
            out.push('…');
        }
        out
    }

    /// Parses the text as TOML and returns a [`Reader`] over it.
    ///
    /// Syntax errors (up to a handful) are returned with their positions.
    pub fn reader(&self) -> Result<Reader<'_>, Errors> {
        let (root, errors) = toml::de::DeTable::parse_recoverable(&self.text);
        if errors.is_empty() {
            return Ok(Reader::new(self, root));
        }
        let errors = errors
            .iter()
            .take(MAX_SYNTAX_ERRORS)
            .map(|err| {
                let span = err.span().unwrap_or(0..0);
                self.error_at(span, format!("TOML syntax: {}", err.message().trim_end()))
            })
            .collect();
        Err(Errors::new(errors))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based_and_count_characters() {
        let doc = Document::new("f.toml", "ab\nçd = 1\n\nx");
        assert_eq!(doc.line_column(0), (1, 1));
        assert_eq!(doc.line_column(2), (1, 3)); // the newline itself
        assert_eq!(doc.line_column(3), (2, 1));
        // 'ç' is two bytes: 'd' is byte 5, the second character of line 2.
        assert_eq!(doc.line_column(5), (2, 2));
        // Inside 'ç' maps to 'ç'.
        assert_eq!(doc.line_column(4), (2, 1));
        assert_eq!(doc.line_column(11), (3, 1));
        assert_eq!(doc.line_column(12), (4, 1));
        assert_eq!(doc.line_column(999), (4, 2));
    }

    #[test]
    fn invalid_utf8_names_the_line_and_column_of_the_bad_byte() {
        let err = Document::from_bytes("bad.toml", b"a = 1\nb = \"x\xff\"\n".to_vec()).unwrap_err();
        assert_eq!((err.line, err.column), (2, 7));
        assert!(
            err.to_string()
                .starts_with("bad.toml:2:7: the file is not valid UTF-8")
        );
    }

    #[test]
    fn a_missing_file_is_an_error_for_the_whole_file() {
        let err = Document::read(Path::new("/nonexistent/dir/world.toml")).unwrap_err();
        assert_eq!((err.line, err.column), (0, 0));
        assert!(
            err.to_string()
                .starts_with("/nonexistent/dir/world.toml: cannot read the file")
        );
    }

    #[test]
    fn syntax_errors_have_positions() {
        let doc = Document::new("s.toml", "a = 1\nb = = 2\n");
        let errors = doc.reader().expect_err("a syntax error");
        let first = &errors.as_slice()[0];
        assert_eq!(first.line, 2);
        assert!(first.message.starts_with("TOML syntax"), "{first}");
    }

    #[test]
    fn snippets_are_cut_to_one_line() {
        let doc = Document::new("s.toml", "abcdef\nghi");
        assert_eq!(doc.snippet(0..3, 10), "abc");
        assert_eq!(doc.snippet(0..10, 10), "abcdef…");
        assert_eq!(doc.snippet(0..6, 3), "abc…");
    }
}
