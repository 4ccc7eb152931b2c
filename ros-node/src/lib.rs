//! twinstar in nav2's planner server's place, as a ROS 2 node (`twinstar ros`): it serves
//! `compute_path_to_pose` and `compute_path_through_poses` with nav2's Jazzy types, publishes
//! each path on `/plan`, takes its map from map_server's `/map` or a costmap topic and its
//! updates (each a map version, patched in place), and the robot's pose from `/tf`. It
//! speaks rmw_zenoh's wire through ros2-client, built without DDS. The protocol parts are
//! without I/O ([`goals`], [`planning`], [`params`]); [`node`] is the loop around them,
//! with the planner in a thread of its own ([`planning_thread`]) so that cancels reach it.

pub mod client;
pub mod goals;
pub mod node;
pub mod params;
pub mod planning;
pub mod planning_thread;
pub mod transport;

pub use client::PlannerClient;
pub use node::{MapSource, NodeError, NodeSetup, Ran, RosNode};
pub use params::{NodeParams, read_params};
pub use planning::{MakePlanner, Planning};
pub use transport::Endpoints;
