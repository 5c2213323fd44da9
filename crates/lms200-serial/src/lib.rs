//! The SICK LMS 200 on a serial line, on top of the sans-IO [`lms200`]
//! crate:
//!
//! - [`Lms200`], the host driver on the `serialport` crate: a thin I/O loop
//!   around the sans-IO [`lms200::Host`], which finds a device left at any
//!   rate (probing 9600, 19200, 38400 and 500000 Bd with `20 25` and a
//!   status request), stops a running stream, sets the variant and units
//!   only where they differ (a configuration write costs the device an
//!   EEPROM cycle), optionally switches to a faster rate, and streams scans
//!   with receive-time stamps: full scans, interlaced partial scans, means
//!   of NN scans, a subrange of values or the means of one
//!   ([`StreamKind`], in [`DriverOptions::stream`]). The loop reads the port with timeouts up to
//!   the host's next deadline, feeds it bytes and the clock, writes what it
//!   returns and sets the port's rate when told. It implements
//!   [`scan::ScanSource`]; a pulled cable, a silent device or a device at a
//!   rate it cannot find is a typed [`DriverError`], never a hang.
//! - [`VirtualLms200`] and [`spawn`], a virtual LMS 200 on a
//!   pseudo-terminal that serves any [`scan::ConfigurableSource`] with the
//!   device model of `lms200` (and its [`lms200::Mirror`]), pacing its bytes
//!   at the line rate and its scans at the mirror's rate. To run a host and
//!   a device without a terminal, in simulated time, see [`lms200::SimLine`].
//! - [`RoomSource`], a deterministic synthetic room to serve until a
//!   scenario does.
//!
//! ```
//! use lms200_serial::{DriverOptions, Lms200, RoomSource, VirtualOptions, spawn};
//! use lms200::{Baud, DeviceSettings};
//! use scan::{Scan, ScanSource, Units, Variant};
//!
//! // A device a previous host left at 500 kBd.
//! let options = VirtualOptions {
//!     settings: DeviceSettings { baud: Baud::B500000, ..DeviceSettings::default() },
//!     ..VirtualOptions::default()
//! };
//! let room = RoomSource::new(7, Variant::FOV180_RES05, Units::Mm);
//! let device = spawn(room, options).unwrap();
//!
//! let path = device.path().to_str().unwrap();
//! let mut lms = Lms200::open(path, DriverOptions::default()).unwrap();
//! assert_eq!(lms.baud(), Baud::B500000);
//! let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
//! assert!(lms.next_scan(&mut scan).unwrap());
//! assert_eq!(scan.beams.len(), 361);
//! ```
//!
//! # Limitations
//!
//! - The scan times are estimates from the receive time (see
//!   [`lms200::Host`]): any latency between the line and
//!   the read adds to them unless [`HostTiming::latency_s`] says how much.
//! - A mean of NN scans (0x26, 0x28) has one time per beam, that of the
//!   last of its scans; the virtual device averages as `lms200`'s device
//!   model does, a choice where SICK's documents are silent (see
//!   [`lms200::Device`]).
//! - The virtual device's pacing is as good as the operating system's
//!   sleeps: bytes never arrive faster than the line rate (give or take
//!   [`lms200::DeviceTiming::max_lag_s`]), but on a loaded machine they can
//!   arrive later. A late telegram delays the next scan; only when the
//!   device's thread falls behind by more than a whole telegram is a scan
//!   dropped (the 500 kBd benchmark loses about 1 in 1000 on a busy 2-core
//!   machine).
//! - A host that cannot set its port's rate needs
//!   [`VirtualOptions::check_host_rate`] off.
//! - SICK's 16-bit checksum cannot see two flipped bits on one diagonal
//!   (bit j of byte k and bit j + 1 of byte k + 1); such a telegram is
//!   valid for every receiver, this one included.

mod driver;
mod room;
mod virtual_device;

pub use driver::{
    BaudChoice, DriverError, DriverOptions, DriverStats, HostTiming, Lms200, StreamKind,
    TelegramTap,
};
pub use room::RoomSource;
pub use virtual_device::{
    RunningDevice, Snapshot, VirtualError, VirtualLms200, VirtualOptions, spawn,
};
