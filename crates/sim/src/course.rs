//! How the vehicle moves: along a plan made before the run, or steered as
//! it goes by a controller that reads the map.

use scan::Pose2;

use crate::drive::Drive;
use crate::steer::{Command, Steered};

/// The vehicle's motion: a [`Drive`] fixed beforehand (the open loop), or a
/// [`Steered`] vehicle that follows commands given during the run.
#[derive(Clone, Debug, PartialEq)]
pub enum Course {
    /// Along a plan.
    Planned(Drive),
    /// Steered as it goes.
    Steered(Steered),
}

impl From<Drive> for Course {
    fn from(drive: Drive) -> Course {
        Course::Planned(drive)
    }
}

impl From<Steered> for Course {
    fn from(steered: Steered) -> Course {
        Course::Steered(steered)
    }
}

impl Course {
    /// The true pose at `t_s` (a steered vehicle: as far as it has driven).
    pub fn pose_at(&self, t_s: f64) -> Pose2 {
        match self {
            Course::Planned(d) => d.pose_at(t_s),
            Course::Steered(s) => s.state_at(t_s).pose,
        }
    }

    /// The speed along the heading at `t_s`, m/s.
    pub fn speed_at(&self, t_s: f64) -> f64 {
        match self {
            Course::Planned(d) => d.speed_at(t_s),
            Course::Steered(s) => s.state_at(t_s).speed_mps,
        }
    }

    /// The acceleration along the heading at `t_s`, m/s².
    pub fn accel_at(&self, t_s: f64) -> f64 {
        match self {
            Course::Planned(d) => d.accel_at(t_s),
            Course::Steered(s) => s.state_at(t_s).accel_mps2,
        }
    }

    /// The acceleration across the heading at `t_s` (speed times turn
    /// rate, to the left positive), m/s²: nil on a plan, which turns on
    /// the spot.
    pub fn lateral_accel_at(&self, t_s: f64) -> f64 {
        match self {
            Course::Planned(_) => 0.0,
            Course::Steered(s) => {
                let state = s.state_at(t_s);
                state.speed_mps * state.turn_rad_s
            }
        }
    }

    /// Makes sure the motion is known up to `t_s` (a steered vehicle
    /// drives on with the commands it has).
    pub fn advance_to(&mut self, t_s: f64) {
        if let Course::Steered(s) = self {
            s.advance_to(t_s);
        }
    }

    /// Gives a steered vehicle a command; a plan takes none and says so
    /// with `false`.
    pub fn command(&mut self, command: Command) -> bool {
        match self {
            Course::Planned(_) => false,
            Course::Steered(s) => {
                s.command(command);
                true
            }
        }
    }

    /// The steered vehicle, if it is one.
    pub fn steered(&self) -> Option<&Steered> {
        match self {
            Course::Planned(_) => None,
            Course::Steered(s) => Some(s),
        }
    }
}
