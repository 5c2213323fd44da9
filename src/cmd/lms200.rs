//! `cowcatcher lms200`: the LMS 200 on a serial line. `serve` runs a
//! virtual LMS 200 on a pseudo-terminal, `dump` reads scans from a device,
//! `status` prints what a device says of itself.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::Context;
use lms200::{Baud, DeviceSettings, OperatingMode};
use lms200_serial::{
    BaudChoice, DriverOptions, Lms200, RoomSource, StreamKind, VirtualLms200, VirtualOptions,
};
use odom::OdomPublisher;
use onboard::VirtualRobot;
use scan::{ConfigurableSource, Reading, Scan, ScanSource, Units, Variant};
use scenario::{Scenario, ScenarioStream};
use serde_json::json;

/// The subcommands of `cowcatcher lms200`.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Serve a virtual LMS 200 on a pseudo-terminal until interrupted.
    ///
    /// Prints the terminal's path; any LMS 200 software can open it. The
    /// device starts as a real one powers on (9600 Bd, on request,
    /// 180°/0.5°, mm) unless told otherwise, paces its bytes at its line
    /// rate and its scans at the mirror's rate. Set the host's port to the
    /// device's rate (or pass --ignore-host-rate).
    ///
    /// The scans come from the simulator driving a scenario (by default
    /// the bundled NIST hallway): the robot drives the scenario's path and
    /// then stands at its end, scanning, until the device is stopped. With
    /// --room it serves a synthetic room instead (walls around the sensor
    /// that drift slowly, a doorway, now and then a dazzled beam).
    Serve(ServeArgs),
    /// Read scans from an LMS 200 and print them.
    Dump(DumpArgs),
    /// Record scans from an LMS 200, with its raw telegrams, to an MCAP file
    /// (`--record OUT.mcap`; replay it with `cowcatcher replay`).
    Record(DumpArgs),
    /// Print what an LMS 200 says of itself: type, version, variant, units,
    /// rate, operating mode and errors.
    Status(StatusArgs),
}

/// Arguments of `cowcatcher lms200 serve`.
#[derive(clap::Args)]
pub struct ServeArgs {
    /// The scenario whose simulated scans to serve (default: the bundled
    /// scenarios/nist_hallway.toml).
    #[arg(long, conflicts_with = "room")]
    pub scenario: Option<PathBuf>,
    /// Serve a synthetic room instead of a simulated scenario.
    #[arg(long)]
    pub room: bool,
    /// Also make a symbolic link to the terminal at this path.
    #[arg(long)]
    pub link: Option<PathBuf>,
    /// The line rate the device starts at (a previous host may have left it anywhere).
    #[arg(long, default_value = "9600")]
    pub baud: Baud,
    /// The variant it starts with.
    #[arg(long, default_value = "180/0.5")]
    pub variant: Variant,
    /// The units it starts with.
    #[arg(long, default_value = "mm")]
    pub units: Units,
    /// Start streaming (mode 0x24), as a device a host left streaming.
    #[arg(long)]
    pub streaming: bool,
    /// The synthetic room's seed (with --room).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Understand the host at any port rate. By default a host whose port
    /// is at another rate than the device's hears garbage and is not heard,
    /// as on a real line.
    #[arg(long)]
    pub ignore_host_rate: bool,
    /// Publish the virtual robot's odometry (with the scenario's odometry
    /// errors) as JSON lines: tcp://HOST:PORT serves every client that
    /// connects, udp://HOST:PORT sends datagrams there. Stamped with this
    /// host's wall clock, the clock the scans are read on, and with the
    /// scenario's own clock (scenario_t_s) for a judge.
    #[arg(
        long,
        value_name = "tcp://HOST:PORT|udp://HOST:PORT",
        conflicts_with = "room"
    )]
    pub odom_out: Option<odom::FeedSpec>,
    /// Odometry samples a second (with --odom-out).
    #[arg(long, value_name = "HZ", default_value_t = 50.0, requires = "odom_out")]
    pub odom_rate_hz: f64,
}

/// A line rate, or `auto` to probe for it.
#[derive(Clone, Copy, Debug)]
pub struct BaudArg(BaudChoice);

impl BaudArg {
    /// How the driver finds the rate.
    pub fn choice(self) -> BaudChoice {
        self.0
    }
}

impl std::str::FromStr for BaudArg {
    type Err = lms200::UnknownBaud;
    fn from_str(s: &str) -> Result<BaudArg, Self::Err> {
        if s.trim() == "auto" {
            return Ok(BaudArg(BaudChoice::Auto));
        }
        s.parse().map(|b| BaudArg(BaudChoice::Fixed(b)))
    }
}

/// Where the LMS 200 is and how to set it up: the options `dump`,
/// `record` and `map` share.
#[derive(clap::Args)]
pub struct DeviceArgs {
    /// The serial port, e.g. /dev/ttyUSB0.
    #[arg(long)]
    pub port: String,
    /// The rate to find the device at: auto (probe 9600, 19200, 38400, 500000) or one of them.
    #[arg(long, default_value = "auto")]
    pub baud: BaudArg,
    /// Switch the device to this rate once found (500000 carries every scan).
    #[arg(long)]
    pub session_baud: Option<Baud>,
    /// Set this variant if the device has another (field°/resolution°).
    #[arg(long)]
    pub variant: Option<Variant>,
    /// Set these units if the device has others (an EEPROM write).
    #[arg(long)]
    pub units: Option<Units>,
}

/// Arguments of `cowcatcher lms200 dump`.
#[derive(clap::Args)]
pub struct DumpArgs {
    #[command(flatten)]
    pub device: DeviceArgs,
    /// How many scans to read.
    #[arg(long)]
    pub scans: u64,
    /// Stream interlaced partial scans (mode 0x2A) and reassemble them.
    #[arg(long, conflicts_with_all = ["mean", "subrange"])]
    pub partial: bool,
    /// Stream the mean of each value over N consecutive scans (mode 0x26,
    /// N = 2..250; with --subrange, mode 0x28): one scan every N.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(2..=250))]
    pub mean: Option<u8>,
    /// Stream only values A to B of each scan (1-based, inclusive, as on
    /// the wire: 1:361 is the whole 180°/0.5° scan; mode 0x27).
    #[arg(long, value_name = "A:B")]
    pub subrange: Option<Subrange>,
    /// One JSON object per line instead of a summary.
    #[arg(long)]
    pub jsonl: bool,
    #[command(flatten)]
    pub recording: super::recording::DeviceRecordArgs,
}

/// Values A to B of a scan, 1-based and inclusive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Subrange {
    /// The first value.
    pub first: u16,
    /// The last value.
    pub last: u16,
}

impl std::str::FromStr for Subrange {
    type Err = String;
    fn from_str(s: &str) -> Result<Subrange, String> {
        let bad = || format!("`{s}`: expected A:B, the first and last value (1-based), e.g. 1:181");
        let (a, b) = s.split_once(':').ok_or_else(bad)?;
        let first: u16 = a.trim().parse().map_err(|_| bad())?;
        let last: u16 = b.trim().parse().map_err(|_| bad())?;
        if first == 0 || last < first {
            return Err(format!(
                "`{s}`: values count from 1 and the last must not come before the first"
            ));
        }
        Ok(Subrange { first, last })
    }
}

/// The stream `dump` asks for.
fn stream_kind(args: &DumpArgs) -> StreamKind {
    match (args.partial, args.mean, args.subrange) {
        (true, _, _) => StreamKind::Partial,
        (false, Some(scans), None) => StreamKind::Mean { scans },
        (false, None, Some(r)) => StreamKind::Subrange {
            first: r.first,
            last: r.last,
        },
        (false, Some(scans), Some(r)) => StreamKind::MeanSubrange {
            scans,
            first: r.first,
            last: r.last,
        },
        (false, None, None) => StreamKind::Full,
    }
}

/// Arguments of `cowcatcher lms200 status`.
#[derive(clap::Args)]
pub struct StatusArgs {
    /// The serial port.
    #[arg(long)]
    pub port: String,
    /// The rate to find the device at (auto or a rate).
    #[arg(long, default_value = "auto")]
    pub baud: BaudArg,
}

/// Runs `cowcatcher lms200 …`.
pub fn run(command: Command) -> anyhow::Result<ExitCode> {
    match command {
        Command::Serve(args) if args.room => serve_with(
            RoomSource::new(args.seed, args.variant, args.units),
            &args,
            |_| {},
        ),
        Command::Serve(args) => serve_robot(&args),
        Command::Dump(args) => dump(&args, true),
        Command::Record(args) => {
            anyhow::ensure!(
                args.recording.record.is_some(),
                "lms200 record needs --record OUT.mcap"
            );
            dump(&args, false)
        }
        Command::Status(args) => status(&args),
    }
}

/// The scans `serve` serves: the simulator driving the scenario named by
/// `--scenario`, or the bundled NIST hallway.
pub fn serve_source(args: &ServeArgs) -> anyhow::Result<ScenarioStream> {
    let path = args
        .scenario
        .clone()
        .unwrap_or_else(|| super::run::bundled_scenarios_dir().join("nist_hallway.toml"));
    let scenario = Scenario::load(&path)?;
    eprintln!("serving the simulated scans of {}", path.display());
    Ok(ScenarioStream::new(&scenario, args.variant, args.units)?)
}

/// Serves the scenario's virtual robot: parked at the path's start until a
/// host starts a stream, then driving it; with --odom-out, publishing its
/// odometry.
fn serve_robot(args: &ServeArgs) -> anyhow::Result<ExitCode> {
    let robot = VirtualRobot::new(serve_source(args)?);
    let handle = robot.handle();
    let stop_odometry = Arc::new(AtomicBool::new(false));
    let publisher = match &args.odom_out {
        Some(spec) => {
            anyhow::ensure!(
                args.odom_rate_hz.is_finite()
                    && args.odom_rate_hz > 0.0
                    && args.odom_rate_hz <= 1000.0,
                "--odom-rate-hz {} must be between 0 and 1000",
                args.odom_rate_hz
            );
            let publisher = OdomPublisher::open(spec)
                .with_context(|| format!("publishing odometry to {spec}"))?;
            eprintln!("odometry to {spec} (at {})", publisher.local_addr());
            let period = Duration::from_secs_f64(1.0 / args.odom_rate_hz);
            Some(
                robot
                    .odometry()
                    .publish(publisher, period, Arc::clone(&stop_odometry)),
            )
        }
        None => None,
    };
    let result = serve_with(robot, args, move |snapshot| {
        let streaming = !matches!(
            snapshot.mode,
            OperatingMode::OnRequest | OperatingMode::Installation
        );
        handle.device_state(snapshot.clock_s, streaming);
    });
    stop_odometry.store(true, Ordering::Relaxed);
    if let Some(thread) = publisher
        && let Ok(publisher) = thread.join()
    {
        eprintln!("published {} odometry samples", publisher.sent());
    }
    result
}

/// Serves `source` on a new pseudo-terminal until interrupted; `watch`
/// sees the device's state every loop.
pub fn serve_with<S>(
    source: S,
    args: &ServeArgs,
    watch: impl FnMut(&lms200_serial::Snapshot),
) -> anyhow::Result<ExitCode>
where
    S: ConfigurableSource + Send + 'static,
{
    let mut config = lms200::Config::default();
    config.set_units(args.units);
    let options = VirtualOptions {
        settings: DeviceSettings {
            baud: args.baud,
            variant: args.variant,
            config,
            mode: if args.streaming {
                OperatingMode::StreamAll
            } else {
                OperatingMode::OnRequest
            },
            ..DeviceSettings::default()
        },
        check_host_rate: !args.ignore_host_rate,
        ..VirtualOptions::default()
    };
    let mut device = VirtualLms200::new(source, options).context("starting the virtual LMS 200")?;
    let path = device.path().to_path_buf();
    if let Some(link) = &args.link {
        make_link(&path, link)?;
    }
    println!("{}", path.display());
    std::io::stdout().flush()?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = Arc::clone(&stop);
        ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed))
            .context("installing the interrupt handler")?;
    }
    let result = device.run(&stop, watch);
    if let Some(link) = &args.link {
        let _ = std::fs::remove_file(link);
    }
    let last = result.context("serving the virtual LMS 200")?;
    let c = last.counters;
    eprintln!(
        "served {} requests, {} scan telegrams ({} scans dropped by the line), {} bytes; ended at {} Bd in mode {}",
        c.requests, c.scan_telegrams, c.scans_dropped, last.device_bytes_sent, last.baud, last.mode
    );
    Ok(ExitCode::SUCCESS)
}

/// A symbolic link at `link` to `target`, replacing an old link (never a file).
fn make_link(target: &Path, link: &Path) -> anyhow::Result<()> {
    if let Ok(meta) = std::fs::symlink_metadata(link) {
        anyhow::ensure!(
            meta.file_type().is_symlink(),
            "{} exists and is not a symbolic link",
            link.display()
        );
        std::fs::remove_file(link).with_context(|| format!("removing {}", link.display()))?;
    }
    std::os::unix::fs::symlink(target, link)
        .with_context(|| format!("linking {} to {}", link.display(), target.display()))
}

/// Reads the scans, printing them when `print` says so, and records them
/// with --record.
fn dump(args: &DumpArgs, print: bool) -> anyhow::Result<ExitCode> {
    let options = DriverOptions {
        baud: args.device.baud.0,
        session_baud: args.device.session_baud,
        variant: args.device.variant,
        units: args.device.units,
        stream: stream_kind(args),
        ..DriverOptions::default()
    };
    let (pending, tap) = args.recording.tap()?;
    let port = &args.device.port;
    let mut lms = Lms200::open_tapped(port, options, tap)
        .with_context(|| format!("opening the LMS 200 on {port}"))?;
    let program = super::recording::program();
    let mut recording = pending.map(|p| p.start(&lms, &program)).transpose()?;
    let (variant, units) = lms.format();
    let mut scan = Scan::with_variant(variant, units);
    let mut out = std::io::stdout().lock();
    for _ in 0..args.scans {
        lms.next_scan(&mut scan).context("reading a scan")?;
        if let Some(recording) = &mut recording {
            recording.scan(&scan)?;
        }
        if !print {
            continue;
        }
        if args.jsonl {
            writeln!(out, "{}", serde_json::to_string(&scan_json(&scan))?)?;
        } else {
            writeln!(out, "{}", summary(&scan))?;
        }
    }
    let stats = lms.stats();
    let d = stats.decoder;
    eprintln!(
        "{} scans at {} Bd; {} bytes, {} telegrams, {} garbage bytes, {} bad CRCs, {} truncated, {} rejected",
        stats.scans,
        lms.baud(),
        d.bytes,
        d.telegrams,
        d.garbage_bytes,
        d.bad_crcs,
        d.truncated,
        stats.rejected
    );
    for error in lms.recent_errors() {
        eprintln!("  {error}");
    }
    if let Some(recording) = recording {
        let path = recording.path().to_path_buf();
        let totals = recording.finish(&lms)?;
        eprintln!("recorded {}", totals.describe(&path));
    }
    Ok(ExitCode::SUCCESS)
}

/// The fields of `cowcatcher scan --json`, plus the scan's number.
fn scan_json(scan: &Scan) -> serde_json::Value {
    let r6 = |x: f64| (x * 1e6).round() / 1e6;
    json!({
        "index": scan.index,
        "variant": scan.variant.to_string(),
        "units": scan.units.to_string(),
        "angles_deg": scan.beams.iter().map(|b| r6(b.angle_rad.to_degrees())).collect::<Vec<_>>(),
        "ranges_m": scan.beams.iter().map(|b| b.reading.range_m()).collect::<Vec<_>>(),
        "status": scan.beams.iter().map(|b| b.reading.status()).collect::<Vec<_>>(),
        "t_s": scan.beams.iter().map(|b| r6(b.t_s)).collect::<Vec<_>>(),
    })
}

/// One readable line per scan.
fn summary(scan: &Scan) -> String {
    let count = |f: fn(&Reading) -> bool| scan.beams.iter().filter(|b| f(&b.reading)).count();
    let ranges: Vec<f64> = scan
        .beams
        .iter()
        .filter_map(|b| b.reading.range_m())
        .collect();
    let min = ranges.iter().copied().fold(f64::INFINITY, f64::min);
    let max = ranges.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let ahead = scan
        .beams
        .iter()
        .min_by(|a, b| {
            let d = |x: f64| (x - std::f64::consts::FRAC_PI_2).abs();
            d(a.angle_rad).total_cmp(&d(b.angle_rad))
        })
        .map_or("-".to_string(), |b| match b.reading {
            Reading::Range(r) => format!("{r:.3} m"),
            other => other.status().to_string(),
        });
    format!(
        "scan {:>6}  t {:>10.4} s  {} {}  {} beams: {} ok, {} no echo, {} dazzled, {} invalid  range {} .. {}  ahead {}",
        scan.index,
        scan.t_s,
        scan.variant,
        scan.units,
        scan.beams.len(),
        count(|r| matches!(r, Reading::Range(_))),
        count(|r| *r == Reading::NoEcho),
        count(|r| *r == Reading::Dazzled),
        count(|r| *r == Reading::Invalid),
        if ranges.is_empty() {
            "-".to_string()
        } else {
            format!("{min:.3} m")
        },
        if ranges.is_empty() {
            "-".to_string()
        } else {
            format!("{max:.3} m")
        },
        ahead
    )
}

/// The name of a stream mode whose parameters the status does not carry.
fn stream_mode_name(code: u8) -> Option<String> {
    let name = match code {
        0x26 => "streaming means (0x26)",
        0x27 => "streaming a subrange (0x27)",
        0x28 => "streaming means of a subrange (0x28)",
        _ => return None,
    };
    Some(name.to_string())
}

fn status(args: &StatusArgs) -> anyhow::Result<ExitCode> {
    let options = DriverOptions {
        baud: args.baud.0,
        ..DriverOptions::default()
    };
    let mut lms = Lms200::open(&args.port, options)
        .with_context(|| format!("opening the LMS 200 on {}", args.port))?;
    let kind = lms.device_type().context("asking for the type")?;
    let report = lms.status().context("asking for the status")?;
    let errors = lms.errors().context("asking for the error list")?;
    let fields = report.fields();
    let or_code =
        |known: Option<String>, code: u32| known.unwrap_or_else(|| format!("unknown ({code:#x})"));
    println!("type:             {kind}");
    println!("software version: {}", report.software_version());
    println!(
        "variant:          {}",
        or_code(
            report.variant().map(|v| v.to_string()),
            u32::from(fields.fov_deg) << 16 | u32::from(fields.resolution_cdeg)
        )
    );
    println!(
        "units:            {}",
        or_code(
            report.units().map(|u| u.to_string()),
            u32::from(fields.units_code)
        )
    );
    println!(
        "rate:             {} (answering at {} Bd)",
        or_code(
            report.baud().map(|b| format!("{b} Bd")),
            u32::from(fields.baud_code)
        ),
        lms.baud()
    );
    println!(
        "operating mode:   {}",
        or_code(
            report
                .operating_mode()
                .map(|m| m.to_string())
                .or_else(|| stream_mode_name(fields.operating_mode)),
            u32::from(fields.operating_mode)
        )
    );
    println!(
        "device status:    {}",
        if report.is_faulty() { "fault" } else { "ok" }
    );
    if errors.is_empty() {
        println!("errors:           none");
    } else {
        let list: Vec<String> = errors
            .iter()
            .map(|e| format!("type {} number {}", e.kind, e.number))
            .collect();
        println!("errors:           {}", list.join("; "));
    }
    Ok(ExitCode::SUCCESS)
}
