//! The renderer's error type.

use std::path::PathBuf;

use raster::RasterError;

/// Everything that can go wrong while rendering or saving a figure.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No wgpu adapter: no GPU driver and no software Vulkan.
    #[error(
        "no wgpu adapter found ({0}); on a machine without a GPU install Mesa's \
         software Vulkan driver (lavapipe): `apt-get install mesa-vulkan-drivers`"
    )]
    NoAdapter(String),
    /// The adapter refused to open a device.
    #[error("the wgpu adapter {adapter} could not open a device: {reason}")]
    NoDevice {
        /// The adapter's name.
        adapter: String,
        /// What wgpu said.
        reason: String,
    },
    /// The requested image size is zero or beyond what the device can render.
    #[error("image size {width}×{height} is not renderable: {reason}")]
    InvalidSize {
        /// Requested width, pixels.
        width: u32,
        /// Requested height, pixels.
        height: u32,
        /// Why not (names the device limit where one applies).
        reason: String,
    },
    /// The scene cannot be drawn as given (names the field and the value).
    #[error("invalid scene: {0}")]
    InvalidScene(String),
    /// The GPU reported an error while rendering.
    #[error("GPU error while rendering: {0}")]
    Gpu(String),
    /// Writing the PNG failed.
    #[error("cannot write PNG {path}: {source}")]
    Save {
        /// The file that was being written.
        path: PathBuf,
        /// The encoder's or the file system's error.
        #[source]
        source: std::io::Error,
    },
    /// Reading a PNG failed.
    #[error("cannot read PNG {path}: {reason}")]
    Read {
        /// The file that was being read.
        path: PathBuf,
        /// What the file system or the decoder said.
        reason: String,
    },
}

impl From<RasterError> for RenderError {
    /// The same failure in the renderer's terms (a heatmap the raster
    /// refuses is an invalid scene).
    fn from(e: RasterError) -> RenderError {
        match e {
            RasterError::InvalidSize {
                width,
                height,
                reason,
            } => RenderError::InvalidSize {
                width,
                height,
                reason,
            },
            RasterError::InvalidHeatmap(why) => {
                RenderError::InvalidScene(format!("heatmap: {why}"))
            }
            RasterError::Save { path, source } => RenderError::Save { path, source },
            RasterError::Read { path, reason } => RenderError::Read { path, reason },
        }
    }
}
