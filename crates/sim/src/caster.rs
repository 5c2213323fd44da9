//! The seam between the simulated scanner and the geometry it looks at.
//!
//! The scanner asks a [`Caster`] for the first surface along a ray and what
//! that surface is made of; the world's rapier colliders answer by default,
//! and anything faster (a GPU caster, a voxel grid) can take their place by
//! implementing the same trait.

use nalgebra::{Point3, Vector3};
use scan::HitTruth;

/// How a glass pane treats a beam, as probabilities that depend on the
/// angle of incidence φ (0 = along the normal):
///
/// - return to the sensor: `diffuse_return + return_at_normal · exp(−(φ / return_width)²)`
///   (a specular flash near normal incidence, plus the faint scatter of dirt),
/// - mirror the beam: `mirror_at_grazing · R(φ)` of what is left, where
///   `R(φ) = R0 + (1 − R0)(1 − cos φ)⁵` is Schlick's approximation of the
///   Fresnel reflectance of glass (R0 = 4 %): little at normal incidence,
///   rising steeply towards grazing,
/// - otherwise pass through to whatever lies behind.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct GlassOptics {
    /// Peak specular return at normal incidence, 0..1.
    pub return_at_normal: f64,
    /// Angular width of the specular return, radians.
    pub return_width_rad: f64,
    /// Return at any angle (dust, coatings), 0..1.
    pub diffuse_return: f64,
    /// Share of the non-returned light mirrored at grazing incidence, 0..1.
    pub mirror_at_grazing: f64,
}

/// Glass's reflectance at normal incidence ((n − 1)/(n + 1))² for n ≈ 1.5.
pub const GLASS_R0: f64 = 0.04;

/// Schlick's approximation of the Fresnel reflectance of glass at incidence `phi_rad`.
pub fn schlick_reflectance(phi_rad: f64) -> f64 {
    GLASS_R0 + (1.0 - GLASS_R0) * (1.0 - phi_rad.cos().clamp(0.0, 1.0)).powi(5)
}

/// What a glass pane did with one beam.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum GlassOutcome {
    /// The pane itself returned the beam.
    Return,
    /// The beam went through to what lies behind.
    Transmit,
    /// The pane mirrored the beam.
    Mirror,
}

impl GlassOptics {
    /// The probabilities (return, mirror, transmit) at incidence `phi_rad`.
    pub fn probabilities(&self, phi_rad: f64) -> (f64, f64, f64) {
        let phi = phi_rad.abs().min(std::f64::consts::FRAC_PI_2);
        let width = self.return_width_rad.max(1e-9);
        let ret = (self.diffuse_return + self.return_at_normal * (-(phi / width).powi(2)).exp())
            .clamp(0.0, 1.0);
        let mirror =
            ((1.0 - ret) * self.mirror_at_grazing * schlick_reflectance(phi)).clamp(0.0, 1.0 - ret);
        (ret, mirror, 1.0 - ret - mirror)
    }

    /// The outcome for a uniform draw `u` in [0, 1).
    pub fn outcome(&self, phi_rad: f64, u: f64) -> GlassOutcome {
        let (ret, mirror, _) = self.probabilities(phi_rad);
        if u < ret {
            GlassOutcome::Return
        } else if u < ret + mirror {
            GlassOutcome::Mirror
        } else {
            GlassOutcome::Transmit
        }
    }
}

/// The optical properties of a surface.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Optics {
    /// Diffuse reflectivity, 0..1 (above 1 for retro-reflectors).
    pub remission: f64,
    /// Set for glass.
    pub glass: Option<GlassOptics>,
    /// The share of the returned light that is specular (returned only near
    /// the normal), 0..1; 0 for a matt (Lambertian) surface.
    pub specular: f64,
    /// A mirror's reflectance, 0..1; 0 for anything but a mirror.
    pub mirror: f64,
}

impl Optics {
    /// A matt surface of this remission.
    pub const fn matt(remission: f64) -> Optics {
        Optics {
            remission,
            glass: None,
            specular: 0.0,
            mirror: 0.0,
        }
    }
}

/// The first surface along a ray.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct CastHit<K> {
    /// Distance from the ray's origin, metres.
    pub range_m: f64,
    /// Where the ray met the surface.
    pub point: Point3<f64>,
    /// The surface normal there, unit length, facing the ray.
    pub normal: Vector3<f64>,
    /// What the surface belongs to.
    pub truth: HitTruth,
    /// What it is made of.
    pub optics: Optics,
    /// The collider hit, to step past it when a beam goes through or off glass.
    pub key: K,
}

/// Geometry that answers ray casts.
pub trait Caster {
    /// Names one collider, so a continued ray can skip it.
    type Key: Copy + Eq;

    /// The first surface along the ray from `origin` in the unit direction
    /// `dir` within `max_range_m`, skipping the collider `exclude`.
    fn cast(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
        exclude: Option<Self::Key>,
    ) -> Option<CastHit<Self::Key>>;

    /// Moves whatever moves (people) to where it is at `t_s`.
    fn set_time(&mut self, t_s: f64);

    /// Sets how walking person `o` has made way for the robot, from the
    /// next [`Caster::set_time`] on ([`world::World::set_detour`]); a scene
    /// without people ignores it.
    fn set_detour(&mut self, o: world::ObstacleIndex, detour: world::Detour) {
        let _ = (o, detour);
    }

    /// Announces a fan of rays to come: the beams of one scan, all starting
    /// near one origin and running (nearly) in one plane. A caster may
    /// prepare for them (cull its geometry to the fan's slab, sort it by
    /// bearing); it must still answer every [`Caster::cast`] exactly, in the
    /// fan or not. The default does nothing.
    fn prepare_fan(&mut self, fan: &Fan) {
        let _ = fan;
    }
}

/// Rays that share (nearly) one origin and one plane: every ray of the fan
/// starts within `origin_spread_m` of `origin`, has `|dir · normal| ≤
/// out_of_plane` and reaches no further than `max_range_m`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Fan {
    /// Where the rays start (near enough).
    pub origin: Point3<f64>,
    /// The plane's unit normal.
    pub normal: Vector3<f64>,
    /// How far any ray's origin is from `origin`, metres.
    pub origin_spread_m: f64,
    /// The largest `|dir · normal|` of the rays' unit directions.
    pub out_of_plane: f64,
    /// The longest cast, metres.
    pub max_range_m: f64,
}

impl Fan {
    /// The fan that covers `rays` (origin, unit direction) in the plane of
    /// `normal` through the first ray's origin. `None` for no rays.
    pub fn covering(
        rays: &[(Point3<f64>, Vector3<f64>)],
        normal: Vector3<f64>,
        max_range_m: f64,
    ) -> Option<Fan> {
        let origin = rays.first()?.0;
        let (spread, out) = rays.iter().fold((0.0f64, 0.0f64), |(s, o), (p, d)| {
            (s.max((p - origin).norm()), o.max(d.dot(&normal).abs()))
        });
        Some(Fan {
            origin,
            normal,
            origin_spread_m: spread,
            out_of_plane: out,
            max_range_m,
        })
    }

    /// Whether a cast from `origin` along `dir` within `max_range_m` is one
    /// of the fan's rays (within its bounds).
    pub fn holds(&self, origin: &Point3<f64>, dir: &Vector3<f64>, max_range_m: f64) -> bool {
        max_range_m <= self.max_range_m
            && (origin - self.origin).norm() <= self.origin_spread_m
            && dir.dot(&self.normal).abs() <= self.out_of_plane
    }
}
