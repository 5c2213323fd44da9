//! People walking a path at a constant speed.

use nalgebra::Isometry3;

use crate::part::pose_yaw;

/// How a walker goes on at the end of its path.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum WalkMode {
    /// From the last point straight back to the first, and round again.
    Loop,
    /// Back along the path to the first point, and out again.
    BackAndForth,
}

impl WalkMode {
    /// The name used in world files: "loop" or "back_and_forth".
    pub fn as_str(self) -> &'static str {
        match self {
            WalkMode::Loop => "loop",
            WalkMode::BackAndForth => "back_and_forth",
        }
    }
}

/// A walk: a polyline path, each leg at its own speed, with pauses at its
/// points.
///
/// The walker goes round its *circuit* (the path and, for a loop, the
/// closing leg back to the start; for back-and-forth, the path out and
/// back), leg after leg, each at its speed, standing `pause_s` at each
/// point it reaches, facing the way it came. At t = 0 it is `start_m` along
/// the circuit; time before 0 walks it backwards, so the motion is defined
/// for every `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Walk {
    /// The path's points, at least 2, no point repeating the one before.
    pub path: Vec<[f64; 2]>,
    /// Walking speed, m/s (> 0), on every leg without its own.
    pub speed_mps: f64,
    /// What happens at the end of the path.
    pub mode: WalkMode,
    /// How far along the circuit the walker is at t = 0, metres.
    pub start_m: f64,
    /// Each leg's speed, m/s, in path order (leg i from point i to i + 1;
    /// for a loop the closing leg last); empty: `speed_mps` on every leg.
    /// Back-and-forth walks each leg back at its own speed.
    pub leg_speeds_mps: Vec<f64>,
    /// How long the walker stands at each path point when it reaches it,
    /// seconds, in path order; empty: it never stops.
    pub pause_s: Vec<f64>,
    /// How its legs swing while it walks; `None`: a rigid body.
    pub gait: Option<Gait>,
}

/// Two legs that swing at walking cadence: each rotates about its hip, in
/// antiphase, by `amplitude_rad · sin(π · s / step_m)` at `s` metres walked,
/// so that a step of `step_m` is one half-swing (and a pause stops them).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Gait {
    /// The person's part indices of the two legs.
    pub legs: [u32; 2],
    /// The hips' height, metres.
    pub hip_m: f64,
    /// The length of one step, metres.
    pub step_m: f64,
    /// The largest swing either way, radians.
    pub amplitude_rad: f64,
}

impl Gait {
    /// The gait of a person `height_m` tall whose legs (parts `legs`) reach
    /// from the floor to the hips at `hip_m`: a step of 0.41 of the height
    /// (the usual adult walking step) and the swing that spans it,
    /// `asin(step / (2 · hip))` (25° for 1.7 m).
    pub fn of_height(height_m: f64, hip_m: f64, legs: [u32; 2]) -> Gait {
        let step_m = 0.41 * height_m;
        Gait {
            legs,
            hip_m,
            step_m,
            amplitude_rad: (step_m / (2.0 * hip_m)).clamp(-1.0, 1.0).asin(),
        }
    }

    /// The swing of leg `k` (0 or 1) after `s_m` metres walked, radians
    /// (positive: the foot ahead).
    pub fn swing_rad(&self, k: usize, s_m: f64) -> f64 {
        let swing = self.amplitude_rad * (std::f64::consts::PI * s_m / self.step_m).sin();
        if k == 0 { swing } else { -swing }
    }
}

/// One piece of a walker's circuit in time: walking a leg, or standing.
#[derive(Copy, Clone, Debug, PartialEq)]
struct Piece {
    /// When it starts, seconds into the circuit.
    t0: f64,
    /// How long it lasts.
    duration_s: f64,
    /// From where, to where (the same point when standing).
    from: [f64; 2],
    to: [f64; 2],
    /// The heading (for a pause, the leg's it ends).
    heading: f64,
    /// Metres walked along the circuit at its start.
    s0: f64,
}

impl Walk {
    /// A walk at one speed, without pauses, rigid.
    pub fn steady(path: Vec<[f64; 2]>, speed_mps: f64, mode: WalkMode, start_m: f64) -> Walk {
        Walk {
            path,
            speed_mps,
            mode,
            start_m,
            leg_speeds_mps: Vec::new(),
            pause_s: Vec::new(),
            gait: None,
        }
    }

    /// The length of one circuit, metres.
    pub fn circuit_m(&self) -> f64 {
        self.circuit_legs().map(|(a, b, _, _)| dist(a, b)).sum()
    }

    /// How long one circuit takes, pauses included, seconds.
    pub fn period_s(&self) -> f64 {
        self.pieces().map(|p| p.duration_s).sum()
    }

    /// Where the walker is at `t_s` and which way it faces (yaw, radians).
    pub fn pose_at(&self, t_s: f64) -> ([f64; 2], f64) {
        let (xy, heading, _) = self.state_at(t_s);
        (xy, heading)
    }

    /// Where the walker is at `t_s`, which way it faces, and how far it has
    /// walked along the circuit (from its start, modulo the circuit).
    fn state_at(&self, t_s: f64) -> ([f64; 2], f64, f64) {
        let period = self.period_s();
        if period.is_nan() || period <= 0.0 || !t_s.is_finite() {
            let p = self.path.first().copied().unwrap_or([0.0, 0.0]);
            return (p, self.first_heading(), 0.0);
        }
        let t = (self.time_at_distance(self.start_m) + t_s).rem_euclid(period);
        let Some(p) = self
            .pieces()
            .find(|p| t <= p.t0 + p.duration_s)
            .or_else(|| self.pieces().last())
        else {
            return (self.path[0], self.first_heading(), 0.0);
        };
        let f = if p.duration_s > 0.0 {
            ((t - p.t0) / p.duration_s).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let xy = [
            p.from[0] + f * (p.to[0] - p.from[0]),
            p.from[1] + f * (p.to[1] - p.from[1]),
        ];
        (xy, p.heading, p.s0 + f * dist(p.from, p.to))
    }

    /// The time into the circuit at which the walker has walked `s_m`
    /// (modulo the circuit), at the start of any pause there.
    fn time_at_distance(&self, s_m: f64) -> f64 {
        let circuit = self.circuit_m();
        if circuit.is_nan() || circuit <= 0.0 {
            return 0.0;
        }
        let s = s_m.rem_euclid(circuit);
        self.pieces()
            .find(|p| {
                let len = dist(p.from, p.to);
                len > 0.0 && s <= p.s0 + len
            })
            .map_or(0.0, |p| {
                let len = dist(p.from, p.to);
                p.t0 + p.duration_s * ((s - p.s0) / len).clamp(0.0, 1.0)
            })
    }

    /// The walker's body frame at `t_s`: on the floor (z = 0) where
    /// [`Walk::pose_at`] puts it, turned about z to its heading. A walking
    /// person's parts move by `body_pose_at(t) · body_pose_at(0)⁻¹`, and a
    /// swinging leg also about its hip ([`Walk::part_motion`]).
    pub fn body_pose_at(&self, t_s: f64) -> Isometry3<f64> {
        let (xy, heading) = self.pose_at(t_s);
        pose_yaw([xy[0], xy[1], 0.0], heading)
    }

    /// How part `part` of the walker has moved from t = 0 to `t_s`, in the
    /// world: the body's motion and, for a leg of its gait, the leg's
    /// swing about its hip since t = 0.
    pub fn part_motion(&self, part: u32, t_s: f64) -> Isometry3<f64> {
        // Each state worked out once: where the walker is, and how far it
        // has walked, now and at t = 0.
        let (now, then) = (self.state_at(t_s), self.state_at(0.0));
        let frame = |(xy, heading, _): ([f64; 2], f64, f64)| pose_yaw([xy[0], xy[1], 0.0], heading);
        let (body, start) = (frame(now), frame(then));
        let leg = self
            .gait
            .and_then(|g| Some((g, g.legs.iter().position(|&l| l == part)?)));
        let Some((gait, k)) = leg else {
            return body * start.inverse();
        };
        let swing = gait.swing_rad(k, now.2) - gait.swing_rad(k, then.2);
        // About the hip's lateral axis in the body frame (y), the foot
        // forward (+x) for a positive swing: a rotation of −swing about y.
        let hip = nalgebra::Translation3::new(0.0, 0.0, gait.hip_m);
        let turn = nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::y_axis(), -swing);
        body * hip * turn * hip.inverse() * start.inverse()
    }

    /// The circuit's legs in order, each with its speed and the index of
    /// the path point it reaches.
    fn circuit_legs(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2], f64, usize)> + '_ {
        let speed = |i: usize| {
            self.leg_speeds_mps
                .get(i)
                .copied()
                .unwrap_or(self.speed_mps)
        };
        let out = self
            .path
            .windows(2)
            .enumerate()
            .map(move |(i, w)| (w[0], w[1], speed(i), i + 1));
        let n = self.path.len().saturating_sub(1);
        let closing = match self.mode {
            WalkMode::Loop => self.closing_leg().map(|(a, b)| (a, b, speed(n), 0)),
            WalkMode::BackAndForth => None,
        };
        let back = match self.mode {
            WalkMode::Loop => None,
            WalkMode::BackAndForth => Some(
                self.path
                    .windows(2)
                    .enumerate()
                    .rev()
                    .map(move |(i, w)| (w[1], w[0], speed(i), i)),
            ),
        };
        out.chain(closing).chain(back.into_iter().flatten())
    }

    /// The circuit in time: each leg walked, then the pause at the point it
    /// reaches (back-and-forth pauses at each point on the way back too).
    fn pieces(&self) -> impl Iterator<Item = Piece> + '_ {
        let mut t = 0.0;
        let mut s = 0.0;
        self.circuit_legs().flat_map(move |(a, b, v, point)| {
            let len = dist(a, b);
            let heading = heading(a, b);
            let walk = Piece {
                t0: t,
                duration_s: len / v,
                from: a,
                to: b,
                heading,
                s0: s,
            };
            t += walk.duration_s;
            s += len;
            let pause_s = self.pause_s.get(point).copied().unwrap_or(0.0);
            let pause = (pause_s > 0.0).then_some(Piece {
                t0: t,
                duration_s: pause_s,
                from: b,
                to: b,
                heading,
                s0: s,
            });
            t += pause.map_or(0.0, |p| p.duration_s);
            std::iter::once(walk).chain(pause)
        })
    }

    fn closing_leg(&self) -> Option<([f64; 2], [f64; 2])> {
        let (first, last) = (*self.path.first()?, *self.path.last()?);
        (dist(first, last) > 0.0).then_some((last, first))
    }

    fn first_heading(&self) -> f64 {
        self.path
            .windows(2)
            .next()
            .map_or(0.0, |w| heading(w[0], w[1]))
    }
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

fn heading(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[1] - a[1]).atan2(b[0] - a[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn walk(mode: WalkMode) -> Walk {
        // An L: 4 m east, then 3 m north; the closing leg is 5 m.
        Walk::steady(vec![[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]], 1.0, mode, 0.0)
    }

    fn close(a: ([f64; 2], f64), b: ([f64; 2], f64)) -> bool {
        (a.0[0] - b.0[0]).abs() < 1e-12
            && (a.0[1] - b.0[1]).abs() < 1e-12
            && (a.1 - b.1).abs() < 1e-12
    }

    #[test]
    fn a_loop_closes_back_to_the_start() {
        let w = walk(WalkMode::Loop);
        assert_eq!(w.circuit_m(), 12.0);
        assert!(close(w.pose_at(2.0), ([2.0, 0.0], 0.0)));
        assert!(close(w.pose_at(5.0), ([4.0, 1.0], FRAC_PI_2)));
        // 2.5 m down the 5 m closing leg from (4, 3) to (0, 0).
        assert!(close(w.pose_at(9.5), ([2.0, 1.5], (-3.0f64).atan2(-4.0))));
        assert!(close(w.pose_at(14.0), ([2.0, 0.0], 0.0)));
    }

    #[test]
    fn back_and_forth_retraces_the_path() {
        let w = walk(WalkMode::BackAndForth);
        assert_eq!(w.circuit_m(), 14.0);
        // Out: 7 m to (4, 3); back: 1 m down from (4, 3), facing south.
        assert!(close(w.pose_at(8.0), ([4.0, 2.0], -FRAC_PI_2)));
        // 3 m + 2 m back: on the first leg heading west.
        assert!(close(w.pose_at(12.0), ([2.0, 0.0], PI)));
    }

    #[test]
    fn time_before_zero_and_start_offsets() {
        let mut w = walk(WalkMode::Loop);
        assert!(close(w.pose_at(-2.0), w.pose_at(10.0)));
        w.start_m = 3.0;
        w.speed_mps = 0.5;
        assert!(close(w.pose_at(4.0), ([4.0, 1.0], FRAC_PI_2)));
    }

    #[test]
    fn pauses_hold_the_walker_at_its_points_facing_the_way_it_came() {
        // 4 s east, 2 s at (4, 0), 3 s north, no pause at (4, 3), 5 s
        // back to the start, 1 s there: 15 s a circuit.
        let mut w = walk(WalkMode::Loop);
        w.pause_s = vec![1.0, 2.0, 0.0];
        assert_eq!(w.period_s(), 15.0);
        assert!(close(w.pose_at(4.5), ([4.0, 0.0], 0.0)));
        assert!(close(w.pose_at(5.9), ([4.0, 0.0], 0.0)));
        assert!(close(w.pose_at(6.5), ([4.0, 0.5], FRAC_PI_2)));
        let closing = (-3.0f64).atan2(-4.0);
        assert!(close(w.pose_at(14.5), ([0.0, 0.0], closing)));
        assert!(close(w.pose_at(16.0), ([1.0, 0.0], 0.0)));
        // Started 4 m along, it begins at (4, 0) as its pause there begins.
        w.start_m = 4.0;
        assert!(close(w.pose_at(1.0), ([4.0, 0.0], 0.0)));
        assert!(close(w.pose_at(3.0), ([4.0, 1.0], FRAC_PI_2)));
    }

    #[test]
    fn each_leg_at_its_own_speed() {
        // 4 m at 2 m/s, 3 m at 1 m/s, the closing 5 m at 0.5 m/s: 15 s.
        let mut w = walk(WalkMode::Loop);
        w.leg_speeds_mps = vec![2.0, 1.0, 0.5];
        assert_eq!(w.period_s(), 15.0);
        assert!(close(w.pose_at(1.0), ([2.0, 0.0], 0.0)));
        assert!(close(w.pose_at(3.0), ([4.0, 1.0], FRAC_PI_2)));
        // Back and forth walks each leg back at its own speed, pausing at
        // the far end and on the way back.
        let mut b = walk(WalkMode::BackAndForth);
        b.leg_speeds_mps = vec![2.0, 1.0];
        b.pause_s = vec![0.0, 0.0, 4.0];
        // Out 2 s + 3 s, 4 s at (4, 3), back 3 s + 2 s: 14 s.
        assert_eq!(b.period_s(), 14.0);
        assert!(close(b.pose_at(7.0), ([4.0, 3.0], FRAC_PI_2)));
        assert!(close(b.pose_at(10.0), ([4.0, 2.0], -FRAC_PI_2)));
        assert!(close(b.pose_at(13.0), ([2.0, 0.0], PI)));
    }

    #[test]
    fn a_swinging_leg_turns_about_its_hip_by_the_gait_s_swing() {
        // A 1.7 m walker: hips at 0.8 m, a step of 0.697 m, a swing of
        // asin(0.697 / 1.6) = 25.8°. Half a step in (0.349 m walked) the
        // first leg is swung fully forward: its foot, below the hip at
        // t = 0, is 0.8 sin 25.8° ahead of the hip and 0.8 (1 − cos 25.8°)
        // up; the second leg is swung as far back.
        let mut w = Walk::steady(vec![[0.0, 0.0], [10.0, 0.0]], 1.0, WalkMode::Loop, 0.0);
        let gait = Gait::of_height(1.7, 0.8, [0, 1]);
        assert!((gait.step_m - 0.697).abs() < 1e-9);
        assert!((gait.amplitude_rad.to_degrees() - 25.82).abs() < 0.01);
        w.gait = Some(gait);
        let t = 0.5 * gait.step_m;
        let foot = nalgebra::Point3::new(0.0, 0.1, 0.0);
        let (s, c) = gait.amplitude_rad.sin_cos();
        let front = w.part_motion(0, t) * foot;
        assert!((front - nalgebra::Point3::new(t + 0.8 * s, 0.1, 0.8 * (1.0 - c))).norm() < 1e-9);
        let back = w.part_motion(1, t) * foot;
        assert!((back - nalgebra::Point3::new(t - 0.8 * s, 0.1, 0.8 * (1.0 - c))).norm() < 1e-9);
        // Any other part rides the body; a whole step on, the legs are
        // together again.
        let torso = nalgebra::Point3::new(0.0, 0.0, 1.2);
        assert!((w.part_motion(2, t) * torso - nalgebra::Point3::new(t, 0.0, 1.2)).norm() < 1e-12);
        let later = w.part_motion(0, gait.step_m) * foot;
        assert!((later - nalgebra::Point3::new(gait.step_m, 0.1, 0.0)).norm() < 1e-9);
    }
}
