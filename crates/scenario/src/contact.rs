//! The robot's body against the world: when it first touches an obstacle
//! or a person, or a wheel leaves the floor.
//!
//! The body is a box over the robot's footprint, from its step height to
//! its height above the floor under its wheels, pitched and rolled with
//! that floor as the simulator stands the body on it ([`sim::Ground`]: the
//! wheels are the footprint's corners). It touches an
//! obstacle when parry's intersection test says the box meets one of the
//! obstacle's solids (a person where its walk puts it then). A wheel over a
//! drop-off's hole wider than the robot rolls across, or beyond the floor's
//! edge, is a collision with the drop-off (or [`FLOOR_EDGE`]); so is a
//! floor patch whose surface under the wheels rises or falls by more than
//! the robot's step height and the slope it climbs over its length (a step
//! too high, a ramp's side). Floor patches are no box obstacles: the body
//! rides on them.
//!
//! The body is tested after every scan; when it touches something it did
//! not touch at the last test, the moment of contact is found by bisection
//! between the two (to a microsecond), and reported with where the robot
//! was and its speed then.

use nalgebra::{Isometry3, Translation3};
use scan::Pose2;
use sim::{Ground, Stance};
use world::{Kind, ObstacleIndex, World};

use crate::outcome::{Collision, FLOOR_EDGE};
use crate::runner::round6;
use crate::spec::RobotSpec;

/// What the body can touch.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Touch {
    /// An obstacle (a drop-off or a patch through the wheels).
    Obstacle(ObstacleIndex),
    /// The floor's own edge.
    Edge,
}

/// Watches the body over a run.
#[derive(Clone, Debug)]
pub struct ContactWatch {
    robot: RobotSpec,
    /// What the body touched at the last test.
    touching: Vec<Touch>,
    last_t_s: f64,
    collisions: Vec<Collision>,
    /// Each obstacle's plan bounds, for those that never move (worked out
    /// at the first test); `None` for walkers, drop-offs and floor patches.
    fixed_bounds: Vec<Option<([f64; 2], [f64; 2])>>,
    /// The floor under the wheels, as the simulator stands the body on it
    /// (taken from the world at the first test).
    ground: Option<Ground>,
}

/// How precisely the moment of contact is found, seconds.
const PRECISION_S: f64 = 1e-6;

impl ContactWatch {
    /// Watching a body of `robot`'s size, touching nothing at the start.
    pub fn new(robot: RobotSpec) -> ContactWatch {
        ContactWatch {
            robot,
            touching: Vec::new(),
            last_t_s: 0.0,
            collisions: Vec::new(),
            fixed_bounds: Vec::new(),
            ground: None,
        }
    }

    /// Every collision so far, in order.
    pub fn collisions(&self) -> &[Collision] {
        &self.collisions
    }

    /// Tests the body at `t_s`, the robot at `pose_at(t)` moving at
    /// `speed_at(t)` (both for any t since the last test): each thing it
    /// touches now and did not at the last test is a new collision.
    pub fn check(
        &mut self,
        world: &World,
        t_s: f64,
        pose_at: &dyn Fn(f64) -> Pose2,
        speed_at: &dyn Fn(f64) -> f64,
    ) {
        if self.fixed_bounds.len() != world.obstacles().len() {
            self.fixed_bounds = fixed_bounds(world);
        }
        if self.ground.is_none() {
            let r = &self.robot;
            let floor = world.floor().clone();
            self.ground = Some(Ground::new(
                floor,
                r.length_m,
                r.width_m,
                r.footprint_offset_m,
            ));
        }
        let now = self.touches(world, &pose_at(t_s), t_s);
        for &touch in &now {
            if self.touching.contains(&touch) {
                continue;
            }
            let t = self.moment_of(world, touch, (self.last_t_s, t_s), pose_at);
            let pose = pose_at(t);
            let (with, kind) = match touch {
                Touch::Obstacle(o) => {
                    let ob = &world.obstacles()[o as usize];
                    (ob.id.clone(), ob.kind)
                }
                Touch::Edge => (FLOOR_EDGE.to_string(), Kind::DropOff),
            };
            self.collisions.push(Collision {
                with,
                kind,
                t_s: round6(t),
                xy: [round6(pose.x), round6(pose.y)],
                speed_mps: round6(speed_at(t)),
            });
        }
        self.touching = now;
        self.last_t_s = t_s;
    }

    /// The first moment in `span` the body touches `touch`, by bisection
    /// (the span's start when it touched already then: at the run's start).
    fn moment_of(
        &self,
        world: &World,
        touch: Touch,
        span: (f64, f64),
        pose_at: &dyn Fn(f64) -> Pose2,
    ) -> f64 {
        let (mut clear, mut touching) = span;
        if self.touches_one(world, touch, &pose_at(clear), clear) {
            return clear;
        }
        while touching - clear > PRECISION_S {
            let mid = 0.5 * (clear + touching);
            if self.touches_one(world, touch, &pose_at(mid), mid) {
                touching = mid;
            } else {
                clear = mid;
            }
        }
        touching
    }

    /// Everything the body at `pose` touches at `t_s`.
    fn touches(&self, world: &World, pose: &Pose2, t_s: f64) -> Vec<Touch> {
        let wheels = self.wheels(world, pose);
        let mut found = wheel_touches(world, &wheels, &self.robot);
        let Some((body, half)) = self.body(pose, &wheels) else {
            return found;
        };
        let reach = half[0].hypot(half[1]) + 0.5;
        for (o, obstacle) in world.obstacles().iter().enumerate() {
            let o = o as ObstacleIndex;
            if matches!(obstacle.kind, Kind::DropOff | Kind::Floor) {
                continue;
            }
            let (lo, hi) = match self.fixed_bounds.get(o as usize) {
                Some(Some(bounds)) => *bounds,
                _ => world.footprint_aabb(o),
            };
            let near = lo[0] - reach <= pose.x
                && pose.x <= hi[0] + reach
                && lo[1] - reach <= pose.y
                && pose.y <= hi[1] + reach;
            if near && world.touches_box(o, t_s, &body, half) {
                found.push(Touch::Obstacle(o));
            }
        }
        found
    }

    fn touches_one(&self, world: &World, touch: Touch, pose: &Pose2, t_s: f64) -> bool {
        let wheels = self.wheels(world, pose);
        match touch {
            Touch::Obstacle(o)
                if !matches!(
                    world.obstacles()[o as usize].kind,
                    Kind::DropOff | Kind::Floor
                ) =>
            {
                self.body(pose, &wheels)
                    .is_some_and(|(body, half)| world.touches_box(o, t_s, &body, half))
            }
            _ => wheel_touches(world, &wheels, &self.robot).contains(&touch),
        }
    }

    /// The footprint's corners (front left, front right, rear left, rear
    /// right) and the floor's height under each (`None` off the floor).
    fn wheels(&self, world: &World, pose: &Pose2) -> [([f64; 2], Option<f64>); 4] {
        self.robot.footprint_corners().map(|(x, y)| {
            let (wx, wy) = pose.transform_point(x, y);
            ([wx, wy], world.floor_at(wx, wy).map(|f| f.z_m))
        })
    }

    /// The body's box (its pose and half extents) on the floor under its
    /// wheels, standing as the simulator stands it ([`Ground::stance`]);
    /// `None` with a wheel off the floor (that is a collision of its own).
    fn body(
        &self,
        pose: &Pose2,
        wheels: &[([f64; 2], Option<f64>); 4],
    ) -> Option<(Isometry3<f64>, [f64; 3])> {
        if wheels.iter().any(|w| w.1.is_none()) {
            return None;
        }
        let r = &self.robot;
        let stance = self
            .ground
            .as_ref()
            .map_or_else(|| Stance::level(*pose), |g| g.stance(*pose));
        let half_height = 0.5 * (r.height_m - r.step_height_m);
        let centre = Translation3::new(r.footprint_offset_m, 0.0, r.step_height_m + half_height);
        let body = stance.to_isometry3() * centre;
        Some((body, [0.5 * r.length_m, 0.5 * r.width_m, half_height]))
    }
}

/// Each obstacle's plan bounds when it never moves and is a box obstacle
/// of the body's (not a walker, a drop-off or a floor patch).
fn fixed_bounds(world: &World) -> Vec<Option<([f64; 2], [f64; 2])>> {
    (0..world.obstacles().len() as ObstacleIndex)
        .map(|o| {
            let ob = &world.obstacles()[o as usize];
            let fixed = ob.walk.is_none() && !matches!(ob.kind, Kind::DropOff | Kind::Floor);
            fixed.then(|| world.footprint_aabb(o))
        })
        .collect()
}

/// What the wheels touch: a drop-off's hole too wide to roll across, the
/// floor's edge, or a floor patch stepping more than the robot climbs.
fn wheel_touches(
    world: &World,
    wheels: &[([f64; 2], Option<f64>); 4],
    robot: &RobotSpec,
) -> Vec<Touch> {
    let mut found = Vec::new();
    for (xy, z) in wheels {
        if z.is_some() {
            continue;
        }
        let touch = match hole_under(world, *xy) {
            Some((o, width)) if width > robot.crossable_gap_m() => Touch::Obstacle(o),
            Some(_) => continue,
            None => Touch::Edge,
        };
        if !found.contains(&touch) {
            found.push(touch);
        }
    }
    let heights: Vec<f64> = wheels.iter().filter_map(|w| w.1).collect();
    let (low, high) = heights
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &z| {
            (l.min(z), h.max(z))
        });
    let climbable = robot.step_height_m + robot.length_m * robot.max_slope_deg.to_radians().tan();
    if heights.len() == 4 && high - low > climbable + 1e-9 {
        let patch = wheels
            .iter()
            .filter(|w| w.1 == Some(high) || w.1 == Some(low))
            .find_map(|w| world.floor_at(w.0[0], w.0[1])?.patch);
        if let Some(p) = patch {
            found.push(Touch::Obstacle(p));
        }
    }
    found
}

/// The drop-off whose hole holds `xy`, and the hole's narrowest width.
fn hole_under(world: &World, xy: [f64; 2]) -> Option<(ObstacleIndex, f64)> {
    let e = 1e-4;
    world.obstacles().iter().enumerate().find_map(|(o, ob)| {
        let hole = ob.hole.as_ref()?;
        let o = o as ObstacleIndex;
        world
            .occupies(o, [xy[0] - e, xy[1] - e], [xy[0] + e, xy[1] + e], -e, 0.0)
            .then(|| (o, hole.narrowest_width_m()))
    })
}
