//! Command line: argument types and one module per subcommand.

mod bench;
mod gen_map;
mod plan;

use crate::exit::Exit;
use clap::{Args, Parser, Subcommand, ValueEnum};
use shared::{Cell, Connectivity, Heuristic, MoveRules};

#[derive(Debug, Parser)]
#[command(
    name = "twinstar",
    version,
    about = "Grid path planner for mobile robots"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plan one path (on the embedded warehouse map unless --map is given).
    Plan(plan::PlanArgs),
    /// Run a Moving AI scenario file and check every cost against the published optimum.
    Bench(bench::BenchArgs),
    /// Write a random obstacle map in Moving AI format.
    GenMap(gen_map::GenMapArgs),
}

pub fn run(cli: Cli) -> anyhow::Result<Exit> {
    match cli.command {
        Command::Plan(args) => plan::run(args),
        Command::Bench(args) => bench::run(args),
        Command::GenMap(args) => gen_map::run(args),
    }
}

/// Search options shared by `plan` and `bench`.
#[derive(Debug, Clone, Args)]
struct SearchArgs {
    /// Distance estimate guiding the search.
    #[arg(long, value_enum, default_value_t = HeuristicArg::Octile)]
    heuristic: HeuristicArg,
    /// 8-connected moves (diagonals cost sqrt 2) or 4-connected.
    #[arg(long, value_enum, default_value_t = ConnectivityArg::Eight)]
    connectivity: ConnectivityArg,
    /// Let a diagonal move pass one blocked orthogonal neighbour (never two).
    #[arg(long)]
    corner_cutting: bool,
    /// How the query is answered.
    #[arg(long, value_enum, default_value_t = Mode::Inproc)]
    mode: Mode,
}

impl SearchArgs {
    fn rules(&self) -> MoveRules {
        MoveRules {
            connectivity: match self.connectivity {
                ConnectivityArg::Four => Connectivity::Four,
                ConnectivityArg::Eight => Connectivity::Eight,
            },
            corner_cutting: self.corner_cutting,
        }
    }

    fn heuristic(&self) -> Heuristic {
        match self.heuristic {
            HeuristicArg::Octile => Heuristic::Octile,
            HeuristicArg::Euclidean => Heuristic::Euclidean,
            HeuristicArg::Chebyshev => Heuristic::Chebyshev,
            HeuristicArg::Manhattan => Heuristic::Manhattan,
            HeuristicArg::Zero => Heuristic::Zero,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum HeuristicArg {
    Octile,
    Euclidean,
    Chebyshev,
    Manhattan,
    Zero,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ConnectivityArg {
    #[value(name = "4")]
    Four,
    #[value(name = "8")]
    Eight,
}

/// Where the search runs.
#[derive(Debug, Clone, Copy, ValueEnum)]
enum Mode {
    /// Single-process A* in this process.
    Inproc,
}

/// Parses `X,Y` into a cell.
fn parse_cell(text: &str) -> Result<Cell, String> {
    let (x, y) = text
        .split_once(',')
        .ok_or_else(|| format!("`{text}` is not X,Y"))?;
    let coordinate = |v: &str| {
        v.trim().parse::<u32>().map_err(|_| {
            format!(
                "`{}` is not a cell coordinate (a whole number >= 0)",
                v.trim()
            )
        })
    };
    Ok(Cell::new(coordinate(x)?, coordinate(y)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_parse_from_x_comma_y() {
        assert_eq!(parse_cell("3,4"), Ok(Cell::new(3, 4)));
        assert_eq!(parse_cell(" 3, 4"), Ok(Cell::new(3, 4)));
        assert!(parse_cell("3").is_err());
        assert!(parse_cell("-1,2").is_err());
        assert!(parse_cell("a,2").is_err());
    }

    #[test]
    fn command_line_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
