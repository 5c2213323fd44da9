//! Headless figures of the cowcatcher: the map from above, the 2.5D map in
//! perspective, and a single scan in its own plane, rendered with wgpu into
//! PNG files.
//!
//! There is no window and no GPU is needed: on a machine without one, wgpu
//! renders through Mesa's software Vulkan driver, lavapipe
//! (`apt-get install mesa-vulkan-drivers`), which is how the tests and CI
//! run. [`Renderer::new`] fails with [`RenderError::NoAdapter`] when there is
//! neither.
//!
//! The renderer draws plain owned input types defined here ([`TopScene`],
//! [`Scene3d`], [`ScanPlot`]), so it depends on no other crate of the
//! workspace; adapters from the map, world and scenario types fill them in.
//!
//! # Views
//! - [`Renderer::top`]: the grid from above, world +x right and +y up, the
//!   robot's position at the image centre and the whole grid in view (the
//!   map keeps its aspect ratio: a wider image shows the same content at the
//!   same scale with wider margins). Unknown cells dark, sensed floor light
//!   grey, obstacles coloured by class or shaded by height, drop-offs in
//!   their own colour, the robot icon with its footprint, optional true
//!   obstacle outlines and scan points, a scale bar and a legend.
//! - [`Renderer::view_3d`]: every cell as a lit column up to its elevation,
//!   coloured like the top view, the scan points, the robot as a box, and
//!   the world's obstacles translucent or in outline; the camera defaults to
//!   behind and above the robot looking ahead.
//! - [`Renderer::scan`]: one scan in the scan plane as the seed paper's
//!   figure 3 (left): the sensor at the origin, 90° straight up, range rings
//!   and 0°/90°/180° labels.
//!
//! Images are anti-aliased with 4× MSAA where the device supports it, and
//! text (DejaVu Sans, embedded) is rasterised at the size it is drawn, by
//! the `raster` crate's font atlas. Opaque palette colours come out in the
//! image byte for byte.
//!
//! What needs no GPU lives in the `raster` crate: the font atlas, colour
//! arithmetic and the heatmaps of the mount sweeps, which are drawn on the
//! CPU so that sweeps do not link wgpu.
//!
//! # Example
//! ```
//! use render::{Cell, CellClass, Grid, Renderer, RenderError, Robot, Style, TopScene};
//!
//! // A 4 m × 3 m map at 10 cm: floor around the robot, one box ahead of it.
//! let mut grid = Grid::unseen(-2.0, -1.5, 0.1, 40, 30);
//! for row in 5..25 {
//!     for col in 10..30 {
//!         *grid.get_mut(col, row).unwrap() = Cell::sensed(CellClass::Floor, 0.0);
//!     }
//! }
//! *grid.get_mut(26, 15).unwrap() = Cell::sensed(CellClass::Obstacle, 0.7);
//! let scene = TopScene { grid, robot: Robot::default(), ..Default::default() };
//!
//! let mut renderer = match Renderer::new() {
//!     Ok(renderer) => renderer,
//!     Err(RenderError::NoAdapter(why)) => {
//!         eprintln!("SKIPPED: no wgpu adapter ({why})");
//!         return Ok(());
//!     }
//!     Err(e) => return Err(e),
//! };
//! let image = renderer.top(&scene, (320, 240), &Style::default())?;
//! assert_eq!(image.dimensions(), (320, 240));
//! // The robot stands at the image centre.
//! assert_eq!(image.get_pixel(160, 120).0, Style::default().palette.robot);
//! # Ok::<(), RenderError>(())
//! ```
//!
//! # Limitations
//! - The top view is world-aligned (+x right); it does not rotate with the
//!   robot. The 3D view has no scale bar (a perspective has no one scale).
//! - A grid wider or taller than the device's largest texture (8192 cells
//!   or more on most devices) is refused with [`RenderError::InvalidScene`]
//!   rather than tiled.
//! - Cells are drawn with nearest-texel sampling in the top view: when a
//!   cell is smaller than a pixel, small features can drop out.
//! - Translucent obstacles are sorted far to near as wholes and each is
//!   drawn back faces first; overlapping or concave meshes can blend in the
//!   wrong order. Lighting is per face, in display (sRGB) values.
//! - Lines in the 3D outline mode are one pixel wide (wgpu has no wide lines).
//! - Text is one line of DejaVu Sans per label; long labels are not wrapped.
//! - Speed: on lavapipe (a CPU) a 1600×900 3D frame of a 320 × 320-cell map
//!   with 150 obstacles takes a few hundred milliseconds (see
//!   `benches/render_3d.rs`); 4× MSAA roughly doubles it, and
//!   [`Style::msaa`] turns it off. Cells outside the camera's view are
//!   skipped, but every visible cell is its own column: there is no level
//!   of detail for far cells.
//! - On Mesa, libwayland prints "XDG_RUNTIME_DIR is invalid or not set"
//!   when that variable is unset (as in CI); it is harmless.

mod canvas;
mod error;
mod gpu;
mod overlay;
mod scanplot;
mod scene;
mod style;
pub mod synthetic;
mod top;
mod view3d;

use std::path::Path;

pub use raster::RgbaImage;

pub use error::RenderError;
pub use scene::{
    Camera, Cell, CellClass, Footprint, Grid, ObstacleMesh, Outline, Pose, Robot, ScanPlot,
    Scene3d, TopScene,
};
pub use style::{Colouring, ObstacleDraw, Palette, Rgba8, Style};

use gpu::{Frame, Gpu, ImageLayer};
use raster::FontAtlas;

/// Owns the wgpu device, the pipelines and the glyph cache; reuse one for
/// many frames (creating it takes a while, a frame does not).
pub struct Renderer {
    gpu: Gpu,
    atlas: FontAtlas,
}

impl std::fmt::Debug for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Renderer")
            .field("adapter", &self.gpu.adapter)
            .finish()
    }
}

impl Renderer {
    /// Opens the first adapter wgpu finds (a GPU, else lavapipe). The
    /// `WGPU_BACKEND`, `WGPU_ADAPTER_NAME` and `WGPU_POWER_PREF` environment
    /// variables steer the choice as in wgpu.
    pub fn new() -> Result<Renderer, RenderError> {
        Ok(Renderer {
            gpu: Gpu::new()?,
            atlas: FontAtlas::new(),
        })
    }

    /// The adapter's name and backend, e.g. "llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan)".
    pub fn adapter_name(&self) -> &str {
        &self.gpu.adapter
    }

    /// The largest width or height this device renders.
    pub fn max_image_side(&self) -> u32 {
        self.gpu.max_dimension()
    }

    /// The map from above.
    ///
    /// Layout: the robot's position is drawn at the image centre
    /// `(W/2, H/2)`, world +x to the right and +y up, at
    /// `s = min((W − 2m) / span_x, (H − 2m) / span_y)` pixels per metre,
    /// where `m` is [`Style::margin_px`] and `span_x = 2·max(robot_x −
    /// min_x, max_x − robot_x)` (likewise y) is the smallest window centred
    /// on the robot that holds the whole grid. The legend sits in the top
    /// left corner, the scale bar in the bottom left, the title at the top.
    pub fn top(
        &mut self,
        scene: &TopScene,
        size: (u32, u32),
        style: &Style,
    ) -> Result<RgbaImage, RenderError> {
        self.gpu.check_size(size)?;
        self.atlas.trim();
        let built = top::build(scene, size, style, &mut self.atlas)?;
        let frame = Frame {
            size,
            clear: style.palette.background,
            msaa: style.msaa,
            world: None,
            image: Some(ImageLayer {
                rgba: &built.cells_rgba,
                width: scene.grid.width,
                height: scene.grid.height,
                quad: built.quad,
            }),
            overlay: &built.overlay.vertices,
        };
        self.gpu.draw(&frame, &mut self.atlas)
    }

    /// The 2.5D map in perspective: every cell a column up to its
    /// elevation (an overhang a 5 cm slab under its top, floor beneath;
    /// unseen cells flat on the floor), lit from behind the camera; scan
    /// points as dots three pixels in radius; the robot as a box of
    /// [`Scene3d::robot_height_m`] with a white heading arrow on top; the
    /// world's obstacles as [`Style::obstacles_3d`] says, one colour per
    /// kind. The legend sits in the top left corner.
    pub fn view_3d(
        &mut self,
        scene: &Scene3d,
        size: (u32, u32),
        style: &Style,
    ) -> Result<RgbaImage, RenderError> {
        self.gpu.check_size(size)?;
        self.atlas.trim();
        let built = view3d::build(scene, size, style, &mut self.atlas)?;
        let frame = Frame {
            size,
            clear: style.palette.sky,
            msaa: style.msaa,
            world: Some(built.world),
            image: None,
            overlay: &built.overlay.vertices,
        };
        self.gpu.draw(&frame, &mut self.atlas)
    }

    /// One scan in its own plane: the half disc out to the outer range
    /// ring, centred, with the sensor at the middle of its flat side, beam
    /// angle 0 to the right and π/2 straight up; echoes as dots, beams
    /// without an echo as faint dots on the outer ring; range rings at a
    /// 1-2-5 step with their ranges below the baseline.
    pub fn scan(
        &mut self,
        plot: &ScanPlot,
        size: (u32, u32),
        style: &Style,
    ) -> Result<RgbaImage, RenderError> {
        self.gpu.check_size(size)?;
        self.atlas.trim();
        let canvas = scanplot::build(plot, size, style, &mut self.atlas)?;
        let frame = Frame {
            size,
            clear: style.palette.plot_background,
            msaa: style.msaa,
            world: None,
            image: None,
            overlay: &canvas.vertices,
        };
        self.gpu.draw(&frame, &mut self.atlas)
    }
}

/// Writes an image as PNG ([`raster::save_png`], failing with
/// [`RenderError::Save`]).
pub fn save_png(img: &RgbaImage, path: &Path) -> Result<(), RenderError> {
    raster::save_png(img, path).map_err(RenderError::from)
}
