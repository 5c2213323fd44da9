//! `cowcatcher render` and `cowcatcher run --figures` end to end: the
//! figures of the bundled hallway come out as pictures of the requested
//! size, in several colours, none filling the frame.
//!
//! Without a wgpu adapter the program fails with "no wgpu adapter": the
//! tests then fail when `CI` is set and otherwise print "SKIPPED" and pass.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Output;

use crate::common::cowcatcher;
use render::{Palette, Rgba8, RgbaImage};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cowcatcher-render-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// True when the program ran; false when it found no adapter outside CI
/// (after saying so). Panics on any other failure, and on a missing
/// adapter under CI.
fn rendered(out: &Output) -> bool {
    let stderr = String::from_utf8_lossy(&out.stderr);
    if !out.status.success() && stderr.contains("no wgpu adapter") {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but there is no wgpu adapter: {stderr}"
        );
        let _ = writeln!(
            std::io::stderr(),
            "SKIPPED: no wgpu adapter; install mesa-vulkan-drivers to run the figure tests ({stderr})"
        );
        return false;
    }
    assert!(out.status.success(), "{stderr}");
    true
}

/// Pixels per colour, most frequent first.
fn histogram(img: &RgbaImage) -> Vec<(Rgba8, usize)> {
    let mut counts: HashMap<Rgba8, usize> = HashMap::new();
    for p in img.pixels() {
        *counts.entry(p.0).or_default() += 1;
    }
    let mut counts: Vec<_> = counts.into_iter().collect();
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    counts
}

/// A picture: the size asked for, no colour over 80 % of it, at least
/// four colours covering 0.1 % or more each (not just anti-aliasing).
fn assert_picture(path: &Path, size: (u32, u32)) -> RgbaImage {
    let img = raster::read_png(path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(img.dimensions(), size, "{}", path.display());
    let total = (size.0 * size.1) as usize;
    let colours = histogram(&img);
    let (top, n) = colours[0];
    assert!(
        n * 5 < total * 4,
        "{}: {top:?} fills {n} of {total} pixels",
        path.display()
    );
    let visible = colours.iter().filter(|(_, n)| n * 1000 >= total).count();
    assert!(
        visible >= 4,
        "{}: only {visible} colours cover 0.1 % each: {:?}",
        path.display(),
        &colours[..colours.len().min(8)]
    );
    img
}

fn count(img: &RgbaImage, colour: Rgba8) -> usize {
    img.pixels().filter(|p| p.0 == colour).count()
}

const SIZE: (u32, u32) = (800, 450);

#[test]
fn the_three_views_of_the_bundled_hallway_are_pictures() {
    let dir = scratch("views");
    let palette = Palette::default();
    for view in ["top", "3d", "scan"] {
        let path = dir.join(format!("{view}.png"));
        let out = cowcatcher()
            .args([
                "render",
                "scenarios/nist_hallway.toml",
                "--view",
                view,
                "--at-s",
                "6",
            ])
            .args(["--size", "800x450", "--out"])
            .arg(&path)
            .output()
            .unwrap();
        if !rendered(&out) {
            return;
        }
        let said = String::from_utf8_lossy(&out.stdout);
        assert!(
            said.contains(&format!("the {view} view of nist_hallway")),
            "{said}"
        );
        let img = assert_picture(&path, SIZE);
        match view {
            "top" => {
                // The robot at the centre. The 16 m window fills the
                // height less the margins: (450 − 32) / 16 = 26 px/m.
                // After 6 s the 2 m wide hallway's floor is seen for
                // metres ahead (1.5 m² is 1000 px); most of the window,
                // (16 · 26)² = 173 000 px, is unknown.
                assert_eq!(img.get_pixel(SIZE.0 / 2, SIZE.1 / 2).0, palette.robot);
                let floor = count(&img, palette.floor);
                assert!(floor > 1000, "{floor} floor pixels");
                let unknown = count(&img, palette.unknown);
                assert!(unknown > 173_000 / 3, "{unknown} unknown pixels");
            }
            "3d" => {
                // Sky above the map's far edge (faces are lit, so only
                // the background keeps a palette colour exactly).
                assert!(count(&img, palette.sky) > 1000);
            }
            _ => {
                // 361 echoes from the floor and the walls, dots a few
                // pixels across.
                assert!(count(&img, palette.plot_point) > 361);
            }
        }
    }
}

#[test]
fn run_with_figures_writes_each_scenarios_three_figures() {
    let dir = scratch("run");
    let out = cowcatcher()
        .args([
            "run",
            "tests/data/short_hallway.toml",
            "--quiet",
            "--figures",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    if !rendered(&out) {
        return;
    }
    for view in ["top", "3d", "scan"] {
        assert_picture(&dir.join(format!("short_hallway-{view}.png")), (1600, 900));
    }
}

#[test]
fn bad_views_and_sizes_are_refused_by_name() {
    for (args, says) in [
        (["--view", "side", "--size", "10x10"], "side"),
        (["--view", "top", "--size", "0x10"], "0x10"),
    ] {
        let out = cowcatcher()
            .args(["render", "scenarios/nist_hallway.toml"])
            .args(args)
            .args(["--out", "never.png"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(says), "{stderr}");
    }
    assert!(
        !Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("never.png")
            .exists()
    );
}

#[test]
fn the_3d_camera_can_be_placed_and_a_camera_under_the_floor_is_refused() {
    let dir = scratch("camera");
    let render = |name: &str, camera: &[&str]| {
        let path = dir.join(name);
        let out = cowcatcher()
            .args(["render", "tests/data/short_hallway.toml", "--view", "3d"])
            .args(["--size", "400x300", "--out"])
            .arg(&path)
            .args(camera)
            .output()
            .unwrap();
        (path, out)
    };
    let (default, out) = render("default.png", &[]);
    if !rendered(&out) {
        return;
    }
    let (beside, out) = render(
        "beside.png",
        &[
            "--camera-back-m",
            "-1",
            "--camera-left-m",
            "-4",
            "--camera-up-m",
            "2",
        ],
    );
    assert!(rendered(&out));
    let (a, b) = (
        assert_picture(&default, (400, 300)),
        assert_picture(&beside, (400, 300)),
    );
    let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(
        differing > 400 * 300 / 4,
        "only {differing} pixels moved with the camera"
    );

    let (never, out) = render("never.png", &["--camera-up-m", "-1"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--camera") && stderr.contains("above the floor"),
        "{stderr}"
    );
    assert!(!never.exists());
}
