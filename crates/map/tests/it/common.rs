//! Driving a mapper through an analytic scene.
#![allow(dead_code)]

use map::synth::Scene;
use map::{Cell, CellIndex, Grid, MapConfig, Mapper};
use scan::{Motion, Mount, Pose2, StampedPose, Units, Variant};

/// The LMS 200 at 180°/0.5°: one scan every 26.64 ms.
pub const VARIANT: Variant = Variant::FOV180_RES05;

/// The seed paper's mount: 12° down at 1.1 m.
pub fn seed_mount() -> Mount {
    Mount::from_tilt_height_deg(12.0, 1.1).unwrap()
}

/// Drives along +x (heading `yaw`) from `from` at `speed` m/s for `scans`
/// scans starting with scan number `first`, fusing each.
pub struct Drive {
    pub mapper: Mapper,
    pub mount: Mount,
    pub pose: Pose2,
    pub scan_index: u64,
}

impl Drive {
    pub fn new(config: MapConfig, mount: Mount, start: Pose2) -> Drive {
        Drive {
            mapper: Mapper::new(config, mount).unwrap(),
            mount,
            pose: start,
            scan_index: 0,
        }
    }

    /// Runs `scans` scans at `speed` m/s along the current heading.
    pub fn run(&mut self, scene: &Scene, speed: f64, scans: usize) {
        let dt = VARIANT.scan_duration_s();
        for _ in 0..scans {
            let t0 = self.scan_index as f64 * dt;
            let (s, c) = self.pose.yaw.sin_cos();
            let end = Pose2::new(
                self.pose.x + c * speed * dt,
                self.pose.y + s * speed * dt,
                self.pose.yaw,
            );
            let motion = Motion {
                start: StampedPose {
                    t_s: t0,
                    pose: self.pose,
                },
                end: StampedPose {
                    t_s: t0 + dt,
                    pose: end,
                },
            };
            let scan = scene.scan(VARIANT, Units::Mm, &self.mount, motion, self.scan_index, t0);
            self.mapper.integrate(&scan);
            self.pose = end;
            self.scan_index += 1;
        }
    }

    /// Scans needed to cover `metres` at `speed`.
    pub fn scans_for(metres: f64, speed: f64) -> usize {
        (metres / speed / VARIANT.scan_duration_s()).ceil() as usize
    }

    pub fn grid(&self) -> &Grid {
        self.mapper.grid()
    }
}

/// The cells whose centres lie in the world rectangle [x0, x1] × [y0, y1].
pub fn cells_in(grid: &Grid, (x0, y0): (f64, f64), (x1, y1): (f64, f64)) -> Vec<(CellIndex, Cell)> {
    grid.cells()
        .filter(|(c, _)| {
            let (x, y) = grid.cell_center(*c);
            (x0..=x1).contains(&x) && (y0..=y1).contains(&y)
        })
        .map(|(c, cell)| (c, *cell))
        .collect()
}

/// The fraction of `cells` for which `pred` holds.
pub fn fraction(cells: &[(CellIndex, Cell)], pred: impl Fn(&Cell) -> bool) -> f64 {
    assert!(!cells.is_empty(), "no cells in the region");
    cells.iter().filter(|(_, c)| pred(c)).count() as f64 / cells.len() as f64
}
