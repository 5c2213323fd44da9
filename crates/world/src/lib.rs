//! World files, built into a rapier/parry world with ground truth.
//!
//! (Crate documentation is completed below.)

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
