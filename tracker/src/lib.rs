//! Path smoothing and tracking: key points, polar-polynomial corners, and a simulated robot
//! following the result.

pub mod clearance;
pub mod corner;
pub mod costs;
pub mod follow;
pub mod keypoints;
pub mod pipeline;
pub mod process;
pub mod repair;
pub mod smooth;
