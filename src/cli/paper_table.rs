//! `twinstar paper-table`: the paper's Table 1 experiment ([`bench::paper_table`]),
//! printed as a table and written as CSV.

use crate::exit::Exit;
use anyhow::Context;
use bench::paper_table::{self, DENSITY, Experiment, METHODS, Row};
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct PaperTableArgs {
    /// Grid sizes (cells a side).
    #[arg(long, value_delimiter = ',', default_values_t = [30, 50, 150, 300, 1000])]
    scales: Vec<u32>,
    #[arg(long, default_value_t = 0.2,
          help = DENSITY.help("Probability that a cell is blocked, the same at every scale"),
          value_parser = |s: &str| DENSITY.parse(s))]
    density: f64,
    /// Maps per scale (seeds 1..=N).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..=1000))]
    seeds: u64,
    /// Runs of each query; the median time is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeats: u32,
    /// Engine of the one-direction search and of the optimal group (the paper's rule runs
    /// A*: it is defined on the cells both sides closed).
    #[arg(long, value_parser = super::engine_arg(), default_value = "jps")]
    engine: search::Engine,
    /// Also write one row per map and method as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
}

pub fn run(args: PaperTableArgs) -> anyhow::Result<Exit> {
    let experiment = Experiment {
        scales: args.scales.clone(),
        density: args.density,
        seeds: args.seeds,
        repeats: args.repeats,
        engine: args.engine,
        executable: std::env::current_exe()
            .context("cannot find the twinstar executable to start workers from")?,
    };
    let rows = paper_table::run(&experiment)?;
    print!("{}", table(&args, &rows));
    if let Some(path) = &args.csv {
        std::fs::write(path, csv(&args, &rows))
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(Exit::Success)
}

fn table(args: &PaperTableArgs, rows: &[Row]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Random {}-connected grids at density {}, seeds 1..={}, query (0,0) -> (n-1,n-1); \
         means over the maps with a path, time the median of {} runs",
        8, args.density, args.seeds, args.repeats
    );
    let _ = writeln!(
        out,
        "{:>6} {:>6} | {:<20} {:<6} {:>8} {:>10} {:>10} {:>10} {:>9}",
        "scale", "paths", "method", "engine", "points", "cost", "excess %", "expanded", "time ms"
    );
    for &scale in &args.scales {
        let of = |method: usize| {
            rows.iter()
                .filter(move |r| r.scale == scale && r.method == method && r.found)
        };
        let found = of(0).count();
        for (method, name) in METHODS.iter().enumerate() {
            let n = of(method).count().max(1) as f64;
            let mean = |f: &dyn Fn(&Row) -> f64| of(method).map(f).sum::<f64>() / n;
            let excess = mean(&|r| excess_percent(rows, r));
            let _ = writeln!(
                out,
                "{:>6} {:>6} | {:<20} {:<6} {:>8.1} {:>10.2} {:>10.2} {:>10.0} {:>9.3}",
                if method == 0 {
                    scale.to_string()
                } else {
                    String::new()
                },
                if method == 0 {
                    format!("{found}/{}", args.seeds)
                } else {
                    String::new()
                },
                name,
                of(method).next().map_or("-", |r| r.engine.name()),
                mean(&|r| r.points as f64),
                mean(&|r| r.cost),
                excess,
                mean(&|r| r.expansions as f64),
                mean(&|r| r.time_ms),
            );
        }
    }
    out
}

/// How far `row`'s cost lies over the optimum of the same map (the A* answer), per cent.
fn excess_percent(rows: &[Row], row: &Row) -> f64 {
    let same_map = |o: &&Row| o.scale == row.scale && o.seed == row.seed && o.method == 0;
    let optimum = rows.iter().find(same_map).map_or(row.cost, |o| o.cost);
    let excess = match optimum > 0.0 {
        true => 100.0 * (row.cost / optimum - 1.0),
        false => 0.0,
    };
    // Rounding only: never print -0.00.
    if excess.abs() < 1e-9 { 0.0 } else { excess }
}

fn csv(args: &PaperTableArgs, rows: &[Row]) -> String {
    let mut out =
        String::from("scale,seed,density,method,engine,found,points,cost,expansions,time_ms\n");
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{:.6},{},{:.4}",
            r.scale,
            r.seed,
            args.density,
            METHODS[r.method],
            r.engine,
            r.found,
            r.points,
            r.cost,
            r.expansions,
            r.time_ms
        );
    }
    out
}
