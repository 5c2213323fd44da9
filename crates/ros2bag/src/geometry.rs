//! The little 3D geometry /tf needs: vectors, unit quaternions, rigid
//! transforms, and their interpolation.

/// A 3D vector (`geometry_msgs/Vector3`, `Point`).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Vec3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

impl Vec3 {
    fn add(self, o: Vec3) -> Vec3 {
        Vec3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }

    fn scale(self, s: f64) -> Vec3 {
        Vec3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    fn lerp(self, to: Vec3, f: f64) -> Vec3 {
        self.add(to.add(self.scale(-1.0)).scale(f))
    }
}

/// A rotation as a quaternion (`geometry_msgs/Quaternion`), x y z w.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Quaternion {
        Quaternion::IDENTITY
    }
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    /// The rotation of roll about x, then pitch about y, then yaw about z
    /// (fixed axes: R = Rz(yaw)·Ry(pitch)·Rx(roll), as ROS's RPY).
    pub fn from_rpy(roll: f64, pitch: f64, yaw: f64) -> Quaternion {
        let (sr, cr) = (roll / 2.0).sin_cos();
        let (sp, cp) = (pitch / 2.0).sin_cos();
        let (sy, cy) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
            w: cr * cp * cy + sr * sp * sy,
        }
    }

    /// The quaternion scaled to unit length (identity when it has none).
    pub fn normalized(self) -> Quaternion {
        let n = (self.x * self.x + self.y * self.y + self.z * self.z + self.w * self.w).sqrt();
        if !(n.is_finite() && n > 0.0) {
            return Quaternion::IDENTITY;
        }
        Quaternion {
            x: self.x / n,
            y: self.y / n,
            z: self.z / n,
            w: self.w / n,
        }
    }

    fn conjugate(self) -> Quaternion {
        Quaternion {
            x: -self.x,
            y: -self.y,
            z: -self.z,
            w: self.w,
        }
    }

    fn mul(self, o: Quaternion) -> Quaternion {
        Quaternion {
            w: self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            x: self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            y: self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            z: self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        }
    }

    fn rotate(self, v: Vec3) -> Vec3 {
        let p = Quaternion {
            x: v.x,
            y: v.y,
            z: v.z,
            w: 0.0,
        };
        let r = self.mul(p).mul(self.conjugate());
        Vec3 {
            x: r.x,
            y: r.y,
            z: r.z,
        }
    }

    /// Roll, pitch and yaw (the inverse of [`Quaternion::from_rpy`]).
    pub fn rpy(self) -> (f64, f64, f64) {
        let q = self.normalized();
        let roll = (2.0 * (q.w * q.x + q.y * q.z)).atan2(1.0 - 2.0 * (q.x * q.x + q.y * q.y));
        let pitch = (2.0 * (q.w * q.y - q.z * q.x)).clamp(-1.0, 1.0).asin();
        let yaw = (2.0 * (q.w * q.z + q.x * q.y)).atan2(1.0 - 2.0 * (q.y * q.y + q.z * q.z));
        (roll, pitch, yaw)
    }

    /// The rotation a fraction `f` of the way from `self` to `to`, the
    /// short way round (spherical: for rotations about z alone, the yaw
    /// interpolated linearly).
    pub fn slerp(self, to: Quaternion, f: f64) -> Quaternion {
        let a = self.normalized();
        let mut b = to.normalized();
        let mut dot = a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
        if dot < 0.0 {
            b = Quaternion {
                x: -b.x,
                y: -b.y,
                z: -b.z,
                w: -b.w,
            };
            dot = -dot;
        }
        let (wa, wb) = if dot > 1.0 - 1e-12 {
            (1.0 - f, f)
        } else {
            let theta = dot.clamp(-1.0, 1.0).acos();
            let s = theta.sin();
            (((1.0 - f) * theta).sin() / s, (f * theta).sin() / s)
        };
        Quaternion {
            x: wa * a.x + wb * b.x,
            y: wa * a.y + wb * b.y,
            z: wa * a.z + wb * b.z,
            w: wa * a.w + wb * b.w,
        }
        .normalized()
    }
}

/// A rigid transform: a child frame's pose in its parent
/// (`geometry_msgs/Transform`, or a `Pose`).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Transform {
    /// The child's origin in the parent frame.
    pub translation: Vec3,
    /// The child's orientation in the parent frame.
    pub rotation: Quaternion,
}

impl Transform {
    /// `self ∘ other`: `other` (a pose in this transform's child frame)
    /// taken to this transform's parent frame.
    pub fn compose(&self, other: &Transform) -> Transform {
        let q = self.rotation.normalized();
        Transform {
            translation: self.translation.add(q.rotate(other.translation)),
            rotation: q.mul(other.rotation.normalized()),
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Transform {
        let q = self.rotation.normalized().conjugate();
        Transform {
            translation: q.rotate(self.translation).scale(-1.0),
            rotation: q,
        }
    }

    /// The transform a fraction `f` of the way from `self` to `to`:
    /// translation linearly, rotation spherically.
    pub fn lerp(&self, to: &Transform, f: f64) -> Transform {
        Transform {
            translation: self.translation.lerp(to.translation, f),
            rotation: self.rotation.slerp(to.rotation, f),
        }
    }

    /// This transform of a laser's frame in a robot's as the laser's
    /// mount: x, y, z are forward, lateral and height; roll, pitch and yaw
    /// (R = Rz(yaw)·Ry(pitch)·Rx(roll), the composition [`scan::Mount`]
    /// uses) are roll, tilt and yaw: a positive pitch about +y turns the
    /// laser's x axis down, as a positive tilt does. `None` when that is
    /// no mount (a tilt of 90° or more, a height not above the floor).
    pub fn to_mount(&self) -> Option<scan::Mount> {
        let (roll, pitch, yaw) = self.rotation.rpy();
        scan::Mount {
            tilt_rad: pitch,
            height_m: self.translation.z,
            forward_m: self.translation.x,
            lateral_m: self.translation.y,
            roll_rad: roll,
            yaw_rad: yaw,
        }
        .validated()
        .ok()
    }

    /// The transform as a pose on the floor: x, y and yaw.
    pub fn to_pose2(&self) -> scan::Pose2 {
        let (_, _, yaw) = self.rotation.rpy();
        scan::Pose2::new(self.translation.x, self.translation.y, yaw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_round_trips() {
        let (r, p, y) = Quaternion::from_rpy(0.1, -0.2, 2.5).rpy();
        assert!((r - 0.1).abs() < 1e-12 && (p + 0.2).abs() < 1e-12 && (y - 2.5).abs() < 1e-12);
    }

    #[test]
    fn composing_with_the_inverse_is_the_identity() {
        let t = Transform {
            translation: Vec3 {
                x: 1.0,
                y: -2.0,
                z: 0.5,
            },
            rotation: Quaternion::from_rpy(0.3, 0.2, -1.0),
        };
        let i = t.compose(&t.inverse());
        assert!(i.translation.x.abs() < 1e-12 && i.translation.z.abs() < 1e-12);
        assert!((i.rotation.w.abs() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn yaw_is_interpolated_the_short_way() {
        let a = Quaternion::from_rpy(0.0, 0.0, 3.0);
        let b = Quaternion::from_rpy(0.0, 0.0, -3.0);
        let (_, _, yaw) = a.slerp(b, 0.5).rpy();
        assert!((yaw.abs() - std::f64::consts::PI).abs() < 1e-9, "{yaw}");
        let (_, _, yaw) = Quaternion::IDENTITY
            .slerp(Quaternion::from_rpy(0.0, 0.0, 1.0), 0.25)
            .rpy();
        assert!((yaw - 0.25).abs() < 1e-12);
    }
}
