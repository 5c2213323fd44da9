//! The host's streaming decoder: bytes in arbitrary chunks in, telegrams,
//! ACK/NAK bytes and counted errors out.
//!
//! # How it resynchronises
//!
//! It searches for STX followed by the device's reply address (`02 80` for
//! a default device), checks that the length field is sane (1..=812), waits
//! for the whole telegram and checks the CRC and the reply's shape (a known
//! reply code must have the length that code always has, see
//! [`crate::reply::plausible_reply`]). After a failure it restarts one byte
//! after the false STX, since `02 80` can occur inside data.
//!
//! Two things keep a truncated telegram from hiding what follows it (a host
//! request cuts a streaming device's telegram short, and the reply comes
//! right after the stump):
//!
//! - while a candidate is incomplete, the bytes after its STX are searched
//!   for a complete, valid telegram; when one is found the candidate is
//!   declared truncated and decoding goes on from there;
//! - [`Decoder::line_silent`] tells the decoder that the line has been quiet
//!   for longer than a device ever pauses inside a telegram (14 ms), which
//!   ends any incomplete candidate.
//!
//! A 0x06 or 0x15 byte outside every candidate is reported as ACK or NAK.
//! Inside the span a failed candidate claimed it is counted as garbage
//! instead: a stray 0x06 in corrupted data is no acknowledgement.
//!
//! A 16-bit CRC passes a corrupted telegram with a probability of about
//! 2⁻¹⁶; the shape check lowers that for the known replies, and the
//! measured-value parser checks the count word against the length again.

use std::collections::VecDeque;

use crate::frame::{ACK, MAX_LENGTH, NAK, OVERHEAD, STX, Telegram, check_crc};
use crate::reply::plausible_reply;

/// The smallest reply: code and status byte.
const MIN_REPLY_LENGTH: usize = 2;
/// Compact the buffer once this many bytes have been consumed.
const COMPACT_AFTER: usize = 8192;

/// What the decoder found in the byte stream.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Event {
    /// A complete telegram with a good CRC and a plausible shape.
    Telegram(Telegram),
    /// A raw ACK byte (0x06) between telegrams.
    Ack,
    /// A raw NAK byte (0x15) between telegrams.
    Nak,
    /// Bytes that were not a good telegram.
    Error(StreamError),
}

/// Bytes of the stream that did not make a good telegram, with where they were.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{kind} at byte offset {offset}")]
pub struct StreamError {
    /// Offset of the first byte concerned, counted from the first byte pushed.
    pub offset: u64,
    /// What was wrong.
    pub kind: StreamErrorKind,
}

/// The kinds of [`StreamError`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum StreamErrorKind {
    /// Bytes outside any telegram.
    #[error("{len} garbage bytes")]
    Garbage {
        /// How many.
        len: usize,
    },
    /// An STX and address followed by a length field of 0 or more than 812.
    #[error("length field {length} out of range")]
    BadLength {
        /// The length field.
        length: usize,
    },
    /// A complete candidate whose CRC did not match.
    #[error("CRC mismatch in a {len}-byte candidate")]
    BadCrc {
        /// The candidate's length on the line.
        len: usize,
    },
    /// A candidate with a good CRC whose reply code and length do not go together.
    #[error("implausible {len}-byte telegram with code {code:#04x}")]
    Implausible {
        /// Its code.
        code: u8,
        /// Its length on the line.
        len: usize,
    },
    /// A candidate that never completed: a later telegram started inside it,
    /// or the line fell silent.
    #[error("telegram truncated after {len} bytes")]
    Truncated {
        /// How many of its bytes arrived.
        len: usize,
    },
}

/// Running counts of what the decoder has seen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DecoderStats {
    /// Bytes pushed.
    pub bytes: u64,
    /// Good telegrams.
    pub telegrams: u64,
    /// ACK bytes.
    pub acks: u64,
    /// NAK bytes.
    pub naks: u64,
    /// Garbage bytes.
    pub garbage_bytes: u64,
    /// Length fields out of range.
    pub bad_lengths: u64,
    /// CRC mismatches.
    pub bad_crcs: u64,
    /// Good CRC, implausible shape.
    pub implausible: u64,
    /// Truncated candidates.
    pub truncated: u64,
}

/// The host-side streaming decoder. Sans-IO: push bytes, take events.
///
/// ```
/// use lms200::{Decoder, Event};
///
/// let mut decoder = Decoder::new(0x80);
/// // Garbage, an ACK, then SICK's "reply A0, OK", split across two reads.
/// decoder.push(&[0x55, 0x06, 0x02, 0x80, 0x03]);
/// decoder.push(&[0x00, 0xA0, 0x00, 0x10, 0x16, 0x0A]);
/// let events: Vec<Event> = decoder.drain().collect();
/// assert!(matches!(events[0], Event::Error(_)));
/// assert_eq!(events[1], Event::Ack);
/// assert!(matches!(&events[2], Event::Telegram(t) if t.payload == [0xA0, 0x00, 0x10]));
/// ```
#[derive(Clone, Debug)]
pub struct Decoder {
    address: u8,
    buf: Vec<u8>,
    pos: usize,
    /// Stream offset of `buf[0]`.
    base: u64,
    /// Bytes before this stream offset lie inside a failed candidate.
    shadow_end: u64,
    garbage: Option<(u64, usize)>,
    lookahead: Lookahead,
    events: VecDeque<Event>,
    stats: DecoderStats,
}

/// The search for complete telegrams inside an incomplete candidate.
#[derive(Clone, Debug, Default)]
struct Lookahead {
    /// Stream offset of the candidate being looked into.
    outer: Option<u64>,
    /// Stream offset from which positions have not been examined yet.
    next: u64,
    /// Inner candidates that were still incomplete.
    pending: Vec<u64>,
}

impl Decoder {
    /// A decoder for replies from the device whose reply address is
    /// `reply_address` (0x80 for a default device).
    pub fn new(reply_address: u8) -> Decoder {
        Decoder {
            address: reply_address,
            buf: Vec::with_capacity(4096),
            pos: 0,
            base: 0,
            shadow_end: 0,
            garbage: None,
            lookahead: Lookahead::default(),
            events: VecDeque::new(),
            stats: DecoderStats::default(),
        }
    }

    /// Feeds received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        self.stats.bytes += bytes.len() as u64;
        self.buf.extend_from_slice(bytes);
        self.process();
        self.flush_garbage();
    }

    /// Tells the decoder that the line has been silent for longer than a
    /// device pauses inside a telegram: an incomplete candidate is truncated.
    ///
    /// A last byte of 0x06 or 0x15 stays outside the stump's shadow: a
    /// device that cuts its telegram short for a request sends the ACK (or
    /// NAK) right after the stump and then falls silent until its reply.
    pub fn line_silent(&mut self) {
        while self.pos < self.buf.len() {
            let abs = self.offset_of(self.pos);
            let have = self.buf.len() - self.pos;
            self.flush_garbage();
            self.emit_error(abs, StreamErrorKind::Truncated { len: have });
            self.stats.truncated += 1;
            let handshake_last = matches!(self.buf.last(), Some(&(ACK | NAK))) && have > 1;
            let shadow = abs + have as u64 - u64::from(handshake_last);
            self.shadow_end = self.shadow_end.max(shadow);
            self.pos += 1;
            self.process();
        }
        self.flush_garbage();
    }

    /// Forgets every buffered byte (after a baud change, say), counting them as truncated.
    pub fn reset(&mut self) {
        let have = self.buf.len() - self.pos;
        if have > 0 {
            let abs = self.offset_of(self.pos);
            self.flush_garbage();
            self.emit_error(abs, StreamErrorKind::Truncated { len: have });
            self.stats.truncated += 1;
        }
        self.base += self.buf.len() as u64;
        self.buf.clear();
        self.pos = 0;
        self.shadow_end = self.base;
        self.lookahead = Lookahead::default();
    }

    /// The next event, oldest first.
    pub fn next_event(&mut self) -> Option<Event> {
        self.events.pop_front()
    }

    /// Takes every pending event.
    pub fn drain(&mut self) -> impl Iterator<Item = Event> + '_ {
        self.events.drain(..)
    }

    /// What the decoder has counted so far.
    pub fn stats(&self) -> &DecoderStats {
        &self.stats
    }

    /// Bytes buffered that have not been decided on yet.
    pub fn pending_len(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn offset_of(&self, index: usize) -> u64 {
        self.base + index as u64
    }

    fn process(&mut self) {
        while let Step::Consumed(n) = self.step() {
            self.pos += n;
        }
        self.compact();
    }

    /// Decides on the bytes at the front of the buffer.
    fn step(&mut self) -> Step {
        let data = &self.buf[self.pos..];
        let Some(&first) = data.first() else {
            return Step::NeedMore;
        };
        let abs = self.offset_of(self.pos);
        if first != STX {
            self.handshake_or_garbage(first, abs);
            return Step::Consumed(1);
        }
        match self.candidate(self.pos) {
            Candidate::NeedMore => Step::NeedMore,
            Candidate::NotAFrame => {
                self.add_garbage(abs, 1);
                Step::Consumed(1)
            }
            Candidate::BadLength(length) => {
                self.flush_garbage();
                self.stats.bad_lengths += 1;
                self.emit_error(abs, StreamErrorKind::BadLength { length });
                Step::Consumed(1)
            }
            Candidate::Incomplete => match self.look_inside(abs) {
                Some(inner) => {
                    let len = (inner - abs) as usize;
                    self.flush_garbage();
                    self.stats.truncated += 1;
                    self.emit_error(abs, StreamErrorKind::Truncated { len });
                    Step::Consumed(len)
                }
                None => Step::NeedMore,
            },
            Candidate::Complete { total, verdict } => {
                self.flush_garbage();
                match verdict {
                    Verdict::Good => {
                        let frame = &self.buf[self.pos..self.pos + total];
                        let telegram = Telegram {
                            address: frame[1],
                            payload: frame[4..total - 2].to_vec(),
                        };
                        self.stats.telegrams += 1;
                        self.events.push_back(Event::Telegram(telegram));
                        self.lookahead = Lookahead::default();
                        Step::Consumed(total)
                    }
                    Verdict::BadCrc => {
                        self.stats.bad_crcs += 1;
                        self.emit_error(abs, StreamErrorKind::BadCrc { len: total });
                        self.shadow_end = self.shadow_end.max(abs + total as u64);
                        Step::Consumed(1)
                    }
                    Verdict::Implausible(code) => {
                        self.stats.implausible += 1;
                        self.emit_error(abs, StreamErrorKind::Implausible { code, len: total });
                        self.shadow_end = self.shadow_end.max(abs + total as u64);
                        Step::Consumed(1)
                    }
                }
            }
        }
    }

    /// Classifies the candidate telegram starting at buffer index `at`.
    fn candidate(&self, at: usize) -> Candidate {
        let data = &self.buf[at..];
        if data.len() < 2 {
            return Candidate::NeedMore;
        }
        if data[0] != STX || data[1] != self.address {
            return Candidate::NotAFrame;
        }
        if data.len() < 4 {
            return Candidate::NeedMore;
        }
        let length = usize::from(u16::from_le_bytes([data[2], data[3]]));
        if !(MIN_REPLY_LENGTH..=MAX_LENGTH).contains(&length) {
            return Candidate::BadLength(length);
        }
        let total = length + OVERHEAD;
        if data.len() < total {
            return Candidate::Incomplete;
        }
        let frame = &data[..total];
        let verdict = if check_crc(frame).is_err() {
            Verdict::BadCrc
        } else if !plausible_reply(&frame[4..total - 2]) {
            Verdict::Implausible(frame[4])
        } else {
            Verdict::Good
        };
        Candidate::Complete { total, verdict }
    }

    /// Searches the bytes after the incomplete candidate at stream offset
    /// `outer` for a complete good telegram; returns its stream offset.
    fn look_inside(&mut self, outer: u64) -> Option<u64> {
        if self.lookahead.outer != Some(outer) {
            self.lookahead = Lookahead {
                outer: Some(outer),
                next: outer + 1,
                pending: Vec::new(),
            };
        }
        let mut pending = std::mem::take(&mut self.lookahead.pending);
        let mut found = None;
        pending.retain(|&abs| {
            if found.is_some() {
                return true;
            }
            match self.candidate(self.index_of(abs)) {
                Candidate::Complete {
                    verdict: Verdict::Good,
                    ..
                } => {
                    found = Some(abs);
                    false
                }
                Candidate::Incomplete | Candidate::NeedMore => true,
                _ => false,
            }
        });
        let end = self.offset_of(self.buf.len());
        while found.is_none() && self.lookahead.next < end {
            let abs = self.lookahead.next;
            self.lookahead.next += 1;
            let index = self.index_of(abs);
            if self.buf[index] != STX {
                continue;
            }
            match self.candidate(index) {
                Candidate::Complete {
                    verdict: Verdict::Good,
                    ..
                } => found = Some(abs),
                Candidate::Incomplete | Candidate::NeedMore => pending.push(abs),
                _ => {}
            }
        }
        self.lookahead.pending = pending;
        if found.is_some() {
            self.lookahead = Lookahead::default();
        }
        found
    }

    fn index_of(&self, abs: u64) -> usize {
        (abs - self.base) as usize
    }

    fn handshake_or_garbage(&mut self, byte: u8, abs: u64) {
        let outside_candidates = abs >= self.shadow_end;
        match byte {
            ACK if outside_candidates => {
                self.flush_garbage();
                self.stats.acks += 1;
                self.events.push_back(Event::Ack);
            }
            NAK if outside_candidates => {
                self.flush_garbage();
                self.stats.naks += 1;
                self.events.push_back(Event::Nak);
            }
            _ => self.add_garbage(abs, 1),
        }
    }

    fn add_garbage(&mut self, abs: u64, len: usize) {
        self.stats.garbage_bytes += len as u64;
        match &mut self.garbage {
            Some((start, run)) if *start + *run as u64 == abs => *run += len,
            _ => {
                self.flush_garbage();
                self.garbage = Some((abs, len));
            }
        }
    }

    fn flush_garbage(&mut self) {
        if let Some((offset, len)) = self.garbage.take() {
            self.emit_error(offset, StreamErrorKind::Garbage { len });
        }
    }

    fn emit_error(&mut self, offset: u64, kind: StreamErrorKind) {
        self.events
            .push_back(Event::Error(StreamError { offset, kind }));
    }

    fn compact(&mut self) {
        if self.pos >= COMPACT_AFTER || self.pos == self.buf.len() {
            self.buf.drain(..self.pos);
            self.base += self.pos as u64;
            self.pos = 0;
        }
    }
}

enum Step {
    Consumed(usize),
    NeedMore,
}

enum Candidate {
    NeedMore,
    NotAFrame,
    BadLength(usize),
    Incomplete,
    Complete { total: usize, verdict: Verdict },
}

enum Verdict {
    Good,
    BadCrc,
    Implausible(u8),
}

#[cfg(test)]
mod tests {
    use super::*;

    const A0_OK: [u8; 9] = [0x02, 0x80, 0x03, 0x00, 0xA0, 0x00, 0x10, 0x16, 0x0A];

    fn telegrams(decoder: &mut Decoder) -> Vec<Vec<u8>> {
        decoder
            .drain()
            .filter_map(|e| match e {
                Event::Telegram(t) => Some(t.payload),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn one_byte_at_a_time() {
        let mut decoder = Decoder::new(0x80);
        for &b in &A0_OK {
            decoder.push(&[b]);
        }
        assert_eq!(telegrams(&mut decoder), vec![vec![0xA0, 0x00, 0x10]]);
        assert_eq!(decoder.pending_len(), 0);
    }

    #[test]
    fn a_reply_after_a_truncated_scan_is_found_at_once() {
        // A B0 header announcing 366 bytes, cut after 20, then ACK and A0.
        let mut bytes = vec![0x02, 0x80, 0x6E, 0x01, 0xB0, 0xB5, 0x40];
        bytes.extend_from_slice(&[0x34, 0x12].repeat(7));
        bytes.push(ACK);
        bytes.extend_from_slice(&A0_OK);
        let mut decoder = Decoder::new(0x80);
        decoder.push(&bytes);
        let events: Vec<Event> = decoder.drain().collect();
        assert!(matches!(
            events[0],
            Event::Error(StreamError {
                offset: 0,
                kind: StreamErrorKind::Truncated { len: 22 }
            })
        ));
        assert!(matches!(&events[1], Event::Telegram(t) if t.code() == 0xA0));
        assert_eq!(events.len(), 2);
    }

    #[test]
    fn silence_ends_a_stump_and_releases_the_nak_behind_it() {
        let mut decoder = Decoder::new(0x80);
        decoder.push(&[0x02, 0x80, 0x6E, 0x01, 0xB0]);
        decoder.push(&[NAK]);
        assert!(decoder.drain().next().is_none());
        decoder.line_silent();
        let events: Vec<Event> = decoder.drain().collect();
        assert!(matches!(
            events[0],
            Event::Error(StreamError {
                kind: StreamErrorKind::Truncated { len: 6 },
                ..
            })
        ));
        // The NAK came last, as a device sends it before falling silent.
        assert_eq!(events.last(), Some(&Event::Nak));
        assert_eq!(decoder.pending_len(), 0);
    }

    #[test]
    fn a_0x06_inside_a_stump_is_no_ack() {
        let mut decoder = Decoder::new(0x80);
        decoder.push(&[0x02, 0x80, 0x6E, 0x01, 0xB0, ACK, 0x33]);
        decoder.line_silent();
        assert!(!decoder.drain().any(|e| e == Event::Ack));
    }

    #[test]
    fn a_false_stx_inside_data_costs_nothing() {
        // 02 80 in garbage with a sane length, then a real telegram inside its span.
        let mut bytes = vec![0x02, 0x80, 0x05, 0x00];
        bytes.extend_from_slice(&A0_OK);
        let mut decoder = Decoder::new(0x80);
        decoder.push(&bytes);
        assert_eq!(telegrams(&mut decoder), vec![vec![0xA0, 0x00, 0x10]]);
    }

    #[test]
    fn lengths_past_812_are_refused_without_waiting() {
        let mut decoder = Decoder::new(0x80);
        let mut bytes = vec![0x02, 0x80, 0x2D, 0x03];
        bytes.extend_from_slice(&A0_OK);
        decoder.push(&bytes);
        let events: Vec<Event> = decoder.drain().collect();
        assert!(matches!(
            events[0],
            Event::Error(StreamError {
                offset: 0,
                kind: StreamErrorKind::BadLength { length: 813 }
            })
        ));
        assert!(matches!(&events.last(), Some(Event::Telegram(t)) if t.code() == 0xA0));
    }

    #[test]
    fn telegrams_for_other_addresses_are_garbage() {
        let mut decoder = Decoder::new(0x81);
        decoder.push(&A0_OK);
        assert!(telegrams(&mut decoder).is_empty());
        assert_eq!(decoder.stats().telegrams, 0);
    }
}
