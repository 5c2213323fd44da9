//! The device's mean values (modes 0x26 and 0x28): each value averaged over
//! NN consecutive full scans, one result per NN scans.
//!
//! Neither SICK's listing as LMS200.md gives it nor sicktoolbox says how a
//! real LMS 200 averages a value that was not a distance in some of the
//! scans, so this model chooses, and says so: a value that was a distance in
//! all NN scans is the mean of the NN distance codes, rounded to the nearest
//! code (halves up); a value that was anything else (no echo, dazzled,
//! invalid) in any of the NN scans is sent as the special code it had in the
//! last scan that had one (a distance with mode 00's dazzle bit set counts as
//! dazzled), so that a blinded beam does not pass for a range.
//! Flag bits (fields A and B, dazzle) are not carried into a mean.

use crate::values::MeasuringMode;

/// Sums of value codes over the scans of one mean.
#[derive(Clone, Debug, Default)]
pub(crate) struct Averager {
    scans: u8,
    sums: Vec<u32>,
    special: Vec<Option<u16>>,
}

impl Averager {
    /// Forgets the scans summed so far (a new mean starts with the next scan).
    pub(crate) fn clear(&mut self) {
        self.scans = 0;
        self.sums.clear();
        self.special.clear();
    }

    /// Adds one scan's value words (in `mode`); when it is the `of`-th
    /// since the last mean, returns the means and starts again.
    pub(crate) fn push(&mut self, words: &[u16], mode: MeasuringMode, of: u8) -> Option<Vec<u16>> {
        if self.scans == 0 || self.sums.len() != words.len() {
            self.clear();
            self.sums.resize(words.len(), 0);
            self.special.resize(words.len(), None);
        }
        for ((sum, special), &word) in self.sums.iter_mut().zip(&mut self.special).zip(words) {
            match special_code(mode, word) {
                None => *sum += u32::from(word & mode.distance_mask()),
                code => *special = code,
            }
        }
        self.scans += 1;
        if self.scans < of.max(1) {
            return None;
        }
        let n = u32::from(self.scans);
        let means = self
            .sums
            .iter()
            .zip(&self.special)
            .map(|(&sum, special)| special.unwrap_or(((sum + n / 2) / n) as u16))
            .collect();
        self.clear();
        Some(means)
    }
}

/// The special code a value word stands for: its own when it is one, the
/// dazzled code for a distance with the dazzle bit of mode 00 set, `None`
/// for a distance.
fn special_code(mode: MeasuringMode, word: u16) -> Option<u16> {
    let code = word & mode.distance_mask();
    if code >= mode.no_echo_code() {
        Some(code)
    } else if mode == MeasuringMode::DEFAULT && word & (1 << 15) != 0 {
        Some(mode.dazzled_code())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn means_round_halves_up_and_specials_win() {
        let mode = MeasuringMode::DEFAULT;
        let mut averager = Averager::default();
        assert_eq!(averager.push(&[1000, 1, 0x1FF7, 7], mode, 2), None);
        // 1000 and 1003 → 1001.5 → 1002; 1 and 2 → 1.5 → 2; no echo then a
        // distance stays no echo; a word with the dazzle bit is dazzled.
        let means = averager.push(&[1003, 2, 500, 0x8000 | 9], mode, 2);
        assert_eq!(means, Some(vec![1002, 2, 0x1FF7, 0x1FFE]));
        // A fresh mean starts after each result.
        assert_eq!(averager.push(&[10, 10, 10, 10], mode, 2), None);
        assert_eq!(averager.push(&[20, 20, 20, 20], mode, 2), Some(vec![15; 4]));
    }
}
