//! Backward search worker (`twinstar planner-bwd`). It arrives with the process group; the
//! search it will drive is `shared::search`, rooted at the goal.
