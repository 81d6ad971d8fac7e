//! High-level planning (the paper, Section 3.1): text to object, contact parts, rewrite and action script.
