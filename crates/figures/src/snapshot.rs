//! One moment of a run — map, robot, last scan, world — and its three figures.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use map::types::{ObjectType, TypeLayer};
use render::{
    Camera, Colouring, Footprint, Pose, Renderer, RgbaImage, Robot, ScanPlot, Scene3d, Style,
    TopScene,
};
use scan::{Mount, Pose2, Scan};
use scenario::{Outcome, RobotSpec, Scenario};
use world::{Kind, Obstacle, ObstacleIndex, World};

use crate::FigureError;
use crate::cells::{render_grid, render_grid_typed};
use crate::obstacles::{clip_outline, footprint_meets, obstacle_meshes, outlines_of};
use crate::scans::{scan_plot, scan_points_world};

/// What a figure shows: the map at one moment, the robot that made it, the
/// last scan, and (from a simulation) the world's true obstacles.
///
/// Everything is in the map's frame, the odometry frame the mapper was fed:
/// the robot stands at its odometry pose and the scan points are placed
/// from the scan's own motion. The world's obstacles are where they truly
/// are, so with odometry noise on, the map and the truth part company.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot<'a> {
    /// What the figures are of (a scenario's or a recording's name), for the titles.
    pub label: &'a str,
    /// The map.
    pub grid: &'a map::Grid,
    /// The scanner's mount (places the scan's returns in the world).
    pub mount: Mount,
    /// The last scan integrated into the map.
    pub scan: &'a Scan,
    /// The robot: its pose in the map frame and its footprint.
    pub robot: Robot,
    /// The robot's height, metres (the box the 3D view draws).
    pub robot_height_m: f64,
    /// The world, when the map was made in one: true obstacle outlines in
    /// the top view, translucent obstacles in the 3D view.
    pub world: Option<&'a World>,
    /// Where the 3D view's camera stands relative to the robot.
    pub camera: CameraPlacement,
    /// The robot's way: the path planned, the path driven, its stops and
    /// collisions (drawn in the top view, in the world's frame).
    pub trail: Trail<'a>,
    /// The type layer beside the map, when the run kept one (the types
    /// view draws it).
    pub types: Option<&'a TypeLayer>,
}

/// The robot's way through a run, for the top view: all in the world's
/// frame (as the true outlines are), empty when not known (a replay).
#[derive(Clone, Copy, Debug, Default)]
pub struct Trail<'a> {
    /// The path's waypoints.
    pub planned: &'a [[f64; 2]],
    /// Where the robot truly drove.
    pub driven: &'a [[f64; 2]],
    /// Where a closed-loop controller stood before a lethal cell.
    pub stops: &'a [[f64; 2]],
    /// Each collision of the robot's body.
    pub collisions: &'a [scenario::Collision],
}

impl<'a> Snapshot<'a> {
    /// The end of a scenario run: its map, last scan and world, the robot
    /// of the scenario at the last scan's odometry pose.
    pub fn of_run(scenario: &'a Scenario, outcome: &'a Outcome) -> Snapshot<'a> {
        Snapshot {
            trail: Trail {
                planned: &scenario.path.waypoints,
                driven: &outcome.driven,
                stops: &outcome.stops,
                collisions: &outcome.report.collisions,
            },
            types: Some(&outcome.types.layer),
            ..Snapshot::of_mapper(
                &scenario.name,
                &outcome.mapper,
                &outcome.last_scan,
                Some(&scenario.robot),
                Some(&outcome.world),
            )
        }
    }

    /// A mapper's state after `last_scan`, as a replay ends: the mapper's
    /// grid and mount, the robot at the scan's odometry pose (its end) with
    /// the footprint of `robot` when known, else the renderer's default
    /// footprint (0.6 m × 0.5 m) and the height the mapper judges by.
    pub fn of_mapper(
        label: &'a str,
        mapper: &'a map::Mapper,
        last_scan: &'a Scan,
        robot: Option<&RobotSpec>,
        world: Option<&'a World>,
    ) -> Snapshot<'a> {
        let pose = last_scan.motion.end.pose;
        Snapshot {
            label,
            grid: mapper.grid(),
            mount: *mapper.mount(),
            scan: last_scan,
            robot: match robot {
                Some(spec) => self::robot(spec, &pose),
                None => Robot {
                    pose: render_pose(&pose),
                    footprint: Footprint::default(),
                },
            },
            robot_height_m: robot.map_or(mapper.config().robot.height_m, |r| r.height_m),
            world,
            camera: CameraPlacement::default(),
            trail: Trail::default(),
            types: None,
        }
    }

    /// The time of the snapshot: the end of its last scan, seconds.
    pub fn t_s(&self) -> f64 {
        self.scan.motion.end.t_s
    }

    /// The top view: the map window with the robot at its centre, the
    /// last scan's returns and, with a world, the true outlines of the
    /// obstacles in the window (but the building's, [`BUILDING_KINDS`]),
    /// cut at the window's edge.
    pub fn top_scene(&self) -> TopScene {
        let grid = render_grid(self.grid);
        let window = grid.bounds();
        let outlines = self
            .world
            .map(|w| {
                overlaid(w)
                    .filter(|&o| footprint_meets(w, o, window))
                    .flat_map(|o| outlines_of(w, o))
                    .filter_map(|outline| clip_outline(outline, window))
                    .collect()
            })
            .unwrap_or_default();
        TopScene {
            outlines,
            scan_points_xy: self.scan_points().iter().map(|p| [p[0], p[1]]).collect(),
            title: Some(format!("{} — map at {:.1} s", self.label, self.t_s())),
            grid,
            robot: self.robot,
            planned_path_xy: self.trail.planned.to_vec(),
            driven_path_xy: self.trail.driven.to_vec(),
            stops_xy: self.trail.stops.to_vec(),
            collisions_xy: self.trail.collisions.iter().map(|c| c.xy).collect(),
            type_names: Vec::new(),
        }
    }

    /// The types view: the top view with each cell coloured by its object
    /// type (floor and untyped cells by their class) and the types in the
    /// legend; `None` without a type layer.
    pub fn types_scene(&self) -> Option<TopScene> {
        let types = self.types?;
        let mut scene = self.top_scene();
        scene.grid = render_grid_typed(self.grid, types);
        scene.type_names = ObjectType::ALL
            .iter()
            .map(|t| t.name().replace('_', " "))
            .collect();
        scene.title = Some(format!(
            "{} — object types at {:.1} s",
            self.label,
            self.t_s()
        ));
        Some(scene)
    }

    /// The 3D view: the map's columns, the last scan's returns, the robot,
    /// and, with a world, its obstacles (but the building's,
    /// [`BUILDING_KINDS`]), seen from [`camera_3d`] placed by [`Snapshot::camera`].
    pub fn scene_3d(&self) -> Result<Scene3d, FigureError> {
        let obstacles = match self.world {
            Some(w) => {
                let mut meshes = obstacle_meshes(w)?;
                let keep: Vec<bool> = w.obstacles().iter().map(|o| !is_building(o)).collect();
                let mut keep = keep.into_iter();
                meshes.retain(|_| keep.next().unwrap_or(false));
                meshes
            }
            None => Vec::new(),
        };
        Ok(Scene3d {
            grid: render_grid(self.grid),
            robot: self.robot,
            robot_height_m: self.robot_height_m,
            scan_points: self.scan_points(),
            obstacles,
            camera: Some(camera_3d(&self.robot.pose, &self.camera)),
            title: Some(format!("{} — 3D map at {:.1} s", self.label, self.t_s())),
        })
    }

    /// The last scan in its own plane.
    pub fn scan_plot(&self) -> ScanPlot {
        let s = self.scan;
        let title = format!(
            "{} — scan {} at {:.2} s: {} {}, {:.0}° down at {:.2} m",
            self.label,
            s.index,
            s.t_s,
            s.variant,
            s.units,
            self.mount.tilt_deg(),
            self.mount.height_m
        );
        scan_plot(s, Some(title))
    }

    fn scan_points(&self) -> Vec<[f64; 3]> {
        scan_points_world(self.scan, &self.mount)
    }

    /// Renders one view.
    pub fn render(
        &self,
        renderer: &mut Renderer,
        view: View,
        size: (u32, u32),
        style: &Style,
    ) -> Result<RgbaImage, FigureError> {
        Ok(match view {
            View::Top => renderer.top(&self.top_scene(), size, style)?,
            View::Types => {
                let scene = self.types_scene().ok_or(FigureError::NoTypeLayer)?;
                let by_type = Style {
                    colouring: Colouring::ByType,
                    ..style.clone()
                };
                renderer.top(&scene, size, &by_type)?
            }
            View::ThreeD => renderer.view_3d(&self.scene_3d()?, size, style)?,
            View::Scan => renderer.scan(&self.scan_plot(), size, style)?,
        })
    }

    /// Renders the three views into `dir` (created if missing) as
    /// [`figure_path`]`(dir, stem, view)` and returns the paths written.
    pub fn write_figures(
        &self,
        renderer: &mut Renderer,
        dir: &Path,
        stem: &str,
        size: (u32, u32),
        style: &Style,
    ) -> Result<Vec<PathBuf>, FigureError> {
        std::fs::create_dir_all(dir).map_err(|source| FigureError::CreateDir {
            path: dir.to_owned(),
            source,
        })?;
        View::ALL
            .iter()
            .filter(|&&view| view != View::Types || self.types.is_some())
            .map(|&view| {
                let path = figure_path(dir, stem, view);
                render::save_png(&self.render(renderer, view, size, style)?, &path)?;
                Ok(path)
            })
            .collect()
    }
}

/// Kinds the figures do not overlay as truth: the building's walls and
/// doors. The map shows them, and their outlines would cover its cells
/// along every wall; the things in the building are what a reader looks
/// for (glass walls are overlaid: the map often misses them).
pub const BUILDING_KINDS: [Kind; 2] = [Kind::Wall, Kind::Door];

fn is_building(obstacle: &Obstacle) -> bool {
    BUILDING_KINDS.contains(&obstacle.kind)
}

/// The obstacles the figures overlay: all but the building's.
fn overlaid(world: &World) -> impl Iterator<Item = ObstacleIndex> + '_ {
    (0..world.obstacles().len() as ObstacleIndex)
        .filter(|&o| !is_building(&world.obstacles()[o as usize]))
}

/// Where the 3D view's camera stands, relative to the robot: `back_m`
/// behind it, `left_m` to its left and `up_m` above the floor, looking at
/// the floor `ahead_m` in front of it, with a vertical field of view of
/// `fov_deg`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraPlacement {
    /// Behind the robot, metres (negative: in front of it).
    pub back_m: f64,
    /// To the robot's left, metres (negative: to its right).
    pub left_m: f64,
    /// Above the floor, metres.
    pub up_m: f64,
    /// The floor point looked at, this far ahead of the robot, metres.
    pub ahead_m: f64,
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

impl Default for CameraPlacement {
    /// 8 m behind the robot, 3 m to its left and 6.5 m up, looking at the
    /// floor 1.5 m ahead of it with a 55° field of view, so that the trail
    /// it mapped and the way ahead are both in view and the robot's box
    /// hides little (the paper's "3D map after ten metres").
    fn default() -> CameraPlacement {
        CameraPlacement {
            back_m: 8.0,
            left_m: 3.0,
            up_m: 6.5,
            ahead_m: 1.5,
            fov_deg: 55.0,
        }
    }
}

impl CameraPlacement {
    /// Checks that the camera can see something: finite numbers, an eye
    /// above the floor (the point it looks at is on the floor, so never
    /// the eye) and a field of view between 1° and 170°.
    pub fn check(&self) -> Result<(), String> {
        let all = [
            self.back_m,
            self.left_m,
            self.up_m,
            self.ahead_m,
            self.fov_deg,
        ];
        if all.iter().any(|v| !v.is_finite()) {
            return Err(format!("{self:?}: every number must be finite"));
        }
        if self.up_m <= 0.0 {
            return Err(format!(
                "the camera must be above the floor (up {} m)",
                self.up_m
            ));
        }
        if !(1.0..=170.0).contains(&self.fov_deg) {
            return Err(format!(
                "a field of view of {}° is not between 1° and 170°",
                self.fov_deg
            ));
        }
        Ok(())
    }
}

/// The 3D view's camera for a robot at `pose`, placed as `placement` says.
pub fn camera_3d(pose: &Pose, placement: &CameraPlacement) -> Camera {
    let (ex, ey) = pose.to_world(-placement.back_m, placement.left_m);
    let (tx, ty) = pose.to_world(placement.ahead_m, 0.0);
    Camera {
        eye: [ex, ey, placement.up_m],
        target: [tx, ty, 0.0],
        fov_y_rad: placement.fov_deg.to_radians(),
    }
}

/// The renderer's robot for a scenario's robot at a pose.
pub fn robot(spec: &RobotSpec, pose: &Pose2) -> Robot {
    Robot {
        pose: render_pose(pose),
        footprint: Footprint {
            length_m: spec.length_m,
            width_m: spec.width_m,
            offset_m: spec.footprint_offset_m,
        },
    }
}

fn render_pose(pose: &Pose2) -> Pose {
    Pose {
        x_m: pose.x,
        y_m: pose.y,
        yaw_rad: pose.yaw,
    }
}

/// Where [`Snapshot::write_figures`] writes a view: `dir/<stem>-<view>.png`
/// (`top`, `3d`, `scan`).
pub fn figure_path(dir: &Path, stem: &str, view: View) -> PathBuf {
    dir.join(format!("{stem}-{view}.png"))
}

/// One of the three figures.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum View {
    /// The map from above.
    Top,
    /// The 2.5D map in perspective.
    ThreeD,
    /// The last scan in its own plane.
    Scan,
    /// The map from above, each cell coloured by its object type.
    Types,
}

impl View {
    /// Every view, in the order figures are written.
    pub const ALL: [View; 4] = [View::Top, View::ThreeD, View::Scan, View::Types];

    /// The view's name on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            View::Top => "top",
            View::ThreeD => "3d",
            View::Scan => "scan",
            View::Types => "types",
        }
    }
}

impl fmt::Display for View {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for View {
    type Err = FigureError;

    fn from_str(s: &str) -> Result<View, FigureError> {
        View::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| FigureError::UnknownView(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_stands_behind_and_left_of_the_robot_whichever_way_it_faces() {
        // Facing +y from (2, 1): behind is −y, left is −x.
        let pose = Pose {
            x_m: 2.0,
            y_m: 1.0,
            yaw_rad: std::f64::consts::FRAC_PI_2,
        };
        let camera = camera_3d(&pose, &CameraPlacement::default());
        let expect_eye = [2.0 - 3.0, 1.0 - 8.0, 6.5];
        let expect_target = [2.0, 1.0 + 1.5, 0.0];
        for k in 0..3 {
            assert!((camera.eye[k] - expect_eye[k]).abs() < 1e-12, "{camera:?}");
            assert!(
                (camera.target[k] - expect_target[k]).abs() < 1e-12,
                "{camera:?}"
            );
        }
        assert!((camera.fov_y_rad - 55f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn a_camera_below_the_floor_or_with_no_field_of_view_is_refused() {
        let ok = CameraPlacement::default();
        assert!(ok.check().is_ok());
        for bad in [
            CameraPlacement { up_m: 0.0, ..ok },
            CameraPlacement { fov_deg: 0.5, ..ok },
            CameraPlacement {
                fov_deg: 180.0,
                ..ok
            },
            CameraPlacement {
                back_m: f64::NAN,
                ..ok
            },
        ] {
            assert!(bad.check().is_err(), "{bad:?}");
        }
    }
}
