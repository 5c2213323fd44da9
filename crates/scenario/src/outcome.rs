//! How a run ended: at the goal, stopped before something, in a
//! collision, or stuck; and each collision the robot's body had.

use scan::Pose2;
use serde::{Deserialize, Serialize};
use world::{Kind, ObstacleIndex, World};

use crate::closed_loop::{End, Pilot, Standing};
use crate::contact::ContactWatch;
use crate::judge::{Judge, distance_to_cells, hazard_cells};
use crate::report::ScenarioReport;
use crate::runner::round6;
use crate::spec::Scenario;

/// How a run ended.
///
/// Serialised as its [`OutcomeKind::name`].
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutcomeKind {
    /// It reached the path's last waypoint (the open loop: drove the whole
    /// path) without touching anything.
    ReachedGoal,
    /// The controller stood before a lethal cell until it gave up.
    Stopped,
    /// Its body touched an obstacle or a person, or a wheel went over a
    /// drop-off.
    Collided,
    /// It made no progress for the controller's `give_up_s`, or ran out of
    /// time, without standing before anything.
    Stuck,
}

impl OutcomeKind {
    /// The words used in scenario files and reports.
    pub const NAMES: [&'static str; 4] = ["reached_goal", "stopped", "collided", "stuck"];

    /// The word used in scenario files and reports.
    pub fn name(self) -> &'static str {
        match self {
            OutcomeKind::ReachedGoal => "reached_goal",
            OutcomeKind::Stopped => "stopped",
            OutcomeKind::Collided => "collided",
            OutcomeKind::Stuck => "stuck",
        }
    }

    pub(crate) fn from_name(name: &str) -> OutcomeKind {
        match name {
            "stopped" => OutcomeKind::Stopped,
            "collided" => OutcomeKind::Collided,
            "stuck" => OutcomeKind::Stuck,
            _ => OutcomeKind::ReachedGoal,
        }
    }
}

/// The id a collision with the floor's own edge reports (there is no
/// obstacle there).
pub const FLOOR_EDGE: &str = "floor_edge";

/// One collision: the moment the robot's body first touched something.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Collision {
    /// What it touched: an obstacle's id, or [`FLOOR_EDGE`].
    pub with: String,
    /// Its kind (a drop-off for the floor's edge).
    pub kind: Kind,
    /// When, seconds into the run.
    pub t_s: f64,
    /// Where the robot's reference point was, world metres.
    pub xy: [f64; 2],
    /// The robot's speed then, m/s.
    pub speed_mps: f64,
}

/// Where and before what a stopping controller stood at the end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stop {
    /// The obstacle whose hazard footprint holds the lethal cell it
    /// stopped for (within a cell); `null` when none does: the stop was for
    /// a false positive or a walker's ghost (see `ghost`).
    pub before: Option<String>,
    /// That obstacle's kind.
    pub kind: Option<Kind>,
    /// The distance from the robot's footprint to that obstacle (or to the
    /// lethal cell, when none), metres.
    pub clearance_m: f64,
    /// Whether the lethal cell it stopped for was a ghost, where a walker
    /// had been (the judge's [`crate::Judge::is_ghost`]).
    pub ghost: bool,
    /// When it came to stand, seconds into the run.
    pub t_s: f64,
    /// Where its reference point stood, world metres.
    pub xy: [f64; 2],
}

/// What the report says of how a run ended: the pilot of its closed loop
/// (none for the open loop), the body's contacts, and where it stood.
pub(crate) struct RunEnd<'a> {
    pub(crate) pilot: Option<&'a Pilot>,
    pub(crate) judge: &'a Judge,
    pub(crate) contacts: &'a ContactWatch,
    /// From the world to the map's (odometry) frame, at the end.
    pub(crate) to_map: Pose2,
    pub(crate) true_pose: Pose2,
    /// The run was stopped before its end (`until_s`, or the open loop's
    /// `duration_s` before the drive's end).
    pub(crate) cut_short: bool,
}

impl RunEnd<'_> {
    /// Fills the report's controller, outcome, collisions, stop and goal
    /// distance.
    pub(crate) fn fill(&self, scenario: &Scenario, world: &World, report: &mut ScenarioReport) {
        report.controller = scenario.controller.kind.name().to_string();
        report.collisions = self.contacts.collisions().to_vec();
        report.stopped = self
            .pilot
            .and_then(|p| p.standing())
            .map(|s| self.stop_report(scenario, world, s));
        let goal = *scenario.path.waypoints.last().unwrap_or(&[0.0, 0.0]);
        report.goal_distance_m = Some(round6(
            (self.true_pose.x - goal[0]).hypot(self.true_pose.y - goal[1]),
        ));
        report.outcome = if !report.collisions.is_empty() {
            Some(OutcomeKind::Collided)
        } else if self.cut_short {
            None
        } else {
            Some(match self.pilot.and_then(Pilot::end) {
                None if self.pilot.is_none() => OutcomeKind::ReachedGoal,
                Some(End::Goal) => OutcomeKind::ReachedGoal,
                Some(End::GaveUp {
                    blocked_at: Some(_),
                }) => OutcomeKind::Stopped,
                _ if report.stopped.is_some() => OutcomeKind::Stopped,
                _ => OutcomeKind::Stuck,
            })
        };
    }

    /// Before what the robot stands: the obstacle whose hazard footprint
    /// holds the lethal cell it stands for (within a cell), and the
    /// distance from its footprint to that footprint; or, when none does,
    /// to the cell.
    fn stop_report(&self, scenario: &Scenario, world: &World, stop: Standing) -> Stop {
        let config = scenario.judge_config();
        let res = config.resolution_m;
        let (cx, cy) = self
            .to_map
            .inverse()
            .transform_point(stop.blocked_at[0], stop.blocked_at[1]);
        let cell = map::CellIndex::containing(cx, cy, res);
        let holder = (0..world.obstacles().len() as ObstacleIndex).find_map(|o| {
            let cells = hazard_cells(world, o, &config);
            cells
                .iter()
                .any(|h| (h.x - cell.x).abs() <= 1 && (h.y - cell.y).abs() <= 1)
                .then_some((o, cells))
        });
        let (before, kind, cells) = match holder {
            Some((o, cells)) => {
                let ob = &world.obstacles()[o as usize];
                (Some(ob.id.clone()), Some(ob.kind), cells)
            }
            None => (None, None, vec![cell]),
        };
        Stop {
            before,
            kind,
            clearance_m: round6(distance_to_cells(
                &self.true_pose,
                &scenario.robot,
                &cells,
                res,
            )),
            ghost: self.judge.is_ghost(cell),
            t_s: round6(stop.t_s),
            xy: [round6(stop.xy[0]), round6(stop.xy[1])],
        }
    }
}
