//! The robot's path as the closed loop follows it and the judge measures
//! along it: a polyline named by arc length, its legs, how far along it a
//! point lies, and what lies ahead.

/// A polyline of waypoints, each point named by its arc length `s` (metres
/// from the first waypoint along the legs).
#[derive(Clone, Debug, PartialEq)]
pub struct PathTrack {
    points: Vec<[f64; 2]>,
    /// The arc length at each point.
    at: Vec<f64>,
}

/// One leg of a path: from `a` to `b`, starting at arc length `start_m`.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Leg {
    pub(crate) a: [f64; 2],
    pub(crate) b: [f64; 2],
    pub(crate) start_m: f64,
    pub(crate) length_m: f64,
}

impl Leg {
    /// Its heading, radians.
    pub(crate) fn heading(&self) -> f64 {
        (self.b[1] - self.a[1]).atan2(self.b[0] - self.a[0])
    }

    /// The arc length at its end.
    pub(crate) fn end_m(&self) -> f64 {
        self.start_m + self.length_m
    }

    /// The point at arc length `s_m` (within the leg).
    pub(crate) fn point_at(&self, s_m: f64) -> [f64; 2] {
        let t = ((s_m - self.start_m) / self.length_m).clamp(0.0, 1.0);
        [
            self.a[0] + t * (self.b[0] - self.a[0]),
            self.a[1] + t * (self.b[1] - self.a[1]),
        ]
    }

    /// The arc length of the point of the leg nearest `p`, no earlier than
    /// `from_m`, and its distance from `p`.
    pub(crate) fn nearest_to(&self, p: [f64; 2], from_m: f64) -> (f64, f64) {
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        let along = ((p[0] - self.a[0]) * dx + (p[1] - self.a[1]) * dy) / self.length_m;
        let s_m = (self.start_m + along).clamp(from_m.max(self.start_m), self.end_m());
        (s_m, distance(p, self.point_at(s_m)))
    }
}

impl Default for PathTrack {
    /// No path: a single point at the origin, with no leg.
    fn default() -> PathTrack {
        PathTrack::new(&[])
    }
}

impl PathTrack {
    /// The path through `waypoints`: waypoints that are not finite, and
    /// repeats of the one before, are left out (and every one after a leg
    /// too long to measure); a single waypoint is a path of length 0, and
    /// none at all a single point at the origin.
    pub fn new(waypoints: &[[f64; 2]]) -> PathTrack {
        let mut points: Vec<[f64; 2]> = Vec::new();
        let mut at: Vec<f64> = Vec::new();
        for &p in waypoints
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            let arc_m = match (points.last(), at.last()) {
                (Some(&q), _) if distance(p, q) < 1e-9 => continue,
                (Some(&q), Some(&s)) => s + distance(p, q),
                _ => 0.0,
            };
            if !arc_m.is_finite() {
                break;
            }
            points.push(p);
            at.push(arc_m);
        }
        if points.is_empty() {
            points.push([0.0, 0.0]);
            at.push(0.0);
        }
        PathTrack { points, at }
    }

    /// Its legs, in order.
    pub(crate) fn legs(&self) -> impl Iterator<Item = Leg> + '_ {
        self.points
            .windows(2)
            .zip(&self.at)
            .map(|(w, &start_m)| Leg {
                a: w[0],
                b: w[1],
                start_m,
                length_m: distance(w[0], w[1]),
            })
    }

    /// The path's length, metres.
    pub fn length_m(&self) -> f64 {
        self.at.last().copied().unwrap_or(0.0)
    }

    /// The last waypoint.
    pub fn goal(&self) -> [f64; 2] {
        self.points[self.points.len() - 1]
    }

    /// The point `s` metres along (clamped to the path).
    pub fn point_at(&self, s: f64) -> [f64; 2] {
        let (i, f) = self.leg_at(s);
        let (a, b) = (
            self.points[i],
            self.points[(i + 1).min(self.points.len() - 1)],
        );
        [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f]
    }

    /// The heading of the leg `s` metres along, radians (0 on a path of
    /// one point).
    pub fn heading_at(&self, s: f64) -> f64 {
        let (i, _) = self.leg_at(s);
        let (a, b) = (
            self.points[i],
            self.points[(i + 1).min(self.points.len() - 1)],
        );
        (b[1] - a[1]).atan2(b[0] - a[0])
    }

    /// The leg under `s` and how far along it (0..1).
    fn leg_at(&self, s: f64) -> (usize, f64) {
        let legs = self.points.len().saturating_sub(1);
        if legs == 0 {
            return (0, 0.0);
        }
        let s = s.clamp(0.0, self.length_m());
        let i = (self.at.partition_point(|&a| a <= s).max(1) - 1).min(legs - 1);
        let span = self.at[i + 1] - self.at[i];
        (i, ((s - self.at[i]) / span).clamp(0.0, 1.0))
    }

    /// The arc length of the point of the path nearest `p` among those
    /// between `from_s` and `to_s`, and its distance from `p`.
    pub fn nearest(&self, p: [f64; 2], from_s: f64, to_s: f64) -> (f64, f64) {
        let start = (
            from_s.clamp(0.0, self.length_m()),
            distance(p, self.points[0]),
        );
        let mut best = if self.points.len() == 1 {
            start
        } else {
            (start.0, f64::INFINITY)
        };
        for leg in self.legs() {
            if leg.end_m() < from_s || leg.start_m > to_s {
                continue;
            }
            let (s, _) = leg.nearest_to(p, from_s);
            let s = s.min(to_s);
            let d = distance(p, leg.point_at(s));
            if d < best.1 {
                best = (s, d);
            }
        }
        best
    }

    /// The first corner after `s` where the path turns by more than
    /// `min_turn_rad`: its arc length and the turn (left positive).
    pub fn corner_after(&self, s: f64, min_turn_rad: f64) -> Option<(f64, f64)> {
        (1..self.points.len().saturating_sub(1))
            .filter(|&i| self.at[i] > s + 1e-9)
            .map(|i| {
                let before = self.heading_at(self.at[i] - 1e-6);
                let after = self.heading_at(self.at[i] + 1e-6);
                (self.at[i], scan::wrap_angle(after - before))
            })
            .find(|(_, turn)| turn.abs() > min_turn_rad)
    }

    /// Points along the path from `from_s` to `to_s`, `step_m` apart (both
    /// ends included).
    pub fn samples(&self, from_s: f64, to_s: f64, step_m: f64) -> impl Iterator<Item = [f64; 2]> {
        let to_s = to_s.min(self.length_m());
        let n = if to_s > from_s {
            ((to_s - from_s) / step_m.max(1e-3)).ceil() as usize
        } else {
            0
        };
        (0..=n).map(move |k| {
            let s = if n == 0 {
                from_s
            } else {
                from_s + (to_s - from_s) * k as f64 / n as f64
            };
            self.point_at(s)
        })
    }
}

/// The distance between two points.
pub fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l_path() -> PathTrack {
        PathTrack::new(&[[0.0, 0.0], [4.0, 0.0], [4.0, 0.0], [4.0, 3.0]])
    }

    #[test]
    fn points_are_named_by_their_distance_along_the_legs() {
        let p = l_path();
        assert_eq!(p.length_m(), 7.0);
        assert_eq!(p.point_at(2.5), [2.5, 0.0]);
        assert_eq!(p.point_at(5.0), [4.0, 1.0]);
        assert_eq!(p.point_at(99.0), [4.0, 3.0]);
        assert!((p.heading_at(6.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn the_nearest_point_is_found_within_the_span_asked() {
        let p = l_path();
        // (3.5, 1.0) is 0.5 m from the second leg at s = 5 and 1 m from the first.
        let (s, d) = p.nearest([3.5, 1.0], 0.0, 7.0);
        assert!((s - 5.0).abs() < 1e-12 && (d - 0.5).abs() < 1e-12);
        let (s, d) = p.nearest([3.5, 1.0], 0.0, 3.9);
        assert!((s - 3.5).abs() < 1e-12 && (d - 1.0).abs() < 1e-12);
    }

    #[test]
    fn corners_are_found_ahead_with_their_turn() {
        let p = l_path();
        let (s, turn) = p.corner_after(1.0, 0.1).unwrap();
        assert_eq!(s, 4.0);
        assert!((turn - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert_eq!(p.corner_after(4.0, 0.1), None);
    }
}
