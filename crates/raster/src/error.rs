//! The error type of CPU drawing.

use std::path::PathBuf;

/// Everything that can go wrong while drawing a figure on the CPU or
/// saving an image.
#[derive(Debug, thiserror::Error)]
pub enum RasterError {
    /// The requested image size is zero, too large, or too small for the
    /// figure's content.
    #[error("image size {width}×{height} is not renderable: {reason}")]
    InvalidSize {
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
        /// Why not.
        reason: String,
    },
    /// The heatmap cannot be drawn as given (names the field and the value).
    #[error("invalid heatmap: {0}")]
    InvalidHeatmap(String),
    /// Writing the PNG failed.
    #[error("cannot write PNG {path}: {source}")]
    Save {
        /// The file that was being written.
        path: PathBuf,
        /// The encoder's or the file system's error.
        #[source]
        source: std::io::Error,
    },
    /// Reading a PNG failed: the file is missing, or is not a PNG that
    /// decodes.
    #[error("cannot read PNG {path}: {reason}")]
    Read {
        /// The file that was being read.
        path: PathBuf,
        /// What the file system or the decoder said.
        reason: String,
    },
}
