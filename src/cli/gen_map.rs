//! `twinstar gen-map`.

use crate::exit::Exit;
use anyhow::Context;
use clap::Args;
use maps::movingai::write_map;
use search::random::random_grid;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct GenMapArgs {
    /// Cells a side (the paper uses 30, 50, 150, 300 and 1000).
    #[arg(long)]
    size: u32,
    /// Probability that a cell is blocked, 0 to 1.
    #[arg(long, value_parser = parse_density)]
    density: f64,
    /// Seed of the portable random generator: the same seed gives the same map everywhere.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output `.map` file.
    #[arg(long)]
    out: PathBuf,
}

fn parse_density(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(p) if (0.0..=1.0).contains(&p) => Ok(p),
        _ => Err(format!("`{text}` is not a probability between 0 and 1")),
    }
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
