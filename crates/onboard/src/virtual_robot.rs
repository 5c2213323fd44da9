//! The virtual robot: a scenario's simulated scanner served as an LMS 200,
//! standing at the path's start until a host starts a stream, then
//! driving the path; and its odometry, published on the wall clock.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use odom::{OdomPublisher, OdomSample};
use scan::{
    ConfigurableSource, MIRROR_TURN_S, Pose2, Scan, ScanSource, StampedPose, Units, Variant,
};
use scenario::ScenarioStream;

/// The wall clock, Unix seconds.
pub fn unix_now_s() -> f64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0.0, |d| d.as_secs_f64())
}

/// How much of the odometry the robot remembers, seconds.
const KEPT_S: f64 = 5.0;
/// Added to a scan's duration for the odometry's lag.
const LAG_MARGIN_S: f64 = 0.005;

/// Where the robot has been, on the scenario's clock, and where that clock
/// stands on the wall clock.
#[derive(Debug, Default)]
struct Journey {
    /// The wall-clock time of the scenario's 0 (`None` while parked).
    started_unix_s: Option<f64>,
    /// The wall-clock time of the device clock's 0, once known.
    device_epoch_unix_s: Option<f64>,
    /// The odometry's pose while parked.
    parked_at: Pose2,
    /// Odometry poses at scan ends, on the scenario's clock.
    poses: VecDeque<StampedPose>,
    /// How far behind the wall clock the samples are sent (see
    /// [`OdometryOut::sample_at`]).
    lag_s: f64,
}

impl Journey {
    /// The odometry sample for wall-clock time `now` (`None` when the
    /// robot's poses do not reach it).
    fn sample_at(&self, now: f64) -> Option<OdomSample> {
        let Some(start) = self.started_unix_s else {
            let now = now - self.lag_s;
            let mut s = OdomSample::new(now, self.parked_at);
            s.scenario_t_s = Some(0.0);
            s.v_mps = Some(0.0);
            s.w_dps = Some(0.0);
            return Some(s);
        };
        let now = now - self.lag_s;
        let t = now - start;
        let after = self.poses.iter().position(|p| p.t_s >= t)?;
        let b = self.poses[after];
        let a = if after == 0 { b } else { self.poses[after - 1] };
        let span = b.t_s - a.t_s;
        let f = if span > 0.0 {
            ((t - a.t_s) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut s = OdomSample::new(now, a.pose.lerp(&b.pose, f));
        s.scenario_t_s = Some(t.max(0.0));
        if span > 0.0 {
            let (dx, dy) = (b.pose.x - a.pose.x, b.pose.y - a.pose.y);
            let (sin, cos) = a.pose.yaw.sin_cos();
            s.v_mps = Some((dx * cos + dy * sin) / span);
            s.w_dps = Some(scan::wrap_angle(b.pose.yaw - a.pose.yaw).to_degrees() / span);
        }
        Some(s)
    }
}

/// The wall-clock time of the scenario's 0 for a first scan fetched at
/// `fetched_unix_s`: one mirror turn before the turn end the mirror fetched
/// it at. The turn ends at a whole multiple of 13.32 ms on the device's
/// clock; when the wall-clock time of that clock's 0 is known, the fetch
/// (which may run a few milliseconds late) is put on the turn end it
/// belongs to.
fn scenario_start_unix_s(fetched_unix_s: f64, device_epoch_unix_s: Option<f64>) -> f64 {
    let turn_end = match device_epoch_unix_s {
        Some(epoch) => {
            let turns = ((fetched_unix_s - epoch) / MIRROR_TURN_S - 0.5)
                .ceil()
                .max(0.0);
            epoch + turns * MIRROR_TURN_S
        }
        None => fetched_unix_s,
    };
    turn_end - MIRROR_TURN_S
}

/// The scenario's scanner for the virtual device: parked at the path's
/// start (serving the scan it sees there) until [`VirtualRobot::go`], then
/// driving, one simulated scan per scan the mirror measures, so that the
/// scenario's clock runs with the device's from then on.
///
/// The scenario's time 0 is put on the wall clock at the first scan the
/// mirror fetches after the start, less one mirror turn: the mirror fetches
/// a scan at the end of its first turn, which measured the scan's first
/// 13.32 ms.
pub struct VirtualRobot {
    stream: ScenarioStream,
    parked_scan: Scan,
    driving: Arc<AtomicBool>,
    journey: Arc<Mutex<Journey>>,
}

impl VirtualRobot {
    /// The robot of a scenario's stream, parked.
    pub fn new(stream: ScenarioStream) -> VirtualRobot {
        let mut robot = VirtualRobot {
            parked_scan: Scan::with_variant(Variant::FOV180_RES05, Units::Mm),
            stream,
            driving: Arc::new(AtomicBool::new(false)),
            journey: Arc::new(Mutex::new(Journey::default())),
        };
        robot.measure_parked();
        robot
    }

    /// Starts driving from the next scan on.
    pub fn go(&self) {
        self.driving.store(true, Ordering::Relaxed);
    }

    /// The handle the device's loop tells its clock and mode through.
    pub fn handle(&self) -> RobotHandle {
        RobotHandle {
            driving: Arc::clone(&self.driving),
            journey: Arc::clone(&self.journey),
        }
    }

    /// The robot's odometry, to publish: see [`OdometryOut`].
    pub fn odometry(&self) -> OdometryOut {
        OdometryOut {
            journey: Arc::clone(&self.journey),
        }
    }

    /// The scan seen from the start, without moving the stream on.
    fn measure_parked(&mut self) {
        let mut probe = self.stream.clone();
        if let Ok(true) = probe.next_scan(&mut self.parked_scan) {
            let mut journey = self.journey.lock().unwrap_or_else(PoisonError::into_inner);
            journey.parked_at = self.parked_scan.motion.start.pose;
        }
    }
}

impl ScanSource for VirtualRobot {
    type Error = std::convert::Infallible;

    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Self::Error> {
        if !self.driving.load(Ordering::Relaxed) {
            scan.clone_from(&self.parked_scan);
            return Ok(true);
        }
        let more = self.stream.next_scan(scan)?;
        let mut journey = self.journey.lock().unwrap_or_else(PoisonError::into_inner);
        let fetched = unix_now_s();
        let epoch = journey.device_epoch_unix_s;
        journey
            .started_unix_s
            .get_or_insert_with(|| scenario_start_unix_s(fetched, epoch));
        if journey.poses.is_empty() {
            journey.poses.push_back(scan.motion.start);
        }
        journey.poses.push_back(scan.motion.end);
        journey.lag_s = scan.variant.scan_duration_s() + LAG_MARGIN_S;
        let keep_from = scan.motion.end.t_s - KEPT_S;
        while journey.poses.len() > 2 && journey.poses[1].t_s < keep_from {
            journey.poses.pop_front();
        }
        Ok(more)
    }

    fn format(&self) -> (Variant, Units) {
        self.stream.format()
    }
}

impl ConfigurableSource for VirtualRobot {
    fn set_format(&mut self, variant: Variant, units: Units) -> bool {
        self.stream.set_format(variant, units);
        self.measure_parked();
        true
    }
}

/// What the virtual device's loop tells the robot.
#[derive(Clone)]
pub struct RobotHandle {
    driving: Arc<AtomicBool>,
    journey: Arc<Mutex<Journey>>,
}

impl RobotHandle {
    /// The device's clock reads `device_clock_s` now; `streaming` says
    /// whether a host has started a stream (the robot then drives).
    pub fn device_state(&self, device_clock_s: f64, streaming: bool) {
        let epoch = unix_now_s() - device_clock_s;
        let mut journey = self.journey.lock().unwrap_or_else(PoisonError::into_inner);
        // The least of the readings: each is late by however long it took
        // to read the wall clock after the device's.
        journey.device_epoch_unix_s =
            Some(journey.device_epoch_unix_s.map_or(epoch, |e| e.min(epoch)));
        if streaming {
            self.driving.store(true, Ordering::Relaxed);
        }
    }
}

/// The virtual robot's odometry, for a publisher thread.
#[derive(Clone)]
pub struct OdometryOut {
    journey: Arc<Mutex<Journey>>,
}

impl OdometryOut {
    /// The sample to send at the wall-clock time `now_unix_s`, if the
    /// robot's poses reach it. The simulator measures the robot's odometry
    /// once a scan, at the scan's end, and a scan is fetched at the end of
    /// its first mirror turn: so the poses reach at most a few milliseconds
    /// past the wall clock. The samples are therefore sent one scan
    /// duration and 5 ms after the moment they describe (about 32 ms at
    /// 0.5°), stamped with that moment, as a real robot's odometry arrives
    /// a little late; the mapper waits for them.
    pub fn sample_at(&self, now_unix_s: f64) -> Option<OdomSample> {
        self.journey
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .sample_at(now_unix_s)
    }

    /// Publishes a sample every `period` until `stop` is set, on a thread
    /// of its own; each sample is stamped with the wall clock when sent.
    pub fn publish(
        self,
        mut publisher: OdomPublisher,
        period: Duration,
        stop: Arc<AtomicBool>,
    ) -> std::thread::JoinHandle<OdomPublisher> {
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                if let Some(sample) = self.sample_at(unix_now_s()) {
                    publisher.publish(&sample);
                }
                std::thread::sleep(period);
            }
            publisher
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scenario_starts_a_turn_before_the_fetching_turn_ends() {
        // The device clock's 0 at wall time 100 s; the mirror fetched at
        // its 10th turn end (133.2 ms) but the loop ran 4 ms late.
        let start = scenario_start_unix_s(100.0 + 0.1332 + 0.004, Some(100.0));
        assert!((start - (100.0 + 0.1332 - MIRROR_TURN_S)).abs() < 1e-9);
        // Without the device's clock, the fetch time itself.
        assert!((scenario_start_unix_s(5.0, None) - (5.0 - MIRROR_TURN_S)).abs() < 1e-12);
    }
}
