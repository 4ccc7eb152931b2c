//! `twinstar planner-fwd`, `twinstar planner-bwd` and `twinstar tracker`: the roles a
//! coordinator starts, never by hand. Their names and flags are [`shared::roles`]', which
//! the coordinator builds the command lines from.

use crate::exit::Exit;
use clap::Args;
use shared::GroupId;
use shared::roles::flags;
use worker::{WorkerArgs, WorkerError};

#[derive(Debug, Args)]
pub struct WorkerCli {
    /// The process group (its iceoryx2 file prefix).
    #[arg(long = flags::GROUP, value_parser = GroupId::parse)]
    pub group: GroupId,
    /// Which pair of the group.
    #[arg(long = flags::PAIR)]
    pub pair: u32,
    /// The coordinator's pid: the worker leaves when it goes away.
    #[arg(long = flags::PARENT)]
    pub parent: u32,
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
    #[arg(long = flags::GROUP, value_parser = GroupId::parse)]
    pub group: GroupId,
    /// The coordinator's pid: the tracker leaves when it goes away.
    #[arg(long = flags::PARENT)]
    pub parent: u32,
}

pub fn run_tracker(cli: &TrackerCli) -> anyhow::Result<Exit> {
    tracker::process::run(&cli.group, cli.parent)?;
    Ok(Exit::Success)
}
