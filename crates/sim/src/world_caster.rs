//! The world's rapier colliders as the scanner's caster (added once the world crate lands).
