//! `twinstar planner-fwd`, `twinstar planner-bwd` and `twinstar tracker`: the roles a
//! coordinator starts, never by hand. Their names and flags are [`shared::roles`]', which
//! the coordinator builds the command lines from.

use crate::exit::Exit;
use clap::Args;
use shared::GroupId;
use shared::roles::flags;
use worker::{WorkerArgs, WorkerError};

/// What every child is told: its group and its parent.
#[derive(Debug, Args)]
pub struct ChildOf {
    /// The process group (its iceoryx2 file prefix).
    #[arg(long = flags::GROUP, value_parser = GroupId::parse)]
    pub group: GroupId,
    /// The coordinator's pid: the child leaves when it goes away.
    #[arg(long = flags::PARENT)]
    pub parent: u32,
}

#[derive(Debug, Args)]
pub struct WorkerCli {
    #[command(flatten)]
    pub of: ChildOf,
    /// Which pair of the group.
    #[arg(long = flags::PAIR)]
    pub pair: u32,
}

pub fn run(
    cli: &WorkerCli,
    worker: fn(&WorkerArgs) -> Result<(), WorkerError>,
) -> anyhow::Result<Exit> {
    let args = WorkerArgs {
        group: cli.of.group.clone(),
        pair: cli.pair,
        parent: cli.of.parent,
    };
    worker(&args)?;
    Ok(Exit::Success)
}

pub fn run_tracker(cli: &ChildOf) -> anyhow::Result<Exit> {
    tracker::process::run(&cli.group, cli.parent)?;
    Ok(Exit::Success)
}
