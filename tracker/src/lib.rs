//! Path smoothing and tracking: key points, polar-polynomial corners, and a simulated robot
//! following the result.

pub mod corner;
