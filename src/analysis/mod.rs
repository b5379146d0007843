//! Error metrics of a simulated state against the analytic Taylor–Green solution.
pub mod error;
