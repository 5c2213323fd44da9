//! Output folders and merging, on rows made up by hand (no simulation): a
//! merge of shards writes the same bytes as the whole, and every way shards
//! can fail to make up a sweep is refused with a message that says which.

use std::path::{Path, PathBuf};

use sweep::{GridSpec, Row, ScenarioEntry, Shard, SweepError};

/// A fresh, empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("sweep-output")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn grid() -> GridSpec {
    GridSpec {
        version: sweep::VERSION.to_string(),
        scenarios: vec![ScenarioEntry {
            name: "hall".to_string(),
            file: "scenarios/hall.toml".to_string(),
            fingerprint: "00112233aabbccdd".to_string(),
            speed_mps: "0.500".to_string(),
            targets: vec!["bench".to_string(), "fountain".to_string()],
        }],
        tilt_deg: vec!["0.000".into(), "10.000".into(), "20.000".into()],
        height_m: vec!["0.500".into(), "1.100".into()],
        speed_mps: None,
        points: 6,
        trials: 1,
        tolerance: String::new(),
        ideal: false,
    }
}

/// A row for a mount: the level mount misses the fountain; tilted ones
/// detect both targets, the 1.1 m ones with more warning, 20° at 0.5 m
/// too late for the 0.5 m stopping distance.
fn row(tilt_deg: f64, height_m: f64) -> Row {
    let level = tilt_deg == 0.0;
    let warning = if level {
        None
    } else {
        Some(height_m * 4.0 - tilt_deg / 10.0)
    };
    let late = warning.is_some_and(|w| w < 0.5);
    Row {
        scenario: "hall".to_string(),
        tilt_deg,
        height_m,
        obstacles: 5,
        detected: if level { 3 } else { 5 },
        missed: 0,
        unobservable: if level { 2 } else { 0 },
        min_warning_distance_m: warning,
        false_positive_cells: (tilt_deg / 10.0) as u64,
        blind_zone_m: (!level).then(|| height_m / (tilt_deg.to_radians().tan())),
        lookahead_m: (!level).then(|| height_m / (tilt_deg.to_radians().tan())),
        speed_mps: 0.5,
        stopping_distance_m: 0.5,
        targets: 2,
        targets_detected: if level { 1 } else { 2 },
        in_time: !level && !late,
        passed: !level,
        observed_cells: 900,
        ghost_cells: 0,
        nearest_target: (!level).then(|| "bench".to_string()),
        undetected_targets: if level {
            vec!["fountain".to_string()]
        } else {
            vec![]
        },
        late_targets: if late {
            vec!["bench".to_string()]
        } else {
            vec![]
        },
        trials: 1,
        p_all_detected: if !level && !late { 1.0 } else { 0.0 },
        min_warning_p05_m: Some(if level { 0.0 } else { warning.unwrap_or(0.0) }),
        false_positive_fraction_p95: 0.001,
        phantom_drop_off_cells: 0,
        failing_targets: if level {
            vec![("fountain".to_string(), 1)]
        } else if late {
            vec![("bench".to_string(), 1)]
        } else {
            vec![]
        },
        outcome: "reached_goal".to_string(),
        collisions: 0,
        stopped_clearance_m: None,
    }
}

/// The grid's rows in the canonical order (tilt, then height).
fn all_rows() -> Vec<Row> {
    [0.0, 10.0, 20.0]
        .iter()
        .flat_map(|&t| [0.5, 1.1].map(|h| row(t, h)))
        .map(|r| sweep::read_csv(&sweep::write_csv(&[r])).unwrap().remove(0))
        .collect()
}

fn shard_rows(shard: Shard) -> Vec<Row> {
    all_rows()
        .into_iter()
        .enumerate()
        .filter(|(i, _)| shard.holds(*i))
        .map(|(_, r)| r)
        .collect()
}

fn write_shards(test: &str, n: u32) -> Vec<PathBuf> {
    (1..=n)
        .map(|k| {
            let shard = Shard::new(k, n).unwrap();
            let dir = scratch(&format!("{test}-{k}of{n}"));
            sweep::write(&dir, shard, &grid(), &shard_rows(shard)).unwrap();
            dir
        })
        .collect()
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

fn merge_error(dirs: &[PathBuf]) -> String {
    match sweep::merge(dirs) {
        Err(e @ (SweepError::Merge(_) | SweepError::Csv { .. } | SweepError::Manifest { .. })) => {
            e.to_string()
        }
        Err(e) => panic!("unexpected error kind: {e}"),
        Ok(_) => panic!("the merge of {dirs:?} should fail"),
    }
}

#[test]
fn a_whole_sweep_writes_its_csv_heatmaps_summary_and_manifest() {
    let dir = scratch("whole");
    let written = sweep::write(&dir, Shard::WHOLE, &grid(), &all_rows()).unwrap();
    let names: Vec<String> = files(&dir).into_iter().map(|(n, _)| n).collect();
    assert_eq!(
        names,
        [
            "heatmap-detected_fraction-hall-0.500mps.png",
            "heatmap-min_warning-hall-0.500mps.png",
            "shard.json",
            "summary.md",
            "sweep.csv",
        ]
    );
    assert_eq!(written.files.len(), 5);
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0].starts_with(
        "scenario,tilt_deg,height_m,obstacles,detected,missed,unobservable,min_warning_distance_m,\
         false_positive_cells,blind_zone_m,lookahead_m,"
    ));
    // The level mount at 0.5 m: no warning, no lookahead, no blind zone.
    assert!(
        lines[1].starts_with("hall,0.000,0.500,5,3,0,2,,0,,,0.500,"),
        "{}",
        lines[1]
    );
    // 10° at 1.1 m: warning 4.4 − 1 = 3.4 m, lookahead 1.1 / tan 10° = 6.238 m.
    assert!(
        lines[4].starts_with("hall,10.000,1.100,5,5,0,0,3.400,1,6.238,6.238,"),
        "{}",
        lines[4]
    );
    let manifest = sweep::read_manifest(&dir).unwrap();
    assert_eq!((manifest.shard.as_str(), manifest.rows), ("1/1", 6));
    assert_eq!(manifest.grid, grid());
}

#[test]
fn the_summary_names_the_best_mount_and_what_limits_the_others() {
    let text = sweep::summary(&grid(), Shard::WHOLE, &all_rows());
    assert!(text.contains("## hall at 0.5 m/s"), "{text}");
    assert!(text.contains("Targets: `bench`, `fountain`."), "{text}");
    // 10° at 1.1 m has the most warning (3.4 m), then 20° at 1.1 m (2.4 m).
    let table: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| tilt"))
        .collect();
    assert!(
        table[0].starts_with("| 10 | 1.1 | 3.40 | `bench` | yes |"),
        "{text}"
    );
    assert!(table[1].starts_with("| 20 | 1.1 | 2.40 |"), "{text}");
    assert_eq!(table.len(), 4);
    assert!(
        text.contains("- `fountain` is not detected at 2 mounts: 0° at 0.5 m, 0° at 1.1 m."),
        "{text}"
    );
    // 20° at 0.5 m warns 2 − 2 = 0 m: below the 0.5 m stopping distance.
    assert!(text.contains("- `bench` is detected too late"), "{text}");
    assert!(text.contains("at 1 mount: 20° at 0.5 m."), "{text}");
}

#[test]
fn a_mount_whose_robot_collided_is_never_recommended() {
    // 10° at 1.1 m warns most, but its robot hit something: 20° at 1.1 m
    // (2.4 m) leads instead, and 10° at 1.1 m is named apart.
    let mut rows = all_rows();
    let best = rows
        .iter_mut()
        .find(|r| r.tilt_deg == 10.0 && r.height_m == 1.1)
        .unwrap();
    best.collisions = 2;
    best.outcome = "collided".to_string();
    let text = sweep::summary(&grid(), Shard::WHOLE, &rows);
    let table: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| tilt"))
        .collect();
    assert!(table[0].starts_with("| 20 | 1.1 | 2.40 |"), "{text}");
    assert!(
        !table.iter().any(|l| l.starts_with("| 10 | 1.1 |")),
        "{text}"
    );
    assert!(
        text.contains(
            "Not recommended, for their robot collided: 1 mount (10 ° at 1.1 m, 2 collisions)."
        ),
        "{text}"
    );
}

#[test]
fn merged_shards_write_exactly_what_the_whole_sweep_writes() {
    let whole = scratch("merge-whole");
    sweep::write(&whole, Shard::WHOLE, &grid(), &all_rows()).unwrap();
    for n in [2, 3, 6] {
        let shards = write_shards("equal", n);
        let mut reversed = shards.clone();
        reversed.reverse();
        for order in [shards, reversed] {
            let (grid, rows) = sweep::merge(&order).unwrap();
            let merged = scratch(&format!("merged-{n}"));
            sweep::write(&merged, Shard::WHOLE, &grid, &rows).unwrap();
            assert!(
                files(&merged) == files(&whole),
                "{n} shards merged differ from the whole"
            );
        }
    }
}

#[test]
fn a_shard_s_heatmaps_leave_the_other_shards_points_empty() {
    let shards = write_shards("partial", 2);
    let summary = std::fs::read_to_string(shards[0].join("summary.md")).unwrap();
    assert!(
        summary.contains("This is shard 1/2: it holds 3 of the 6 runs."),
        "{summary}"
    );
    let png = raster::read_png(&shards[0].join("heatmap-detected_fraction-hall-0.500mps.png"))
        .unwrap_or_else(|e| panic!("{e}"));
    let grey = png
        .pixels()
        .filter(|p| p.0 == raster::HEATMAP_MISSING)
        .count();
    assert!(grey > 1000, "{grey} missing-colour pixels");
}

#[test]
fn a_missing_shard_is_named() {
    let shards = write_shards("missing", 3);
    let e = merge_error(&shards[..1]);
    assert!(
        e.starts_with("shards 2/3, 3/3 missing; given: 1/3 ("),
        "{e}"
    );
    let e = merge_error(&[shards[0].clone(), shards[2].clone()]);
    assert!(e.starts_with("shard 2/3 missing"), "{e}");
}

#[test]
fn a_shard_given_twice_is_named() {
    let shards = write_shards("twice", 2);
    let e = merge_error(&[shards[0].clone(), shards[1].clone(), shards[0].clone()]);
    assert!(e.starts_with("shard 1/2 is given twice"), "{e}");
}

#[test]
fn shards_of_different_grids_or_splits_do_not_merge() {
    let a = write_shards("grid-a", 2);
    let b = scratch("grid-b");
    let other = GridSpec {
        tilt_deg: vec!["0.000".into(), "12.000".into(), "20.000".into()],
        ..grid()
    };
    sweep::write(&b, Shard::new(2, 2).unwrap(), &other, &[]).unwrap();
    let e = merge_error(&[a[0].clone(), b.clone()]);
    assert!(e.contains("are not shards of the same sweep: tilts [0.000, 10.000, 20.000] and [0.000, 12.000, 20.000]"), "{e}");

    let edited = GridSpec {
        scenarios: vec![ScenarioEntry {
            fingerprint: "ffffffffffffffff".to_string(),
            ..grid().scenarios[0].clone()
        }],
        ..grid()
    };
    sweep::write(
        &b,
        Shard::new(2, 2).unwrap(),
        &edited,
        &shard_rows(Shard::new(2, 2).unwrap()),
    )
    .unwrap();
    let e = merge_error(&[a[0].clone(), b.clone()]);
    assert!(e.contains("scenario `hall` differs"), "{e}");

    let thirds = write_shards("grid-thirds", 3);
    let e = merge_error(&[a[0].clone(), thirds[1].clone()]);
    assert!(
        e.contains("is shard 1/2 but") && e.contains("is shard 2/3"),
        "{e}"
    );
}

#[test]
fn a_shard_csv_that_lacks_or_adds_rows_is_refused() {
    let shards = write_shards("rows", 2);
    let csv = shards[0].join("sweep.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let dropped = lines.remove(2);
    assert!(dropped.starts_with("hall,10.000,0.500,"), "{dropped}");
    std::fs::write(&csv, lines.join("\n") + "\n").unwrap();
    let e = merge_error(&shards);
    assert!(
        e.contains("lacks 1 of the 3 rows of shard 1/2: hall at 10.000° tilt, 0.500 m, 0.500 m/s"),
        "{e}"
    );

    // A row of shard 2 in shard 1's CSV.
    let foreign = sweep::write_csv(&[row(0.0, 1.1)]);
    let foreign_line = foreign.lines().nth(1).unwrap();
    std::fs::write(&csv, format!("{text}{foreign_line}\n")).unwrap();
    let e = merge_error(&shards);
    assert!(
        e.contains("holds a row that is not in shard 1/2: hall at 0.000° tilt, 1.100 m"),
        "{e}"
    );

    // The same row twice.
    let first_row = text.lines().nth(1).unwrap();
    std::fs::write(&csv, format!("{text}{first_row}\n")).unwrap();
    let e = merge_error(&shards);
    assert!(e.contains("twice"), "{e}");

    // A damaged field names the file and line.
    std::fs::write(&csv, text.replacen(",900,", ",nine hundred,", 1)).unwrap();
    let e = merge_error(&shards);
    assert!(e.contains("sweep.csv:2: column `observed_cells`"), "{e}");
}

#[test]
fn a_folder_that_is_no_sweep_output_is_refused() {
    let empty = scratch("no-manifest");
    let e = merge_error(&[empty]);
    assert!(
        e.contains("has no readable shard.json")
            && e.contains("not the output of `cowcatcher sweep`"),
        "{e}"
    );
    let broken = scratch("broken-manifest");
    std::fs::write(broken.join("shard.json"), "{\"format\": 1,").unwrap();
    let e = merge_error(&[broken]);
    assert!(e.contains("shard.json"), "{e}");
    assert!(sweep::merge(&[]).is_err());
}

#[test]
fn an_earlier_sweep_s_figures_are_replaced_and_other_files_kept() {
    let dir = scratch("rewrite");
    std::fs::write(dir.join("heatmap-min_warning-gone-1.000mps.png"), b"old").unwrap();
    std::fs::write(dir.join("notes.txt"), b"mine").unwrap();
    sweep::write(&dir, Shard::WHOLE, &grid(), &all_rows()).unwrap();
    assert!(!dir.join("heatmap-min_warning-gone-1.000mps.png").exists());
    assert_eq!(std::fs::read(dir.join("notes.txt")).unwrap(), b"mine");
}
