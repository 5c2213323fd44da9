//! Tests that render and look at the pixels.
//!
//! Positions are worked out by hand from the documented layout rules, not
//! taken from the renderer. All tests share one renderer (opening a device
//! on lavapipe takes a while). Without an adapter they fail when `CI` is
//! set and otherwise print "SKIPPED" and pass.

use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use std::io::Write;
use std::sync::{Mutex, OnceLock};

use render::synthetic::{Room, tilted_scan};
use render::{
    Camera, Cell, CellClass, Colouring, Footprint, Grid, ObstacleMesh, Outline, Pose, RenderError,
    Renderer, Rgba8, RgbaImage, Robot, ScanPlot, Scene3d, Style, TopScene,
};

enum Shared {
    Ready(Box<Mutex<Renderer>>),
    NoAdapter(String),
    Broken(String),
}

/// Runs `f` with the shared renderer, or skips (fails under `CI`) when
/// there is no adapter.
fn with_renderer(f: impl FnOnce(&mut Renderer)) {
    static SHARED: OnceLock<Shared> = OnceLock::new();
    let shared = SHARED.get_or_init(|| match Renderer::new() {
        Ok(r) => Shared::Ready(Box::new(Mutex::new(r))),
        Err(RenderError::NoAdapter(why)) => Shared::NoAdapter(why),
        Err(e) => Shared::Broken(e.to_string()),
    });
    match shared {
        Shared::Ready(renderer) => f(&mut renderer
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())),
        Shared::NoAdapter(why) if std::env::var_os("CI").is_none() => {
            // Straight to stderr: the harness captures eprintln! of passing tests.
            let _ = writeln!(
                std::io::stderr(),
                "SKIPPED: no wgpu adapter ({why}); install mesa-vulkan-drivers to run the renderer's tests"
            );
        }
        Shared::NoAdapter(why) => panic!("CI is set but there is no wgpu adapter: {why}"),
        Shared::Broken(why) => panic!("the renderer could not start: {why}"),
    }
}

/// Only the map: no legend, scale bar or labels in the way.
fn bare() -> Style {
    Style {
        show_legend: false,
        show_scale_bar: false,
        label_outlines: false,
        ..Style::default()
    }
}

fn px(img: &RgbaImage, x: f64, y: f64) -> Rgba8 {
    img.get_pixel(x.floor() as u32, y.floor() as u32).0
}

/// A 4 m × 3 m map at 10 cm (40 × 30 cells), origin (−2, −1.5), all floor.
fn floor_grid() -> Grid {
    let mut grid = Grid::unseen(-2.0, -1.5, 0.1, 40, 30);
    for c in grid.cells.iter_mut() {
        *c = Cell::sensed(CellClass::Floor, 0.0);
    }
    grid
}

fn set_block(grid: &mut Grid, cols: std::ops::Range<u32>, rows: std::ops::Range<u32>, cell: Cell) {
    for row in rows {
        for col in cols.clone() {
            *grid.get_mut(col, row).expect("inside the grid") = cell;
        }
    }
}

/// The documented top-view rule: robot at the image centre, whole grid in
/// view at the largest scale that fits inside the margins.
struct HandLayout {
    centre_px: (f64, f64),
    robot: (f64, f64),
    scale: f64,
}

impl HandLayout {
    fn new(grid: &Grid, robot: (f64, f64), size: (u32, u32), margin: f64) -> HandLayout {
        let (x0, y0) = (grid.origin_x_m, grid.origin_y_m);
        let x1 = x0 + f64::from(grid.width) * grid.resolution_m;
        let y1 = y0 + f64::from(grid.height) * grid.resolution_m;
        let span_x = 2.0 * (robot.0 - x0).max(x1 - robot.0);
        let span_y = 2.0 * (robot.1 - y0).max(y1 - robot.1);
        let (w, h) = (f64::from(size.0), f64::from(size.1));
        HandLayout {
            centre_px: (w / 2.0, h / 2.0),
            robot,
            scale: ((w - 2.0 * margin) / span_x).min((h - 2.0 * margin) / span_y),
        }
    }

    fn cell_centre(&self, grid: &Grid, col: u32, row: u32) -> (f64, f64) {
        let x = grid.origin_x_m + (f64::from(col) + 0.5) * grid.resolution_m;
        let y = grid.origin_y_m + (f64::from(row) + 0.5) * grid.resolution_m;
        (
            self.centre_px.0 + (x - self.robot.0) * self.scale,
            self.centre_px.1 - (y - self.robot.1) * self.scale,
        )
    }
}

fn centroid_of(
    img: &RgbaImage,
    colour: Rgba8,
    window: (u32, u32, u32, u32),
) -> Option<(f64, f64, usize)> {
    let (x0, y0, x1, y1) = window;
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for y in y0..y1.min(img.height()) {
        for x in x0..x1.min(img.width()) {
            if img.get_pixel(x, y).0 == colour {
                sx += f64::from(x) + 0.5;
                sy += f64::from(y) + 0.5;
                n += 1;
            }
        }
    }
    (n > 0).then(|| (sx / n as f64, sy / n as f64, n))
}

#[test]
fn the_robot_icon_is_at_the_image_centre_wherever_the_robot_is_in_the_grid() {
    with_renderer(|r| {
        // The robot is off the grid's centre and turned; the view still
        // centres on it.
        let mut grid = floor_grid();
        grid.origin_x_m += 10.7;
        grid.origin_y_m -= 3.2;
        let yaw = 2.0;
        let robot = Robot {
            pose: Pose {
                x_m: 10.0,
                y_m: -3.0,
                yaw_rad: yaw,
            },
            footprint: Footprint::default(),
        };
        let scene = TopScene {
            grid,
            robot,
            ..Default::default()
        };
        let style = Style::default();
        let img = r.top(&scene, (400, 300), &style).expect("renders");
        let robot_colour = style.palette.robot;
        assert_eq!(img.get_pixel(200, 150).0, robot_colour);
        let (cx, cy, n) =
            centroid_of(&img, robot_colour, (150, 100, 250, 200)).expect("robot pixels");
        assert!(n > 40, "the icon covers {n} pixels");
        assert!(
            (cx - 200.0).abs() < 1.0 && (cy - 150.0).abs() < 1.0,
            "icon centroid at ({cx}, {cy})"
        );
        // The icon points along the heading: halfway out to its extent it
        // covers the way ahead (y down on screen) and not the way back.
        let extent = (150..250)
            .flat_map(|y| (100..300).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get_pixel(x, y).0 == robot_colour)
            .map(|(x, y)| (f64::from(x) + 0.5 - 200.0).hypot(f64::from(y) + 0.5 - 150.0))
            .fold(0.0, f64::max);
        assert!(extent > 8.0, "icon extent {extent} px");
        let (dx, dy) = (yaw.cos() * extent / 2.0, -yaw.sin() * extent / 2.0);
        assert_eq!(px(&img, 200.0 + dx, 150.0 + dy), robot_colour, "ahead");
        assert_ne!(px(&img, 200.0 - dx, 150.0 - dy), robot_colour, "behind");
    });
}

#[test]
fn a_cell_never_seen_has_the_unknown_colour_and_floor_the_floor_colour() {
    with_renderer(|r| {
        let mut grid = floor_grid();
        set_block(&mut grid, 33..37, 18..22, Cell::UNSEEN);
        let scene = TopScene {
            grid: grid.clone(),
            robot: Robot::default(),
            ..Default::default()
        };
        let style = Style::default();
        // Odd sizes: rows are padded for the copy and must come back unpadded.
        for size in [(401, 301), (257, 333)] {
            let img = r.top(&scene, size, &style).expect("renders");
            assert_eq!(img.dimensions(), size);
            let at = HandLayout::new(&grid, (0.0, 0.0), size, f64::from(style.margin_px));
            for (col, row) in [(34, 19), (35, 20), (36, 21)] {
                let (x, y) = at.cell_centre(&grid, col, row);
                assert_eq!(
                    px(&img, x, y),
                    style.palette.unknown,
                    "unseen cell ({col}, {row}) at {size:?}"
                );
            }
            let (x, y) = at.cell_centre(&grid, 30, 10);
            assert_eq!(
                px(&img, x, y),
                style.palette.floor,
                "floor cell at {size:?}"
            );
            // Outside the grid: the background.
            assert_eq!(
                img.get_pixel(size.0 - 2, size.1 / 2).0,
                style.palette.background
            );
        }
    });
}

#[test]
fn obstacle_cells_have_the_obstacle_colour_by_class_and_by_height() {
    with_renderer(|r| {
        let mut grid = floor_grid();
        set_block(
            &mut grid,
            30..33,
            20..23,
            Cell::sensed(CellClass::Obstacle, 3.0),
        );
        set_block(
            &mut grid,
            30..33,
            5..8,
            Cell::sensed(CellClass::Obstacle, 0.0),
        );
        set_block(
            &mut grid,
            24..27,
            20..23,
            Cell::sensed(CellClass::Overhang, 0.7),
        );
        set_block(
            &mut grid,
            24..27,
            5..8,
            Cell::sensed(CellClass::DropOff, -0.4),
        );
        let scene = TopScene {
            grid: grid.clone(),
            robot: Robot::default(),
            ..Default::default()
        };
        let size = (400, 300);
        let by_class = Style::default();
        let img = r.top(&scene, size, &by_class).expect("renders");
        let at = HandLayout::new(&grid, (0.0, 0.0), size, f64::from(by_class.margin_px));
        let colour_at = |img: &RgbaImage, col, row| {
            let (x, y) = at.cell_centre(&grid, col, row);
            px(img, x, y)
        };
        let p = &by_class.palette;
        assert_eq!(colour_at(&img, 31, 21), p.obstacle);
        assert_eq!(colour_at(&img, 31, 6), p.obstacle);
        assert_eq!(colour_at(&img, 25, 21), p.overhang);
        assert_eq!(colour_at(&img, 25, 6), p.drop_off);

        // By height over 0–2 m: 3 m is past the top of the ramp, 0 m at its foot.
        let by_height = Style {
            colouring: Colouring::ByHeight,
            ..Style::default()
        };
        let img = r.top(&scene, size, &by_height).expect("renders");
        assert_eq!(colour_at(&img, 31, 21), p.height_ramp[2]);
        assert_eq!(colour_at(&img, 31, 6), p.height_ramp[0]);
        assert_eq!(
            colour_at(&img, 25, 21),
            p.overhang,
            "overhangs keep their class colour"
        );

        // Lethal marking overrides the class.
        let lethal = Style {
            mark_lethal: true,
            ..Style::default()
        };
        let img = r.top(&scene, size, &lethal).expect("renders");
        assert_eq!(colour_at(&img, 31, 21), p.lethal);
        assert_eq!(colour_at(&img, 25, 21), p.overhang, "a non-lethal overhang");
    });
}

#[test]
fn a_wider_image_of_the_same_map_shows_the_same_content_centred() {
    with_renderer(|r| {
        // An asymmetric pattern, so a mirrored or shifted copy would differ.
        let mut grid = floor_grid();
        set_block(&mut grid, 2..9, 3..6, Cell::UNSEEN);
        set_block(
            &mut grid,
            30..32,
            20..28,
            Cell::sensed(CellClass::Obstacle, 1.0),
        );
        set_block(
            &mut grid,
            12..15,
            22..23,
            Cell::sensed(CellClass::DropOff, -0.3),
        );
        let scene = TopScene {
            grid,
            robot: Robot::default(),
            outlines: vec![Outline {
                label: String::new(),
                points_xy: vec![[0.9, 0.4], [1.3, 0.4], [1.1, 1.0]],
            }],
            scan_points_xy: vec![[1.05, -0.35], [-1.2, 0.8]],
            ..Default::default()
        };
        let style = bare();
        // Both are limited by their height, so both draw at the same scale.
        let narrow = r.top(&scene, (300, 200), &style).expect("renders");
        let wide = r.top(&scene, (450, 200), &style).expect("renders");
        let shift = 75;
        let mut same = 0;
        let mut total = 0;
        let mut colours = HashMap::new();
        for y in 0..200 {
            for x in 0..300 {
                let a = narrow.get_pixel(x, y).0;
                total += 1;
                if a == wide.get_pixel(x + shift, y).0 {
                    same += 1;
                }
                *colours.entry(a).or_insert(0) += 1;
            }
        }
        // Anti-aliased edges may round differently at sub-pixel offsets.
        assert!(
            same as f64 >= total as f64 * 0.999,
            "{same} of {total} pixels agree"
        );
        assert!(
            colours.len() >= 5,
            "the pattern has {} colours",
            colours.len()
        );
        // The extra width is margin on both sides.
        for y in (0..200).step_by(10) {
            for x in (0..shift).step_by(5) {
                assert_eq!(wide.get_pixel(x, y).0, style.palette.background);
                assert_eq!(wide.get_pixel(449 - x, y).0, style.palette.background);
            }
        }
    });
}

#[test]
fn the_scan_view_puts_a_point_at_ninety_degrees_straight_up_from_the_sensor() {
    with_renderer(|r| {
        let style = bare();
        let ink = style.palette.plot_point;
        let sensor = style.palette.robot;
        // One echo per plot, so each plot's point pixels are that echo.
        let one = |angle: f64, range: f64| ScanPlot {
            angles_rad: vec![angle, 1.0],
            ranges_m: vec![Some(range), None],
            max_range_m: 8.0,
            title: None,
        };
        let size = (500, 320);
        let window = (0, 0, size.0, size.1);
        let locate = |r: &mut Renderer, plot: &ScanPlot| {
            let img = r.scan(plot, size, &style).expect("renders");
            let s = centroid_of(&img, sensor, window).expect("sensor mark");
            let p = centroid_of(&img, ink, window).expect("echo");
            (s, p)
        };
        let (s, up) = locate(r, &one(FRAC_PI_2, 3.0));
        assert!(
            (up.0 - s.0).abs() < 1.0,
            "90° point at x {} vs sensor {}",
            up.0,
            s.0
        );
        assert!(up.1 < s.1 - 20.0, "the 90° point is above the sensor");
        let (_, right) = locate(r, &one(0.0, 8.0));
        assert!(
            (right.1 - s.1).abs() < 1.0 && right.0 > s.0,
            "0° is to the right"
        );
        let (_, left) = locate(r, &one(PI, 8.0));
        assert!(
            (left.1 - s.1).abs() < 1.0 && left.0 < s.0,
            "180° is to the left"
        );
        // Ranges are to one scale: 3 m up is 3/8 of 8 m across.
        let radius = right.0 - s.0;
        assert!((s.0 - left.0 - radius).abs() < 1.0);
        assert!(((s.1 - up.1) - radius * 3.0 / 8.0).abs() < 1.0);
        let (_, diagonal) = locate(r, &one(FRAC_PI_4, 4.0));
        let half = radius / 2.0 / 2f64.sqrt();
        assert!((diagonal.0 - s.0 - half).abs() < 1.0 && (s.1 - diagonal.1 - half).abs() < 1.0);
    });
}

/// The most common colour's share and the number of colours holding at
/// least 0.1 % of the pixels each.
fn colour_spread(img: &RgbaImage) -> (f64, usize) {
    let mut counts: HashMap<[u8; 4], usize> = HashMap::new();
    for p in img.pixels() {
        *counts.entry(p.0).or_insert(0) += 1;
    }
    let total = (img.width() * img.height()) as f64;
    let top = counts.values().copied().max().unwrap_or(0) as f64 / total;
    let notable = counts
        .values()
        .filter(|&&n| n as f64 >= total * 0.001)
        .count();
    (top, notable)
}

#[test]
fn every_view_is_a_picture() {
    with_renderer(|r| {
        let room = Room::new(8.0, 0.05, 40, 3);
        let style = Style::default();
        let size = (320, 180);
        let views = [
            ("top", r.top(&room.top_scene(), size, &style)),
            ("3d", r.view_3d(&room.scene_3d(), size, &style)),
            ("scan", r.scan(&tilted_scan(0.9, 0.35), size, &style)),
        ];
        for (name, img) in views {
            let img = img.unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(img.dimensions(), size, "{name}");
            let (top, notable) = colour_spread(&img);
            assert!(
                top < 0.9,
                "{name}: one colour fills {:.0} % of the frame",
                top * 100.0
            );
            assert!(
                notable >= 4,
                "{name}: only {notable} colours cover 0.1 % or more"
            );
            assert!(
                img.pixels().all(|p| p.0[3] == 255),
                "{name}: the image is opaque"
            );
        }
        // The legend is text: at 20 px, glyph stems come out in the text colour.
        let large = Style {
            text_px: Some(20.0),
            ..Style::default()
        };
        let img = r
            .top(&room.top_scene(), (480, 270), &large)
            .expect("renders");
        let (_, _, n) =
            centroid_of(&img, large.palette.text, (0, 0, 240, 270)).expect("legend text");
        assert!(n > 100, "{n} text pixels in the legend");
    });
}

#[test]
fn a_saved_png_reads_back_as_the_same_image() {
    with_renderer(|r| {
        let img = r
            .scan(&tilted_scan(0.9, 0.35), (123, 77), &Style::default())
            .expect("renders");
        let path = std::env::temp_dir().join(format!("render-test-{}.png", std::process::id()));
        render::save_png(&img, &path).expect("saves");
        let back = raster::read_png(&path).expect("reads");
        std::fs::remove_file(&path).ok();
        assert_eq!(back, img);
        let missing = std::path::Path::new("/nonexistent-dir/x.png");
        assert!(matches!(
            render::save_png(&img, missing),
            Err(RenderError::Save { .. })
        ));
    });
}

/// Looking straight down from 5 m with a 60° field of view, heading up.
fn camera_from_above() -> Camera {
    Camera {
        eye: [0.0, 0.0, 5.0],
        target: [0.0, 0.0, 0.0],
        fov_y_rad: 60f64.to_radians(),
    }
}

/// Pinhole projection for `camera_from_above` with the robot facing +x:
/// world +x is up on screen, world +y to the left.
fn project_from_above(x: f64, y: f64, z: f64, size: (u32, u32)) -> (f64, f64) {
    let f = f64::from(size.1) / 2.0 / (30f64.to_radians()).tan();
    let depth = 5.0 - z;
    (
        f64::from(size.0) / 2.0 - y / depth * f,
        f64::from(size.1) / 2.0 - x / depth * f,
    )
}

/// Whether `c` is `base` scaled by one factor in 0.3–1.05 (lit, not tinted).
fn is_shade_of(c: Rgba8, base: Rgba8) -> bool {
    let k: Vec<f64> = (0..3)
        .map(|i| f64::from(c[i]) / f64::from(base[i].max(1)))
        .collect();
    k.iter().all(|&v| (0.3..=1.05).contains(&v)) && k.iter().all(|&v| (v - k[0]).abs() < 0.03)
}

#[test]
fn the_3d_view_projects_columns_and_scan_points_where_a_pinhole_camera_would() {
    with_renderer(|r| {
        let mut grid = floor_grid();
        // A 0.3 m × 0.3 m, 1 m tall obstacle column centred at (1.05, 0.75).
        set_block(
            &mut grid,
            29..32,
            21..24,
            Cell::sensed(CellClass::Obstacle, 1.0),
        );
        let scene = Scene3d {
            grid,
            robot: Robot::default(),
            robot_height_m: 0.4,
            scan_points: vec![[-1.0, -0.8, 0.0]],
            obstacles: Vec::new(),
            camera: Some(camera_from_above()),
            title: None,
        };
        let style = bare();
        let size = (400, 300);
        let img = r.view_3d(&scene, size, &style).expect("renders");
        let p = &style.palette;
        // The column's top, 4 m from the eye.
        let (x, y) = project_from_above(1.05, 0.75, 1.0, size);
        assert!(
            is_shade_of(px(&img, x, y), p.obstacle),
            "column top is {:?}",
            px(&img, x, y)
        );
        // The floor beside it.
        let (x, y) = project_from_above(1.05, -0.75, 0.0, size);
        assert!(
            is_shade_of(px(&img, x, y), p.floor),
            "floor is {:?}",
            px(&img, x, y)
        );
        // Scan points are unlit: exactly their colour.
        let (x, y) = project_from_above(-1.0, -0.8, 0.0, size);
        assert_eq!(px(&img, x, y), p.scan_point);
        // The robot box is at the centre, below the eye.
        // 14 px below and 10 px right of the centre is 0.25 m behind and
        // 0.18 m right of the robot on its 0.4 m high top: on the box, behind
        // the heading arrow.
        let c = img.get_pixel(210, 164).0;
        assert!(is_shade_of(c, p.robot), "robot is {c:?}");
    });
}

#[test]
fn translucent_obstacles_tint_what_is_behind_them_and_outlines_do_not() {
    with_renderer(|r| {
        let grid = floor_grid();
        let block = ObstacleMesh::cuboid("b1", "crate", [0.8, -1.0, 0.0], [1.4, -0.4, 0.5]);
        let scene = Scene3d {
            grid,
            robot: Robot::default(),
            robot_height_m: 0.4,
            scan_points: Vec::new(),
            obstacles: vec![block],
            camera: Some(camera_from_above()),
            title: None,
        };
        let size = (400, 300);
        let inside = project_from_above(1.1, -0.7, 0.5, size);
        let translucent = r.view_3d(&scene, size, &bare()).expect("renders");
        let c = px(&translucent, inside.0, inside.1);
        let floor = bare().palette.floor;
        assert!(
            !is_shade_of(c, floor),
            "the floor under a translucent crate is tinted: {c:?}"
        );
        let outline = Style {
            obstacles_3d: render::ObstacleDraw::Outline,
            ..bare()
        };
        let img = r.view_3d(&scene, size, &outline).expect("renders");
        let c = px(&img, inside.0, inside.1);
        assert!(
            is_shade_of(c, floor),
            "inside an outline the floor shows plainly: {c:?}"
        );
    });
}

#[test]
fn sizes_beyond_the_device_and_broken_scenes_are_errors_not_panics() {
    with_renderer(|r| {
        let scene = TopScene {
            grid: floor_grid(),
            ..Default::default()
        };
        let style = Style::default();
        for size in [(0, 10), (10, 0), (r.max_image_side() + 1, 8)] {
            match r.top(&scene, size, &style) {
                Err(RenderError::InvalidSize {
                    width,
                    height,
                    reason,
                }) => {
                    assert_eq!((width, height), size);
                    assert!(!reason.is_empty());
                }
                other => panic!("{size:?}: {other:?}"),
            }
        }
        let mut short = scene.clone();
        short.grid.cells.pop();
        assert!(
            matches!(r.top(&short, (64, 64), &style), Err(RenderError::InvalidScene(m)) if m.contains("1199 cells"))
        );
        let mut lost = scene.clone();
        lost.robot.pose.x_m = f64::NAN;
        assert!(matches!(
            r.top(&lost, (64, 64), &style),
            Err(RenderError::InvalidScene(_))
        ));
        let mut zero = scene.clone();
        zero.grid.resolution_m = 0.0;
        assert!(matches!(
            r.top(&zero, (64, 64), &style),
            Err(RenderError::InvalidScene(_))
        ));
        let plot = ScanPlot {
            angles_rad: vec![0.0, 1.0],
            ranges_m: vec![Some(1.0)],
            max_range_m: 8.0,
            title: None,
        };
        assert!(matches!(
            r.scan(&plot, (64, 64), &style),
            Err(RenderError::InvalidScene(_))
        ));
        let blind = Scene3d {
            grid: floor_grid(),
            camera: Some(Camera {
                eye: [1.0, 1.0, 1.0],
                target: [1.0, 1.0, 1.0],
                fov_y_rad: 1.0,
            }),
            ..Default::default()
        };
        assert!(matches!(
            r.view_3d(&blind, (64, 64), &style),
            Err(RenderError::InvalidScene(_))
        ));
        // A grid wider than the largest texture is refused, not tiled.
        let wide = TopScene {
            grid: Grid::unseen(0.0, 0.0, 0.01, r.max_image_side() + 1, 1),
            robot: Robot {
                pose: Pose {
                    x_m: 1.0,
                    y_m: 0.005,
                    yaw_rad: 0.0,
                },
                ..Robot::default()
            },
            ..Default::default()
        };
        assert!(
            matches!(r.top(&wide, (64, 64), &style), Err(RenderError::InvalidScene(m)) if m.contains("map image"))
        );
        // The renderer still works after all that.
        assert!(r.top(&scene, (64, 64), &style).is_ok());
    });
}

#[test]
fn garbage_values_inside_a_scene_are_drawn_around() {
    with_renderer(|r| {
        let mut grid = floor_grid();
        grid.cells[5].elevation_m = f32::NAN;
        grid.cells[6] = Cell::sensed(CellClass::Obstacle, f32::INFINITY);
        let top = TopScene {
            grid: grid.clone(),
            robot: Robot::default(),
            outlines: vec![Outline {
                label: "nan".into(),
                points_xy: vec![[f64::NAN, 0.0], [1.0, 1.0], [1.0, 0.0]],
            }],
            scan_points_xy: vec![[f64::INFINITY, 1.0]],
            title: Some(String::new()),
            planned_path_xy: vec![[f64::NAN, 0.0], [1e300, -1e300], [1.0, 1.0]],
            driven_path_xy: vec![[0.0, f64::INFINITY], [1.0, 1.0]],
            stops_xy: vec![[f64::NAN, f64::NAN]],
            collisions_xy: vec![[f64::NEG_INFINITY, 0.0]],
            type_names: vec![String::new()],
        };
        assert!(r.top(&top, (1, 1), &Style::default()).is_ok());
        // A type past the names and the palette: a colour all the same, a
        // legend row named by its number.
        let mut typed = top.clone();
        typed.grid.cells[7].object_type = Some(200);
        let by_type = Style {
            colouring: render::Colouring::ByType,
            ..Style::default()
        };
        assert!(r.top(&typed, (64, 64), &by_type).is_ok());
        assert!(r.top(&top, (97, 61), &Style::default()).is_ok());
        let scene = Scene3d {
            grid,
            robot: Robot::default(),
            scan_points: vec![[f64::NAN, 0.0, 0.0]],
            obstacles: vec![ObstacleMesh {
                positions: vec![[0.0, 0.0, f32::NAN], [1.0, 0.0, 0.0]],
                indices: vec![[0, 1, 7], [0, 0, 1]],
                ..Default::default()
            }],
            ..Default::default()
        };
        assert!(r.view_3d(&scene, (97, 61), &Style::default()).is_ok());
        let plot = ScanPlot {
            angles_rad: vec![f64::NAN, 0.5, 1.0, 2.0],
            ranges_m: vec![Some(1.0), Some(f64::NAN), Some(-1.0), Some(f64::INFINITY)],
            max_range_m: f64::NAN,
            title: None,
        };
        assert!(r.scan(&plot, (97, 61), &Style::default()).is_ok());
    });
}

#[test]
fn the_top_view_draws_the_planned_and_driven_paths_and_marks_stops_and_collisions() {
    with_renderer(|r| {
        let grid = floor_grid();
        let scene = TopScene {
            grid: grid.clone(),
            robot: Robot::default(),
            planned_path_xy: vec![[-1.5, -1.0], [1.5, -1.0]],
            driven_path_xy: vec![[-1.5, 1.0], [0.0, 1.0], [1.5, 1.0]],
            stops_xy: vec![[-1.0, -0.5]],
            collisions_xy: vec![[1.0, 0.5]],
            ..Default::default()
        };
        let style = bare();
        let size = (400, 300);
        let img = r.top(&scene, size, &style).expect("renders");
        let at = HandLayout::new(&grid, (0.0, 0.0), size, f64::from(style.margin_px));
        let world = |x: f64, y: f64| (at.centre_px.0 + x * at.scale, at.centre_px.1 - y * at.scale);
        let p = &style.palette;
        // The driven path is solid along y = 1.
        for x in [-1.2, -0.5, 0.7] {
            let (u, v) = world(x, 1.0);
            assert_eq!(px(&img, u, v), p.driven_path, "driven at x = {x}");
        }
        // The planned one is dashed, 0.25 m on and 0.25 m off from its start.
        let (u, v) = world(-1.4, -1.0);
        assert_eq!(px(&img, u, v), p.planned_path, "a dash");
        let (u, v) = world(-1.125, -1.0);
        assert_eq!(px(&img, u, v), p.floor, "a gap");
        // A cross where it collided, a ring (open in the middle) where it stood.
        let (u, v) = world(1.0, 0.5);
        assert_eq!(px(&img, u, v), p.collision_mark, "the cross's middle");
        let (u, v) = world(-1.0, -0.5);
        assert_eq!(px(&img, u, v), p.floor, "the ring's middle");
        let window = (u as u32 - 20, v as u32 - 20, u as u32 + 20, v as u32 + 20);
        let (cx, cy, n) = centroid_of(&img, p.stop_mark, window).expect("the ring");
        assert!(n > 20, "{n} ring pixels");
        assert!(
            (cx - u).abs() < 1.5 && (cy - v).abs() < 1.5,
            "ring about ({cx}, {cy})"
        );
    });
}
