//! `twinstar ros`: the planner as a ROS 2 node in nav2's planner server's place
//! ([`ros_node`]), on rmw_zenoh's wire. Its planning options come from a nav2 params file,
//! so that a nav2 user changes one launch line; the command line says only where the node
//! listens and which topics it reads.

use super::options::{ConnectivityArg, MeetArg, Mode, Queries, SearchArgs};
use crate::exit::Exit;
use anyhow::Context;
use clap::{Args, ValueEnum};
use coordinator::group::{DEFAULT_BATCH, DEFAULT_INLINE};
use planner::PlanError;
use ros_node::{Endpoints, MapSource, NodeParams, NodeSetup, RosNode, read_params};
use search::{Engine, Heuristic};
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct RosArgs {
    /// A nav2 params file: planner_server's `expected_planner_frequency` and
    /// `planner_plugins`, and under the plugin `tolerance`, `allow_unknown` and twinstar's
    /// own `engine`, `pairs` (0: in the node's process), `cost_weight`, `robot_radius` and
    /// `max_planning_time`. nav2's defaults without it.
    #[arg(long, value_name = "FILE")]
    params: Option<PathBuf>,
    /// map_server's occupancy topic to plan on (grown by `robot_radius`, and weighed by
    /// nav2's default inflation when `cost_weight` is above 0).
    #[arg(long, default_value = "/map")]
    map_topic: String,
    /// A costmap topic to plan on as it is instead (nav2's global costmap, with its
    /// `_updates` topic patching it in place).
    #[arg(long, conflicts_with = "map_topic")]
    costmap_topic: Option<String>,
    /// The robot's frame: goals without `use_start` start where TF puts it in the map.
    #[arg(long, default_value = "base_link")]
    robot_frame: String,
    /// The node's name (nav2's planner server's by default).
    #[arg(long, default_value = "planner_server")]
    node_name: String,
    /// The zenoh session's role: a peer as rmw_zenoh's nodes are, a client of a router, or
    /// itself the router. Multicast scouting is always off.
    #[arg(long, value_enum, default_value_t = ZenohMode::Peer)]
    zenoh_mode: ZenohMode,
    /// Where the session listens for others (`tcp/HOST:PORT`; repeat for more).
    #[arg(long = "zenoh-listen", value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// Where it connects (repeat for more); rmw_zenoh's router on this host, tcp/127.0.0.1:7447,
    /// unless given or the node is the router.
    #[arg(long = "zenoh-connect", value_name = "ENDPOINT")]
    connect: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ZenohMode {
    Peer,
    Client,
    Router,
}

pub fn run(args: RosArgs) -> anyhow::Result<Exit> {
    // Ctrl-C and SIGTERM end the node between turns, and its group with it.
    let _ = coordinator::group::interrupted();
    let (params, warnings) = match &args.params {
        Some(path) => read_params(path)?,
        None => (NodeParams::default(), Vec::new()),
    };
    for warning in &warnings {
        eprintln!("twinstar: warning: {warning}");
    }
    let search = search_args(&params);
    let settings = search.settings(Queries::Many)?;
    let make = Box::new(move |map: &server::ServedMap| {
        let planning = &map.planning;
        let weighted = planning.costs.as_ref().zip(planning.weight);
        (search.planner_on_costs(planning.grid.clone(), Queries::Many, weighted))
            .map(|planner| -> Box<dyn planner::Planner> { planner })
            .map_err(|e| PlanError::Failed(e.into()))
    });
    let (mode, connect) = match args.zenoh_mode {
        ZenohMode::Peer => ("peer", args.connect),
        ZenohMode::Client => ("client", args.connect),
        ZenohMode::Router => ("router", args.connect),
    };
    let defaults = Endpoints::default();
    let endpoints = Endpoints {
        mode: mode.into(),
        connect: match (connect.is_empty(), args.zenoh_mode) {
            (true, ZenohMode::Router) => Vec::new(),
            (true, _) => defaults.connect,
            (false, _) => connect,
        },
        listen: args.listen,
    };
    let setup = NodeSetup {
        name: args.node_name,
        endpoints,
        map: match args.costmap_topic {
            Some(topic) => MapSource::Costmap(topic),
            None => MapSource::Occupancy(args.map_topic),
        },
        robot_frame: args.robot_frame,
    };
    let mut node = RosNode::open(&setup, params, settings, make).context("twinstar ros")?;
    tracing::info!(name = setup.name, "the node is up");
    eprintln!("twinstar: ros node `{}` is up", setup.name);
    let ran = node.run(&coordinator::group::interrupted);
    tracing::info!(?ran, "the node stopped");
    Ok(Exit::Interrupted)
}

/// The search the params ask for: `pairs` 0 plans in the node's process, more in a group.
fn search_args(params: &NodeParams) -> SearchArgs {
    SearchArgs {
        heuristic: Heuristic::Octile,
        engine: Some(params.engine.unwrap_or(Engine::JpsPlus)),
        connectivity: ConnectivityArg::Eight,
        corner_cutting: false,
        mode: match params.pairs {
            0 => Mode::Inproc,
            _ => Mode::Group,
        },
        meet: MeetArg::Optimal,
        pairs: (params.pairs > 0).then_some(params.pairs),
        batch: DEFAULT_BATCH,
        no_prune: false,
        max_planning_time: Some(params.max_planning_time),
        inline: params.inline.unwrap_or(DEFAULT_INLINE),
        jump_pairs: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plugin's `pairs` and `inline` reach the group's options; without `inline`,
    /// twinstar's budget.
    #[test]
    fn pairs_and_inline_reach_the_search() {
        let alone = search_args(&NodeParams::default());
        assert_eq!((alone.mode, alone.pairs), (Mode::Inproc, None));
        let group = NodeParams {
            pairs: 2,
            ..NodeParams::default()
        };
        let args = search_args(&group);
        assert_eq!((args.mode, args.pairs), (Mode::Group, Some(2)));
        assert_eq!(args.inline, DEFAULT_INLINE);
        let every_goal_to_a_pair = NodeParams {
            inline: Some(0),
            ..group
        };
        assert_eq!(search_args(&every_goal_to_a_pair).inline, 0);
    }
}
