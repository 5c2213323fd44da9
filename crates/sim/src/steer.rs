//! A vehicle steered as it goes: a differential drive that follows speed
//! and turn-rate commands within its limits, each command taking effect a
//! reaction time after it is given. A closed-loop controller steers it
//! from the map; the simulator asks it where the vehicle was at each beam.

use std::collections::VecDeque;

use scan::{Pose2, wrap_angle};

/// What a differential drive can do.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Limits {
    /// Its top speed, m/s.
    pub top_speed_mps: f64,
    /// How fast it speeds up, m/s² (infinite: at once).
    pub accel_mps2: f64,
    /// How fast it brakes, m/s² (infinite: at once).
    pub braking_mps2: f64,
    /// Its fastest turn, rad/s.
    pub turn_rate_rad_s: f64,
    /// How fast its turn rate changes, rad/s².
    pub turn_accel_rad_s2: f64,
    /// How long after a command the wheels follow it, seconds.
    pub reaction_s: f64,
}

/// What a controller asks of the wheels: a speed along the heading (never
/// backwards) and a turn rate (counter-clockwise positive).
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Command {
    /// Speed, m/s.
    pub speed_mps: f64,
    /// Turn rate, rad/s.
    pub turn_rad_s: f64,
}

/// The vehicle at one instant.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct State {
    /// Seconds since the start.
    pub t_s: f64,
    /// Where it is.
    pub pose: Pose2,
    /// Its speed along its heading, m/s.
    pub speed_mps: f64,
    /// Its turn rate, rad/s.
    pub turn_rad_s: f64,
    /// Its acceleration along its heading over the last tick, m/s².
    pub accel_mps2: f64,
}

/// How long one integration step lasts, seconds: 2 ms, so that a pose
/// between steps (interpolated) is within a millimetre at 1 m/s.
pub const TICK_S: f64 = 0.002;

/// How far back the vehicle's states are kept, seconds: a scan (26.6 ms
/// at most) and its beams' times, with room to spare.
const HISTORY_S: f64 = 1.0;

/// A vehicle steered by commands: its states tick by tick, the commands
/// given and not yet followed, and the command it follows now.
#[derive(Clone, Debug, PartialEq)]
pub struct Steered {
    limits: Limits,
    history: VecDeque<State>,
    pending: VecDeque<(f64, Command)>,
    following: Command,
}

impl Steered {
    /// A vehicle standing at `start`.
    pub fn new(start: Pose2, limits: Limits) -> Steered {
        Steered {
            limits,
            history: VecDeque::from([State {
                t_s: 0.0,
                pose: start,
                speed_mps: 0.0,
                turn_rad_s: 0.0,
                accel_mps2: 0.0,
            }]),
            pending: VecDeque::new(),
            following: Command::default(),
        }
    }

    /// Its limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The newest state.
    pub fn now(&self) -> State {
        *self.history.back().expect("the history is never empty")
    }

    /// Gives a command at the newest state's time: the wheels follow it
    /// once the reaction time has passed. A speed below zero is taken as
    /// zero and above the top speed as the top speed; a turn rate beyond
    /// the fastest as the fastest; a non-finite value as zero.
    pub fn command(&mut self, command: Command) {
        let finite = |x: f64| if x.is_finite() { x } else { 0.0 };
        let limited = Command {
            speed_mps: finite(command.speed_mps).clamp(0.0, self.limits.top_speed_mps),
            turn_rad_s: finite(command.turn_rad_s)
                .clamp(-self.limits.turn_rate_rad_s, self.limits.turn_rate_rad_s),
        };
        let at = self.now().t_s + self.limits.reaction_s;
        self.pending.push_back((at, limited));
    }

    /// Drives on, tick by tick, until the newest state is at `t_s` or later.
    pub fn advance_to(&mut self, t_s: f64) {
        if !t_s.is_finite() {
            return;
        }
        while self.now().t_s < t_s - 1e-12 {
            self.tick();
        }
        let oldest_needed = self.now().t_s - HISTORY_S;
        while self.history.len() > 2 && self.history[1].t_s < oldest_needed {
            self.history.pop_front();
        }
    }

    /// Where the vehicle would be at `t_s` if given no further command:
    /// a copy driven on, the commands already given followed.
    pub fn predict(&self, t_s: f64) -> State {
        let mut ahead = self.clone();
        ahead.advance_to(t_s);
        ahead.state_at(t_s)
    }

    fn tick(&mut self) {
        let now = self.now();
        let t = now.t_s + TICK_S;
        while self
            .pending
            .front()
            .is_some_and(|(at, _)| *at <= now.t_s + 1e-9)
        {
            self.following = self.pending.pop_front().map(|(_, c)| c).unwrap_or_default();
        }
        let l = &self.limits;
        let target = self.following;
        let change = target.speed_mps - now.speed_mps;
        let rate = if change >= 0.0 {
            l.accel_mps2
        } else {
            l.braking_mps2
        };
        let speed = now.speed_mps + change.clamp(-rate * TICK_S, rate * TICK_S);
        let turn_step = l.turn_accel_rad_s2 * TICK_S;
        let turn =
            now.turn_rad_s + (target.turn_rad_s - now.turn_rad_s).clamp(-turn_step, turn_step);
        // The mean speed and turn over the tick, along an arc's chord.
        let (v, w) = (0.5 * (now.speed_mps + speed), 0.5 * (now.turn_rad_s + turn));
        let heading = now.pose.yaw + 0.5 * w * TICK_S;
        self.history.push_back(State {
            t_s: t,
            pose: Pose2::new(
                now.pose.x + v * TICK_S * heading.cos(),
                now.pose.y + v * TICK_S * heading.sin(),
                wrap_angle(now.pose.yaw + w * TICK_S),
            ),
            speed_mps: speed,
            turn_rad_s: turn,
            accel_mps2: (speed - now.speed_mps) / TICK_S,
        });
    }

    /// The state at `t_s`, interpolated between ticks; held at the oldest
    /// state kept before it and at the newest after it.
    pub fn state_at(&self, t_s: f64) -> State {
        let newest = self.now();
        if t_s.is_nan() || t_s >= newest.t_s {
            return newest;
        }
        let i = self.history.partition_point(|s| s.t_s <= t_s);
        if i == 0 {
            return self.history[0];
        }
        let (a, b) = (self.history[i - 1], self.history[i]);
        let f = (t_s - a.t_s) / (b.t_s - a.t_s);
        State {
            t_s,
            pose: Pose2::new(
                a.pose.x + (b.pose.x - a.pose.x) * f,
                a.pose.y + (b.pose.y - a.pose.y) * f,
                wrap_angle(a.pose.yaw + wrap_angle(b.pose.yaw - a.pose.yaw) * f),
            ),
            speed_mps: a.speed_mps + (b.speed_mps - a.speed_mps) * f,
            turn_rad_s: a.turn_rad_s + (b.turn_rad_s - a.turn_rad_s) * f,
            accel_mps2: b.accel_mps2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> Limits {
        Limits {
            top_speed_mps: 1.0,
            accel_mps2: 0.5,
            braking_mps2: 0.5,
            turn_rate_rad_s: 1.0,
            turn_accel_rad_s2: 1000.0,
            reaction_s: 0.0,
        }
    }

    #[test]
    fn from_standing_it_speeds_up_at_its_acceleration() {
        let mut v = Steered::new(Pose2::default(), limits());
        v.command(Command {
            speed_mps: 0.5,
            turn_rad_s: 0.0,
        });
        v.advance_to(0.6);
        assert!((v.state_at(0.5).speed_mps - 0.25).abs() < 1e-9);
        assert!((v.state_at(0.5).accel_mps2 - 0.5).abs() < 1e-9);
        v.advance_to(3.0);
        // 1 s to reach 0.5 m/s covering 0.25 m, then 2 s at 0.5 m/s.
        let s = v.state_at(3.0);
        assert!((s.pose.x - 1.25).abs() < 1e-3, "{s:?}");
        // A second of states is kept: earlier times read the oldest.
        assert_eq!(v.state_at(0.5), v.state_at(1.99));
    }

    #[test]
    fn a_command_waits_for_the_reaction_time() {
        let mut v = Steered::new(
            Pose2::default(),
            Limits {
                reaction_s: 0.5,
                ..limits()
            },
        );
        v.command(Command {
            speed_mps: 1.0,
            turn_rad_s: 0.0,
        });
        v.advance_to(0.49);
        assert_eq!(v.now().pose.x, 0.0);
        v.advance_to(2.0);
        // Moving from 0.5 s: 1.5 s at 0.5 m/s² reaches 0.75 m/s, 0.5625 m.
        assert!((v.state_at(2.0).pose.x - 0.5625).abs() < 1e-3);
    }

    #[test]
    fn turning_at_speed_drives_a_circle() {
        let mut v = Steered::new(
            Pose2::default(),
            Limits {
                accel_mps2: f64::INFINITY,
                ..limits()
            },
        );
        v.command(Command {
            speed_mps: 0.5,
            turn_rad_s: 0.5,
        });
        // Radius 1 m: after π seconds a quarter turn, at (1, 1).
        let t = std::f64::consts::PI;
        v.advance_to(t);
        let p = v.state_at(t).pose;
        assert!(
            (p.x - 1.0).abs() < 2e-3 && (p.y - 1.0).abs() < 2e-3,
            "{p:?}"
        );
        assert!((p.yaw - std::f64::consts::FRAC_PI_2).abs() < 2e-3);
    }

    #[test]
    fn commands_beyond_the_limits_are_limited() {
        let mut v = Steered::new(Pose2::default(), limits());
        v.command(Command {
            speed_mps: -3.0,
            turn_rad_s: f64::NAN,
        });
        v.advance_to(1.0);
        assert_eq!(v.now().pose, Pose2::default());
        v.command(Command {
            speed_mps: 9.0,
            turn_rad_s: 9.0,
        });
        v.advance_to(10.0);
        assert!((v.now().speed_mps - 1.0).abs() < 1e-9);
        assert!((v.now().turn_rad_s - 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_prediction_leaves_the_vehicle_where_it_was() {
        let mut v = Steered::new(Pose2::default(), limits());
        v.command(Command {
            speed_mps: 1.0,
            turn_rad_s: 0.0,
        });
        let ahead = v.predict(2.0);
        assert!((ahead.pose.x - 1.0).abs() < 1e-3);
        assert_eq!(v.now().t_s, 0.0);
    }
}
