//! `twinstar`: the one executable of the planner. Every process role is a subcommand of it.

mod cli;
mod exit;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match cli::run(cli) {
        Ok(code) => code.into(),
        Err(error) => {
            eprintln!("twinstar: error: {error:#}");
            exit::classify(&error).into()
        }
    }
}
