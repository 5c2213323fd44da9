//! People who make way for the robot: a walker whose way the robot's
//! footprint blocks (it lies within `[people] yield_distance_m` ahead of
//! the walker, across a lane as wide as its shoulders and a hand either
//! side) stops and steps aside, away from the robot, at [`ASIDE_MPS`] up
//! to [`MOST_ASIDE_M`] off its path; once its way is clear it walks on,
//! drifting back to its path at [`RETURN_MPS`]. A stop-and-step-aside
//! model: nobody walks into a robot ahead of them, so a collision is the
//! robot's doing (it drove into someone, or cut across their way closer
//! than they can stop).

use scan::Pose2;
use world::{Detour, ObstacleIndex, World};

use crate::spec::RobotSpec;

/// Half the width of a walker's lane, metres: shoulders (0.25) and a hand.
const LANE_HALF_M: f64 = 0.35;
/// How fast a walker steps aside, m/s.
pub const ASIDE_MPS: f64 = 0.5;
/// How far aside it steps at most, metres.
pub const MOST_ASIDE_M: f64 = 0.6;
/// How fast it drifts back to its path once clear, m/s.
pub const RETURN_MPS: f64 = 0.3;

/// The detours of the walkers after `dt_s` more seconds with the robot at
/// `robot` (world time `t_s`): each walker whose detour changes, with its
/// new one.
pub fn make_way(
    world: &World,
    (t_s, dt_s): (f64, f64),
    robot: &Pose2,
    spec: &RobotSpec,
    yield_distance_m: f64,
) -> Vec<(ObstacleIndex, Detour)> {
    (0..world.obstacles().len() as ObstacleIndex)
        .filter_map(|o| {
            let (xy, heading) = world.person_at(o, t_s)?;
            let walker = Pose2::new(xy[0], xy[1], heading);
            let old = world.detour(o);
            let new = if in_lane(&walker, robot, spec, yield_distance_m) {
                Detour {
                    waited_s: old.waited_s + dt_s,
                    aside_m: step_aside(old.aside_m, &walker, robot, ASIDE_MPS * dt_s),
                }
            } else {
                Detour {
                    waited_s: old.waited_s,
                    aside_m: shrink(old.aside_m, RETURN_MPS * dt_s),
                }
            };
            (new != old).then_some((o, new))
        })
        .collect()
}

/// `aside` moved `step_m` further from the walker's path, away from the
/// robot (on the side it already stands, once it has stepped), to at most
/// [`MOST_ASIDE_M`].
fn step_aside(aside: [f64; 2], walker: &Pose2, robot: &Pose2, step_m: f64) -> [f64; 2] {
    let length = aside[0].hypot(aside[1]);
    let direction = if length > 1e-9 {
        [aside[0] / length, aside[1] / length]
    } else {
        let left = [-walker.yaw.sin(), walker.yaw.cos()];
        let robot_left = (robot.x - walker.x) * left[0] + (robot.y - walker.y) * left[1];
        let sign = if robot_left > 0.0 { -1.0 } else { 1.0 };
        [sign * left[0], sign * left[1]]
    };
    let to = (length + step_m).min(MOST_ASIDE_M);
    [direction[0] * to, direction[1] * to]
}

/// `aside` shortened by `step_m` (to nothing).
fn shrink(aside: [f64; 2], step_m: f64) -> [f64; 2] {
    let length = aside[0].hypot(aside[1]);
    if length <= step_m {
        return [0.0, 0.0];
    }
    let f = (length - step_m) / length;
    [aside[0] * f, aside[1] * f]
}

/// Whether any corner or the middle of the robot's footprint, or the
/// walker's lane's far corners in the footprint, lies in the lane ahead of
/// `walker`: footprint and lane overlap (both are rectangles; testing each
/// one's corners and centre in the other catches every overlap but a
/// cross through both sides, which a 0.7 m lane and a robot's footprint
/// cannot make).
fn in_lane(walker: &Pose2, robot: &Pose2, spec: &RobotSpec, ahead_m: f64) -> bool {
    let (front, rear) = spec.front_and_rear_m();
    let half = 0.5 * spec.width_m;
    let [fl, fr, rl, rr] = spec.footprint_corners();
    let robot_points =
        [fl, fr, rl, rr, (spec.footprint_offset_m, 0.0)].map(|(x, y)| robot.transform_point(x, y));
    let to_walker = walker.inverse();
    let in_lane_frame = |(x, y): (f64, f64)| {
        let (lx, ly) = to_walker.transform_point(x, y);
        (0.0..=ahead_m).contains(&lx) && ly.abs() <= LANE_HALF_M
    };
    if robot_points.into_iter().any(in_lane_frame) {
        return true;
    }
    let to_robot = robot.inverse();
    [
        (0.0, LANE_HALF_M),
        (0.0, -LANE_HALF_M),
        (ahead_m, LANE_HALF_M),
        (ahead_m, -LANE_HALF_M),
        (0.5 * ahead_m, 0.0),
    ]
    .into_iter()
    .map(|(x, y)| walker.transform_point(x, y))
    .any(|(x, y)| {
        let (rx, ry) = to_robot.transform_point(x, y);
        (rear..=front).contains(&rx) && ry.abs() <= half
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_blocked_walker_steps_away_from_the_robot_up_to_its_most_and_back() {
        // Heading −x at y = −0.3 with the robot at y = 0: the robot is on
        // the walker's right (its left is −y), so it steps left, to −y.
        let walker = Pose2::new(5.0, -0.3, std::f64::consts::PI);
        let robot = Pose2::new(3.0, 0.0, 0.0);
        let first = step_aside([0.0, 0.0], &walker, &robot, 0.1);
        assert!(
            first[0].abs() < 1e-12 && (first[1] + 0.1).abs() < 1e-12,
            "{first:?}"
        );
        let most = step_aside([0.0, -0.55], &walker, &robot, 0.1);
        assert!((most[1] + MOST_ASIDE_M).abs() < 1e-12, "{most:?}");
        assert_eq!(shrink([0.0, -0.2], 0.3), [0.0, 0.0]);
        assert!((shrink([0.0, -0.5], 0.2)[1] + 0.3).abs() < 1e-12);
    }

    #[test]
    fn a_robot_ahead_in_the_lane_blocks_and_one_behind_or_aside_does_not() {
        let spec = RobotSpec::default();
        // A walker at the origin heading +x; a 0.6 × 0.5 m robot.
        let walker = Pose2::new(0.0, 0.0, 0.0);
        // Robot centred 0.9 m ahead: its rear edge 0.6 m ahead, in a 1 m lane.
        assert!(in_lane(&walker, &Pose2::new(0.9, 0.0, 1.0), &spec, 1.0));
        // 1.4 m ahead: its rear edge 1.1 m ahead, beyond the lane.
        assert!(!in_lane(&walker, &Pose2::new(1.4, 0.0, 0.0), &spec, 1.0));
        // Behind the walker.
        assert!(!in_lane(&walker, &Pose2::new(-0.5, 0.0, 0.0), &spec, 1.0));
        // Beside: its near side 0.4 m off the walker's line, beyond 0.35 m.
        assert!(!in_lane(&walker, &Pose2::new(0.5, 0.65, 0.0), &spec, 1.0));
        // Nearer beside: its near side 0.3 m off, within the lane.
        assert!(in_lane(&walker, &Pose2::new(0.5, 0.55, 0.0), &spec, 1.0));
    }
}
