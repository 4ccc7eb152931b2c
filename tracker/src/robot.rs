//! The robot being planned for (defined in `shared`, since it also travels between the
//! coordinator and the tracker process).

pub use shared::robot::Robot;
