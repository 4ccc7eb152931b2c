//! `twinstar`: the one executable of the planner. Every process role is a subcommand of it.

mod cli;
mod exit;

use clap::{CommandFactory, FromArgMatches};
use std::process::ExitCode;

fn main() -> ExitCode {
    restore_sigpipe();
    init_logging();
    let matches = cli::Cli::command().get_matches();
    let cli = cli::Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    cli::remember_given(&matches);
    match cli::run(cli) {
        Ok(code) => code.into(),
        Err(error) => {
            eprintln!("twinstar: error: {error:#}");
            exit::classify(&error).into()
        }
    }
}

/// Output piped into a program that stops reading (`twinstar plan | head`) ends this process
/// quietly, as it ends any Unix tool: Rust ignores SIGPIPE, and printing to a closed pipe
/// would then panic. A coordinator that ends so is left by its children (they watch it),
/// which take the group's files with them.
fn restore_sigpipe() {
    // SAFETY: signal(2) with a standard signal and the default disposition, before any
    // thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Logs go to stderr, filtered by `TWINSTAR_LOG` (for example `debug`; default `warn`).
/// iceoryx2's own log shows errors only unless `IOX2_LOG_LEVEL` says otherwise: its
/// warnings (for example that no iceoryx2 config file exists, which twinstar does not use)
/// mean nothing to a user, and twinstar's errors carry iceoryx2's message anyway.
fn init_logging() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
    let filter = tracing_subscriber::EnvFilter::try_from_env("TWINSTAR_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
}
