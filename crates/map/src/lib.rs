//! map (under construction).
