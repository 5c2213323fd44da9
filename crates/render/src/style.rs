//! How figures look: the palette and the drawing options.

pub use raster::Rgba8;
use raster::mix;

use crate::scene::{Cell, CellClass};

/// Every colour the figures use.
#[derive(Clone, Debug, PartialEq)]
pub struct Palette {
    /// Outside the map window.
    pub background: Rgba8,
    /// Cells no beam has reached.
    pub unknown: Rgba8,
    /// Cells seen but not classified.
    pub unclassified: Rgba8,
    /// Sensed floor.
    pub floor: Rgba8,
    /// Obstacle cells when coloured by class.
    pub obstacle: Rgba8,
    /// Overhang cells (something above, floor below).
    pub overhang: Rgba8,
    /// Drop-off cells.
    pub drop_off: Rgba8,
    /// Lethal cells when [`Style::mark_lethal`] is on.
    pub lethal: Rgba8,
    /// Obstacle colour at the bottom, middle and top of
    /// [`Style::height_range_m`] when coloured by height.
    pub height_ramp: [Rgba8; 3],
    /// Scan points (top and 3D views).
    pub scan_point: Rgba8,
    /// The robot icon.
    pub robot: Rgba8,
    /// The robot's footprint outline (its fill uses this colour at a quarter
    /// of its alpha).
    pub footprint: Rgba8,
    /// True obstacle outlines in the top view.
    pub truth_outline: Rgba8,
    /// The planned path in the top view.
    pub planned_path: Rgba8,
    /// The driven path in the top view.
    pub driven_path: Rgba8,
    /// Where the robot stood before an obstacle.
    pub stop_mark: Rgba8,
    /// Where it collided.
    pub collision_mark: Rgba8,
    /// Obstacle colours in the 3D view, one per kind (assigned in order of
    /// first appearance, then reused).
    pub kinds: [Rgba8; 6],
    /// The object types' colours, by type index (cycled past the end).
    pub types: [Rgba8; 10],
    /// Text on panels.
    pub text: Rgba8,
    /// The translucent panel behind the legend, the scale bar and labels.
    pub panel: Rgba8,
    /// The 3D view's background.
    pub sky: Rgba8,
    /// The scan plot's background.
    pub plot_background: Rgba8,
    /// The scan plot's half disc inside the outer range ring.
    pub plot_field: Rgba8,
    /// The scan plot's points.
    pub plot_point: Rgba8,
    /// The scan plot's no-echo marks.
    pub plot_miss: Rgba8,
    /// The scan plot's range rings and angle spokes.
    pub plot_grid: Rgba8,
    /// The scan plot's text and sensor mark.
    pub plot_ink: Rgba8,
}

impl Default for Palette {
    fn default() -> Palette {
        Palette {
            background: [18, 20, 26, 255],
            unknown: [54, 57, 64, 255],
            unclassified: [122, 126, 132, 255],
            floor: [214, 216, 218, 255],
            obstacle: [222, 100, 36, 255],
            overhang: [52, 168, 160, 255],
            drop_off: [150, 60, 200, 255],
            lethal: [200, 16, 32, 255],
            height_ramp: [[244, 220, 80, 255], [232, 120, 40, 255], [150, 20, 56, 255]],
            scan_point: [40, 200, 80, 255],
            robot: [36, 92, 255, 255],
            footprint: [0, 40, 140, 255],
            truth_outline: [0, 200, 255, 255],
            planned_path: [255, 255, 255, 255],
            driven_path: [255, 200, 0, 255],
            stop_mark: [0, 230, 120, 255],
            collision_mark: [255, 0, 255, 255],
            kinds: [
                [0, 190, 255, 255],
                [255, 210, 0, 255],
                [255, 90, 200, 255],
                [120, 230, 120, 255],
                [255, 150, 60, 255],
                [190, 150, 255, 255],
            ],
            types: [
                [214, 216, 218, 255],
                [176, 82, 60, 255],
                [52, 168, 160, 255],
                [0, 190, 255, 255],
                [255, 210, 0, 255],
                [255, 150, 60, 255],
                [255, 0, 255, 255],
                [150, 60, 200, 255],
                [120, 230, 120, 255],
                [222, 100, 36, 255],
            ],
            text: [240, 242, 245, 255],
            panel: [16, 18, 24, 210],
            sky: [34, 38, 48, 255],
            plot_background: [255, 255, 255, 255],
            plot_field: [236, 240, 246, 255],
            plot_point: [20, 40, 160, 255],
            plot_miss: [200, 60, 60, 255],
            plot_grid: [200, 204, 210, 255],
            plot_ink: [30, 32, 36, 255],
        }
    }
}

/// How map cells are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Colouring {
    /// Each class has its colour ([`Palette::obstacle`], …).
    #[default]
    ByClass,
    /// Obstacle cells follow [`Palette::height_ramp`] over
    /// [`Style::height_range_m`]; the other classes keep their colours
    /// (an overhang stays an overhang, whatever its height).
    ByHeight,
    /// Cells with an object type ([`crate::Cell::object_type`]) take its
    /// colour from [`Palette::types`]; the others keep their class's.
    ByType,
}

/// How the world's obstacles appear in the 3D view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ObstacleDraw {
    /// Lit, see-through surfaces.
    #[default]
    Translucent,
    /// Their feature edges (where faces meet at an angle) as lines.
    Outline,
    /// Not drawn.
    Hidden,
}

/// Drawing options shared by all views.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// The colours.
    pub palette: Palette,
    /// How cells are coloured.
    pub colouring: Colouring,
    /// Elevations mapped to the ends of the height ramp, metres.
    pub height_range_m: [f32; 2],
    /// Draw lethal cells in [`Palette::lethal`] whatever their class.
    pub mark_lethal: bool,
    /// How the 3D view draws the world's obstacles.
    pub obstacles_3d: ObstacleDraw,
    /// Opacity of translucent obstacles, 0–1.
    pub obstacle_opacity: f32,
    /// Draw the legend (top left).
    pub show_legend: bool,
    /// Draw the scale bar (bottom left; top view only).
    pub show_scale_bar: bool,
    /// Draw outline labels in the top view.
    pub label_outlines: bool,
    /// Text height in pixels; `None` picks one from the image size
    /// (`min(width, height) / 50`, between 11 and 30).
    pub text_px: Option<f32>,
    /// Free space kept between the map (or plot) and the image border, pixels.
    pub margin_px: f32,
    /// Anti-alias with 4× MSAA where the device supports it.
    pub msaa: bool,
}

impl Default for Style {
    fn default() -> Style {
        Style {
            palette: Palette::default(),
            colouring: Colouring::ByClass,
            height_range_m: [0.0, 2.0],
            mark_lethal: false,
            obstacles_3d: ObstacleDraw::Translucent,
            obstacle_opacity: 0.35,
            show_legend: true,
            show_scale_bar: true,
            label_outlines: true,
            text_px: None,
            margin_px: 16.0,
            msaa: true,
        }
    }
}

impl Style {
    /// The colour of an obstacle cell of elevation `h` under
    /// [`Colouring::ByHeight`]: the ramp's first stop at or below the low
    /// end of [`Style::height_range_m`], its last at or above the high end,
    /// linear between the stops.
    pub fn height_colour(&self, elevation_m: f32) -> Rgba8 {
        let [lo, hi] = self.height_range_m;
        let span = hi - lo;
        let t = if span > 0.0 && elevation_m.is_finite() {
            ((elevation_m - lo) / span).clamp(0.0, 1.0)
        } else if elevation_m >= hi {
            1.0
        } else {
            0.0
        };
        let ramp = &self.palette.height_ramp;
        let (a, b, f) = if t <= 0.5 {
            (ramp[0], ramp[1], t * 2.0)
        } else {
            (ramp[1], ramp[2], t * 2.0 - 1.0)
        };
        mix(a, b, f)
    }

    /// The colour a cell is drawn in.
    pub fn cell_colour(&self, cell: &Cell) -> Rgba8 {
        let p = &self.palette;
        if !cell.known {
            return p.unknown;
        }
        if self.mark_lethal && cell.lethal {
            return p.lethal;
        }
        if let (Colouring::ByType, Some(t)) = (self.colouring, cell.object_type) {
            return p.types[usize::from(t) % p.types.len()];
        }
        match cell.class {
            CellClass::Unknown => p.unclassified,
            CellClass::Floor => p.floor,
            CellClass::Obstacle => match self.colouring {
                Colouring::ByClass | Colouring::ByType => p.obstacle,
                Colouring::ByHeight => self.height_colour(cell.elevation_m),
            },
            CellClass::Overhang => p.overhang,
            CellClass::DropOff => p.drop_off,
        }
    }

    /// The text height for an image of this size, pixels.
    pub fn text_px_for(&self, size: (u32, u32)) -> f32 {
        raster::text_px_for(self.text_px, size)
    }
}

/// A colour as four floats in 0–1.
pub(crate) fn to_f32(c: Rgba8) -> [f32; 4] {
    c.map(|v| f32::from(v) / 255.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CellClass;

    #[test]
    fn by_type_a_typed_cell_takes_its_type_s_colour_and_the_others_their_class_s() {
        let style = Style {
            colouring: Colouring::ByType,
            ..Style::default()
        };
        let p = &style.palette;
        let wall = Cell {
            object_type: Some(1),
            ..Cell::sensed(CellClass::Obstacle, 1.0)
        };
        assert_eq!(style.cell_colour(&wall), p.types[1]);
        // Past the palette's end the colours cycle.
        let far = Cell {
            object_type: Some(11),
            ..wall
        };
        assert_eq!(style.cell_colour(&far), p.types[1]);
        let untyped = Cell::sensed(CellClass::Overhang, 0.7);
        assert_eq!(style.cell_colour(&untyped), p.overhang);
        // Unseen stays unseen, typed or not; by class the type is ignored.
        let unseen = Cell {
            object_type: Some(1),
            ..Cell::UNSEEN
        };
        assert_eq!(style.cell_colour(&unseen), p.unknown);
        assert_eq!(Style::default().cell_colour(&wall), p.obstacle);
        // Every type's colour differs from the others and from the unknown's.
        for (i, a) in p.types.iter().enumerate() {
            assert_ne!(*a, p.unknown);
            for b in &p.types[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }
}
