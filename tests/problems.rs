//! The point of each problem of the assignment, measured on real renders of the
//! reference shaders (lavapipe, validation on).

#[path = "problems/measure.rs"]
mod measure;
