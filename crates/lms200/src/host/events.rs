//! What the host hands its caller: line actions, commands, answers, events
//! and counts.

use std::time::Duration;

use crate::decoder::DecoderStats;
use crate::reply::{Config, ErrorEntry, StatusReport};
use crate::request::Baud;

use super::HostError;
#[cfg(doc)]
use super::{Host, HostOptions};

/// What the host has counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HostStats {
    /// The decoder's counts (bytes, telegrams, errors by kind).
    pub decoder: DecoderStats,
    /// Scans delivered.
    pub scans: u64,
    /// Measured-value telegrams with a good CRC that did not fit the
    /// configured variant or units or the stream asked for (its scans
    /// averaged, its subrange), or did not decode.
    pub rejected: u64,
    /// Partial sets discarded for a missing turn.
    pub partial_sets_discarded: u64,
    /// Requests sent again (no answer, or NAK).
    pub retries: u64,
    /// Scans dropped because [`MAX_QUEUED_SCANS`] were waiting to be taken.
    pub scans_unread: u64,
}

/// The most scans the host keeps for [`Host::poll_scan`]; older ones are
/// dropped (and counted in [`HostStats::scans_unread`]).
pub const MAX_QUEUED_SCANS: usize = 64;

/// What the host asks of the line, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Transmit {
    /// Write these bytes.
    Write(Vec<u8>),
    /// Set the port to this rate, and drop what it received at the old one.
    SetBaud(Baud),
}

/// What the host can be asked once [`HostEvent::Ready`].
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Command {
    /// The status report (0x31).
    Status,
    /// The type string (0x3A).
    Type,
    /// The error list (0x32).
    Errors,
    /// The configuration block (0x74).
    ReadConfig,
    /// Start the stream [`HostOptions::stream`] asks for.
    StartStream,
    /// Stop streaming (mode 0x25).
    StopStream,
}

/// The outcome of a [`Command`].
#[derive(Clone, Debug, PartialEq)]
pub enum Answer {
    /// The status report.
    Status(Box<StatusReport>),
    /// The type string.
    Type(String),
    /// The error list.
    Errors(Vec<ErrorEntry>),
    /// The configuration block.
    Config(Config),
    /// The stream runs: scans follow through [`Host::poll_scan`].
    StreamStarted,
    /// The stream has stopped.
    StreamStopped,
}

/// What happened.
#[derive(Clone, Debug, PartialEq)]
pub enum HostEvent {
    /// The device was found and set up as the options say.
    Ready,
    /// A command's outcome.
    Answer(Answer),
    /// Finding the device, a command or the stream failed.
    Failed(HostError),
    /// A telegram taken off the line, as it came (STX to CRC, the CRC
    /// good), with the time of the input that completed it. Only with
    /// [`Host::report_telegrams`].
    Telegram {
        /// When it was received.
        at: Duration,
        /// Its bytes.
        bytes: Vec<u8>,
    },
}
