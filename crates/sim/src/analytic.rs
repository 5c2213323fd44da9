//! A small analytic caster: a floor, axis-aligned boxes and vertical
//! cylinders, intersected in closed form. It is the reference the scanner's
//! own tests are checked against, independent of rapier, and a template for
//! faster casters.

use nalgebra::{Point3, Vector3};
use scan::{BeamRay, HitTruth};

use crate::caster::{CastHit, Caster, Optics};

/// One analytic shape.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Shape {
    /// An axis-aligned box between two corners.
    Box {
        /// The low corner.
        min: Point3<f64>,
        /// The high corner.
        max: Point3<f64>,
    },
    /// A vertical cylinder.
    Cylinder {
        /// Centre of its base on the floor plane (x, y) and its z range.
        x: f64,
        /// y of the axis.
        y: f64,
        /// Radius.
        radius: f64,
        /// Bottom.
        z_min: f64,
        /// Top.
        z_max: f64,
    },
}

/// A shape with what it belongs to and how it reflects.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Body {
    /// The shape.
    pub shape: Shape,
    /// What a hit on it reports.
    pub truth: HitTruth,
    /// How it reflects.
    pub optics: Optics,
}

/// A floor at z = 0 (optional) and bodies.
#[derive(Clone, Debug, Default)]
pub struct AnalyticScene {
    /// The floor's optics, or `None` for no floor.
    pub floor: Option<Optics>,
    /// The bodies; a hit's key is the body's index, `usize::MAX` for the floor.
    pub bodies: Vec<Body>,
}

const FLOOR_KEY: usize = usize::MAX;

impl Caster for AnalyticScene {
    type Key = usize;

    fn cast(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
        exclude: Option<usize>,
    ) -> Option<CastHit<usize>> {
        let mut best: Option<CastHit<usize>> = None;
        let mut consider =
            |range: f64, normal: Vector3<f64>, truth: HitTruth, optics: Optics, key: usize| {
                if exclude == Some(key) || !(1e-9..=max_range_m).contains(&range) {
                    return;
                }
                if best.as_ref().is_none_or(|b| range < b.range_m) {
                    let normal = if normal.dot(dir) > 0.0 {
                        -normal
                    } else {
                        normal
                    };
                    best = Some(CastHit {
                        range_m: range,
                        point: origin + dir * range,
                        normal,
                        truth,
                        optics,
                        key,
                    });
                }
            };
        let ray = BeamRay {
            origin: *origin,
            direction: *dir,
        };
        if let Some(optics) = self.floor
            && let Some(range) = ray.floor_range_m()
        {
            consider(range, Vector3::z(), HitTruth::Floor, optics, FLOOR_KEY);
        }
        for (key, body) in self.bodies.iter().enumerate() {
            if let Some((range, normal)) = intersect(&body.shape, origin, dir) {
                consider(range, normal, body.truth, body.optics, key);
            }
        }
        best
    }

    fn set_time(&mut self, _t_s: f64) {}
}

fn intersect(shape: &Shape, o: &Point3<f64>, d: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
    match *shape {
        Shape::Box { min, max } => intersect_box(&min, &max, o, d),
        Shape::Cylinder {
            x,
            y,
            radius,
            z_min,
            z_max,
        } => intersect_cylinder(x, y, radius, z_min, z_max, o, d),
    }
}

/// Slab test; returns the entry distance and the entry face's normal.
fn intersect_box(
    min: &Point3<f64>,
    max: &Point3<f64>,
    o: &Point3<f64>,
    d: &Vector3<f64>,
) -> Option<(f64, Vector3<f64>)> {
    let mut t_enter = f64::NEG_INFINITY;
    let mut t_exit = f64::INFINITY;
    let mut normal = Vector3::zeros();
    for axis in 0..3 {
        if d[axis].abs() < 1e-15 {
            if o[axis] < min[axis] || o[axis] > max[axis] {
                return None;
            }
            continue;
        }
        let t0 = (min[axis] - o[axis]) / d[axis];
        let t1 = (max[axis] - o[axis]) / d[axis];
        let (near, far) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
        if near > t_enter {
            t_enter = near;
            normal = Vector3::zeros();
            normal[axis] = -d[axis].signum();
        }
        t_exit = t_exit.min(far);
    }
    (t_enter <= t_exit && t_enter > 0.0).then_some((t_enter, normal))
}

fn intersect_cylinder(
    cx: f64,
    cy: f64,
    r: f64,
    z_min: f64,
    z_max: f64,
    o: &Point3<f64>,
    d: &Vector3<f64>,
) -> Option<(f64, Vector3<f64>)> {
    let (px, py) = (o.x - cx, o.y - cy);
    let a = d.x * d.x + d.y * d.y;
    let mut best: Option<(f64, Vector3<f64>)> = None;
    if a > 1e-15 {
        let b = 2.0 * (px * d.x + py * d.y);
        let c = px * px + py * py - r * r;
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / (2.0 * a);
            let z = o.z + d.z * t;
            if t > 0.0 && (z_min..=z_max).contains(&z) {
                let n = Vector3::new(px + d.x * t, py + d.y * t, 0.0) / r;
                best = Some((t, n));
            }
        }
    }
    if d.z.abs() > 1e-15 {
        for (z, nz) in [(z_max, 1.0), (z_min, -1.0)] {
            let t = (z - o.z) / d.z;
            let (hx, hy) = (px + d.x * t, py + d.y * t);
            if t > 0.0 && hx * hx + hy * hy <= r * r && best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, Vector3::new(0.0, 0.0, nz)));
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAINT: Optics = Optics::matt(0.8);

    #[test]
    fn a_box_ahead_is_hit_on_its_near_face() {
        let scene = AnalyticScene {
            floor: None,
            bodies: vec![Body {
                shape: Shape::Box {
                    min: Point3::new(3.0, -1.0, 0.0),
                    max: Point3::new(3.5, 1.0, 2.0),
                },
                truth: HitTruth::Obstacle(0),
                optics: PAINT,
            }],
        };
        let hit = scene
            .cast(&Point3::new(0.0, 0.0, 1.0), &Vector3::x(), 10.0, None)
            .unwrap();
        assert!((hit.range_m - 3.0).abs() < 1e-12);
        assert_eq!(hit.normal, -Vector3::x());
        assert!(
            scene
                .cast(&Point3::new(0.0, 0.0, 1.0), &Vector3::x(), 10.0, Some(0))
                .is_none()
        );
        assert!(
            scene
                .cast(&Point3::new(0.0, 0.0, 1.0), &Vector3::x(), 2.9, None)
                .is_none()
        );
    }

    #[test]
    fn a_cylinder_is_hit_at_its_radius_and_its_top() {
        let scene = AnalyticScene {
            floor: Some(PAINT),
            bodies: vec![Body {
                shape: Shape::Cylinder {
                    x: 2.0,
                    y: 0.0,
                    radius: 0.5,
                    z_min: 0.0,
                    z_max: 1.0,
                },
                truth: HitTruth::Obstacle(3),
                optics: PAINT,
            }],
        };
        let side = scene
            .cast(&Point3::new(0.0, 0.0, 0.5), &Vector3::x(), 10.0, None)
            .unwrap();
        assert!((side.range_m - 1.5).abs() < 1e-12);
        let top = scene
            .cast(&Point3::new(2.0, 0.0, 3.0), &-Vector3::z(), 10.0, None)
            .unwrap();
        assert!((top.range_m - 2.0).abs() < 1e-12);
        assert_eq!(top.truth, HitTruth::Obstacle(3));
        let floor = scene
            .cast(&Point3::new(5.0, 0.0, 3.0), &-Vector3::z(), 10.0, None)
            .unwrap();
        assert_eq!(floor.truth, HitTruth::Floor);
    }
}
