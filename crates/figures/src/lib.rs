//! The cowcatcher's figures from its own types: the map ([`map::Grid`]),
//! the world ([`world::World`]), the robot ([`scenario::RobotSpec`]) and the
//! last scan ([`scan::Scan`]) turned into the renderer's plain scenes
//! ([`render::TopScene`], [`render::Scene3d`], [`render::ScanPlot`]) and
//! rendered to PNG.
//!
//! The renderer knows none of these crates; this crate is the bridge, so
//! that `render` stays free of the domain and the domain free of wgpu.
//!
//! - [`render_grid`] copies the map's window cell for cell (a cell no beam
//!   reached is [`render::Cell::UNSEEN`]; see [`render_cell`]);
//!   [`render_grid_typed`] adds each cell's leading object type from the
//!   type layer.
//! - [`obstacle_meshes`] gives the world's obstacles as triangle meshes with
//!   their ids and kinds, [`obstacle_outlines`] their plan outlines.
//! - [`scan_points_world`] puts a scan's returns in the world, beam by beam
//!   from the pose of its own time; [`scan_plot`] draws the scan in its plane.
//! - A [`Snapshot`] gathers one moment — from a finished run with
//!   [`Snapshot::of_run`], from a mapper and its last scan (a replay) with
//!   [`Snapshot::of_mapper`], or field by field — and renders the
//!   [`View`]s, or writes them all with [`Snapshot::write_figures`]
//!   (`DIR/<stem>-top.png`, `-3d.png`, `-scan.png`, and for a run, whose
//!   snapshot has the type layer, `-types.png`: the top view coloured by
//!   object type, the types in its legend).
//!
//! # Example
//! ```
//! use figures::{Snapshot, View};
//! use map::{MapConfig, Mapper, synth::Scene};
//! use render::{Cell, Footprint, Pose, RenderError, Renderer, Style};
//! use scan::{Motion, Mount, Pose2, Units, Variant};
//!
//! // Three scans of a hallway with a table, from a 12° mount at 1.1 m.
//! let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
//! let scene = Scene::hallway_with_table();
//! let mut mapper = Mapper::new(MapConfig::default(), mount).unwrap();
//! let mut last = None;
//! for i in 0..3u64 {
//!     let t = i as f64 * 0.03;
//!     let motion = Motion::stationary(Pose2::default(), t);
//!     let scan = scene.scan(Variant::FOV180_RES05, Units::Mm, &mount, motion, i, t);
//!     mapper.integrate(&scan);
//!     last = Some(scan);
//! }
//! let scan = last.unwrap();
//! // No scenario, no world: the renderer's default footprint, the map's robot height.
//! let snapshot = Snapshot::of_mapper("hallway", &mapper, &scan, None, None);
//! assert_eq!(snapshot.robot.pose, Pose::default());
//! assert_eq!(snapshot.robot.footprint, Footprint::default());
//!
//! let top = snapshot.top_scene();
//! // The default map is 16 m at 5 cm: 320 × 320 cells, the robot's cell at (160, 160).
//! assert_eq!((top.grid.width, top.grid.height), (320, 320));
//! assert_eq!(top.grid.cell_at(0.0, 0.0), Some((160, 160)));
//! // 7 m behind the robot no beam has been.
//! let (col, row) = top.grid.cell_at(-7.0, 0.0).unwrap();
//! assert_eq!(top.grid.get(col, row), Some(&Cell::UNSEEN));
//! // Every echo of the last scan is a point in the top view.
//! let echoes = scan.beams.iter().filter(|b| b.reading.range_m().is_some()).count();
//! assert_eq!(top.scan_points_xy.len(), echoes);
//!
//! let mut renderer = match Renderer::new() {
//!     Ok(renderer) => renderer,
//!     Err(RenderError::NoAdapter(why)) => {
//!         eprintln!("SKIPPED: no wgpu adapter ({why})");
//!         return Ok(());
//!     }
//!     Err(e) => return Err(e.into()),
//! };
//! let image = snapshot.render(&mut renderer, View::Top, (320, 180), &Style::default())?;
//! assert_eq!(image.dimensions(), (320, 180));
//! # Ok::<(), figures::FigureError>(())
//! ```
//!
//! # Limitations
//! - The world's meshes are read back from its OBJ export
//!   ([`world::World::write_obj`]), the one triangulation of its parts, at
//!   the export's precision (1 µm); the world crate has no mesh API yet.
//! - Outlines are per part, each part's convex hull seen from above (round
//!   parts as 24-gons); a wall polyline is its segments' rectangles, and a
//!   part lying wholly within another of the same obstacle is not drawn.
//! - The map is drawn in its odometry frame and the world's truth in the
//!   world frame: with odometry noise the two drift apart in the figures,
//!   as they do in the map.
//! - A cell beams only passed over (never a return) is "seen, not
//!   classified", not unknown: the scanner looked through it.
//! - The building's walls and doors ([`BUILDING_KINDS`]) are not overlaid
//!   as truth: a wall the map missed shows only as missing obstacle cells.
//! - The 3D camera ([`camera_3d`]) moves with the robot (by default 8 m
//!   behind, 3 m to its left, 6.5 m up); [`CameraPlacement`] places it
//!   elsewhere relative to the robot (`cowcatcher render --camera ...`).
//!   The top view shows the whole map window, so at 1200 px a 16 m window
//!   draws a 5 cm cell about 2 px wide.

mod cells;
mod error;
mod obstacles;
mod scans;
mod snapshot;

pub use cells::{render_cell, render_class, render_grid, render_grid_typed};
pub use error::FigureError;
pub use obstacles::{
    clip_outline, convex_hull, footprint_meets, obstacle_meshes, obstacle_outlines, outlines_of,
    plan_hull,
};
pub use scans::{scan_plot, scan_points_world};
pub use snapshot::{
    BUILDING_KINDS, CameraPlacement, Snapshot, Trail, View, camera_3d, figure_path, robot,
};
