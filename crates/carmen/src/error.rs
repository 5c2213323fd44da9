//! Why a CARMEN log could not be read.

/// Why a CARMEN log could not be opened or read.
///
/// Line numbers count from 1. Field numbers count from 1 too, the message
/// word itself (`FLASER`, `ODOM`, ...) being field 1, so the first range of
/// an `FLASER` line is field 3.
#[derive(Debug, thiserror::Error)]
pub enum CarmenError {
    /// The file could not be opened.
    #[error("{name}: cannot open")]
    Open {
        /// The log's name (its path).
        name: String,
        /// What the system said.
        source: std::io::Error,
    },
    /// Reading (or decompressing) failed, e.g. a gzip stream cut short.
    #[error("{name}:{line}: reading failed at uncompressed byte {offset}")]
    Read {
        /// The log's name.
        name: String,
        /// The line being read when it failed.
        line: u64,
        /// How many bytes of text (after decompression) had been read.
        offset: u64,
        /// What the reader or decompressor said.
        source: std::io::Error,
    },
    /// A line is not UTF-8 text.
    #[error("{name}:{line}: byte column {column} is not UTF-8 text")]
    NotText {
        /// The log's name.
        name: String,
        /// The line.
        line: u64,
        /// The first bad byte, counting from 1.
        column: usize,
    },
    /// A line has fewer fields than its message needs.
    #[error("{name}:{line}: {message} has {found} fields, needs {needed}")]
    TooFewFields {
        /// The log's name.
        name: String,
        /// The line.
        line: u64,
        /// The message word.
        message: String,
        /// How many fields the line has (the message word included).
        found: usize,
        /// How many it needs.
        needed: usize,
    },
    /// A field that should hold a number does not.
    #[error("{name}:{line}: field {field} of {message}: \"{text}\" is not {expected}")]
    NotANumber {
        /// The log's name.
        name: String,
        /// The line.
        line: u64,
        /// The field, counting from 1 (the message word is field 1).
        field: usize,
        /// The message word.
        message: String,
        /// The field's text.
        text: String,
        /// What it should be: "a number", "a finite number", "a count".
        expected: &'static str,
    },
    /// A range that is not a distance: NaN, infinite or negative.
    #[error(
        "{name}:{line}: field {field} of {message}: range {text} is not a distance (NaN, infinite or negative)"
    )]
    BadRange {
        /// The log's name.
        name: String,
        /// The line.
        line: u64,
        /// The field, counting from 1 (the message word is field 1).
        field: usize,
        /// The message word.
        message: String,
        /// The field's text.
        text: String,
    },
}
