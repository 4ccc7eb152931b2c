//! `twinstar gen-map`.

use crate::exit::Exit;
use anyhow::Context;
use clap::Args;
use maps::movingai::write_map;
use search::random::random_grid;
use search::range::DENSITY;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct GenMapArgs {
    /// Cells a side (the paper uses 30, 50, 150, 300 and 1000).
    #[arg(long)]
    size: u32,
    #[arg(long, help = DENSITY.help("Probability that a cell is blocked"),
          value_parser = |s: &str| DENSITY.parse(s))]
    density: f64,
    /// Seed of the portable random generator: the same seed gives the same map everywhere.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output `.map` file.
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: GenMapArgs) -> anyhow::Result<Exit> {
    let grid = random_grid(args.size, args.size, args.density, args.seed)
        .with_context(|| format!("--size {}", args.size))?;
    write_map(&grid, &args.out)?;
    let cells = grid.width() as usize * grid.height() as usize;
    println!(
        "wrote {} ({size}x{size}, {blocked} of {cells} cells blocked)",
        args.out.display(),
        size = args.size,
        blocked = cells - grid.free_cells(),
    );
    Ok(Exit::Success)
}
