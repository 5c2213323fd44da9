//! Analytic scenes for examples, tests and benchmarks: a floor (with holes),
//! axis-aligned boxes, and panes that return only some beams, ray cast in
//! closed form. The bench's real simulator lives elsewhere; this is the
//! smallest world that lets the mapper be exercised against geometry
//! worked out by hand.

use draw::Key;
use nalgebra::{Point3, Vector3};
use scan::{Beam, BeamRay, Motion, Mount, Reading, Scan, Units, Variant};

use crate::transform::SensorRig;

/// An axis-aligned box.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SceneBox {
    /// The corner with the lowest coordinates, metres.
    pub min: [f64; 3],
    /// The corner with the highest coordinates, metres.
    pub max: [f64; 3],
    /// Returns one beam in this many (1: opaque; 3: a pane of glass that
    /// returns one beam in three and lets the rest through). Which beams
    /// return is drawn from the scene's seed, the scan and beam index.
    pub returns_one_in: u32,
}

impl SceneBox {
    /// An opaque box.
    pub const fn solid(min: [f64; 3], max: [f64; 3]) -> SceneBox {
        SceneBox {
            min,
            max,
            returns_one_in: 1,
        }
    }
}

/// A rectangular hole in the floor, with a lower floor `depth_m` below.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Hole {
    /// The hole's corner with the lowest x and y, metres.
    pub min: [f64; 2],
    /// The hole's corner with the highest x and y, metres.
    pub max: [f64; 2],
    /// How far below the floor the lower floor lies, metres.
    pub depth_m: f64,
}

/// Range noise: a fixed bias plus Gaussian noise, drawn per beam.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct RangeNoise {
    /// Systematic error added to every range, metres.
    pub bias_m: f64,
    /// Standard deviation of the random error, metres.
    pub sigma_m: f64,
}

/// A scene: the floor z = 0 (missing inside holes), and boxes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The boxes.
    pub boxes: Vec<SceneBox>,
    /// Holes in the floor.
    pub holes: Vec<Hole>,
    /// Seed of every random draw (noise, which beams a pane returns).
    pub seed: u64,
    /// Range noise.
    pub noise: RangeNoise,
}

/// What a random draw is for: keeps the streams apart.
#[derive(Copy, Clone)]
#[repr(u64)]
enum Purpose {
    Noise = 1,
    Pane = 2,
}

impl Scene {
    /// A 2.4 m wide hallway along +x (walls at y = ±1.2 m, 2.5 m high, from
    /// x = −2 to 30) with a table (top 0.72–0.75 m, 0.8 × 1.2 m, four legs)
    /// whose front edge is 4 m ahead of the origin.
    pub fn hallway_with_table() -> Scene {
        let mut boxes = vec![
            SceneBox::solid([-2.0, 1.2, 0.0], [30.0, 1.4, 2.5]),
            SceneBox::solid([-2.0, -1.4, 0.0], [30.0, -1.2, 2.5]),
        ];
        boxes.extend(table(4.0, -0.6, 0.8, 1.2, 0.75));
        Scene {
            boxes,
            ..Scene::default()
        }
    }

    /// The range at which a ray from `origin` along the unit `direction`
    /// first returns, with no noise, or `None` when nothing does.
    /// `key` = (scan index, beam index) decides which beams a pane returns.
    pub fn cast(
        &self,
        origin: Point3<f64>,
        direction: Vector3<f64>,
        key: (u64, u64),
    ) -> Option<f64> {
        let boxes = self.boxes.iter().filter_map(|b| {
            let returns = b.returns_one_in <= 1
                || self
                    .draw(key, Purpose::Pane)
                    .below(0, u64::from(b.returns_one_in))
                    == 0;
            returns.then(|| hit_box(origin, direction, b)).flatten()
        });
        let floor = self.hit_floor(&BeamRay { origin, direction });
        boxes.chain(floor).min_by(f64::total_cmp)
    }

    /// A scan of the scene as the device would send it: `variant` beams
    /// over one scan starting at `t_s`, each cast from the sensor pose at
    /// its own time, noise added, quantised to `units` (no echo beyond their
    /// range).
    pub fn scan(
        &self,
        variant: Variant,
        units: Units,
        mount: &Mount,
        motion: Motion,
        index: u64,
        t_s: f64,
    ) -> Scan {
        let rig = SensorRig::new(mount);
        let mut scan = Scan::with_variant(variant, units);
        scan.reset(index, variant, units, t_s);
        scan.motion = motion;
        for i in 0..variant.values() {
            let angle_rad = variant.angle_rad(i);
            let t = t_s + variant.beam_time_offset_s(i);
            let ray = rig.ray(&motion.pose_at(t), angle_rad);
            let key = (index, i as u64);
            let range = self
                .cast(ray.origin, ray.direction, key)
                .map(|r| r + self.noise_m(key));
            let reading = match range.and_then(|r| units.quantise(r)) {
                Some(r) => Reading::Range(r),
                None => Reading::NoEcho,
            };
            scan.beams.push(Beam {
                angle_rad,
                t_s: t,
                reading,
            });
        }
        scan
    }

    /// Where the ray meets the floor, or the lower floor of the hole it
    /// crosses the floor's level in.
    fn hit_floor(&self, ray: &BeamRay) -> Option<f64> {
        let r0 = ray.floor_range_m()?;
        let at = ray.point_at(r0);
        match self.holes.iter().find(|h| inside(h, at.x, at.y)) {
            None => Some(r0),
            Some(h) => ray.range_to_height_m(-h.depth_m),
        }
    }

    fn noise_m(&self, key: (u64, u64)) -> f64 {
        let n = self.noise;
        if n.sigma_m == 0.0 {
            return n.bias_m;
        }
        n.bias_m + n.sigma_m * self.draw(key, Purpose::Noise).gaussian()
    }

    /// The key of the draws for beam `key.1` of scan `key.0`.
    fn draw(&self, key: (u64, u64), purpose: Purpose) -> Key {
        Key::new(self.seed, key, purpose as u64)
    }
}

/// A table: a top `top_m − 0.03 .. top_m` over `x0..x0+dx`, `y0..y0+dy`,
/// on four 5 cm legs at its corners.
pub fn table(x0: f64, y0: f64, dx: f64, dy: f64, top_m: f64) -> [SceneBox; 5] {
    let leg = |x: f64, y: f64| SceneBox::solid([x, y, 0.0], [x + 0.05, y + 0.05, top_m - 0.03]);
    [
        SceneBox::solid([x0, y0, top_m - 0.03], [x0 + dx, y0 + dy, top_m]),
        leg(x0, y0),
        leg(x0 + dx - 0.05, y0),
        leg(x0, y0 + dy - 0.05),
        leg(x0 + dx - 0.05, y0 + dy - 0.05),
    ]
}

fn inside(h: &Hole, x: f64, y: f64) -> bool {
    (h.min[0]..h.max[0]).contains(&x) && (h.min[1]..h.max[1]).contains(&y)
}

/// Slab test: the entry range of a ray into a box, when it enters ahead.
fn hit_box(o: Point3<f64>, d: Vector3<f64>, b: &SceneBox) -> Option<f64> {
    let mut near = 0.0f64;
    let mut far = f64::INFINITY;
    for k in 0..3 {
        if d[k].abs() < 1e-15 {
            if o[k] < b.min[k] || o[k] > b.max[k] {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((b.min[k] - o[k]) / d[k], (b.max[k] - o[k]) / d[k]);
        near = near.max(ta.min(tb));
        far = far.min(ta.max(tb));
    }
    (near <= far && near > 0.0).then_some(near)
}

#[cfg(test)]
mod tests {
    use super::*;
    use scan::Pose2;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn the_centre_beam_of_a_12_degree_mount_reaches_the_floor_at_h_over_sin_theta() {
        let scene = Scene::default();
        let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
        let ray = SensorRig::new(&mount).ray(&Pose2::default(), FRAC_PI_2);
        let r = scene.cast(ray.origin, ray.direction, (0, 0)).unwrap();
        assert!((r - 1.1 / 12f64.to_radians().sin()).abs() < 1e-12);
    }

    #[test]
    fn a_box_ahead_is_hit_on_its_face_and_a_hole_drops_the_floor() {
        let scene = Scene {
            boxes: vec![SceneBox::solid([3.0, -1.0, 0.0], [4.0, 1.0, 1.0])],
            holes: vec![Hole {
                min: [5.0, -1.0],
                max: [6.0, 1.0],
                depth_m: 1.0,
            }],
            ..Scene::default()
        };
        let o = Point3::new(0.0, 0.0, 0.5);
        assert_eq!(scene.cast(o, Vector3::x(), (0, 0)), Some(3.0));
        // Down at 45° from 1 m: meets z = 0 at x = 1 (floor), unless the hole
        // is there; from x = 4.5 it crosses z = 0 at x = 5.5 and lands at z = −1.
        let d = Vector3::new(1.0, 0.0, -1.0).normalize();
        let r = scene.cast(Point3::new(4.5, 0.0, 1.0), d, (0, 0)).unwrap();
        assert!((r - 2.0 * 2f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn a_pane_returns_about_one_beam_in_three() {
        let scene = Scene {
            boxes: vec![SceneBox {
                returns_one_in: 3,
                ..SceneBox::solid([2.0, -5.0, 0.0], [2.01, 5.0, 2.0])
            }],
            ..Scene::default()
        };
        let o = Point3::new(0.0, 0.0, 0.5);
        let hits = (0..3000)
            .filter(|&i| scene.cast(o, Vector3::x(), (i, 7)).is_some())
            .count();
        assert!((900..1100).contains(&hits), "{hits}");
    }
}
