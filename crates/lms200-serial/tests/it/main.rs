//! The `lms200-serial` integration tests, in one binary (one link instead of one per file).

mod pty;
mod telegram_tap;
