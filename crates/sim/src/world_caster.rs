//! The world's rapier colliders as the scanner's caster: the same geometry
//! physics uses.

use nalgebra::{Point3, Vector3};
use scan::HitTruth;
use world::{ColliderKey, Material, Target, World};

use crate::caster::{CastHit, Caster, GlassOptics, Optics};

/// The optics of a world material.
pub fn optics_of(material: &Material) -> Optics {
    Optics {
        remission: material.remission,
        glass: material.glass.map(|g| GlassOptics {
            return_at_normal: g.return_at_normal,
            return_width_rad: g.return_width_deg.to_radians(),
            diffuse_return: g.diffuse_return,
            mirror_at_grazing: g.mirror_at_grazing,
        }),
        specular: material.specular,
        mirror: material.mirror,
    }
}

impl Caster for World {
    type Key = ColliderKey;

    fn cast(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
        exclude: Option<ColliderKey>,
    ) -> Option<CastHit<ColliderKey>> {
        let hit = self.cast_ray(origin, dir, max_range_m, exclude)?;
        Some(CastHit {
            range_m: hit.range_m,
            point: hit.point,
            normal: hit.normal,
            truth: match hit.target {
                Target::Floor => HitTruth::Floor,
                Target::Obstacle(o) => HitTruth::Obstacle(o),
            },
            optics: optics_of(self.material(hit.material)),
            key: hit.collider,
        })
    }

    fn set_time(&mut self, t_s: f64) {
        World::set_time(self, t_s);
    }

    fn set_detour(&mut self, o: world::ObstacleIndex, detour: world::Detour) {
        World::set_detour(self, o, detour);
    }
}
