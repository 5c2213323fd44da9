//! Errors that say where: file, line and column.

use std::fmt;
use std::path::PathBuf;

/// One problem in a file, with where it is.
///
/// Displays as `path:line:column: message`, the form editors and terminals
/// turn into a link. Lines and columns are 1-based; the column counts
/// characters (Unicode scalar values), not bytes. An error that belongs to
/// the file as a whole (it cannot be read) has `line == 0` and `column == 0`
/// and displays as `path: message`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct Error {
    /// The file, as it was named to [`Document::new`](crate::Document::new).
    pub path: PathBuf,
    /// 1-based line, or 0 for the file as a whole.
    pub line: usize,
    /// 1-based column in characters, or 0 for the file as a whole.
    pub column: usize,
    /// What is wrong, in a sentence without a trailing full stop.
    pub message: String,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line == 0 {
            write!(f, "{}: {}", self.path.display(), self.message)
        } else {
            write!(
                f,
                "{}:{}:{}: {}",
                self.path.display(),
                self.line,
                self.column,
                self.message
            )
        }
    }
}

/// One or more [`Error`]s, in the order they appear in the file.
///
/// Displays one error a line.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct Errors {
    errors: Vec<Error>,
}

impl Errors {
    /// Collects errors, sorted by file, line and column (the sort is stable,
    /// so errors at the same place keep their order); exact duplicates are
    /// dropped.
    pub fn new(mut errors: Vec<Error>) -> Errors {
        errors.sort_by(|a, b| (&a.path, a.line, a.column).cmp(&(&b.path, b.line, b.column)));
        errors.dedup();
        Errors { errors }
    }

    /// The errors.
    pub fn as_slice(&self) -> &[Error] {
        &self.errors
    }

    /// The errors, by value.
    pub fn into_vec(self) -> Vec<Error> {
        self.errors
    }

    /// How many errors there are.
    pub fn len(&self) -> usize {
        self.errors.len()
    }

    /// Whether there are none (an `Errors` built by this crate never is empty).
    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    /// The errors, in order.
    pub fn iter(&self) -> std::slice::Iter<'_, Error> {
        self.errors.iter()
    }
}

impl From<Error> for Errors {
    fn from(error: Error) -> Errors {
        Errors {
            errors: vec![error],
        }
    }
}

impl<'a> IntoIterator for &'a Errors {
    type Item = &'a Error;
    type IntoIter = std::slice::Iter<'a, Error>;
    fn into_iter(self) -> Self::IntoIter {
        self.errors.iter()
    }
}

impl fmt::Display for Errors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, error) in self.errors.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{error}")?;
        }
        Ok(())
    }
}
