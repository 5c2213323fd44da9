//! Telegram framing: STX, address, length, payload, CRC.

use crate::crc::crc16;

/// Start of every telegram.
pub const STX: u8 = 0x02;
/// The raw byte a device sends when it accepted a telegram (good CRC).
pub const ACK: u8 = 0x06;
/// The raw byte a device sends when a telegram for it had a bad CRC.
pub const NAK: u8 = 0x15;
/// The address a host uses for a default device (and for broadcast).
pub const DEFAULT_ADDRESS: u8 = 0x00;
/// Added to a device's address in everything it sends (0x80 for a default device).
pub const REPLY_ADDRESS_BIT: u8 = 0x80;
/// The largest length field accepted (command, data and status bytes). A
/// scan at 100°/0.25° with real-time indices needs 808; the open-source
/// drivers that ran on hardware cap the payload at 812.
pub const MAX_LENGTH: usize = 812;
/// Bytes around the payload: STX, address, two length bytes, two CRC bytes.
pub const OVERHEAD: usize = 6;

/// One telegram: the address byte and the payload (command or reply code,
/// data, and in replies the status byte), without framing or CRC.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Telegram {
    /// The address byte as sent (device address, plus 0x80 from a device).
    pub address: u8,
    /// Command or reply code first, then data (and the status byte in replies).
    pub payload: Vec<u8>,
}

/// Why bytes are not one well-formed telegram.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FrameError {
    /// Fewer bytes than the smallest telegram or than its length field says.
    #[error("telegram truncated: {have} bytes, {need} needed")]
    Truncated {
        /// Bytes present.
        have: usize,
        /// Bytes the header asks for.
        need: usize,
    },
    /// The first byte is not STX (0x02).
    #[error("telegram does not start with STX 0x02 but with {0:#04x}")]
    NoStx(u8),
    /// The length field is 0 or larger than [`MAX_LENGTH`].
    #[error("length field {0} is outside 1..={MAX_LENGTH}")]
    BadLength(usize),
    /// More bytes than the length field says.
    #[error("{extra} bytes after the telegram's CRC")]
    TrailingBytes {
        /// How many.
        extra: usize,
    },
    /// The CRC does not match.
    #[error("CRC mismatch: computed {computed:#06x}, received {received:#06x}")]
    BadCrc {
        /// The CRC over the received bytes.
        computed: u16,
        /// The CRC the telegram carries.
        received: u16,
    },
}

impl Telegram {
    /// A telegram from a host to the device at `address`.
    pub fn new(address: u8, payload: Vec<u8>) -> Telegram {
        Telegram { address, payload }
    }

    /// The command or reply code (the payload's first byte), 0 for an empty payload.
    pub fn code(&self) -> u8 {
        self.payload.first().copied().unwrap_or(0)
    }

    /// The number of bytes on the line: payload plus [`OVERHEAD`].
    pub fn wire_len(&self) -> usize {
        self.payload.len() + OVERHEAD
    }

    /// Appends the framed telegram (with CRC) to `out`.
    ///
    /// The payload must be 1..=[`MAX_LENGTH`] bytes long; anything else is
    /// refused rather than sent with a length field no device would accept.
    pub fn encode(&self, out: &mut Vec<u8>) -> Result<(), FrameError> {
        encode_frame(self.address, &self.payload, out)
    }

    /// The framed telegram as bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, FrameError> {
        let mut out = Vec::with_capacity(self.wire_len());
        self.encode(&mut out)?;
        Ok(out)
    }

    /// Parses exactly one framed telegram (no bytes before or after).
    pub fn parse(bytes: &[u8]) -> Result<Telegram, FrameError> {
        let need = frame_len(bytes)?;
        if bytes.len() > need {
            return Err(FrameError::TrailingBytes {
                extra: bytes.len() - need,
            });
        }
        check_crc(bytes)?;
        Ok(Telegram {
            address: bytes[1],
            payload: bytes[4..need - 2].to_vec(),
        })
    }
}

/// Appends a framed telegram of `payload` for `address` to `out`.
pub fn encode_frame(address: u8, payload: &[u8], out: &mut Vec<u8>) -> Result<(), FrameError> {
    if payload.is_empty() || payload.len() > MAX_LENGTH {
        return Err(FrameError::BadLength(payload.len()));
    }
    let start = out.len();
    let length = u16::try_from(payload.len()).map_err(|_| FrameError::BadLength(payload.len()))?;
    out.push(STX);
    out.push(address);
    out.extend_from_slice(&length.to_le_bytes());
    out.extend_from_slice(payload);
    let crc = crc16(&out[start..]);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(())
}

/// The whole length of the telegram that starts `bytes`, from its header.
fn frame_len(bytes: &[u8]) -> Result<usize, FrameError> {
    if bytes.len() < OVERHEAD + 1 {
        return Err(FrameError::Truncated {
            have: bytes.len(),
            need: OVERHEAD + 1,
        });
    }
    if bytes[0] != STX {
        return Err(FrameError::NoStx(bytes[0]));
    }
    let length = usize::from(u16::from_le_bytes([bytes[2], bytes[3]]));
    if length == 0 || length > MAX_LENGTH {
        return Err(FrameError::BadLength(length));
    }
    let need = length + OVERHEAD;
    if bytes.len() < need {
        return Err(FrameError::Truncated {
            have: bytes.len(),
            need,
        });
    }
    Ok(need)
}

/// Checks the CRC of a complete frame (`frame` is exactly one telegram).
pub(crate) fn check_crc(frame: &[u8]) -> Result<(), FrameError> {
    let body = frame.len() - 2;
    let computed = crc16(&frame[..body]);
    let received = u16::from_le_bytes([frame[body], frame[body + 1]]);
    if computed == received {
        Ok(())
    } else {
        Err(FrameError::BadCrc { computed, received })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_no_device_accepts() {
        let mut out = Vec::new();
        assert_eq!(
            encode_frame(0, &[], &mut out),
            Err(FrameError::BadLength(0))
        );
        assert_eq!(
            encode_frame(0, &[0; MAX_LENGTH + 1], &mut out),
            Err(FrameError::BadLength(MAX_LENGTH + 1))
        );
        assert!(out.is_empty());
    }

    #[test]
    fn parse_names_each_fault() {
        let good = [0x02, 0x00, 0x01, 0x00, 0x31, 0x15, 0x12];
        assert!(Telegram::parse(&good).is_ok());
        assert!(matches!(
            Telegram::parse(&good[..6]),
            Err(FrameError::Truncated { .. })
        ));
        let mut bad = good;
        bad[5] ^= 1;
        assert!(matches!(
            Telegram::parse(&bad),
            Err(FrameError::BadCrc { .. })
        ));
        let mut long = good.to_vec();
        long.push(0);
        assert_eq!(
            Telegram::parse(&long),
            Err(FrameError::TrailingBytes { extra: 1 })
        );
        let huge = [0x02, 0x80, 0x2D, 0x03, 0xB0, 0, 0];
        assert_eq!(Telegram::parse(&huge), Err(FrameError::BadLength(813)));
        assert_eq!(
            Telegram::parse(&[0x03, 0, 1, 0, 0x31, 0, 0]),
            Err(FrameError::NoStx(3))
        );
    }
}
