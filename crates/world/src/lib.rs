//! World files, built into a rapier/parry world with ground truth.
//!
//! A world file (TOML) lists the elements of a building — walls with
//! doorways, doors and their knobs, glass walls, pillars, handrails,
//! tables, water fountains, IV poles, carts, wastebaskets, boxes, people
//! (standing or walking), drop-offs — and generic shapes, on a floor that
//! may slope and step (`[[floor]]` patches: ramps, levels, steps,
//! thresholds; [`Floor`], [`World::floor_at`]). [`World::load`]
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
//! Every key, kind by kind, with its units, default and an example, is in
//! `worlds/README.md` ("The world file, key by key"); the bundled worlds
//! there use most of them. Angles in files are degrees (`*_deg`), lengths
//! metres (`*_m`), speeds m/s; unknown keys are errors that name the keys
//! understood; every number is checked where it is read.
//!
//! # Limitations
//!
//! - Geometry is single precision (rapier's f32): ranges are good to a few
//!   micrometres within the ±1000 m coordinates a file may use.
//! - The floor is solid from each surface down to one bottom below the
//!   lowest; a patch's sides are vertical. Holes cut every floor; a pit's
//!   bottom is `depth_m` below z = 0, whatever floor its hole is cut in.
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
mod floor;
mod gltf;
pub mod import;
mod kind;
mod material;
pub mod meshfile;
mod obj;
mod obstacle;
mod part;
mod plan;
mod polygon;
mod query;
mod walk;
mod world;

pub use error::WorldError;
pub use floor::{Floor, FloorPatch, FloorPoint, Plane};
pub use kind::Kind;
pub use material::{Glass, Material, MaterialIndex};
pub use obstacle::{Hole, Obstacle, ObstacleIndex};
pub use part::{Part, PartShape};
pub use plan::{MAX_PLAN_CELLS, Plan, PlanCell, PlanOptions, STRUCTURE};
pub use query::{ColliderKey, RayHit, Target};
pub use walk::{Walk, WalkMode};
pub use world::{Detour, World};
