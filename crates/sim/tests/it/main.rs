//! The `sim` integration tests, in one binary (one link instead of one per file).

mod ground;
mod laser;
mod scene_caster;
