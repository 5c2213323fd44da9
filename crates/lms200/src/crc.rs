//! SICK's telegram checksum: not a standard CRC-16.

/// The LMS 200 checksum of `bytes` (STX up to the last byte before the CRC).
///
/// One shift per byte: the register starts at 0 and the "previous byte" at
/// 0; for each byte `b` the register is shifted left by one, XORed with
/// 0x8005 when the bit shifted out was 1, then XORed with
/// `b | previous << 8`. No final XOR. It is sent low byte first.
///
/// ```
/// // SICK's worked example: request status.
/// assert_eq!(lms200::crc16(&[0x02, 0x00, 0x01, 0x00, 0x31]), 0x1215);
/// ```
pub fn crc16(bytes: &[u8]) -> u16 {
    let mut register: u16 = 0;
    let mut previous: u8 = 0;
    for &byte in bytes {
        let carry = register & 0x8000 != 0;
        register <<= 1;
        if carry {
            register ^= 0x8005;
        }
        register ^= u16::from(byte) | (u16::from(previous) << 8);
        previous = byte;
    }
    register
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_listing_worked_example_step_by_step() {
        // 02 00 01 00 31: registers 0002, 0204, 0409, 0912, 1215.
        let bytes = [0x02, 0x00, 0x01, 0x00, 0x31];
        let steps: Vec<u16> = (1..=bytes.len()).map(|n| crc16(&bytes[..n])).collect();
        assert_eq!(steps, [0x0002, 0x0204, 0x0409, 0x0912, 0x1215]);
    }

    #[test]
    fn every_single_bit_flip_changes_the_crc() {
        let frame = [0x02, 0x80, 0x03, 0x00, 0xA0, 0x00, 0x10];
        let good = crc16(&frame);
        for byte in 0..frame.len() {
            for bit in 0..8 {
                let mut flipped = frame;
                flipped[byte] ^= 1 << bit;
                assert_ne!(crc16(&flipped), good, "byte {byte} bit {bit}");
            }
        }
    }
}
