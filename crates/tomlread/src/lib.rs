//! Reading TOML files into typed values, with errors that say where.
//!
//! serde's derive loses positions inside internally tagged enums and cannot
//! tell a misspelt key from a missing one, so the bench reads its files
//! (worlds, scenarios) with this small layer over the TOML crate's spanned
//! parse tree ([`toml::de::DeTable`]). It gives:
//!
//! - **positions**: every error is `path:line:column: message`, 1-based,
//!   columns in characters;
//! - **unknown keys by name**: a [`Table`] remembers which keys were asked
//!   for, and [`Table::finish`] reports the others, with a "did you mean"
//!   when one is close and the list of keys it would have understood;
//! - **checked numbers**: a [`Check`] (finite, positive, within a range) is
//!   tested where the number is read, so `height_m = -1` or `nan` is reported
//!   at that value;
//! - **many errors at once**: getters record errors in the [`Reader`] and
//!   return `None` (or a default), so one pass finds every problem;
//! - **no panics** on any input: bad UTF-8, syntax errors, wrong types,
//!   numbers out of range all become errors.
//!
//! Integers are accepted where floats are expected (`height_m = 2`), floats
//! are not accepted where integers are. `inf` and `nan` parse, and fail any
//! [`Check`].
//!
//! # Example
//!
//! ```
//! use tomlread::{Check, Document};
//!
//! let doc = Document::new(
//!     "shelf.toml",
//!     "name = \"shelf\"\nheight_m = -1\ncolour = \"red\"\n",
//! );
//! let reader = doc.reader().expect("valid TOML");
//! let top = reader.root();
//! let name = top.req_str("name");
//! let height = top.req_f64("height_m", Check::POSITIVE);
//! let width = top.f64_or("width_m", 0.8, Check::POSITIVE);
//! top.finish();
//! assert_eq!(name, Some("shelf"));
//! assert_eq!(height, None);
//! assert_eq!(width, 0.8);
//!
//! let errors = reader.finish().unwrap_err();
//! let lines: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
//! assert_eq!(
//!     lines,
//!     [
//!         "shelf.toml:2:12: `height_m` must be greater than 0, found -1",
//!         "shelf.toml:3:1: unknown key `colour` in the top level; \
//!          expected one of: `name`, `height_m`, `width_m`",
//!     ]
//! );
//! ```
//!
//! # Reading a file
//!
//! [`Document::read`] (or [`Document::new`] for text in memory) holds the
//! path and the text; [`Document::reader`] parses it and returns a
//! [`Reader`], or the syntax errors. From [`Reader::root`] walk down with
//! [`Table::req_table`], [`Table::tables`] (arrays of tables), [`Table::get`]
//! and the typed getters; call [`Table::finish`] on every table you read and
//! [`Reader::finish`] at the end. Cross-checks that span several tables (a
//! reference to an id defined elsewhere) keep the [`Value::span`] of the
//! reference and record their error with [`Reader::error`].

mod check;
mod document;
mod error;
mod number;
mod reader;

pub use check::Check;
pub use document::Document;
pub use error::{Error, Errors};
pub use reader::{Key, Reader, Table, Value};
