//! Reading a world file into obstacles, materials and a floor.

mod common;
mod floor;
mod furniture;
mod generic;
mod mesh;

pub(crate) use floor::PatchSpec;
pub(crate) use mesh::mesh_kinds;
mod overhead;
mod person;
mod structure;

use std::collections::HashMap;
use std::ops::Range;

use tomlread::{Document, Errors, Reader, Table};

use crate::material::{Materials, valid_name};
use crate::{Hole, Kind, Material, MaterialIndex, Obstacle, ObstacleIndex, Part, Walk};
use common::Cx;
use structure::{DoorSpec, WallInfo};

/// Thickness of the floor slabs, metres (their top is z = 0).
pub(crate) const FLOOR_THICKNESS_M: f64 = 0.05;

/// What a world file describes.
#[derive(Clone, Debug)]
pub(crate) struct Spec {
    pub(crate) name: String,
    pub(crate) floor_bounds: Option<([f64; 2], [f64; 2])>,
    pub(crate) floor_material: MaterialIndex,
    /// The `[[floor]]` patches over the ground floor, in file order.
    pub(crate) floor_patches: Vec<PatchSpec>,
    pub(crate) materials: Vec<Material>,
    pub(crate) obstacles: Vec<Obstacle>,
}

/// Reads a world from a document, or every problem found in it.
pub(crate) fn read(doc: &Document) -> Result<Spec, Errors> {
    let reader = doc.reader()?;
    let spec = read_top(&reader);
    reader.finish()?;
    // Every reader that gives up has recorded why; a spec missing without
    // an error would be a bug, reported rather than panicked on.
    spec.ok_or_else(|| {
        Errors::from(doc.error_at(0..0, "the world could not be built (no error was recorded)"))
    })
}

fn read_top(reader: &Reader<'_>) -> Option<Spec> {
    let doc = reader.document();
    let top = reader.root();
    let stem = doc
        .path()
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned());
    let name = top
        .opt_str("name")
        .map(str::to_string)
        .or(stem)
        .unwrap_or_else(|| "world".to_string());
    let _description = top.opt_str("description");
    let materials = Materials::read(&top);
    let cx = Cx {
        materials: &materials,
    };
    let floor = floor::read(&top, &cx);
    let obstacles = read_obstacles(&top, &cx, floor.as_ref());
    top.finish();
    let floor = floor?;
    Some(Spec {
        name,
        floor_bounds: floor.bounds,
        floor_material: floor.material,
        floor_patches: floor.patches,
        materials: materials.into_vec(),
        obstacles: obstacles?,
    })
}

use floor::Bounds;

/// An obstacle slot: filled at once, or (doors and their knobs) once every
/// wall is known.
type Slot = Option<Obstacle>;

/// What every obstacle's table starts with.
struct Header {
    id: String,
    kind: Kind,
    line: usize,
    column: usize,
}

impl Header {
    fn obstacle(&self, parts: Vec<Part>) -> Obstacle {
        Obstacle {
            id: self.id.clone(),
            kind: self.kind,
            parts,
            line: self.line,
            column: self.column,
            walk: None,
            attached_to: None,
            hole: None,
        }
    }
}

/// Whether an obstacle declared of `kind` (read from `t`) is a thing set down on
/// the floor, and so stands on a raised floor or a ramp where it is:
/// furniture, pillars, fountains, people, and meshes placed with
/// `ground` (the default); not walls and what hangs on them or from the
/// ceiling, holes, or shapes placed in space.
fn stands_on_floor(kind: Kind, t: &Table<'_>) -> bool {
    match kind {
        Kind::Box
        | Kind::Table
        | Kind::Wastebasket
        | Kind::Cart
        | Kind::IvPole
        | Kind::WaterFountain
        | Kind::Pillar
        | Kind::Person => true,
        Kind::Mesh => t.bool_or("ground", true),
        _ => false,
    }
}

/// The middle of an obstacle's footprint (its parts' bounding box in x,
/// y); `None` for an obstacle of no part.
fn footprint_middle(obstacle: &Obstacle) -> Option<[f64; 2]> {
    let (lo, hi) = crate::part::union_of(obstacle.parts.iter().map(Part::aabb))?;
    Some([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])])
}

/// A door waiting for its wall.
struct PendingDoor {
    slot: usize,
    header: Header,
    spec: DoorSpec,
    span: Range<usize>,
}

/// Reads every `[[obstacle]]`, in file order.
fn read_obstacles(
    top: &Table<'_>,
    cx: &Cx<'_>,
    floor: Option<&floor::FloorSpec>,
) -> Option<Vec<Obstacle>> {
    let mut obstacles = Obstacles {
        reader: top.reader(),
        cx,
        floor_bounds: floor.and_then(|f| f.bounds),
        floor,
        slots: Vec::new(),
        ids: Ids::default(),
        walls: HashMap::new(),
        holes: Vec::new(),
        doors: Vec::new(),
        ok: true,
    };
    // Floor patches are obstacles too: their ids are taken first.
    for patch in floor.iter().flat_map(|f| &f.patches) {
        obstacles.ok &= obstacles
            .ids
            .claim(&patch.id, patch.id_span.clone(), top.reader());
    }
    for (i, t) in top.tables("obstacle").into_iter().enumerate() {
        obstacles.read(i, t);
    }
    obstacles.resolve_doors();
    if !obstacles.ok {
        return None;
    }
    obstacles.slots.into_iter().collect()
}

/// The obstacles read so far.
struct Obstacles<'a> {
    reader: &'a Reader<'a>,
    cx: &'a Cx<'a>,
    floor_bounds: Option<Bounds>,
    /// The floor, for the height of what stands on it.
    floor: Option<&'a floor::FloorSpec>,
    slots: Vec<Slot>,
    ids: Ids,
    /// Walls by id: their slot and what doors need to know.
    walls: HashMap<String, (usize, WallInfo)>,
    doors: Vec<PendingDoor>,
    /// The drop-offs' holes so far: id, where declared (line, column), hole.
    holes: Vec<(String, (usize, usize), Hole)>,
    /// False once any obstacle has failed.
    ok: bool,
}

impl Obstacles<'_> {
    /// Reads the `i`-th (0-based) obstacle's table.
    fn read(&mut self, i: usize, mut t: Table<'_>) {
        let (line, column) = self.reader.document().line_column(t.span().start);
        t.set_context(format!("obstacle #{}", i + 1));
        let id = read_id(&t, &mut self.ids, self.reader);
        if let Some(id) = &id {
            t.set_context(format!("obstacle `{id}`"));
        }
        let kind_names = Kind::ALL.map(Kind::as_str);
        let kind = t.req("kind").and_then(|v| v.choice(&kind_names));
        let Some(kind) = kind.and_then(Kind::from_name) else {
            // Without a kind the other keys mean nothing: report no more.
            self.ok = false;
            return;
        };
        let header = Header {
            id: id.unwrap_or_else(|| format!("#{}", i + 1)),
            kind,
            line,
            column,
        };
        if kind == Kind::Door {
            self.queue_door(&t, header);
        } else {
            let built = self.build(&t, &header);
            match built {
                Some(obstacle) => self.slots.push(Some(obstacle)),
                None => self.ok = false,
            }
        }
        t.finish();
    }

    /// Builds any obstacle but a door, standing on the floor under its
    /// middle when it is a thing set down ([`stands_on_floor`]).
    fn build(&mut self, t: &Table<'_>, header: &Header) -> Option<Obstacle> {
        let obstacle = self.build_shape(t, header)?;
        if !stands_on_floor(header.kind, t) {
            return Some(obstacle);
        }
        let height = match (self.floor, footprint_middle(&obstacle)) {
            (Some(floor), Some(middle)) => floor.height_at(middle),
            _ => 0.0,
        };
        if height == 0.0 {
            return Some(obstacle);
        }
        let lift = nalgebra::Isometry3::translation(0.0, 0.0, height);
        Some(Obstacle {
            parts: obstacle.parts.iter().map(|p| p.moved(&lift)).collect(),
            ..obstacle
        })
    }

    /// Builds any obstacle but a door where its keys put it.
    fn build_shape(&mut self, t: &Table<'_>, header: &Header) -> Option<Obstacle> {
        let cx = self.cx;
        match header.kind {
            Kind::Wall => {
                let (parts, info) = structure::wall(t, cx)?;
                self.walls
                    .insert(header.id.clone(), (self.slots.len(), info));
                Some(header.obstacle(parts))
            }
            Kind::DropOff => {
                let (parts, hole) = structure::drop_off(t, cx, FLOOR_THICKNESS_M)?;
                check_hole_in_floor(t, &hole, self.floor_bounds)?;
                if let Some((other, (line, column), _)) =
                    self.holes.iter().find(|(_, _, h)| overlap(h, &hole))
                {
                    t.error(format!(
                        "the hole of {} overlaps the hole of drop-off `{other}` (line {line}, column {column}): drop-offs' holes may touch but not overlap",
                        t.context()
                    ));
                    return None;
                }
                self.holes.push((
                    header.id.clone(),
                    (header.line, header.column),
                    hole.clone(),
                ));
                Some(Obstacle {
                    hole: Some(hole),
                    ..header.obstacle(parts)
                })
            }
            Kind::Person => {
                let (parts, walk): (Vec<Part>, Option<Walk>) = person::person(t, cx)?;
                Some(Obstacle {
                    walk,
                    ..header.obstacle(parts)
                })
            }
            Kind::Mesh => {
                let parts = mesh::mesh(t, cx);
                let kind = mesh::as_kind(t);
                Some(Obstacle {
                    kind: kind?.unwrap_or(Kind::Mesh),
                    ..header.obstacle(parts?)
                })
            }
            Kind::Doorknob => {
                t.error(format!(
                    "obstacle `{}`: doorknobs come with their doors (see the door's `knob` table)",
                    header.id
                ));
                None
            }
            Kind::Floor => {
                t.error(format!(
                    "obstacle `{}`: floors are `[[floor]]` tables of their own, not obstacles",
                    header.id
                ));
                None
            }
            other => element_parts(t, other, cx).map(|parts| header.obstacle(parts)),
        }
    }

    /// Reads a door and keeps slots for it and its knobs until its wall is known.
    fn queue_door(&mut self, t: &Table<'_>, header: Header) {
        let Some(spec) = structure::door(t, &header.id, self.cx) else {
            self.ok = false;
            return;
        };
        let knob_ids = spec.knob.iter().flat_map(|k| &k.ids);
        for knob in knob_ids.clone() {
            self.ids.claim(knob, t.span(), self.reader);
        }
        let slot = self.slots.len();
        self.slots
            .extend(std::iter::repeat_n(None, 1 + knob_ids.count()));
        self.doors.push(PendingDoor {
            slot,
            header,
            spec,
            span: t.span(),
        });
    }

    /// Builds every door (and its knobs) now that every wall is known.
    fn resolve_doors(&mut self) {
        let mut filled: HashMap<(String, String), String> = HashMap::new();
        for door in std::mem::take(&mut self.doors) {
            let doorway = (door.spec.wall.clone(), door.spec.doorway.clone());
            if let Some(first) = filled.get(&doorway) {
                self.reader.error(
                    door.spec.doorway_span.clone(),
                    format!(
                        "door `{}` is in doorway `{}` of `{}`, which already holds door `{first}`",
                        door.header.id, doorway.1, doorway.0
                    ),
                );
                self.ok = false;
                continue;
            }
            filled.insert(doorway, door.header.id.clone());
            let resolved = resolve_door(door, &self.walls, &self.ids, self.reader, &mut self.slots);
            self.ok &= resolved;
        }
    }
}

/// The parts of the kinds that need nothing but their own table.
fn element_parts(t: &Table<'_>, kind: Kind, cx: &Cx<'_>) -> Option<Vec<Part>> {
    match kind {
        Kind::GlassWall => structure::glass_wall(t, cx),
        Kind::Pillar => structure::pillar(t, cx),
        Kind::Handrail => structure::handrail(t, cx),
        Kind::Table => furniture::table(t, cx),
        Kind::WaterFountain => furniture::water_fountain(t, cx),
        Kind::IvPole => furniture::iv_pole(t, cx),
        Kind::Cart => furniture::cart(t, cx),
        Kind::Wastebasket => furniture::wastebasket(t, cx),
        Kind::Box => furniture::box_(t, cx),
        Kind::Cuboid | Kind::Cylinder | Kind::Sphere | Kind::Capsule => {
            generic::generic(t, kind, cx)
        }
        Kind::Ceiling => overhead::ceiling(t, cx),
        Kind::Sign => overhead::sign(t, cx),
        Kind::Cable => overhead::cable(t, cx),
        Kind::Wall
        | Kind::Door
        | Kind::Doorknob
        | Kind::Person
        | Kind::DropOff
        | Kind::Mesh
        | Kind::Floor => None,
    }
}

/// The ids seen so far and where each was declared.
#[derive(Default)]
struct Ids {
    spans: HashMap<String, Range<usize>>,
}

impl Ids {
    /// Claims an id; a second claim is an error at `span`.
    fn claim(&mut self, id: &str, span: Range<usize>, reader: &Reader<'_>) -> bool {
        if let Some(first) = self.spans.get(id) {
            let (line, _) = reader.document().line_column(first.start);
            reader.error(
                span,
                format!("duplicate id `{id}`: it is already used on line {line}"),
            );
            false
        } else {
            self.spans.insert(id.to_string(), span);
            true
        }
    }

    fn contains(&self, id: &str) -> bool {
        self.spans.contains_key(id)
    }
}

fn read_id(t: &Table<'_>, ids: &mut Ids, reader: &Reader<'_>) -> Option<String> {
    let value = t.req("id")?;
    let id = value.str()?;
    if !valid_name(id) {
        value.error(format!(
            "id \"{id}\" may only hold letters, digits, `_`, `-` and `.`"
        ));
        return None;
    }
    ids.claim(id, value.span(), reader).then(|| id.to_string())
}

/// Whether two holes share more than an edge.
fn overlap(a: &Hole, b: &Hole) -> bool {
    let boxes = (0..2).all(|i| a.min[i] < b.max[i] && b.min[i] < a.max[i]);
    boxes && crate::polygon::overlap(&a.outline, &b.outline)
}

fn check_hole_in_floor(t: &Table<'_>, hole: &Hole, floor: Option<Bounds>) -> Option<()> {
    let Some((min, max)) = floor else {
        return Some(());
    };
    let inside = (0..2).all(|i| hole.min[i] >= min[i] && hole.max[i] <= max[i]);
    if !inside {
        t.error(format!(
            "the hole of {} reaches outside the floor's bounds ({min:?} to {max:?})",
            t.context()
        ));
        return None;
    }
    Some(())
}

/// Builds a door (and its knobs) in the slots kept for them.
fn resolve_door(
    door: PendingDoor,
    walls: &HashMap<String, (usize, WallInfo)>,
    ids: &Ids,
    reader: &Reader<'_>,
    slots: &mut [Slot],
) -> bool {
    let (spec, id) = (&door.spec, &door.header.id);
    let Some((wall_slot, wall)) = walls.get(&spec.wall) else {
        let why = if ids.contains(&spec.wall) {
            format!(
                "door `{id}` is in `{}`, which is not a wall (or has errors)",
                spec.wall
            )
        } else {
            format!(
                "door `{id}` is in wall `{}`, but there is no wall with that id",
                spec.wall
            )
        };
        reader.error(spec.wall_span.clone(), why);
        return false;
    };
    let Some(doorway) = wall.doorways.iter().find(|d| d.name == spec.doorway) else {
        let names: Vec<&str> = wall.doorways.iter().map(|d| d.name.as_str()).collect();
        let known = if names.is_empty() {
            "it has none".to_string()
        } else {
            format!("it has: {}", names.join(", "))
        };
        reader.error(
            spec.doorway_span.clone(),
            format!(
                "wall `{}` has no doorway `{}`; {known}",
                spec.wall, spec.doorway
            ),
        );
        return false;
    };
    if let Err(why) = structure::check_knob_fits(spec, doorway) {
        reader.error(door.span.clone(), format!("door `{id}`: {why}"));
        return false;
    }
    let (leaves, knobs) = structure::door_parts(spec, wall, doorway);
    let attached = |header: Header, parts, to: usize| Obstacle {
        attached_to: Some(to as ObstacleIndex),
        ..header.obstacle(parts)
    };
    let knob_ids = spec.knob.iter().flat_map(|k| &k.ids);
    for (i, (knob_id, parts)) in knob_ids.zip(knobs).enumerate() {
        let header = Header {
            id: knob_id.clone(),
            kind: Kind::Doorknob,
            line: door.header.line,
            column: door.header.column,
        };
        slots[door.slot + 1 + i] = Some(attached(header, parts, door.slot));
    }
    let slot = door.slot;
    slots[slot] = Some(attached(door.header, leaves, *wall_slot));
    true
}
