//! The hallway layer: the free corridor ahead of the vehicle, as a centre
//! line and a width, read off the map's cost layer.
//!
//! Every [`Hallway::STEP_M`] ahead of the vehicle along its heading, up to
//! a reach, a *station* looks sideways (square to the heading) from its
//! probe point for the nearest cell on each side that is lethal or
//! unknown: the free stretch between them is the corridor there, its
//! middle a point of the centre line and its length the width. The first
//! probe lies on the vehicle's heading line; each next one a step ahead of
//! the last station's centre, so the line follows the corridor. Where that
//! point is lethal (a table in the middle of the way) the station takes
//! the nearest free point across instead, either side within
//! `max_half_width_m` (the left on a tie), whose free stretch is at least
//! `min_width_m` wide: the corridor goes round it. The corridor begins at
//! the first station whose cell the map knows (a tilted scanner sees the
//! floor ahead before the floor under the vehicle) and ends at the next
//! whose probe is unknown (floor no beam has seen) or lethal with no way
//! round, or whose free stretch is narrower than `min_width_m` (a gap the
//! vehicle does not fit through). Sideways the search stops at
//! `max_half_width_m`: an open floor is a corridor that wide.

use scan::Pose2;

use crate::grid::Grid;

/// One station of the corridor.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Station {
    /// How far ahead of the vehicle along its heading, metres.
    pub ahead_m: f64,
    /// The middle of the free stretch across, world metres.
    pub centre: [f64; 2],
    /// Free to the left of the heading line, metres.
    pub left_m: f64,
    /// Free to the right, metres.
    pub right_m: f64,
}

impl Station {
    /// The free width across, metres.
    pub fn width_m(&self) -> f64 {
        self.left_m + self.right_m
    }
}

/// The free corridor ahead of the vehicle: its stations, nearest first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Hallway {
    /// The stations, every [`Hallway::STEP_M`] from the vehicle.
    pub stations: Vec<Station>,
}

impl Hallway {
    /// How far apart the stations are, metres.
    pub const STEP_M: f64 = 0.25;

    /// The corridor ahead of `pose` in `grid`, up to `reach_m`, no
    /// narrower than `min_width_m`, each side searched up to
    /// `max_half_width_m`.
    pub fn ahead(
        grid: &Grid,
        pose: &Pose2,
        reach_m: f64,
        (min_width_m, max_half_width_m): (f64, f64),
    ) -> Hallway {
        let (dx, dy) = (pose.yaw.cos(), pose.yaw.sin());
        let left = [-dy, dx];
        let mut stations: Vec<Station> = Vec::new();
        let mut ahead_m = 0.0;
        while ahead_m <= reach_m {
            let on_line = match stations.last() {
                Some(last) => [
                    last.centre[0] + dx * Hallway::STEP_M,
                    last.centre[1] + dy * Hallway::STEP_M,
                ],
                None => [pose.x + dx * ahead_m, pose.y + dy * ahead_m],
            };
            let cell = grid.get(grid.cell_of(on_line[0], on_line[1]));
            let probe = match cell {
                Some(c) if c.is_known() && !c.is_lethal() => Some(on_line),
                Some(c) if c.is_known() && !stations.is_empty() => {
                    way_round(grid, on_line, left, (min_width_m, max_half_width_m))
                }
                // Floor not yet seen before the first station is skipped
                // (a tilted scanner sees the floor ahead first).
                _ if stations.is_empty() && cell.is_none_or(|c| !c.is_known()) => {
                    ahead_m += Hallway::STEP_M;
                    continue;
                }
                _ => None,
            };
            let Some(at) = probe else { break };
            let left_m = free_run(grid, at, left, max_half_width_m);
            let right_m = free_run(grid, at, [-left[0], -left[1]], max_half_width_m);
            if left_m + right_m < min_width_m {
                break;
            }
            let shift = 0.5 * (left_m - right_m);
            stations.push(Station {
                ahead_m,
                centre: [at[0] + left[0] * shift, at[1] + left[1] * shift],
                left_m,
                right_m,
            });
            ahead_m += Hallway::STEP_M;
        }
        Hallway { stations }
    }

    /// The narrowest width along it, metres (`None` when it has no station).
    pub fn narrowest_m(&self) -> Option<f64> {
        self.stations
            .iter()
            .map(Station::width_m)
            .min_by(f64::total_cmp)
    }

    /// How far ahead it reaches: its last station's distance, metres.
    pub fn length_m(&self) -> f64 {
        self.stations.last().map_or(0.0, |s| s.ahead_m)
    }
}

/// The nearest free point across from `at` (lethal), either side within
/// `max_half_width_m`, the left first on a tie, whose free stretch is at
/// least `min_width_m` wide.
fn way_round(
    grid: &Grid,
    at: [f64; 2],
    left: [f64; 2],
    (min_width_m, max_half_width_m): (f64, f64),
) -> Option<[f64; 2]> {
    let step = 0.25 * grid.resolution_m();
    let right = [-left[0], -left[1]];
    let mut d = step;
    while d <= max_half_width_m {
        for side in [left, right] {
            let q = [at[0] + side[0] * d, at[1] + side[1] * d];
            if is_free(grid, q) {
                let beyond = free_run(grid, q, side, max_half_width_m - d);
                if beyond + step >= min_width_m {
                    return Some(q);
                }
            }
        }
        d += step;
    }
    None
}

/// Whether the cell under `at` is known and not lethal.
fn is_free(grid: &Grid, at: [f64; 2]) -> bool {
    let c = grid.cell_of(at[0], at[1]);
    grid.get(c)
        .is_some_and(|cell| cell.is_known() && !cell.is_lethal())
}

/// How far from `from` along the unit `direction` the cells stay free, in
/// steps of a quarter cell, up to `most_m`: the distance to the first step
/// that is not.
fn free_run(grid: &Grid, from: [f64; 2], direction: [f64; 2], most_m: f64) -> f64 {
    let step = 0.25 * grid.resolution_m();
    let mut d = 0.0;
    while d + step <= most_m {
        let next = d + step;
        if !is_free(
            grid,
            [from[0] + direction[0] * next, from[1] + direction[1] * next],
        ) {
            return d;
        }
        d = next;
    }
    d
}

#[cfg(test)]
mod tests {
    use scan::{Motion, Mount, Pose2, StampedPose, Units, Variant};

    use super::*;
    use crate::synth::Scene;
    use crate::{MapConfig, Mapper};

    /// The synthetic 2.4 m hallway (walls at y = ±1.2, a table whose front
    /// edge is 4 m ahead of the origin) mapped from a 12° mount at 1.1 m
    /// driving from x = −6 to x = `to_x` at 0.5 m/s.
    fn mapped_to(to_x: f64) -> Mapper {
        let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
        let scene = Scene::hallway_with_table();
        let mut mapper = Mapper::new(MapConfig::default(), mount).unwrap();
        let variant = Variant::FOV180_RES05;
        let dt = variant.scan_duration_s();
        let at = |t: f64| Pose2::new(-6.0 + 0.5 * t, 0.0, 0.0);
        let mut t = 0.0;
        let mut i = 0;
        while -6.0 + 0.5 * (t + dt) <= to_x {
            let motion = Motion {
                start: StampedPose {
                    t_s: t,
                    pose: at(t),
                },
                end: StampedPose {
                    t_s: t + dt,
                    pose: at(t + dt),
                },
            };
            mapper.integrate(&scene.scan(variant, Units::Mm, &mount, motion, i, t));
            t += dt;
            i += 1;
        }
        mapper
    }

    #[test]
    fn between_the_walls_the_corridor_is_the_hallway_and_it_goes_round_the_table() {
        // Driven to x = 3: the scan plane has met the table's top (0.75 m,
        // 1.65 m ahead of the sensor) since x = 2.35.
        let mapper = mapped_to(3.0);
        let robot = Pose2::new(3.0, 0.0, 0.0);
        let hallway = Hallway::ahead(mapper.grid(), &robot, 8.0, (0.5, 3.0));
        let (before, round): (Vec<&Station>, Vec<&Station>) =
            hallway.stations.iter().partition(|s| s.centre[0] < 4.0);
        assert!(!before.is_empty() && !round.is_empty(), "{hallway:?}");
        // Walls at y = ±1.2: 2.4 m free, less at most a cell either side
        // (a wall face on a cell boundary puts some of its returns in the
        // floor cell before it); its middle on y = 0 within a cell.
        for s in &before {
            assert!((2.29..=2.4).contains(&s.width_m()), "{s:?}");
            assert!(s.centre[1].abs() <= 0.05, "{s:?}");
        }
        // The table's top (lethal for the 1.2 m robot) spans y = −0.6..0.6
        // from x = 4: the way round it on the left, 0.6 m between it and
        // the wall (less a cell), is wide enough for 0.5 m.
        for s in &round {
            assert!((0.5..=0.6).contains(&s.width_m()), "{s:?}");
            assert!((0.6..1.2).contains(&s.centre[1]), "{s:?}");
        }
        // A vehicle that needs 0.7 m finds no way round: its corridor ends
        // before the table, 1 m ahead.
        let wide = Hallway::ahead(mapper.grid(), &robot, 8.0, (0.7, 3.0));
        assert!((0.5..1.0).contains(&wide.length_m()), "{wide:?}");
        assert!(wide.stations.iter().all(|s| s.centre[1].abs() <= 0.05));
    }

    #[test]
    fn unseen_a_table_top_leaves_the_way_between_its_legs() {
        // From x = 0 the plane has met only the table's legs (at the floor
        // line, 5.2 m ahead): the corridor runs on between them, narrower.
        let mapper = mapped_to(0.0);
        let hallway = Hallway::ahead(mapper.grid(), &Pose2::default(), 8.0, (0.5, 3.0));
        let at_table = hallway
            .stations
            .iter()
            .find(|s| (4.0..4.8).contains(&s.ahead_m))
            .expect("a station between the legs");
        assert!(at_table.width_m() < 1.2, "{at_table:?}");
        assert!(hallway.narrowest_m().unwrap() < 1.2);
    }

    #[test]
    fn a_corridor_on_unseen_floor_has_no_station() {
        let mapper = Mapper::new(
            MapConfig::default(),
            Mount::from_tilt_height_deg(12.0, 1.1).unwrap(),
        )
        .unwrap();
        let hallway = Hallway::ahead(mapper.grid(), &Pose2::default(), 8.0, (0.5, 3.0));
        assert_eq!(hallway, Hallway::default());
        assert_eq!(hallway.narrowest_m(), None);
    }
}
