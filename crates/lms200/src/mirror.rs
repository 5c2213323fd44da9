//! The spinning mirror of a simulated LMS 200: it ends a turn every 13.32
//! ms and hands the device the scan the turn belongs to, fetched from a
//! source at the start of each scan. The virtual device on a
//! pseudo-terminal and the in-memory line both turn it.

use scan::{MIRROR_TURN_S, Scan, Units, Variant};

use crate::device::Device;
use scan::ConfigurableSource;

/// Where the mirror is, and the scan it is measuring.
#[derive(Clone, Debug)]
pub struct Mirror {
    next_end_s: f64,
    turn: usize,
    variant: Variant,
    scan: Scan,
    source_stopped: Option<String>,
}

impl Mirror {
    /// A mirror whose first turn ends one turn after time 0, measuring
    /// `variant`.
    pub fn new(variant: Variant) -> Mirror {
        Mirror {
            next_end_s: MIRROR_TURN_S,
            turn: 0,
            variant,
            scan: Scan::with_variant(variant, Units::Mm),
            source_stopped: None,
        }
    }

    /// When the next turn ends, seconds.
    pub fn next_end_s(&self) -> f64 {
        self.next_end_s
    }

    /// Why the source stopped, if it did (the device then measures nothing).
    pub fn source_stopped(&self) -> Option<&str> {
        self.source_stopped.as_deref()
    }

    /// Ends every turn due by `now_s`, fetching a scan from `source` at the
    /// start of each scan (in the device's variant and units, asking the
    /// source for them when they changed).
    pub fn turn<S: ConfigurableSource>(&mut self, device: &mut Device, source: &mut S, now_s: f64) {
        while self.next_end_s <= now_s {
            let (variant, units) = device.format();
            if self.turn == 0 || self.variant != variant {
                self.turn = 0;
                self.variant = variant;
                if self.source_stopped.is_none() {
                    self.fetch(source, variant, units);
                }
            }
            if self.source_stopped.is_none() {
                device.mirror_turn(self.next_end_s, &self.scan, self.turn);
            }
            self.turn = (self.turn + 1) % variant.resolution().turns();
            self.next_end_s += MIRROR_TURN_S;
        }
    }

    fn fetch<S: ConfigurableSource>(&mut self, source: &mut S, variant: Variant, units: Units) {
        if source.format() != (variant, units) {
            source.set_format(variant, units);
        }
        match source.next_scan(&mut self.scan) {
            Ok(true) => {}
            Ok(false) => self.source_stopped = Some("the source ended".to_string()),
            Err(e) => self.source_stopped = Some(e.to_string()),
        }
    }
}
