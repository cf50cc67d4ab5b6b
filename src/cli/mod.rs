//! The command-line front end: one module per subcommand, each with an `Args` struct and an
//! `execute` function. `main.rs` only parses and dispatches.

pub mod allocation;
pub mod body;
pub mod output_args;
pub mod progress;
pub mod robustness;
pub mod run;
pub mod trajectory;
pub mod validate;
