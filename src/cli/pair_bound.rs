//! `twinstar pair-bound`: what a pair of jump point searches could give at best on a
//! scenario file, racing and meeting between jump points, against the search in this
//! process ([`bench::pair_bound`]).

use crate::exit::Exit;
use bench::pair_bound::{Bound, Sides, pair_bound};
use clap::Args;
use maps::movingai::{read_map, read_scenarios};
use search::Engine;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct PairBoundArgs {
    /// Moving AI `.scen` file; its map is found beside it by base name.
    #[arg(long)]
    scen: PathBuf,
    /// Run only N scenarios, spread evenly over the file (every k-th row).
    #[arg(long, value_name = "N")]
    limit: Option<usize>,
    /// `jps` or `jps+`.
    #[arg(long, value_parser = ["jps", "jps+"], default_value = "jps+")]
    engine: String,
    /// Expansions between two batches of closed nodes.
    #[arg(long, value_name = "N", default_value_t = coordinator::group::DEFAULT_BATCH,
          value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    batch: u32,
}

pub fn run(args: PairBoundArgs) -> anyhow::Result<Exit> {
    let file = read_scenarios(&args.scen)?;
    let Some(map_path) = file.map_path() else {
        anyhow::bail!("{} has no scenarios", args.scen.display());
    };
    let grid = read_map(&map_path)?;
    let engine = match args.engine.as_str() {
        "jps" => Engine::Jps,
        _ => Engine::JpsPlus,
    };
    let scenarios = bench::select(&file, args.limit);
    let [all, long] = pair_bound(&grid, &file, &scenarios, engine, args.batch)?;
    println!(
        "{}: {} scenarios ({} the longest quarter), {}, batches of {}; both sides in one \
         thread in lockstep, every message delivered at once: no wake-up or messaging cost",
        args.scen.display(),
        all.queries,
        long.queries,
        args.engine,
        args.batch
    );
    for (what, bound) in [("all", all), ("longest quarter", long)] {
        println!("{what}:");
        print_sides("  in process", bound.in_process, &bound);
        print_sides("  race pair, larger side", bound.race, &bound);
        print_sides("  meet pair, larger side", bound.meet, &bound);
    }
    Ok(Exit::Success)
}

fn print_sides(what: &str, sides: Sides, bound: &Bound) {
    let alone = bound.in_process;
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
    println!(
        "{what:<26} expansions {:>10} ({:.2} of in process), busy {:>9.1} ms (in process {:.2}x as long)",
        sides.expansions,
        ratio(sides.expansions as f64, alone.expansions as f64),
        sides.busy.as_secs_f64() * 1e3,
        ratio(alone.busy.as_secs_f64(), sides.busy.as_secs_f64()),
    );
}
