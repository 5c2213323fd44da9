//! The closed loop's controllers: given the map and where the robot
//! believes it will be when the wheels follow, what speed and turn to ask.
//!
//! Both follow the scenario's path as the open loop drives it: straight
//! along its legs, turning on the spot at its corners (a turn of more than
//! [`CORNER_RAD`]), braking to stand at each corner and at the goal.
//!
//! - [`StopController`] (`[controller] kind = "stop"`) keeps to the path
//!   and brakes to a stand, at the robot's deceleration, whenever the map
//!   shows a lethal cell on the path ahead within the braking distance at
//!   its speed plus `margin_m`: within the path's corridor (half the
//!   robot's width and `clearance_m` either side), from the robot's front.
//!   It goes on once the corridor is clear.
//! - [`AvoidController`] (`kind = "avoid"`) is a dynamic window planner:
//!   every control period it tries the speeds and turn rates the robot can
//!   reach, drives each for [`HORIZON_S`] over the map's lethal cells (the
//!   body as circles along its length) and takes the best of those it can
//!   brake on before touching anything: near the path, headed for a point
//!   on the path ahead (moved on past lethal cells), fast, clear.
//!
//! The map is in the robot's odometry frame, and so is the pose the
//! controllers see: with drifting odometry the robot follows the path as
//! it believes it to be.

use map::{CellIndex, Traversability};
use scan::{Pose2, wrap_angle};
use sim::Command;

use crate::path_track::{PathTrack, distance};
use crate::spec::{ControllerSpec, RobotSpec};

/// A turn at a waypoint sharper than this is turned on the spot, radians
/// (20°).
pub const CORNER_RAD: f64 = 0.35;

/// How far ahead the avoiding planner drives each candidate, seconds.
pub const HORIZON_S: f64 = 2.0;

/// What a controller sees: where the robot believes it will be when its
/// command takes effect (its pose, speed and turn rate then) and the map.
pub struct ControlView<'a> {
    /// Seconds into the run.
    pub t_s: f64,
    /// The believed pose.
    pub pose: Pose2,
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Turn rate, rad/s.
    pub turn_rad_s: f64,
    /// The map.
    pub map: &'a dyn Traversability,
}

/// What a controller decided.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Decision {
    /// The command for the wheels.
    pub command: Command,
    /// Where the lethal cell is that made it stop, if one did.
    pub blocked_at: Option<[f64; 2]>,
    /// Whether it stands at the goal.
    pub at_goal: bool,
    /// How far along the path it believes it is, metres.
    pub progress_m: f64,
}

/// A closed-loop controller.
pub trait Controller {
    /// The command for what the robot sees now.
    fn decide(&mut self, view: &ControlView<'_>) -> Decision;
}

/// Follows a path as the open loop drives it: straight along the legs,
/// turning on the spot at corners, braking to stand at corners and at the
/// goal. Keeps how far along the robot has come (it never goes back).
#[derive(Clone, Debug)]
pub struct Follower {
    track: PathTrack,
    progress_m: f64,
    cruise_mps: f64,
    turn_rate_rad_s: f64,
    braking_mps2: f64,
    goal_tolerance_m: f64,
    /// How long a command lasts before the next decision, seconds.
    period_s: f64,
}

/// How far ahead the follower aims, metres.
const LOOKAHEAD_M: f64 = 0.5;
/// Within this of a corner the robot has reached it, metres.
const AT_CORNER_M: f64 = 0.03;
/// The least speed it creeps at towards a corner or the goal, m/s.
const CREEP_MPS: f64 = 0.05;

impl Follower {
    /// Following `waypoints` at `cruise_mps`, deciding every `period_s`.
    pub fn new(
        waypoints: &[[f64; 2]],
        (cruise_mps, turn_rate_rad_s): (f64, f64),
        robot: &RobotSpec,
        goal_tolerance_m: f64,
        period_s: f64,
    ) -> Follower {
        Follower {
            track: PathTrack::new(waypoints),
            progress_m: 0.0,
            cruise_mps,
            turn_rate_rad_s,
            braking_mps2: robot.braking_mps2,
            goal_tolerance_m,
            period_s,
        }
    }

    /// The fastest speed from which, held for a period and then braked,
    /// the robot stands within `left_m`: v·T + v²/(2b) = left; at least a
    /// creep, at most the cruise.
    pub fn speed_to_stand_in(&self, left_m: f64) -> f64 {
        let bt = self.braking_mps2 * self.period_s;
        let v = -bt + (bt * bt + 2.0 * self.braking_mps2 * left_m.max(0.0)).sqrt();
        v.max(CREEP_MPS).min(self.cruise_mps)
    }

    /// The path.
    pub fn track(&self) -> &PathTrack {
        &self.track
    }

    /// How far along the robot is, metres.
    pub fn progress_m(&self) -> f64 {
        self.progress_m
    }

    /// Moves the progress on to where `pose` is (never back).
    pub fn update(&mut self, pose: &Pose2, search_m: f64) -> f64 {
        let s = self.progress_m;
        let (near, _) = self.track.nearest([pose.x, pose.y], s - 0.5, s + search_m);
        self.progress_m = s.max(near);
        if let Some((corner, _)) = self
            .track
            .corner_after(self.progress_m - AT_CORNER_M, CORNER_RAD)
            && distance([pose.x, pose.y], self.track.point_at(corner)) < AT_CORNER_M
        {
            self.progress_m = self.progress_m.max(corner + 1e-6);
        }
        self.progress_m
    }

    /// Where the path stops the robot next: the next sharp corner, or the
    /// goal.
    pub fn next_stand_m(&self) -> f64 {
        self.track
            .corner_after(self.progress_m, CORNER_RAD)
            .map_or(self.track.length_m(), |(s, _)| s)
    }

    /// Whether the robot at `pose` is at the goal.
    pub fn at_goal(&self, pose: &Pose2) -> bool {
        self.progress_m >= self.track.length_m() - self.goal_tolerance_m
            && distance([pose.x, pose.y], self.track.goal()) <= self.goal_tolerance_m
    }

    /// The command that keeps to the path from `pose` (after
    /// [`Follower::update`]).
    pub fn follow(&self, pose: &Pose2) -> Command {
        if self.at_goal(pose) {
            return Command::default();
        }
        let stand = self.next_stand_m();
        let target_s = (self.progress_m + LOOKAHEAD_M).min(stand);
        let heading_error = self.heading_error(pose, target_s);
        if heading_error.abs() > CORNER_RAD {
            let turn = (3.0 * heading_error).clamp(-self.turn_rate_rad_s, self.turn_rate_rad_s);
            return Command {
                speed_mps: 0.0,
                turn_rad_s: turn,
            };
        }
        let speed = self.speed_to_stand_in(stand - self.progress_m);
        let reach = distance([pose.x, pose.y], self.track.point_at(target_s)).max(0.2);
        Command {
            speed_mps: speed,
            turn_rad_s: (2.0 * speed * heading_error.sin() / reach)
                .clamp(-self.turn_rate_rad_s, self.turn_rate_rad_s),
        }
    }

    /// The turn from `pose`'s heading to the point `target_s` along
    /// (to the leg's heading there when the robot stands on it).
    pub fn heading_error(&self, pose: &Pose2, target_s: f64) -> f64 {
        let target = self.track.point_at(target_s);
        let (dx, dy) = (target[0] - pose.x, target[1] - pose.y);
        let bearing = if dx.hypot(dy) < 0.02 {
            self.track.heading_at(target_s + 1e-6)
        } else {
            dy.atan2(dx)
        };
        wrap_angle(bearing - pose.yaw)
    }
}

/// The stopping controller: keeps to the path, brakes for lethal cells on
/// it (see the [module](self)).
pub struct StopController {
    follower: Follower,
    robot: RobotSpec,
    margin_m: f64,
    clearance_m: f64,
}

impl StopController {
    /// Stopping on the path `follower` keeps to.
    pub fn new(follower: Follower, robot: RobotSpec, spec: &ControllerSpec) -> StopController {
        StopController {
            follower,
            robot,
            margin_m: spec.margin_m,
            clearance_m: spec.clearance_m,
        }
    }
}

impl Controller for StopController {
    fn decide(&mut self, view: &ControlView<'_>) -> Decision {
        let s = self.follower.update(&view.pose, 2.0);
        let mut command = self.follower.follow(&view.pose);
        let speed = view.speed_mps.max(command.speed_mps);
        let braking = speed * speed / (2.0 * self.robot.braking_mps2);
        let front = s + self.robot.front_and_rear_m().0;
        let half = 0.5 * self.robot.width_m + self.clearance_m;
        let blocked_at = first_lethal_along(
            view.map,
            self.follower.track(),
            (s, front + braking + self.margin_m),
            half,
        );
        if blocked_at.is_some() && command.speed_mps > 0.0 {
            command = Command::default();
        }
        Decision {
            command,
            blocked_at,
            at_goal: self.follower.at_goal(&view.pose),
            progress_m: s,
        }
    }
}

/// The first lethal cell within `half_m` of the path between arc lengths
/// `span.0` and `span.1`, walking along it.
pub fn first_lethal_along(
    map: &dyn Traversability,
    track: &PathTrack,
    span: (f64, f64),
    half_m: f64,
) -> Option<[f64; 2]> {
    let res = map.cell_side_m();
    let reach = (half_m / res).ceil() as i64 + 1;
    track.samples(span.0, span.1, 0.5 * res).find_map(|p| {
        let centre = CellIndex::containing(p[0], p[1], res);
        (-reach..=reach)
            .flat_map(|dy| (-reach..=reach).map(move |dx| (dx, dy)))
            .map(|(dx, dy)| CellIndex::new(centre.x + dx, centre.y + dy))
            .filter(|&c| {
                let (x, y) = c.centre(res);
                distance([x, y], p) <= half_m + 0.5 * res
            })
            .find(|&c| map.lethal_at(c))
            .map(|c| {
                let (x, y) = c.centre(res);
                [x, y]
            })
    })
}

/// The avoiding controller: a dynamic window planner over the map's
/// lethal cells (see the [module](self)).
pub struct AvoidController {
    follower: Follower,
    robot: RobotSpec,
    clearance_m: f64,
    turn_rate_rad_s: f64,
    /// The body's circles: their centres' offsets ahead of the reference
    /// point, and their radius.
    circles: (Vec<f64>, f64),
}

/// The speeds and turn rates tried: this many of each.
const SPEEDS: usize = 6;
const TURNS: usize = 15;
/// The step the candidates are driven in, seconds.
const STEP_S: f64 = 0.1;
/// How far ahead along the path the avoiding planner aims, metres.
pub const AIM_AHEAD_M: f64 = 1.5;

impl AvoidController {
    /// Avoiding along the path `follower` keeps to.
    pub fn new(follower: Follower, robot: RobotSpec, spec: &ControllerSpec) -> AvoidController {
        let n = (robot.length_m / robot.width_m).ceil().max(1.0) as usize;
        let piece = robot.length_m / n as f64;
        let offsets = (0..n)
            .map(|k| robot.footprint_offset_m - 0.5 * robot.length_m + piece * (k as f64 + 0.5))
            .collect();
        let radius = (0.5 * piece).hypot(0.5 * robot.width_m);
        AvoidController {
            turn_rate_rad_s: follower.turn_rate_rad_s,
            follower,
            robot,
            clearance_m: spec.clearance_m,
            circles: (offsets, radius),
        }
    }

    /// How far the body at `pose` is from the nearest lethal cell (below
    /// zero: touching), by the distance field.
    fn clearance(&self, field: &DistanceField, pose: &Pose2) -> f64 {
        let (offsets, radius) = &self.circles;
        offsets
            .iter()
            .map(|&o| field.at(pose.x + o * pose.yaw.cos(), pose.y + o * pose.yaw.sin()) - radius)
            .fold(f64::INFINITY, f64::min)
    }

    /// The target on the path ahead: [`AIM_AHEAD_M`] along, moved on
    /// while the body could not stand there, but never past the next
    /// corner.
    fn target_s(&self, field: &DistanceField) -> f64 {
        let stand = self.follower.next_stand_m();
        let mut s = (self.follower.progress_m() + AIM_AHEAD_M).min(stand);
        let track = self.follower.track();
        while s < stand {
            let p = track.point_at(s);
            if field.at(p[0], p[1]) > self.circles.1 + self.clearance_m {
                break;
            }
            s = (s + 0.1).min(stand);
        }
        s
    }

    /// Scores driving at (`speed`, `turn`) from `start`; `None` when it
    /// would touch a lethal cell before it could brake, or end where the
    /// target cannot be reached from.
    fn score(
        &self,
        ground: &Ground,
        start: &Pose2,
        speed: f64,
        turn: f64,
        target: [f64; 2],
    ) -> Option<f64> {
        let braking = speed * speed / (2.0 * self.robot.braking_mps2) + self.clearance_m;
        let steps = (HORIZON_S / STEP_S).round() as usize;
        let mut pose = *start;
        let mut least = self.clearance(&ground.field, &pose);
        for k in 1..=steps {
            pose = arc(&pose, speed, turn, STEP_S);
            let clear = self.clearance(&ground.field, &pose);
            if clear < 0.0 {
                if speed * k as f64 * STEP_S <= braking + speed * STEP_S {
                    return None;
                }
                // It touches later on: it would have to stop short.
                least = least.min(0.0);
                break;
            }
            least = least.min(clear);
        }
        let to_go = ground.cost_to_go.at(pose.x, pose.y);
        if to_go >= DistanceField::FAR {
            return None;
        }
        let reach = self.follower.cruise_mps * HORIZON_S;
        let bearing = (target[1] - pose.y).atan2(target[0] - pose.x);
        let heading = 1.0 - wrap_angle(bearing - pose.yaw).abs() / std::f64::consts::PI;
        let clear = least.clamp(0.0, 0.5) / 0.5;
        Some(-to_go / reach + 0.3 * clear + 0.2 * heading + 0.1 * speed / self.follower.cruise_mps)
    }
}

impl AvoidController {
    /// The best scored of the speeds up to `top` and the turn rates the
    /// robot has, from `pose`; `None` when none is admissible.
    fn best_command(
        &self,
        ground: &Ground,
        pose: &Pose2,
        top: f64,
        target: [f64; 2],
    ) -> Option<Command> {
        let mut best: Option<(f64, Command)> = None;
        for i in 0..SPEEDS {
            let speed = top * i as f64 / (SPEEDS - 1) as f64;
            for j in 0..TURNS {
                let turn = self.turn_rate_rad_s * (2.0 * j as f64 / (TURNS - 1) as f64 - 1.0);
                if let Some(score) = self.score(ground, pose, speed, turn, target)
                    && best.is_none_or(|(b, _)| score > b)
                {
                    let command = Command {
                        speed_mps: speed,
                        turn_rad_s: turn,
                    };
                    best = Some((score, command));
                }
            }
        }
        best.map(|(_, command)| command)
    }
}

/// What the avoiding planner knows of the ground around the robot: how
/// far each cell is from a lethal one, and how far the target is from it
/// around them.
struct Ground {
    field: DistanceField,
    cost_to_go: DistanceField,
}

impl Controller for AvoidController {
    fn decide(&mut self, view: &ControlView<'_>) -> Decision {
        let s = self.follower.update(&view.pose, 3.0);
        let at_goal = self.follower.at_goal(&view.pose);
        let field = DistanceField::around(view.map, &view.pose, 4.0);
        let target_s = self.target_s(&field);
        let target = self.follower.track().point_at(target_s);
        let cost_to_go = field.cost_to(target, self.circles.1);
        let ground = Ground { field, cost_to_go };
        let field = &ground.field;
        let decision = |command, blocked_at| Decision {
            command,
            blocked_at,
            at_goal,
            progress_m: s,
        };
        if at_goal {
            return decision(Command::default(), None);
        }
        // At a corner, turn on the spot as the path does.
        let heading_error = self.follower.heading_error(&view.pose, target_s);
        if heading_error.abs() > 1.0 && self.clearance(field, &view.pose) > 0.0 {
            let turn = (3.0 * heading_error).clamp(-self.turn_rate_rad_s, self.turn_rate_rad_s);
            return decision(
                Command {
                    speed_mps: 0.0,
                    turn_rad_s: turn,
                },
                None,
            );
        }
        let top = self
            .follower
            .speed_to_stand_in(self.follower.next_stand_m() - s);
        match self.best_command(&ground, &view.pose, top, target) {
            Some(command) if command.speed_mps > 0.0 || command.turn_rad_s != 0.0 => {
                decision(command, None)
            }
            _ => {
                let track = self.follower.track();
                let half = 0.5 * self.robot.width_m + self.clearance_m;
                // Standing before what lies on its path, if anything does;
                // else it is hemmed in beside it (stuck).
                let blocked = first_lethal_along(view.map, track, (s, s + 2.0), half);
                decision(Command::default(), blocked)
            }
        }
    }
}

/// Driving at `speed` and `turn` for `dt_s` from `pose`: along an arc.
fn arc(pose: &Pose2, speed: f64, turn: f64, dt_s: f64) -> Pose2 {
    let heading = pose.yaw + 0.5 * turn * dt_s;
    let chord = if turn.abs() < 1e-9 {
        speed * dt_s
    } else {
        2.0 * speed / turn * (0.5 * turn * dt_s).sin()
    };
    Pose2::new(
        pose.x + chord * heading.cos(),
        pose.y + chord * heading.sin(),
        wrap_angle(pose.yaw + turn * dt_s),
    )
}

/// Distances to the nearest lethal cell over a square around the robot
/// (a two-pass chamfer over the eight neighbours), metres; outside the
/// square, and where nothing lethal lies within it, [`DistanceField::FAR`].
struct DistanceField {
    origin: CellIndex,
    side: usize,
    res: f64,
    metres: Vec<f64>,
}

impl DistanceField {
    const FAR: f64 = 1e3;

    fn around(map: &dyn Traversability, pose: &Pose2, half_m: f64) -> DistanceField {
        let res = map.cell_side_m();
        let half = (half_m / res).ceil() as i64;
        let centre = CellIndex::containing(pose.x, pose.y, res);
        let origin = CellIndex::new(centre.x - half, centre.y - half);
        let side = (2 * half + 1) as usize;
        let mut metres = vec![Self::FAR; side * side];
        for row in 0..side {
            for col in 0..side {
                let c = CellIndex::new(origin.x + col as i64, origin.y + row as i64);
                if map.lethal_at(c) {
                    metres[row * side + col] = 0.0;
                }
            }
        }
        let (straight, diagonal) = (res, res * std::f64::consts::SQRT_2);
        let pass =
            |metres: &mut Vec<f64>, order: &mut dyn Iterator<Item = (usize, usize)>, sign: i64| {
                for (row, col) in order {
                    let mut best = metres[row * side + col];
                    for (dr, dc, step) in [
                        (-1, 0, straight),
                        (0, -1, straight),
                        (-1, -1, diagonal),
                        (-1, 1, diagonal),
                    ] {
                        let (r, c) = (row as i64 + sign * dr, col as i64 + sign * dc);
                        if (0..side as i64).contains(&r) && (0..side as i64).contains(&c) {
                            best = best.min(metres[r as usize * side + c as usize] + step);
                        }
                    }
                    metres[row * side + col] = best;
                }
            };
        let cells = |reverse: bool| -> Box<dyn Iterator<Item = (usize, usize)>> {
            let all = (0..side).flat_map(move |r| (0..side).map(move |c| (r, c)));
            if reverse {
                Box::new(all.collect::<Vec<_>>().into_iter().rev())
            } else {
                Box::new(all)
            }
        };
        pass(&mut metres, &mut cells(false), 1);
        pass(&mut metres, &mut cells(true), -1);
        DistanceField {
            origin,
            side,
            res,
            metres,
        }
    }

    /// The length of the shortest 8-connected way from each cell to
    /// `goal` through cells more than `min_clear_m` from every lethal one
    /// (a body of that radius), metres; [`DistanceField::FAR`] where there
    /// is none. Dijkstra's search from the goal.
    fn cost_to(&self, goal: [f64; 2], min_clear_m: f64) -> DistanceField {
        let n = self.side;
        let mut cost = vec![Self::FAR; n * n];
        let index = |x: f64, y: f64| {
            let c = CellIndex::containing(x, y, self.res);
            let (col, row) = (c.x - self.origin.x, c.y - self.origin.y);
            ((0..n as i64).contains(&col) && (0..n as i64).contains(&row))
                .then(|| row as usize * n + col as usize)
        };
        let mut heap = std::collections::BinaryHeap::new();
        if let Some(g) = index(goal[0], goal[1]) {
            cost[g] = 0.0;
            heap.push(std::cmp::Reverse((Ordered(0.0), g)));
        }
        let diagonal = self.res * std::f64::consts::SQRT_2;
        while let Some(std::cmp::Reverse((Ordered(d), k))) = heap.pop() {
            if d > cost[k] {
                continue;
            }
            let (row, col) = ((k / n) as i64, (k % n) as i64);
            for (dr, dc) in [
                (-1, -1),
                (-1, 0),
                (-1, 1),
                (0, -1),
                (0, 1),
                (1, -1),
                (1, 0),
                (1, 1),
            ] {
                let (r, c) = (row + dr, col + dc);
                if !(0..n as i64).contains(&r) || !(0..n as i64).contains(&c) {
                    continue;
                }
                let next = r as usize * n + c as usize;
                if self.metres[next] <= min_clear_m {
                    continue;
                }
                let step = if dr != 0 && dc != 0 {
                    diagonal
                } else {
                    self.res
                };
                if d + step < cost[next] {
                    cost[next] = d + step;
                    heap.push(std::cmp::Reverse((Ordered(d + step), next)));
                }
            }
        }
        DistanceField {
            origin: self.origin,
            side: n,
            res: self.res,
            metres: cost,
        }
    }

    fn at(&self, x: f64, y: f64) -> f64 {
        let c = CellIndex::containing(x, y, self.res);
        let (col, row) = (c.x - self.origin.x, c.y - self.origin.y);
        if col < 0 || row < 0 || col as usize >= self.side || row as usize >= self.side {
            return Self::FAR;
        }
        self.metres[row as usize * self.side + col as usize]
    }
}

/// A distance that orders (never NaN here).
#[derive(Copy, Clone, Debug, PartialEq)]
struct Ordered(f64);

impl Eq for Ordered {}

impl PartialOrd for Ordered {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Ordered {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arc_at_a_turn_rate_keeps_its_radius() {
        // 1 m/s at 1 rad/s: a circle of radius 1 m about (0, 1).
        let end = arc(&Pose2::default(), 1.0, 1.0, std::f64::consts::FRAC_PI_2);
        assert!((end.x - 1.0).abs() < 1e-12 && (end.y - 1.0).abs() < 1e-12);
        let straight = arc(&Pose2::new(1.0, 2.0, 0.0), 0.5, 0.0, 2.0);
        assert_eq!((straight.x, straight.y), (2.0, 2.0));
    }
}
