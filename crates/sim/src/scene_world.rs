//! A world together with its scene caster: what the simulator casts beams
//! against by default.

use nalgebra::{Point3, Vector3};
use world::World;

use crate::caster::{CastHit, Caster, Fan};
use crate::scene_caster::{PrimKey, SceneCaster};

/// A [`World`] and the [`SceneCaster`] built from it, kept at the same
/// time: beams are cast by the scene caster (closed form, several times
/// faster than rapier and exact on round shapes), while the world answers
/// everything else (ground truth, the judge's footprints, figures) with
/// its people where the beams see them.
#[derive(Clone, Debug)]
pub struct SceneWorld {
    world: World,
    scene: SceneCaster,
}

impl SceneWorld {
    /// The world and its scene caster, at the world's current time.
    pub fn new(world: World) -> SceneWorld {
        let mut scene = SceneCaster::new(&world);
        scene.set_time(world.time_s());
        SceneWorld { world, scene }
    }

    /// The world, at the time of the last [`Caster::set_time`].
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The scene caster.
    pub fn scene(&self) -> &SceneCaster {
        &self.scene
    }

    /// The world, taken back.
    pub fn into_world(self) -> World {
        self.world
    }
}

impl Caster for SceneWorld {
    type Key = PrimKey;

    fn cast(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
        exclude: Option<PrimKey>,
    ) -> Option<CastHit<PrimKey>> {
        self.scene.cast(origin, dir, max_range_m, exclude)
    }

    fn set_time(&mut self, t_s: f64) {
        self.world.set_time(t_s);
        self.scene.set_time(t_s);
    }

    fn set_detour(&mut self, o: world::ObstacleIndex, detour: world::Detour) {
        self.world.set_detour(o, detour);
        self.scene.set_detour(o, detour);
    }

    fn prepare_fan(&mut self, fan: &Fan) {
        self.scene.prepare_fan(fan);
    }
}
