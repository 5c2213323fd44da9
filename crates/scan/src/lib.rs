//! Scans as a SICK LMS 200 sends them, and the vocabulary every other crate
//! of the bench shares: the device's variants and units, the scanner's mount
//! on the vehicle and a beam's ray ([`BeamRay`]: where it meets the floor),
//! planar poses, the [`ScanSource`] trait that the
//! simulator, the serial driver and recordings implement, and
//! [`ConfigurableSource`], a source a virtual device can ask for another
//! variant or units.
//!
//! Angles follow the device: 0° is to the right, 90° straight ahead, 180° to
//! the left, values in ascending order. Units inside are SI (metres,
//! radians, seconds).
//!
//! ```
//! use scan::{Mount, Units, Variant};
//!
//! let variant: Variant = "180/0.5".parse().unwrap();
//! assert_eq!(variant.values(), 361);
//! assert_eq!(variant.angle_deg(180), 90.0);
//! // 0.5° takes two interlaced mirror turns of 13.32 ms.
//! assert!((variant.scan_duration_s() - 0.02664).abs() < 1e-12);
//!
//! let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
//! let ahead = mount.centre_beam_floor_distance_m().unwrap();
//! assert!((ahead - 5.175).abs() < 1e-3);
//!
//! assert_eq!(Units::Mm.quantise(5.2914), Some(5.291));
//! assert_eq!(Units::Mm.quantise(9.0), None); // beyond 8.183 m: no echo
//! ```

mod mount;
mod pose;
mod ray;
mod scan;
mod source;
mod variant;

pub use mount::{Mount, MountError, beam_direction_sensor};
pub use pose::{Attitude, Motion, Pose2, StampedPose, wrap_angle};
pub use ray::BeamRay;
pub use scan::{Beam, BeamTruth, HitTruth, Reading, Scan};
pub use source::{ConfigurableSource, FixedFormat, ScanSource, UntilError};
pub use variant::{
    Fov, MIRROR_TURN_S, NO_ECHO_CODE, Resolution, Units, UnknownUnits, UnknownVariant, Variant,
};
