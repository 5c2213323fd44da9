//! A scenario run recorded through the runner's observer hook, replayed
//! through a fresh mapper: the map comes out cell for cell the same.

use std::path::Path;

use map::Mapper;
use record::{
    Frame, RecordError, RecordOptions, RecordTotals, Recorder, Replay, RunInfo, TextFile,
};
use scan::{Scan, ScanSource};
use scenario::{Observer, RunOptions, RunState, Scenario, ScenarioReport};

/// What the program's `run --record` does: a recorder behind the runner's
/// observer, keeping the first error for after the run.
struct RunRecorder {
    recorder: Option<Recorder>,
    result: Option<Result<RecordTotals, RecordError>>,
}

impl Observer for RunRecorder {
    fn scan(&mut self, state: &RunState<'_>) {
        let frame = Frame {
            scan: state.scan,
            grid: Some(state.mapper.grid()),
            world: Some(state.world),
            true_pose: Some(state.true_pose),
        };
        if let Some(recorder) = &mut self.recorder
            && let Err(e) = recorder.scan(&frame)
        {
            self.recorder = None;
            self.result = Some(Err(e));
        }
    }

    fn finish(&mut self, report: &ScenarioReport) {
        if let Some(recorder) = self.recorder.take() {
            self.result = Some(recorder.finish(Some(report)));
        }
    }
}

fn run_info(scenario: &Scenario) -> RunInfo {
    let mut info = RunInfo::new(
        "simulation",
        scenario.variant,
        scenario.units,
        scenario.mount,
    );
    info.map = Some(scenario::map_config(scenario));
    info.seed = Some(scenario.seed);
    info.scenario = Some(TextFile::read(&scenario.file).unwrap());
    info.world = Some(TextFile::read(&scenario.world).unwrap());
    info
}

#[test]
fn a_replayed_scenario_maps_exactly_as_the_live_run_did() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/nist_hallway.toml");
    let scenario = Scenario::load(&file).unwrap();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("record-live.mcap");
    let recorder = Recorder::create(&path, &run_info(&scenario), RecordOptions::default()).unwrap();
    let mut observer = RunRecorder {
        recorder: Some(recorder),
        result: None,
    };
    let live = scenario::run(&scenario, RunOptions { until_s: Some(6.0) }, &mut observer).unwrap();
    let totals = observer.result.unwrap().unwrap();
    assert_eq!(totals.scans, live.report.scans);

    let mut replay = Replay::open(&path).unwrap();
    assert!(replay.truncation().is_none());
    assert!(replay.has_truth());
    let info = replay.info().clone();
    assert_eq!(info.mount, Some(scenario.mount));
    assert!(info.world.unwrap().text.contains("nist_hallway"));
    let report: serde_json::Value =
        serde_json::from_str(info.report_json.as_deref().unwrap()).unwrap();
    assert_eq!(report["scans"], live.report.scans);

    let mut mapper = Mapper::new(info.map.unwrap(), info.mount.unwrap()).unwrap();
    let (variant, units) = replay.format();
    let mut scan = Scan::with_variant(variant, units);
    let mut scans = 0;
    let mut last = None;
    while replay.next_scan(&mut scan).unwrap() {
        assert!(scan.has_truth());
        mapper.integrate(&scan);
        scans += 1;
        last = Some(scan.clone());
    }
    assert_eq!(scans, live.report.scans);
    assert!(
        last.as_ref() == Some(&live.last_scan),
        "the last scan, bit for bit"
    );
    assert_eq!(replay.true_pose(), Some(live.true_pose));
    let (a, b) = (mapper.grid(), live.mapper.grid());
    assert_eq!(a.window(), b.window());
    let cells_equal = a
        .cells()
        .zip(b.cells())
        .all(|((i, x), (j, y))| i == j && x == y);
    assert!(
        cells_equal,
        "every cell of the replayed map equals the live one"
    );
    assert!(
        b.cells().any(|(_, c)| c.is_lethal()),
        "the run saw obstacles"
    );
}
