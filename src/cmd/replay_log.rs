//! `cowcatcher replay` of a log from elsewhere: a CARMEN log (the Radish
//! corpus's text format), a ROS 2 bag (a folder, or a bare MCAP with
//! `sensor_msgs/msg/LaserScan` in CDR) or an MCAP from another tool
//! (`foxglove.LaserScan` and `foxglove.FrameTransforms`). Its laser's scans go through the
//! mapper, posed by the log, with the same summary, JSON, figures and
//! exports as a device recording's.

use carmen::{CarmenLog, CarmenOptions};
use figures::Snapshot;
use record::{ForeignScans, RecordingInfo};
use ros2bag::{BagOptions, PoseSourceKind, Ros2Bag};
use scan::{Mount, ScanSource, UntilError};
use serde_json::{Value, json};

use super::replay::{
    Args, export_maps, json_to_stdout, map_replayed, mapped_json, mapped_summary, mapping_mount,
    recording_stem, replay_mapper, write_figures,
};

/// The height a log's laser is taken to be at when nothing says: a SICK
/// LMS on a Pioneer-class research robot, as in the Radish logs. For a
/// horizontal laser any height between the robot's step height and its
/// height maps the same walls, lethal at that height.
const ASSUMED_LASER_HEIGHT_M: f64 = 0.30;

/// Maps a CARMEN log; prints its summary and returns the JSON report.
pub fn map_carmen(args: &Args) -> anyhow::Result<Value> {
    let options = CarmenOptions {
        laser: args.laser,
        ..CarmenOptions::default()
    };
    let log = CarmenLog::open_with(&args.file, options)?;
    if log.laser().is_none() {
        let held: Vec<String> = log
            .message_counts()
            .iter()
            .map(|(kind, n)| format!("{kind} × {n}"))
            .collect();
        anyhow::bail!(
            "{} holds no scans of the {:?} laser (it holds {}): pick one with --laser",
            args.file.display(),
            args.laser,
            held.join(", ")
        );
    }
    let source = format!(
        "carmen {}",
        log.laser()
            .map_or("laser".to_string(), |l| format!("{l:?}"))
    );
    let mount = log_mount(args, None)?;
    map_log(args, log, source, mount, |log, fault| {
        json!({
            "format": "carmen",
            "lines_read": log.lines_read(),
            "messages": log.message_counts(),
            "skipped_unknown": log.skipped_unknown(),
            "time_steps_back": log.time_steps_back(),
            "ended_early": fault,
        })
    })
}

/// Maps a ROS 2 bag; prints its summary and returns the JSON report.
pub fn map_ros2(args: &Args) -> anyhow::Result<Value> {
    let mut options = BagOptions {
        scan_topic: args.scan_topic.clone(),
        odom_topic: args.odom_topic.clone(),
        laser_frame: args.laser_frame.clone(),
        ..BagOptions::default()
    };
    if let Some(base) = &args.base_frame {
        options.base_frame = base.clone();
    }
    let bag = Ros2Bag::open(&args.file, &options)?;
    let source = format!("ros2 {}", bag.scan_topic());
    let mount = log_mount(args, bag.mount())?;
    map_log(args, bag, source, mount, |bag, fault| {
        let poses = match bag.pose_source() {
            PoseSourceKind::Odometry { topic } => format!("odometry {topic}"),
            PoseSourceKind::Tf => format!("/tf, {} in {}", options.base_frame, bag.fixed_frame()),
        };
        json!({
            "format": "ros2",
            "files": bag.files().iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            "scan_topic": bag.scan_topic(),
            "laser_frame": bag.laser_frame(),
            "poses": poses,
            "mount_from_tf_static": bag.mount().is_some(),
            "poses_extrapolated": bag.poses_extrapolated(),
            "time_steps_back": bag.time_steps_back(),
            "ended_early": fault,
        })
    })
}

/// Maps an MCAP from another tool (`foxglove.LaserScan` posed by
/// `foxglove.FrameTransforms`); prints its summary and returns the JSON
/// report.
pub fn map_foxglove(args: &Args) -> anyhow::Result<Value> {
    let base = args.base_frame.as_deref().unwrap_or("base_link");
    let scans = ForeignScans::open(&args.file, args.scan_topic.as_deref(), base)?;
    let source = format!("foxglove {}", scans.topic());
    let mount = log_mount(args, scans.mount())?;
    map_log(args, scans, source, mount, |scans, fault| {
        json!({
            "format": "foxglove",
            "scan_topic": scans.topic(),
            "poses": format!("{base} in {}", scans.fixed_frame()),
            "mount_from_transforms": scans.mount().is_some(),
            "ended_early": fault,
        })
    })
}

/// Maps `log`'s scans for a laser on `mount`: a log cut short (a
/// truncated file, a malformed line) is mapped up to the scan before the
/// fault, which is reported, not fatal. `log_json` says what the log held
/// beside its scans.
fn map_log<S: ScanSource>(
    args: &Args,
    log: S,
    source: String,
    mount: Mount,
    log_json: impl FnOnce(&S, Option<String>) -> Value,
) -> anyhow::Result<Value> {
    let (variant, units) = log.format();
    let info = RecordingInfo {
        source: Some(source),
        variant: Some(variant),
        units: Some(units),
        ..RecordingInfo::default()
    };
    let mapper = replay_mapper(map::MapConfig::default(), mount, args)?;
    let mut log = UntilError::new(log);
    // A log's stamps are its own clock's, already the wall clock's.
    let mapped = map_replayed(args, &mut log, &args.file, mapper, None)?;
    let fault = log.error().map(|e| with_causes(e));
    if let Some(fault) = &fault {
        eprintln!(
            "warning: {fault}; mapped the {} scans before it",
            mapped.scans
        );
    }
    export_maps(mapped.mapper.grid(), args)?;
    if let (Some(dir), Some(last_scan)) = (&args.render, &mapped.last_scan) {
        let label = recording_stem(&args.file);
        let snapshot = Snapshot::of_mapper(&label, &mapped.mapper, last_scan, None, None);
        write_figures(&snapshot, dir, &args.file)?;
    }
    let text = mapped_summary(&mapped, &args.file, &info, &mount);
    if json_to_stdout(args) {
        eprint!("{text}");
    } else {
        print!("{text}");
    }
    let mut report = mapped_json(&mapped, &args.file, &info, None);
    report["map"]["whole"] = json!(mapped.mapper.grid().keeps_whole_map());
    report["log"] = log_json(log.inner(), fault);
    Ok(report)
}

/// The mount to map a log with: the log's own (`from_log`, a ROS 2 bag's
/// /tf_static), else the one given, else a horizontal laser at
/// [`ASSUMED_LASER_HEIGHT_M`].
fn log_mount(args: &Args, from_log: Option<Mount>) -> anyhow::Result<Mount> {
    mapping_mount(args, from_log, || {
        eprintln!(
            "note: {} does not say how its laser is mounted: mapping it level at {ASSUMED_LASER_HEIGHT_M:.2} m \
             (a horizontal laser maps walls at its own height; set --tilt-deg and --height-m)",
            args.file.display()
        );
        Ok(Mount::from_tilt_height_deg(0.0, ASSUMED_LASER_HEIGHT_M)?)
    })
}

/// An error and the errors beneath it, as one line.
fn with_causes(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        text.push_str(": ");
        text.push_str(&c.to_string());
        cause = c.source();
    }
    text
}
