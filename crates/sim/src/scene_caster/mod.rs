//! A fast f64 caster over a world's parts: a bounding volume hierarchy over
//! the fixed parts and the floor's slabs, closed-form intersections, the
//! walkers apart, and an index per scan of what the scan's fan of beams
//! can reach. See the crate documentation for its precision.

mod bvh;
mod fan;
mod prim;

use nalgebra::{Isometry3, Point3, Vector3};
use scan::HitTruth;
use world::{Detour, ObstacleIndex, Part, Walk, World};

use crate::caster::{CastHit, Caster, Fan, Optics};
use crate::world_caster::optics_of;
use bvh::{Aabb, Bvh, RayBox};
use fan::FanIndex;
use prim::{Prim, Solid};

/// Names one primitive of a [`SceneCaster`]: a floor slab or one part of an
/// obstacle ([`SceneCaster::part_of`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct PrimKey(pub u32);

/// What a primitive belongs to and how it reflects.
#[derive(Copy, Clone, Debug, PartialEq)]
struct Owner {
    /// The obstacle, or `None` for the floor.
    obstacle: Option<ObstacleIndex>,
    /// The part's (or floor slab's) index.
    part: u32,
    optics: Optics,
}

/// A walking person: its parts at t = 0 and where they are now.
#[derive(Clone, Debug)]
struct Walker {
    walk: Walk,
    /// Its obstacle.
    obstacle: ObstacleIndex,
    /// How it has made way for the robot ([`World::set_detour`]).
    detour: Detour,
    /// The body frame at t = 0, inverted.
    start_inverse: Isometry3<f64>,
    /// The walker's primitives' keys.
    keys: std::ops::Range<u32>,
    /// A box holding all of them now.
    bound: Aabb,
}

/// A world's geometry for the scanner, in f64 and closed form: the same
/// parts and floor as the world's rapier colliders, answering the same
/// casts (see the crate documentation for how closely), several times
/// faster. Build one with [`SceneCaster::new`]; it owns what it needs.
#[derive(Clone, Debug)]
pub struct SceneCaster {
    /// Fixed primitives first (`0..fixed`), then the walkers'.
    prims: Vec<Prim>,
    /// The walkers' parts' poses at t = 0.
    start_poses: Vec<Isometry3<f64>>,
    owners: Vec<Owner>,
    fixed: u32,
    bvh: Bvh,
    walkers: Vec<Walker>,
    fan: FanIndex,
}

/// The nearest hit so far.
#[derive(Copy, Clone, Debug)]
struct Best {
    t: f64,
    key: Option<u32>,
    normal: Vector3<f64>,
}

impl Best {
    fn offer(&mut self, key: u32, hit: Option<(f64, Vector3<f64>)>) {
        if let Some((t, normal)) = hit
            && (t < self.t || self.key.is_none())
        {
            *self = Best {
                t,
                key: Some(key),
                normal,
            };
        }
    }
}

impl SceneCaster {
    /// The caster for `world` as it is at t = 0 (walkers included).
    pub fn new(world: &World) -> SceneCaster {
        let mut caster = SceneCaster {
            prims: Vec::new(),
            start_poses: Vec::new(),
            owners: Vec::new(),
            fixed: 0,
            bvh: Bvh::default(),
            walkers: Vec::new(),
            fan: FanIndex::default(),
        };
        for (i, slab) in world.floor_parts().enumerate() {
            caster.push(world, &slab, None, i);
        }
        let obstacles = world.obstacles().iter().enumerate();
        for (o, obstacle) in obstacles.clone().filter(|(_, o)| o.walk.is_none()) {
            for (p, part) in obstacle.parts.iter().enumerate() {
                caster.push(world, part, Some(o as ObstacleIndex), p);
            }
        }
        caster.fixed = caster.prims.len() as u32;
        let boxes: Vec<Aabb> = caster.prims.iter().map(bounds).collect();
        caster.bvh = Bvh::build(&boxes);
        for (o, obstacle) in obstacles {
            if let Some(walk) = &obstacle.walk {
                caster.push_walker(world, o as ObstacleIndex, &obstacle.parts, walk);
            }
        }
        caster.set_time(0.0);
        caster
    }

    fn push(&mut self, world: &World, part: &Part, obstacle: Option<ObstacleIndex>, p: usize) {
        self.prims
            .push(Prim::placed(Solid::of(&part.shape), &part.pose));
        self.start_poses.push(part.pose);
        self.owners.push(Owner {
            obstacle,
            part: p as u32,
            optics: optics_of(world.material(part.material)),
        });
    }

    fn push_walker(&mut self, world: &World, o: ObstacleIndex, parts: &[Part], walk: &Walk) {
        let first = self.prims.len() as u32;
        for (p, part) in parts.iter().enumerate() {
            self.push(world, part, Some(o), p);
        }
        self.walkers.push(Walker {
            walk: walk.clone(),
            obstacle: o,
            detour: Detour::default(),
            start_inverse: walk.body_pose_at(0.0).inverse(),
            keys: first..self.prims.len() as u32,
            bound: Aabb::EMPTY,
        });
    }

    /// What the primitive `key` is: its obstacle (`None` for the floor) and
    /// the index of its part (or floor slab), as in the world's ray hits.
    pub fn part_of(&self, key: PrimKey) -> Option<(Option<ObstacleIndex>, u32)> {
        let owner = self.owners.get(key.0 as usize)?;
        Some((owner.obstacle, owner.part))
    }

    /// The primitive of the world's part `part` of `obstacle` (`None`: the
    /// floor's slab `part`), the inverse of [`SceneCaster::part_of`].
    pub fn key_of(&self, obstacle: Option<ObstacleIndex>, part: u32) -> Option<PrimKey> {
        self.owners
            .iter()
            .position(|o| o.obstacle == obstacle && o.part == part)
            .map(|k| PrimKey(k as u32))
    }

    /// The range at which the ray meets primitive `key` alone, within
    /// `max_range_m` (0 from inside it): for checking a tie between parts.
    pub fn range_to(
        &self,
        key: PrimKey,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
    ) -> Option<f64> {
        let prim = self.prims.get(key.0 as usize)?;
        prim.intersect(origin, dir, max_range_m).map(|(t, _)| t)
    }

    /// How many primitives there are: fixed ones (floor slabs and parts) and
    /// the walkers'.
    pub fn primitive_counts(&self) -> (usize, usize) {
        let fixed = self.fixed as usize;
        (fixed, self.prims.len() - fixed)
    }

    /// The nearest fixed primitive along the ray: from the fan's index when
    /// the ray is one of its rays, else down the hierarchy.
    fn cast_fixed(&self, o: &Point3<f64>, d: &Vector3<f64>, best: &mut Best, skip: Option<u32>) {
        if let Some(candidates) = self.fan.candidates(o, d, best.t) {
            for c in candidates {
                if c.near_m > best.t {
                    break;
                }
                if Some(c.key) != skip {
                    best.offer(c.key, self.prims[c.key as usize].intersect(o, d, best.t));
                }
            }
            return;
        }
        let ray = RayBox::new(o.coords.into(), (*d).into());
        self.bvh.walk(&ray, best.t, |key, _| {
            if Some(key) != skip {
                best.offer(key, self.prims[key as usize].intersect(o, d, best.t));
            }
            best.t
        });
    }

    /// The nearest walker's part along the ray.
    fn cast_walkers(&self, o: &Point3<f64>, d: &Vector3<f64>, best: &mut Best, skip: Option<u32>) {
        let ray = RayBox::new(o.coords.into(), (*d).into());
        for walker in &self.walkers {
            if !ray.reaches(&walker.bound, best.t) {
                continue;
            }
            for key in walker.keys.clone().filter(|&k| Some(k) != skip) {
                best.offer(key, self.prims[key as usize].intersect(o, d, best.t));
            }
        }
    }

    fn hit(&self, o: &Point3<f64>, d: &Vector3<f64>, best: &Best) -> Option<CastHit<PrimKey>> {
        let key = best.key?;
        let owner = &self.owners[key as usize];
        let normal = match best.normal.try_normalize(1e-300) {
            Some(n) if n.dot(d) > 0.0 => -n,
            Some(n) => n,
            None => -d.normalize(),
        };
        Some(CastHit {
            range_m: best.t,
            point: o + d * best.t,
            normal,
            truth: owner.obstacle.map_or(HitTruth::Floor, HitTruth::Obstacle),
            optics: owner.optics,
            key: PrimKey(key),
        })
    }
}

/// A primitive's world bounds, padded for rounding.
fn bounds(prim: &Prim) -> Aabb {
    let (lo, hi) = prim.obb().aabb();
    Aabb::padded(lo, hi, 1e-9)
}

impl Caster for SceneCaster {
    type Key = PrimKey;

    fn cast(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
        exclude: Option<PrimKey>,
    ) -> Option<CastHit<PrimKey>> {
        let finite = origin
            .coords
            .iter()
            .chain(dir.iter())
            .all(|v| v.is_finite());
        if !(max_range_m > 0.0 && finite) {
            return None;
        }
        let mut best = Best {
            t: max_range_m,
            key: None,
            normal: Vector3::zeros(),
        };
        let skip = exclude.map(|k| k.0);
        self.cast_fixed(origin, dir, &mut best, skip);
        self.cast_walkers(origin, dir, &mut best, skip);
        self.hit(origin, dir, &best)
    }

    /// Sets how walker `o` has made way, as [`World::set_detour`] does.
    fn set_detour(&mut self, o: ObstacleIndex, detour: Detour) {
        if let Some(w) = self.walkers.iter_mut().find(|w| w.obstacle == o) {
            w.detour = detour;
        }
    }

    /// Moves the walkers as [`World::set_time`] does: each part by the
    /// body's motion from t = 0 to `t_s`.
    fn set_time(&mut self, t_s: f64) {
        if !t_s.is_finite() {
            return;
        }
        for walker in &mut self.walkers {
            let t_s = t_s - walker.detour.waited_s;
            let aside =
                Isometry3::translation(walker.detour.aside_m[0], walker.detour.aside_m[1], 0.0);
            let body = aside * walker.walk.body_pose_at(t_s) * walker.start_inverse;
            let mut all = Aabb::EMPTY;
            for key in walker.keys.clone() {
                let k = key as usize;
                let motion = match walker.walk.gait {
                    Some(g) if g.legs.contains(&self.owners[k].part) => {
                        aside * walker.walk.part_motion(self.owners[k].part, t_s)
                    }
                    _ => body,
                };
                let prim = Prim::placed(self.prims[k].solid, &(motion * self.start_poses[k]));
                all.grow(&bounds(&prim));
                self.prims[k] = prim;
            }
            walker.bound = all;
        }
    }

    fn prepare_fan(&mut self, fan: &Fan) {
        self.fan.prepare(fan, &self.bvh, &self.prims);
    }
}
