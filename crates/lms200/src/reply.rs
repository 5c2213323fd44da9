//! Device → host replies: the typed replies, the status report (B1), the
//! configuration block (74/77), the error list.

use scan::{Units, Variant};

use crate::frame::{FrameError, REPLY_ADDRESS_BIT, Telegram};
use crate::request::{Baud, OperatingMode};
use crate::values::{MeasuredValues, MeasuringMode, ValuesError};

/// The status byte a healthy device ends every reply with.
pub const STATUS_OK: u8 = 0x10;
/// Bytes in the configuration block of 0x74 / 0x77.
pub const CONFIG_LEN: usize = 34;
/// Data bytes of a status reply (B1), between the code and the status byte.
pub const STATUS_LEN: usize = 152;

/// The 34-byte configuration block (read with 0x74, written with 0x77).
///
/// Offsets (after the command byte): 0–1 blanking (cm), 2 stop threshold,
/// 3 peak threshold, 4 availability bits (bit 1: append real-time scan and
/// telegram indices to measured values), 5 measuring mode, 6 units (00 cm,
/// 01 mm); the rest is kept as it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Config([u8; CONFIG_LEN]);

/// Availability bit 1: measured values carry real-time indices.
const REAL_TIME_INDICES: u8 = 0x02;

impl Default for Config {
    /// All zero (8 m / 80 m measuring mode 00, no blanking, no indices)
    /// but for units in millimetres, as an LMS 200 ships.
    fn default() -> Config {
        let mut bytes = [0; CONFIG_LEN];
        bytes[6] = 0x01;
        Config(bytes)
    }
}

impl Config {
    /// A block from its bytes.
    pub fn from_bytes(bytes: [u8; CONFIG_LEN]) -> Config {
        Config(bytes)
    }

    /// A block from a slice of exactly [`CONFIG_LEN`] bytes.
    pub fn from_slice(bytes: &[u8]) -> Option<Config> {
        bytes.try_into().ok().map(Config)
    }

    /// The raw bytes.
    pub fn bytes(&self) -> &[u8; CONFIG_LEN] {
        &self.0
    }

    /// Blanking in cm (bytes 0–1).
    pub fn blanking_cm(&self) -> u16 {
        u16::from_le_bytes([self.0[0], self.0[1]])
    }

    /// The availability byte (4).
    pub fn availability(&self) -> u8 {
        self.0[4]
    }

    /// True when measured values carry real-time indices (availability bit 1).
    pub fn real_time_indices(&self) -> bool {
        self.0[4] & REAL_TIME_INDICES != 0
    }

    /// Sets or clears availability bit 1.
    pub fn set_real_time_indices(&mut self, on: bool) {
        if on {
            self.0[4] |= REAL_TIME_INDICES;
        } else {
            self.0[4] &= !REAL_TIME_INDICES;
        }
    }

    /// The measuring-mode byte (5).
    pub fn measuring_mode_code(&self) -> u8 {
        self.0[5]
    }

    /// The measuring mode, if this crate knows it.
    pub fn measuring_mode(&self) -> Option<MeasuringMode> {
        MeasuringMode::from_code(self.0[5])
    }

    /// Sets the measuring mode.
    pub fn set_measuring_mode(&mut self, mode: MeasuringMode) {
        self.0[5] = mode.code();
    }

    /// The units (byte 6: 00 cm, 01 mm), `None` for another value.
    pub fn units(&self) -> Option<Units> {
        units_from_code(self.0[6])
    }

    /// Sets the units.
    pub fn set_units(&mut self, units: Units) {
        self.0[6] = units_code(units);
    }
}

/// The units byte of the configuration and the status reply.
pub fn units_code(units: Units) -> u8 {
    match units {
        Units::Cm => 0x00,
        Units::Mm => 0x01,
    }
}

/// The units of a units byte.
pub fn units_from_code(code: u8) -> Option<Units> {
    match code {
        0x00 => Some(Units::Cm),
        0x01 => Some(Units::Mm),
        _ => None,
    }
}

/// The status report (B1): 152 data bytes.
///
/// Offsets are counted from the reply code at 0, as in LMS200.md (so data
/// byte `k` is offset `k + 1`): 1–7 software version (ASCII); 8 operating
/// mode; 9 status (non-zero is a fault); 18 variant; 107–108 scan angle (°);
/// 109–110 resolution (1/100°); 116–117 baud code; 120 address; 122 units
/// (0 cm, 1 mm). Every other byte is kept as received; a device built with
/// [`StatusReport::new`] sends them as zeros (their meaning is unverified).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StatusReport([u8; STATUS_LEN]);

/// The fields of a status report that this crate knows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StatusFields {
    /// Software version, 7 ASCII bytes (offsets 1–7).
    pub software_version: [u8; 7],
    /// Operating-mode code (offset 8).
    pub operating_mode: u8,
    /// Status, non-zero for a fault (offset 9).
    pub fault: u8,
    /// Device variant byte (offset 18); 0 for a standard device.
    pub device_variant: u8,
    /// Scan angle in degrees (offsets 107–108).
    pub fov_deg: u16,
    /// Resolution in 1/100° (offsets 109–110).
    pub resolution_cdeg: u16,
    /// Baud code (offsets 116–117).
    pub baud_code: u16,
    /// Device address (offset 120).
    pub address: u8,
    /// Units code, 0 cm, 1 mm (offset 122).
    pub units_code: u8,
}

impl StatusReport {
    /// A report with these fields and zeros everywhere else.
    pub fn new(fields: &StatusFields) -> StatusReport {
        let mut b = [0u8; STATUS_LEN];
        let mut put = |offset: usize, bytes: &[u8]| {
            b[offset - 1..offset - 1 + bytes.len()].copy_from_slice(bytes);
        };
        put(1, &fields.software_version);
        put(8, &[fields.operating_mode]);
        put(9, &[fields.fault]);
        put(18, &[fields.device_variant]);
        put(107, &fields.fov_deg.to_le_bytes());
        put(109, &fields.resolution_cdeg.to_le_bytes());
        put(116, &fields.baud_code.to_le_bytes());
        put(120, &[fields.address]);
        put(122, &[fields.units_code]);
        StatusReport(b)
    }

    /// A report from its 152 data bytes.
    pub fn from_slice(bytes: &[u8]) -> Option<StatusReport> {
        bytes.try_into().ok().map(StatusReport)
    }

    /// The 152 data bytes.
    pub fn bytes(&self) -> &[u8; STATUS_LEN] {
        &self.0
    }

    fn at(&self, offset: usize) -> u8 {
        self.0[offset - 1]
    }

    fn word_at(&self, offset: usize) -> u16 {
        u16::from_le_bytes([self.at(offset), self.at(offset + 1)])
    }

    /// The known fields.
    pub fn fields(&self) -> StatusFields {
        let mut software_version = [0; 7];
        software_version.copy_from_slice(&self.0[0..7]);
        StatusFields {
            software_version,
            operating_mode: self.at(8),
            fault: self.at(9),
            device_variant: self.at(18),
            fov_deg: self.word_at(107),
            resolution_cdeg: self.word_at(109),
            baud_code: self.word_at(116),
            address: self.at(120),
            units_code: self.at(122),
        }
    }

    /// The software version as text.
    pub fn software_version(&self) -> String {
        String::from_utf8_lossy(&self.0[0..7]).trim().to_string()
    }

    /// The operating mode, if this crate knows its code and the mode has no
    /// parameters: the mean-value and subrange modes (0x26–0x28) give
    /// `None`, since the status carries their code but not their parameters
    /// (the code is in [`StatusFields::operating_mode`]).
    pub fn operating_mode(&self) -> Option<OperatingMode> {
        OperatingMode::from_code(self.at(8))
    }

    /// True when the device reports a fault (offset 9 non-zero).
    pub fn is_faulty(&self) -> bool {
        self.at(9) != 0
    }

    /// The variant in force, if it is one the LMS 200 offers.
    pub fn variant(&self) -> Option<Variant> {
        variant_of(self.word_at(107), self.word_at(109))
    }

    /// The line rate the device reports.
    pub fn baud(&self) -> Option<Baud> {
        Baud::from_status_code(self.word_at(116))
    }

    /// The units in force.
    pub fn units(&self) -> Option<Units> {
        units_from_code(self.at(122))
    }

    /// The device's address.
    pub fn address(&self) -> u8 {
        self.at(120)
    }
}

/// The variant of a field width in degrees and a step in 1/100°.
pub fn variant_of(fov_deg: u16, resolution_cdeg: u16) -> Option<Variant> {
    let fov = scan::Fov::from_degrees(fov_deg)?;
    let resolution = scan::Resolution::from_centidegrees(resolution_cdeg)?;
    Variant::new(fov, resolution)
}

/// One entry of the error list (B2).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct ErrorEntry {
    /// Error type (class).
    pub kind: u8,
    /// Error number.
    pub number: u8,
}

/// A reply telegram's content.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reply {
    /// 0x90: the power-on message, ASCII type and version.
    PowerOn(String),
    /// 0x91: reset acknowledged.
    ResetAck,
    /// 0x92: the command is not allowed now.
    NotAllowed,
    /// 0xA0: operating-mode change accepted (data 00) or refused (01).
    Mode {
        /// True for 00.
        accepted: bool,
    },
    /// 0xB0: measured values.
    MeasuredValues(MeasuredValues),
    /// 0xB6 (mode 0x26): the mean of each value over `scans` scans. Data:
    /// NN, then count word, values and indices as in B0 (sicktoolbox's
    /// `_parseSickScanProfileB6`).
    MeanValues {
        /// Scans averaged (NN).
        scans: u8,
        /// The means, all values of the variant.
        values: MeasuredValues,
    },
    /// 0xB7 (mode 0x27): values `first` to `last` of one scan. Data: SS SS,
    /// EE EE, then count word (its partial-scan bits as in B0), values and
    /// indices (sicktoolbox's `_parseSickScanProfileB7`).
    SubrangeValues {
        /// The first value sent, 1-based (SS SS).
        first: u16,
        /// The last value sent, 1-based, inclusive (EE EE).
        last: u16,
        /// The values.
        values: MeasuredValues,
    },
    /// 0xBF (mode 0x28): the means over `scans` scans of values `first` to
    /// `last`. Data: NN, SS SS, EE EE, then count word, values and indices
    /// (sicktoolbox's `_parseSickScanProfileBF`).
    MeanSubrangeValues {
        /// Scans averaged (NN).
        scans: u8,
        /// The first value sent, 1-based (SS SS).
        first: u16,
        /// The last value sent, 1-based, inclusive (EE EE).
        last: u16,
        /// The means.
        values: MeasuredValues,
    },
    /// 0xB1: the status report.
    Status(Box<StatusReport>),
    /// 0xB2: the error list, empty when there are no errors.
    Errors(Vec<ErrorEntry>),
    /// 0xBA: the device type, e.g. `LMS200;30106`.
    Type(String),
    /// 0xBB: variant change accepted (01) or refused (00), with the variant in force.
    Variant {
        /// True for 01.
        accepted: bool,
        /// Field width in force, degrees.
        fov_deg: u16,
        /// Resolution in force, 1/100°.
        resolution_cdeg: u16,
    },
    /// 0xF4: the configuration block.
    Config(Config),
    /// 0xF7: configuration written (01) or refused (00), with the block as applied.
    ConfigWritten {
        /// True for 01.
        accepted: bool,
        /// The configuration in force afterwards.
        config: Config,
    },
}

/// A reply and the status byte it ended with.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Response {
    /// What the device said.
    pub reply: Reply,
    /// The status byte (0x10 when all is well).
    pub status: u8,
}

/// Why a telegram is not a reply this crate understands.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ReplyError {
    /// A reply code this crate does not model.
    #[error("unknown reply code {0:#04x}")]
    UnknownCode(u8),
    /// A known code with data of the wrong length or content.
    #[error("reply {code:#04x} with malformed data ({len} bytes)")]
    BadData {
        /// The reply code.
        code: u8,
        /// The payload length.
        len: usize,
    },
    /// Measured values that do not decode.
    #[error("measured values: {0}")]
    Values(#[from] ValuesError),
    /// A telegram that is not even framed right.
    #[error(transparent)]
    Frame(#[from] FrameError),
}

impl Reply {
    /// The reply code.
    pub fn code(&self) -> u8 {
        match self {
            Reply::PowerOn(_) => 0x90,
            Reply::ResetAck => 0x91,
            Reply::NotAllowed => 0x92,
            Reply::Mode { .. } => 0xA0,
            Reply::MeasuredValues(_) => 0xB0,
            Reply::MeanValues { .. } => 0xB6,
            Reply::SubrangeValues { .. } => 0xB7,
            Reply::MeanSubrangeValues { .. } => 0xBF,
            Reply::Status(_) => 0xB1,
            Reply::Errors(_) => 0xB2,
            Reply::Type(_) => 0xBA,
            Reply::Variant { .. } => 0xBB,
            Reply::Config(_) => 0xF4,
            Reply::ConfigWritten { .. } => 0xF7,
        }
    }

    /// The measured values a B0, B6, B7 or BF reply carries.
    pub fn measured_values(&self) -> Option<&MeasuredValues> {
        match self {
            Reply::MeasuredValues(values)
            | Reply::MeanValues { values, .. }
            | Reply::SubrangeValues { values, .. }
            | Reply::MeanSubrangeValues { values, .. } => Some(values),
            _ => None,
        }
    }

    /// The operating mode whose stream a measured-value reply belongs to
    /// (0x24 for B0, which 0x2A shares, and on-request mode for a reply
    /// that carries no measured values). The header of B6, B7 and BF is
    /// the parameters of its mode, byte for byte.
    pub fn stream_mode(&self) -> OperatingMode {
        match *self {
            Reply::MeasuredValues(_) => OperatingMode::StreamAll,
            Reply::MeanValues { scans, .. } => OperatingMode::StreamMean { scans },
            Reply::SubrangeValues { first, last, .. } => {
                OperatingMode::StreamSubrange { first, last }
            }
            Reply::MeanSubrangeValues {
                scans, first, last, ..
            } => OperatingMode::StreamMeanSubrange { scans, first, last },
            _ => OperatingMode::OnRequest,
        }
    }

    /// The measured-value reply of `mode`'s stream with `values`: B6, B7 or
    /// BF for the mean and subrange modes, B0 for 0x24 and 0x2A; `None` for
    /// a mode that does not stream.
    pub fn stream_values(mode: OperatingMode, values: MeasuredValues) -> Option<Reply> {
        Some(match mode {
            OperatingMode::StreamMean { scans } => Reply::MeanValues { scans, values },
            OperatingMode::StreamSubrange { first, last } => Reply::SubrangeValues {
                first,
                last,
                values,
            },
            OperatingMode::StreamMeanSubrange { scans, first, last } => Reply::MeanSubrangeValues {
                scans,
                first,
                last,
                values,
            },
            OperatingMode::StreamAll | OperatingMode::StreamPartial => {
                Reply::MeasuredValues(values)
            }
            OperatingMode::Installation | OperatingMode::OnRequest => return None,
        })
    }

    fn encode_data(&self, out: &mut Vec<u8>) {
        match self {
            Reply::PowerOn(text) | Reply::Type(text) => out.extend_from_slice(text.as_bytes()),
            Reply::ResetAck | Reply::NotAllowed => {}
            Reply::Mode { accepted } => out.push(if *accepted { 0x00 } else { 0x01 }),
            Reply::MeasuredValues(values) => values.encode(out),
            Reply::MeanValues { .. }
            | Reply::SubrangeValues { .. }
            | Reply::MeanSubrangeValues { .. } => {
                self.stream_mode().encode_params(out);
                if let Some(values) = self.measured_values() {
                    values.encode(out);
                }
            }
            Reply::Status(report) => out.extend_from_slice(report.bytes()),
            Reply::Errors(list) => {
                for e in list {
                    out.push(e.kind);
                    out.push(e.number);
                }
            }
            Reply::Variant {
                accepted,
                fov_deg,
                resolution_cdeg,
            } => {
                out.push(u8::from(*accepted));
                out.extend_from_slice(&fov_deg.to_le_bytes());
                out.extend_from_slice(&resolution_cdeg.to_le_bytes());
            }
            Reply::Config(config) => out.extend_from_slice(config.bytes()),
            Reply::ConfigWritten { accepted, config } => {
                out.push(u8::from(*accepted));
                out.extend_from_slice(config.bytes());
            }
        }
    }
}

impl Response {
    /// A reply with the normal status byte.
    pub fn ok(reply: Reply) -> Response {
        Response {
            reply,
            status: STATUS_OK,
        }
    }

    /// The payload: code, data, status.
    pub fn payload(&self) -> Vec<u8> {
        let mut out = vec![self.reply.code()];
        self.reply.encode_data(&mut out);
        out.push(self.status);
        out
    }

    /// The telegram from the device at `device_address`.
    pub fn telegram(&self, device_address: u8) -> Telegram {
        Telegram::new(device_address | REPLY_ADDRESS_BIT, self.payload())
    }

    /// Appends the framed telegram from the device at `device_address` to `out`.
    pub fn encode(&self, device_address: u8, out: &mut Vec<u8>) -> Result<(), FrameError> {
        self.telegram(device_address).encode(out)
    }

    /// Parses a reply payload (code, data, status).
    pub fn parse(payload: &[u8]) -> Result<Response, ReplyError> {
        let code = payload.first().copied().unwrap_or(0);
        let bad = || ReplyError::BadData {
            code,
            len: payload.len(),
        };
        if payload.len() < 2 {
            return Err(bad());
        }
        let status = payload[payload.len() - 1];
        let data = &payload[1..payload.len() - 1];
        let text = || String::from_utf8_lossy(data).into_owned();
        let reply = match code {
            0x90 => Reply::PowerOn(text()),
            0x91 if data.is_empty() => Reply::ResetAck,
            0x92 if data.is_empty() => Reply::NotAllowed,
            0xA0 => match data {
                [0x00] => Reply::Mode { accepted: true },
                [0x01] => Reply::Mode { accepted: false },
                _ => return Err(bad()),
            },
            0xB0 => Reply::MeasuredValues(MeasuredValues::parse(data)?),
            0xB6 | 0xB7 | 0xBF => {
                let (mode, values) = stream_header(code, data).ok_or_else(bad)?;
                Reply::stream_values(mode, MeasuredValues::parse(values)?).ok_or_else(bad)?
            }
            0xB1 => Reply::Status(Box::new(StatusReport::from_slice(data).ok_or_else(bad)?)),
            0xB2 if data.len().is_multiple_of(2) => Reply::Errors(
                data.chunks_exact(2)
                    .map(|p| ErrorEntry {
                        kind: p[0],
                        number: p[1],
                    })
                    .collect(),
            ),
            0xBA => Reply::Type(text()),
            0xBB => match data {
                [ok @ (0x00 | 0x01), a0, a1, r0, r1] => Reply::Variant {
                    accepted: *ok == 0x01,
                    fov_deg: u16::from_le_bytes([*a0, *a1]),
                    resolution_cdeg: u16::from_le_bytes([*r0, *r1]),
                },
                _ => return Err(bad()),
            },
            0xF4 => Reply::Config(Config::from_slice(data).ok_or_else(bad)?),
            0xF7 => match data.split_first() {
                Some((ok @ (0x00 | 0x01), rest)) => Reply::ConfigWritten {
                    accepted: *ok == 0x01,
                    config: Config::from_slice(rest).ok_or_else(bad)?,
                },
                _ => return Err(bad()),
            },
            0x91 | 0x92 | 0xB2 => return Err(bad()),
            other => return Err(ReplyError::UnknownCode(other)),
        };
        Ok(Response { reply, status })
    }

    /// Parses a whole framed reply.
    pub fn parse_frame(bytes: &[u8]) -> Result<Response, ReplyError> {
        let telegram = Telegram::parse(bytes)?;
        Response::parse(&telegram.payload)
    }
}

/// The mode whose parameters head a B6, B7 or BF reply's data, and the
/// data after them (count word onwards).
fn stream_header(code: u8, data: &[u8]) -> Option<(OperatingMode, &[u8])> {
    let (mode_code, len) = match code {
        0xB6 => (0x26, 1),
        0xB7 => (0x27, 4),
        0xBF => (0x28, 5),
        _ => return None,
    };
    let (header, rest) = data.split_at_checked(len)?;
    Some((OperatingMode::from_parts(mode_code, header)?, rest))
}

/// True when a payload (code … status) has the length its reply code
/// always has: 91/92 two bytes, A0 three, BB seven, B1 154, F4 36, F7 37,
/// B2 an even number of data bytes, B0 a count word that agrees with the
/// length, and so B6, B7 and BF after their headers. Unknown codes pass
/// (the CRC alone vouches for them).
pub fn plausible_reply(payload: &[u8]) -> bool {
    let len = payload.len();
    match payload.first() {
        Some(0x91 | 0x92) => len == 2,
        Some(0xA0) => len == 3,
        Some(0xBB) => len == 7,
        Some(0xB1) => len == STATUS_LEN + 2,
        Some(0xF4) => len == CONFIG_LEN + 2,
        Some(0xF7) => len == CONFIG_LEN + 3,
        Some(0xB2) => len >= 2 && len.is_multiple_of(2),
        Some(0xB0) => MeasuredValues::length_agrees(payload),
        Some(&code @ (0xB6 | 0xB7 | 0xBF)) => stream_header(code, &payload[1..])
            .is_some_and(|(_, rest)| MeasuredValues::length_agrees_data(rest, 1)),
        Some(_) => len >= 2,
        None => false,
    }
}
