//! Scenes: initial particle sets and, where one exists, the analytic solution.

pub mod builtin;
pub mod file;
pub mod geometry;
pub mod initial;
pub mod spec;
pub mod taylor_green;
pub mod taylor_green_3d;
