//! A scan as the renderer draws it: its returns in the world, and the scan
//! in its own plane.

use render::ScanPlot;
use scan::{Mount, Scan};

/// Every return of `scan` in world xyz, metres: each beam from the sensor
/// pose of its own time (`scan.motion.pose_at(beam.t_s)` through the
/// mount), as the mapper places it. Beams without a range are left out.
pub fn scan_points_world(scan: &Scan, mount: &Mount) -> Vec<[f64; 3]> {
    scan.beams
        .iter()
        .filter_map(|beam| {
            let range = beam.reading.range_m()?;
            let vehicle = scan.motion.pose_at(beam.t_s);
            let p = map::beam_endpoint_world(&vehicle, mount, beam.angle_rad, range);
            Some([p.x, p.y, p.z])
        })
        .collect()
}

/// The scan in its own plane: each beam's angle and range (`None` for no
/// echo, dazzle or an invalid value), the outer ring at the units' range
/// limit (8.183 m in mm mode, 81.83 m in cm mode) or, when every return
/// lies well inside that, at the farthest return.
pub fn scan_plot(scan: &Scan, title: Option<String>) -> ScanPlot {
    let ranges_m: Vec<Option<f64>> = scan.beams.iter().map(|b| b.reading.range_m()).collect();
    let farthest = ranges_m.iter().flatten().copied().fold(0.0, f64::max);
    let limit = scan.units.max_range_m();
    ScanPlot {
        angles_rad: scan.beams.iter().map(|b| b.angle_rad).collect(),
        ranges_m,
        // A cm-mode scan indoors would be a dot in an 80 m half disc.
        max_range_m: if farthest > 0.0 && farthest < limit / 4.0 {
            farthest * 1.1
        } else {
            limit
        },
        title,
    }
}
