//! A live session judged against a scenario's ground truth: the virtual
//! robot drives the scenario's path, so the world knows what each beam
//! truly hit and where the robot truly was.

use scan::{Pose2, Scan, ScanSource};
use scenario::{JudgedSource, RunError, Scenario};
use sim::{Drive, Lms200Sim, SceneWorld};
use world::World;

use crate::posing::shift_times;
use crate::session::{Ending, Next, Session};

/// Whose clock and pose the judge takes as the truth.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TruthSource {
    /// The scenario's: the odometry carries `scenario_t_s` (the virtual
    /// robot of `lms200 serve` sends it), and the true pose is the
    /// scenario's path at that time.
    Scenario,
    /// The odometry's own: a robot that sends no scenario clock is taken
    /// to be where its odometry says, its first mapped scan at the
    /// scenario's time 0.
    Odometry,
}

/// A [`Session`] as the runner's [`JudgedSource`]: scans on the scenario's
/// clock, each beam's truth cast through the scenario's world from the
/// true pose (the scenario's own seed, so glass answers as it did for the
/// device), ending at the scenario's end.
///
/// A device error or the odometry's end ends the stream (the runner then
/// writes the report of what was seen); [`JudgedSession::ending`] says
/// why. Paused scans are skipped.
pub struct JudgedSession<S> {
    session: Session<S>,
    world: SceneWorld,
    truth: Lms200Sim,
    drive: Drive,
    end_s: f64,
    scratch: Scan,
    truth_source: Option<TruthSource>,
    /// Driver clock + offset = the scenario's clock (odometry truth).
    odometry_offset_s: Option<f64>,
    last_motion: scan::Motion,
    say: Box<dyn FnMut(&str) + Send>,
}

impl<S: ScanSource> JudgedSession<S>
where
    S::Error: std::fmt::Display,
{
    /// Judges `session` against `scenario`; `say` hears when mapping pauses.
    pub fn new(
        session: Session<S>,
        scenario: &Scenario,
        say: Box<dyn FnMut(&str) + Send>,
    ) -> Result<JudgedSession<S>, RunError> {
        let world = SceneWorld::new(scenario::load_world(scenario)?);
        let drive = scenario::drive(scenario)?;
        Ok(JudgedSession {
            session,
            world,
            truth: Lms200Sim::new(scenario::laser_config(scenario)),
            end_s: scenario::run_end_s(scenario, &drive),
            drive,
            scratch: Scan::with_variant(scenario.variant, scenario.units),
            truth_source: None,
            odometry_offset_s: None,
            last_motion: scan::Motion::default(),
            say,
        })
    }

    /// The session underneath.
    pub fn session(&self) -> &Session<S> {
        &self.session
    }

    /// Whose truth the judge took (`None` before the first scan).
    pub fn truth_source(&self) -> Option<TruthSource> {
        self.truth_source
    }

    /// Why the stream ended early, if it did.
    pub fn ending(&self) -> Option<Ending> {
        self.session.snapshot().ending
    }

    /// Puts a posed scan on the scenario's clock; `false` when the
    /// odometry has not said what the scenario's time is.
    fn put_on_scenario_clock(&mut self, scan: &mut Scan) -> bool {
        let Some(last) = scan.beams.last() else {
            return false;
        };
        let t_mid = (scan.t_s + last.t_s) / 2.0;
        let wall = self.session.epoch_unix_s() + t_mid;
        let scenario_t = self.session.track().scenario_time_at(wall);
        let source = *self.truth_source.get_or_insert(if scenario_t.is_some() {
            TruthSource::Scenario
        } else {
            TruthSource::Odometry
        });
        let offset = match source {
            TruthSource::Scenario => match scenario_t {
                Some(t) => t - t_mid,
                None => return false,
            },
            TruthSource::Odometry => *self.odometry_offset_s.get_or_insert(-scan.t_s),
        };
        shift_times(scan, offset);
        true
    }

    /// Casts each beam through the world from the true pose and keeps what
    /// it hit as the beam's truth.
    fn cast_truth(&mut self, scan: &mut Scan) {
        let duration = scan.variant.scan_duration_s();
        let index = (scan.t_s / duration).round().max(0.0) as u64;
        let drive = &self.drive;
        let motion = scan.motion;
        let source = self.truth_source;
        let pose_at = |t: f64| match source {
            Some(TruthSource::Odometry) => motion.pose_at(t),
            _ => drive.pose_at(t),
        };
        self.truth.measure(
            &mut self.world,
            index,
            scan.t_s,
            &pose_at,
            &mut self.scratch,
        );
        scan.truth.clear();
        scan.truth
            .extend(self.scratch.truth.iter().take(scan.beams.len()));
    }
}

impl<S: ScanSource> JudgedSource for JudgedSession<S>
where
    S::Error: std::fmt::Display,
{
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, RunError> {
        loop {
            match self.session.next(scan) {
                Next::Scan => {
                    if !self.put_on_scenario_clock(scan) {
                        continue;
                    }
                    self.cast_truth(scan);
                    self.last_motion = scan.motion;
                    return Ok(true);
                }
                Next::Paused(_, Some(message)) => (self.say)(&message),
                Next::Paused(_, None) => {}
                Next::Ended(_) => return Ok(false),
            }
        }
    }

    fn world(&self) -> &World {
        self.world.world()
    }

    fn true_pose_at(&self, t_s: f64) -> Pose2 {
        match self.truth_source {
            Some(TruthSource::Odometry) => self.last_motion.pose_at(t_s),
            _ => self.drive.pose_at(t_s),
        }
    }

    fn end_s(&self) -> f64 {
        self.end_s
    }

    fn into_world(self) -> World {
        self.world.into_world()
    }
}
