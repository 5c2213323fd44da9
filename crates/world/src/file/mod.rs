//! Reading a world file into obstacles, materials and a floor.

mod common;
mod furniture;
mod generic;
mod person;
mod structure;

use std::collections::HashMap;
use std::ops::Range;

use tomlread::{Document, Errors, Reader, Table};

use crate::material::{Materials, valid_name};
use crate::{Hole, Kind, Material, MaterialIndex, Obstacle, ObstacleIndex, Part, Walk};
use common::{COORD, Cx};
use structure::{DoorSpec, WallInfo};

/// Thickness of the floor slabs, metres (their top is z = 0).
pub(crate) const FLOOR_THICKNESS_M: f64 = 0.05;

/// What a world file describes.
#[derive(Clone, Debug)]
pub(crate) struct Spec {
    pub(crate) name: String,
    pub(crate) floor_bounds: Option<([f64; 2], [f64; 2])>,
    pub(crate) floor_material: MaterialIndex,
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
    let floor = read_floor(&top, &cx);
    let obstacles = read_obstacles(&top, &cx, floor.as_ref().and_then(|f| f.0));
    top.finish();
    let (floor_bounds, floor_material) = floor?;
    Some(Spec {
        name,
        floor_bounds,
        floor_material,
        materials: materials.into_vec(),
        obstacles: obstacles?,
    })
}

type Bounds = ([f64; 2], [f64; 2]);

/// `[floor]`: optional `bounds = { min = [x, y], max = [x, y] }` and `material`.
fn read_floor(top: &Table<'_>, cx: &Cx<'_>) -> Option<(Option<Bounds>, MaterialIndex)> {
    let Some(floor) = top.opt_table("floor", "`floor`") else {
        if top.contains("floor") {
            return None;
        }
        return Some((None, cx.materials.builtin("vinyl_floor")));
    };
    let material = cx.material(&floor, "material", "vinyl_floor");
    let bounds = match floor.opt_table("bounds", "`floor.bounds`") {
        Some(b) => {
            let (min, max) = (b.req_point2("min", COORD), b.req_point2("max", COORD));
            b.finish();
            let (min, max) = (min?, max?);
            if !(max[0] - min[0] >= 1.0 && max[1] - min[1] >= 1.0) {
                floor.error("`floor.bounds`: `max` must exceed `min` by at least 1 m in x and y");
                return None;
            }
            Some((min, max))
        }
        None if floor.contains("bounds") => return None,
        None => None,
    };
    floor.finish();
    Some((bounds, material))
}

/// An obstacle slot: filled at once, or (doors and their knobs) once every
/// wall is known.
type Slot = Option<Obstacle>;

/// A door waiting for its wall.
struct PendingDoor {
    slot: usize,
    id: String,
    spec: DoorSpec,
    span: Range<usize>,
}

/// Reads every `[[obstacle]]`, in file order.
fn read_obstacles(
    top: &Table<'_>,
    cx: &Cx<'_>,
    floor_bounds: Option<Bounds>,
) -> Option<Vec<Obstacle>> {
    let reader = top.reader();
    let doc = reader.document();
    let kind_names = Kind::ALL.map(Kind::as_str);
    let mut slots: Vec<Slot> = Vec::new();
    let mut ids = Ids::default();
    let mut walls: HashMap<String, (usize, WallInfo)> = HashMap::new();
    let mut doors = Vec::new();
    let mut ok = true;

    for (i, mut t) in top.tables("obstacle").into_iter().enumerate() {
        let (line, column) = doc.line_column(t.span().start);
        t.set_context(format!("obstacle #{}", i + 1));
        let id = read_id(&t, &mut ids, reader);
        if let Some(id) = &id {
            t.set_context(format!("obstacle `{id}`"));
        }
        let id = id.unwrap_or_else(|| format!("#{}", i + 1));
        let Some(kind) = t
            .req("kind")
            .and_then(|v| v.choice(&kind_names))
            .and_then(Kind::from_name)
        else {
            // Without a kind the other keys mean nothing: report no more.
            ok = false;
            continue;
        };
        let new = |parts: Vec<Part>| Obstacle {
            id: id.clone(),
            kind,
            parts,
            line,
            column,
            walk: None,
            attached_to: None,
            hole: None,
        };
        let slot = slots.len();
        let built: Option<Obstacle> = match kind {
            Kind::Wall => structure::wall(&t, cx).map(|(parts, info)| {
                walls.insert(id.clone(), (slot, info));
                new(parts)
            }),
            Kind::Door => {
                if let Some(spec) = structure::door(&t, &id, cx) {
                    for knob in spec.knob.iter().flat_map(|k| &k.ids) {
                        ids.claim(knob, t.span(), reader);
                    }
                    let knobs = spec.knob.as_ref().map_or(0, |k| k.ids.len());
                    doors.push(PendingDoor {
                        slot,
                        id: id.clone(),
                        spec,
                        span: t.span(),
                    });
                    slots.extend(std::iter::repeat_n(None, 1 + knobs));
                } else {
                    ok = false;
                }
                t.finish();
                continue;
            }
            Kind::DropOff => {
                structure::drop_off(&t, cx, FLOOR_THICKNESS_M).and_then(|(parts, hole)| {
                    check_hole_in_floor(&t, &hole, floor_bounds)?;
                    Some(Obstacle {
                        hole: Some(hole),
                        ..new(parts)
                    })
                })
            }
            Kind::Person => person::person(&t, cx)
                .map(|(parts, walk): (Vec<Part>, Option<Walk>)| Obstacle { walk, ..new(parts) }),
            Kind::Doorknob => {
                t.error(format!(
                    "obstacle `{id}`: doorknobs come with their doors (see the door's `knob` table)"
                ));
                None
            }
            other => element_parts(&t, other, cx).map(new),
        };
        t.finish();
        match built {
            Some(obstacle) => slots.push(Some(obstacle)),
            None => ok = false,
        }
    }

    let mut filled: HashMap<(String, String), String> = HashMap::new();
    for door in doors {
        let doorway = (door.spec.wall.clone(), door.spec.doorway.clone());
        if let Some(first) = filled.get(&doorway) {
            reader.error(
                door.spec.doorway_span.clone(),
                format!(
                    "door `{}` is in doorway `{}` of `{}`, which already holds door `{first}`",
                    door.id, doorway.1, doorway.0
                ),
            );
            ok = false;
            continue;
        }
        filled.insert(doorway, door.id.clone());
        ok &= resolve_door(door, &walls, &ids, reader, &mut slots);
    }
    if !ok {
        return None;
    }
    slots.into_iter().collect()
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
        Kind::Wall | Kind::Door | Kind::Doorknob | Kind::Person | Kind::DropOff => None,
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

/// Builds a door (and its knobs) now that every wall is known.
fn resolve_door(
    door: PendingDoor,
    walls: &HashMap<String, (usize, WallInfo)>,
    ids: &Ids,
    reader: &Reader<'_>,
    slots: &mut [Slot],
) -> bool {
    let spec = &door.spec;
    let Some((wall_slot, wall)) = walls.get(&spec.wall) else {
        let why = if ids.contains(&spec.wall) {
            format!(
                "door `{}` is in `{}`, which is not a wall (or has errors)",
                door.id, spec.wall
            )
        } else {
            format!(
                "door `{}` is in wall `{}`, but there is no wall with that id",
                door.id, spec.wall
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
        reader.error(door.span.clone(), format!("door `{}`: {why}", door.id));
        return false;
    }
    let (leaves, knobs) = structure::door_parts(spec, wall, doorway);
    let (line, column) = reader.document().line_column(door.span.start);
    let obstacle = |id: &str, kind, parts, attached_to| Obstacle {
        id: id.to_string(),
        kind,
        parts,
        line,
        column,
        walk: None,
        attached_to: Some(attached_to as ObstacleIndex),
        hole: None,
    };
    slots[door.slot] = Some(obstacle(&door.id, Kind::Door, leaves, *wall_slot));
    let knob_ids = spec.knob.iter().flat_map(|k| &k.ids);
    for (i, (id, parts)) in knob_ids.zip(knobs).enumerate() {
        slots[door.slot + 1 + i] = Some(obstacle(id, Kind::Doorknob, parts, door.slot));
    }
    true
}
