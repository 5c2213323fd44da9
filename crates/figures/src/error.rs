//! The error type of the figures.

use std::path::PathBuf;

use render::RenderError;

/// Everything that can go wrong while making figures.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Rendering or saving failed.
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The world's geometry could not be read back as meshes.
    #[error("the world's OBJ geometry, line {line}: {message}")]
    WorldMesh {
        /// The OBJ line (1-based; 0 for the whole text).
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// The output folder could not be created.
    #[error("cannot create the figures folder {path}: {source}")]
    CreateDir {
        /// The folder.
        path: PathBuf,
        /// The file system's error.
        #[source]
        source: std::io::Error,
    },
    /// A view name that is not `top`, `3d`, `scan` or `types`.
    #[error("unknown view {0:?}: expected top, 3d, scan or types")]
    UnknownView(String),
    /// The types view of a map made without a type layer (a replay).
    #[error("the types view needs the type layer of a scenario run; this map has none")]
    NoTypeLayer,
}
