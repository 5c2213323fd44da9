//! The mapper's configuration: the grid, the robot the cost layer is for,
//! and the sensor's confidence model.

use serde::{Deserialize, Serialize};

use scan::MountError;

/// The largest window the mapper accepts, in cells per side (2048² cells of
/// about 140 bytes is some 600 MB).
pub const MAX_CELLS_PER_SIDE: usize = 2048;

/// The smallest window, in cells per side.
pub const MIN_CELLS_PER_SIDE: usize = 3;

/// Everything the mapper needs to know besides the mount.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapConfig {
    /// The side of one cell, metres (default 0.05).
    pub resolution_m: f64,
    /// The side of the square window around the vehicle, metres (default 16).
    /// The window holds `round(size_m / resolution_m)` cells per side.
    pub size_m: f64,
    /// The robot the cost layer is computed for.
    pub robot: Robot,
    /// The sensor's confidence model and tolerances.
    pub sensor: SensorModel,
    /// The least height above the floor at which something with floor seen
    /// beneath it counts as an overhang rather than an obstacle standing on
    /// the floor, metres (default 0.10).
    pub min_overhang_clearance_m: f64,
}

impl Default for MapConfig {
    fn default() -> MapConfig {
        MapConfig {
            resolution_m: 0.05,
            size_m: 16.0,
            robot: Robot::default(),
            sensor: SensorModel::default(),
            min_overhang_clearance_m: 0.10,
        }
    }
}

/// The robot the map's cost layer is for: what is lethal depends on it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Robot {
    /// The robot's height, metres (default 1.2): anything lower than this
    /// above the floor is in its way.
    pub height_m: f64,
    /// The highest thing the robot drives over, metres (default 0.05).
    pub step_height_m: f64,
    /// The steepest floor the robot drives on, degrees (default 6): a
    /// surface rising from the floor no steeper than this, cell by cell,
    /// is floor (a ramp, and a level it leads to).
    pub max_slope_deg: f64,
}

impl Default for Robot {
    fn default() -> Robot {
        Robot {
            height_m: 1.2,
            step_height_m: 0.05,
            max_slope_deg: 6.0,
        }
    }
}

/// The per-sensor constants of the evidence model (Oskard's linear
/// confidence), with the tolerances that say what a return means.
///
/// Confidences live in `0..=max_confidence`. A return raises the confidence
/// of what it hit by `hit_rise`; a beam that passes through where something
/// was recorded lowers it by `pass_fall`. Evidence counts (for the class and
/// the cost) once its confidence reaches `occupied_threshold`. Something
/// hit in a fraction `p` of the beams that reach it and passed through by
/// the rest accumulates when `p · hit_rise > (1 − p) · pass_fall`, i.e. for
/// `p > pass_fall / (hit_rise + pass_fall)` (0.21 with the defaults, so a
/// glass pane that returns one beam in three builds up, even where beams
/// cross it obliquely and pass through two of its cells for each they
/// return from).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorModel {
    /// Confidence gained per return (default 0.3).
    pub hit_rise: f64,
    /// Confidence lost per contradicting pass (default 0.08).
    pub pass_fall: f64,
    /// Confidence an overhang loses to a pass beneath it: a tilted scanner
    /// looks under a real table top only before it sees the top, so passes
    /// under a recorded overhang, scan after scan, mean it has gone.
    pub pass_under_fall: f64,
    /// The ceiling of every confidence (default 1.0).
    pub max_confidence: f64,
    /// The confidence at which evidence counts (default 0.5: two returns).
    pub occupied_threshold: f64,
    /// The longest range the sensor is trusted to see, metres (default
    /// 8.183, the LMS 200's mm mode). The scan's own units cap it too.
    pub range_limit_m: f64,
    /// Returns within this of the floor (z = 0), above it, are floor,
    /// metres (default 0.04), or within the robot's step height when that
    /// is less: a thing taller than the robot steps is no floor to it.
    pub floor_tolerance_m: f64,
    /// Returns deeper than this below the floor mean the floor is missing,
    /// metres (default 0.06). Between it and the floor tolerance a return
    /// still counts as floor.
    pub drop_tolerance_m: f64,
    /// How far below a recorded surface a beam must pass to contradict it,
    /// metres (default 0.02): beams graze just above a surface they then
    /// hit, and noise puts returns a little above or below it.
    pub surface_tolerance_m: f64,
    /// A return this close (vertically) to a recorded span of a cell
    /// extends it; one further away starts a new span, metres (default 0.10).
    pub merge_gap_m: f64,
    /// A pass counts against a cell only where the beam's trace runs through
    /// at least this fraction of a cell's side in it (default 0.5): a beam
    /// that clips a cell's corner, or goes on through the part of a cell
    /// behind a pane it passed, says little about what the cell holds.
    pub min_pass_fraction: f64,
    /// A no-echo beam whose floor point lies at least this much closer than
    /// the range limit means the floor is missing there, metres (default 1.0).
    pub no_echo_margin_m: f64,
    /// The dimmest floor the mapper counts on to echo: a no-echo beam means
    /// missing floor only where a floor of this diffuse remission, at the
    /// beam's angle of incidence, would have answered (default 0.3). A
    /// floor's echo falls as `remission · cos φ / r²` and the LMS 200
    /// detects down to a 10 % surface at 10 m, so from a height H a floor
    /// of remission ρ answers out to `(ρ · H / 0.001)^(1/3)`: 6.9 m from
    /// 1.1 m, 5.3 m from 0.5 m at the default; a no-echo beam further out
    /// says nothing. 0 never takes a no-echo beam for missing floor.
    pub floor_echo_remission: f64,
    /// The weight the accumulated elevation carries at most against one
    /// new return (default 20): the elevation mean is the weighted average
    /// `(w · mean + z) / (w + 1)` with `w` counting returns up to this cap.
    pub elevation_weight_max: f64,
}

impl Default for SensorModel {
    fn default() -> SensorModel {
        SensorModel {
            hit_rise: 0.3,
            pass_fall: 0.08,
            pass_under_fall: 0.04,
            max_confidence: 1.0,
            occupied_threshold: 0.5,
            range_limit_m: 8.183,
            floor_tolerance_m: 0.04,
            drop_tolerance_m: 0.06,
            surface_tolerance_m: 0.02,
            merge_gap_m: 0.10,
            min_pass_fraction: 0.5,
            no_echo_margin_m: 1.0,
            floor_echo_remission: 0.3,
            elevation_weight_max: 20.0,
        }
    }
}

/// A configuration the mapper cannot work with.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MapConfigError {
    /// A number is NaN or infinite.
    #[error("map configuration: {field} is {value}; it must be a finite number")]
    NotFinite {
        /// Which field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A number that must be positive is not.
    #[error("map configuration: {field} is {value}; it must be greater than 0")]
    NotPositive {
        /// Which field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A number that must not be negative is.
    #[error("map configuration: {field} is {value}; it must not be negative")]
    Negative {
        /// Which field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The window holds too few or too many cells.
    #[error(
        "map configuration: a {size_m} m window at {resolution_m} m per cell holds {cells} cells per side; it must hold {MIN_CELLS_PER_SIDE} to {MAX_CELLS_PER_SIDE}"
    )]
    WindowCells {
        /// The window size asked for, metres.
        size_m: f64,
        /// The resolution asked for, metres.
        resolution_m: f64,
        /// The cells per side that gives.
        cells: f64,
    },
    /// The robot's step height is not below its height.
    #[error(
        "map configuration: the robot's step height {step_height_m} m must be below its height {height_m} m"
    )]
    StepNotBelowHeight {
        /// Step height, metres.
        step_height_m: f64,
        /// Height, metres.
        height_m: f64,
    },
    /// The robot's steepest slope is not below 90°.
    #[error("map configuration: the robot's max_slope_deg {0} must be below 90")]
    SlopeNotBelowVertical(f64),
    /// A confidence constant exceeds the maximum confidence.
    #[error("map configuration: {field} is {value}, above max_confidence {max}")]
    AboveMaxConfidence {
        /// Which field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The maximum confidence.
        max: f64,
    },
    /// The mount is not one.
    #[error("map configuration: {0}")]
    Mount(#[from] MountError),
}

impl MapConfig {
    /// The window's cells per side, `round(size_m / resolution_m)`.
    /// Meaningful only for a validated configuration.
    pub fn cells_per_side(&self) -> usize {
        let cells = (self.size_m / self.resolution_m).round();
        if cells.is_finite() && cells >= 0.0 {
            cells as usize
        } else {
            0
        }
    }

    /// The configuration, if the mapper can work with it: every number
    /// finite, sizes positive, the window between [`MIN_CELLS_PER_SIDE`] and
    /// [`MAX_CELLS_PER_SIDE`] cells per side, the step below the robot's
    /// height, confidences consistent.
    pub fn validated(self) -> Result<MapConfig, MapConfigError> {
        positive("resolution_m", self.resolution_m)?;
        positive("size_m", self.size_m)?;
        non_negative("min_overhang_clearance_m", self.min_overhang_clearance_m)?;
        let cells = (self.size_m / self.resolution_m).round();
        if !(MIN_CELLS_PER_SIDE as f64..=MAX_CELLS_PER_SIDE as f64).contains(&cells) {
            return Err(MapConfigError::WindowCells {
                size_m: self.size_m,
                resolution_m: self.resolution_m,
                cells,
            });
        }
        self.robot.validated()?;
        self.sensor.validated()?;
        Ok(self)
    }
}

impl Robot {
    /// The robot, if it is one: a positive height and a step height from 0
    /// up to (not including) it.
    pub fn validated(self) -> Result<Robot, MapConfigError> {
        positive("robot.height_m", self.height_m)?;
        non_negative("robot.step_height_m", self.step_height_m)?;
        non_negative("robot.max_slope_deg", self.max_slope_deg)?;
        if self.max_slope_deg >= 90.0 {
            return Err(MapConfigError::SlopeNotBelowVertical(self.max_slope_deg));
        }
        if self.step_height_m >= self.height_m {
            return Err(MapConfigError::StepNotBelowHeight {
                step_height_m: self.step_height_m,
                height_m: self.height_m,
            });
        }
        Ok(self)
    }
}

impl SensorModel {
    /// The model, if it is consistent: a positive rise, maximum, threshold
    /// and range limit; no negative fall or tolerance; the rise and the
    /// threshold at most the maximum; an elevation weight of at least 1.
    pub fn validated(self) -> Result<SensorModel, MapConfigError> {
        positive("sensor.hit_rise", self.hit_rise)?;
        non_negative("sensor.pass_fall", self.pass_fall)?;
        non_negative("sensor.pass_under_fall", self.pass_under_fall)?;
        positive("sensor.max_confidence", self.max_confidence)?;
        positive("sensor.occupied_threshold", self.occupied_threshold)?;
        positive("sensor.range_limit_m", self.range_limit_m)?;
        non_negative("sensor.floor_tolerance_m", self.floor_tolerance_m)?;
        non_negative("sensor.drop_tolerance_m", self.drop_tolerance_m)?;
        non_negative("sensor.surface_tolerance_m", self.surface_tolerance_m)?;
        non_negative("sensor.merge_gap_m", self.merge_gap_m)?;
        non_negative("sensor.no_echo_margin_m", self.no_echo_margin_m)?;
        non_negative("sensor.floor_echo_remission", self.floor_echo_remission)?;
        non_negative("sensor.min_pass_fraction", self.min_pass_fraction)?;
        positive("sensor.elevation_weight_max", self.elevation_weight_max)?;
        if self.elevation_weight_max < 1.0 {
            return Err(MapConfigError::NotPositive {
                field: "sensor.elevation_weight_max (at least 1)",
                value: self.elevation_weight_max,
            });
        }
        let max = self.max_confidence;
        for (field, value) in [
            ("sensor.hit_rise", self.hit_rise),
            ("sensor.occupied_threshold", self.occupied_threshold),
        ] {
            if value > max {
                return Err(MapConfigError::AboveMaxConfidence { field, value, max });
            }
        }
        Ok(self)
    }

    /// The fraction of beams a surface must return (the rest passing
    /// through it) for its confidence to grow: `pass_fall / (hit_rise + pass_fall)`.
    pub fn break_even_return_fraction(&self) -> f64 {
        self.pass_fall / (self.hit_rise + self.pass_fall)
    }
}

fn finite(field: &'static str, value: f64) -> Result<f64, MapConfigError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MapConfigError::NotFinite { field, value })
    }
}

fn positive(field: &'static str, value: f64) -> Result<f64, MapConfigError> {
    if finite(field, value)? > 0.0 {
        Ok(value)
    } else {
        Err(MapConfigError::NotPositive { field, value })
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<f64, MapConfigError> {
    if finite(field, value)? >= 0.0 {
        Ok(value)
    } else {
        Err(MapConfigError::Negative { field, value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_configuration_is_valid_and_holds_320_cells_per_side() {
        let config = MapConfig::default().validated().unwrap();
        assert_eq!(config.cells_per_side(), 320);
    }

    #[test]
    fn the_default_model_lets_one_return_in_three_accumulate() {
        let model = SensorModel::default();
        assert!(model.break_even_return_fraction() < 1.0 / 3.0);
        assert!(model.break_even_return_fraction() > 1.0 / 5.0);
    }

    #[test]
    fn bad_configurations_name_the_field() {
        let nan = MapConfig {
            resolution_m: f64::NAN,
            ..MapConfig::default()
        };
        assert!(matches!(
            nan.validated(),
            Err(MapConfigError::NotFinite {
                field: "resolution_m",
                ..
            })
        ));
        let huge = MapConfig {
            size_m: 1000.0,
            ..MapConfig::default()
        };
        assert!(matches!(
            huge.validated(),
            Err(MapConfigError::WindowCells { .. })
        ));
        let tiny = MapConfig {
            size_m: 0.1,
            ..MapConfig::default()
        };
        assert!(matches!(
            tiny.validated(),
            Err(MapConfigError::WindowCells { .. })
        ));
        let robot = MapConfig {
            robot: Robot {
                height_m: 0.5,
                step_height_m: 0.5,
                ..Robot::default()
            },
            ..MapConfig::default()
        };
        assert!(matches!(
            robot.validated(),
            Err(MapConfigError::StepNotBelowHeight { .. })
        ));
        let sensor = MapConfig {
            sensor: SensorModel {
                occupied_threshold: 2.0,
                ..SensorModel::default()
            },
            ..MapConfig::default()
        };
        let err = sensor.validated().unwrap_err();
        assert!(err.to_string().contains("occupied_threshold"), "{err}");
    }
}
