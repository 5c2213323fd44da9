//! The SICK LMS 200 serial protocol, sans-IO: no I/O and no clocks, times
//! are passed in. The same types serve a host (a driver) and a device (the
//! virtual LMS 200 of `lms200-serial`), as quinn-proto does for QUIC.
//!
//! - [`crc16`] and [`Telegram`]: SICK's framing (STX, address, length, payload, CRC).
//! - [`Decoder`]: the host's streaming decoder, which takes bytes in any
//!   chunks and yields telegrams, ACK/NAK bytes and counted, located
//!   errors, resynchronising after garbage, truncation or a bad CRC.
//! - [`Request`] and [`Response`]/[`Reply`]: typed commands and replies for
//!   reset, operating modes (with the password, the four line rates, and
//!   the parameters of the mean-value and subrange streams 0x26–0x28),
//!   measured values (B0, and B6, B7, BF of those streams), status, errors,
//!   type, variant and configuration.
//! - [`MeasuredValues`], [`MeasuringMode`], [`fill_scan`], [`fill_subrange`],
//!   [`Reassembler`]: measured values to and from [`scan::Scan`] (a subrange
//!   as only its beams), interlaced partial scans put back together.
//! - [`Device`]: what a real LMS 200 answers in each state, and when each
//!   of its bytes leaves the UART.
//! - [`Host`]: the host's side as a state machine driven by `(now, bytes
//!   in)`, returning bytes out, line-rate changes and its next deadline: it
//!   probes the four rates, retries on NAK and silence, switches the rate,
//!   sets the variant and units only where they differ, starts and stops
//!   the stream (full, partial, mean, subrange or mean-subrange scans:
//!   [`StreamKind`]), numbers and times the scans, answers status, type, error
//!   and configuration queries, and counts what it saw. `lms200-serial`'s
//!   driver is a thin I/O loop around it.
//! - [`SimLine`] and [`Mirror`]: a host and a device on an in-memory line
//!   paced at the line rate on a simulated clock, so that the host is
//!   tested against the device model in milliseconds; the mirror that feeds
//!   a device the scans of a source, shared with the virtual device.
//!
//! ```
//! use lms200::{Decoder, Event, Reply, Request, Response};
//!
//! // SICK's own telegram for "request status".
//! assert_eq!(Request::Status.to_bytes().unwrap(), [0x02, 0x00, 0x01, 0x00, 0x31, 0x15, 0x12]);
//!
//! // A device's "A0, OK" as the decoder sees it, after two garbage bytes.
//! let mut decoder = Decoder::new(0x80);
//! decoder.push(&[0xFF, 0x13, 0x02, 0x80, 0x03, 0x00, 0xA0, 0x00, 0x10, 0x16, 0x0A]);
//! let telegram = decoder
//!     .drain()
//!     .find_map(|e| match e { Event::Telegram(t) => Some(t), _ => None })
//!     .unwrap();
//! let response = Response::parse(&telegram.payload).unwrap();
//! assert_eq!(response.reply, Reply::Mode { accepted: true });
//! assert_eq!(response.status, 0x10);
//! assert_eq!(decoder.stats().garbage_bytes, 2);
//! ```
//!
//! # Limitations
//!
//! - Only the operating modes 0x00, 0x24, 0x25, 0x26, 0x27, 0x28 and 0x2A
//!   are modelled; the device answers other 0x20 sub-codes with 0x92.
//! - How a real LMS 200 averages a value that was no distance in some of
//!   the scans of a mean (0x26, 0x28), and what it answers to parameters
//!   out of range, are not documented in the sources this crate follows:
//!   the device model's choices (the special code wins; A0 01) are written
//!   down at [`Device`]. Means are of consecutive blocks of NN scans.
//! - The status reply's bytes other than those LMS200.md lists are zero
//!   when the device builds it (their meaning is unverified).
//! - Real-time indices are one byte each (scan index, then telegram index),
//!   as one open-source driver reads them; unverified against hardware.
//! - The CRC is 16 bits: a corrupted telegram can pass with a probability
//!   of about 2⁻¹⁶ when its header survives; the decoder's shape check and
//!   the measured-value parser's count-versus-length check catch most of
//!   the rest.

mod averaging;
mod crc;
mod decoder;
mod device;
mod frame;
mod host;
mod mirror;
mod reply;
mod request;
mod sim_line;
mod values;

pub use crc::crc16;
pub use decoder::{Decoder, DecoderStats, Event, StreamError, StreamErrorKind};
pub use device::{Device, DeviceCounters, DeviceIdentity, DeviceSettings, DeviceTiming};
pub use frame::{
    ACK, DEFAULT_ADDRESS, FrameError, MAX_LENGTH, NAK, OVERHEAD, REPLY_ADDRESS_BIT, STX, Telegram,
    encode_frame,
};
pub use host::{
    Answer, BaudChoice, Command, Host, HostError, HostEvent, HostOptions, HostStats, HostTiming,
    MAX_QUEUED_SCANS, StreamKind, Transmit,
};
pub use mirror::Mirror;
pub use reply::{
    CONFIG_LEN, Config, ErrorEntry, Reply, ReplyError, Response, STATUS_LEN, STATUS_OK,
    StatusFields, StatusReport, plausible_reply, units_code, units_from_code, variant_of,
};
pub use request::{
    Baud, DEFAULT_PASSWORD, MEAN_SCANS, ModeCommand, ModeParamError, OperatingMode, Request,
    RequestError, UnknownBaud, ValuesRequest,
};
pub use sim_line::{LineCounters, SimLine, Tamper, garble};
pub use values::{
    MeasuredValues, MeasuringMode, Reassembler, ScanHeader, ValuesError, beam_indices, fill_scan,
    fill_subrange, turn_len, turn_of_partial, variant_for_count,
};

/// The longest a device pauses between bytes inside one telegram, seconds
/// (SICK: 14 ms). A host that has heard nothing for longer may call
/// [`Decoder::line_silent`].
pub const DEVICE_MAX_GAP_S: f64 = 14e-3;
/// The longest a host may pause between bytes inside one telegram (SICK: 6 ms).
pub const HOST_MAX_GAP_S: f64 = 6e-3;
/// A device acknowledges within this time (SICK: 60 ms).
pub const ACK_TIMEOUT_S: f64 = 60e-3;
/// A host waits at least this long after a NAK before repeating (SICK: 30 ms).
pub const NAK_WAIT_S: f64 = 30e-3;
/// A mode change (0x20) may take this long (SICK: 3 s).
pub const MODE_CHANGE_TIMEOUT_S: f64 = 3.0;
/// After a rate change acknowledged at the old rate, hosts wait this long
/// before speaking at the new one (drivers use 250 ms to 1 s).
pub const BAUD_SWITCH_WAIT_S: f64 = 0.25;
