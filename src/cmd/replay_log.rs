//! `cowcatcher replay LOG` for a CARMEN log: its laser's scans through the
//! mapper, posed by the log, and the same summary, JSON, figures and
//! map_server export as a device recording's.

use anyhow::Context as _;
use carmen::CarmenLog;
use figures::Snapshot;
use record::{MappedReplay, RecordingInfo};
use scan::{Mount, ScanSource, UntilError};
use serde_json::{Value, json};

use super::replay::{
    Args, export_maps, json_to_stdout, mapped_json, mapped_summary, recording_stem, replay_mapper,
    write_figures,
};

/// The height a log's laser is taken to be at when nothing says: a SICK
/// LMS on a Pioneer-class research robot, as in the Radish logs. For a
/// horizontal laser any height between the robot's step height and its
/// height maps the same walls, lethal at that height.
const ASSUMED_LASER_HEIGHT_M: f64 = 0.30;

/// Maps a CARMEN log; prints its summary and returns the JSON report. A
/// log cut short (a truncated gzip stream, a malformed line) is mapped up
/// to the scan before the fault, which is reported, not fatal.
pub fn map_carmen(args: &Args) -> anyhow::Result<Value> {
    let log = CarmenLog::open(&args.file)?;
    let mount = log_mount(args)?;
    let (variant, units) = log.format();
    let info = RecordingInfo {
        source: Some(format!(
            "carmen {}",
            log.laser()
                .map_or("laser".to_string(), |l| format!("{l:?}"))
        )),
        variant: Some(variant),
        units: Some(units),
        ..RecordingInfo::default()
    };
    let mapper = replay_mapper(map::MapConfig::default(), mount, args)?;
    let mut source = UntilError::new(log);
    let mapped = MappedReplay::map_source(&mut source, &args.file, mapper)?;
    let fault = source.error().map(|e| e.to_string());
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
    report["log"] = log_json(source.inner(), fault);
    Ok(report)
}

/// The mount to map the log with: the one given, else a horizontal laser
/// at [`ASSUMED_LASER_HEIGHT_M`] (CARMEN logs do not say how high).
fn log_mount(args: &Args) -> anyhow::Result<Mount> {
    match args.tilt_deg.zip(args.height_m) {
        Some((tilt, height)) => Mount::from_tilt_height_deg(tilt, height)
            .with_context(|| format!("--tilt-deg {tilt} --height-m {height}")),
        None => {
            eprintln!(
                "note: {} does not say how its laser is mounted: mapping it level at {ASSUMED_LASER_HEIGHT_M:.2} m \
                 (a horizontal laser maps walls at its own height; set --tilt-deg and --height-m)",
                args.file.display()
            );
            Ok(Mount::from_tilt_height_deg(0.0, ASSUMED_LASER_HEIGHT_M)?)
        }
    }
}

/// What the log held beside its scans, for the JSON report.
fn log_json(log: &CarmenLog, fault: Option<String>) -> Value {
    json!({
        "format": "carmen",
        "lines_read": log.lines_read(),
        "messages": log.message_counts(),
        "skipped_unknown": log.skipped_unknown(),
        "time_steps_back": log.time_steps_back(),
        "ended_early": fault,
    })
}
