//! The `world` integration tests, in one binary (one link instead of one per file).

mod bundled;
mod errors;
mod floors;
mod geometry;
mod meshes;
mod overhead;
mod people;
mod plan;
