//! What the host is asked to set up: the line rate, the stream, the timing.

use scan::{Units, Variant};

use crate::frame::DEFAULT_ADDRESS;
use crate::request::Baud;

/// How the host finds the line rate.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum BaudChoice {
    /// Probe 9600, 19200, 38400 and 500000 in that order.
    Auto,
    /// Only this rate.
    Fixed(Baud),
}

/// Which measured-value stream to ask for.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum StreamKind {
    /// Mode 0x24: every full scan the line can carry.
    Full,
    /// Mode 0x2A: each interlaced partial scan, reassembled here.
    Partial,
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
    /// Full scans or partial scans.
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
