//! A beam as a ray: where it starts, which way it runs, and where it meets
//! the floor.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::mount::beam_direction_sensor;

/// Below this downward slope (the z of the unit direction) a beam counts as
/// level: it would meet the floor more than a thousand kilometres away per
/// metre of height, so it never does.
const LEVEL_SLOPE: f64 = 1e-9;

/// A beam in some frame (the vehicle's or the world's, the floor at z = 0):
/// where it starts and which way it runs (unit length).
///
/// ```
/// use scan::{BeamRay, Mount};
/// use std::f64::consts::FRAC_PI_2;
///
/// // The centre beam of a 12° mount at 1.1 m meets the floor at a range of
/// // 1.1 / sin 12° = 5.291 m, 1.1 / tan 12° = 5.175 m ahead.
/// let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
/// let ray = BeamRay::from_sensor(&mount.sensor_to_vehicle(), FRAC_PI_2);
/// let range = ray.floor_range_m().unwrap();
/// assert!((range - 5.291).abs() < 5e-4);
/// assert!((ray.point_at(range).x - 5.175).abs() < 5e-4);
/// ```
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BeamRay {
    /// The sensor's origin.
    pub origin: Point3<f64>,
    /// The beam's unit direction.
    pub direction: Vector3<f64>,
}

impl BeamRay {
    /// The ray of the beam at `angle_rad` (0 right, π/2 ahead, π left) from
    /// a sensor at `sensor_pose`: the pose's origin, and
    /// [`beam_direction_sensor`] turned by it.
    pub fn from_sensor(sensor_pose: &Isometry3<f64>, angle_rad: f64) -> BeamRay {
        BeamRay {
            origin: sensor_pose * Point3::origin(),
            direction: sensor_pose * beam_direction_sensor(angle_rad),
        }
    }

    /// The point `range_m` along the beam.
    pub fn point_at(&self, range_m: f64) -> Point3<f64> {
        self.origin + self.direction * range_m
    }

    /// The range at which the beam meets the floor plane z = 0, when it
    /// runs down toward it from above.
    pub fn floor_range_m(&self) -> Option<f64> {
        self.range_to_height_m(0.0)
    }

    /// The range at which the beam comes down to the level `z_m` (a floor
    /// below the floor, at the bottom of a hole), when it starts above it and
    /// runs down.
    pub fn range_to_height_m(&self, z_m: f64) -> Option<f64> {
        let down = -self.direction.z;
        (self.origin.z > z_m && down > LEVEL_SLOPE).then(|| (self.origin.z - z_m) / down)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mount;
    use std::f64::consts::FRAC_PI_2;

    fn ray(tilt_deg: f64, height_m: f64, angle_rad: f64) -> BeamRay {
        let mount = Mount::from_tilt_height_deg(tilt_deg, height_m).unwrap();
        BeamRay::from_sensor(&mount.sensor_to_vehicle(), angle_rad)
    }

    #[test]
    fn a_tilted_beam_meets_the_floor_where_hand_geometry_says() {
        let theta = 12f64.to_radians();
        let centre = ray(12.0, 1.1, FRAC_PI_2);
        let r = centre.floor_range_m().unwrap();
        assert!((r - 1.1 / theta.sin()).abs() < 1e-12);
        let hit = centre.point_at(r);
        assert!((hit - Point3::new(1.1 / theta.tan(), 0.0, 0.0)).norm() < 1e-12);
        // A side beam stays in the tilted plane: it meets the floor further
        // out, at 1.1 / (sin 12° · sin α).
        let r = ray(12.0, 1.1, 0.5).floor_range_m().unwrap();
        assert!((r - 1.1 / (theta.sin() * 0.5f64.sin())).abs() < 1e-9);
    }

    #[test]
    fn level_and_upward_beams_and_beams_from_below_never_meet_the_floor() {
        assert_eq!(ray(0.0, 1.0, 1.0).floor_range_m(), None);
        assert_eq!(ray(-10.0, 1.0, FRAC_PI_2).floor_range_m(), None);
        let under = BeamRay {
            origin: Point3::new(0.0, 0.0, -0.5),
            direction: Vector3::new(0.6, 0.0, -0.8),
        };
        assert_eq!(under.floor_range_m(), None);
    }

    #[test]
    fn a_beam_comes_down_to_a_lower_level_further_on() {
        // Down at 45° from 1 m: z = 0 after √2 m, z = −1 after 2√2 m.
        let down = BeamRay {
            origin: Point3::new(0.0, 0.0, 1.0),
            direction: Vector3::new(1.0, 0.0, -1.0).normalize(),
        };
        assert!((down.floor_range_m().unwrap() - 2f64.sqrt()).abs() < 1e-12);
        assert!((down.range_to_height_m(-1.0).unwrap() - 2.0 * 2f64.sqrt()).abs() < 1e-12);
        assert!((down.point_at(2.0 * 2f64.sqrt()) - Point3::new(2.0, 0.0, -1.0)).norm() < 1e-12);
        // A level above the sensor is never reached going down.
        assert_eq!(down.range_to_height_m(1.5), None);
    }
}
