//! `cowcatcher replay` of a real CARMEN log (the Radish corpus's ACES
//! building, 300 scans of a horizontal SICK LMS): the whole map exported
//! for ROS's map_server, checked against the log's own beam endpoints
//! worked out here from its text, and a log cut short mapped up to the cut.

use std::collections::HashSet;
use std::io::Read as _;
use std::path::Path;

use serde_json::Value;

use crate::common::{cowcatcher, json_of, scratch_dir, stderr};

pub const EXCERPT: &str = "crates/carmen/tests/data/aces-excerpt.log.gz";

/// The excerpt's text, unzipped here (not by the reader under test).
pub fn excerpt_text() -> String {
    let gz = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(EXCERPT)).unwrap();
    let mut text = String::new();
    flate2::read::GzDecoder::new(&gz[..])
        .read_to_string(&mut text)
        .unwrap();
    text
}

/// The cells (of `res`) where the log's FLASER beams shorter than
/// `max_range_m` end: beam i of n at the laser's heading − 90° + i°, from
/// the pose the line gives (README of the excerpt).
fn endpoint_cells(text: &str, res: f64, max_range_m: f64) -> HashSet<(i64, i64)> {
    let mut cells = HashSet::new();
    for line in text.lines().filter(|l| l.starts_with("FLASER ")) {
        let fields: Vec<f64> = line
            .split(' ')
            .skip(1)
            .filter_map(|f| f.parse().ok())
            .collect();
        let n = fields[0] as usize;
        let (x, y, theta) = (fields[n + 1], fields[n + 2], fields[n + 3]);
        for (i, &r) in fields[1..=n].iter().enumerate() {
            if r < max_range_m {
                let bearing = theta + (i as f64 - 90.0).to_radians();
                let (ex, ey) = (x + r * bearing.cos(), y + r * bearing.sin());
                cells.insert(((ex / res).floor() as i64, (ey / res).floor() as i64));
            }
        }
    }
    cells
}

/// The black (lethal) cells of a map_server map: its YAML and PGM read
/// here, world cells by the YAML's origin and resolution.
fn black_cells(yaml_path: &Path) -> (HashSet<(i64, i64)>, f64) {
    let yaml = std::fs::read_to_string(yaml_path).unwrap();
    let value = |key: &str| -> String {
        let line = yaml.lines().find(|l| l.starts_with(&format!("{key}: ")));
        line.unwrap_or_else(|| panic!("no {key}"))[key.len() + 2..].to_string()
    };
    let res: f64 = value("resolution").parse().unwrap();
    let origin: Vec<f64> = value("origin")
        .trim_matches(['[', ']'])
        .split(", ")
        .map(|v| v.parse().unwrap())
        .collect();
    let pgm = std::fs::read(yaml_path.with_file_name(value("image"))).unwrap();
    let header: Vec<&[u8]> = pgm.splitn(5, |&b| b == b'\n').collect();
    let size = String::from_utf8_lossy(header[2]);
    let (w, h) = size.split_once(' ').unwrap();
    let (w, h): (usize, usize) = (w.parse().unwrap(), h.parse().unwrap());
    let (x0, y0) = (
        (origin[0] / res).round() as i64,
        (origin[1] / res).round() as i64,
    );
    let mut black = HashSet::new();
    for (k, &p) in header[4].iter().enumerate() {
        if p == 0 {
            let (col, row) = ((k % w) as i64, (k / w) as i64);
            black.insert((x0 + col, y0 + (h as i64 - 1 - row)));
        }
    }
    (black, res)
}

/// The share of `cells` with one of `others` within `reach` cells.
fn share_near(cells: &HashSet<(i64, i64)>, others: &HashSet<(i64, i64)>, reach: i64) -> f64 {
    let near = |&(x, y): &(i64, i64)| {
        (-reach..=reach).any(|dx| (-reach..=reach).any(|dy| others.contains(&(x + dx, y + dy))))
    };
    cells.iter().filter(|c| near(c)).count() as f64 / cells.len() as f64
}

#[test]
fn a_real_carmen_log_maps_whole_to_its_own_walls() {
    let dir = scratch_dir("replay_log_cli", "whole");
    let yaml = dir.join("aces.yaml");
    let out = cowcatcher()
        .args([
            "replay",
            EXCERPT,
            "--extent",
            "whole",
            "--json",
            "-",
            "--export-grid",
        ])
        .arg(&yaml)
        .arg("--export-elevation")
        .arg(dir.join("aces-elevation.yaml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let report = json_of(&out);
    assert_eq!(report["scans"], 300);
    assert_eq!(report["log"]["messages"]["FLASER"], 300);
    assert_eq!(report["map"]["whole"], true);
    assert!(stderr(&out).contains("mapping it level at 0.30 m"));

    // Within 10 cm (two cells), the map's walls are where the log's beams
    // end, and the beams that end within the sensor's trusted 8.183 m
    // (less half a metre, so that no end lies past the window's edge) end
    // on the map's walls. The excerpt has one scan every 3.1 s, so a cell
    // far away is often hit once, and one hit (confidence 0.3) is below
    // the occupied threshold (0.5): recall is 0.97 within 2 m, 0.89 within
    // 7.7 m.
    let (black, res) = black_cells(&yaml);
    assert_eq!(res, 0.05);
    assert!(black.len() > 5000, "{} black cells", black.len());
    let text = excerpt_text();
    let all_ends = endpoint_cells(&text, res, 50.0);
    let precision = share_near(&black, &all_ends, 2);
    assert!(precision > 0.99, "precision {precision}");
    let recall = |max_range_m| share_near(&endpoint_cells(&text, res, max_range_m), &black, 2);
    let (close, within_window) = (recall(2.0), recall(7.7));
    assert!(close > 0.95, "recall within 2 m {close}");
    assert!(within_window > 0.85, "recall within 7.7 m {within_window}");

    // A level laser at 0.30 m sees every wall at 0.30 m: the elevation
    // layer's range is that height.
    let elevation = std::fs::read_to_string(dir.join("aces-elevation.yaml")).unwrap();
    for key in ["min_m", "max_m"] {
        let line = elevation.lines().find(|l| l.starts_with(key)).unwrap();
        let z: f64 = line[key.len() + 2..].parse().unwrap();
        assert!((z - 0.30).abs() < 1e-6, "{line}");
    }
    let pgm = std::fs::read(dir.join("aces-elevation.pgm")).unwrap();
    assert!(pgm.starts_with(b"P5\n#"));

    // Trusting ranges to 20 m (in a 40 m window) maps the walls seen from
    // afar too.
    let far_yaml = dir.join("aces-far.yaml");
    let far = cowcatcher()
        .args(["replay", EXCERPT, "--extent", "whole", "--range-m", "20"])
        .args(["--window-m", "40", "--json", "-", "--export-grid"])
        .arg(&far_yaml)
        .output()
        .unwrap();
    assert!(far.status.success(), "{}", stderr(&far));
    let (far_black, _) = black_cells(&far_yaml);
    assert!(
        far_black.len() > black.len(),
        "{} against {}",
        far_black.len(),
        black.len()
    );
    let far_recall = share_near(&endpoint_cells(&text, res, 19.0), &far_black, 2);
    assert!(far_recall > 0.85, "recall within 19 m {far_recall}");
    assert!(share_near(&far_black, &all_ends, 2) > 0.99);

    // The scrolling window alone keeps only the end of the drive.
    let window = cowcatcher()
        .args(["replay", EXCERPT, "--json", "-"])
        .output()
        .unwrap();
    assert!(window.status.success(), "{}", stderr(&window));
    let window = json_of(&window);
    let known = |r: &Value| r["map"]["known_cells"].as_u64().unwrap();
    assert!(
        known(&window) * 2 < known(&report),
        "{} of {}",
        known(&window),
        known(&report)
    );
}

#[test]
fn a_log_cut_short_is_mapped_up_to_the_cut_and_says_where() {
    let gz = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join(EXCERPT)).unwrap();
    let dir = scratch_dir("replay_log_cli", "cut");
    // No `.gz` in the name: the reader goes by content.
    let cut = dir.join("aces-cut.log");
    std::fs::write(&cut, &gz[..gz.len() * 6 / 10]).unwrap();
    let out = cowcatcher()
        .args(["replay", "--json", "-"])
        .arg(&cut)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let report = json_of(&out);
    let scans = report["scans"].as_u64().unwrap();
    assert!((50..300).contains(&scans), "{scans} scans");
    let ended = report["log"]["ended_early"].as_str().unwrap();
    assert!(ended.contains("aces-cut.log"), "{ended}");
    assert!(ended.contains("byte"), "{ended}");
    assert!(
        stderr(&out).contains(&format!("mapped the {scans} scans before it")),
        "{}",
        stderr(&out)
    );
    assert!(report["map"]["known_cells"].as_u64().unwrap() > 0);
}

#[test]
fn a_laser_the_log_does_not_hold_is_refused_with_what_it_holds() {
    let out = cowcatcher()
        .args(["replay", EXCERPT, "--laser", "rear"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let text = stderr(&out);
    assert!(
        text.contains("no scans of the Rear laser") && text.contains("FLASER × 300"),
        "{text}"
    );
    let bad = cowcatcher()
        .args(["replay", EXCERPT, "--laser", "raw7"])
        .output()
        .unwrap();
    assert!(
        stderr(&bad).contains("use front, rear or raw1..raw4"),
        "{}",
        stderr(&bad)
    );
}
