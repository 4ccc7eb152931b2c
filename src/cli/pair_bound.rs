//! `twinstar pair-bound`: what a pair could give at best on a scenario file (jump point
//! searches racing and meeting between jump points, and A* searches meeting in the middle),
//! against the jump point search in this process ([`bench::pair_bound`]).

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
        print_sides("  in process", bound.in_process, &bound, true);
        print_sides("  race pair, larger side", bound.race, &bound, true);
        print_sides("  meet pair, larger side", bound.meet, &bound, true);
        // A*'s expansions are cells, not jump points: only its time compares.
        print_sides("  A* pair, larger side", bound.astar, &bound, false);
    }
    Ok(Exit::Success)
}

fn print_sides(what: &str, sides: Sides, bound: &Bound, jump_points: bool) {
    let alone = bound.in_process;
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
    let of_alone = match jump_points {
        true => format!(
            "{:.2} of in process",
            ratio(sides.expansions as f64, alone.expansions as f64)
        ),
        false => "cells".to_string(),
    };
    println!(
        "{what:<26} expansions {:>10} ({of_alone}), busy {:>9.1} ms (in process {:.2}x as long)",
        sides.expansions,
        sides.busy.as_secs_f64() * 1e3,
        ratio(alone.busy.as_secs_f64(), sides.busy.as_secs_f64()),
    );
}
