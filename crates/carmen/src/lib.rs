//! CARMEN laser logs — the text format of the Radish data-set corpus — read
//! as a stream of [`scan::Scan`]s, plain or gzipped.
//!
//! # What it reads
//!
//! A log is told gzipped or not by its content, not its name: one that
//! starts with the gzip magic (1f 8b) is decompressed as it is read, never
//! held whole. [`looks_like_carmen`] tells a log from an MCAP recording by
//! its first bytes. Lines are read one at a time:
//!
//! - `FLASER` / `RLASER` (old front and rear laser: `n r1..rn x y theta
//!   odom_x odom_y odom_theta ipc_timestamp hostname logger_timestamp`),
//!   180° from −90°: 180 or 360 beams at 1° or 0.5° without the last end,
//!   181 or 361 with it;
//! - `ROBOTLASER1` / `ROBOTLASER2` (start angle, step and maximum range
//!   given, the laser's pose with each scan);
//! - `RAWLASER1`..`RAWLASER4` (no pose: the laser takes the pose of the
//!   robot from `ODOM`, interpolated between the odometry readings before
//!   and after the scan's time, shifted by `robot_frontlaser_offset` for
//!   `RAWLASER1`);
//! - `ODOM` (lines with timestamp 0, which the corrected Radish logs write
//!   after every `FLASER` to repeat its pose, are not taken as readings);
//! - `PARAM` (every parameter kept, see [`CarmenLog::params`]);
//! - comments (`#`). `SYNC`, `TRUEPOS` and the NMEA messages are counted
//!   and passed over; any other message type (`NEFF` in the corrected
//!   Radish logs) is skipped and counted ([`CarmenLog::skipped_unknown`]).
//!
//! One laser is read ([`LaserChoice`]): by default the front one, i.e.
//! whichever of `FLASER`, `ROBOTLASER1` and `RAWLASER1` appears first.
//!
//! # Conventions
//!
//! Each laser message becomes one scan, numbered from 0, at the message's
//! IPC timestamp. CARMEN bearings are counter-clockwise from the robot's
//! heading; this project's beam angles are 0 right, π/2 ahead, π left, so a
//! beam's [`scan::Beam::angle_rad`] is its bearing + π/2, beams in
//! ascending angle. Ranges are metres as logged. A range at or beyond the
//! maximum is [`scan::Reading::NoEcho`]: for `FLASER`/`RLASER` the
//! configurable [`CarmenOptions::max_range_m`] (50 m, the Radish logs'
//! clip) or 81.83 m (the LMS 200 no-echo code other logs write), for the
//! newer messages their own `maximum_range`. The scan's motion is
//! stationary at the laser's pose. Units are labelled centimetres
//! ([`CARMEN_UNITS`]), the variant is the LMS 200 one whose angles match.
//!
//! # Limitations
//!
//! - CARMEN logs do not time beams: every beam carries the scan's time, and
//!   the pose is not interpolated over the scan.
//! - Scans that are not an LMS 200 variant (other counts or fields) are
//!   delivered with their beams at their own angles, labelled with the
//!   nearest variant ([`scan::Variant::nearest`]); a consumer that goes by the
//!   variant's angles alone will misplace them.
//! - Remissions, velocities, the robot's pose in `ROBOTLASER` and the
//!   odometry fields of `FLASER` are read past, not delivered; the rear
//!   laser's mounting (`robot_rearlaser_offset`) is not applied to
//!   `RAWLASER2`, which takes the robot's pose as it is.
//! - Extra fields at the end of a line are ignored; too few are an error.
//! - Time may step back between laser messages (other logs do): such scans
//!   are delivered as they come and counted ([`CarmenLog::time_steps_back`]).
//! - A `RAWLASER` log without `ODOM` gives its scans the origin as pose.
//!
//! ```
//! use carmen::CarmenLog;
//! use scan::{Reading, Scan, ScanSource, Variant};
//!
//! let text = "# a log\nFLASER 3 1.5 50 2.25 0.5 0.25 0 0.5 0.25 0 12.5 host 12.5\n";
//! let mut log = CarmenLog::from_reader("doc.log", text.as_bytes()).unwrap();
//! let mut scan = Scan::with_variant(Variant::FOV180_RES1, carmen::CARMEN_UNITS);
//! assert!(log.next_scan(&mut scan).unwrap());
//! assert_eq!(scan.t_s, 12.5);
//! assert_eq!(scan.beams[0].reading, Reading::Range(1.5));
//! assert_eq!(scan.beams[1].reading, Reading::NoEcho);
//! assert_eq!(scan.motion.start.pose.x, 0.5);
//! assert!(!log.next_scan(&mut scan).unwrap());
//! ```

mod beams;
mod error;
mod fields;
mod input;
mod log;
mod message;

pub use beams::CARMEN_UNITS;
pub use error::CarmenError;
pub use input::{GZIP_MAGIC, KNOWN_MESSAGES, MCAP_MAGIC, looks_like_carmen};
pub use log::{CarmenLog, CarmenOptions, LaserChoice};
pub use message::{LMS_NO_ECHO_M, LaserKind};
