//! The processes a coordinator starts, and their command lines: defined once here, used by
//! the coordinator to build them and by the binary's parser to read them.

use crate::group::GroupId;
use crate::messages::Side;

/// Subcommand of the forward search worker.
pub const PLANNER_FWD: &str = "planner-fwd";
/// Subcommand of the backward search worker.
pub const PLANNER_BWD: &str = "planner-bwd";
/// Subcommand of the tracker.
pub const TRACKER: &str = "tracker";

/// Flags of every child's command line (without the leading `--`).
pub mod flags {
    /// The process group ([`super::GroupId`]).
    pub const GROUP: &str = "group";
    /// The pair of a search worker.
    pub const PAIR: &str = "pair";
    /// The coordinator's pid: the child leaves when its parent is no longer this process.
    pub const PARENT: &str = "parent";
}

/// One child of a group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A search worker: one side of one pair.
    Search {
        side: Side,
        pair: usize,
    },
    Tracker,
}

impl Role {
    /// The subcommand that runs this role.
    pub fn subcommand(self) -> &'static str {
        match self {
            Role::Search {
                side: Side::Forward,
                ..
            } => PLANNER_FWD,
            Role::Search {
                side: Side::Backward,
                ..
            } => PLANNER_BWD,
            Role::Tracker => TRACKER,
        }
    }

    /// The arguments after the executable: `<role> --group G [--pair K] --parent PID`.
    pub fn args(self, group: &GroupId, parent: u32) -> Vec<String> {
        let mut args = vec![
            self.subcommand().to_string(),
            format!("--{}", flags::GROUP),
            group.to_string(),
        ];
        if let Role::Search { pair, .. } = self {
            args.extend([format!("--{}", flags::PAIR), pair.to_string()]);
        }
        args.extend([format!("--{}", flags::PARENT), parent.to_string()]);
        args
    }
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Role::Search { pair, .. } => write!(f, "{} --pair {pair}", self.subcommand()),
            Role::Tracker => f.write_str(TRACKER),
        }
    }
}
