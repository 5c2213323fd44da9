//! When the periodic channels are due: the map a few times a second, the
//! world's full scene every scene period and its moving obstacles every map
//! period. Shared by the recorder and the live view, so a recording and a
//! live session carry the same frames.

/// What part of the world's scene is due.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum SceneDue {
    /// Every obstacle (the first scene, and then every scene period).
    All,
    /// Only the obstacles that move.
    Moving,
}

/// The clock of the periodic channels, on the scans' time.
#[derive(Clone, Debug)]
pub(crate) struct Schedule {
    map_period_s: f64,
    scene_period_s: f64,
    next_map_s: f64,
    next_scene_s: f64,
    next_movers_s: f64,
    world_sent: bool,
}

impl Schedule {
    /// A schedule with nothing sent yet: the first map and scene are due at once.
    pub fn new(map_period_s: f64, scene_period_s: f64) -> Schedule {
        Schedule {
            map_period_s,
            scene_period_s,
            next_map_s: f64::NEG_INFINITY,
            next_scene_s: f64::NEG_INFINITY,
            next_movers_s: f64::NEG_INFINITY,
            world_sent: false,
        }
    }

    /// True (once) when a map frame is due at `t_s`.
    pub fn map_due(&mut self, t_s: f64) -> bool {
        if t_s < self.next_map_s {
            return false;
        }
        self.next_map_s = next_due(self.next_map_s, t_s, self.map_period_s);
        true
    }

    /// True until the first scene has been taken.
    pub fn first_scene(&self) -> bool {
        !self.world_sent
    }

    /// What part of the scene is due at `t_s`, if any (and counts it as sent).
    pub fn scene_due(&mut self, t_s: f64) -> Option<SceneDue> {
        let due = if t_s >= self.next_scene_s || !self.world_sent {
            self.next_scene_s = next_due(self.next_scene_s, t_s, self.scene_period_s);
            self.next_movers_s = next_due(self.next_movers_s, t_s, self.map_period_s);
            SceneDue::All
        } else if t_s >= self.next_movers_s {
            self.next_movers_s = next_due(self.next_movers_s, t_s, self.map_period_s);
            SceneDue::Moving
        } else {
            return None;
        };
        self.world_sent = true;
        Some(due)
    }
}

/// The next time a periodic record is due after one at `now`.
fn next_due(previous_due: f64, now: f64, period_s: f64) -> f64 {
    let period = if period_s.is_finite() && period_s > 0.0 {
        period_s
    } else {
        0.0
    };
    if previous_due.is_finite() && now - previous_due < period {
        previous_due + period
    } else {
        now + period
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_frames_keep_their_period_without_drifting() {
        let mut s = Schedule::new(0.25, 1.0);
        // Scans every 0.1 s: due at 0, then the first scan at or after 0.25, 0.5, ...
        let due: Vec<u32> = (0..12u32)
            .filter(|&i| s.map_due(f64::from(i) * 0.1))
            .collect();
        assert_eq!(due, [0, 3, 5, 8, 10]);
    }

    #[test]
    fn the_first_scene_is_whole_then_movers_between_full_scenes() {
        let mut s = Schedule::new(0.25, 1.0);
        assert!(s.first_scene());
        assert_eq!(s.scene_due(0.0), Some(SceneDue::All));
        assert!(!s.first_scene());
        assert_eq!(s.scene_due(0.1), None);
        assert_eq!(s.scene_due(0.3), Some(SceneDue::Moving));
        assert_eq!(s.scene_due(1.05), Some(SceneDue::All));
    }
}
