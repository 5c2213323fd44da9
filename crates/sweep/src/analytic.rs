//! What the mount's geometry alone says: how far ahead the scan plane meets
//! a flat floor, and how much floor in front of the robot it leaves unseen.
//!
//! Both follow the beams' centre lines (the 4.4 mrad divergence is left
//! out, as the simulator leaves it out) from the mount through
//! [`Mount::sensor_to_vehicle`] to the floor z = 0, with the vehicle
//! standing still.
//!
//! - **lookahead** (`lookahead_m`): the floor distance from the sensor to
//!   where the centre (90°) beam meets the floor — `H / tan θ` for a mount
//!   that is only tilted. None (an empty CSV field) when that beam never
//!   meets the floor within the device's range (`H / sin θ` beyond 8.183 m
//!   in mm mode): a horizontal or upward mount, or one tilted so little
//!   that the floor line lies out of reach.
//! - **blind zone** (`blind_zone_m`): along the robot's heading, the floor
//!   between the front edge of its footprint (`footprint_offset_m +
//!   length_m / 2` ahead of the reference point) and the farthest point at
//!   which a beam of the scan meets the floor inside the robot's lane
//!   (`|y| ≤ width_m / 2`), within range. For a mount that is only tilted
//!   every beam meets the floor on one line across the lane, so this is
//!   `forward_m + H / tan θ − front`. Clamped at zero when the scan plane
//!   meets the floor under the robot; None when no beam meets the floor in
//!   the lane within range. An obstacle that appears in the blind zone (a
//!   person stepping in, a door swinging) is not seen until the robot has
//!   backed away from it: everything else there was swept before the robot
//!   got this close.

use nalgebra::Point3;
use scan::{BeamRay, Mount, Variant};
use scenario::RobotSpec;

/// Where the beam at `angle_rad` meets the floor, in the vehicle frame, and
/// the range to it; None when it points level or up, or the floor lies
/// beyond `max_range_m`.
pub fn floor_hit(mount: &Mount, angle_rad: f64, max_range_m: f64) -> Option<(Point3<f64>, f64)> {
    let ray = BeamRay::from_sensor(&mount.sensor_to_vehicle(), angle_rad);
    let range = ray.floor_range_m().filter(|&range| range <= max_range_m)?;
    Some((ray.point_at(range), range))
}

/// The floor distance from the sensor to where the centre (90°) beam meets
/// the floor, if it does within `max_range_m`.
pub fn lookahead_m(mount: &Mount, max_range_m: f64) -> Option<f64> {
    let sensor = mount.sensor_to_vehicle() * Point3::origin();
    floor_hit(mount, std::f64::consts::FRAC_PI_2, max_range_m)
        .map(|(hit, _)| (hit.x - sensor.x).hypot(hit.y - sensor.y))
}

/// The floor ahead of the robot's front edge that the scan plane does not
/// reach: see the module documentation.
pub fn blind_zone_m(
    mount: &Mount,
    variant: Variant,
    max_range_m: f64,
    robot: &RobotSpec,
) -> Option<f64> {
    let front = robot.footprint_offset_m + robot.length_m / 2.0;
    let half_width = robot.width_m / 2.0;
    (0..variant.values())
        .filter_map(|i| floor_hit(mount, variant.angle_rad(i), max_range_m))
        .filter(|(hit, _)| hit.y.abs() <= half_width)
        .map(|(hit, _)| hit.x)
        .reduce(f64::max)
        .map(|farthest| (farthest - front).max(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MM_RANGE: f64 = 8.183;

    fn robot() -> RobotSpec {
        RobotSpec {
            length_m: 0.6,
            width_m: 0.5,
            footprint_offset_m: 0.0,
            height_m: 1.6,
            step_height_m: 0.03,
            reaction_time_s: 0.5,
            braking_mps2: 0.5,
            accel_mps2: 0.5,
            ..RobotSpec::default()
        }
    }

    fn mount(tilt_deg: f64, height_m: f64, forward_m: f64) -> Mount {
        Mount {
            forward_m,
            ..Mount::from_tilt_height_deg(tilt_deg, height_m).unwrap()
        }
    }

    #[test]
    fn the_seed_paper_s_mount_looks_5_175_m_ahead() {
        // 1.1 / tan 12° = 5.1751 m.
        let m = mount(12.0, 1.1, 0.3);
        assert!((lookahead_m(&m, MM_RANGE).unwrap() - 5.1751).abs() < 1e-4);
        // The front edge is at 0.3 m, where the sensor sits: the blind zone
        // is the whole lookahead.
        let blind = blind_zone_m(&m, Variant::FOV180_RES05, MM_RANGE, &robot()).unwrap();
        assert!((blind - 5.1751).abs() < 1e-4, "{blind}");
    }

    #[test]
    fn forty_five_degrees_at_half_a_metre_looks_half_a_metre_ahead() {
        let m = mount(45.0, 0.5, 0.0);
        assert!((lookahead_m(&m, MM_RANGE).unwrap() - 0.5).abs() < 1e-9);
        // Sensor at the reference point, front edge 0.3 m ahead of it.
        let blind = blind_zone_m(&m, Variant::FOV180_RES1, MM_RANGE, &robot()).unwrap();
        assert!((blind - 0.2).abs() < 1e-9, "{blind}");
    }

    #[test]
    fn a_steep_mount_set_back_meets_the_floor_under_the_robot() {
        // 60° at 0.3 m meets the floor 0.173 m ahead of the sensor, which
        // sits 0.2 m behind the front edge.
        let m = mount(60.0, 0.3, 0.1);
        assert!((lookahead_m(&m, MM_RANGE).unwrap() - 0.3 / 60f64.to_radians().tan()).abs() < 1e-9);
        assert_eq!(
            blind_zone_m(&m, Variant::FOV180_RES05, MM_RANGE, &robot()),
            Some(0.0)
        );
    }

    #[test]
    fn a_level_mount_and_a_floor_out_of_range_have_no_lookahead() {
        let level = mount(0.0, 0.25, 0.3);
        assert_eq!(lookahead_m(&level, MM_RANGE), None);
        assert_eq!(
            blind_zone_m(&level, Variant::FOV180_RES05, MM_RANGE, &robot()),
            None
        );
        let up = mount(-5.0, 0.25, 0.3);
        assert_eq!(lookahead_m(&up, MM_RANGE), None);
        // 3° at 0.5 m: the centre beam would meet the floor at 9.55 m, out
        // of reach in mm mode but not in cm mode (81.83 m).
        let shallow = mount(3.0, 0.5, 0.0);
        assert_eq!(lookahead_m(&shallow, MM_RANGE), None);
        assert_eq!(
            blind_zone_m(&shallow, Variant::FOV180_RES05, MM_RANGE, &robot()),
            None
        );
        assert!((lookahead_m(&shallow, 81.83).unwrap() - 9.5406).abs() < 1e-4);
    }

    #[test]
    fn a_rolled_mount_meets_the_floor_on_a_slanted_line_and_the_far_end_in_the_lane_counts() {
        // Rolled 10° about its forward axis: the floor line is no longer
        // square to the heading, so the lane's two edges meet it at
        // different distances and the blind zone reaches to the farther.
        let m = Mount {
            roll_rad: 10f64.to_radians(),
            ..mount(20.0, 0.8, 0.3)
        };
        let plain = mount(20.0, 0.8, 0.3);
        let rolled = blind_zone_m(&m, Variant::FOV180_RES05, MM_RANGE, &robot()).unwrap();
        let square = blind_zone_m(&plain, Variant::FOV180_RES05, MM_RANGE, &robot()).unwrap();
        assert!(rolled > square + 0.01, "{rolled} vs {square}");
    }
}
