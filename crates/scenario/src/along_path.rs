//! Distances along the robot's planned path.
//!
//! An obstacle's *warning distance along the path* is how far the robot
//! still has to drive along its path before its body meets the obstacle:
//! from the point of the path nearest the robot (its *progress*: the
//! earliest of equally near points) to the first point at which the
//! robot's footprint, its reference point on the path and heading along
//! the leg, touches the obstacle's hazard footprint (the straight-line
//! measure of [`crate::judge::distance_to_cells`] falls to nothing),
//! turning on the spot at each corner as the robot does. An obstacle the
//! path never brings the body onto lies beside the path (or beyond its
//! end): its warning distance along the path is how far the robot drives
//! until its front reaches the point of the path nearest the obstacle,
//! the arc length to that point less the footprint's front overhang (how
//! far the footprint's front lies ahead of the reference point), and
//! nothing when the front is there already.

use map::CellIndex;
use scan::Pose2;

use crate::judge::distance_to_cells;
use crate::path_track::PathTrack;
use crate::spec::RobotSpec;

/// Nearer than this, the footprint touches: a millimetre. It is also the
/// least step taken along a leg, so that a path grazing an obstacle
/// advances.
const CONTACT_M: f64 = 1e-3;

/// The largest turn on the spot between two footprints looked at, radians.
const TURN_STEP_RAD: f64 = std::f64::consts::PI / 36.0;

/// Steps along the whole path before the search gives up (and takes the
/// obstacle for one beside the path): a thousand metres of grazing.
const MAX_STEPS: usize = 1_000_000;

impl PathTrack {
    /// The arc length of the point of the path nearest `p` (the earliest
    /// of equally near ones); `None` for a path with no leg or a `p` that
    /// is not finite.
    pub fn progress_of(&self, p: [f64; 2]) -> Option<f64> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return None;
        }
        self.legs()
            .map(|leg| leg.nearest_to(p, f64::NEG_INFINITY))
            .fold(None, |best: Option<(f64, f64)>, (s, d)| match best {
                Some((_, best_d)) if best_d <= d => best,
                _ => Some((s, d)),
            })
            .map(|(s, _)| s)
    }

    /// The warning distance along the path (the module's documentation) of
    /// the hazard footprint `cells` for a robot `spec` at `robot`; `None`
    /// when the path has no leg, the footprint no cell, or the robot no
    /// position.
    pub fn warning_distance(
        &self,
        robot: &Pose2,
        spec: &RobotSpec,
        cells: &[CellIndex],
        res: f64,
    ) -> Option<f64> {
        if cells.is_empty() {
            return None;
        }
        let from_m = self.progress_of([robot.x, robot.y])?;
        if let Some(contact_m) = self.first_contact(from_m, spec, cells, res) {
            return Some(contact_m - from_m);
        }
        let nearest_m = self.nearest_to_cells(from_m, cells, res)?;
        let overhang_m = spec.front_and_rear_m().0;
        Some((nearest_m - from_m - overhang_m).max(0.0))
    }

    /// The first arc length from `from_m` on at which the footprint on the
    /// path touches `cells`, turning on the spot at each corner.
    fn first_contact(
        &self,
        from_m: f64,
        spec: &RobotSpec,
        cells: &[CellIndex],
        res: f64,
    ) -> Option<f64> {
        let touches = |p: [f64; 2], yaw: f64| {
            distance_to_cells(&Pose2::new(p[0], p[1], yaw), spec, cells, res) < CONTACT_M
        };
        let mut steps = 0;
        let mut heading_before: Option<f64> = None;
        for leg in self.legs().filter(|leg| leg.end_m() >= from_m) {
            let heading = leg.heading();
            let corner_behind = leg.start_m < from_m;
            if let (Some(before), false) = (heading_before, corner_behind)
                && turning_between(before, heading).any(|yaw| touches(leg.a, yaw))
            {
                return Some(leg.start_m);
            }
            heading_before = Some(heading);
            let mut s_m = from_m.max(leg.start_m);
            while s_m <= leg.end_m() {
                let p = leg.point_at(s_m);
                let d = distance_to_cells(&Pose2::new(p[0], p[1], heading), spec, cells, res);
                if d < CONTACT_M {
                    return Some(s_m);
                }
                steps += 1;
                if steps > MAX_STEPS || !d.is_finite() {
                    return None;
                }
                // The footprint moves no nearer to any cell than it moves.
                s_m += d;
            }
        }
        None
    }

    /// The arc length (from `from_m` on) of the point of the path nearest
    /// a cell's centre of `cells`: the earliest of equally near ones.
    fn nearest_to_cells(&self, from_m: f64, cells: &[CellIndex], res: f64) -> Option<f64> {
        let mut best: Option<(f64, f64)> = None;
        for leg in self.legs().filter(|leg| leg.end_m() >= from_m) {
            for &c in cells {
                let (x, y) = c.centre(res);
                let (s, d) = leg.nearest_to([x, y], from_m);
                let nearer =
                    best.is_none_or(|(best_s, best_d)| d < best_d || (d == best_d && s < best_s));
                if nearer {
                    best = Some((s, d));
                }
            }
        }
        best.map(|(s, _)| s)
    }
}

/// The headings a robot turning on the spot the shorter way from `from`
/// to `to` passes, [`TURN_STEP_RAD`] apart, both ends left out.
fn turning_between(from: f64, to: f64) -> impl Iterator<Item = f64> {
    let turn = (to - from).sin().atan2((to - from).cos());
    let steps = (turn.abs() / TURN_STEP_RAD).ceil().max(1.0) as usize;
    (1..steps).map(move |k| from + turn * k as f64 / steps as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_the_arc_length_of_the_nearest_point() {
        let path = PathTrack::new(&[[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]]);
        assert_eq!(path.progress_of([1.0, 0.5]), Some(1.0));
        assert_eq!(path.progress_of([5.0, 2.0]), Some(6.0));
        assert_eq!(path.progress_of([f64::NAN, 0.0]), None);
    }

    #[test]
    fn bad_waypoints_are_left_out_and_no_leg_measures_nothing() {
        let path = PathTrack::new(&[[0.0, 0.0], [0.0, 0.0], [f64::NAN, 1.0], [2.0, 0.0]]);
        assert_eq!(path.progress_of([1.0, 1.0]), Some(1.0));
        let point = PathTrack::new(&[[1.0, 1.0]]);
        let cells = [CellIndex::new(10, 10)];
        let robot = Pose2::new(1.0, 1.0, 0.0);
        let spec = RobotSpec::default();
        assert_eq!(point.warning_distance(&robot, &spec, &cells, 0.1), None);
        let huge = PathTrack::new(&[[0.0, 0.0], [f64::MAX, 0.0], [f64::MAX, f64::MAX]]);
        let _ = huge.warning_distance(&robot, &spec, &cells, 0.1);
    }

    #[test]
    fn turning_goes_the_shorter_way() {
        let yaws: Vec<f64> = turning_between(0.0, -std::f64::consts::FRAC_PI_2).collect();
        assert_eq!(yaws.len(), 17);
        assert!(
            yaws.iter()
                .all(|&y| y < 0.0 && y > -std::f64::consts::FRAC_PI_2)
        );
    }
}
