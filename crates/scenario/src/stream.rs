//! A scenario's simulated scanner as an endless stream, for a virtual
//! LMS 200 to serve.

use std::convert::Infallible;

use scan::{ConfigurableSource, Scan, ScanSource, Units, Variant};
use sim::{SceneWorld, SimSource};

use crate::runner::{RunError, drive, ground, laser_config, load_world};
use crate::spec::Scenario;

/// The simulator driving a scenario, as a virtual device's source: the
/// robot drives the scenario's path, then stands at its end scanning for as
/// long as the stream is read. A host's change of variant or units takes
/// effect from the next scan ([`ConfigurableSource`]).
#[derive(Clone, Debug)]
pub struct ScenarioStream(SimSource<SceneWorld>);

impl ScenarioStream {
    /// The scenario's simulated scanner, starting in `variant` and `units`.
    pub fn new(
        scenario: &Scenario,
        variant: Variant,
        units: Units,
    ) -> Result<ScenarioStream, RunError> {
        let world = load_world(scenario)?;
        let ground = ground(scenario, &world);
        let mut sim = SimSource::new(
            SceneWorld::new(world),
            laser_config(scenario),
            drive(scenario)?,
            scenario.noise.odometry,
            Some(f64::INFINITY),
        )
        .with_ground(ground);
        sim.set_format(variant, units);
        Ok(ScenarioStream(sim))
    }

    /// The simulator underneath.
    pub fn simulator(&self) -> &SimSource<SceneWorld> {
        &self.0
    }
}

impl ScanSource for ScenarioStream {
    type Error = Infallible;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Infallible> {
        self.0.next_scan(scan)
    }
    fn format(&self) -> (Variant, Units) {
        self.0.format()
    }
}

impl ConfigurableSource for ScenarioStream {
    fn set_format(&mut self, variant: Variant, units: Units) -> bool {
        self.0.set_format(variant, units);
        true
    }
}
