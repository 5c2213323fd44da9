//! Where the scanner sits on the vehicle, and which way it looks.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// The scanner's mount on the vehicle.
///
/// The sensor frame follows REP 103: x along the 90° beam, y to the left
/// (the 180° beam), z up out of the scan plane. The mount places it on the
/// vehicle (x forward, y left, z up, origin on the floor under the vehicle's
/// reference point): translated by (`forward_m`, `lateral_m`, `height_m`),
/// then turned by `yaw_rad` about z, pitched down by `tilt_rad` about the
/// lateral axis, and rolled by `roll_rad` about its own forward axis.
/// A tilt of 12° at 1.1 m puts the centre beam on the floor
/// 1.1 / tan 12° = 5.175 m ahead, at a range of 1.1 / sin 12° = 5.291 m.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mount {
    /// Downward tilt of the scan plane, radians; 0 is horizontal, positive looks down.
    pub tilt_rad: f64,
    /// Height of the scan centre above the floor, metres.
    pub height_m: f64,
    /// Forward offset from the vehicle's reference point, metres.
    pub forward_m: f64,
    /// Lateral offset (positive to the left), metres.
    pub lateral_m: f64,
    /// Roll about the sensor's forward axis, radians.
    pub roll_rad: f64,
    /// Yaw relative to the vehicle's heading, radians.
    pub yaw_rad: f64,
}

/// A mount that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MountError {
    /// The tilt is not within −90°..90°.
    #[error("tilt {tilt_deg}° is not a mount: it must lie strictly between -90° and 90°")]
    Tilt {
        /// The tilt asked for, degrees.
        tilt_deg: f64,
    },
    /// The height is not positive.
    #[error(
        "height {height_m} m is not a mount: the scanner must sit above the floor (height > 0)"
    )]
    Height {
        /// The height asked for, metres.
        height_m: f64,
    },
    /// An offset or angle is NaN or infinite.
    #[error("the mount's {field} is {value}: it must be a finite number")]
    NotFinite {
        /// Which field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

impl Mount {
    /// A mount tilted down by `tilt_deg` at `height_m`, centred on the vehicle.
    pub fn from_tilt_height_deg(tilt_deg: f64, height_m: f64) -> Result<Mount, MountError> {
        Mount {
            tilt_rad: tilt_deg.to_radians(),
            height_m,
            forward_m: 0.0,
            lateral_m: 0.0,
            roll_rad: 0.0,
            yaw_rad: 0.0,
        }
        .validated()
    }

    /// The mount, if it is one: tilt strictly within ±90°, height above the
    /// floor, everything finite.
    pub fn validated(self) -> Result<Mount, MountError> {
        let fields = [
            ("tilt", self.tilt_rad),
            ("height", self.height_m),
            ("forward offset", self.forward_m),
            ("lateral offset", self.lateral_m),
            ("roll", self.roll_rad),
            ("yaw", self.yaw_rad),
        ];
        if let Some((field, value)) = fields.iter().find(|(_, v)| !v.is_finite()) {
            return Err(MountError::NotFinite {
                field,
                value: *value,
            });
        }
        let tilt_deg = self.tilt_rad.to_degrees();
        if tilt_deg.abs() >= 90.0 - 1e-9 {
            return Err(MountError::Tilt { tilt_deg });
        }
        if self.height_m <= 0.0 {
            return Err(MountError::Height {
                height_m: self.height_m,
            });
        }
        Ok(self)
    }

    /// The tilt in degrees.
    pub fn tilt_deg(&self) -> f64 {
        self.tilt_rad.to_degrees()
    }

    /// The sensor-to-vehicle transform.
    pub fn sensor_to_vehicle(&self) -> Isometry3<f64> {
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.yaw_rad)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), self.tilt_rad)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), self.roll_rad);
        Isometry3::from_parts(
            Translation3::new(self.forward_m, self.lateral_m, self.height_m),
            rotation,
        )
    }

    /// Where the centre (90°) beam meets a flat floor, metres ahead of the
    /// sensor along the floor (H / tan θ), or `None` when it never does.
    pub fn centre_beam_floor_distance_m(&self) -> Option<f64> {
        (self.tilt_rad > 0.0).then(|| self.height_m / self.tilt_rad.tan())
    }
}

/// The unit direction of the beam at `angle_rad` (0 right, π/2 ahead, π left)
/// in the sensor frame.
pub fn beam_direction_sensor(angle_rad: f64) -> Vector3<f64> {
    let (s, c) = angle_rad.sin_cos();
    Vector3::new(s, -c, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BeamRay;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn the_centre_beam_of_a_12_degree_mount_at_1_1_m_meets_the_floor_at_5_291_m() {
        let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
        let ray = BeamRay::from_sensor(&mount.sensor_to_vehicle(), FRAC_PI_2);
        let range = ray.floor_range_m().unwrap();
        assert!((range - 5.291).abs() < 5e-4, "{range}");
        assert!((mount.centre_beam_floor_distance_m().unwrap() - 5.175).abs() < 5e-4);
    }

    #[test]
    fn beams_run_from_right_through_ahead_to_left() {
        let right = beam_direction_sensor(0.0);
        let ahead = beam_direction_sensor(FRAC_PI_2);
        let left = beam_direction_sensor(std::f64::consts::PI);
        assert!((right - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!((ahead - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((left - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn nonsensical_mounts_are_refused() {
        assert!(matches!(
            Mount::from_tilt_height_deg(90.0, 1.0),
            Err(MountError::Tilt { .. })
        ));
        assert!(matches!(
            Mount::from_tilt_height_deg(-95.0, 1.0),
            Err(MountError::Tilt { .. })
        ));
        assert!(matches!(
            Mount::from_tilt_height_deg(10.0, 0.0),
            Err(MountError::Height { .. })
        ));
        assert!(matches!(
            Mount::from_tilt_height_deg(f64::NAN, 1.0),
            Err(MountError::NotFinite { .. })
        ));
        assert!(Mount::from_tilt_height_deg(-10.0, 0.3).is_ok());
    }
}
