//! The `sim` integration tests, in one binary (one link instead of one per file).

mod laser;
mod scene_caster;
