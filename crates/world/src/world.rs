//! The world: obstacles as rapier colliders, the floor, and moving people.

use std::path::Path;

use nalgebra::Isometry3;
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::{
    BroadPhaseBvh, ColliderBuilder, ColliderHandle, ColliderSet, CollisionPipeline,
    IntegrationParameters, IslandManager, NarrowPhase, RigidBodyBuilder, RigidBodyHandle,
    RigidBodySet, SharedShape,
};
use tomlread::Document;

use crate::file::{self, Spec};
use crate::floor::{Floor, FloorPatch};
use crate::{Kind, Material, MaterialIndex, Obstacle, ObstacleIndex, Part, WorldError};

/// Floor around the obstacles when a file gives no `[floor] bounds`, metres:
/// enough for the scanner's 8 m mm-mode range from anywhere near them.
pub(crate) const FLOOR_MARGIN_M: f64 = 10.0;
/// Half the side of a world's floor when it holds nothing to measure, metres.
const EMPTY_FLOOR_HALF_M: f64 = 40.0;

/// A world: obstacles with their ground truth, built into rapier colliders
/// that answer ray casts, and a floor.
///
/// Build one with [`World::load`] or [`World::parse`]; see the crate
/// documentation for the file format.
#[derive(Clone)]
pub struct World {
    pub(crate) name: String,
    pub(crate) obstacles: Vec<Obstacle>,
    pub(crate) materials: Vec<Material>,
    pub(crate) floor_material: MaterialIndex,
    pub(crate) bounds: ([f64; 2], [f64; 2]),
    /// The floor: the ground floor, its patches, the holes.
    pub(crate) floor: Floor,
    /// The ground floor's solids (the bounds less the patches and holes).
    pub(crate) floor_parts: Vec<Part>,
    pub(crate) physics: Physics,
    /// Each obstacle's colliders, part for part.
    pub(crate) colliders: Vec<Vec<ColliderHandle>>,
    pub(crate) movers: Vec<Mover>,
    pub(crate) time_s: f64,
    /// Above everything (for downward casts), metres.
    pub(crate) top_z: f64,
    /// Below every pit's bottom, metres.
    pub(crate) bottom_z: f64,
}

/// The rapier state the queries run on.
#[derive(Clone)]
pub(crate) struct Physics {
    pub(crate) bodies: RigidBodySet,
    pub(crate) colliders: ColliderSet,
    pub(crate) broad_phase: BroadPhaseBvh,
    pub(crate) narrow_phase: NarrowPhase,
    islands: IslandManager,
}

/// A person: a kinematic body carrying its parts' colliders.
#[derive(Clone, Debug)]
pub(crate) struct Mover {
    pub(crate) obstacle: ObstacleIndex,
    body: RigidBodyHandle,
    /// The body's pose at t = 0.
    pose0: Isometry3<f64>,
    /// The body's pose now.
    pub(crate) now: Isometry3<f64>,
    /// Swinging legs, each on a kinematic body of its own: (part index,
    /// the leg's body).
    legs: Vec<(u32, RigidBodyHandle)>,
    /// How the person has made way for the robot ([`World::set_detour`]).
    pub(crate) detour: Detour,
}

/// How a walking person makes way for the robot: it has waited, so its
/// walk is where the walk put it `waited_s` earlier, and it stands
/// `aside_m` (world x, y) off its path.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub struct Detour {
    /// How long it has waited so far, seconds.
    pub waited_s: f64,
    /// How far off its path it stands, world metres.
    pub aside_m: [f64; 2],
}

impl Detour {
    /// The detour's offset as a motion in the world.
    pub(crate) fn offset(&self) -> Isometry3<f64> {
        Isometry3::translation(self.aside_m[0], self.aside_m[1], 0.0)
    }
}

impl Mover {
    /// The motion from t = 0 to now, in world coordinates.
    pub(crate) fn displacement(&self) -> Isometry3<f64> {
        self.now * self.pose0.inverse()
    }
}

/// What a collider belongs to, packed into its `user_data`: the obstacle
/// index plus one (0 for the floor) in bits 0..32, the part index in
/// bits 32..64, the material in bits 64..96.
pub(crate) fn tag(obstacle: Option<ObstacleIndex>, part: u32, material: MaterialIndex) -> u128 {
    let target = obstacle.map_or(0, |o| u128::from(o) + 1);
    target | u128::from(part) << 32 | u128::from(material) << 64
}

/// The inverse of [`tag`]: (obstacle, part, material).
pub(crate) fn untag(data: u128) -> (Option<ObstacleIndex>, u32, MaterialIndex) {
    let target = (data & 0xffff_ffff) as u32;
    let obstacle = target.checked_sub(1);
    (obstacle, (data >> 32) as u32, (data >> 64) as u32)
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("name", &self.name)
            .field("obstacles", &self.obstacles.len())
            .field("bounds_xy", &self.bounds)
            .field("time_s", &self.time_s)
            .finish_non_exhaustive()
    }
}

impl World {
    /// Reads and builds a world file.
    pub fn load(path: &Path) -> Result<World, WorldError> {
        let doc = Document::read(path)?;
        World::from_document(&doc)
    }

    /// Builds a world from text; `path` names it in error messages (and its
    /// file stem is the world's name when the file gives none).
    pub fn parse(text: &str, path: &Path) -> Result<World, WorldError> {
        World::from_document(&Document::new(path, text))
    }

    fn from_document(doc: &Document) -> Result<World, WorldError> {
        let spec = file::read(doc)?;
        Ok(World::build(spec))
    }

    fn build(spec: Spec) -> World {
        let Spec {
            name,
            floor_bounds,
            floor_material,
            floor_patches,
            materials,
            mut obstacles,
        } = spec;
        let bounds = floor_bounds.unwrap_or_else(|| computed_bounds(&obstacles, &floor_patches));
        let holes = obstacles
            .iter()
            .filter_map(|o| o.hole.as_ref().map(|h| h.outline.clone()))
            .collect();
        let first_patch = obstacles.len();
        let patches = floor_patches
            .iter()
            .enumerate()
            .map(|(k, p)| FloorPatch {
                id: p.id.clone(),
                outline: p.outline.clone(),
                plane: p.plane,
                material: p.material,
                obstacle: (first_patch + k) as ObstacleIndex,
            })
            .collect();
        let floor = Floor {
            bounds,
            material: floor_material,
            patches,
            holes,
        };
        let (floor_parts, patch_parts) = floor.solids();
        for (p, parts) in floor_patches.into_iter().zip(patch_parts) {
            obstacles.push(Obstacle {
                id: p.id,
                kind: Kind::Floor,
                parts,
                line: p.line,
                column: p.column,
                walk: None,
                attached_to: None,
                hole: None,
            });
        }
        let mut physics = Physics {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            islands: IslandManager::new(),
        };
        for (i, part) in floor_parts.iter().enumerate() {
            physics.insert_fixed(part, tag(None, i as u32, part.material));
        }
        let mut colliders = Vec::with_capacity(obstacles.len());
        let mut movers = Vec::new();
        for (index, obstacle) in obstacles.iter().enumerate() {
            let index = index as ObstacleIndex;
            if obstacle.kind == crate::Kind::Person {
                let (mover, handles) = physics.insert_person(index, obstacle);
                movers.push(mover);
                colliders.push(handles);
            } else {
                let handles = obstacle
                    .parts
                    .iter()
                    .enumerate()
                    .map(|(p, part)| {
                        physics.insert_fixed(part, tag(Some(index), p as u32, part.material))
                    })
                    .collect();
                colliders.push(handles);
            }
        }
        physics.refresh();
        let (top_z, bottom_z) = vertical_extent(&obstacles);
        World {
            name,
            obstacles,
            materials,
            floor_material,
            bounds,
            floor,
            floor_parts,
            physics,
            colliders,
            movers,
            time_s: 0.0,
            top_z,
            bottom_z,
        }
    }

    /// Moves people along their walks to where they are at `t_s` (seconds)
    /// and refreshes the broad phase, so queries see them there.
    ///
    /// Costs one rapier collision-detection pass when anyone walks (nothing
    /// otherwise): call it once per mirror turn or per scan, not per beam.
    pub fn set_time(&mut self, t_s: f64) {
        if !t_s.is_finite() {
            return;
        }
        self.time_s = t_s;
        let mut moved = false;
        for mover in &mut self.movers {
            let obstacle = &self.obstacles[mover.obstacle as usize];
            let Some(walk) = &obstacle.walk else {
                continue;
            };
            let t_s = t_s - mover.detour.waited_s;
            let aside = mover.detour.offset();
            mover.now = aside * walk.body_pose_at(t_s);
            if let Some(body) = self.physics.bodies.get_mut(mover.body) {
                body.set_position(to_pose(&mover.now), false);
                moved = true;
            }
            // Swinging legs, each on its own body, swing about their hips.
            for &(leg, handle) in &mover.legs {
                let Some(part) = obstacle.parts.get(leg as usize) else {
                    continue;
                };
                if let Some(body) = self.physics.bodies.get_mut(handle) {
                    body.set_position(
                        to_pose(&(aside * walk.part_motion(leg, t_s) * part.pose)),
                        false,
                    );
                }
            }
        }
        if moved {
            self.physics.refresh();
        }
    }

    /// The ground floor's solids as parts, in the order of the part
    /// indices that ray hits on the floor report: boxes from the floor's
    /// bottom (`z = −0.05` with no patch below the ground) to `z = 0` over
    /// the floor's bounds less the patches and the drop-offs' holes, in
    /// the floor's material. (Each patch's solids are its obstacle's parts.)
    pub fn floor_parts(&self) -> impl ExactSizeIterator<Item = Part> + '_ {
        self.floor_parts.iter().cloned()
    }

    /// The floor: the ground floor, the `[[floor]]` patches, the holes.
    pub fn floor(&self) -> &Floor {
        &self.floor
    }

    /// The floor under (x, y): its height, slope and patch; `None` in a
    /// hole or beyond every floor.
    pub fn floor_at(&self, x: f64, y: f64) -> Option<crate::FloorPoint> {
        self.floor.at(x, y)
    }

    /// The time people were last moved to, seconds (0 after loading).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Sets how walking person `o` has made way for the robot: from the
    /// next [`World::set_time`] on it is where its walk put it
    /// `detour.waited_s` earlier, `detour.aside_m` off its path. Anything
    /// but a walker, and a detour that is not finite, is left alone.
    pub fn set_detour(&mut self, o: ObstacleIndex, detour: Detour) {
        let finite = detour.waited_s.is_finite() && detour.aside_m.iter().all(|v| v.is_finite());
        if let Some(mover) = self.movers.iter_mut().find(|m| m.obstacle == o)
            && finite
        {
            mover.detour = detour;
        }
    }

    /// How walking person `o` has made way for the robot (none for
    /// anything else).
    pub fn detour(&self, o: ObstacleIndex) -> Detour {
        self.movers
            .iter()
            .find(|m| m.obstacle == o)
            .map_or_else(Detour::default, |m| m.detour)
    }

    /// The time on obstacle `o`'s walk at world time `t_s`: `t_s` less
    /// what it has waited ([`World::set_detour`]).
    pub fn walk_time_s(&self, o: ObstacleIndex, t_s: f64) -> f64 {
        t_s - self.detour(o).waited_s
    }

    /// Where walking person `o` is at world time `t_s` and which way it
    /// heads: on its walk after its waits, off it by its detour; `None`
    /// for anything but a walker.
    pub fn person_at(&self, o: ObstacleIndex, t_s: f64) -> Option<([f64; 2], f64)> {
        let walk = self.obstacles.get(o as usize)?.walk.as_ref()?;
        let detour = self.detour(o);
        let (xy, heading) = walk.pose_at(t_s - detour.waited_s);
        Some((
            [xy[0] + detour.aside_m[0], xy[1] + detour.aside_m[1]],
            heading,
        ))
    }
}

impl Physics {
    fn insert_fixed(&mut self, part: &Part, user_data: u128) -> ColliderHandle {
        let (shape, offset) = part.collision_shape();
        let collider = collider(shape, &(part.pose * offset), user_data);
        self.colliders.insert(collider)
    }

    fn insert_person(
        &mut self,
        index: ObstacleIndex,
        person: &Obstacle,
    ) -> (Mover, Vec<ColliderHandle>) {
        let pose0 = person
            .walk
            .as_ref()
            .map_or_else(Isometry3::identity, |walk| walk.body_pose_at(0.0));
        let body = self
            .bodies
            .insert(RigidBodyBuilder::kinematic_position_based().pose(to_pose(&pose0)));
        let swinging_legs: Vec<u32> = person
            .walk
            .as_ref()
            .and_then(|w| w.gait)
            .map_or_else(Vec::new, |g| g.legs.to_vec());
        let swinging = |p: usize| swinging_legs.contains(&(p as u32));
        let mut legs = Vec::new();
        let handles = person
            .parts
            .iter()
            .enumerate()
            .map(|(p, part)| {
                let (shape, offset) = part.collision_shape();
                let data = tag(Some(index), p as u32, part.material);
                if swinging(p) {
                    let leg = self.bodies.insert(
                        RigidBodyBuilder::kinematic_position_based().pose(to_pose(&part.pose)),
                    );
                    legs.push((p as u32, leg));
                    let c = collider(shape, &offset, data);
                    return self.colliders.insert_with_parent(c, leg, &mut self.bodies);
                }
                let relative = pose0.inverse() * part.pose * offset;
                let c = collider(shape, &relative, data);
                self.colliders.insert_with_parent(c, body, &mut self.bodies)
            })
            .collect();
        let mover = Mover {
            obstacle: index,
            body,
            pose0,
            now: pose0,
            legs,
            detour: Detour::default(),
        };
        (mover, handles)
    }

    /// Propagates moved bodies to their colliders and updates the broad
    /// phase: rapier's queries see nothing until this has run.
    fn refresh(&mut self) {
        let params = IntegrationParameters::default();
        CollisionPipeline::new().step(
            params.prediction_distance(),
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &(),
            &(),
        );
    }
}

fn collider(
    shape: SharedShape,
    pose: &Isometry3<f64>,
    user_data: u128,
) -> rapier3d::prelude::Collider {
    ColliderBuilder::new(shape)
        .position(to_pose(pose))
        .user_data(user_data)
        .build()
}

/// An f64 nalgebra isometry as rapier's f32 glam pose.
pub(crate) fn to_pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.coords;
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        rapier3d::math::Rotation::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32)
            .normalize(),
    )
}

/// The floor when the file gives none: every part, walk and floor patch,
/// plus a margin.
fn computed_bounds(obstacles: &[Obstacle], patches: &[file::PatchSpec]) -> ([f64; 2], [f64; 2]) {
    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    let mut grow = |x: f64, y: f64| {
        min = [min[0].min(x), min[1].min(y)];
        max = [max[0].max(x), max[1].max(y)];
    };
    for o in obstacles {
        for part in &o.parts {
            let (lo, hi) = part.aabb();
            grow(lo[0], lo[1]);
            grow(hi[0], hi[1]);
        }
        for p in o.walk.iter().flat_map(|w| &w.path) {
            grow(p[0], p[1]);
        }
    }
    for p in patches.iter().flat_map(|p| &p.outline) {
        grow(p[0], p[1]);
    }
    if min[0] > max[0] {
        let h = EMPTY_FLOOR_HALF_M;
        return ([-h, -h], [h, h]);
    }
    let m = FLOOR_MARGIN_M;
    ([min[0] - m, min[1] - m], [max[0] + m, max[1] + m])
}

/// Heights above everything and below every pit.
fn vertical_extent(obstacles: &[Obstacle]) -> (f64, f64) {
    let (mut top, mut bottom) = (3.0f64, -1.0f64);
    for part in obstacles.iter().flat_map(|o| &o.parts) {
        let (lo, hi) = part.aabb();
        top = top.max(hi[2] + 1.0);
        bottom = bottom.min(lo[2] - 1.0);
    }
    (top, bottom)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tags_round_trip() {
        assert_eq!(untag(tag(None, 3, 7)), (None, 3, 7));
        assert_eq!(untag(tag(Some(0), 0, 0)), (Some(0), 0, 0));
        assert_eq!(
            untag(tag(Some(u32::MAX - 1), u32::MAX, u32::MAX)),
            (Some(u32::MAX - 1), u32::MAX, u32::MAX)
        );
    }
}
