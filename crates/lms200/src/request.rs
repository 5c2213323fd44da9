//! Host → device commands and the line rates.

use std::fmt;
use std::str::FromStr;

use scan::Variant;

use crate::frame::{DEFAULT_ADDRESS, FrameError, Telegram};
use crate::reply::Config;

/// The password that puts an LMS 200 into installation mode.
pub const DEFAULT_PASSWORD: [u8; 8] = *b"SICK_LMS";

/// A line rate the LMS 200 speaks.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Baud {
    /// 9600 Bd, the rate after power-on.
    B9600,
    /// 19200 Bd.
    B19200,
    /// 38400 Bd.
    B38400,
    /// 500 kBd (RS-422 only).
    B500000,
}

/// A rate the LMS 200 does not speak.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not an LMS 200 line rate; use 9600, 19200, 38400 or 500000")]
pub struct UnknownBaud(pub String);

impl Baud {
    /// Every rate, in the order a host probes them.
    pub const PROBE_ORDER: [Baud; 4] = [Baud::B9600, Baud::B19200, Baud::B38400, Baud::B500000];

    /// Bits per second.
    pub fn bits_per_second(self) -> u32 {
        match self {
            Baud::B9600 => 9600,
            Baud::B19200 => 19_200,
            Baud::B38400 => 38_400,
            Baud::B500000 => 500_000,
        }
    }

    /// The rate of `bps` bits per second, if the device speaks it.
    pub fn from_bits_per_second(bps: u32) -> Option<Baud> {
        Baud::PROBE_ORDER
            .into_iter()
            .find(|b| b.bits_per_second() == bps)
    }

    /// Seconds one byte takes on the line: 10 bits (start, 8 data, stop).
    pub fn byte_time_s(self) -> f64 {
        10.0 / f64::from(self.bits_per_second())
    }

    /// The 0x20 sub-code that switches the device to this rate.
    pub fn mode_code(self) -> u8 {
        match self {
            Baud::B38400 => 0x40,
            Baud::B19200 => 0x41,
            Baud::B9600 => 0x42,
            Baud::B500000 => 0x48,
        }
    }

    /// The rate a 0x20 sub-code switches to.
    pub fn from_mode_code(code: u8) -> Option<Baud> {
        Baud::PROBE_ORDER
            .into_iter()
            .find(|b| b.mode_code() == code)
    }

    /// The code the status reply (B1, offsets 116–117) gives for this rate.
    pub fn status_code(self) -> u16 {
        match self {
            Baud::B500000 => 0x8001,
            Baud::B38400 => 0x8019,
            Baud::B19200 => 0x8033,
            Baud::B9600 => 0x8067,
        }
    }

    /// The rate of a status-reply code.
    pub fn from_status_code(code: u16) -> Option<Baud> {
        Baud::PROBE_ORDER
            .into_iter()
            .find(|b| b.status_code() == code)
    }
}

impl fmt::Display for Baud {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.bits_per_second())
    }
}

impl FromStr for Baud {
    type Err = UnknownBaud;
    fn from_str(s: &str) -> Result<Baud, UnknownBaud> {
        s.trim()
            .parse::<u32>()
            .ok()
            .and_then(Baud::from_bits_per_second)
            .ok_or_else(|| UnknownBaud(s.to_string()))
    }
}

/// The operating modes (0x20 sub-codes) this crate models.
///
/// The mean-value and subrange streams carry their parameters, as the
/// request does (`26 NN`, `27 SS SS EE EE`, `28 NN SS SS EE EE`; value
/// indices 1-based, words little-endian); sicktoolbox's
/// `SickLMS2xx::_switchSickOperatingMode` builds the same bytes.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum OperatingMode {
    /// 0x00: installation mode, the only one that accepts configuration writes.
    Installation,
    /// 0x24: stream every full scan (B0).
    StreamAll,
    /// 0x25: measured values only on request (the default; stops a stream).
    OnRequest,
    /// 0x2A: stream each interlaced partial scan as it is measured.
    StreamPartial,
    /// 0x26 NN: stream the mean of each value over `scans` consecutive full
    /// scans (B6), one telegram per `scans` scans.
    StreamMean {
        /// Scans averaged, 2 to 250 ([`MEAN_SCANS`]).
        scans: u8,
    },
    /// 0x27 SS SS EE EE: stream values `first` to `last` of every full scan (B7).
    StreamSubrange {
        /// The first value sent, 1-based.
        first: u16,
        /// The last value sent, 1-based, inclusive.
        last: u16,
    },
    /// 0x28 NN SS SS EE EE: stream the means over `scans` consecutive full
    /// scans of values `first` to `last` (BF).
    StreamMeanSubrange {
        /// Scans averaged, 2 to 250 ([`MEAN_SCANS`]).
        scans: u8,
        /// The first value sent, 1-based.
        first: u16,
        /// The last value sent, 1-based, inclusive.
        last: u16,
    },
}

/// How many scans a mean-value stream may average (sicktoolbox's
/// `_setSickOpModeMonitorStreamMeanValues` allows 2 to 250, as LMS200.md).
pub const MEAN_SCANS: std::ops::RangeInclusive<u8> = 2..=250;

/// Why the parameters of a mean-value or subrange stream do not fit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ModeParamError {
    /// A mean over fewer than 2 or more than 250 scans.
    #[error("a mean over {0} scans; the LMS 200 averages 2 to 250")]
    Scans(u8),
    /// A subrange that is empty, starts at 0 or ends beyond the scan.
    #[error("values {first} to {last} are no range of the {values} values of {variant}")]
    Subrange {
        /// The first value asked for, 1-based.
        first: u16,
        /// The last value asked for, 1-based.
        last: u16,
        /// The values a scan of `variant` has.
        values: usize,
        /// The variant in force.
        variant: Variant,
    },
}

impl OperatingMode {
    /// The modes without parameters.
    const PLAIN: [OperatingMode; 4] = [
        OperatingMode::Installation,
        OperatingMode::StreamAll,
        OperatingMode::OnRequest,
        OperatingMode::StreamPartial,
    ];

    /// The mode's code (the 0x20 sub-code, and byte 8 of the status reply).
    pub fn code(self) -> u8 {
        match self {
            OperatingMode::Installation => 0x00,
            OperatingMode::StreamAll => 0x24,
            OperatingMode::OnRequest => 0x25,
            OperatingMode::StreamMean { .. } => 0x26,
            OperatingMode::StreamSubrange { .. } => 0x27,
            OperatingMode::StreamMeanSubrange { .. } => 0x28,
            OperatingMode::StreamPartial => 0x2A,
        }
    }

    /// The mode of a code, for the modes without parameters (the mean and
    /// subrange streams need theirs: [`OperatingMode::from_parts`]).
    pub fn from_code(code: u8) -> Option<OperatingMode> {
        OperatingMode::PLAIN.into_iter().find(|m| m.code() == code)
    }

    /// The mode of a code and its parameter bytes, as a 0x20 request
    /// carries them after the sub-code (none for installation mode, whose
    /// password is not a parameter of the mode).
    pub fn from_parts(code: u8, params: &[u8]) -> Option<OperatingMode> {
        let word = |i: usize| u16::from_le_bytes([params[i], params[i + 1]]);
        match (code, params.len()) {
            (0x26, 1) => Some(OperatingMode::StreamMean { scans: params[0] }),
            (0x27, 4) => Some(OperatingMode::StreamSubrange {
                first: word(0),
                last: word(2),
            }),
            (0x28, 5) => Some(OperatingMode::StreamMeanSubrange {
                scans: params[0],
                first: word(1),
                last: word(3),
            }),
            (_, 0) => OperatingMode::from_code(code),
            _ => None,
        }
    }

    /// True for the codes of this crate's modes (whatever their parameters).
    pub fn is_known_code(code: u8) -> bool {
        OperatingMode::from_code(code).is_some() || (0x26..=0x28).contains(&code)
    }

    /// Appends the parameter bytes after the sub-code to `out`.
    pub fn encode_params(self, out: &mut Vec<u8>) {
        out.extend(self.mean_scans());
        if let Some((first, last)) = self.subrange() {
            out.extend_from_slice(&first.to_le_bytes());
            out.extend_from_slice(&last.to_le_bytes());
        }
    }

    /// The scans a mean-value mode averages.
    pub fn mean_scans(self) -> Option<u8> {
        match self {
            OperatingMode::StreamMean { scans }
            | OperatingMode::StreamMeanSubrange { scans, .. } => Some(scans),
            _ => None,
        }
    }

    /// The values (1-based, inclusive) a subrange mode sends.
    pub fn subrange(self) -> Option<(u16, u16)> {
        match self {
            OperatingMode::StreamSubrange { first, last }
            | OperatingMode::StreamMeanSubrange { first, last, .. } => Some((first, last)),
            _ => None,
        }
    }

    /// Whether the parameters fit a device measuring `variant`: 2 to 250
    /// scans, `1 ≤ first ≤ last ≤` the variant's number of values (the checks
    /// sicktoolbox makes before it sends, in
    /// `_setSickOpModeMonitorStreamValuesSubrange` and its siblings).
    pub fn check(self, variant: Variant) -> Result<(), ModeParamError> {
        if let Some(scans) = self.mean_scans().filter(|n| !MEAN_SCANS.contains(n)) {
            return Err(ModeParamError::Scans(scans));
        }
        match self.subrange() {
            Some((first, last))
                if first == 0 || first > last || usize::from(last) > variant.values() =>
            {
                Err(ModeParamError::Subrange {
                    first,
                    last,
                    values: variant.values(),
                    variant,
                })
            }
            _ => Ok(()),
        }
    }

    /// True for the streaming modes.
    pub fn is_streaming(self) -> bool {
        self.stream_reply_code().is_some()
    }

    /// The code of the measured-value telegrams a streaming mode sends:
    /// B0 for 0x24 and 0x2A, B6 for 0x26, B7 for 0x27, BF for 0x28.
    pub fn stream_reply_code(self) -> Option<u8> {
        match self {
            OperatingMode::StreamAll | OperatingMode::StreamPartial => Some(0xB0),
            OperatingMode::StreamMean { .. } => Some(0xB6),
            OperatingMode::StreamSubrange { .. } => Some(0xB7),
            OperatingMode::StreamMeanSubrange { .. } => Some(0xBF),
            OperatingMode::Installation | OperatingMode::OnRequest => None,
        }
    }
}

impl fmt::Display for OperatingMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            OperatingMode::Installation => f.write_str("installation (0x00)"),
            OperatingMode::StreamAll => f.write_str("continuous, all scans (0x24)"),
            OperatingMode::OnRequest => f.write_str("on request (0x25)"),
            OperatingMode::StreamPartial => f.write_str("continuous, partial scans (0x2A)"),
            OperatingMode::StreamMean { scans } => {
                write!(f, "continuous, means of {scans} scans (0x26)")
            }
            OperatingMode::StreamSubrange { first, last } => {
                write!(f, "continuous, values {first} to {last} (0x27)")
            }
            OperatingMode::StreamMeanSubrange { scans, first, last } => write!(
                f,
                "continuous, means of {scans} scans of values {first} to {last} (0x28)"
            ),
        }
    }
}

/// What a 0x20 (operating mode) telegram asks for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ModeCommand {
    /// 0x00 with the 8-byte password: installation mode.
    Installation {
        /// The password sent.
        password: [u8; 8],
    },
    /// Any other mode of [`OperatingMode`] (0x24, 0x25, 0x2A, and 0x26–0x28
    /// with their parameters).
    Mode(OperatingMode),
    /// 0x40 / 0x41 / 0x42 / 0x48: a new line rate.
    Baud(Baud),
    /// Any other sub-code, with its parameters (not modelled).
    Other {
        /// The sub-code.
        code: u8,
        /// Its parameter bytes.
        params: Vec<u8>,
    },
}

/// Which measured values a 0x30 telegram asks for.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ValuesRequest {
    /// 0x01: one full scan.
    FullScan,
    /// 0x08: the current partial (interlaced) scan.
    PartialScan,
}

impl ValuesRequest {
    fn code(self) -> u8 {
        match self {
            ValuesRequest::FullScan => 0x01,
            ValuesRequest::PartialScan => 0x08,
        }
    }
}

/// A command from host to device.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Request {
    /// 0x10: reset. Answered 0x91, then 0x90 after the restart.
    Reset,
    /// 0x20: operating mode or line rate.
    OperatingMode(ModeCommand),
    /// 0x30: measured values.
    MeasuredValues(ValuesRequest),
    /// 0x31: status (answered B1).
    Status,
    /// 0x32: the error list (answered B2).
    Errors,
    /// 0x3A: the device type (answered BA).
    Type,
    /// 0x3B: the variant, as raw field width (°) and resolution (1/100°);
    /// a device answers BB 00 to combinations it lacks.
    Variant {
        /// Field of view, degrees (100 or 180).
        fov_deg: u16,
        /// Resolution, hundredths of a degree (100, 50 or 25).
        resolution_cdeg: u16,
    },
    /// 0x74: read the configuration (answered F4).
    ReadConfig,
    /// 0x77: write the configuration (answered F7; installation mode only).
    WriteConfig(Config),
}

/// Why a payload is not a request this crate knows.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RequestError {
    /// An empty payload.
    #[error("empty request")]
    Empty,
    /// A command code this crate does not model.
    #[error("unknown command {0:#04x}")]
    UnknownCommand(u8),
    /// A known command with data of the wrong length or content.
    #[error("command {command:#04x} with malformed data ({len} bytes)")]
    BadData {
        /// The command code.
        command: u8,
        /// The data length received.
        len: usize,
    },
}

impl Request {
    /// The variant command for `variant`.
    pub fn set_variant(variant: Variant) -> Request {
        Request::Variant {
            fov_deg: variant.fov().degrees(),
            resolution_cdeg: variant.resolution().centidegrees(),
        }
    }

    /// Installation mode with SICK's default password.
    pub fn installation() -> Request {
        Request::OperatingMode(ModeCommand::Installation {
            password: DEFAULT_PASSWORD,
        })
    }

    /// An operating mode (with its parameters, if it has any).
    pub fn mode(mode: OperatingMode) -> Request {
        match mode {
            OperatingMode::Installation => Request::installation(),
            other => Request::OperatingMode(ModeCommand::Mode(other)),
        }
    }

    /// A change of line rate.
    pub fn baud(baud: Baud) -> Request {
        Request::OperatingMode(ModeCommand::Baud(baud))
    }

    /// The command code.
    pub fn code(&self) -> u8 {
        match self {
            Request::Reset => 0x10,
            Request::OperatingMode(_) => 0x20,
            Request::MeasuredValues(_) => 0x30,
            Request::Status => 0x31,
            Request::Errors => 0x32,
            Request::Type => 0x3A,
            Request::Variant { .. } => 0x3B,
            Request::ReadConfig => 0x74,
            Request::WriteConfig(_) => 0x77,
        }
    }

    /// The reply code a device answers with (0x91 for a reset, whose 0x90 follows later).
    pub fn reply_code(&self) -> u8 {
        match self {
            Request::Reset => 0x91,
            other => other.code() | 0x80,
        }
    }

    /// The payload: command code and data.
    pub fn payload(&self) -> Vec<u8> {
        let mut p = vec![self.code()];
        match self {
            Request::OperatingMode(ModeCommand::Installation { password }) => {
                p.push(0x00);
                p.extend_from_slice(password);
            }
            Request::OperatingMode(ModeCommand::Mode(mode)) => {
                p.push(mode.code());
                mode.encode_params(&mut p);
            }
            Request::OperatingMode(ModeCommand::Baud(baud)) => p.push(baud.mode_code()),
            Request::OperatingMode(ModeCommand::Other { code, params }) => {
                p.push(*code);
                p.extend_from_slice(params);
            }
            Request::MeasuredValues(which) => p.push(which.code()),
            Request::Variant {
                fov_deg,
                resolution_cdeg,
            } => {
                p.extend_from_slice(&fov_deg.to_le_bytes());
                p.extend_from_slice(&resolution_cdeg.to_le_bytes());
            }
            Request::WriteConfig(config) => p.extend_from_slice(config.bytes()),
            Request::Reset
            | Request::Status
            | Request::Errors
            | Request::Type
            | Request::ReadConfig => {}
        }
        p
    }

    /// The telegram to the device at `address`.
    pub fn telegram(&self, address: u8) -> Telegram {
        Telegram::new(address, self.payload())
    }

    /// The framed bytes for the default device (address 0x00).
    pub fn to_bytes(&self) -> Result<Vec<u8>, FrameError> {
        self.telegram(DEFAULT_ADDRESS).to_bytes()
    }

    /// Parses a request payload (command code and data).
    pub fn parse(payload: &[u8]) -> Result<Request, RequestError> {
        let (&command, data) = payload.split_first().ok_or(RequestError::Empty)?;
        let bad = || RequestError::BadData {
            command,
            len: data.len(),
        };
        let no_data = |r: Request| if data.is_empty() { Ok(r) } else { Err(bad()) };
        match command {
            0x10 => no_data(Request::Reset),
            0x20 => parse_mode(data).map(Request::OperatingMode).ok_or_else(bad),
            0x30 => match data {
                [0x01] => Ok(Request::MeasuredValues(ValuesRequest::FullScan)),
                [0x08] => Ok(Request::MeasuredValues(ValuesRequest::PartialScan)),
                _ => Err(bad()),
            },
            0x31 => no_data(Request::Status),
            0x32 => no_data(Request::Errors),
            0x3A => no_data(Request::Type),
            0x3B => match data {
                [a0, a1, r0, r1] => Ok(Request::Variant {
                    fov_deg: u16::from_le_bytes([*a0, *a1]),
                    resolution_cdeg: u16::from_le_bytes([*r0, *r1]),
                }),
                _ => Err(bad()),
            },
            0x74 => no_data(Request::ReadConfig),
            0x77 => Config::from_slice(data)
                .map(Request::WriteConfig)
                .ok_or_else(bad),
            other => Err(RequestError::UnknownCommand(other)),
        }
    }
}

fn parse_mode(data: &[u8]) -> Option<ModeCommand> {
    let (&code, params) = data.split_first()?;
    if code == 0x00 {
        return Some(ModeCommand::Installation {
            password: params.try_into().ok()?,
        });
    }
    if let Some(baud) = Baud::from_mode_code(code) {
        return params.is_empty().then_some(ModeCommand::Baud(baud));
    }
    match OperatingMode::from_parts(code, params) {
        Some(mode) => Some(ModeCommand::Mode(mode)),
        None if OperatingMode::is_known_code(code) => None,
        None => Some(ModeCommand::Other {
            code,
            params: params.to_vec(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baud_codes_are_consistent() {
        for baud in Baud::PROBE_ORDER {
            assert_eq!(Baud::from_mode_code(baud.mode_code()), Some(baud));
            assert_eq!(Baud::from_status_code(baud.status_code()), Some(baud));
            assert_eq!(baud.to_string().parse::<Baud>(), Ok(baud));
        }
        // 10 bits at 38400 Bd.
        assert!((Baud::B38400.byte_time_s() - 260.416_666e-6).abs() < 1e-9);
        assert!("115200".parse::<Baud>().is_err());
    }

    #[test]
    fn stream_parameters_are_checked_against_the_variant() {
        let v = Variant::FOV100_RES1;
        let mean = |scans| OperatingMode::StreamMean { scans };
        let range = |first, last| OperatingMode::StreamSubrange { first, last };
        assert_eq!(mean(2).check(v), Ok(()));
        assert_eq!(mean(250).check(v), Ok(()));
        assert_eq!(mean(1).check(v), Err(ModeParamError::Scans(1)));
        assert_eq!(range(1, 101).check(v), Ok(()));
        assert_eq!(range(7, 7).check(v), Ok(()));
        for (first, last) in [(0, 5), (6, 5), (1, 102)] {
            let want = ModeParamError::Subrange {
                first,
                last,
                values: 101,
                variant: v,
            };
            assert_eq!(range(first, last).check(v), Err(want));
        }
        let both = OperatingMode::StreamMeanSubrange {
            scans: 251,
            first: 1,
            last: 2,
        };
        assert_eq!(both.check(v), Err(ModeParamError::Scans(251)));
        assert!(OperatingMode::StreamAll.check(v).is_ok());
    }

    #[test]
    fn malformed_requests_are_named() {
        assert_eq!(Request::parse(&[]), Err(RequestError::Empty));
        assert_eq!(
            Request::parse(&[0x99]),
            Err(RequestError::UnknownCommand(0x99))
        );
        assert_eq!(
            Request::parse(&[0x31, 0x00]),
            Err(RequestError::BadData {
                command: 0x31,
                len: 1
            })
        );
        assert_eq!(
            Request::parse(&[0x20, 0x00, b'S']),
            Err(RequestError::BadData {
                command: 0x20,
                len: 2
            })
        );
        // A mean-value mode without its NN, a subrange with one word.
        for bad in [&[0x20, 0x26][..], &[0x20, 0x27, 0x01, 0x00]] {
            assert_eq!(
                Request::parse(bad),
                Err(RequestError::BadData {
                    command: 0x20,
                    len: bad.len() - 1
                })
            );
        }
        assert_eq!(
            Request::parse(&[0x77, 0x00]),
            Err(RequestError::BadData {
                command: 0x77,
                len: 1
            })
        );
    }
}
