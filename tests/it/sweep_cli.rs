//! `cowcatcher sweep` and `cowcatcher sweep merge` end to end: the known
//! trends of tilt and height, shards merged equal to the whole byte for
//! byte (run with other `--jobs`, so also the same rows whatever `--jobs`),
//! and the errors people will make.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A fresh, empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("sweep-cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn cowcatcher(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cowcatcher"))
        .args(args)
        .output()
        .expect("cowcatcher runs")
}

fn succeed(args: &[&str]) -> Output {
    let out = cowcatcher(args);
    assert!(
        out.status.success(),
        "cowcatcher {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn fail(args: &[&str]) -> String {
    let out = cowcatcher(args);
    assert!(!out.status.success(), "cowcatcher {args:?} should fail");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The CSV's rows as maps from column name to field (the sweep writes no
/// quoted fields for these scenarios).
fn rows(dir: &Path) -> Vec<HashMap<String, String>> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(str::to_string))
                .collect()
        })
        .collect()
}

fn row<'a>(
    rows: &'a [HashMap<String, String>],
    tilt: &str,
    height: &str,
) -> &'a HashMap<String, String> {
    rows.iter()
        .find(|r| r["tilt_deg"] == tilt && r["height_m"] == height)
        .unwrap_or_else(|| panic!("no row for {tilt}° at {height} m"))
}

fn ids(field: &str) -> Vec<&str> {
    field.split(';').filter(|s| !s.is_empty()).collect()
}

fn number(field: &str) -> f64 {
    field
        .parse()
        .unwrap_or_else(|_| panic!("`{field}` is not a number"))
}

/// Every file of a folder with its bytes, sorted by name.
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

fn sweep_args<'a>(
    scenario: &'a str,
    tilt: &'a str,
    height: &'a str,
    out: &'a str,
    extra: &[&'a str],
) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        scenario,
        "--tilt-deg",
        tilt,
        "--height-m",
        height,
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    args
}

#[test]
fn the_short_hallways_three_tilts_by_two_heights_whole_equals_its_two_shards_merged() {
    // The short hallway (7.5 m at 1 m/s) keeps this test quick: merging is
    // the same whatever the scenario.
    let short = repo("tests/data/sweep_hallway_short.toml");
    let short = short.to_str().unwrap();
    let whole = scratch("short-whole");
    let (one, two, merged) = (
        scratch("short-1of2"),
        scratch("short-2of2"),
        scratch("short-merged"),
    );
    let path = |p: &PathBuf| p.to_str().unwrap().to_string();
    let (whole_s, one_s, two_s, merged_s) = (path(&whole), path(&one), path(&two), path(&merged));
    // The whole with two jobs, the first shard with one: equal bytes below
    // also say that rows do not depend on `--jobs`.
    let (tilts, heights) = ("0:20:10", "0.5:1.1:0.6");
    succeed(&sweep_args(
        short,
        tilts,
        heights,
        &whole_s,
        &["--jobs", "2"],
    ));
    let shard = |n: &str, out: &str, jobs: &str| {
        succeed(&sweep_args(
            short,
            tilts,
            heights,
            out,
            &["--shard", n, "--jobs", jobs],
        ));
    };
    shard("1/2", &one_s, "1");
    shard("2/2", &two_s, "2");
    succeed(&["sweep", "merge", &two_s, &one_s, "--out", &merged_s]);

    // The merge writes exactly the whole sweep's files.
    let (whole_files, merged_files) = (files(&whole), files(&merged));
    let names: Vec<&str> = whole_files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "heatmap-detected_fraction-hallway_short-1.000mps.png",
            "heatmap-min_warning-hallway_short-1.000mps.png",
            "shard.json",
            "summary.md",
            "sweep.csv",
        ]
    );
    for ((name, a), (_, b)) in whole_files.iter().zip(&merged_files) {
        assert!(
            a == b,
            "{name} of the merged shards differs from the whole sweep's"
        );
    }
    assert_eq!(whole_files.len(), merged_files.len());
    // Each shard holds its half of the rows.
    assert_eq!((rows(&one).len(), rows(&two).len()), (3, 3));
    assert_eq!(rows(&whole).len(), 6);
}

#[test]
fn hallway_three_tilts_by_two_heights_level_mounts_miss_what_tilted_ones_catch() {
    let hallway = repo("scenarios/nist_hallway.toml");
    let whole = scratch("hallway-whole");
    succeed(&sweep_args(
        hallway.to_str().unwrap(),
        "0:20:10",
        "0.5:1.1:0.6",
        whole.to_str().unwrap(),
        &["--jobs", "2"],
    ));
    let rows = rows(&whole);
    assert_eq!(rows.len(), 6);
    let order: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["tilt_deg"].as_str(), r["height_m"].as_str()))
        .collect();
    assert_eq!(
        order,
        [
            ("0.000", "0.500"),
            ("0.000", "1.100"),
            ("10.000", "0.500"),
            ("10.000", "1.100"),
            ("20.000", "0.500"),
            ("20.000", "1.100")
        ]
    );
    // The fountain (0.68 to 0.9 m up) is above a scanner at 0.5 m and below
    // a level one at 1.1 m: only the tilted 1.1 m mounts can catch it.
    for height in ["0.500", "1.100"] {
        assert!(
            ids(&row(&rows, "0.000", height)["undetected_targets"]).contains(&"water_fountain")
        );
    }
    let caught_tilted = ["10.000", "20.000"]
        .iter()
        .filter(|t| !ids(&row(&rows, t, "1.100")["undetected_targets"]).contains(&"water_fountain"))
        .count();
    assert!(
        caught_tilted >= 1,
        "no tilted 1.1 m mount caught the fountain"
    );
    // The wastebasket (0.4 m high) is below a level scanner at 0.5 m; tilted down at 0.5 m, it is caught.
    assert!(ids(&row(&rows, "0.000", "0.500")["undetected_targets"]).contains(&"wastebasket"));
    for tilt in ["10.000", "20.000"] {
        assert!(!ids(&row(&rows, tilt, "0.500")["undetected_targets"]).contains(&"wastebasket"));
    }
    // Level mounts have no lookahead; 10° at 1.1 m looks 1.1 / tan 10° = 6.238 m ahead.
    assert_eq!(row(&rows, "0.000", "1.100")["lookahead_m"], "");
    assert_eq!(row(&rows, "10.000", "1.100")["lookahead_m"], "6.238");
    // 20° at 0.5 m: 0.5 / tan 20° = 1.374 m; the sensor sits at the front edge.
    assert_eq!(row(&rows, "20.000", "0.500")["blind_zone_m"], "1.374");

    // The heatmaps are drawn: a cell's colour for the level mount at 0.5 m
    // (fewer obstacles detected) differs from 10° at 0.5 m.
    let png = raster::read_png(&whole.join("heatmap-detected_fraction-nist_hallway-0.500mps.png"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(png.width() >= 640 && png.height() >= 400);
    let fraction = |r: &HashMap<String, String>| number(&r["detected"]) / number(&r["obstacles"]);
    let level = raster::ramp_colour(fraction(row(&rows, "0.000", "0.500")));
    let tilted = raster::ramp_colour(fraction(row(&rows, "10.000", "0.500")));
    assert_ne!(level, tilted);
    for colour in [level, tilted] {
        let n = png.pixels().filter(|p| p.0 == colour).count();
        assert!(n > 1000, "{n} pixels of {colour:?}");
    }
    let summary = std::fs::read_to_string(whole.join("summary.md")).unwrap();
    assert!(summary.contains("## nist_hallway at 0.5 m/s"), "{summary}");
    assert!(
        summary.contains("- `water_fountain` is not detected at"),
        "{summary}"
    );
}

#[test]
fn a_steep_tilt_sees_too_close_to_stop_at_speed() {
    let short = repo("tests/data/sweep_hallway_short.toml");
    let short = short.to_str().unwrap();
    let a = scratch("steep");
    // 1.5 m/s: stopping takes 1.5 · 0.5 s + 1.5² / (2 · 0.5 m/s²) = 3.0 m.
    succeed(&sweep_args(
        short,
        "12:60:24",
        "1.1",
        a.to_str().unwrap(),
        &["--speed-mps", "1.5"],
    ));
    let rows = rows(&a);
    let warning = |tilt: &str| number(&row(&rows, tilt, "1.100")["min_warning_distance_m"]);
    // Tilting more looks less far ahead: 1.1 / tan θ = 5.175, 1.514 and 0.635 m.
    for (tilt, lookahead) in [
        ("12.000", "5.175"),
        ("36.000", "1.514"),
        ("60.000", "0.635"),
    ] {
        let r = row(&rows, tilt, "1.100");
        assert_eq!(r["lookahead_m"], lookahead);
        assert_eq!(
            (r["speed_mps"].as_str(), r["stopping_distance_m"].as_str()),
            ("1.500", "3.000")
        );
        // The wastebasket's near side is 0.38 m beside the robot's lane, and
        // the scan plane reaches no farther than the lookahead ahead of the
        // sensor (which sits at the robot's front edge): no warning can be
        // longer than that, give or take a cell.
        let bound = number(lookahead).hypot(0.38) + 0.05;
        assert!(
            warning(tilt) <= bound,
            "{tilt}°: warning {} beyond {bound}",
            warning(tilt)
        );
    }
    assert!(warning("12.000") > warning("36.000") && warning("36.000") > warning("60.000"));
    // At 12° the wastebasket is caught in time, at 60° too late to stop.
    assert!(warning("12.000") >= 3.0, "{}", warning("12.000"));
    assert_eq!(row(&rows, "12.000", "1.100")["in_time"], "true");
    let steep = row(&rows, "60.000", "1.100");
    assert!(warning("60.000") < 3.0);
    assert_eq!(steep["in_time"], "false");
    assert_eq!(steep["late_targets"], "wastebasket");
}

#[test]
fn merging_an_incomplete_set_of_shards_says_which_is_missing() {
    let short = repo("tests/data/sweep_hallway_short.toml");
    let one = scratch("incomplete-1of2");
    let one_s = one.to_str().unwrap();
    succeed(&sweep_args(
        short.to_str().unwrap(),
        "0:20:20",
        "1.1",
        one_s,
        &["--shard", "1/2"],
    ));
    assert_eq!(rows(&one).len(), 1);
    let merged = scratch("incomplete-merged");
    let e = fail(&["sweep", "merge", one_s, "--out", merged.to_str().unwrap()]);
    assert!(e.contains("shard 2/2 missing; given: 1/2"), "{e}");
    let e = fail(&[
        "sweep",
        "merge",
        one_s,
        one_s,
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(e.contains("shard 1/2 is given twice"), "{e}");
    let e = fail(&["sweep", "merge", one_s, "--out", one_s]);
    assert!(e.contains("is one of the shards being merged"), "{e}");
}

#[test]
fn bad_grids_and_shards_are_refused_before_anything_runs() {
    let short = repo("tests/data/sweep_hallway_short.toml");
    let short = short.to_str().unwrap();
    let out = scratch("refused");
    let out = out.to_str().unwrap();
    let e = fail(&sweep_args(short, "0:20", "1.1", out, &[]));
    assert!(e.contains("`0:20` is not FROM:TO:STEP"), "{e}");
    let e = fail(&sweep_args(short, "0:20:10", "0", out, &[]));
    assert!(
        e.contains("--height-m") && e.contains("above the floor"),
        "{e}"
    );
    let e = fail(&sweep_args(short, "0:95:5", "1.1", out, &[]));
    assert!(e.contains("--tilt-deg") && e.contains("tilt 90"), "{e}");
    let e = fail(&sweep_args(
        short,
        "0:20:10",
        "1.1",
        out,
        &["--shard", "3/2"],
    ));
    assert!(e.contains("`3/2` is not a shard"), "{e}");
    let e = fail(&sweep_args(
        short,
        "0:20:10",
        "1.1",
        out,
        &["--speed-mps", "0"],
    ));
    assert!(e.contains("--speed-mps"), "{e}");
    let e = fail(&["sweep", short, "--tilt-deg", "0", "--height-m", "1"]);
    assert!(e.contains("--out"), "{e}");
    let e = fail(&sweep_args("no/such/scenario.toml", "0", "1", out, &[]));
    assert!(e.contains("no/such/scenario.toml"), "{e}");
    // `--shard auto` outside a batch system says what it looked for.
    let auto = |vars: &[(&str, &str)]| {
        let output = Command::new(env!("CARGO_BIN_EXE_cowcatcher"))
            .args(sweep_args(
                short,
                "0:20:10",
                "1.1",
                out,
                &["--shard", "auto"],
            ))
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .env_remove("SHARD_INDEX")
            .env_remove("SHARD_COUNT")
            .envs(vars.iter().copied())
            .output()
            .unwrap();
        assert!(!output.status.success(), "--shard auto with {vars:?}");
        String::from_utf8_lossy(&output.stderr).into_owned()
    };
    let e = auto(&[]);
    assert!(
        e.contains("found no shard") && e.contains("SLURM_ARRAY_TASK_ID"),
        "{e}"
    );
    let e = auto(&[("SHARD_INDEX", "2"), ("SHARD_COUNT", "2")]);
    assert!(e.contains("counts from 0"), "{e}");
    // Nothing was written.
    assert!(std::fs::read_dir(out).unwrap().next().is_none());
}

#[test]
fn negative_tilts_parse_as_values_not_flags() {
    // An upward tilt is a mount (if a useless one); the axis must not be
    // taken for a flag. Checked without running: the height is refused.
    let short = repo("tests/data/sweep_hallway_short.toml");
    let out = scratch("negative");
    let e = fail(&sweep_args(
        short.to_str().unwrap(),
        "-10:0:10",
        "-1",
        out.to_str().unwrap(),
        &[],
    ));
    assert!(
        e.contains("--height-m") && e.contains("above the floor"),
        "{e}"
    );
}

/// The shell script of a Kubernetes manifest's container: the block
/// scalar (`- |`) under its `args:`.
fn container_script(manifest: &str) -> String {
    let mut lines = manifest.lines().skip_while(|l| l.trim() != "args:");
    lines.next().expect("the manifest has args:");
    let start = lines.next().expect("args: has an item");
    assert_eq!(start.trim(), "- |", "args: holds one block scalar");
    let indent = start.len() - start.trim_start().len();
    lines
        .take_while(|l| l.trim().is_empty() || l.len() - l.trim_start().len() > indent)
        .map(|l| l.trim_start())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Runs `program args` with the variables `vars` set and `cowcatcher` on
/// PATH, as a batch system would.
fn run_as_batch_task(program: &str, args: &[&str], vars: &[(&str, String)]) {
    let bin_dir = Path::new(env!("CARGO_BIN_EXE_cowcatcher"))
        .parent()
        .unwrap();
    let path = std::env::join_paths(
        std::iter::once(bin_dir.to_path_buf())
            .chain(std::env::split_paths(&std::env::var_os("PATH").unwrap())),
    )
    .unwrap();
    let out = Command::new(program)
        .args(args)
        .env("PATH", path)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .env_remove("SHARD_INDEX")
        .envs(vars.iter().map(|(k, v)| (k, v)))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{program} {args:?} with {vars:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_slurm_array_and_the_kubernetes_indexed_job_merge_to_the_whole_sweep() {
    let short = repo("tests/data/sweep_hallway_short.toml");
    let (tilts, heights) = ("0:20:20", "0.5:1.1:0.6");
    let whole = scratch("cluster-whole");
    succeed(&sweep_args(
        short.to_str().unwrap(),
        tilts,
        heights,
        whole.to_str().unwrap(),
        &[],
    ));
    let grid = |dir: &Path| {
        vec![
            ("SCENARIOS", short.to_str().unwrap().to_string()),
            ("TILTS", tilts.to_string()),
            ("HEIGHTS", heights.to_string()),
            ("SWEEP_DIR", dir.to_str().unwrap().to_string()),
            ("RESULTS", dir.to_str().unwrap().to_string()),
        ]
    };
    // Slurm: an array 1-3 with its scripts run as they are.
    let slurm = scratch("cluster-slurm");
    for task in 1..=3 {
        let mut vars = grid(&slurm);
        vars.extend([
            ("SLURM_ARRAY_TASK_ID", task.to_string()),
            ("SLURM_ARRAY_TASK_MIN", "1".to_string()),
            ("SLURM_ARRAY_TASK_MAX", "3".to_string()),
            ("SLURM_ARRAY_TASK_STEP", "1".to_string()),
            ("SLURM_CPUS_PER_TASK", "1".to_string()),
        ]);
        let script = repo("docs/cluster/sweep.slurm");
        run_as_batch_task("bash", &[script.to_str().unwrap()], &vars);
    }
    let merge = repo("docs/cluster/merge.slurm");
    run_as_batch_task("bash", &[merge.to_str().unwrap()], &grid(&slurm));
    // Kubernetes: two pods of an indexed Job, then the merge Job.
    let k8s = scratch("cluster-k8s");
    let manifest = |name: &str| {
        container_script(&std::fs::read_to_string(repo(&format!("docs/cluster/{name}"))).unwrap())
    };
    let (sweep_pod, merge_pod) = (manifest("sweep-job.yaml"), manifest("merge-job.yaml"));
    assert!(sweep_pod.contains("--shard auto"), "{sweep_pod}");
    for index in 0..2 {
        let mut vars = grid(&k8s);
        vars.extend([
            ("JOB_COMPLETION_INDEX", index.to_string()),
            ("SHARD_COUNT", "2".to_string()),
        ]);
        run_as_batch_task("sh", &["-c", &sweep_pod], &vars);
    }
    run_as_batch_task("sh", &["-c", &merge_pod], &grid(&k8s));

    let expected = files(&whole);
    assert_eq!(expected.len(), 5, "the whole sweep's files");
    for merged in [slurm.join("whole"), k8s.join("whole")] {
        assert!(
            files(&merged) == expected,
            "{} differs from the whole sweep",
            merged.display()
        );
    }
    assert_eq!(
        rows(&slurm.join("shard-2")).len(),
        1,
        "shard 2/3 of 4 points"
    );
}

#[test]
fn trials_within_a_tilt_tolerance_rank_the_lower_mount_ahead_on_false_positives() {
    // A tilt off by δ puts the floor H (1 − sin θ / sin(θ + δ)) off: up
    // to ±4.3 cm from 1.1 m at ±0.5°, but only ±2 cm from 0.5 m. Tilted
    // less than the mapper believes, the scanner meets the floor further
    // out than the mapper expects, where its echo may already have faded:
    // the mapper takes the silence for missing floor (phantom drop-offs).
    // So the high mount's map holds false features in some trials and the
    // low one's far fewer, while both catch the crate in time in every
    // trial.
    let scenario = repo("tests/data/crate_ahead.toml");
    let scenario = scenario.to_str().unwrap();
    let (whole, one, two, merged) = (
        scratch("trials-whole"),
        scratch("trials-1of2"),
        scratch("trials-2of2"),
        scratch("trials-merged"),
    );
    let path = |p: &PathBuf| p.to_str().unwrap().to_string();
    let (whole_s, one_s, two_s, merged_s) = (path(&whole), path(&one), path(&two), path(&merged));
    let trials = ["--trials", "3", "--tolerance", "tilt_deg=0.5"];
    let with = |extra: &[&'static str]| [trials.as_slice(), extra].concat();
    succeed(&sweep_args(
        scenario,
        "12",
        "0.5:1.1:0.6",
        &whole_s,
        &with(&[]),
    ));
    let rows_of = rows(&whole);
    let at = |h: &str| rows_of.iter().find(|r| r["height_m"] == h).unwrap();
    let (low, high) = (at("0.500"), at("1.100"));
    for r in [low, high] {
        assert_eq!(r["trials"], "3");
        assert_eq!(r["p_all_detected"], "1.0000");
        assert_eq!(r["failing_targets"], "");
    }
    let fp = |r: &HashMap<String, String>| r["false_positive_fraction_p95"].parse::<f64>().unwrap();
    assert!(fp(high) > 0.005, "{}", fp(high));
    assert!(fp(low) < fp(high) / 2.0, "{} vs {}", fp(low), fp(high));
    // The summary ranks over the trials and says what limits each mount.
    let summary = std::fs::read_to_string(whole.join("summary.md")).unwrap();
    assert!(summary.contains("Every mount ran 3 trials"), "{summary}");
    assert!(
        summary.contains("mount tolerance tilt_deg=0.5"),
        "{summary}"
    );
    // Seeded: the shards' trials are the whole sweep's.
    succeed(&sweep_args(
        scenario,
        "12",
        "0.5:1.1:0.6",
        &one_s,
        &with(&["--shard", "1/2"]),
    ));
    succeed(&sweep_args(
        scenario,
        "12",
        "0.5:1.1:0.6",
        &two_s,
        &with(&["--shard", "2/2"]),
    ));
    succeed(&["sweep", "merge", &one_s, &two_s, "--out", &merged_s]);
    let read = |d: &PathBuf| std::fs::read_to_string(d.join("sweep.csv")).unwrap();
    assert_eq!(read(&whole), read(&merged));
    // A shard of other trials does not merge with them.
    let other = scratch("trials-other");
    let other_s = path(&other);
    succeed(&sweep_args(
        scenario,
        "12",
        "0.5:1.1:0.6",
        &other_s,
        &["--shard", "2/2"],
    ));
    let err = fail(&[
        "sweep",
        "merge",
        &one_s,
        &other_s,
        "--out",
        &path(&scratch("trials-bad")),
    ]);
    assert!(
        err.contains("3 trial(s) within tilt_deg=0.5 and 1 trial(s)"),
        "{err}"
    );
    // Without errors neither mount's map holds a false positive.
    let ideal = scratch("trials-ideal");
    succeed(&sweep_args(
        scenario,
        "12",
        "0.5:1.1:0.6",
        &path(&ideal),
        &["--ideal"],
    ));
    for r in rows(&ideal) {
        assert_eq!(r["false_positive_cells"], "0", "{r:?}");
    }
}
