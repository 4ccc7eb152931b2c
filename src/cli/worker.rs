//! `twinstar planner-fwd`, `twinstar planner-bwd` and `twinstar tracker`: the roles a
//! coordinator starts; never started by hand.

use crate::exit::Exit;
use clap::Args;
use shared::ipc::GroupId;
use shared::worker::{WorkerArgs, WorkerError};

#[derive(Debug, Args)]
pub struct WorkerCli {
    /// The process group (its iceoryx2 file prefix).
    #[arg(long, value_parser = GroupId::parse)]
    group: GroupId,
    /// Which pair of the group.
    #[arg(long)]
    pair: u32,
    /// The coordinator's pid: the worker leaves when it goes away.
    #[arg(long)]
    parent: u32,
}

pub fn run(
    cli: &WorkerCli,
    worker: fn(&WorkerArgs) -> Result<(), WorkerError>,
) -> anyhow::Result<Exit> {
    let args = WorkerArgs {
        group: cli.group.clone(),
        pair: cli.pair,
        parent: cli.parent,
    };
    worker(&args)?;
    Ok(Exit::Success)
}

#[derive(Debug, Args)]
pub struct TrackerCli {
    /// The process group (its iceoryx2 file prefix).
    #[arg(long, value_parser = GroupId::parse)]
    group: GroupId,
    /// The coordinator's pid: the tracker leaves when it goes away.
    #[arg(long)]
    parent: u32,
}

pub fn run_tracker(cli: &TrackerCli) -> anyhow::Result<Exit> {
    tracker::process::run(&cli.group, cli.parent)?;
    Ok(Exit::Success)
}
