//! The `raster` integration tests, in one binary (one link instead of one per file).

mod png;
