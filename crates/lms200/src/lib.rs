//! lms200 (under construction).
