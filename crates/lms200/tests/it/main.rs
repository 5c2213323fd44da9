//! The `lms200` integration tests, in one binary (one link instead of one per file).

mod device;
mod host;
mod roundtrip;
mod soak;
mod vectors;
