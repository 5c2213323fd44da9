//! The `carmen` integration tests, in one binary.

mod common;
mod excerpt;
mod malformed;
mod newer_messages;
mod sniffing;
