//! The scene caster's primitives: one part's solid in its own frame, where it
//! stands, and the closed-form f64 ray intersections, with rapier's
//! conventions (a ray starting inside or on a solid meets it at 0).

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};
use world::PartShape;

/// A solid in its own frame, centred on the origin (round ones along z).
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) enum Solid {
    /// A box of these half extents.
    Cuboid(Vector3<f64>),
    /// A cylinder: radius, half length.
    Cylinder(f64, f64),
    /// A ball: radius.
    Sphere(f64),
    /// A capsule: radius, half length of the straight part.
    Capsule(f64, f64),
    /// A triangle: its corners (about the origin).
    Triangle([Vector3<f64>; 3]),
}

impl Solid {
    pub(crate) fn of(shape: &PartShape) -> Solid {
        match *shape {
            PartShape::Cuboid { half_extents } => Solid::Cuboid(half_extents),
            PartShape::Cylinder {
                radius,
                half_height,
            } => Solid::Cylinder(radius, half_height),
            PartShape::Sphere { radius } => Solid::Sphere(radius),
            PartShape::Capsule {
                radius,
                half_height,
            } => Solid::Capsule(radius, half_height),
            PartShape::Triangle { vertices } => Solid::Triangle(vertices.map(|v| v.coords)),
        }
    }

    /// Half extents of the solid's bounding box in its own frame.
    fn half_box(&self) -> Vector3<f64> {
        match *self {
            Solid::Cuboid(h) => h,
            Solid::Cylinder(r, hh) => Vector3::new(r, r, hh),
            Solid::Sphere(r) => Vector3::repeat(r),
            Solid::Capsule(r, hh) => Vector3::new(r, r, hh + r),
            Solid::Triangle(v) => v[0].abs().sup(&v[1].abs()).sup(&v[2].abs()),
        }
    }

    /// The first point along `o + t·d` (t ≥ 0) in the solid's frame: `t`
    /// and the outward normal there (not unit), zero when `o` is inside.
    fn intersect(&self, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
        match *self {
            Solid::Cuboid(h) => cuboid(&h, o, d),
            Solid::Cylinder(r, hh) => cylinder(r, hh, o, d),
            Solid::Sphere(r) => sphere(r, o, d),
            Solid::Capsule(r, hh) => capsule(r, hh, o, d),
            Solid::Triangle(v) => triangle(&v, o, d),
        }
    }
}

/// A solid placed in the world.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Prim {
    pub(crate) solid: Solid,
    /// World to solid frame: `local = to_local · (p − centre)`.
    to_local: Matrix3<f64>,
    centre: Vector3<f64>,
}

/// An oriented bounding box: centre and its three half axes in the world.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Obb {
    pub(crate) centre: Vector3<f64>,
    pub(crate) axes: [Vector3<f64>; 3],
}

impl Obb {
    /// The axis-aligned bounds: (low corner, high corner).
    pub(crate) fn aabb(&self) -> ([f64; 3], [f64; 3]) {
        let half: [f64; 3] = std::array::from_fn(|i| self.axes.iter().map(|a| a[i].abs()).sum());
        (
            std::array::from_fn(|i| self.centre[i] - half[i]),
            std::array::from_fn(|i| self.centre[i] + half[i]),
        )
    }
}

impl Prim {
    /// `solid` at `pose` (its frame in the world).
    pub(crate) fn placed(solid: Solid, pose: &Isometry3<f64>) -> Prim {
        Prim {
            solid,
            to_local: pose.rotation.to_rotation_matrix().matrix().transpose(),
            centre: pose.translation.vector,
        }
    }

    /// The solid's bounding box along its own axes.
    pub(crate) fn obb(&self) -> Obb {
        let h = self.solid.half_box();
        Obb {
            centre: self.centre,
            axes: std::array::from_fn(|k| self.to_local.row(k).transpose() * h[k]),
        }
    }

    /// The first point of the solid along `o + t·d` with `0 ≤ t ≤ max_t`:
    /// `t` and the world outward normal there (not unit), zero when the ray
    /// starts inside (or on) the solid.
    pub(crate) fn intersect(
        &self,
        o: &Point3<f64>,
        d: &Vector3<f64>,
        max_t: f64,
    ) -> Option<(f64, Vector3<f64>)> {
        let lo = self.to_local * (o.coords - self.centre);
        let ld = self.to_local * d;
        let (t, n) = self.solid.intersect(&lo, &ld)?;
        (t <= max_t).then(|| (t, self.to_local.tr_mul(&n)))
    }
}

/// The slab test (parry's `clip_aabb_line`): entry `t` and face normal;
/// inside (entry behind the origin) gives 0 and no normal.
fn cuboid(h: &Vector3<f64>, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
    let (mut t_near, mut t_far) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut axis = None;
    for i in 0..3 {
        if d[i] == 0.0 {
            if o[i] < -h[i] || o[i] > h[i] {
                return None;
            }
            continue;
        }
        let inv = 1.0 / d[i];
        let (a, b) = ((-h[i] - o[i]) * inv, (h[i] - o[i]) * inv);
        let (near, far) = if a > b { (b, a) } else { (a, b) };
        if near > t_near {
            t_near = near;
            axis = Some(i);
        }
        t_far = t_far.min(far);
        if t_far < 0.0 || t_near > t_far {
            return None;
        }
    }
    match axis {
        Some(i) if t_near >= 0.0 => {
            let mut n = Vector3::zeros();
            n[i] = -d[i].signum();
            Some((t_near, n))
        }
        _ => Some((0.0, Vector3::zeros())),
    }
}

/// Where a ray from outside enters the round set `|p| ≤ r` (a ball, or a
/// tube when `o` and `d` are projected onto the plane across its axis):
/// solved at the ray's closest approach, so a distant origin does not
/// cancel the radius.
fn round_entry(o: &Vector3<f64>, d: &Vector3<f64>, r: f64) -> Option<f64> {
    let a = d.norm_squared();
    if a == 0.0 {
        return None;
    }
    let t_closest = -o.dot(d) / a;
    let h = r * r - (o + d * t_closest).norm_squared();
    (h >= 0.0 && t_closest >= 0.0).then(|| (t_closest - (h / a).sqrt()).max(0.0))
}

/// The tube `x² + y² ≤ r²` entered between `z = ±hh`: `t` and the normal.
fn tube(r: f64, hh: f64, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
    let flat = |v: &Vector3<f64>| Vector3::new(v.x, v.y, 0.0);
    let t = round_entry(&flat(o), &flat(d), r)?;
    let p = o + d * t;
    (p.z.abs() <= hh).then(|| (t, flat(&p)))
}

fn nearer(
    a: Option<(f64, Vector3<f64>)>,
    b: Option<(f64, Vector3<f64>)>,
) -> Option<(f64, Vector3<f64>)> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.0 < x.0 { y } else { x }),
        (x, y) => x.or(y),
    }
}

fn cylinder(r: f64, hh: f64, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
    let radial = o.x * o.x + o.y * o.y;
    if radial <= r * r && o.z.abs() <= hh {
        return Some((0.0, Vector3::zeros()));
    }
    let side = if radial > r * r {
        tube(r, hh, o, d)
    } else {
        None
    };
    // Only the cap on the origin's side can be entered first.
    let cap = (o.z.abs() > hh && o.z * d.z < 0.0)
        .then(|| {
            let z = hh.copysign(o.z);
            let t = (z - o.z) / d.z;
            let p = o + d * t;
            (p.x * p.x + p.y * p.y <= r * r).then(|| (t, Vector3::new(0.0, 0.0, o.z.signum())))
        })
        .flatten();
    nearer(side, cap)
}

fn sphere(r: f64, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
    if o.norm_squared() <= r * r {
        return Some((0.0, Vector3::zeros()));
    }
    round_entry(o, d, r).map(|t| (t, o + d * t))
}

fn capsule(r: f64, hh: f64, o: &Vector3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
    let end = |z: f64| Vector3::new(0.0, 0.0, z);
    if (o - end(o.z.clamp(-hh, hh))).norm_squared() <= r * r {
        return Some((0.0, Vector3::zeros()));
    }
    let side = if o.x * o.x + o.y * o.y > r * r {
        tube(r, hh, o, d)
    } else {
        None
    };
    let cap = |z: f64| sphere(r, &(o - end(z)), d);
    nearer(side, nearer(cap(hh), cap(-hh)))
}

/// A ray and a triangle (Möller–Trumbore): `t` and the triangle's normal
/// (not unit), for a hit at t ≥ 0 inside it, edges included.
fn triangle(
    v: &[Vector3<f64>; 3],
    o: &Vector3<f64>,
    d: &Vector3<f64>,
) -> Option<(f64, Vector3<f64>)> {
    let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-300 {
        return None;
    }
    let s = o - v[0];
    let u = s.dot(&p) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let w = d.dot(&q) / det;
    if w < 0.0 || u + w > 1.0 {
        return None;
    }
    let t = e2.dot(&q) / det;
    (t >= 0.0).then(|| (t, e1.cross(&e2)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hit(solid: Solid, o: [f64; 3], d: [f64; 3]) -> Option<(f64, Vector3<f64>)> {
        solid.intersect(&Vector3::from(o), &Vector3::from(d))
    }

    #[test]
    fn each_solid_is_met_where_it_should_be() {
        let cases = [
            (Solid::Cuboid(Vector3::new(1.0, 2.0, 3.0)), 4.0),
            (Solid::Cylinder(1.0, 3.0), 4.0),
            (Solid::Sphere(1.0), 4.0),
            (Solid::Capsule(1.0, 2.0), 4.0),
        ];
        for (solid, t) in cases {
            let (got, n) = hit(solid, [-5.0, 0.0, 0.0], [1.0, 0.0, 0.0]).unwrap();
            assert!((got - t).abs() < 1e-12, "{solid:?}: {got}");
            assert!(n.normalize().dot(&-Vector3::x()) > 1.0 - 1e-12);
        }
        // From above: the cylinder's cap, the capsule's tip.
        let (t, n) = hit(Solid::Cylinder(1.0, 3.0), [0.5, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap();
        assert!((t - 2.0).abs() < 1e-12 && n.z > 0.0);
        let (t, _) = hit(Solid::Capsule(1.0, 2.0), [0.0, 0.0, 5.0], [0.0, 0.0, -1.0]).unwrap();
        assert!((t - 2.0).abs() < 1e-12);
    }

    #[test]
    fn misses_and_insides() {
        for solid in [
            Solid::Cuboid(Vector3::new(1.0, 1.0, 1.0)),
            Solid::Cylinder(1.0, 1.0),
            Solid::Sphere(1.0),
            Solid::Capsule(1.0, 1.0),
        ] {
            assert_eq!(hit(solid, [-5.0, 2.5, 0.0], [1.0, 0.0, 0.0]), None);
            assert_eq!(hit(solid, [5.0, 0.0, 0.0], [1.0, 0.0, 0.0]), None);
            assert_eq!(
                hit(solid, [0.1, 0.2, 0.3], [1.0, 0.0, 0.0]),
                Some((0.0, Vector3::zeros()))
            );
        }
    }
}
