//! Sensor → vehicle → world, per beam.
//!
//! The vehicle pose is planar ([`Pose2`], z = 0 on the floor); the mount
//! ([`Mount::sensor_to_vehicle`]) lifts and tilts the sensor frame; a beam at
//! angle α runs along [`scan::beam_direction_sensor`]`(α)` in the sensor frame.
//! Each beam has its own time, so its own vehicle pose
//! (`scan.motion.pose_at(beam.t_s)`), and so its own sensor pose. A scan
//! that carries the body's pitch and roll (from an IMU, `scan.attitude`)
//! tilts the mount by them ([`SensorRig::tilted_by`]).

use nalgebra::{Isometry3, Point3, Vector3};
use scan::{Attitude, BeamRay, Mount, Pose2, Variant};

/// The sensor's pose in the world when the vehicle stands at `vehicle`:
/// vehicle→world composed with sensor→vehicle.
pub fn sensor_pose_in_world(vehicle: &Pose2, mount: &Mount) -> Isometry3<f64> {
    vehicle.to_isometry3() * mount.sensor_to_vehicle()
}

/// Where a beam at `angle_rad` with range `range_m` ends in the world when
/// the vehicle stands at `vehicle`.
pub fn beam_endpoint_world(
    vehicle: &Pose2,
    mount: &Mount,
    angle_rad: f64,
    range_m: f64,
) -> Point3<f64> {
    BeamRay::from_sensor(&sensor_pose_in_world(vehicle, mount), angle_rad).point_at(range_m)
}

/// A mount prepared for many beams: the sensor→vehicle rotation and
/// translation taken apart once, so that a beam's world ray costs two
/// `sin_cos` and a handful of multiplications. Agrees with
/// [`sensor_pose_in_world`] + [`BeamRay::from_sensor`] to rounding.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SensorRig {
    /// Sensor x axis (the 90° beam) in the vehicle frame.
    ahead: Vector3<f64>,
    /// Sensor y axis (the 180° beam) in the vehicle frame.
    left: Vector3<f64>,
    /// Sensor origin in the vehicle frame.
    offset: Vector3<f64>,
}

impl SensorRig {
    /// The rig of a mount.
    pub fn new(mount: &Mount) -> SensorRig {
        let t = mount.sensor_to_vehicle();
        SensorRig {
            ahead: t.rotation * Vector3::x(),
            left: t.rotation * Vector3::y(),
            offset: t.translation.vector,
        }
    }

    /// The rig of the same mount on a body pitched and rolled by
    /// `attitude` (about the vehicle's reference point on the floor).
    pub fn tilted_by(&self, attitude: &Attitude) -> SensorRig {
        let r = attitude.rotation();
        SensorRig {
            ahead: r * self.ahead,
            left: r * self.left,
            offset: r * self.offset,
        }
    }

    /// The rig of the same mount on a body standing `z_m` above z = 0
    /// (on a ramp, a level).
    pub fn raised_by(&self, z_m: f64) -> SensorRig {
        SensorRig {
            offset: self.offset + Vector3::z() * z_m,
            ..*self
        }
    }

    /// The world ray of the beam at `angle_rad` when the vehicle stands at `vehicle`.
    pub fn ray(&self, vehicle: &Pose2, angle_rad: f64) -> BeamRay {
        self.ray_along(vehicle, vehicle.yaw.sin_cos(), self.direction(angle_rad))
    }

    /// The direction of the beam at `angle_rad` in the vehicle frame.
    pub(crate) fn direction(&self, angle_rad: f64) -> Vector3<f64> {
        let (sa, ca) = angle_rad.sin_cos();
        // beam_direction_sensor(α) = (sin α, −cos α, 0) in the sensor frame.
        self.ahead * sa - self.left * ca
    }

    /// The world ray of the beam whose vehicle-frame direction is `d`
    /// ([`SensorRig::direction`]), when the vehicle stands at `vehicle`
    /// with `heading` = `vehicle.yaw.sin_cos()`.
    pub(crate) fn ray_along(
        &self,
        vehicle: &Pose2,
        heading: (f64, f64),
        d: Vector3<f64>,
    ) -> BeamRay {
        let (sy, cy) = heading;
        let rotate = |v: &Vector3<f64>| Vector3::new(cy * v.x - sy * v.y, sy * v.x + cy * v.y, v.z);
        let o = rotate(&self.offset);
        BeamRay {
            origin: Point3::new(vehicle.x + o.x, vehicle.y + o.y, o.z),
            direction: rotate(&d),
        }
    }
}

/// A beam's angle (its bits) and its vehicle-frame direction.
pub(crate) type Tabled = (u64, Vector3<f64>);

/// The vehicle-frame directions of the beams of every variant
/// ([`Variant::ALL`]), worked out once for a rig: most scans' beams lie at
/// their variant's angles, and their directions then cost no trigonometry.
#[derive(Clone, Debug)]
pub(crate) struct BeamDirections {
    rig: SensorRig,
    /// Per variant: each beam's angle (its bits) and direction.
    table: Vec<(Variant, Vec<Tabled>)>,
}

impl BeamDirections {
    pub(crate) fn new(rig: SensorRig) -> BeamDirections {
        let table = Variant::ALL
            .iter()
            .map(|&v| {
                let beams = (0..v.values())
                    .map(|i| {
                        let angle = v.angle_rad(i);
                        (angle.to_bits(), rig.direction(angle))
                    })
                    .collect();
                (v, beams)
            })
            .collect();
        BeamDirections { rig, table }
    }

    /// The rig the directions are of.
    pub(crate) fn rig(&self) -> &SensorRig {
        &self.rig
    }

    /// The beams of `variant`'s scans, by index; empty for a variant not listed.
    pub(crate) fn of(&self, variant: Variant) -> &[Tabled] {
        self.table
            .iter()
            .find(|(v, _)| *v == variant)
            .map_or(&[], |(_, beams)| beams)
    }

    /// The direction of beam `i` at `angle_rad` of a scan whose variant's
    /// beams are `beams` ([`BeamDirections::of`]): from the table when the
    /// angle is the variant's, else worked out.
    #[cfg(test)]
    pub(crate) fn direction(&self, beams: &[Tabled], i: usize, angle_rad: f64) -> Vector3<f64> {
        tabled_direction(&self.rig, beams, i, angle_rad)
    }
}

/// The direction of beam `i` at `angle_rad` from `rig`: from `beams` (the
/// rig's table for the scan's variant) when the angle is the variant's,
/// else worked out.
pub(crate) fn tabled_direction(
    rig: &SensorRig,
    beams: &[Tabled],
    i: usize,
    angle_rad: f64,
) -> Vector3<f64> {
    match beams.get(i) {
        Some(&(bits, d)) if bits == angle_rad.to_bits() => d,
        _ => rig.direction(angle_rad),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mount off in every degree of freedom.
    fn skewed_mount() -> Mount {
        Mount {
            tilt_rad: 0.3,
            height_m: 0.9,
            forward_m: 0.25,
            lateral_m: -0.1,
            roll_rad: 0.05,
            yaw_rad: -0.2,
        }
    }
    use nalgebra::{Matrix4, Rotation3};
    use scan::{Motion, StampedPose, beam_direction_sensor};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// The seed paper's sensor-to-vehicle matrix, written out by hand in
    /// its own axes (x lateral to the right, y forward, z up): a rotation of
    /// −θ about the lateral (x) axis, then a translation H up.
    fn paper_matrix(theta: f64, h: f64) -> Matrix4<f64> {
        let (s, c) = theta.sin_cos();
        #[rustfmt::skip]
        let m = Matrix4::new(
            1.0, 0.0, 0.0, 0.0,
            0.0,   c,   s, 0.0,
            0.0,  -s,   c,   h,
            0.0, 0.0, 0.0, 1.0,
        );
        m
    }

    /// Our axes from the paper's: forward = paper y, left = −(paper x), up = paper z.
    fn paper_to_ours() -> Matrix4<f64> {
        #[rustfmt::skip]
        let p = Matrix4::new(
             0.0, 1.0, 0.0, 0.0,
            -1.0, 0.0, 0.0, 0.0,
             0.0, 0.0, 1.0, 0.0,
             0.0, 0.0, 0.0, 1.0,
        );
        p
    }

    #[test]
    fn sensor_to_vehicle_is_the_papers_matrix_up_to_axis_naming() {
        for (tilt_deg, h) in [(12.0, 1.1), (0.0, 0.4), (30.0, 0.8), (-5.0, 1.5)] {
            let mount = Mount::from_tilt_height_deg(tilt_deg, h).unwrap();
            let ours = mount.sensor_to_vehicle().to_homogeneous();
            let p = paper_to_ours();
            let expected = p * paper_matrix(f64::to_radians(tilt_deg), h) * p.transpose();
            assert!(
                (ours - expected).abs().max() < 1e-12,
                "tilt {tilt_deg}: {ours} vs {expected}"
            );
        }
    }

    #[test]
    fn the_papers_beams_map_to_ours() {
        // In the paper's sensor frame a beam at α runs along (cos α, sin α, 0)
        // (0° to the right, 90° forward); ours runs along beam_direction_sensor(α).
        let p = paper_to_ours().fixed_view::<3, 3>(0, 0).into_owned();
        for alpha in [0.0, 0.3, FRAC_PI_2, 2.0, PI] {
            let paper = Vector3::new(f64::cos(alpha), f64::sin(alpha), 0.0);
            assert!((p * paper - beam_direction_sensor(alpha)).norm() < 1e-12);
        }
    }

    #[test]
    fn a_centre_beam_from_a_vehicle_facing_left_lands_ahead_of_it() {
        // Vehicle at (2, 3) facing +y; 12° tilt at 1.1 m; range 1.1 / sin 12°
        // puts the centre beam on the floor 1.1 / tan 12° ahead, i.e. +y.
        let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
        let vehicle = Pose2::new(2.0, 3.0, FRAC_PI_2);
        let theta = 12f64.to_radians();
        let end = beam_endpoint_world(&vehicle, &mount, FRAC_PI_2, 1.1 / theta.sin());
        assert!(
            (end - Point3::new(2.0, 3.0 + 1.1 / theta.tan(), 0.0)).norm() < 1e-9,
            "{end}"
        );
        // The 0° beam (to the right of a vehicle facing +y) runs along +x, level.
        let right = beam_endpoint_world(&vehicle, &mount, 0.0, 2.0);
        assert!(
            (right - Point3::new(4.0, 3.0, 1.1)).norm() < 1e-9,
            "{right}"
        );
    }

    #[test]
    fn each_beam_takes_the_pose_at_its_own_time() {
        // The vehicle drives along +x at 1 m/s during a 1 s scan; level
        // scanner at 0.5 m, mounted 0.2 m ahead of the reference point.
        let mount = Mount {
            forward_m: 0.2,
            ..Mount::from_tilt_height_deg(0.0, 0.5).unwrap()
        };
        let motion = Motion {
            start: StampedPose {
                t_s: 10.0,
                pose: Pose2::new(0.0, 0.0, 0.0),
            },
            end: StampedPose {
                t_s: 11.0,
                pose: Pose2::new(1.0, 0.0, 0.0),
            },
        };
        // The right beam (0°) at t = 10.25: vehicle at x = 0.25, sensor at
        // x = 0.45, beam 3 m to the right: (0.45, −3, 0.5).
        let at =
            |t: f64, angle: f64, r: f64| beam_endpoint_world(&motion.pose_at(t), &mount, angle, r);
        assert!((at(10.25, 0.0, 3.0) - Point3::new(0.45, -3.0, 0.5)).norm() < 1e-12);
        // The left beam (180°) at t = 10.75: sensor at x = 0.95: (0.95, 2, 0.5).
        assert!((at(10.75, PI, 2.0) - Point3::new(0.95, 2.0, 0.5)).norm() < 1e-12);
        // The centre beam at t = 10.5, 4 m: (0.7 + 4, 0, 0.5).
        assert!((at(10.5, FRAC_PI_2, 4.0) - Point3::new(4.7, 0.0, 0.5)).norm() < 1e-12);
    }

    #[test]
    fn a_rig_tilted_by_the_body_s_attitude_agrees_with_the_pitched_and_rolled_vehicle() {
        // The body pitched and rolled about its reference point on the
        // floor: world ← Pose2 (yaw) ← attitude (roll, then pitch) ← mount.
        let mount = skewed_mount();
        let attitude = Attitude {
            pitch_rad: 0.01,
            roll_rad: -0.02,
        };
        let rig = SensorRig::new(&mount).tilted_by(&attitude);
        for (i, yaw) in [0.0, 1.0, -2.5].into_iter().enumerate() {
            let vehicle = Pose2::new(i as f64, -0.5 * i as f64, yaw);
            let sensor = vehicle.to_isometry3_with(&attitude) * mount.sensor_to_vehicle();
            for alpha in [0.0, 0.7, FRAC_PI_2, 2.9] {
                let fast = rig.ray(&vehicle, alpha);
                let slow = BeamRay::from_sensor(&sensor, alpha);
                assert!((fast.origin - slow.origin).norm() < 1e-12);
                assert!((fast.direction - slow.direction).norm() < 1e-12);
            }
        }
        // A pitch of p nose down moves a sensor H above the reference
        // point forward by H sin p and tilts the centre beam p further down.
        let level = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
        let p = 0.01;
        let nose_down = Attitude {
            pitch_rad: p,
            roll_rad: 0.0,
        };
        let ray = SensorRig::new(&level)
            .tilted_by(&nose_down)
            .ray(&Pose2::default(), FRAC_PI_2);
        assert!((ray.origin - Point3::new(1.1 * p.sin(), 0.0, 1.1 * p.cos())).norm() < 1e-12);
        assert!((ray.direction.z + (12f64.to_radians() + p).sin()).abs() < 1e-12);
    }

    #[test]
    fn the_rig_agrees_with_the_composed_isometries() {
        let mount = skewed_mount();
        let rig = SensorRig::new(&mount);
        for (i, yaw) in [0.0, 1.0, -2.5, PI].into_iter().enumerate() {
            let vehicle = Pose2::new(i as f64 - 1.5, 0.5 * i as f64, yaw);
            for alpha in [0.0, 0.7, FRAC_PI_2, 2.9] {
                let fast = rig.ray(&vehicle, alpha);
                let slow = BeamRay::from_sensor(&sensor_pose_in_world(&vehicle, &mount), alpha);
                assert!((fast.origin - slow.origin).norm() < 1e-12);
                assert!((fast.direction - slow.direction).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn tabled_directions_are_the_rigs_own_bit_for_bit() {
        let mount = skewed_mount();
        let rig = SensorRig::new(&mount);
        let directions = BeamDirections::new(rig);
        let vehicle = Pose2::new(1.0, -2.0, 0.7);
        for v in Variant::ALL {
            let beams = directions.of(v);
            assert_eq!(beams.len(), v.values());
            for i in 0..v.values() {
                let angle = v.angle_rad(i);
                let d = directions.direction(beams, i, angle);
                let fast = rig.ray_along(&vehicle, vehicle.yaw.sin_cos(), d);
                assert_eq!(fast, rig.ray(&vehicle, angle));
            }
            // An angle that is not the variant's is worked out.
            let off = v.angle_rad(1) + 1e-9;
            assert_eq!(directions.direction(beams, 1, off), rig.direction(off));
        }
    }

    #[test]
    fn a_tilted_beam_meets_the_floor_where_hand_geometry_says() {
        let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
        let ray = SensorRig::new(&mount).ray(&Pose2::default(), FRAC_PI_2);
        let r = ray.floor_range_m().unwrap();
        assert!((r - 1.1 / 12f64.to_radians().sin()).abs() < 1e-12);
        // A side beam stays in the tilted plane: it meets the floor further
        // out, at 1.1 / (sin 12° · sin α).
        let side = SensorRig::new(&mount).ray(&Pose2::default(), 0.5);
        let r = side.floor_range_m().unwrap();
        assert!((r - 1.1 / (12f64.to_radians().sin() * 0.5f64.sin())).abs() < 1e-9);
        // A level beam never does.
        let level = SensorRig::new(&Mount::from_tilt_height_deg(0.0, 1.0).unwrap());
        assert_eq!(level.ray(&Pose2::default(), 1.0).floor_range_m(), None);
        // Sanity of the paper's rotation: a rotation of −θ about the paper's x.
        let r = Rotation3::from_axis_angle(&Vector3::x_axis(), -0.2);
        assert!(
            (r.matrix() - paper_matrix(0.2, 0.0).fixed_view::<3, 3>(0, 0))
                .abs()
                .max()
                < 1e-12
        );
    }
}
