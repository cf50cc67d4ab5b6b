//! The command-line front end: one module per subcommand, each with an `Args` struct and an
//! `execute` function. `main.rs` only parses and dispatches.

/// `println!` to stdout that ignores write errors: a reader that goes away (`hauv body | head`)
/// is not an error of ours, and `println!` would panic on the broken pipe.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

/// `print!` counterpart of [`outln!`].
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout().lock(), $($arg)*);
    }};
}

pub mod allocation;
pub mod body;
pub mod output_args;
pub mod progress;
pub mod robustness;
pub mod run;
pub mod trajectory;
pub mod validate;
