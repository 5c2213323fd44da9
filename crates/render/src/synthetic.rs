//! Deterministic synthetic scenes for the example, the benchmark and smoke
//! tests: a square room of random boxes (crates, tables, poles, a stair
//! down) with a map that knows the cells around the robot and along the
//! path behind it. This is not a simulator: no ray is cast, and which true
//! obstacles the "map" misses is chosen by the seed.

use crate::scene::{
    Camera, Cell, CellClass, Footprint, Grid, ObstacleMesh, Outline, Pose, Robot, ScanPlot,
    Scene3d, TopScene,
};

/// The room, its obstacles and the map.
#[derive(Clone, Debug)]
pub struct Room {
    /// The map window (the whole room), robot at its centre facing +x.
    pub grid: Grid,
    /// The robot.
    pub robot: Robot,
    /// The true obstacles.
    pub obstacles: Vec<ObstacleMesh>,
    /// True outlines of the same obstacles.
    pub outlines: Vec<Outline>,
    /// A tilted scan's points on the floor and obstacles ahead, world xyz.
    pub scan_points: Vec<[f64; 3]>,
}

struct Placed {
    min: [f64; 2],
    max: [f64; 2],
    z: [f64; 2],
    kind: &'static str,
    class: CellClass,
    seen: bool,
}

impl Room {
    /// A `side_m` × `side_m` room mapped at `resolution_m` with `obstacles`
    /// random obstacles, drawn from `seed`.
    pub fn new(side_m: f64, resolution_m: f64, obstacles: usize, seed: u64) -> Room {
        let half = side_m / 2.0;
        let cells = (side_m / resolution_m).round().max(1.0) as u32;
        let mut grid = Grid::unseen(-half, -half, resolution_m, cells, cells);
        let robot = Robot {
            pose: Pose::default(),
            footprint: Footprint {
                length_m: 0.7,
                width_m: 0.5,
                offset_m: -0.1,
            },
        };
        let placed: Vec<Placed> = (0..obstacles as u64)
            .filter_map(|i| place(i, seed, half))
            .collect();
        mark_seen_floor(&mut grid);
        for p in placed.iter().filter(|p| p.seen) {
            stamp(&mut grid, p);
        }
        mark_stair(&mut grid, half);
        let scan_points = scan_line(&placed, half, 2.0);
        Room {
            grid,
            robot,
            obstacles: placed.iter().enumerate().map(|(i, p)| mesh(i, p)).collect(),
            outlines: placed
                .iter()
                .enumerate()
                .map(|(i, p)| outline(i, p))
                .collect(),
            scan_points,
        }
    }

    /// The top view of the room.
    pub fn top_scene(&self) -> TopScene {
        TopScene {
            grid: self.grid.clone(),
            robot: self.robot,
            outlines: self.outlines.clone(),
            scan_points_xy: self.scan_points.iter().map(|p| [p[0], p[1]]).collect(),
            title: Some("synthetic room".into()),
            ..TopScene::default()
        }
    }

    /// The 3D view of the room from the default camera.
    pub fn scene_3d(&self) -> Scene3d {
        Scene3d {
            grid: self.grid.clone(),
            robot: self.robot,
            robot_height_m: 0.45,
            scan_points: self.scan_points.clone(),
            obstacles: self.obstacles.clone(),
            camera: Some(Camera::default_for(&self.robot.pose)),
            title: Some("synthetic room".into()),
        }
    }
}

fn place(i: u64, seed: u64, half: f64) -> Option<Placed> {
    let r = |purpose| draw::Key::new(seed, (i, 0), purpose).uniform(0);
    // One in five a table, three in twenty a pole or a wall, half crates.
    let (kind, class, size, z) = match (r(0) * 20.0) as u32 {
        0..4 => (
            "table",
            CellClass::Overhang,
            [0.6 + r(1) * 0.6, 0.5 + r(2) * 0.4],
            [0.65, 0.75],
        ),
        4..7 => ("pole", CellClass::Obstacle, [0.06, 0.06], [0.0, 1.0 + r(2)]),
        7..10 => (
            "wall",
            CellClass::Obstacle,
            [0.1 + r(1) * 1.5, 0.1],
            [0.0, 2.0],
        ),
        _ => (
            "crate",
            CellClass::Obstacle,
            [0.2 + r(1) * 0.5, 0.2 + r(2) * 0.5],
            [0.0, 0.2 + r(3) * 0.8],
        ),
    };
    let (cx, cy) = (
        (r(4) * 2.0 - 1.0) * (half - 1.0),
        (r(5) * 2.0 - 1.0) * (half - 1.0),
    );
    // Keep the robot's surroundings clear.
    if cx.abs() < 1.2 && cy.abs() < 1.0 {
        return None;
    }
    Some(Placed {
        min: [cx - size[0] / 2.0, cy - size[1] / 2.0],
        max: [cx + size[0] / 2.0, cy + size[1] / 2.0],
        z,
        kind,
        class,
        seen: in_view(cx, cy) && r(6) > 0.1,
    })
}

/// What the synthetic map has seen: 5.5 m around the robot, and a 3 m wide
/// trail behind it.
fn in_view(x: f64, y: f64) -> bool {
    x * x + y * y < 5.5 * 5.5 || (x < 0.0 && y.abs() < 1.5)
}

fn mark_seen_floor(grid: &mut Grid) {
    for row in 0..grid.height {
        for col in 0..grid.width {
            let (x, y) = grid.cell_centre(col, row);
            if in_view(x, y)
                && let Some(c) = grid.get_mut(col, row)
            {
                *c = Cell::sensed(CellClass::Floor, 0.0);
            }
        }
    }
}

/// The cells a box overlaps.
fn cells_in(grid: &Grid, min: [f64; 2], max: [f64; 2]) -> Vec<(u32, u32)> {
    let span = |lo: f64, hi: f64, origin: f64, n: u32| {
        let first = ((lo - origin) / grid.resolution_m).floor().max(0.0) as u32;
        let last = ((hi - origin) / grid.resolution_m).ceil().min(f64::from(n)) as u32;
        first..last
    };
    let cols = span(min[0], max[0], grid.origin_x_m, grid.width);
    span(min[1], max[1], grid.origin_y_m, grid.height)
        .flat_map(|row| cols.clone().map(move |col| (col, row)))
        .collect()
}

fn stamp(grid: &mut Grid, p: &Placed) {
    for (col, row) in cells_in(grid, p.min, p.max) {
        let (x, y) = grid.cell_centre(col, row);
        if let (true, Some(c)) = (in_view(x, y), grid.get_mut(col, row)) {
            *c = Cell::sensed(p.class, p.z[1] as f32);
            c.lethal = p.class == CellClass::Obstacle;
        }
    }
}

/// A stair down 3 m ahead and 2 m to the right of the robot.
fn mark_stair(grid: &mut Grid, half: f64) {
    let (x0, y0) = (3.0f64.min(half - 0.5), (-2.5f64).max(-half + 0.5));
    for (col, row) in cells_in(grid, [x0, y0], [x0 + 1.0, y0 + 0.8]) {
        if let Some(c) = grid.get_mut(col, row)
            && c.known
        {
            *c = Cell::sensed(CellClass::DropOff, -0.3);
            c.lethal = true;
        }
    }
}

/// Where a tilted scan line `ahead_m` in front of the robot meets the floor
/// or the top of an obstacle.
fn scan_line(placed: &[Placed], half: f64, ahead_m: f64) -> Vec<[f64; 3]> {
    (0..=180)
        .filter_map(|k| {
            let y = -3.0 + 6.0 * f64::from(k) / 180.0;
            let x = ahead_m;
            if y.abs() > half {
                return None;
            }
            let z = placed
                .iter()
                .filter(|p| x >= p.min[0] && x <= p.max[0] && y >= p.min[1] && y <= p.max[1])
                .map(|p| p.z[1])
                .fold(0.0, f64::max);
            Some([x, y, z])
        })
        .collect()
}

fn mesh(i: usize, p: &Placed) -> ObstacleMesh {
    let f = |v: f64| v as f32;
    ObstacleMesh::cuboid(
        &format!("{}-{i}", p.kind),
        p.kind,
        [f(p.min[0]), f(p.min[1]), f(p.z[0])],
        [f(p.max[0]), f(p.max[1]), f(p.z[1])],
    )
}

fn outline(i: usize, p: &Placed) -> Outline {
    Outline {
        label: format!("{}", i + 1),
        points_xy: vec![
            [p.min[0], p.min[1]],
            [p.max[0], p.min[1]],
            [p.max[0], p.max[1]],
            [p.min[0], p.max[1]],
        ],
    }
}

/// A scan from a sensor `height_m` up, tilted down by `tilt_rad`, over a
/// flat floor with a 0.4 m box straight ahead and a dark patch without
/// echoes on the left: 181 beams at 1°, 8.183 m maximum (mm mode).
///
/// A beam at angle α in the tilted plane meets the floor at range
/// `height / (sin tilt · sin α)`, so the floor shows as a horizontal line in
/// the scan plot; beams that would land beyond the maximum have no echo.
pub fn tilted_scan(height_m: f64, tilt_rad: f64) -> ScanPlot {
    let max = 8.183;
    let angles: Vec<f64> = (0..=180).map(|d| f64::from(d).to_radians()).collect();
    let ranges = angles
        .iter()
        .enumerate()
        .map(|(deg, &a)| {
            let floor = height_m / (tilt_rad.sin() * a.sin());
            let range = if (80..=100).contains(&deg) {
                floor * 0.8
            } else {
                floor
            };
            let dark = (140..150).contains(&deg);
            (range.is_finite() && range > 0.0 && range <= max && !dark).then_some(range)
        })
        .collect();
    ScanPlot {
        angles_rad: angles,
        ranges_m: ranges,
        max_range_m: max,
        title: Some(format!(
            "tilted scan: {:.2} m up, {:.0}° down",
            height_m,
            tilt_rad.to_degrees()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_gives_the_same_room() {
        let a = Room::new(8.0, 0.1, 30, 7);
        let b = Room::new(8.0, 0.1, 30, 7);
        assert_eq!(a.grid, b.grid);
        assert_eq!(a.obstacles, b.obstacles);
        let c = Room::new(8.0, 0.1, 30, 8);
        assert_ne!(a.obstacles, c.obstacles);
    }

    #[test]
    fn a_room_has_every_class_and_unseen_corners() {
        let room = Room::new(16.0, 0.05, 150, 1);
        assert_eq!(room.grid.width, 320);
        let has = |class| room.grid.cells.iter().any(|c| c.known && c.class == class);
        for class in [
            CellClass::Floor,
            CellClass::Obstacle,
            CellClass::Overhang,
            CellClass::DropOff,
        ] {
            assert!(has(class), "{class:?}");
        }
        // The far corner ahead-left is outside the seen disc and the trail.
        assert!(!room.grid.get(319, 319).unwrap().known);
        assert!(room.obstacles.len() > 100);
    }

    #[test]
    fn the_floor_is_a_horizontal_line_in_the_scan_plane() {
        let plot = tilted_scan(0.9, 20f64.to_radians());
        let expected = 0.9 / 20f64.to_radians().sin();
        for (a, r) in plot.angles_rad.iter().zip(&plot.ranges_m) {
            let deg = a.to_degrees().round() as i64;
            if let Some(r) = r
                && !(80..=100).contains(&deg)
            {
                assert!((r * a.sin() - expected).abs() < 1e-9);
            }
        }
        // Grazing beams land beyond 8.183 m and have no echo.
        assert_eq!(plot.ranges_m[0], None);
        assert_eq!(plot.ranges_m[180], None);
    }
}
