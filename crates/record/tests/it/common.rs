//! Synthetic runs for the recording tests: the analytic hallway of
//! `map::synth`, a vehicle driving down it, and the mapper.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use map::synth::Scene;
use map::{MapConfig, Mapper};
use record::{Frame, RecordOptions, RecordTotals, Recorder, RunInfo, TextFile};
use scan::{BeamTruth, HitTruth, Motion, Mount, Pose2, Reading, Scan, StampedPose, Units, Variant};

pub const VARIANT: Variant = Variant::FOV180_RES05;

pub fn mount() -> Mount {
    Mount::from_tilt_height_deg(12.0, 1.1).unwrap()
}

/// A path in the tests' scratch directory, one per name (overwritten by
/// the next run, so scratch files do not pile up).
pub fn scratch(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("record-{name}.mcap"))
}

/// The vehicle's pose at `t`: driving along +x at 0.5 m/s from (0, 0).
pub fn pose_at(t: f64) -> Pose2 {
    Pose2::new(0.5 * t, 0.0, 0.0)
}

/// Scan `i` of the drive, with made-up truth (floor below 5 cm, else
/// obstacle `beam % 3`) and a few dazzled, invalid and no-echo values.
pub fn scan(scene: &Scene, i: u64) -> Scan {
    let t = i as f64 * VARIANT.scan_duration_s();
    let end = t + VARIANT.scan_duration_s();
    let motion = Motion {
        start: StampedPose {
            t_s: t,
            pose: pose_at(t),
        },
        end: StampedPose {
            t_s: end,
            pose: pose_at(end),
        },
    };
    let mut scan = scene.scan(VARIANT, Units::Mm, &mount(), motion, i, t);
    let rig = mount();
    for (b, beam) in scan.beams.iter_mut().enumerate() {
        if (b as u64 + i).is_multiple_of(97) {
            beam.reading = Reading::Dazzled;
        } else if (b as u64 + i).is_multiple_of(89) {
            beam.reading = Reading::Invalid;
        } else if (b as u64 + i).is_multiple_of(83) {
            beam.reading = Reading::NoEcho;
        }
        let truth = match beam.reading {
            Reading::Range(r) => {
                let p =
                    map::beam_endpoint_world(&motion.pose_at(beam.t_s), &rig, beam.angle_rad, r);
                let hit = if p.z < 0.05 {
                    HitTruth::Floor
                } else {
                    HitTruth::Obstacle(b as u32 % 3)
                };
                BeamTruth {
                    hit,
                    range_m: Some(r),
                    ..BeamTruth::default()
                }
            }
            _ => BeamTruth::default(),
        };
        scan.truth.push(truth);
    }
    scan
}

pub fn info() -> RunInfo {
    let mut info = RunInfo::new("simulation", VARIANT, Units::Mm, mount());
    info.map = Some(MapConfig::default());
    info.seed = Some(7);
    info.program = "record tests".into();
    info.scenario = Some(TextFile {
        path: "scenarios/hall.toml".into(),
        text: "name = \"hall\"\n".into(),
    });
    info.world = Some(TextFile {
        path: "worlds/hall.toml".into(),
        text: "name = \"hall\"\n".into(),
    });
    info
}

/// Records `n` scans of the drive (mapping them, with the map in the
/// frames) and returns the scans and the totals.
pub fn record_drive(path: &Path, n: u64, options: RecordOptions) -> (Vec<Scan>, RecordTotals) {
    record_drive_mapped(path, n, options, MapConfig::default())
}

/// [`record_drive`] with a map of this configuration.
pub fn record_drive_mapped(
    path: &Path,
    n: u64,
    options: RecordOptions,
    config: MapConfig,
) -> (Vec<Scan>, RecordTotals) {
    let scene = Scene::hallway_with_table();
    let mut mapper = Mapper::new(config, mount()).unwrap();
    let mut recorder = Recorder::create(path, &info(), options).unwrap();
    let mut scans = Vec::new();
    for i in 0..n {
        let s = scan(&scene, i);
        mapper.integrate(&s);
        let frame = Frame {
            grid: Some(mapper.grid()),
            true_pose: Some(s.motion.end.pose),
            ..Frame::scan(&s)
        };
        recorder.scan(&frame).unwrap();
        scans.push(s);
    }
    let report = serde_json::json!({"name": "hall", "passed": true, "scans": n});
    let totals = recorder.finish(Some(&report)).unwrap();
    (scans, totals)
}

/// Every message of a file with its channel's topic and schema name, read
/// with the `mcap` crate.
pub fn messages(path: &Path) -> Vec<(String, String, u64, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m
                .channel
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default();
            (
                m.channel.topic.clone(),
                schema,
                m.log_time,
                m.data.into_owned(),
            )
        })
        .collect()
}
