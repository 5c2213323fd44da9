//! The judge on synthetic maps: a world with one box worked out by hand, and
//! maps that mark exactly the cells a test chooses.

use std::collections::HashSet;
use std::path::Path;

use map::CellIndex;
use scan::Pose2;
use scenario::judge::{MapView, hazard_cells};
use scenario::{Judge, JudgeConfig, RobotSpec, Status};
use world::World;

const RES: f64 = 0.1;

/// A 1 m × 1 m × 0.5 m box centred on (5, 0): with 0.1 m cells its hazard
/// footprint is the 10 × 10 cells x 45..=54, y −5..=4.
fn world() -> World {
    let text = r#"
name = "judge test"
[floor]
bounds = { min = [-5, -5], max = [15, 5] }

[[obstacle]]
id = "crate"
kind = "box"
at = [5.0, 0.0]
size_m = [1.0, 1.0, 0.5]
"#;
    World::parse(text, Path::new("judge.toml")).unwrap()
}

/// The default robot: 0.6 × 0.5 m, 1.2 m tall, a 3 cm step.
fn robot() -> RobotSpec {
    RobotSpec::default()
}

fn config() -> JudgeConfig {
    JudgeConfig {
        resolution_m: RES,
        robot: robot(),
        detect_fraction: 0.5,
        min_swept_share: 0.25,
        grace_s: 1.0,
    }
}

/// A map that knows and marks exactly the cells it is given.
#[derive(Default)]
struct FakeMap {
    known: HashSet<CellIndex>,
    lethal: HashSet<CellIndex>,
    seen_s: f64,
}

impl FakeMap {
    fn mark(&mut self, cells: impl IntoIterator<Item = CellIndex>) {
        for c in cells {
            self.known.insert(c);
            self.lethal.insert(c);
        }
    }
}

impl MapView for FakeMap {
    fn is_lethal(&self, c: CellIndex) -> bool {
        self.lethal.contains(&c)
    }
    fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)> {
        self.known
            .contains(&c)
            .then(|| (self.lethal.contains(&c), self.seen_s))
    }
    fn for_each_known(&self, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        for &c in &self.known {
            f(c, self.lethal.contains(&c), self.seen_s);
        }
    }
}

fn crate_cells() -> Vec<CellIndex> {
    (45..=54)
        .flat_map(|x| (-5..=4).map(move |y| CellIndex::new(x, y)))
        .collect()
}

/// The cell holding world point (x, y).
fn cell_of(x: f64, y: f64) -> CellIndex {
    CellIndex::containing(x, y, RES)
}

/// Sweeps the whole box: beams in plan from the robot across it.
fn sweep_all(judge: &mut Judge) {
    for y in -5..=4 {
        let y = (y as f64 + 0.5) * RES;
        judge.sweep([0.0, y], [6.0, y]);
    }
}

#[test]
fn the_hazard_footprint_of_a_box_is_the_cells_under_it() {
    let w = world();
    let mut cells = hazard_cells(&w, 0, &config());
    cells.sort();
    let mut expected = crate_cells();
    expected.sort();
    assert_eq!(cells, expected);
    // A robot that steps over half a metre has nothing in its way.
    let mut tall_step = config();
    tall_step.robot.step_height_m = 0.6;
    assert!(hazard_cells(&w, 0, &tall_step).is_empty());
}

#[test]
fn a_box_half_marked_is_detected_and_a_third_marked_is_missed() {
    let w = world();
    let robot_at = Pose2::new(2.0, 0.0, 0.0);
    // Half the box's columns lethal (x 45..=49): exactly the threshold.
    let mut half = FakeMap::default();
    half.mark(crate_cells().into_iter().filter(|c| c.x <= 48));
    let mut judge = Judge::new(&w, config());
    sweep_all(&mut judge);
    judge.record_echo(0);
    judge.evaluate(&half, &w, &robot_at, 1.0);
    let v = &judge.verdicts(&w)[0];
    // Columns 45..=48 lethal, and with the one-cell tolerance column 49 counts too: 50 of 100.
    assert_eq!(v.status, Status::Detected);
    assert_eq!(v.first_detected_s, Some(1.0));
    // The robot's front is at x = 2.3; the box's near cells' centres are at
    // 4.55, less half a cell: 2.2 m.
    assert!(
        (v.warning_distance_m.unwrap() - 2.2).abs() < 1e-9,
        "{:?}",
        v.warning_distance_m
    );

    let mut third = FakeMap::default();
    third.mark(crate_cells().into_iter().filter(|c| c.x <= 46));
    let mut judge = Judge::new(&w, config());
    sweep_all(&mut judge);
    judge.record_echo(0);
    judge.evaluate(&third, &w, &robot_at, 1.0);
    let v = &judge.verdicts(&w)[0];
    // 45, 46 and (tolerance) 47: 30 of 100.
    assert_eq!(v.status, Status::Missed);
    assert!((v.best_lethal_fraction - 0.3).abs() < 1e-9);
}

#[test]
fn an_obstacle_no_beam_returned_from_is_unobservable_and_one_never_swept_is_not_judged() {
    let w = world();
    let mut judge = Judge::new(&w, config());
    judge.evaluate(&FakeMap::default(), &w, &Pose2::default(), 1.0);
    assert_eq!(judge.verdicts(&w)[0].status, Status::Unobservable);
    // Marked but never swept: nothing to judge it on, so not detected.
    let mut map = FakeMap::default();
    map.mark(crate_cells());
    judge.record_echo(0);
    judge.evaluate(&map, &w, &Pose2::default(), 2.0);
    assert_eq!(judge.verdicts(&w)[0].status, Status::Missed);
}

#[test]
fn an_obstacle_seen_only_at_contact_is_detected_with_no_warning() {
    let w = world();
    let mut judge = Judge::new(&w, config());
    sweep_all(&mut judge);
    judge.record_echo(0);
    // Unmarked while the robot approaches...
    for (t, x) in [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)] {
        judge.evaluate(&FakeMap::default(), &w, &Pose2::new(x, 0.0, 0.0), t);
    }
    // ...marked only once its front touches the box (front at 4.5).
    let mut map = FakeMap::default();
    map.mark(crate_cells());
    judge.evaluate(&map, &w, &Pose2::new(4.2, 0.0, 0.0), 3.0);
    let v = &judge.verdicts(&w)[0];
    assert_eq!(v.status, Status::Detected);
    assert_eq!(v.first_detected_s, Some(3.0));
    assert_eq!(v.warning_distance_m, Some(0.0));
}

#[test]
fn a_few_lucky_cells_seen_first_do_not_count_for_the_whole() {
    let w = world();
    let mut judge = Judge::new(&w, config());
    // First only the box's corner is swept, and it is marked (a table's leg).
    judge.sweep([0.0, -0.45], [4.55, -0.45]);
    judge.record_echo(0);
    let mut corner = FakeMap::default();
    corner.mark([CellIndex::new(45, -5)]);
    judge.evaluate(&corner, &w, &Pose2::default(), 1.0);
    // Then beams pass over the rest of it and find nothing there.
    sweep_all(&mut judge);
    judge.evaluate(&corner, &w, &Pose2::default(), 2.0);
    let v = &judge.verdicts(&w)[0];
    assert_eq!(v.status, Status::Missed, "{v:?}");
}

#[test]
fn a_lethal_cell_away_from_every_hazard_is_a_false_positive_and_one_beside_it_is_not() {
    let w = world();
    let mut judge = Judge::new(&w, config());
    let mut map = FakeMap {
        seen_s: 1.0,
        ..FakeMap::default()
    };
    let far = cell_of(2.0, 2.0);
    let beside = CellIndex::new(55, 0); // one cell past the box's last column
    map.mark([far, beside]);
    map.known.insert(cell_of(1.0, 1.0));
    judge.evaluate(&map, &w, &Pose2::default(), 1.0);
    assert_eq!(judge.false_positive_cells(), 1);
    assert_eq!(judge.observed_cells(), 3);
    let sample = judge.false_positive_sample();
    assert_eq!(sample.len(), 1);
    assert!((sample[0][0] - 2.05).abs() < 1e-9 && (sample[0][1] - 2.05).abs() < 1e-9);
    // A lethal cell no beam has reached for longer than the grace period is
    // stale memory, not a fresh mistake.
    let mut stale = FakeMap::default();
    stale.mark([cell_of(-2.0, -2.0)]);
    stale.seen_s = -5.0;
    judge.evaluate(&stale, &w, &Pose2::default(), 1.2);
    assert_eq!(judge.false_positive_cells(), 1);
}

/// A map over a window of cells that stands still: every cell it marks was
/// reached at time 0, so no evaluation after that finds a change in it.
struct StillWindow {
    map: FakeMap,
    window: map::CellRect,
}

impl MapView for StillWindow {
    fn is_lethal(&self, c: CellIndex) -> bool {
        self.window.contains(c) && self.map.is_lethal(c)
    }
    fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)> {
        self.map
            .cell_state(c)
            .filter(|_| self.window.contains(c))
            .map(|(lethal, _)| (lethal, 0.0))
    }
    fn for_each_known(&self, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        for &c in self.map.known.iter().filter(|&&c| self.window.contains(c)) {
            f(c, self.map.lethal.contains(&c), 0.0);
        }
    }
    fn for_each_known_seen_since(&self, since_s: f64, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        if since_s <= 0.0 {
            self.for_each_known(f);
        }
    }
    fn window(&self) -> Option<map::CellRect> {
        Some(self.window)
    }
}

/// A scan at `t_s` from a horizontal sensor at (2, 0) facing +x, every
/// beam `range_m` long: 181 beams over 180°, the one ahead along y = 0.
fn scan_from_2_0(t_s: f64, range_m: f64) -> (scan::Scan, nalgebra::Isometry3<f64>) {
    use scan::{Beam, BeamTruth, Reading, Scan, Units, Variant};
    let variant = Variant::FOV180_RES1;
    let mut scan = Scan::with_variant(variant, Units::Cm);
    scan.reset(0, variant, Units::Cm, t_s);
    for i in 0..variant.values() {
        scan.beams.push(Beam {
            angle_rad: variant.angle_rad(i),
            t_s,
            reading: Reading::Range(range_m),
        });
        scan.truth.push(BeamTruth::default());
    }
    let sensor = scan::Mount::from_tilt_height_deg(0.0, 0.5)
        .unwrap()
        .sensor_to_vehicle();
    let at = Pose2::new(2.0, 0.0, 0.0).to_isometry3() * sensor;
    (scan, at)
}

/// The window of cells x 0..=99, y −50..=49 (the box inside), or the
/// same shifted 8 m back (the box outside).
fn window(box_inside: bool) -> map::CellRect {
    map::CellRect {
        min: CellIndex::new(if box_inside { 0 } else { -80 }, -50),
        width: 100,
        height: 100,
    }
}

#[test]
fn a_footprint_swept_anew_is_judged_anew_though_the_map_stands_still() {
    let w = world();
    let mut map = FakeMap::default();
    map.mark(crate_cells());
    let still = StillWindow {
        map,
        window: window(true),
    };
    let mut judge = Judge::new(&w, config());
    judge.record_echo(0);
    let robot_at = Pose2::new(2.0, 0.0, 0.0);
    // Beams of 1 m reach nothing of the box, then beams of 6 m cross it.
    for (t, range) in [(1.0, 1.0), (2.0, 6.0)] {
        let (scan, sensor) = scan_from_2_0(t, range);
        judge.observe(&scan, |_| sensor, 8.0);
        judge.evaluate(&still, &w, &robot_at, t);
    }
    let v = &judge.verdicts(&w)[0];
    assert_eq!(v.status, Status::Detected);
    assert_eq!(v.first_detected_s, Some(2.0));
}

#[test]
fn a_footprint_the_window_moves_over_is_judged_anew() {
    let w = world();
    let mut map = FakeMap::default();
    map.mark(crate_cells());
    let mut still = StillWindow {
        map,
        window: window(false),
    };
    let mut judge = Judge::new(&w, config());
    judge.record_echo(0);
    sweep_all(&mut judge);
    let robot_at = Pose2::new(2.0, 0.0, 0.0);
    // The box is outside the window, then the window moves over it: the
    // cells it brings in were reached long before.
    for (t, inside) in [(1.0, false), (2.0, true)] {
        still.window = window(inside);
        let (scan, sensor) = scan_from_2_0(t, 0.5);
        judge.observe(&scan, |_| sensor, 8.0);
        judge.evaluate(&still, &w, &robot_at, t);
    }
    let v = &judge.verdicts(&w)[0];
    assert_eq!(v.status, Status::Detected);
    assert_eq!(v.first_detected_s, Some(2.0));
}

#[test]
fn a_detection_the_map_forgets_before_the_robot_passes_is_lost_and_not_after() {
    let w = world();
    let evaluations = |robot_x_when_forgotten: f64| {
        let mut judge = Judge::new(&w, config());
        sweep_all(&mut judge);
        judge.record_echo(0);
        let up_to = |x_max: i64| {
            let mut map = FakeMap::default();
            map.mark(crate_cells().into_iter().filter(|c| c.x <= x_max));
            map
        };
        // All 100 cells lethal; then 60 (columns 45..=49 and, within a
        // cell of them, 50); then 40 (45..=47 and, within a cell, 48).
        judge.evaluate(&up_to(54), &w, &Pose2::new(1.0, 0.0, 0.0), 1.0);
        judge.evaluate(&up_to(49), &w, &Pose2::new(2.0, 0.0, 0.0), 2.0);
        let kept = judge.verdicts(&w)[0].lost_s;
        let at = Pose2::new(robot_x_when_forgotten, 0.0, 0.0);
        judge.evaluate(&up_to(47), &w, &at, 3.0);
        (kept, judge.verdicts(&w)[0].clone())
    };
    // Still before the box: 60 of the 100 it showed is no loss, 40 is.
    let (kept, before) = evaluations(3.0);
    assert_eq!(kept, None);
    assert_eq!(before.status, Status::Detected);
    assert_eq!(before.lost_s, Some(3.0));
    // Past it (the box and a cell around it, x < 5.6, behind the robot's
    // centre at 5.7): what the map forgets then is no loss.
    let (_, after) = evaluations(5.7);
    assert_eq!(after.lost_s, None);
    // At 5.5 the box's far side still lies ahead.
    assert_eq!(evaluations(5.5).1.lost_s, Some(3.0));
}

#[test]
fn a_map_that_marks_every_cell_it_knows_lethal_detects_the_box_and_is_all_false_positives() {
    // Every cell of the 20 × 10 m floor known and lethal: the box is
    // detected, and every cell is a false positive but the box's and a
    // cell around it (12 × 12 = 144) and the floor's outermost ring, a
    // cell from its edge, a drop-off (2 · 200 + 2 · 98 = 596).
    let w = world();
    let mut judge = Judge::new(&w, config());
    sweep_all(&mut judge);
    judge.record_echo(0);
    let mut all = FakeMap::default();
    all.mark((-50..150).flat_map(|x| (-50..50).map(move |y| CellIndex::new(x, y))));
    judge.evaluate(&all, &w, &Pose2::new(1.0, 0.0, 0.0), 1.0);
    assert_eq!(judge.verdicts(&w)[0].status, Status::Detected);
    assert_eq!(judge.observed_cells(), 20_000);
    assert_eq!(judge.false_positive_cells(), 20_000 - 144 - 596);
}

#[test]
fn a_ghost_in_the_robot_s_path_ahead_counts_apart_and_one_beside_or_behind_does_not() {
    // A walker crossing x = 5 from y = −3 to 3 at 1 m/s: at t = 0 at
    // (5, −3), at t = 3 on the robot's path (y = 0), gone by t = 6. The
    // robot's path runs along y = 0: its corridor is |y| ≤ 0.25 + 0.1 m.
    let text = format!(
        "{}\n[[obstacle]]\nid = \"walker\"\nkind = \"person\"\n\
         walk = {{ path = [[5, -3], [5, 3]], speed_mps = 1.0 }}\n",
        r#"
name = "ghost test"
[floor]
bounds = { min = [-5, -5], max = [15, 5] }
"#
    );
    let mut w = World::parse(&text, Path::new("ghosts.toml")).unwrap();
    let block = |x: i64, y: i64| {
        (x - 1..=x + 1).flat_map(move |x| (y - 1..=y + 1).map(move |y| CellIndex::new(x, y)))
    };
    let mut in_path_after = |robot_x: f64| {
        let mut judge = Judge::new(&w, config()).with_path(&[[0.0, 0.0], [10.0, 0.0]]);
        for t in [0.0, 3.0] {
            w.set_time(t);
            judge.evaluate(&FakeMap::default(), &w, &Pose2::new(1.0, 0.0, 0.0), t);
        }
        // Gone: the map still marks where it stood at t = 0 and t = 3.
        w.set_time(6.0);
        let mut trails = FakeMap {
            seen_s: 6.0,
            ..FakeMap::default()
        };
        trails.mark(block(50, -30).chain(block(50, 0)));
        judge.evaluate(&trails, &w, &Pose2::new(robot_x, 0.0, 0.0), 6.0);
        (
            judge.ghost_cells(),
            judge.ghost_cells_in_path(),
            judge.false_positive_cells(),
        )
    };
    // Both trails are ghosts; the one on the path, ahead, in the path.
    assert_eq!(in_path_after(1.0), (18, 9, 0));
    // Past it, the robot has it behind: no ghost in its path.
    assert_eq!(in_path_after(7.0), (18, 0, 0));
}
