//! What the host is asked to set up: the line rate, the stream, the timing.

use scan::{Units, Variant};

use crate::frame::DEFAULT_ADDRESS;
use crate::request::{Baud, OperatingMode};

/// How the host finds the line rate.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum BaudChoice {
    /// Probe 9600, 19200, 38400 and 500000 in that order.
    Auto,
    /// Only this rate.
    Fixed(Baud),
}

/// Which measured-value stream to ask for.
///
/// Value indices are 1-based and inclusive, as on the wire (`first: 1,
/// last: 181` is the whole of a 1° scan). A scan of a subrange carries only
/// the beams sent, each at its own angle; a mean's beams carry the times of
/// the last of the scans averaged (see [`crate::Host`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum StreamKind {
    /// Mode 0x24: every full scan the line can carry.
    Full,
    /// Mode 0x2A: each interlaced partial scan, reassembled here.
    Partial,
    /// Mode 0x26: the mean of each value over `scans` consecutive full
    /// scans (2 to 250), one scan per `scans` scans (B6).
    Mean {
        /// Scans averaged.
        scans: u8,
    },
    /// Mode 0x27: values `first` to `last` of every full scan (B7).
    Subrange {
        /// The first value, 1-based.
        first: u16,
        /// The last value, 1-based, inclusive.
        last: u16,
    },
    /// Mode 0x28: the means over `scans` consecutive full scans of values
    /// `first` to `last` (BF).
    MeanSubrange {
        /// Scans averaged.
        scans: u8,
        /// The first value, 1-based.
        first: u16,
        /// The last value, 1-based, inclusive.
        last: u16,
    },
}

impl StreamKind {
    /// The operating mode that starts this stream.
    pub fn mode(self) -> OperatingMode {
        match self {
            StreamKind::Full => OperatingMode::StreamAll,
            StreamKind::Partial => OperatingMode::StreamPartial,
            StreamKind::Mean { scans } => OperatingMode::StreamMean { scans },
            StreamKind::Subrange { first, last } => OperatingMode::StreamSubrange { first, last },
            StreamKind::MeanSubrange { scans, first, last } => {
                OperatingMode::StreamMeanSubrange { scans, first, last }
            }
        }
    }

    /// How many full scans one telegram of this stream stands for.
    pub fn scans_per_telegram(self) -> u8 {
        self.mode().mean_scans().unwrap_or(1)
    }

    /// The 0-based indices of the beams each scan of this stream carries
    /// for `variant` (the subrange, or all of them).
    pub fn beams(self, variant: Variant) -> std::ops::Range<usize> {
        match self.mode().subrange() {
            Some((first, last)) => usize::from(first).saturating_sub(1)..usize::from(last),
            None => 0..variant.values(),
        }
    }
}

/// Timeouts and waits, seconds. SICK's figures are minimums; the defaults
/// are generous for a loaded host.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct HostTiming {
    /// No ACK and no reply this long after a request: send it again (SICK: ACK within 60 ms).
    pub ack_timeout_s: f64,
    /// The longest wait for a reply once sent.
    pub reply_timeout_s: f64,
    /// The longest wait for the reply to a mode change (SICK: 3 s).
    pub mode_timeout_s: f64,
    /// Wait after a NAK before repeating (SICK: at least 30 ms).
    pub nak_wait_s: f64,
    /// Sends of one request before giving up.
    pub tries: u32,
    /// Wait after switching the port's rate (drivers use 250 ms–1 s).
    pub baud_settle_s: f64,
    /// How long each probed rate gets to answer.
    pub probe_window_s: f64,
    /// The longest wait for the next scan while streaming.
    pub scan_timeout_s: f64,
    /// Silence after which an incomplete telegram is given up (SICK: a
    /// device pauses at most 14 ms inside one).
    pub silence_s: f64,
    /// Receive latency subtracted from every time (adapter, operating system).
    pub latency_s: f64,
}

impl Default for HostTiming {
    fn default() -> HostTiming {
        HostTiming {
            ack_timeout_s: 0.5,
            reply_timeout_s: 1.0,
            mode_timeout_s: 3.5,
            nak_wait_s: crate::NAK_WAIT_S,
            tries: 3,
            baud_settle_s: crate::BAUD_SWITCH_WAIT_S,
            probe_window_s: 0.4,
            scan_timeout_s: 2.0,
            silence_s: 0.02,
            latency_s: 0.0,
        }
    }
}

/// What the host sets up when it finds a device.
#[derive(Clone, Debug, PartialEq)]
pub struct HostOptions {
    /// How to find the line rate.
    pub baud: BaudChoice,
    /// A rate to switch to once found (500 kBd carries every scan).
    pub session_baud: Option<Baud>,
    /// The variant to set, if it differs.
    pub variant: Option<Variant>,
    /// The units to set, if they differ (an EEPROM write).
    pub units: Option<Units>,
    /// Real-time indices on or off, if it differs (an EEPROM write).
    pub real_time_indices: Option<bool>,
    /// Which stream to read: full, partial, mean, subrange or mean-subrange scans.
    pub stream: StreamKind,
    /// The device address (0 for a default device).
    pub address: u8,
    /// Timeouts.
    pub timing: HostTiming,
}

impl Default for HostOptions {
    fn default() -> HostOptions {
        HostOptions {
            baud: BaudChoice::Auto,
            session_baud: None,
            variant: None,
            units: None,
            real_time_indices: None,
            stream: StreamKind::Full,
            address: DEFAULT_ADDRESS,
            timing: HostTiming::default(),
        }
    }
}
