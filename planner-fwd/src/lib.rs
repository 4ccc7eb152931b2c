//! Forward search worker (`twinstar planner-fwd`). It arrives with the process group; the
//! search it will drive is `shared::search`.
