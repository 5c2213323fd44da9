//! Measured values (B0): the count word, the value words of each measuring
//! mode with their special codes, conversion to and from `scan::Scan`, and
//! the reassembly of interlaced partial scans.

use scan::{Motion, Pose2, Reading, Scan, Units, Variant};

/// Count word bits 0–9: the number of values.
const COUNT_MASK: u16 = 0x03FF;
/// Count word bit 13: the telegram holds one interlaced partial scan.
const PARTIAL_BIT: u16 = 1 << 13;
/// Count word bit 15 in measuring mode 00: the value was dazzled.
const DAZZLE_BIT: u16 = 1 << 15;

/// The measuring mode (configuration byte 5): how many bits of a value
/// word are distance, and what the bits above mean.
///
/// Modes 00–02 are the 8 m / 80 m range (bits 0–12), 03/04 the 16 m range
/// (bits 0–13), 05/06 the 32 m range (bits 0–14). In each the top eight
/// distance codes are special: for 13 bits 0x1FF7 no echo (above maximum),
/// 0x1FFA read error, 0x1FFB S/N too low, 0x1FFD operation overflow,
/// 0x1FFE dazzled, 0x1FFF invalid (no stop pulse); the 16 m and 32 m
/// ranges use 0x3FFx and 0x7FFx the same way.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct MeasuringMode(u8);

impl MeasuringMode {
    /// Mode 00, the default: 8 m (mm) / 80 m (cm), field A, field B and dazzle bits.
    pub const DEFAULT: MeasuringMode = MeasuringMode(0x00);

    /// The mode of a configuration byte, for 00–06.
    pub fn from_code(code: u8) -> Option<MeasuringMode> {
        (code <= 0x06).then_some(MeasuringMode(code))
    }

    /// The configuration byte.
    pub fn code(self) -> u8 {
        self.0
    }

    /// How many low bits of a value word are distance: 13, 14 or 15.
    pub fn distance_bits(self) -> u32 {
        match self.0 {
            0..=2 => 13,
            3 | 4 => 14,
            _ => 15,
        }
    }

    /// The distance bits of a value word.
    pub fn distance_mask(self) -> u16 {
        (1u16 << self.distance_bits()) - 1
    }

    /// The no-echo code (0x1FF7 for 13 bits): the first code that is not a distance.
    pub fn no_echo_code(self) -> u16 {
        self.distance_mask() - 8
    }

    /// The dazzled code (0x1FFE for 13 bits).
    pub fn dazzled_code(self) -> u16 {
        self.distance_mask() - 1
    }

    /// The invalid code, no stop pulse (0x1FFF for 13 bits).
    pub fn invalid_code(self) -> u16 {
        self.distance_mask()
    }

    /// The longest range the mode carries in `units`.
    pub fn max_range_m(self, units: Units) -> f64 {
        f64::from(self.no_echo_code()) / units.steps_per_m()
    }

    /// The distance code of `range_m`, rounded to the units' step as
    /// [`Units::code_of`] does; `None` when it is not finite, negative, or at
    /// or beyond the no-echo code.
    pub fn code_of(self, units: Units, range_m: f64) -> Option<u16> {
        if !range_m.is_finite() || range_m < 0.0 {
            return None;
        }
        let code = (range_m * units.steps_per_m()).round();
        (code < f64::from(self.no_echo_code())).then_some(code as u16)
    }

    /// The value word for a reading (flag bits clear).
    pub fn encode(self, units: Units, reading: Reading) -> u16 {
        match reading {
            Reading::Range(r) => self.code_of(units, r).unwrap_or(self.no_echo_code()),
            Reading::NoEcho => self.no_echo_code(),
            Reading::Dazzled => self.dazzled_code(),
            Reading::Invalid => self.invalid_code(),
        }
    }

    /// The reading of a value word. In mode 00 a set dazzle bit (15) makes
    /// any distance a dazzled reading; field bits are ignored.
    pub fn decode(self, units: Units, word: u16) -> Reading {
        let code = word & self.distance_mask();
        if code == self.no_echo_code() {
            Reading::NoEcho
        } else if code == self.dazzled_code() {
            Reading::Dazzled
        } else if code > self.no_echo_code() {
            Reading::Invalid
        } else if self.0 == 0 && word & DAZZLE_BIT != 0 {
            Reading::Dazzled
        } else {
            Reading::Range(f64::from(code) / units.steps_per_m())
        }
    }
}

/// Why measured values do not decode.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ValuesError {
    /// Fewer than two data bytes (no count word).
    #[error("measured values without a count word")]
    NoCountWord,
    /// Units bits 14–15 are 10 or 11.
    #[error("count word {0:#06x} has undefined units bits")]
    BadUnits(u16),
    /// The count word and the length disagree.
    #[error("count word says {count} values but the telegram has {data_len} data bytes")]
    LengthMismatch {
        /// Values announced.
        count: usize,
        /// Data bytes present.
        data_len: usize,
    },
    /// The number of values fits no variant (or turn of a variant).
    #[error("{count} values do not fit the variant {variant}")]
    WrongCount {
        /// Values present.
        count: usize,
        /// The variant expected.
        variant: Variant,
    },
    /// A partial-scan index the variant does not interlace.
    #[error("partial-scan index {index} does not occur in the variant {variant}")]
    WrongPartial {
        /// The index received.
        index: u8,
        /// The variant expected.
        variant: Variant,
    },
    /// Units other than the ones configured.
    #[error("values in {got} where {expected} were configured")]
    WrongUnits {
        /// Units received.
        got: Units,
        /// Units expected.
        expected: Units,
    },
}

/// The data of a B0 telegram.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MeasuredValues {
    /// The units of the distances (count word bits 14–15).
    pub units: Units,
    /// The partial-scan index (0–3: x.00°, x.25°, x.50°, x.75°) when the
    /// telegram holds one interlaced turn (count word bit 13), else `None`.
    pub partial: Option<u8>,
    /// The value words, in ascending angle.
    pub words: Vec<u16>,
    /// The real-time scan index, when the device appends indices.
    pub scan_index: Option<u8>,
    /// The telegram index, when the device appends indices.
    pub telegram_index: Option<u8>,
}

impl MeasuredValues {
    /// The count word.
    pub fn count_word(&self) -> u16 {
        let count = u16::try_from(self.words.len()).unwrap_or(COUNT_MASK) & COUNT_MASK;
        let units: u16 = match self.units {
            Units::Cm => 0,
            Units::Mm => 1,
        };
        let partial = match self.partial {
            Some(index) => PARTIAL_BIT | (u16::from(index & 0x03) << 11),
            None => 0,
        };
        count | partial | (units << 14)
    }

    /// Appends the data bytes (count word, values, indices) to `out`.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.count_word().to_le_bytes());
        for w in &self.words {
            out.extend_from_slice(&w.to_le_bytes());
        }
        out.extend(self.scan_index);
        if self.scan_index.is_some() {
            out.extend(self.telegram_index);
        }
    }

    /// Parses the data bytes of a B0 telegram (after the code, before the status).
    ///
    /// One byte after the values is a real-time scan index, two are the scan
    /// and telegram indices.
    pub fn parse(data: &[u8]) -> Result<MeasuredValues, ValuesError> {
        let (count_word, count, extra) = count_and_extra(data)?;
        let units = match count_word >> 14 {
            0 => Units::Cm,
            1 => Units::Mm,
            _ => return Err(ValuesError::BadUnits(count_word)),
        };
        let partial = (count_word & PARTIAL_BIT != 0).then_some(((count_word >> 11) & 0x03) as u8);
        let words = data[2..2 + 2 * count]
            .chunks_exact(2)
            .map(|p| u16::from_le_bytes([p[0], p[1]]))
            .collect();
        let tail = &data[2 + 2 * count..];
        debug_assert_eq!(tail.len(), extra);
        Ok(MeasuredValues {
            units,
            partial,
            words,
            scan_index: tail.first().copied(),
            telegram_index: tail.get(1).copied(),
        })
    }

    /// True when a B0 payload (code … status) has a count word whose number
    /// of values and units agree with its length.
    pub fn length_agrees(payload: &[u8]) -> bool {
        payload.len() >= 2 && MeasuredValues::length_agrees_data(&payload[1..], 1)
    }

    /// True when `bytes`, the count word onwards followed by `trailer`
    /// bytes (the status byte), has a count word whose number of values and
    /// units agree with its length.
    pub fn length_agrees_data(bytes: &[u8], trailer: usize) -> bool {
        let Some(data) = bytes.len().checked_sub(trailer).map(|n| &bytes[..n]) else {
            return false;
        };
        matches!(count_and_extra(data), Ok((word, _, _)) if word >> 14 <= 1)
    }

    /// The values of `variant`'s turn `turn` (or all of them for `None`) of
    /// `scan`, encoded in `mode` and `units`. Beams the scan lacks are invalid.
    pub fn from_scan(
        scan: &Scan,
        variant: Variant,
        turn: Option<usize>,
        mode: MeasuringMode,
        units: Units,
    ) -> MeasuredValues {
        let words = beam_indices(variant, turn)
            .map(|i| {
                let reading = scan.beams.get(i).map_or(Reading::Invalid, |b| b.reading);
                mode.encode(units, reading)
            })
            .collect();
        MeasuredValues {
            units,
            partial: turn.map(|t| variant.partial_scan_index(t)),
            words,
            scan_index: None,
            telegram_index: None,
        }
    }

    /// The mirror turn of `variant` these values are from (0 for a full scan).
    pub fn turn(&self, variant: Variant) -> Result<usize, ValuesError> {
        match self.partial {
            None => Ok(0),
            Some(index) => turn_of_partial(variant, index),
        }
    }
}

fn count_and_extra(data: &[u8]) -> Result<(u16, usize, usize), ValuesError> {
    if data.len() < 2 {
        return Err(ValuesError::NoCountWord);
    }
    let word = u16::from_le_bytes([data[0], data[1]]);
    let count = usize::from(word & COUNT_MASK);
    let values_end = 2 + 2 * count;
    match data.len().checked_sub(values_end) {
        Some(extra @ 0..=2) => Ok((word, count, extra)),
        _ => Err(ValuesError::LengthMismatch {
            count,
            data_len: data.len(),
        }),
    }
}

/// The indices of the values turn `turn` of `variant` measures (every
/// value for `None`), ascending.
pub fn beam_indices(variant: Variant, turn: Option<usize>) -> impl Iterator<Item = usize> {
    let (start, step) = match turn {
        Some(t) => (t, variant.resolution().turns()),
        None => (0, 1),
    };
    (start..variant.values()).step_by(step)
}

/// How many values turn `turn` of `variant` measures.
pub fn turn_len(variant: Variant, turn: usize) -> usize {
    let turns = variant.resolution().turns();
    (variant.values() + turns - 1 - turn) / turns
}

/// The turn whose partial-scan index is `index`.
pub fn turn_of_partial(variant: Variant, index: u8) -> Result<usize, ValuesError> {
    (0..variant.resolution().turns())
        .find(|&t| variant.partial_scan_index(t) == index)
        .ok_or(ValuesError::WrongPartial { index, variant })
}

/// The variant whose full scan has `count` values (each count is unique).
pub fn variant_for_count(count: usize) -> Option<Variant> {
    Variant::ALL.into_iter().find(|v| v.values() == count)
}

/// Fills `scan` with a full scan of `variant` from value words: angles
/// from the variant, beam times from `t_s` plus
/// [`Variant::beam_time_offset_s`], a stationary motion (a bare device knows
/// nothing of the vehicle) and no ground truth.
pub fn fill_scan(
    scan: &mut Scan,
    header: ScanHeader,
    mode: MeasuringMode,
    words: &[u16],
) -> Result<(), ValuesError> {
    let variant = header.variant;
    if words.len() != variant.values() {
        return Err(ValuesError::WrongCount {
            count: words.len(),
            variant,
        });
    }
    fill_subrange(scan, header, mode, 0, words)
}

/// Fills `scan` as [`fill_scan`] does, with the beams of `variant` from
/// 0-based index `first` on, one per word (a subrange, B7 or BF): each beam
/// has the angle and time of its own index. An empty run or one that ends
/// beyond the variant's values is [`ValuesError::WrongCount`].
pub fn fill_subrange(
    scan: &mut Scan,
    header: ScanHeader,
    mode: MeasuringMode,
    first: usize,
    words: &[u16],
) -> Result<(), ValuesError> {
    let variant = header.variant;
    if words.is_empty() || first + words.len() > variant.values() {
        return Err(ValuesError::WrongCount {
            count: words.len(),
            variant,
        });
    }
    scan.reset(header.index, variant, header.units, header.t_s);
    scan.beams
        .extend(words.iter().zip(first..).map(|(&w, i)| scan::Beam {
            angle_rad: variant.angle_rad(i),
            t_s: header.t_s + variant.beam_time_offset_s(i),
            reading: mode.decode(header.units, w),
        }));
    scan.motion = Motion::stationary(Pose2::default(), header.t_s);
    Ok(())
}

/// What a scan needs besides its values.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ScanHeader {
    /// The scan's number.
    pub index: u64,
    /// Its variant.
    pub variant: Variant,
    /// Its units.
    pub units: Units,
    /// When it started, seconds.
    pub t_s: f64,
}

/// Puts interlaced partial scans back together: turn 0, 1, … in order make
/// one full scan; a missing or out-of-order turn discards the set.
///
/// Each set carries a tag from its first turn (the driver's receive time,
/// say), handed back with the full scan.
#[derive(Clone, Debug)]
pub struct Reassembler<T> {
    variant: Variant,
    units: Units,
    parts: Vec<Vec<u16>>,
    tag: Option<T>,
    discarded: u64,
}

impl<T> Reassembler<T> {
    /// A reassembler for `variant` in `units`.
    pub fn new(variant: Variant, units: Units) -> Reassembler<T> {
        Reassembler {
            variant,
            units,
            parts: Vec::with_capacity(4),
            tag: None,
            discarded: 0,
        }
    }

    /// Partial sets discarded so far because a turn was missing.
    pub fn discarded(&self) -> u64 {
        self.discarded
    }

    /// Adds one partial scan; returns the full scan's words and the tag of
    /// its first turn when this completes a set.
    pub fn push(
        &mut self,
        values: &MeasuredValues,
        tag: T,
    ) -> Result<Option<(Vec<u16>, T)>, ValuesError> {
        if values.units != self.units {
            return Err(ValuesError::WrongUnits {
                got: values.units,
                expected: self.units,
            });
        }
        let Some(index) = values.partial else {
            return Err(ValuesError::WrongCount {
                count: values.words.len(),
                variant: self.variant,
            });
        };
        let turn = turn_of_partial(self.variant, index)?;
        if values.words.len() != turn_len(self.variant, turn) {
            return Err(ValuesError::WrongCount {
                count: values.words.len(),
                variant: self.variant,
            });
        }
        if turn == 0 {
            if !self.parts.is_empty() {
                self.discarded += 1;
            }
            self.parts.clear();
            self.tag = Some(tag);
        } else if turn != self.parts.len() {
            if !self.parts.is_empty() {
                self.discarded += 1;
            }
            self.parts.clear();
            self.tag = None;
            return Ok(None);
        }
        self.parts.push(values.words.clone());
        if self.parts.len() < self.variant.resolution().turns() {
            return Ok(None);
        }
        let turns = self.parts.len();
        let full = (0..self.variant.values())
            .map(|i| self.parts[i % turns][i / turns])
            .collect();
        self.parts.clear();
        Ok(self.tag.take().map(|tag| (full, tag)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_count_word_is_361_values_in_mm() {
        let values = MeasuredValues {
            units: Units::Mm,
            partial: None,
            words: vec![0; 361],
            scan_index: None,
            telegram_index: None,
        };
        assert_eq!(values.count_word(), 0x4169);
    }

    #[test]
    fn special_codes_of_the_8_m_range() {
        let m = MeasuringMode::DEFAULT;
        assert_eq!(m.decode(Units::Mm, 0x1FF7), Reading::NoEcho);
        assert_eq!(m.decode(Units::Mm, 0x1FFE), Reading::Dazzled);
        assert_eq!(m.decode(Units::Mm, 0x1FFF), Reading::Invalid);
        assert_eq!(m.decode(Units::Mm, 0x1FFA), Reading::Invalid);
        assert_eq!(m.decode(Units::Mm, 0x1FFB), Reading::Invalid);
        assert_eq!(m.decode(Units::Mm, 0x1FFD), Reading::Invalid);
        // Field A and B bits do not change the distance; the dazzle bit does.
        assert_eq!(m.decode(Units::Mm, 0x6000 | 1234), Reading::Range(1.234));
        assert_eq!(m.decode(Units::Mm, 0x8000 | 1234), Reading::Dazzled);
        assert_eq!(m.decode(Units::Cm, 1234), Reading::Range(12.34));
    }

    #[test]
    fn the_16_and_32_m_ranges_use_more_bits() {
        let m16 = MeasuringMode::from_code(3).unwrap();
        assert_eq!(m16.no_echo_code(), 0x3FF7);
        assert_eq!(m16.decode(Units::Mm, 0x3FFE), Reading::Dazzled);
        assert_eq!(m16.decode(Units::Mm, 12_000), Reading::Range(12.0));
        let m32 = MeasuringMode::from_code(6).unwrap();
        assert_eq!(m32.no_echo_code(), 0x7FF7);
        assert_eq!(m32.encode(Units::Mm, Reading::Range(30.0)), 30_000);
        assert!(MeasuringMode::from_code(7).is_none());
    }

    #[test]
    fn mode_00_quantises_exactly_as_units_do() {
        let m = MeasuringMode::DEFAULT;
        for r in [
            0.0,
            0.0004,
            0.0005,
            1.2345,
            8.1824,
            8.1825,
            8.183,
            9.0,
            -1.0,
            f64::NAN,
        ] {
            for units in [Units::Mm, Units::Cm] {
                assert_eq!(m.code_of(units, r), units.code_of(r), "{r} {units}");
            }
        }
    }

    #[test]
    fn interlaced_turns_split_as_the_mirror_measures() {
        let v = Variant::FOV100_RES025;
        let lens: Vec<usize> = (0..4).map(|t| turn_len(v, t)).collect();
        assert_eq!(lens, [101, 100, 100, 100]);
        assert_eq!(beam_indices(v, Some(3)).take(2).collect::<Vec<_>>(), [3, 7]);
        let v = Variant::FOV180_RES05;
        assert_eq!([turn_len(v, 0), turn_len(v, 1)], [181, 180]);
        assert_eq!(turn_of_partial(v, 2), Ok(1));
        assert!(turn_of_partial(v, 1).is_err());
    }

    #[test]
    fn a_missing_turn_discards_the_set() {
        let v = Variant::FOV100_RES025;
        let part = |turn: usize| MeasuredValues {
            units: Units::Mm,
            partial: Some(v.partial_scan_index(turn)),
            words: beam_indices(v, Some(turn)).map(|i| i as u16).collect(),
            scan_index: None,
            telegram_index: None,
        };
        let mut r = Reassembler::new(v, Units::Mm);
        assert_eq!(r.push(&part(0), 'a').unwrap(), None);
        assert_eq!(r.push(&part(2), 'x').unwrap(), None);
        assert_eq!(r.discarded(), 1);
        for turn in 0..3 {
            assert_eq!(r.push(&part(turn), 'b').unwrap(), None);
        }
        let (words, tag) = r.push(&part(3), 'c').unwrap().unwrap();
        assert_eq!(tag, 'b');
        assert_eq!(words, (0..401).collect::<Vec<u16>>());
    }
}
