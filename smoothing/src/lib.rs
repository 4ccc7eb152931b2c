//! Path smoothing and tracking for a robot, with no I/O: key points along the grid path
//! (`keypoints`, held to the traversal costs by `costs`), polar-polynomial corners
//! (`corner`, the paper's eqs. 9, 11 and 12), smoothing with the corner radius chosen and
//! checked against the obstacles (`smooth`, each corner's curve chosen by `fit`), repair of corners without room (`repair`),
//! exact disc clearance and the map the robot's centre sees (`clearance`), unicycle
//! following (`follow`), all of it in order (`pipeline`), and the robot itself (`robot`).

pub mod clearance;
pub mod corner;
pub mod costs;
mod fit;
pub mod follow;
pub mod keypoints;
pub mod pipeline;
pub mod repair;
pub mod robot;
pub mod smooth;

pub use robot::Robot;
