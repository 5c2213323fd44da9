//! How a run ended: at the goal, stopped before something, in a
//! collision, or stuck; and each collision the robot's body had.

use serde::{Deserialize, Serialize};
use world::Kind;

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
