//! Simulation: the integrator (separate from the dynamics) and the run loops.

pub mod closed_loop;
pub mod error;
pub mod integrator;
pub mod open_loop;
pub mod run;
pub mod setup;
pub mod step;

pub use error::{SimError, SimErrorKind};
pub use integrator::rk4_step;
pub use step::{DivergenceBounds, step_body};
