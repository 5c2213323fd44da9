//! The odometry received so far, in time order, and the pose at any time
//! within it.

use std::collections::VecDeque;

use scan::Pose2;

use crate::sample::OdomSample;

/// How the track takes samples and answers for times.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TrackOptions {
    /// Two samples further apart than this do not interpolate: the time
    /// between them is a gap, and mapping pauses there instead of guessing
    /// (`--odom-timeout-s`, default 0.5 s).
    pub timeout_s: f64,
    /// How old a pose already is when it is stamped: a sample stamped `t_s`
    /// says where the robot was at `t_s − latency_s` (`--odom-latency-s`,
    /// default 0: the feed stamps the moment it measured).
    pub latency_s: f64,
    /// How much history to keep behind the newest sample, seconds.
    pub horizon_s: f64,
}

impl Default for TrackOptions {
    fn default() -> TrackOptions {
        TrackOptions {
            timeout_s: 0.5,
            latency_s: 0.0,
            horizon_s: 10.0,
        }
    }
}

/// Why a sample was not taken.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Rejected {
    /// Stamped before the newest sample taken.
    OutOfOrder,
    /// Stamped at the same time as the newest sample taken.
    Duplicate,
}

/// What the track knows of the pose at a time.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Coverage {
    /// The pose, interpolated between the samples around the time (or the
    /// sample at it).
    Pose(Pose2),
    /// Nothing yet: the time is after the newest sample (`None`: no sample
    /// at all).
    Ahead {
        /// The newest sample's pose time.
        newest_s: Option<f64>,
    },
    /// The samples around the time are further apart than the timeout.
    Gap {
        /// The pose time of the sample before.
        from_s: f64,
        /// The pose time of the sample after.
        to_s: f64,
    },
    /// The time is before the oldest sample kept.
    Before {
        /// The oldest sample's pose time.
        oldest_s: f64,
    },
}

/// Odometry samples in time order, stamped with the time of their pose
/// (the stamp less the latency), with the history of the last
/// [`TrackOptions::horizon_s`].
///
/// ```
/// use odom::{Coverage, OdomSample, OdomTrack, TrackOptions};
/// use scan::Pose2;
///
/// let mut track = OdomTrack::new(TrackOptions::default());
/// track.push(OdomSample::new(10.0, Pose2::new(0.0, 0.0, 0.0))).unwrap();
/// track.push(OdomSample::new(10.2, Pose2::new(0.1, 0.0, 0.0))).unwrap();
/// // Half-way between the two samples, half-way between the poses.
/// let Coverage::Pose(p) = track.pose_at(10.1) else { panic!() };
/// assert!((p.x - 0.05).abs() < 1e-12);
/// // After the newest sample the track does not guess.
/// assert!(matches!(track.pose_at(10.3), Coverage::Ahead { .. }));
/// ```
#[derive(Clone, Debug)]
pub struct OdomTrack {
    options: TrackOptions,
    samples: VecDeque<OdomSample>,
}

impl OdomTrack {
    /// An empty track.
    pub fn new(options: TrackOptions) -> OdomTrack {
        OdomTrack {
            options,
            samples: VecDeque::new(),
        }
    }

    /// The options.
    pub fn options(&self) -> &TrackOptions {
        &self.options
    }

    /// Takes a sample (as stamped on the wire), unless it is older than or
    /// as old as the newest one taken.
    pub fn push(&mut self, mut sample: OdomSample) -> Result<(), Rejected> {
        sample.t_s -= self.options.latency_s;
        if let Some(last) = self.samples.back() {
            if sample.t_s == last.t_s {
                return Err(Rejected::Duplicate);
            }
            if sample.t_s < last.t_s {
                return Err(Rejected::OutOfOrder);
            }
        }
        self.samples.push_back(sample);
        let keep_from = sample.t_s - self.options.horizon_s;
        while self.samples.len() > 2 && self.samples[1].t_s <= keep_from {
            self.samples.pop_front();
        }
        Ok(())
    }

    /// The newest sample's pose time.
    pub fn newest_s(&self) -> Option<f64> {
        self.samples.back().map(|s| s.t_s)
    }

    /// The newest sample (its `t_s` the pose time).
    pub fn newest(&self) -> Option<&OdomSample> {
        self.samples.back()
    }

    /// The pose at `t_s` (a pose time, on the wall clock).
    pub fn pose_at(&self, t_s: f64) -> Coverage {
        match self.bracket(t_s) {
            Ok((a, b, f)) => Coverage::Pose(a.pose.lerp(&b.pose, f)),
            Err(coverage) => coverage,
        }
    }

    /// The scenario's clock at `t_s`, interpolated from the samples'
    /// `scenario_t_s`; `None` where the samples around it have none or the
    /// time is not covered.
    pub fn scenario_time_at(&self, t_s: f64) -> Option<f64> {
        let (a, b, f) = self.bracket(t_s).ok()?;
        let (ta, tb) = (a.scenario_t_s?, b.scenario_t_s?);
        Some(ta + (tb - ta) * f)
    }

    /// The samples around `t_s` and how far between them it is (0..1), or
    /// what covers the time instead.
    fn bracket(&self, t_s: f64) -> Result<(&OdomSample, &OdomSample, f64), Coverage> {
        let (Some(first), Some(last)) = (self.samples.front(), self.samples.back()) else {
            return Err(Coverage::Ahead { newest_s: None });
        };
        if t_s > last.t_s || t_s.is_nan() {
            return Err(Coverage::Ahead {
                newest_s: Some(last.t_s),
            });
        }
        if t_s < first.t_s {
            return Err(Coverage::Before {
                oldest_s: first.t_s,
            });
        }
        let after = self.samples.partition_point(|s| s.t_s < t_s);
        let b = &self.samples[after];
        let a = if after == 0 {
            b
        } else {
            &self.samples[after - 1]
        };
        let span = b.t_s - a.t_s;
        if span > self.options.timeout_s {
            return Err(Coverage::Gap {
                from_s: a.t_s,
                to_s: b.t_s,
            });
        }
        let f = if span > 0.0 {
            (t_s - a.t_s) / span
        } else {
            0.0
        };
        Ok((a, b, f.clamp(0.0, 1.0)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn track(samples: &[(f64, f64)]) -> OdomTrack {
        let mut t = OdomTrack::new(TrackOptions::default());
        for &(time, x) in samples {
            t.push(OdomSample::new(time, Pose2::new(x, 0.0, 0.0)))
                .unwrap();
        }
        t
    }

    #[test]
    fn interpolates_between_and_at_samples() {
        let t = track(&[(1.0, 0.0), (1.1, 1.0), (1.3, 2.0)]);
        let x = |time| match t.pose_at(time) {
            Coverage::Pose(p) => p.x,
            other => panic!("{time}: {other:?}"),
        };
        assert_eq!(x(1.0), 0.0);
        assert_eq!(x(1.1), 1.0);
        assert!((x(1.2) - 1.5).abs() < 1e-12);
        assert_eq!(x(1.3), 2.0);
        assert_eq!(t.pose_at(0.9), Coverage::Before { oldest_s: 1.0 });
        assert_eq!(
            t.pose_at(1.31),
            Coverage::Ahead {
                newest_s: Some(1.3)
            }
        );
    }

    #[test]
    fn turns_the_short_way_round() {
        let mut t = OdomTrack::new(TrackOptions::default());
        t.push(OdomSample::new(
            0.0,
            Pose2::new(0.0, 0.0, 179f64.to_radians()),
        ))
        .unwrap();
        t.push(OdomSample::new(
            0.1,
            Pose2::new(0.0, 0.0, -179f64.to_radians()),
        ))
        .unwrap();
        let Coverage::Pose(p) = t.pose_at(0.05) else {
            panic!()
        };
        assert!((p.yaw.abs() - std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn a_long_silence_is_a_gap_not_a_guess() {
        let t = track(&[(1.0, 0.0), (1.2, 0.1), (2.0, 0.5)]);
        assert_eq!(
            t.pose_at(1.5),
            Coverage::Gap {
                from_s: 1.2,
                to_s: 2.0
            }
        );
        assert!(matches!(t.pose_at(1.1), Coverage::Pose(_)));
    }

    #[test]
    fn rejects_late_and_repeated_samples() {
        let mut t = track(&[(1.0, 0.0), (2.0, 1.0)]);
        let s = |time| OdomSample::new(time, Pose2::default());
        assert_eq!(t.push(s(2.0)), Err(Rejected::Duplicate));
        assert_eq!(t.push(s(1.5)), Err(Rejected::OutOfOrder));
        assert_eq!(t.newest_s(), Some(2.0));
    }

    #[test]
    fn latency_moves_the_pose_time_back() {
        let mut t = OdomTrack::new(TrackOptions {
            latency_s: 0.25,
            ..TrackOptions::default()
        });
        t.push(OdomSample::new(10.25, Pose2::new(1.0, 0.0, 0.0)))
            .unwrap();
        t.push(OdomSample::new(10.45, Pose2::new(2.0, 0.0, 0.0)))
            .unwrap();
        // The robot was at x = 1 at 10.0 and at 2 at 10.2.
        let Coverage::Pose(p) = t.pose_at(10.1) else {
            panic!()
        };
        assert!((p.x - 1.5).abs() < 1e-9);
    }

    #[test]
    fn keeps_only_the_horizon() {
        let mut t = OdomTrack::new(TrackOptions {
            horizon_s: 1.0,
            ..TrackOptions::default()
        });
        for i in 0..100 {
            t.push(OdomSample::new(f64::from(i) * 0.1, Pose2::default()))
                .unwrap();
        }
        let Coverage::Before { oldest_s } = t.pose_at(0.0) else {
            panic!()
        };
        assert!((8.8..8.95).contains(&oldest_s), "{oldest_s}");
    }

    #[test]
    fn scenario_clock_interpolates() {
        let mut t = OdomTrack::new(TrackOptions::default());
        let mut s = OdomSample::new(100.0, Pose2::default());
        s.scenario_t_s = Some(0.0);
        t.push(s).unwrap();
        s.t_s = 100.2;
        s.scenario_t_s = Some(0.2);
        t.push(s).unwrap();
        assert!((t.scenario_time_at(100.05).unwrap() - 0.05).abs() < 1e-9);
        assert_eq!(t.scenario_time_at(100.3), None);
    }
}
