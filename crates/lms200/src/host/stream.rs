//! The stream: measured-value telegrams turned into numbered, timed scans.

use scan::Scan;

use crate::frame::Telegram;
use crate::reply::{Reply, Response};
use crate::request::OperatingMode;
use crate::values::{MeasuredValues, ScanHeader, fill_subrange};

use super::{Host, MAX_QUEUED_SCANS, StreamKind, secs};

impl Host {
    pub(super) fn drop_scans(&mut self) {
        self.spare.extend(self.scans.drain(..));
    }

    /// Turns a measured-value telegram of the stream received now into a
    /// scan, if it gives one (not a partial turn, and values that fit).
    pub(super) fn take_values(&mut self, telegram: &Telegram) {
        if let Some(scan) = self.scan_of(telegram) {
            if self.scans.len() == MAX_QUEUED_SCANS {
                self.spare.extend(self.scans.pop_front());
                self.stats.scans_unread += 1;
            }
            self.scans.push_back(scan);
            self.scan_deadline = Some(self.now + secs(self.scan_patience_s()));
        }
    }

    /// The longest wait for the next scan: [`HostTiming::scan_timeout_s`],
    /// plus the scans a mean waits for beyond the first.
    ///
    /// [`HostTiming::scan_timeout_s`]: super::HostTiming::scan_timeout_s
    pub(super) fn scan_patience_s(&self) -> f64 {
        let kind = self.streaming.unwrap_or(self.options.stream);
        let extra_scans = f64::from(kind.scans_per_telegram().saturating_sub(1));
        self.options.timing.scan_timeout_s + extra_scans * self.variant.scan_duration_s()
    }

    /// The scan a telegram of the stream completes; `None` for a partial
    /// turn, and (counted as rejected) for values that do not fit: another
    /// reply, other units, a header other than the one asked for, or a
    /// number of values other than the stream's.
    pub(super) fn scan_of(&mut self, telegram: &Telegram) -> Option<Scan> {
        let kind = self.streaming?;
        let values = Response::parse(&telegram.payload)
            .ok()
            .and_then(|response| values_of(kind, &response.reply))
            .filter(|values| values.units == self.units);
        let Some(values) = values else {
            return self.reject();
        };
        let t = self.arrived.as_secs_f64();
        let on_line = telegram.wire_len() as f64 * self.baud.byte_time_s();
        let latency = self.options.timing.latency_s;
        let variant = self.variant;
        let (words, t_start, scan_index) = match (kind, values.partial) {
            (StreamKind::Partial, Some(_)) => {
                let Ok(turn) = values.turn(variant) else {
                    return self.reject();
                };
                let turn_end = (turn + 1) as f64 * scan::MIRROR_TURN_S;
                let tag = (t - on_line - turn_end - latency, values.scan_index);
                match self.reassembler.push(&values, tag) {
                    Ok(Some((words, (t0, index)))) => (words, t0, index),
                    Ok(None) => return None,
                    Err(_) => return self.reject(),
                }
            }
            // A full scan's telegram, or a mean's, leaves when the (last)
            // scan ends.
            (_, None) => {
                let t0 = t - on_line - variant.scan_duration_s() - latency;
                (values.words, t0, values.scan_index)
            }
            _ => return self.reject(),
        };
        let beams = kind.beams(variant);
        if words.len() != beams.len() {
            return self.reject();
        }
        let index = self.numbering.next(
            t_start,
            scan_index,
            variant.scan_duration_s(),
            kind.scans_per_telegram(),
        );
        // Only the device's own count says which scan this is for sure; a
        // number guessed from the time would carry its guess into the time.
        let t_start = match scan_index {
            Some(_) => self
                .scan_clock
                .start_s(index, t_start, variant.scan_duration_s()),
            None => t_start,
        };
        let header = ScanHeader {
            index,
            variant,
            units: self.units,
            t_s: t_start,
        };
        let mut scan = self
            .spare
            .pop()
            .unwrap_or_else(|| Scan::with_variant(variant, self.units));
        if fill_subrange(&mut scan, header, self.measuring_mode, beams.start, &words).is_err() {
            self.spare.push(scan);
            return self.reject();
        }
        Some(scan)
    }

    pub(super) fn reject(&mut self) -> Option<Scan> {
        self.stats.rejected += 1;
        None
    }
}

/// The measured values of `reply` when it is a telegram of stream `kind`
/// with the header (scans averaged, subrange) that the stream asked for.
fn values_of(kind: StreamKind, reply: &Reply) -> Option<MeasuredValues> {
    let mode = reply.stream_mode();
    let fits = match kind {
        StreamKind::Partial => mode == OperatingMode::StreamAll,
        other => mode == other.mode(),
    };
    reply.measured_values().filter(|_| fits).cloned()
}

/// Scan numbers from the device's real-time index or from time. Without
/// the device's index, a stream of means (one telegram per `n` scans)
/// steps in whole means, so that a telegram read a scan late is not taken
/// for a scan dropped.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Numbering {
    last: Option<(u64, f64, Option<u8>)>,
}

impl Numbering {
    pub(super) fn next(
        &mut self,
        t_s: f64,
        device_index: Option<u8>,
        period_s: f64,
        scans_per_telegram: u8,
    ) -> u64 {
        let index = match (self.last, device_index) {
            (None, index) => index.map_or(0, u64::from),
            (Some((last, _, Some(prev))), Some(now)) => {
                let step = now.wrapping_sub(prev);
                last + if step == 0 { 256 } else { u64::from(step) }
            }
            (Some((last, t_last, _)), _) => {
                let n = u64::from(scans_per_telegram.max(1));
                let telegrams = ((t_s - t_last) / (n as f64 * period_s)).round();
                last + n * if telegrams >= 1.0 {
                    telegrams as u64
                } else {
                    1
                }
            }
        };
        self.last = Some((index, t_s, device_index));
        index
    }
}

/// How many scans back the scan clock looks for the least late one (about
/// 5 s at 0.5°).
const SCAN_CLOCK_WINDOW: u64 = 192;

/// Takes the lateness out of the scans' start times, for scans numbered
/// by the device's real-time index. The device measures
/// one scan per scan period, so scan n starts at `a + n × period`; each
/// estimate from the receive time is that plus however late the bytes
/// were read (the operating system, a loaded host, a device thread that
/// fell behind), never less. So the clock keeps the smallest
/// `estimate − n × period` over the last [`SCAN_CLOCK_WINDOW`] scans as `a`
/// (a window, so that a device clock a few ppm off the nominal period is
/// followed) and gives every scan `a + n × period`. It starts afresh when
/// the period changes or the numbering goes back or jumps past the window.
#[derive(Clone, Debug, Default)]
pub(super) struct ScanClock {
    period_s: f64,
    offsets: std::collections::VecDeque<(u64, f64)>,
}

impl ScanClock {
    /// The start of scan `index`, estimated at `estimate_s`.
    pub(super) fn start_s(&mut self, index: u64, estimate_s: f64, period_s: f64) -> f64 {
        let restart = period_s != self.period_s
            || self
                .offsets
                .back()
                .is_some_and(|&(last, _)| index <= last || index - last > SCAN_CLOCK_WINDOW);
        if restart {
            self.offsets.clear();
            self.period_s = period_s;
        }
        let offset = estimate_s - index as f64 * period_s;
        // Offsets not below the new one can never be the minimum again.
        while self.offsets.back().is_some_and(|&(_, o)| o >= offset) {
            self.offsets.pop_back();
        }
        self.offsets.push_back((index, offset));
        while self
            .offsets
            .front()
            .is_some_and(|&(i, _)| i + SCAN_CLOCK_WINDOW < index)
        {
            self.offsets.pop_front();
        }
        let least = self.offsets.front().map_or(offset, |&(_, o)| o);
        index as f64 * period_s + least
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scan_clock_takes_out_the_lateness() {
        let mut clock = ScanClock::default();
        let period = 0.02664;
        // Scan n truly starts at 1.0 + n × period; the reads are late by
        // up to 30 ms, and scan 0 by nothing.
        let late = [0.0, 0.004, 0.030, 0.001, 0.012, 0.0, 0.025];
        for (n, l) in late.iter().enumerate() {
            let truth = 1.0 + n as f64 * period;
            let t = clock.start_s(n as u64, truth + l, period);
            assert!((t - truth).abs() < 1e-9, "scan {n}: {t} vs {truth}");
        }
    }

    #[test]
    fn the_scan_clock_follows_the_window_and_restarts() {
        let mut clock = ScanClock::default();
        let period = 0.01332;
        // One very early estimate (a clock step), then steady ones 5 ms
        // later: after the window it no longer counts.
        clock.start_s(0, -0.005, period);
        let n = SCAN_CLOCK_WINDOW + 1;
        let t = clock.start_s(n, n as f64 * period, period);
        assert!((t - n as f64 * period).abs() < 1e-9);
        // A new period starts afresh.
        let t = clock.start_s(n + 1, 7.0, 0.02664);
        assert_eq!(t, 7.0);
    }

    #[test]
    fn numbering_follows_the_device_counter_across_wraps() {
        let mut n = Numbering::default();
        assert_eq!(n.next(0.0, Some(250), 0.0266, 1), 250);
        assert_eq!(n.next(0.2, Some(2), 0.0266, 1), 258);
        assert_eq!(n.next(0.4, Some(10), 0.0266, 1), 266);
    }

    #[test]
    fn numbering_from_time_counts_dropped_scans() {
        let mut n = Numbering::default();
        let d = 0.02664;
        assert_eq!(n.next(1.0, None, d, 1), 0);
        assert_eq!(n.next(1.0 + 8.0 * d + 0.004, None, d, 1), 8);
        assert_eq!(n.next(1.0 + 8.0 * d + 0.004 + 0.001, None, d, 1), 9);
    }

    #[test]
    fn numbering_means_from_time_steps_in_whole_means() {
        let mut n = Numbering::default();
        let d = 0.02664;
        assert_eq!(n.next(1.0, None, d, 4), 0);
        // Read a scan and a half late: still the next mean.
        assert_eq!(n.next(1.0 + 5.5 * d, None, d, 4), 4);
        // Two means later (one dropped).
        assert_eq!(n.next(1.0 + 13.5 * d, None, d, 4), 12);
    }
}
