//! `twinstar convert`.

use super::{UnknownArg, load_map};
use crate::exit::Exit;
use anyhow::Context;
use clap::Args;
use maps::default_map::default_map;
use maps::map_saver::write_ros_map;
use maps::resample::upsample;
use maps::rosmap::MapFrame;
use search::range::RESOLUTION;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The map to convert (any format `plan --map` reads); the embedded warehouse without it.
    #[arg(long)]
    map: Option<PathBuf>,
    /// What unknown cells of a map_server map or image are.
    #[arg(long, value_enum, default_value_t = UnknownArg::Blocked)]
    unknown: UnknownArg,
    /// Make every cell a block of K x K cells (a coarse map drawn at a robot's scale).
    #[arg(long, value_name = "K", default_value_t = 1,
          value_parser = clap::value_parser!(u32).range(1..=64))]
    upsample: u32,
    /// Metres per cell of the written map.
    #[arg(long, value_name = "M_PER_CELL", default_value_t = 0.05,
          value_parser = |s: &str| RESOLUTION.parse(s))]
    resolution: f64,
    /// The map_server YAML file to write (its PGM image is written beside it).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(args: ConvertArgs) -> anyhow::Result<Exit> {
    let (grid, origin) = match &args.map {
        Some(path) => {
            let map = load_map(path, args.unknown, None)?;
            (map.grid, map.frame.origin)
        }
        None => (default_map(), [0.0; 3]),
    };
    let grid =
        upsample(&grid, args.upsample).with_context(|| format!("--upsample {}", args.upsample))?;
    let frame = MapFrame {
        origin,
        ..MapFrame::at_origin(&grid, args.resolution)
    };
    write_ros_map(&grid, &frame, &args.out)?;
    println!(
        "wrote {} ({} x {} cells at {} m)",
        args.out.display(),
        grid.width(),
        grid.height(),
        args.resolution
    );
    Ok(Exit::Success)
}
