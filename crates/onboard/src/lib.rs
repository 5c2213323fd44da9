//! The hardware path, both ends.
//!
//! On the robot: a [`Session`] reads an LMS 200's scans (any
//! [`scan::ScanSource`]: the `lms200-serial` driver) and poses each by the
//! robot's odometry ([`odom::OdomFeed`]), on the wall clock: a scan's beam
//! at driver time `t` is looked up at `opened_at + t`, and a sample stamped
//! `t_s` says where the robot was at `t_s − latency` (see the `odom`
//! crate). Where the odometry cannot say (it has not come, it has a gap
//! longer than the timeout, it stopped) the scan is not mapped and the
//! session says mapping paused, instead of guessing. A [`JudgedSession`]
//! is the same session as the scenario runner's source: each scan put on
//! the scenario's clock (which the virtual robot's odometry carries), each
//! beam's truth cast through the scenario's world from the true pose, so
//! that the runner judges the live map exactly as it judges a simulated
//! run and writes the same report.
//!
//! On the other end: the [`VirtualRobot`] is a scenario served by the
//! virtual LMS 200 (parked at the path's start until a host starts a
//! stream, then driving), and [`OdometryOut`] publishes its odometry, with
//! the scenario's odometry errors, on the same wall clock.

mod judged;
mod posing;
mod session;
mod virtual_robot;

pub use judged::{JudgedSession, TruthSource};
pub use posing::{Pause, pose_scan, shift_times};
pub use session::{Ending, Limits, Next, Session, SessionSnapshot, SessionStats};
pub use virtual_robot::{OdometryOut, RobotHandle, VirtualRobot, unix_now_s};
