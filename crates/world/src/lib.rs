//! world (under construction).
