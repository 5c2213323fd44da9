//! The closed loop over a run: the controller asked every period what the
//! wheels should do, from the map and where the robot believes it will be
//! when they follow; how far along the path it has come; and when the run
//! is over (at the goal, given up, out of time).

use map::Traversability;
use scan::Pose2;
use sim::{Command, State};

use crate::spec::{ControllerKind, Scenario};
use crate::steering::{AvoidController, ControlView, Controller, Follower, StopController};

/// How far the robot must get along its path to count as progress, metres.
const PROGRESS_M: f64 = 0.1;
/// Below this speed the robot stands, m/s.
const STANDING_MPS: f64 = 1e-3;

/// Why a closed-loop run ended.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum End {
    /// It stood at the goal (and lingered there as the path asks).
    Goal,
    /// No progress for `give_up_s`: standing before the lethal cell at
    /// `blocked_at` (the map's frame), or stuck (`None`).
    GaveUp {
        /// The lethal cell it stood for, if one.
        blocked_at: Option<[f64; 2]>,
    },
}

/// A stop the controller made for a lethal cell: where and when the robot
/// came to stand.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Standing {
    /// When it stood, seconds into the run.
    pub t_s: f64,
    /// Where it truly stood, world metres.
    pub xy: [f64; 2],
    /// The lethal cell it stood for, in the map's frame.
    pub blocked_at: [f64; 2],
}

/// The controller and its bookkeeping over one run.
pub struct Pilot {
    controller: Box<dyn Controller>,
    period_s: f64,
    give_up_s: f64,
    linger_s: f64,
    next_decision_s: f64,
    /// The most progress yet, and since when it has been no more than
    /// [`PROGRESS_M`] beyond what it was.
    progress: (f64, f64),
    last_blocked: Option<[f64; 2]>,
    at_goal_since: Option<f64>,
    standing: Option<Standing>,
    stops: Vec<Standing>,
    end: Option<End>,
}

impl Pilot {
    /// The pilot of a scenario's closed loop; `None` for the open loop.
    pub fn new(scenario: &Scenario) -> Option<Pilot> {
        let spec = scenario.controller;
        let path = &scenario.path;
        let follower = Follower::new(
            &path.waypoints,
            (path.speed_mps, path.turn_rate_rad_s),
            &scenario.robot,
            spec.goal_tolerance_m,
            spec.period_s,
        );
        let controller: Box<dyn Controller> = match spec.kind {
            ControllerKind::Open => return None,
            ControllerKind::Stop => Box::new(StopController::new(follower, scenario.robot, &spec)),
            ControllerKind::Avoid => {
                Box::new(AvoidController::new(follower, scenario.robot, &spec))
            }
        };
        Some(Pilot {
            controller,
            period_s: spec.period_s,
            give_up_s: spec.give_up_s,
            linger_s: path.linger_s,
            next_decision_s: 0.0,
            progress: (0.0, 0.0),
            last_blocked: None,
            at_goal_since: None,
            standing: None,
            stops: Vec::new(),
            end: None,
        })
    }

    /// After a scan ending at `t_s`: the robot believes it is at
    /// `believed` (its odometry, the map's frame) and truly is at `truth`;
    /// `(now, ahead)` are its true states now and when a command given now
    /// takes effect. Returns the command to give, when a decision is due.
    pub fn step(
        &mut self,
        t_s: f64,
        (believed, truth): (Pose2, Pose2),
        (now, ahead): (State, State),
        map: &dyn Traversability,
    ) -> Option<Command> {
        if self.end.is_some() || t_s + 1e-9 < self.next_decision_s {
            return None;
        }
        self.next_decision_s = t_s + self.period_s;
        // Where the robot believes it will be: its belief moved as truly.
        let belief = believed.compose(&truth.inverse().compose(&ahead.pose));
        let decision = self.controller.decide(&ControlView {
            t_s,
            pose: belief,
            speed_mps: ahead.speed_mps,
            turn_rad_s: ahead.turn_rad_s,
            map,
        });
        self.track(
            t_s,
            truth,
            ahead.speed_mps,
            decision.progress_m,
            decision.blocked_at,
        );
        // At the goal once it stands there, now and when the wheels follow.
        if decision.at_goal && ahead.speed_mps < STANDING_MPS && now.speed_mps < STANDING_MPS {
            let since = *self.at_goal_since.get_or_insert(t_s);
            if t_s - since >= self.linger_s {
                self.end = Some(End::Goal);
            }
        }
        Some(decision.command)
    }

    fn track(
        &mut self,
        t_s: f64,
        truth: Pose2,
        speed: f64,
        progress_m: f64,
        blocked: Option<[f64; 2]>,
    ) {
        if progress_m > self.progress.0 + PROGRESS_M {
            self.progress = (progress_m, t_s);
        }
        let stands = speed < STANDING_MPS;
        self.last_blocked = if stands { blocked } else { None };
        match (stands, blocked, self.standing) {
            (true, Some(cell), None) => {
                let stop = Standing {
                    t_s,
                    xy: [truth.x, truth.y],
                    blocked_at: cell,
                };
                self.standing = Some(stop);
                self.stops.push(stop);
            }
            (false, _, Some(_)) => self.standing = None,
            _ => {}
        }
        if self.at_goal_since.is_none() && t_s - self.progress.1 >= self.give_up_s {
            self.end = Some(End::GaveUp {
                blocked_at: self.last_blocked,
            });
        }
    }

    /// Why the run ended, once it has.
    pub fn end(&self) -> Option<End> {
        self.end
    }

    /// The stop the robot stands in now, if it stands before a lethal cell.
    pub fn standing(&self) -> Option<Standing> {
        self.standing
    }

    /// Every stop it made before a lethal cell, in order.
    pub fn stops(&self) -> &[Standing] {
        &self.stops
    }

    /// How far along its path it came, metres.
    pub fn progress_m(&self) -> f64 {
        self.progress.0
    }
}
