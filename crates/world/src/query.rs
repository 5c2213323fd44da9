//! What the world answers: ray casts, occupancy, footprints, heights.

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::math::{Pose, Vector};
use rapier3d::parry::query::{ShapeCastOptions, intersection_test};
use rapier3d::parry::shape::Cuboid;
use rapier3d::prelude::{Collider, ColliderHandle, QueryFilter, QueryPipeline, Ray};

use crate::world::{to_pose, untag};
use crate::{Material, MaterialIndex, Obstacle, ObstacleIndex, Part, World};

/// What a ray hit.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// The floor.
    Floor,
    /// An obstacle, by index into [`World::obstacles`].
    Obstacle(ObstacleIndex),
}

/// Names one collider of the world, so a continued ray can skip it
/// (through or off a glass pane). Opaque; valid for the world (and its
/// clones) that returned it.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct ColliderKey(pub(crate) ColliderHandle);

/// The first surface along a ray.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct RayHit {
    /// Distance from the ray's origin, metres.
    pub range_m: f64,
    /// Where the ray met the surface.
    pub point: Point3<f64>,
    /// The surface normal there: unit length, facing the ray.
    pub normal: Vector3<f64>,
    /// What the surface belongs to.
    pub target: Target,
    /// Which of the target's parts (or floor slabs) was hit.
    pub part: u32,
    /// What the surface is made of.
    pub material: MaterialIndex,
    /// The collider hit.
    pub collider: ColliderKey,
}

impl World {
    /// The world's name (from the file, or the file's stem).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Every obstacle, in file order (a door's knobs right after it).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The index of the obstacle with this id.
    pub fn find(&self, id: &str) -> Option<ObstacleIndex> {
        self.obstacles
            .iter()
            .position(|o| o.id == id)
            .map(|i| i as ObstacleIndex)
    }

    /// Every material: the built-in palette, then the file's own.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// A material by index (as found in parts and ray hits). An index from
    /// another world that is out of range gives the first material.
    pub fn material(&self, m: MaterialIndex) -> &Material {
        self.materials.get(m as usize).unwrap_or(&self.materials[0])
    }

    /// The floor's material.
    pub fn floor_material(&self) -> MaterialIndex {
        self.floor_material
    }

    /// The floor's extent: (min, max) corners in x and y, metres.
    pub fn bounds_xy(&self) -> ([f64; 2], [f64; 2]) {
        self.bounds
    }

    /// The first surface along the ray from `origin` in the unit direction
    /// `dir`, within `max_range_m`; `exclude` skips one collider (to continue
    /// a beam through or off a glass pane). A ray starting inside a solid
    /// hits it at range 0.
    ///
    /// Geometry is single precision: ranges are good to a few micrometres
    /// over the scanner's 80 m. Allocates nothing.
    pub fn cast_ray(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
        exclude: Option<ColliderKey>,
    ) -> Option<RayHit> {
        if !(max_range_m > 0.0
            && origin
                .coords
                .iter()
                .chain(dir.iter())
                .all(|v| v.is_finite()))
        {
            return None;
        }
        let filter = QueryFilter {
            exclude_collider: exclude.map(|k| k.0),
            ..QueryFilter::default()
        };
        let ray = Ray::new(to_vector(&origin.coords), to_vector(dir));
        let max = max_range_m.min(f64::from(f32::MAX)) as f32;
        let (handle, hit) = self.with_query(filter, |query| {
            query.cast_ray_and_get_normal(&ray, max, true)
        })?;
        let collider = self.physics.colliders.get(handle)?;
        let (obstacle, part, material) = untag(collider.user_data);
        let range_m = f64::from(hit.time_of_impact);
        let n = Vector3::new(
            f64::from(hit.normal.x),
            f64::from(hit.normal.y),
            f64::from(hit.normal.z),
        );
        let normal = match n.try_normalize(1e-9) {
            Some(n) if n.dot(dir) > 0.0 => -n,
            Some(n) => n,
            // Inside a solid there is no surface normal: face the ray.
            None => -dir.normalize(),
        };
        Some(RayHit {
            range_m,
            point: origin + dir * range_m,
            normal,
            target: obstacle.map_or(Target::Floor, Target::Obstacle),
            part,
            material,
            collider: ColliderKey(handle),
        })
    }

    /// Whether obstacle `o`, where it is now, intersects the vertical prism
    /// `[x0, x1] × [y0, y1] × [z_lo, z_hi]` (touching counts). Each part is
    /// tested exactly against the prism (parry's intersection test).
    ///
    /// A drop-off occupies the empty pit under its hole (from its bottom
    /// up to the floor, z ≤ 0), not the walls around it. An unknown index
    /// or an empty or non-finite prism occupies nothing.
    pub fn occupies(
        &self,
        o: ObstacleIndex,
        xy_min: [f64; 2],
        xy_max: [f64; 2],
        z_lo: f64,
        z_hi: f64,
    ) -> bool {
        let Some((obstacle, handles)) = self.with_colliders(o) else {
            return false;
        };
        let lo = [xy_min[0], xy_min[1], z_lo];
        let hi = [xy_max[0], xy_max[1], z_hi];
        if !(0..3).all(|i| lo[i].is_finite() && hi[i].is_finite() && lo[i] <= hi[i]) {
            return false;
        }
        if let Some(hole) = &obstacle.hole {
            let pit = (
                [hole.min[0], hole.min[1], -hole.depth_m],
                [hole.max[0], hole.max[1], 0.0],
            );
            let boxes = (0..3).all(|i| lo[i] <= pit.1[i] && pit.0[i] <= hi[i]);
            return boxes
                && (crate::polygon::is_axis_rectangle(&hole.outline)
                    || crate::polygon::overlaps_rect(&hole.outline, xy_min, xy_max));
        }
        let half = Vector::new(
            ((hi[0] - lo[0]) / 2.0) as f32,
            ((hi[1] - lo[1]) / 2.0) as f32,
            ((hi[2] - lo[2]) / 2.0) as f32,
        );
        let prism = Cuboid::new(half);
        let center = Isometry3::translation(
            (lo[0] + hi[0]) / 2.0,
            (lo[1] + hi[1]) / 2.0,
            (lo[2] + hi[2]) / 2.0,
        );
        self.colliders_touch(handles, &center, &prism)
    }

    /// Whether obstacle `o`, as it stands at `t_s` (a walker who has
    /// made way stands where [`World::person_at`] puts it), touches the box of
    /// `half_extents` (metres) placed at `pose` (touching counts): a
    /// robot's body against the world. People stand where their walks put
    /// them at `t_s` (which need not be [`World::time_s`]); everything else
    /// is tested against its colliders exactly (parry's intersection test).
    /// A drop-off's pit lies under the floor and touches nothing; an
    /// unknown index or a non-finite box touches nothing either.
    pub fn touches_box(
        &self,
        o: ObstacleIndex,
        t_s: f64,
        pose: &Isometry3<f64>,
        half_extents: [f64; 3],
    ) -> bool {
        let Some((obstacle, handles)) = self.with_colliders(o) else {
            return false;
        };
        let finite = half_extents.iter().all(|h| h.is_finite() && *h >= 0.0)
            && pose.translation.vector.iter().all(|v| v.is_finite());
        if obstacle.hole.is_some() || !finite {
            return false;
        }
        let [hx, hy, hz] = half_extents.map(|h| h as f32);
        let body = Cuboid::new(Vector::new(hx, hy, hz));
        let Some(walk) = &obstacle.walk else {
            return self.colliders_touch(handles, pose, &body);
        };
        let body_pose: Pose = to_pose(pose);
        let (walk_t, aside) = (self.walk_time_s(o, t_s), self.detour(o).offset());
        obstacle.parts.iter().enumerate().any(|(p, part)| {
            let placed = part.moved(&(aside * walk.part_motion(p as u32, walk_t)));
            let (shape, offset) = placed.collision_shape();
            intersection_test(
                &to_pose(&(placed.pose * offset)),
                &*shape,
                &body_pose,
                &body,
            )
            .is_ok_and(|r| r.intersecting)
        })
    }

    /// Obstacle `o` and its colliders; `None` for an unknown index.
    fn with_colliders(&self, o: ObstacleIndex) -> Option<(&Obstacle, &[ColliderHandle])> {
        Some((
            self.obstacles.get(o as usize)?,
            self.colliders.get(o as usize)?,
        ))
    }

    /// Whether any of `handles`' colliders touches `shape` at `pose`.
    fn colliders_touch(
        &self,
        handles: &[ColliderHandle],
        pose: &Isometry3<f64>,
        shape: &Cuboid,
    ) -> bool {
        let pose: Pose = to_pose(pose);
        handles.iter().any(|&h| {
            self.physics.colliders.get(h).is_some_and(|c| {
                intersection_test(c.position(), c.shape(), &pose, shape)
                    .is_ok_and(|r| r.intersecting)
            })
        })
    }

    /// The x-y bounds of obstacle `o` where it is now: (min, max). A
    /// drop-off's footprint is its hole. An unknown index gives zeros.
    pub fn footprint_aabb(&self, o: ObstacleIndex) -> ([f64; 2], [f64; 2]) {
        let Some(obstacle) = self.obstacles.get(o as usize) else {
            return ([0.0; 2], [0.0; 2]);
        };
        if let Some(hole) = &obstacle.hole {
            return (hole.min, hole.max);
        }
        let (lo, hi) = self.aabb_now(o);
        ([lo[0], lo[1]], [hi[0], hi[1]])
    }

    /// The lowest and highest z of obstacle `o`: (z_min, z_max), metres. A
    /// drop-off spans from its pit's bottom (negative) to the floor (0).
    pub fn height_span(&self, o: ObstacleIndex) -> (f64, f64) {
        let Some(obstacle) = self.obstacles.get(o as usize) else {
            return (0.0, 0.0);
        };
        if let Some(hole) = &obstacle.hole {
            return (-hole.depth_m, 0.0);
        }
        let (lo, hi) = self.aabb_now(o);
        (lo[2], hi[2])
    }

    /// How obstacle `o`'s body has moved since t = 0: identity for
    /// everything but walking people. A swinging leg moves further
    /// ([`World::part_motion`]).
    pub fn displacement(&self, o: ObstacleIndex) -> Isometry3<f64> {
        self.movers
            .iter()
            .find(|m| m.obstacle == o)
            .map_or_else(Isometry3::identity, |m| m.displacement())
    }

    /// How part `p` of obstacle `o` has moved since t = 0: the body's
    /// [`World::displacement`], and a swinging leg's swing about its hip.
    /// The part's pose now is `part_motion(o, p) * part.pose`.
    pub fn part_motion(&self, o: ObstacleIndex, p: usize) -> Isometry3<f64> {
        match self
            .obstacles
            .get(o as usize)
            .and_then(|ob| ob.walk.as_ref())
        {
            Some(walk) => {
                self.detour(o).offset()
                    * walk.part_motion(p as u32, self.walk_time_s(o, self.time_s))
            }
            None => Isometry3::identity(),
        }
    }

    /// Obstacle `o`'s parts where they are now.
    pub fn parts_now(&self, o: ObstacleIndex) -> impl Iterator<Item = Part> + '_ {
        let obstacle = self.obstacles.get(o as usize);
        let parts = obstacle.map_or(&[][..], |ob| &ob.parts[..]);
        let legs = obstacle
            .and_then(|ob| ob.walk.as_ref()?.gait)
            .map(|g| g.legs);
        // The body's motion once; a swinging leg's its own.
        let body = self.displacement(o);
        parts.iter().enumerate().map(move |(p, part)| {
            if legs.is_some_and(|l| l.contains(&(p as u32))) {
                part.moved(&self.part_motion(o, p))
            } else {
                part.moved(&body)
            }
        })
    }

    /// The true height field at the current time: the highest surface at
    /// (x, y) — 0 on bare floor, an obstacle's top where one stands (a
    /// table top, a person's head), negative over a drop-off (its pit's
    /// bottom). Ceilings are no part of it (the field is what stands and
    /// hangs under them). Off the floor, with nothing there,
    /// `f64::NEG_INFINITY`.
    pub fn surface_height_at(&self, x: f64, y: f64) -> f64 {
        let origin = Vector3::new(x, y, self.top_z);
        if !origin.iter().all(|v| v.is_finite()) {
            return f64::NEG_INFINITY;
        }
        let ray = Ray::new(to_vector(&origin), Vector::new(0.0, 0.0, -1.0));
        let fall = (self.top_z - self.bottom_z) as f32;
        self.height_field_query(|query| {
            query
                .cast_ray(&ray, fall, true)
                .map_or(f64::NEG_INFINITY, |(_, toi)| self.top_z - f64::from(toi))
        })
    }

    /// Runs `f` with a query pipeline over the height field's colliders
    /// (everything but ceilings).
    fn height_field_query<R>(&self, f: impl FnOnce(&QueryPipeline<'_>) -> R) -> R {
        let under_ceilings = |_: ColliderHandle, c: &Collider| self.in_height_field(c);
        let filter = QueryFilter {
            predicate: Some(&under_ceilings),
            ..QueryFilter::default()
        };
        self.with_query(filter, f)
    }

    /// Runs `f` with rapier's query pipeline over the colliders `filter`
    /// lets through.
    fn with_query<R>(&self, filter: QueryFilter<'_>, f: impl FnOnce(&QueryPipeline<'_>) -> R) -> R {
        let physics = &self.physics;
        let query = physics.broad_phase.as_query_pipeline(
            physics.narrow_phase.query_dispatcher(),
            &physics.bodies,
            &physics.colliders,
            filter,
        );
        f(&query)
    }

    /// Whether a collider belongs to the height field: everything but
    /// ceilings.
    fn in_height_field(&self, collider: &Collider) -> bool {
        let (obstacle, _, _) = untag(collider.user_data);
        obstacle.is_none_or(|o| {
            self.obstacles
                .get(o as usize)
                .is_none_or(|ob| ob.kind != crate::Kind::Ceiling)
        })
    }

    /// The highest surface over the rectangle `[x0, x1] × [y0, y1]` at the
    /// current time: what [`World::surface_height_at`] gives at the
    /// rectangle's highest point (an obstacle's top that covers any part
    /// of it, the floor, or a drop-off's bottom where the pit covers all
    /// of it; ceilings left out). A thin box of the rectangle's footprint is cast straight
    /// down (parry's shape cast: exact, even for things thinner than the
    /// rectangle). Touching an edge does not count. An empty or
    /// non-finite rectangle, or one off the floor with nothing there,
    /// gives `f64::NEG_INFINITY`.
    pub fn surface_height_over(&self, xy_min: [f64; 2], xy_max: [f64; 2]) -> f64 {
        const SKIN_M: f64 = 1e-4;
        let finite = xy_min.iter().chain(&xy_max).all(|v| v.is_finite());
        let (hx, hy) = (
            (xy_max[0] - xy_min[0]) / 2.0 - SKIN_M,
            (xy_max[1] - xy_min[1]) / 2.0 - SKIN_M,
        );
        if !(finite && hx > 0.0 && hy > 0.0) {
            return f64::NEG_INFINITY;
        }
        let slab = Cuboid::new(Vector::new(hx as f32, hy as f32, SKIN_M as f32));
        let start_z = self.top_z + 2.0 * SKIN_M;
        let centre = Isometry3::translation(
            (xy_min[0] + xy_max[0]) / 2.0,
            (xy_min[1] + xy_max[1]) / 2.0,
            start_z,
        );
        let fall = (start_z - self.bottom_z) as f32;
        let options = ShapeCastOptions::with_max_time_of_impact(fall);
        self.height_field_query(|query| {
            query
                .cast_shape(
                    &to_pose(&centre),
                    Vector::new(0.0, 0.0, -1.0),
                    &slab,
                    options,
                )
                .map_or(f64::NEG_INFINITY, |(_, hit)| {
                    start_z - f64::from(hit.time_of_impact) - SKIN_M
                })
        })
    }

    /// Axis-aligned bounds of an obstacle's parts where they are now.
    fn aabb_now(&self, o: ObstacleIndex) -> ([f64; 3], [f64; 3]) {
        crate::part::union_of(self.parts_now(o).map(|p| p.aabb())).unwrap_or(([0.0; 3], [0.0; 3]))
    }
}

fn to_vector(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}
