//! The `world` integration tests, in one binary (one link instead of one per file).

mod bundled;
mod errors;
mod geometry;
mod meshes;
mod overhead;
mod people;
