//! World files, built into a rapier/parry world with ground truth.
//!
//! A world file (TOML) lists the elements of a building — walls with
//! doorways, doors and their knobs, glass walls, pillars, handrails,
//! tables, water fountains, IV poles, carts, wastebaskets, boxes, people
//! (standing or walking), drop-offs — and generic shapes. [`World::load`]
//! reads it, checks every value, and builds each element's parts into
//! rapier colliders: the same geometry physics would use answers the
//! simulated scanner's ray casts ([`World::cast_ray`]). Every obstacle keeps
//! its ground truth — id, [`Kind`], parts, where it was declared — and the
//! world answers the judge's questions: does an obstacle occupy a prism
//! ([`World::occupies`]), its footprint and height span, the true height
//! field ([`World::surface_height_at`]). [`World::write_obj`] exports the
//! geometry for Blender or another ray caster.
//!
//! ```
//! use std::path::Path;
//! use nalgebra::{Point3, Vector3};
//! use world::{Kind, Target, World};
//!
//! let text = r#"
//! [[obstacle]]
//! id = "hall_left"
//! kind = "wall"
//! points = [[0, 1.06], [20, 1.06]]
//! doorways = [{ name = "lab", at_m = 8, width_m = 1.0 }]
//!
//! [[obstacle]]
//! id = "t1"
//! kind = "table"
//! at = [5, 0]
//! height_m = 0.75
//! "#;
//! let mut world = World::parse(text, Path::new("hall.toml")).unwrap();
//!
//! // A level beam at 1 m from (0.5, 0) along +x passes over the table
//! // (its top is at 0.75 m) and meets nothing; one at 0.74 m meets the
//! // top's edge, 0.6 m before the table's centre.
//! let beam = |z: f64| world.cast_ray(&Point3::new(0.5, 0.0, z), &Vector3::x(), 30.0, None);
//! assert!(beam(1.0).is_none());
//! let hit = beam(0.74).unwrap();
//! assert_eq!(hit.target, Target::Obstacle(world.find("t1").unwrap()));
//! assert!((hit.range_m - 3.9).abs() < 1e-5);
//!
//! // Ground truth for the judge: the table top occupies 0.7–0.8 m over
//! // its centre, the space between its legs does not.
//! let t1 = world.find("t1").unwrap();
//! assert_eq!(world.obstacles()[t1 as usize].kind, Kind::Table);
//! assert!(world.occupies(t1, [4.9, -0.1], [5.1, 0.1], 0.7, 0.8));
//! assert!(!world.occupies(t1, [4.9, -0.1], [5.1, 0.1], 0.1, 0.6));
//!
//! // Errors name the file, line and column.
//! let err = World::parse("[[obstacle]]\nid = \"x\"\nkind = \"box\"\nat = [1, nan]\n",
//!                        Path::new("bad.toml")).unwrap_err();
//! assert_eq!(err.to_string(), "bad.toml:4:10: `at[1]` must be a finite number, found nan");
//! # world.set_time(1.0);
//! ```
//!
//! # Conventions
//!
//! REP 103: x forward, y left, z up; the floor's top is z = 0. SI units
//! (metres, seconds) everywhere; angles in files are degrees, in keys
//! named `*_deg`. Parts ([`Part`]) are in world coordinates at t = 0.
//!
//! # The world file
//!
//! Top-level keys, all optional:
//!
//! | key | meaning |
//! |---|---|
//! | `name` | the world's name (default: the file's stem) |
//! | `description` | free text |
//! | `[floor]` | `bounds = { min = [x, y], max = [x, y] }` (default: everything plus 10 m), `material` (default `vinyl_floor`) |
//! | `[materials.NAME]` | `remission` (0..100; above 1 for retro-reflectors), `specular` (0..1, default 0: the share returned only near the normal), `mirror` (0..1, default 0: a mirror's reflectance; it mirrors beams and answers only when met head on), optional `glass = { return_at_normal, return_width_deg, diffuse_return, mirror_at_grazing }` (defaults: [`Glass::CLEAR`]). A name from the palette overrides it. |
//! | `[[obstacle]]` | one per element: `id` (unique; letters, digits, `_`, `-`, `.`), `kind`, the kind's keys below, and `material` (a palette or `[materials]` name) |
//!
//! The built-in palette (remission at 905 nm, then the specular share):
//! `paint` 0.80/0.02, `dark_paint` 0.15/0.05, `concrete` 0.35/0,
//! `wood` 0.45/0.1, `metal` 0.50/0.3, `brushed_steel` 0.55/0.6,
//! `vinyl_floor` 0.45/0.2, `polished_floor` 0.40/0.5, `carpet` 0.25/0,
//! `dark_rubber` 0.05/0, `plastic` 0.35/0.1, `black_plastic` 0.08/0.2,
//! `white_plastic` 0.80/0.1, `fabric` 0.40/0, `dark_fabric` 0.04/0,
//! `linen` 0.80/0, `cardboard` 0.60/0, `glass` 0.05 (with
//! [`Glass::CLEAR`]), `foliage` 0.45/0, `bark` 0.25/0, `skin` 0.50/0,
//! `clothing` 0.35/0, `reflector` 2.5/0, `mirror` 0.02/0 (a mirror of
//! reflectance 0.9: silvered glass in the near infrared). The remission is the diffuse
//! reflectivity a surface shows at normal incidence (SICK's definition: a
//! white Lambertian target is 1.0; black foam rubber about 0.024, which
//! `dark_fabric` follows); the specular share is the part of that light a
//! glossy surface returns only within a few degrees of the normal (see the
//! `sim` crate's echo model), estimated from the surfaces' look, not
//! measured.
//!
//! Unknown keys are errors (with the keys that would have been understood);
//! every number is checked where it is read (finite; positive where it is a
//! size; within realistic limits). Several errors are reported at once.
//!
//! ## Kinds and their keys
//!
//! Defaults in parentheses after each key (for a choice, the first is
//! the default). Points are `[x, y]`; `at` places an element standing on
//! the floor and `yaw_deg` turns it about z (its local x is its length).
//!
//! - **`wall`**: `points` (a polyline, ≥ 2 points; closed if the last
//!   equals the first), `height_m` (2.5), `thickness_m` (0.12) (centred on
//!   the line), `doorways` (array of tables: `name`, `segment` (0) (index
//!   of the polyline segment), `at_m` (distance of the doorway's centre
//!   from the segment's start), `width_m` (0.9), `height_m` (2.1)). The wall
//!   above a doorway stays as a lintel. Material (`paint`).
//! - **`door`**: `wall` (a wall's id), `doorway` (one of its doorways'
//!   names), `open_deg` (0 = closed; up to 180), `leaves` (1) (2: a double
//!   door hinged at both jambs), `hinge` ("start" | "end": the jamb nearer
//!   the segment's start or end; single leaves only), `opens` ("left" |
//!   "right" of the segment's direction: the side the door swings into; a
//!   closed leaf sits flush with that face of the wall), `thickness_m`
//!   (0.045), material (`wood`), `knob` (a table: `id` (`"<door>.knob"`),
//!   `height_m` (0.95), `proud_m` (0.06, how far the knob stands out from
//!   the leaf), `radius_m` (0.028), `backset_m` (0.065, from the leaf's
//!   latch edge), `material` (`metal`); or `knob = false`). Each leaf's knob
//!   (a ball on a shaft on both faces) is an obstacle of kind `doorknob`
//!   of its own, with id `"<door>.knob"` (double doors:
//!   `"<door>.knob.start"`, `"<door>.knob.end"`). The leaf leaves 1 cm
//!   under it and 3 mm to the frame.
//! - **`glass_wall`**: `from`, `to`, `height_m` (2.2) (the glass's top),
//!   `gap_below_m` (0) (between floor and glass), `pane_thickness_m`
//!   (0.01), material (`glass`); with `pillar_spacing_m` the panes stand
//!   between square pillars (`pillar_size_m` (0.2), `pillar_height_m`
//!   (= `height_m`), `pillar_material` (`concrete`)) no further apart than
//!   that, at both ends and evenly between; without it, one pane.
//! - **`pillar`**: `at`, `shape` ("square" | "round"), `width_m` (0.3)
//!   (the diameter when round), `height_m` (2.7), `yaw_deg`, material
//!   (`concrete`).
//! - **`handrail`**: `from`, `to`, `height_m` (0.9) (the rail's top),
//!   `rail_radius_m` (0.02), `posts` (true) (`false`: held by a wall or by
//!   pillars at its ends, whose brackets are not modelled),
//!   `post_spacing_m` (1.5), `post_radius_m` (0.02), material (`metal`).
//! - **`table`**: `at`, `yaw_deg`, `top` ("rectangle" | "round": a disc
//!   `size_m[0]` across, its legs on the square inscribed in it),
//!   `size_m` (\[1.2, 0.75\]) (length, width),
//!   `height_m` (0.75) (the top's surface), `top_thickness_m` (0.03),
//!   `base` ("legs": four square legs 3 cm in from the corners | "pedestal":
//!   a column on a low round foot | "cantilever": an over-bed table, a
//!   column at one short end (−x) on a 5 cm high U-shaped foot whose arms
//!   run 70 % of the length under the top), `leg_size_m` (0.05), material
//!   (`wood`), `leg_material` (`metal`).
//! - **`water_fountain`**: wall-mounted, nothing below it. `at` (the
//!   middle of its back, on the wall's face), `yaw_deg` (the way it faces,
//!   out of the wall), `width_m` (0.45), `depth_m` (0.45) (out from the
//!   wall), `top_m` (0.9) (its highest point, the spout; ADA: at most
//!   0.915 m), `underside_m` (0.68) (knee clearance below), material
//!   (`metal`). The basin is a box up to 4 cm under `top_m`; the spout
//!   stands on it 10 cm behind the front.
//! - **`iv_pole`**: `at`, `yaw_deg`, `height_m` (1.9), `pole_radius_m`
//!   (0.0125), `base_diameter_m` (0.6), `base_height_m` (0.12, at most 0.15),
//!   `legs` (5), `bag` (true) (an IV bag hanging from the hook bar at the
//!   top), material (`metal`). The base is a hub, radial legs and a castor
//!   under each leg's tip.
//! - **`cart`**: `at`, `yaw_deg`, `size_m` (\[0.9, 0.5\]), `height_m` (1.0)
//!   (the top shelf's surface), `shelves` (3) (evenly from
//!   `bottom_shelf_m` (0.15) to the top), `post_size_m` (0.025),
//!   `shelf_thickness_m` (0.02), `castor_height_m` (0.1), material
//!   (`metal`). Four corner posts on castors; the sides are open.
//! - **`wastebasket`**: `at`, `yaw_deg` (a square one turns), `shape` ("round" | "square"), `width_m`
//!   (0.3), `height_m` (0.4), material (`plastic`).
//! - **`box`**: `at`, `yaw_deg`, `size_m` (\[0.4, 0.3, 0.3\]), material
//!   (`cardboard`).
//! - **`person`**: `height_m` (1.7), material (`clothing`), `head_material`
//!   (`skin`); standing: `at`, `yaw_deg`, and optionally `group = { count
//!   [3] (2–12), radius_m [0.5] }` (that many people in a ring of that
//!   radius about `at`, each facing its centre, the first on the `yaw_deg`
//!   side: one obstacle); or walking: `walk = { path = [[x, y], ...] (≥ 2
//!   points), speed_mps [1.2], mode ["loop" | "back_and_forth"], start_m
//!   [0], leg_speeds_mps [one per leg: a loop's closing leg last;
//!   back-and-forth walks each leg back at its own], pause_s [a number for
//!   every point, or one per point: how long it stands there each time it
//!   arrives] }` (no `at`: it starts on its path), and `swing_legs` (true:
//!   its legs swing about the hips at walking cadence, a step of 0.41 of
//!   its height, so a scanner at shin height sees them part and close;
//!   false: a rigid body). The body (two legs, a torso capsule, two arms,
//!   a head) rides a rapier kinematic body, each swinging leg one of its
//!   own; see (`Walk`) for where it is when.
//! - **`drop_off`**: an axis-aligned hole in the floor, `min`, `max` (its
//!   corners), `depth_m` (3), material (`concrete`). It owns its pit: side
//!   walls under the floor's edge and a bottom `depth_m` down, so beams
//!   into the hole return from below the floor.
//! - **`ceiling`**: a slab over the rectangle `min`..`max`, its underside
//!   at `height_m` (2.7), `thickness_m` (0.1), material (`paint`).
//! - **`sign`**: a board hanging on two cables: `at` (its middle),
//!   `yaw_deg` (the way its face looks), `width_m` (0.9), `height_m` (0.3)
//!   (the board's), `thickness_m` (0.02), `bottom_m` (2.1) (its lower edge
//!   above the floor), `hung_from_m` (2.7) (where the cables, at 0.4 of
//!   its width either side of the middle, hang from), `cable_radius_m`
//!   (0.002), material (`white_plastic`), `cable_material` (`metal`).
//! - **`cable`**: a thin rod between two points in space, `from = [x, y,
//!   z]`, `to`, `radius_m` (0.005), material (`dark_rubber`): a cable
//!   hanging from the ceiling, a wire across a doorway.
//! - **`cuboid`**, **`cylinder`**, **`sphere`**, **`capsule`**: generic
//!   shapes placed freely, `center = [x, y, z]`, `yaw_deg`, `pitch_deg`,
//!   `roll_deg` (applied roll about x, then pitch about y, then yaw about
//!   z), and `size_m = [x, y, z]` (cuboid), `radius_m` and `height_m`
//!   (cylinder along z; capsule along z, `height_m` tip to tip), `radius_m`
//!   (sphere). Or several shapes of the kind as one obstacle: `parts = [{
//!   center = .., size_m = .., material = .. }, ...]` (a bed, a chair, a
//!   shelf), each taking the obstacle's material unless it names its own.
//!
//! # Limitations
//!
//! - Geometry is single precision (rapier's f32): ranges are good to a few
//!   micrometres within the ±1000 m coordinates a file may use.
//! - Drop-off holes are axis-aligned rectangles; the floor is cut into
//!   axis-aligned slabs around them.
//! - Wastebaskets are solid up to their rim; door leaves have no frames or
//!   hinges; wall-mounted handrails and the pillars' rails have no
//!   brackets; walls are cut square at doorways.
//! - Doors are static (open or closed as the file says); only people move.
//! - Obstacles may overlap each other (the scanner sees the union); the
//!   file is not checked for elements standing inside walls.
//! - [`World::set_time`] runs one rapier collision pass when someone walks:
//!   call it per mirror turn or per scan, not per beam.
//! - `occupies` tests each part exactly; `footprint_aabb` and `height_span`
//!   are bounding boxes (exact for upright parts, conservative for tilted
//!   round ones).

mod error;
mod file;
mod kind;
mod material;
mod obj;
mod obstacle;
mod part;
mod query;
mod walk;
mod world;

pub use error::WorldError;
pub use kind::Kind;
pub use material::{Glass, Material, MaterialIndex};
pub use obstacle::{Hole, Obstacle, ObstacleIndex};
pub use part::{Part, PartShape};
pub use query::{ColliderKey, RayHit, Target};
pub use walk::{Walk, WalkMode};
pub use world::World;
