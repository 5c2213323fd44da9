//! What the simulator's random draws are for. Every number is a
//! counter-based draw ([`draw::Key`]), a pure function of (seed, scan index,
//! beam index, purpose), so a run gives the same bytes on every machine and
//! thread count, and no draw depends on the order of others.

use draw::Key;

/// What a draw is for; each purpose is an independent stream.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Purpose {
    /// The statistical range noise of a shot (two draws: 0 and 1).
    RangeNoise = 1,
    /// The device's systematic range error (drawn once per device).
    Bias = 2,
    /// What a glass pane does with a beam (one draw per bounce).
    Glass = 3,
    /// Whether sunlight dazzles a beam.
    Dazzle = 4,
    /// Odometry drift.
    Odometry = 5,
    /// What a glass pane does at one place and angle (keyed by those, not
    /// by scan and beam).
    GlassSpot = 6,
    /// The IMU's error (one draw per angle and scan).
    Imu = 7,
}

impl Purpose {
    /// The key of this purpose's draws for beam `beam` of scan `scan`
    /// under `seed`.
    pub const fn key(self, seed: u64, scan: u64, beam: u64) -> Key {
        Key::new(seed, (scan, beam), self as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_purpose_is_its_own_stream() {
        let purposes = [
            Purpose::RangeNoise,
            Purpose::Bias,
            Purpose::Glass,
            Purpose::Dazzle,
            Purpose::Odometry,
            Purpose::GlassSpot,
            Purpose::Imu,
        ];
        for (i, a) in purposes.iter().enumerate() {
            for b in &purposes[i + 1..] {
                assert_ne!(a.key(7, 3, 100).bits(0), b.key(7, 3, 100).bits(0));
            }
        }
    }
}
