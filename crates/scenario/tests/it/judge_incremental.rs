//! The judge looks only at the cells the map changed since its last
//! evaluation; on a real run (the hospital ward, people walking) it must
//! find exactly what a judge looking at every cell at every evaluation
//! finds.

use std::path::Path;

use map::{CellIndex, Grid, Mapper};
use scan::{HitTruth, Scan};
use scenario::judge::MapView;
use scenario::{Judge, JudgedSource, Scenario, load_world, map_config, sim_source};

/// The map, seen without its change stamps: every evaluation visits every
/// cell (the trait's own `for_each_known_seen_since`).
struct EveryCell<'a>(&'a Grid);

impl MapView for EveryCell<'_> {
    fn is_lethal(&self, c: CellIndex) -> bool {
        self.0.is_lethal(c)
    }
    fn cell_state(&self, c: CellIndex) -> Option<(bool, f64)> {
        self.0.cell_state(c)
    }
    fn for_each_known(&self, f: &mut dyn FnMut(CellIndex, bool, f64)) {
        self.0.for_each_known(f);
    }
}

#[test]
fn judging_only_what_changed_finds_what_judging_everything_finds() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hospital_ward.toml");
    let scenario = Scenario::load(&path).unwrap();
    let world = load_world(&scenario).unwrap();
    let mut source = sim_source(&scenario, world).unwrap();
    let mut mapper = Mapper::new(map_config(&scenario), scenario.mount).unwrap();
    let config = scenario.judge_config();
    let (mut incremental, mut full) = (
        Judge::new(source.world(), config),
        Judge::new(source.world(), config),
    );
    let sensor_to_vehicle = scenario.mount.sensor_to_vehicle();
    let mut scan = Scan::with_variant(scenario.variant, scenario.units);
    let (mut next_evaluation, mut t_s, mut person_echoes) = (0.0, 0.0, 0);
    // 20 s: nurse_2 walks toward the robot and past it.
    while t_s < 20.0 && source.next_scan(&mut scan).unwrap() {
        mapper.integrate(&scan);
        t_s = scan.motion.end.t_s;
        for judge in [&mut incremental, &mut full] {
            judge.observe(
                &scan,
                |t| source.true_pose_at(t).to_isometry3() * sensor_to_vehicle,
                scenario.units.max_range_m(),
            );
        }
        person_echoes += scan
            .truth
            .iter()
            .filter(|t| matches!(t.hit, HitTruth::Obstacle(o) if source.world().obstacles()[o as usize].walk.is_some()))
            .count();
        if t_s >= next_evaluation {
            let robot = source.true_pose_at(t_s);
            incremental.evaluate(mapper.grid(), source.world(), &robot, t_s);
            full.evaluate(&EveryCell(mapper.grid()), source.world(), &robot, t_s);
            next_evaluation = t_s + scenario.judge.evaluate_period_s;
        }
    }
    assert!(
        person_echoes > 100,
        "people were seen: {person_echoes} echoes"
    );
    assert!(incremental.observed_cells() > 10_000);
    assert_eq!(incremental.observed_cells(), full.observed_cells());
    assert_eq!(
        incremental.false_positive_cells(),
        full.false_positive_cells()
    );
    assert_eq!(incremental.ghost_cells(), full.ghost_cells());
    assert_eq!(
        incremental.false_positive_sample(),
        full.false_positive_sample()
    );
    assert_eq!(
        incremental.verdicts(source.world()),
        full.verdicts(source.world())
    );
    assert!(
        incremental.ghost_cells() + incremental.false_positive_cells() > 0,
        "the run has cells to tell apart"
    );
}
