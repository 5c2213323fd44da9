//! What the tests that drive a judge by hand share: its cells and rules.

use scenario::{JudgeConfig, RobotSpec};

/// Cells of 0.1 m.
pub const RES: f64 = 0.1;

/// The judge's default rules for the default robot, on cells of [`RES`].
pub fn config() -> JudgeConfig {
    JudgeConfig {
        resolution_m: RES,
        robot: RobotSpec::default(),
        detect_fraction: 0.5,
        min_swept_share: 0.25,
        grace_s: 1.0,
    }
}
