//! `twinstar`: the one executable of the planner. Every process role is a subcommand of it.

mod cli;
mod exit;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    init_logging();
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(code) => code.into(),
        Err(error) => {
            eprintln!("twinstar: error: {error:#}");
            exit::classify(&error).into()
        }
    }
}

/// Logs go to stderr, filtered by `TWINSTAR_LOG` (for example `debug`; default `warn`).
fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_env("TWINSTAR_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
}
