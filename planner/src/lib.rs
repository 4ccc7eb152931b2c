//! Planning on one map, with no I/O: a query and its answer ([`PlanRequest`],
//! [`PlanOutcome`]), the narrow [`Planner`] trait every mode answers through, the search in
//! this process ([`InProcessPlanner`]), and the map it plans on, made one way everywhere ([`planning_map`]). The
//! process group (`coordinator`) is another `Planner`.

mod cancel;
pub mod ends;
mod error;
mod in_process;
mod planner;
pub mod planning_map;
mod request;
mod robot_plan;
pub mod turns;

pub use cancel::Cancel;
pub use error::{MapChange, PlanError, check_same_size};
pub use in_process::{EXPANSIONS_PER_CLOCK_LOOK, InProcessPlanner};
pub use planner::Planner;
pub use request::{
    AnsweredBy, Explored, GroupStats, MAX_PLANNING_TIME, PlanOutcome, PlanRequest, Settings,
    deadline_after,
};
pub use robot_plan::{Finish, OnCosts, RobotPlan, plan_for_robot};
