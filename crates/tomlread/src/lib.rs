//! tomlread (under construction).
