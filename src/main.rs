//! `hauv`: thin command-line front end; all work happens in the library.

use clap::{Parser, Subcommand};
use hauv::cli;

/// The version line's text: the package version, and the CPU level of a build for x86-64-v3
/// (`scripts/cpu-build.sh`; its results are the default build's, bit for bit).
#[cfg(not(target_feature = "avx2"))]
const VERSION: &str = env!("CARGO_PKG_VERSION");
#[cfg(target_feature = "avx2")]
const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (built for x86-64-v3 CPUs)");

/// Cooperative underwater transportation by several HAUVs rigidly carrying one payload:
/// Fossen 6-DOF simulation, thrust allocation, minimum-snap guidance, centralized control.
#[derive(Debug, Parser)]
#[command(
    name = "hauv",
    version = VERSION,
    about,
    args_conflicts_with_subcommands = true,
    after_help = "Without a command, `hauv [SCENARIO] [OPTIONS]` is `hauv run [SCENARIO] [OPTIONS]`: plain `hauv` runs the built-in default scenario (the paper's mission).\n\nExit status: 0 success; 1 error (one `error:` line says where); 2 usage error; 3 a requirement failed under --strict; 130/143 interrupted by SIGINT/SIGTERM (nothing left behind).\n\nExamples:\n  hauv run                                   # paper mission -> results/paper-trajectory-<n>/\n  hauv validate scenarios/improved-trajectory.toml\n  hauv body --json\n  hauv allocation --json\n  hauv robustness --random 16\n  hauv campaign campaigns/paper-robustness.toml --out results/robust\n\nRun `hauv <command> --help` for each command's options and examples."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// `hauv run`'s arguments when no command is given.
    #[command(flatten)]
    run: cli::run::RunArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Simulate a scenario and write timeseries.csv and summary.json.
    Run(cli::run::RunArgs),
    /// Print the combined body (mass, CG, CB, M_RB, M_A, D_L, D_Q) a run would use.
    Body(cli::body::BodyArgs),
    /// Print the thruster allocation matrix T_a, its rank, T_a^+ and the attainable wrench.
    Allocation(cli::allocation::AllocationArgs),
    /// Minimum-snap trajectory through waypoints from a JSON file, sampled to CSV.
    Trajectory(cli::trajectory::TrajectoryArgs),
    /// Re-run a closed-loop scenario on perturbed plants (hydrodynamics +-20%, payload mass +-10%).
    Robustness(cli::robustness::RobustnessArgs),
    /// Monte Carlo and sweep campaigns: run (or one shard), merge shards, rerun one run, report.
    Campaign(cli::campaign::CampaignArgs),
    /// Fleet design: the smallest number of HAUVs (and their arrangement) for a payload and mission.
    Design(cli::design::DesignArgs),
    /// Check a scenario file (keys, body, thrusters, allocation, mission feasibility) without running it.
    Validate(cli::validate::ValidateArgs),
}

fn main() {
    // a build for a CPU level above the baseline refuses a CPU without its features (one line, exit 1)
    cli::cpu_level::check();
    let cli =
        match Cli::try_parse() {
            Ok(c) => c,
            Err(e) => {
                // help and version go to stdout (exit 0, or 1 if it cannot be written); usage errors to
                // stderr (exit 2)
                let printed = e.print();
                let code =
                    match e.kind() {
                        clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => {
                            if printed.is_ok() { cli::exit::OK } else { cli::exit::ERROR }
                        }
                        _ => cli::exit::USAGE,
                    };
                std::process::exit(code);
            }
        };
    let result = match cli.command {
        Some(Command::Run(a)) => cli::run::execute(&a),
        Some(Command::Body(a)) => cli::body::execute(&a).map(|_| true),
        Some(Command::Allocation(a)) => cli::allocation::execute(&a).map(|_| true),
        Some(Command::Trajectory(a)) => cli::trajectory::execute(&a).map(|_| true),
        Some(Command::Robustness(a)) => cli::robustness::execute(&a),
        Some(Command::Campaign(a)) => cli::campaign::execute(&a),
        Some(Command::Design(a)) => cli::design::execute(&a),
        Some(Command::Validate(a)) => cli::validate::execute(&a).map(|_| true),
        None => cli::run::execute(&cli.run),
    };
    // output that could not be written (other than to a closed pipe) is an error too
    let result = result.and_then(|ok| match cli::stdout_error() {
        Some(e) => Err(hauv::base::error::Error::Output { what: "stdout".into(), reason: e }),
        None => Ok(ok),
    });
    match result {
        Ok(true) => {}
        Ok(false) => std::process::exit(cli::exit::REQUIREMENT_FAILED),
        Err(e) => {
            // one line, whatever a message from below contains
            hauv::errln!("error: {}", e.to_string().split_whitespace().collect::<Vec<_>>().join(" "));
            std::process::exit(cli::exit::ERROR);
        }
    }
}
