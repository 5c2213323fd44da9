//! The simulated SICK LMS 200: a tilted scanner on a moving vehicle, cast
//! ray by ray against the world's geometry.
//!
//! What it reproduces of the real device:
//!
//! - every variant (180° at 1° or 0.5°, 100° at 1°, 0.5° or 0.25°), values in
//!   ascending angle, 0.5° and 0.25° built from two or four interlaced mirror
//!   turns of 13.32 ms, each value at its own time and so from its own
//!   sensor pose while the vehicle moves;
//! - ranges quantised to the units (1 mm to 8.183 m, 10 mm to 81.83 m), no
//!   echo beyond them, and a shorter reach on dark surfaces
//!   (10 m at 10 % remission, growing with the square root of remission);
//! - the datasheet's noise: σ = 5 mm per shot plus a systematic error within
//!   ±15 mm that belongs to the device (its seed) and so does not average
//!   out over shots of the same target;
//! - glass that returns the beam, lets it through to what lies behind, or
//!   mirrors it, with probabilities that depend on the angle of incidence
//!   (a specular flash near the normal, Fresnel reflectance after Schlick
//!   towards grazing), an echo through or off a pane weakened on its way
//!   back by the pane's transmittance or reflectance; and sunlight that
//!   dazzles (0x1FFE);
//! - the real beam ([`EchoModel::LMS200`], on by default; [`EchoModel::IDEAL`]
//!   gives thin rays answered as at normal incidence): below;
//! - ground truth per beam: what it hit, the noise-free range, whether the
//!   range mixes two surfaces, and the echo's strength.
//!
//! Every random draw is a pure function of (seed, scan, beam, purpose): the
//! same seed gives the same bytes on any machine and thread count.
//!
//! The geometry comes through the [`Caster`] trait: a [`SceneWorld`] (a
//! world with its [`SceneCaster`], below) is what scenarios, sweeps and the
//! virtual device cast against; the rapier colliders of a [`world::World`]
//! are the reference the scene caster is tested against; an
//! [`AnalyticScene`] is the closed-form reference of the scanner's own
//! tests.
//!
//! # The real beam
//!
//! The LMS 200's beam diverges by 0.25° (4.4 mrad; SICK, *LMS 200 / LMS
//! 211 / LMS 220 / LMS 221 / LMS 291 Laser Measurement Systems, Technical
//! Description*): its spot is 2.2 cm across at 5 m, half the 4.4 cm between
//! 0.5° beams there. [`EchoModel`] samples it with [`SPOT_RAYS`] sub-rays
//! (the centre with 0.4 of the light, four on the rim in and across the
//! scan plane with 0.15 each) and turns what they meet into one reading
//! the way a pulsed time-of-flight receiver does:
//!
//! - each sub-ray's echo is its share of the light times the surface's
//!   remission times what the surface sends back at its incidence φ,
//!   `(1 − s) cos φ + s exp(−(φ / 5°)²)` for a specular share `s`
//!   (Lambert's cosine law for the diffuse part, the usual model of lidar
//!   intensity, see Kashani et al., "A Review of LIDAR Radiometric
//!   Processing", *Sensors* 15, 2015; a narrow specular lobe for glossy
//!   surfaces), times the panes' losses on the way, over the range
//!   squared; relative to the weakest the device detects (a 10 % surface
//!   at 10 m, at normal incidence, with the whole spot: SICK's figure);
//! - echoes within one pulse depth (0.5 m, an estimate) of the nearest
//!   merge into one, read at their strength-weighted mean range: where the
//!   spot straddles an edge with a surface less than that behind it, the
//!   range lies between the two — the *mixed pixels* the LMS 200 is known
//!   for (Ye and Borenstein, "Characterization of a 2-D Laser Scanner for
//!   Mobile Robot Obstacle Negotiation", ICRA 2002; SICK's later scanners
//!   carry an "edge filter" against exactly these); the device reads the
//!   first merged echo strong enough, so a pole thinner than the spot is
//!   seen when enough of the spot lands on it, and a grazed floor fades
//!   before the geometric reach (a vinyl floor from 1.1 m at about 7.3 m,
//!   a polished one nearer);
//! - a mirror (a material with a reflectance) mirrors every beam that meets
//!   it obliquely, weakened by its reflectance, and flashes back only a beam
//!   within 0.5° of its normal: the device reads the path to what the
//!   mirror shows, along the beam's own direction;
//! - a glass pane answers by where (5 cm cells) and at what angle (1° bins)
//!   a beam meets it: the same pane seen the same way does the same scan
//!   after scan, with a tenth of the draw made afresh per shot.
//!
//! # The scene caster
//!
//! [`SceneCaster`] is a faster caster over the same geometry as a world's
//! rapier colliders, built once from a [`world::World`]: every part of every
//! obstacle and the floor's slabs ([`world::World::floor_parts`]) as f64
//! primitives (oriented boxes, cylinders with caps, balls, capsules, each
//! through its part's pose inverted), intersected in closed form. The fixed
//! ones sit in a bounding volume hierarchy (flat array, split by the
//! surface-area heuristic, walked front to back); walking people are kept
//! apart, re-posed by [`Caster::set_time`] exactly as
//! [`world::World::set_time`] moves them, and tested behind a bounding
//! ball. [`Lms200Sim::measure`] announces each scan's beams as a [`Fan`]
//! ([`Caster::prepare_fan`]): the scene caster then culls the hierarchy to
//! the slab the beams stay in, bins what is left by bearing in the scan
//! plane and sorts each bin by distance, so a beam tests the few
//! primitives of its bin, nearest first. Rays outside the fan (through or
//! off glass, or a cast of one's own) walk the hierarchy. Its keys
//! ([`PrimKey`]) name one primitive; [`SceneCaster::part_of`] maps one to
//! the world's (obstacle, part).
//!
//! It answers what [`world::World::cast_ray`] answers: nothing for
//! non-finite input or no range, range 0 and a normal facing back along the
//! ray from inside (or on) a solid, unit normals facing the ray, the same
//! truth and optics. Its precision is f64's: it agrees with the analytic
//! scene to 1e-13 m. The rapier path is f32 (a relative 2⁻²⁴ of the
//! coordinates in the ray, the collider poses and the arithmetic), so on
//! boxes, capsules and the floor the two agree to a few micrometres
//! (5.6 µm at most within 60° of the normal on the bundled worlds, more at
//! grazing incidence, as δ / cos φ). They differ more where rapier is
//! coarse: parry casts on cylinders by GJK, which stops short of the
//! surface or past a rim by up to millimetres (tens of millimetres along
//! the ray at grazing incidence), and solves balls with a quadratic whose
//! discriminant cancels (ε D² / r at a distance D). And where the answer
//! sits on a knife edge — a beam along a face's plane or grazing an edge, or
//! two parts' faces at the same range — the two may pick differently; in
//! the tests about one beam in 3500 does, each within rapier's own error of
//! the other's answer.
//!
//! ```
//! use nalgebra::Point3;
//! use scan::{Mount, Pose2, Reading, Scan, ScanSource, Units, Variant};
//! use sim::{AnalyticScene, Drive, EchoModel, LaserConfig, NoiseModel, Optics, OdometryModel, SimSource};
//!
//! // A bare floor, the seed paper's mount: 12° down at 1.1 m; thin rays
//! // (the real beam's spot averages its floor ranges: a millimetre off).
//! let floor = AnalyticScene { floor: Some(Optics::matt(0.5)), bodies: vec![] };
//! let mount = Mount::from_tilt_height_deg(12.0, 1.1).unwrap();
//! let mut laser = LaserConfig::new(Variant::FOV180_RES05, Units::Mm, mount, 7);
//! laser.noise = NoiseModel::off();
//! laser.echo = EchoModel::IDEAL;
//! let drive = Drive::stationary(Pose2::default());
//! let mut source = SimSource::new(floor, laser, drive, OdometryModel::default(), Some(0.0));
//!
//! let mut scan = Scan::with_variant(Variant::FOV180_RES05, Units::Mm);
//! assert!(source.next_scan(&mut scan).unwrap());
//! // The centre beam (90°) meets the floor at H / sin θ = 5.291 m.
//! assert_eq!(scan.beams[180].reading, Reading::Range(5.291));
//! // The beam at 30° would reach the floor beyond 8.183 m: no echo.
//! assert_eq!(scan.beams[60].reading, Reading::NoEcho);
//! ```

mod analytic;
mod attitude;
mod caster;
mod course;
mod drive;
mod laser;
pub mod rng;
mod scene_caster;
mod scene_world;
mod source;
mod steer;
mod world_caster;

pub use analytic::{AnalyticScene, Body, Shape};
pub use attitude::{AttitudeModel, Ground, ImuModel, Stance, TYPICAL_PITCH_DEG_PER_MPS2};
pub use caster::{
    CastHit, Caster, Fan, GLASS_R0, GlassOptics, GlassOutcome, Optics, schlick_reflectance,
};
pub use course::Course;
pub use drive::{DEFAULT_TURN_RATE_RAD_S, Drive, DriveError, Odometry, OdometryModel};
pub use laser::{
    EchoModel, LMS200_DIVERGENCE_RAD, LMS200_PULSE_DEPTH_M, LaserConfig, Lms200Sim,
    MAX_GLASS_EVENTS, NoiseModel, RANGE_AT_10_PERCENT_M, SPOT_RAYS, Sun,
};
pub use scene_caster::{PrimKey, SceneCaster};
pub use scene_world::SceneWorld;
pub use source::SimSource;
pub use steer::{Command, Limits, State, Steered, TICK_S};
pub use world_caster::optics_of;
