//! Heatmaps of a sweep: one per key metric, scenario and speed, over tilt
//! (columns) × height (rows).

use std::collections::HashMap;

use raster::{Heatmap, HeatmapMark, HeatmapStyle, RasterError, RgbaImage};

use crate::axis::short_value;
use crate::plan::{GridSpec, file_name_part};
use crate::row::Row;

/// A metric drawn as a heatmap.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Metric {
    /// The share of obstacles detected; each cell reads `detected/obstacles`.
    DetectedFraction,
    /// The least warning over the detected targets, metres, with the
    /// stopping distance marked on the colour bar. A cell where a target
    /// was not detected is hatched and reads its warning with the targets
    /// detected, `1.23 (6/8)`; one where a target came too late reads
    /// `1.23 late`; one where no target was detected has no value (`none`).
    MinWarning,
}

impl Metric {
    /// Every metric drawn.
    pub const ALL: [Metric; 2] = [Metric::DetectedFraction, Metric::MinWarning];

    /// The metric's name in file names.
    pub fn name(self) -> &'static str {
        match self {
            Metric::DetectedFraction => "detected_fraction",
            Metric::MinWarning => "min_warning",
        }
    }

    fn title(self) -> &'static str {
        match self {
            Metric::DetectedFraction => "share of obstacles detected",
            Metric::MinWarning => "least warning over the targets (m)",
        }
    }

    fn value(self, row: &Row) -> Option<f64> {
        match self {
            Metric::DetectedFraction => Some(row.detected_fraction()),
            Metric::MinWarning => row.min_warning_distance_m,
        }
    }

    fn hatched(self, row: &Row) -> bool {
        self == Metric::MinWarning && !row.detects_every_target()
    }

    fn text(self, row: &Row) -> String {
        match self {
            Metric::DetectedFraction => format!("{}/{}", row.detected, row.obstacles),
            Metric::MinWarning => match row.min_warning_distance_m {
                None => "none".to_string(),
                Some(w) if !row.detects_every_target() => {
                    format!("{w:.2} ({}/{})", row.targets_detected, row.targets)
                }
                Some(w) if !row.in_time => format!("{w:.2} late"),
                Some(w) => format!("{w:.2}"),
            },
        }
    }
}

/// One figure to write.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Its file name in the output folder.
    pub file_name: String,
    /// What it shows.
    pub heatmap: Heatmap,
}

/// The file name of a metric's heatmap for one scenario and speed.
pub fn file_name(metric: Metric, scenario: &str, speed: &str) -> String {
    format!(
        "heatmap-{}-{}-{speed}mps.png",
        metric.name(),
        file_name_part(scenario)
    )
}

/// Every heatmap of a sweep: per scenario, per speed, per metric. Grid
/// points without a row (another shard's) have no value.
pub fn figures(grid: &GridSpec, rows: &[Row], partial: bool) -> Vec<Figure> {
    let by_key: HashMap<(String, String, String, String), &Row> =
        rows.iter().map(|r| (r.key(), r)).collect();
    let mut out = Vec::new();
    for entry in &grid.scenarios {
        let own = vec![entry.speed_mps.clone()];
        for speed in grid.speed_mps.as_ref().unwrap_or(&own) {
            let cells: Vec<Option<&Row>> = grid
                .height_m
                .iter()
                .flat_map(|h| {
                    grid.tilt_deg
                        .iter()
                        .map(|t| {
                            by_key
                                .get(&(entry.name.clone(), t.clone(), h.clone(), speed.clone()))
                                .copied()
                        })
                        .collect::<Vec<_>>()
                })
                .collect();
            for metric in Metric::ALL {
                out.push(Figure {
                    file_name: file_name(metric, &entry.name, speed),
                    heatmap: heatmap(metric, grid, &entry.name, speed, &cells, partial),
                });
            }
        }
    }
    out
}

fn heatmap(
    metric: Metric,
    grid: &GridSpec,
    scenario: &str,
    speed: &str,
    cells: &[Option<&Row>],
    partial: bool,
) -> Heatmap {
    let values: Vec<Option<f64>> = cells
        .iter()
        .map(|c| c.and_then(|r| metric.value(r)))
        .collect();
    let stopping = cells.iter().flatten().map(|r| r.stopping_distance_m).next();
    let (value_range, marks) = match metric {
        Metric::DetectedFraction => ([0.0, 1.0], Vec::new()),
        Metric::MinWarning => {
            let top = values
                .iter()
                .flatten()
                .chain(stopping.iter())
                .fold(0.0f64, |a, &b| a.max(b));
            let marks = stopping
                .map(|s| HeatmapMark {
                    value: s,
                    label: format!("stopping distance {s:.2} m"),
                })
                .into_iter()
                .collect();
            ([0.0, if top > 0.0 { top } else { 1.0 }], marks)
        }
    };
    let missing = match (metric, partial) {
        (Metric::DetectedFraction, _) => "not in this shard",
        (Metric::MinWarning, false) => "no target detected",
        (Metric::MinWarning, true) => "no target detected, or not in this shard",
    };
    let speed_text = speed
        .parse::<f64>()
        .map_or(speed.to_string(), |v| format!("{v:.2}"));
    Heatmap {
        title: format!("{scenario} at {speed_text} m/s: {}", metric.title()),
        x_label: "tilt (°)".to_string(),
        y_label: "height (m)".to_string(),
        x_ticks: grid.tilt_deg.iter().map(|t| short_value(t)).collect(),
        y_ticks: grid.height_m.iter().map(|h| short_value(h)).collect(),
        values,
        cell_text: cells
            .iter()
            .map(|c| c.map_or_else(String::new, |r| metric.text(r)))
            .collect(),
        value_range,
        bar_label: match metric {
            Metric::DetectedFraction => "detected".to_string(),
            Metric::MinWarning => "warning (m)".to_string(),
        },
        marks,
        missing_label: missing.to_string(),
        hatched: cells
            .iter()
            .map(|c| c.is_some_and(|r| metric.hatched(r)))
            .collect(),
        hatch_label: "not every target detected (detected/targets)".to_string(),
    }
}

/// The image size for a heatmap: room for every cell's text.
pub fn image_size(map: &Heatmap) -> (u32, u32) {
    let cols = map.columns() as u32;
    let rows = map.rows() as u32;
    (
        (300 + 84 * cols).clamp(640, 4000),
        (200 + 48 * rows).clamp(400, 4000),
    )
}

/// The style heatmaps are drawn with: 14 px text.
pub fn style() -> HeatmapStyle {
    HeatmapStyle {
        text_px: Some(14.0),
        ..HeatmapStyle::default()
    }
}

/// Draws one figure.
pub fn draw(figure: &Figure) -> Result<RgbaImage, RasterError> {
    raster::heatmap(&figure.heatmap, image_size(&figure.heatmap), &style())
}
