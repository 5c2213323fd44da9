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

/// A walk: a polyline path at a constant speed.
///
/// At time `t` the walker has gone `start_m + speed_mps · t` along the
/// circuit (the path and, for a loop, the closing leg back to the start;
/// for back-and-forth, the path out and back) and faces the way it goes.
/// Time before 0 walks the circuit backwards from the same point, so the
/// motion is defined for every `t`.
#[derive(Clone, Debug, PartialEq)]
pub struct Walk {
    /// The path's points, at least 2, no point repeating the one before.
    pub path: Vec<[f64; 2]>,
    /// Walking speed, m/s (> 0).
    pub speed_mps: f64,
    /// What happens at the end of the path.
    pub mode: WalkMode,
    /// How far along the circuit the walker is at t = 0, metres.
    pub start_m: f64,
}

impl Walk {
    /// The length of one circuit, metres.
    pub fn circuit_m(&self) -> f64 {
        let path: f64 = self.legs().map(|(a, b)| dist(a, b)).sum();
        match self.mode {
            WalkMode::Loop => path + self.closing_leg().map_or(0.0, |(a, b)| dist(a, b)),
            WalkMode::BackAndForth => 2.0 * path,
        }
    }

    /// Where the walker is at `t_s` and which way it faces (yaw, radians).
    pub fn pose_at(&self, t_s: f64) -> ([f64; 2], f64) {
        let circuit = self.circuit_m();
        if circuit.is_nan() || circuit <= 0.0 || !t_s.is_finite() {
            let p = self.path.first().copied().unwrap_or([0.0, 0.0]);
            return (p, self.first_heading());
        }
        let s = (self.start_m + self.speed_mps * t_s).rem_euclid(circuit);
        match self.mode {
            WalkMode::Loop => {
                let legs = self.legs().chain(self.closing_leg());
                point_along(legs, s)
            }
            WalkMode::BackAndForth => {
                let out = circuit / 2.0;
                if s <= out {
                    point_along(self.legs(), s)
                } else {
                    let back = self.path.windows(2).rev().map(|w| (w[1], w[0]));
                    point_along(back, s - out)
                }
            }
        }
    }

    /// The walker's body frame at `t_s`: on the floor (z = 0) where
    /// [`Walk::pose_at`] puts it, turned about z to its heading. A walking
    /// person's parts move by `body_pose_at(t) · body_pose_at(0)⁻¹`.
    pub fn body_pose_at(&self, t_s: f64) -> Isometry3<f64> {
        let (xy, heading) = self.pose_at(t_s);
        pose_yaw([xy[0], xy[1], 0.0], heading)
    }

    fn legs(&self) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
        self.path.windows(2).map(|w| (w[0], w[1]))
    }

    fn closing_leg(&self) -> Option<([f64; 2], [f64; 2])> {
        let (first, last) = (*self.path.first()?, *self.path.last()?);
        (dist(first, last) > 0.0).then_some((last, first))
    }

    fn first_heading(&self) -> f64 {
        self.legs().next().map_or(0.0, |(a, b)| heading(a, b))
    }
}

/// The point `s` metres along a chain of legs, and the heading of its leg.
fn point_along(legs: impl Iterator<Item = ([f64; 2], [f64; 2])>, mut s: f64) -> ([f64; 2], f64) {
    let mut last = ([0.0, 0.0], 0.0);
    for (a, b) in legs {
        let len = dist(a, b);
        if len <= 0.0 {
            continue;
        }
        last = (b, heading(a, b));
        if s <= len {
            let f = s / len;
            return (
                [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])],
                heading(a, b),
            );
        }
        s -= len;
    }
    last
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
        Walk {
            path: vec![[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]],
            speed_mps: 1.0,
            mode,
            start_m: 0.0,
        }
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
}
