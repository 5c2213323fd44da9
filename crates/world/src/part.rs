//! The solid pieces obstacles are made of, and how to place them.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::SharedShape;

use crate::MaterialIndex;

/// The shape of one part, in the part's own frame (centred on its origin).
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum PartShape {
    /// A box with these half extents along the part's x, y, z.
    Cuboid {
        /// Half the size along each axis, metres.
        half_extents: Vector3<f64>,
    },
    /// A cylinder along the part's z axis.
    Cylinder {
        /// Radius, metres.
        radius: f64,
        /// Half the length along z, metres.
        half_height: f64,
    },
    /// A ball.
    Sphere {
        /// Radius, metres.
        radius: f64,
    },
    /// A capsule along the part's z axis: a cylinder of `2 · half_height`
    /// capped by two half balls, `2 · (half_height + radius)` long in all.
    Capsule {
        /// Radius, metres.
        radius: f64,
        /// Half the length of the straight section along z, metres.
        half_height: f64,
    },
    /// A triangle (of a mesh), its corners in the part's frame: a surface
    /// without thickness, seen from both sides.
    Triangle {
        /// The corners, metres.
        vertices: [Point3<f64>; 3],
    },
}

/// One solid piece of an obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Its shape.
    pub shape: PartShape,
    /// Where it is: the world frame at t = 0 (people move later; see
    /// [`World::displacement`](crate::World::displacement)).
    pub pose: Isometry3<f64>,
    /// What its surface is made of.
    pub material: MaterialIndex,
}

impl Part {
    /// A box of full `size` centred at `center`, turned by `yaw` about z.
    pub(crate) fn cuboid(
        center: [f64; 3],
        size: [f64; 3],
        yaw: f64,
        material: MaterialIndex,
    ) -> Part {
        Part {
            shape: PartShape::Cuboid {
                half_extents: Vector3::new(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0),
            },
            pose: pose_yaw(center, yaw),
            material,
        }
    }

    /// An axis-aligned box between two corners.
    pub(crate) fn aabb_box(min: [f64; 3], max: [f64; 3], material: MaterialIndex) -> Part {
        let center = [0, 1, 2].map(|i| (min[i] + max[i]) / 2.0);
        let size = [0, 1, 2].map(|i| max[i] - min[i]);
        Part::cuboid(center, size, 0.0, material)
    }

    /// A vertical cylinder standing from `z0` to `z1` at `(x, y)`.
    pub(crate) fn upright_cylinder(
        xy: [f64; 2],
        z0: f64,
        z1: f64,
        radius: f64,
        material: MaterialIndex,
    ) -> Part {
        Part {
            shape: PartShape::Cylinder {
                radius,
                half_height: (z1 - z0) / 2.0,
            },
            pose: pose_yaw([xy[0], xy[1], (z0 + z1) / 2.0], 0.0),
            material,
        }
    }

    /// A cylinder (rod) from `a` to `b`, in any direction.
    pub(crate) fn rod(a: [f64; 3], b: [f64; 3], radius: f64, material: MaterialIndex) -> Part {
        let (a, b) = (Point3::from(a), Point3::from(b));
        let axis = b - a;
        let rotation =
            UnitQuaternion::rotation_between(&Vector3::z(), &axis).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
        Part {
            shape: PartShape::Cylinder {
                radius,
                half_height: axis.norm() / 2.0,
            },
            pose: Isometry3::from_parts(
                Translation3::from(nalgebra::center(&a, &b).coords),
                rotation,
            ),
            material,
        }
    }

    /// A triangle with these corners in the world, its frame at their
    /// centroid.
    pub(crate) fn triangle(corners: [Point3<f64>; 3], material: MaterialIndex) -> Part {
        let centre =
            Point3::from((corners[0].coords + corners[1].coords + corners[2].coords) / 3.0);
        Part {
            shape: PartShape::Triangle {
                vertices: corners.map(|c| Point3::from(c - centre)),
            },
            pose: Isometry3::translation(centre.x, centre.y, centre.z),
            material,
        }
    }

    /// A ball centred at `center`.
    pub(crate) fn sphere(center: [f64; 3], radius: f64, material: MaterialIndex) -> Part {
        Part {
            shape: PartShape::Sphere { radius },
            pose: pose_yaw(center, 0.0),
            material,
        }
    }

    /// An upright capsule at `(x, y)` reaching from `z0` to `z1` (caps included).
    pub(crate) fn upright_capsule(
        xy: [f64; 2],
        z0: f64,
        z1: f64,
        radius: f64,
        material: MaterialIndex,
    ) -> Part {
        Part {
            shape: PartShape::Capsule {
                radius,
                half_height: ((z1 - z0) / 2.0 - radius).max(0.0),
            },
            pose: pose_yaw([xy[0], xy[1], (z0 + z1) / 2.0], 0.0),
            material,
        }
    }

    /// The same part moved by `motion` (applied after its pose).
    pub(crate) fn moved(&self, motion: &Isometry3<f64>) -> Part {
        Part {
            pose: motion * self.pose,
            ..self.clone()
        }
    }

    /// The collision shape for rapier, and the pose of that shape relative to
    /// this part's pose (parry's cylinders run along y, ours along z).
    pub(crate) fn collision_shape(&self) -> (SharedShape, Isometry3<f64>) {
        let f = |v: f64| v as f32;
        match self.shape {
            PartShape::Cuboid { half_extents: h } => (
                SharedShape::cuboid(f(h.x), f(h.y), f(h.z)),
                Isometry3::identity(),
            ),
            PartShape::Cylinder {
                radius,
                half_height,
            } => (SharedShape::cylinder(f(half_height), f(radius)), y_to_z()),
            PartShape::Sphere { radius } => (SharedShape::ball(f(radius)), Isometry3::identity()),
            PartShape::Capsule {
                radius,
                half_height,
            } => (
                SharedShape::capsule_z(f(half_height), f(radius)),
                Isometry3::identity(),
            ),
            PartShape::Triangle { vertices } => {
                let p = |v: &Point3<f64>| rapier3d::math::Vector::new(f(v.x), f(v.y), f(v.z));
                (
                    SharedShape::triangle(p(&vertices[0]), p(&vertices[1]), p(&vertices[2])),
                    Isometry3::identity(),
                )
            }
        }
    }

    /// The world-frame axis-aligned bounds of the part at its pose.
    pub(crate) fn aabb(&self) -> ([f64; 3], [f64; 3]) {
        let r = self.pose.rotation.to_rotation_matrix();
        let m = r.matrix();
        let c = self.pose.translation.vector;
        // Half extents of the part's own box (cylinders and capsules as
        // their bounding boxes are exact for axis-aligned poses and
        // conservative otherwise; a sphere is the same in every frame).
        let local = match self.shape {
            PartShape::Cuboid { half_extents } => half_extents,
            PartShape::Cylinder {
                radius,
                half_height,
            } => Vector3::new(radius, radius, half_height),
            PartShape::Sphere { radius } => return sphere_aabb(c, radius),
            PartShape::Capsule {
                radius,
                half_height,
            } => Vector3::new(radius, radius, half_height + radius),
            PartShape::Triangle { vertices } => {
                let world = vertices.map(|v| self.pose * v);
                return (
                    [0, 1, 2].map(|i| world.iter().map(|w| w[i]).fold(f64::INFINITY, f64::min)),
                    [0, 1, 2].map(|i| world.iter().map(|w| w[i]).fold(f64::NEG_INFINITY, f64::max)),
                );
            }
        };
        let half = [0, 1, 2].map(|i| (0..3).map(|j| m[(i, j)].abs() * local[j]).sum::<f64>());
        (
            [c.x - half[0], c.y - half[1], c.z - half[2]],
            [c.x + half[0], c.y + half[1], c.z + half[2]],
        )
    }
}

/// The axis-aligned bounds of parts' bounds `aabbs` ((min, max) each):
/// `None` for no part.
pub(crate) fn union_of(
    aabbs: impl IntoIterator<Item = ([f64; 3], [f64; 3])>,
) -> Option<([f64; 3], [f64; 3])> {
    aabbs.into_iter().reduce(|(lo, hi), (a, b)| {
        (
            [0, 1, 2].map(|i| lo[i].min(a[i])),
            [0, 1, 2].map(|i| hi[i].max(b[i])),
        )
    })
}

fn sphere_aabb(c: Vector3<f64>, r: f64) -> ([f64; 3], [f64; 3]) {
    ([c.x - r, c.y - r, c.z - r], [c.x + r, c.y + r, c.z + r])
}

/// A pose at `center`, turned by `yaw` about z.
pub(crate) fn pose_yaw(center: [f64; 3], yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(center[0], center[1], center[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// The rotation that takes parry's y-axis shapes to our z axis: +90° about x.
fn y_to_z() -> Isometry3<f64> {
    Isometry3::rotation(Vector3::x() * std::f64::consts::FRAC_PI_2)
}

/// A planar frame (position and heading) for laying out an element's parts
/// in its own coordinates: x along its length, y across, z up.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Frame {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) yaw: f64,
}

impl Frame {
    pub(crate) fn new(xy: [f64; 2], yaw: f64) -> Frame {
        Frame {
            x: xy[0],
            y: xy[1],
            yaw,
        }
    }

    /// A local point in world coordinates.
    pub(crate) fn point(&self, lx: f64, ly: f64, z: f64) -> [f64; 3] {
        let (s, c) = self.yaw.sin_cos();
        [self.x + c * lx - s * ly, self.y + s * lx + c * ly, z]
    }

    /// A local point's world x, y.
    pub(crate) fn xy(&self, lx: f64, ly: f64) -> [f64; 2] {
        let p = self.point(lx, ly, 0.0);
        [p[0], p[1]]
    }

    /// A box in local coordinates, turned by `local_yaw` within the frame.
    pub(crate) fn cuboid(
        &self,
        center: [f64; 3],
        size: [f64; 3],
        local_yaw: f64,
        material: MaterialIndex,
    ) -> Part {
        Part::cuboid(
            self.point(center[0], center[1], center[2]),
            size,
            self.yaw + local_yaw,
            material,
        )
    }

    /// A rod between two local points.
    pub(crate) fn rod(
        &self,
        a: [f64; 3],
        b: [f64; 3],
        radius: f64,
        material: MaterialIndex,
    ) -> Part {
        Part::rod(
            self.point(a[0], a[1], a[2]),
            self.point(b[0], b[1], b[2]),
            radius,
            material,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rod_along_x_spans_its_end_points() {
        let rod = Part::rod([1.0, 2.0, 0.9], [3.0, 2.0, 0.9], 0.02, 0);
        let (min, max) = rod.aabb();
        assert!((min[0] - 1.0).abs() < 1e-12 && (max[0] - 3.0).abs() < 1e-12);
        assert!((min[2] - 0.88).abs() < 1e-12 && (max[2] - 0.92).abs() < 1e-12);
    }

    #[test]
    fn a_turned_box_has_the_bounds_of_its_corners() {
        // 2 × 1 box turned by 90°: 1 along x, 2 along y.
        let b = Part::cuboid(
            [0.0, 0.0, 0.5],
            [2.0, 1.0, 1.0],
            std::f64::consts::FRAC_PI_2,
            0,
        );
        let (min, max) = b.aabb();
        assert!(
            (max[0] - 0.5).abs() < 1e-12 && (max[1] - 1.0).abs() < 1e-12,
            "{max:?}"
        );
        assert!((min[2]).abs() < 1e-12);
    }

    #[test]
    fn frames_turn_local_points() {
        let f = Frame::new([1.0, 1.0], std::f64::consts::FRAC_PI_2);
        let p = f.point(2.0, 0.0, 0.3);
        assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 3.0).abs() < 1e-12 && p[2] == 0.3);
    }
}
