//! lms200-serial (under construction).
