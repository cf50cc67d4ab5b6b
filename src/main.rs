//! `hauv` command-line front end.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Simulator and controller for cooperative underwater transportation by hovering AUVs.
#[derive(Parser)]
#[command(name = "hauv", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Minimum-snap trajectory through waypoints from a JSON file, sampled to CSV.
    Trajectory(hauv::cli::trajectory::TrajectoryArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Trajectory(args) => hauv::cli::trajectory::execute(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
