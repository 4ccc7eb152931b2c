//! The `twinstar tracker` process of a group: it gets the map's terrain once, then each grid
//! path with the robot, and answers with the smooth path and the simulated runs, computed by
//! [`smoothing`].

pub mod process;
