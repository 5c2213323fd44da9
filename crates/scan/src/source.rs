//! The one interface every producer of scans implements, and the one a
//! virtual device asks of the scans it serves.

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

/// A scan source that can be asked for another variant or units, as a
/// virtual LMS 200 does when its host commands a variant (0x3B) or units
/// (0x77).
///
/// The default `set_format` declines; the device then serves what the
/// source delivers in its own format (see `lms200::Device::mirror_turn`):
/// ranges are always quantised to the device's units, and beams the source
/// lacks at the device's angles are sent as invalid. A source that can
/// measure any variant (the simulator) implements `set_format` and returns
/// `true`. No trait objects are involved: the device is generic over its
/// source.
///
/// ```
/// use scan::{ConfigurableSource, FixedFormat, Scan, ScanSource, Units, Variant};
///
/// struct Empty;
/// impl ScanSource for Empty {
///     type Error = std::convert::Infallible;
///     fn next_scan(&mut self, _: &mut Scan) -> Result<bool, Self::Error> { Ok(false) }
///     fn format(&self) -> (Variant, Units) { (Variant::FOV180_RES1, Units::Mm) }
/// }
/// let mut fixed = FixedFormat(Empty);
/// assert!(!fixed.set_format(Variant::FOV100_RES025, Units::Cm));
/// ```
pub trait ConfigurableSource: ScanSource {
    /// Asks the source to deliver `variant` in `units` from its next scan
    /// on. Returns `true` when it will.
    fn set_format(&mut self, variant: Variant, units: Units) -> bool {
        let _ = (variant, units);
        false
    }
}

/// Wraps any scan source as a [`ConfigurableSource`] that keeps its format.
#[derive(Clone, Debug)]
pub struct FixedFormat<S>(pub S);

impl<S: ScanSource> ScanSource for FixedFormat<S> {
    type Error = S::Error;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, S::Error> {
        self.0.next_scan(scan)
    }
    fn format(&self) -> (Variant, Units) {
        self.0.format()
    }
}

impl<S: ScanSource> ConfigurableSource for FixedFormat<S> {}

/// Wraps a scan source so that its first error ends the stream instead of
/// failing it: what came before is kept, and the error is there to report
/// ([`UntilError::error`]). For logs cut short, where the scans read so far
/// are worth mapping.
///
/// ```
/// use scan::{Scan, ScanSource, Units, UntilError, Variant};
///
/// /// Two scans, then an error.
/// struct Cut(u32);
/// impl ScanSource for Cut {
///     type Error = std::io::Error;
///     fn next_scan(&mut self, _: &mut Scan) -> Result<bool, Self::Error> {
///         self.0 += 1;
///         if self.0 > 2 { Err(std::io::Error::other("cut")) } else { Ok(true) }
///     }
///     fn format(&self) -> (Variant, Units) { (Variant::FOV180_RES1, Units::Mm) }
/// }
/// let mut source = UntilError::new(Cut(0));
/// let mut scan = Scan::with_variant(Variant::FOV180_RES1, Units::Mm);
/// assert!(source.next_scan(&mut scan).unwrap());
/// assert!(source.next_scan(&mut scan).unwrap());
/// assert!(!source.next_scan(&mut scan).unwrap());
/// assert!(!source.next_scan(&mut scan).unwrap());
/// assert_eq!(source.error().unwrap().to_string(), "cut");
/// assert_eq!(source.delivered(), 2);
/// ```
#[derive(Debug)]
pub struct UntilError<S: ScanSource> {
    source: S,
    error: Option<S::Error>,
    delivered: u64,
}

impl<S: ScanSource> UntilError<S> {
    /// Wraps `source`.
    pub fn new(source: S) -> UntilError<S> {
        UntilError {
            source,
            error: None,
            delivered: 0,
        }
    }

    /// The error that ended the stream, if one did.
    pub fn error(&self) -> Option<&S::Error> {
        self.error.as_ref()
    }

    /// How many scans were delivered.
    pub fn delivered(&self) -> u64 {
        self.delivered
    }

    /// The source itself.
    pub fn inner(&self) -> &S {
        &self.source
    }
}

impl<S: ScanSource> ScanSource for UntilError<S> {
    type Error = std::convert::Infallible;
    fn next_scan(&mut self, scan: &mut Scan) -> Result<bool, Self::Error> {
        if self.error.is_some() {
            return Ok(false);
        }
        match self.source.next_scan(scan) {
            Ok(more) => {
                self.delivered += u64::from(more);
                Ok(more)
            }
            Err(e) => {
                self.error = Some(e);
                Ok(false)
            }
        }
    }
    fn format(&self) -> (Variant, Units) {
        self.source.format()
    }
}
