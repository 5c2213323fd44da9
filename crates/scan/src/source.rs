//! The one interface every producer of scans implements.

use crate::scan::Scan;
use crate::variant::{Units, Variant};

/// A stream of timestamped scans, each with the vehicle motion that goes with
/// it: the simulator, the LMS 200 serial driver and a recording all
/// implement it, and the mapper never knows which one it is reading.
///
/// The caller owns the buffer: `next_scan` fills it in place, so a steady
/// stream allocates nothing once the buffer has grown to the variant's size.
pub trait ScanSource {
    /// Why the source could not deliver a scan.
    type Error: std::error::Error + Send + Sync + 'static;

    /// Fills `scan` with the next scan. Returns `Ok(false)` when the stream
    /// has ended (the scan is then left cleared), `Err` when it failed.
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Self::Error>;

    /// The variant and units the source delivers.
    fn format(&self) -> (Variant, Units);
}

impl<S: ScanSource + ?Sized> ScanSource for &mut S {
    type Error = S::Error;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Self::Error> {
        (**self).next_scan(scan)
    }
    fn format(&self) -> (Variant, Units) {
        (**self).format()
    }
}

impl<S: ScanSource + ?Sized> ScanSource for Box<S> {
    type Error = S::Error;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Self::Error> {
        (**self).next_scan(scan)
    }
    fn format(&self) -> (Variant, Units) {
        (**self).format()
    }
}
