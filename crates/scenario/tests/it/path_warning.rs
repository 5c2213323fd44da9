//! The warning distance along the path: how far the robot still has to
//! drive along its path to meet an obstacle, worked out by hand.

use std::path::Path;

use map::CellIndex;
use scan::Pose2;
use scenario::judge::MapView;
use scenario::{Judge, ObstacleVerdict, Status};
use world::World;

use crate::by_hand::{RES, config};

/// A map in which every cell is lethal.
struct AllLethal;

impl MapView for AllLethal {
    fn is_lethal(&self, _: CellIndex) -> bool {
        true
    }
    fn cell_state(&self, _: CellIndex) -> Option<(bool, f64)> {
        Some((true, 0.0))
    }
    fn for_each_known(&self, _: &mut dyn FnMut(CellIndex, bool, f64)) {}
}

/// A 1 m × 1 m × 0.5 m box centred on `at` (on a cell corner: its hazard
/// footprint is the 10 × 10 cells under it).
fn box_world(at: [f64; 2]) -> World {
    let text = format!(
        "[floor]\nbounds = {{ min = [-5, -5], max = [15, 15] }}\n\
         [[obstacle]]\nid = \"crate\"\nkind = \"box\"\nat = [{}, {}]\nsize_m = [1.0, 1.0, 0.5]\n",
        at[0], at[1]
    );
    World::parse(&text, Path::new("path_warning.toml")).unwrap()
}

/// The box judged detected by a robot at `robot` on `path` (`None`: a
/// judge told no path): the box swept whole, the map lethal everywhere.
fn judged(at: [f64; 2], robot: Pose2, path: Option<&[[f64; 2]]>) -> ObstacleVerdict {
    let world = box_world(at);
    let mut judge = Judge::new(&world, config());
    if let Some(path) = path {
        judge = judge.with_path(path);
    }
    for k in 0..10 {
        let y = at[1] - 0.45 + k as f64 * RES;
        judge.sweep([at[0] - 3.0, y], [at[0] + 0.6, y]);
    }
    judge.record_echo(0);
    judge.evaluate(&AllLethal, &world, &robot, 1.0);
    let v = judge.verdicts(&world).remove(0);
    assert_eq!(v.status, Status::Detected, "{v:?}");
    v
}

fn close(a: Option<f64>, b: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() < 1e-6)
}

#[test]
fn round_a_corner_the_distance_along_the_path_is_longer_than_the_straight_line() {
    // An L: 6 m along x, then 6 m along y. The box at (6, 4) stands on the
    // second leg (x 5.5–6.5, y 3.5–4.5). The robot, at (2, 0) heading
    // along x, drives 4 m to the corner, turns on the spot (its footprint,
    // 0.39 m at most from its centre, stays clear of the box 3.5 m on),
    // and meets the box when its front, 0.3 m ahead of its centre, reaches
    // y = 3.5: 3.2 m up the second leg, 7.2 m in all.
    let path = [[0.0, 0.0], [6.0, 0.0], [6.0, 6.0]];
    let v = judged([6.0, 4.0], Pose2::new(2.0, 0.0, 0.0), Some(&path));
    assert!(close(v.path_warning_distance_m, 7.2), "{v:?}");
    // In a straight line, from the footprint's corner (2.3, 0.25) to the
    // nearest cell's centre (5.55, 3.55) less half a cell.
    let straight = (5.55f64 - 2.3).hypot(3.55 - 0.25) - 0.05;
    assert!(close(v.warning_distance_m, straight), "{v:?}");
}

#[test]
fn on_a_straight_path_the_distance_along_it_is_the_straight_line() {
    // The box at (5, 0) across the path: the robot's front at 2.3 meets its
    // near face at 4.5 after 2.2 m, both ways.
    let path = [[0.0, 0.0], [10.0, 0.0]];
    let v = judged([5.0, 0.0], Pose2::new(2.0, 0.0, 0.0), Some(&path));
    assert!(close(v.warning_distance_m, 2.2), "{v:?}");
    assert!(close(v.path_warning_distance_m, 2.2), "{v:?}");
    // A robot a little off the path is measured from its projection onto it.
    let v = judged([5.0, 0.0], Pose2::new(2.0, 0.1, 0.0), Some(&path));
    assert!(close(v.path_warning_distance_m, 2.2), "{v:?}");
}

#[test]
fn beside_the_path_the_distance_is_to_where_the_front_comes_abreast() {
    // The box at (5, 2) (y 1.5–2.5) is never met by the 0.5 m wide robot.
    // The path's points nearest its cells' centres are (4.55, 0) on (the
    // near row's, all 1.55 m off): the robot's front, 0.3 m ahead of its
    // centre, is there after 4.55 − 2 − 0.3 = 2.25 m.
    let path = [[0.0, 0.0], [10.0, 0.0]];
    let v = judged([5.0, 2.0], Pose2::new(2.0, 0.0, 0.0), Some(&path));
    assert!(close(v.path_warning_distance_m, 2.25), "{v:?}");
    // Straight, from the footprint's corner (2.3, 0.25) to (4.55, 1.55).
    let straight = (4.55f64 - 2.3).hypot(1.55 - 0.25) - 0.05;
    assert!(close(v.warning_distance_m, straight), "{v:?}");
    // Once the front is past that point, nothing is left to drive.
    let v = judged([5.0, 2.0], Pose2::new(4.5, 0.0, 0.0), Some(&path));
    assert!(close(v.path_warning_distance_m, 0.0), "{v:?}");
}

#[test]
fn with_no_path_or_no_detection_there_is_no_distance_along_it() {
    let v = judged([5.0, 0.0], Pose2::new(2.0, 0.0, 0.0), None);
    assert_eq!(v.path_warning_distance_m, None);
    // A path of one point (or none fit to use) has no leg to measure along.
    let v = judged([5.0, 0.0], Pose2::new(2.0, 0.0, 0.0), Some(&[[1.0, 0.0]]));
    assert_eq!(v.path_warning_distance_m, None);
    let nan = [[f64::NAN, 0.0], [f64::INFINITY, 1.0]];
    let v = judged([5.0, 0.0], Pose2::new(2.0, 0.0, 0.0), Some(&nan));
    assert_eq!(v.path_warning_distance_m, None);
    // Not detected: nothing swept.
    let world = box_world([5.0, 0.0]);
    let mut judge = Judge::new(&world, config()).with_path(&[[0.0, 0.0], [10.0, 0.0]]);
    judge.record_echo(0);
    judge.evaluate(&AllLethal, &world, &Pose2::new(2.0, 0.0, 0.0), 1.0);
    let v = judge.verdicts(&world).remove(0);
    assert_eq!(
        (v.status, v.path_warning_distance_m),
        (Status::Missed, None)
    );
}
