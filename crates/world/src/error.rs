//! Why a world file was refused.

/// A world file that cannot be loaded: every problem found, each with the
/// file, line and column (`path:line:column: message`, one a line).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{errors}")]
pub struct WorldError {
    errors: tomlread::Errors,
}

impl WorldError {
    /// The individual problems, in file order.
    pub fn errors(&self) -> &[tomlread::Error] {
        self.errors.as_slice()
    }
}

impl From<tomlread::Errors> for WorldError {
    fn from(errors: tomlread::Errors) -> WorldError {
        WorldError { errors }
    }
}

impl From<tomlread::Error> for WorldError {
    fn from(error: tomlread::Error) -> WorldError {
        WorldError {
            errors: error.into(),
        }
    }
}
