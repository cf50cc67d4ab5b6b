//! Simulation: the integrator (separate from the dynamics), one fixed-step engine, and the
//! drivers that decide each step's input (constant force, thruster commands, the closed loop).
//!
//! Layer: imports `base`, `model`, `guidance`, `control`, `propulsion`, `fleet`, `record`;
//! never `analysis`, `scenario`, `app`, `output` or `cli`.

pub mod closed_loop;
pub mod command_links;
pub mod engine;
pub mod integrator;
pub mod navigation_loop;
pub mod navigation_report;
pub mod open_loop;
pub mod plant;
pub mod step;

pub use crate::base::error::{SimError, SimErrorKind};
pub use closed_loop::{ClosedLoopDriver, ClosedLoopSetup, Reference};
pub use command_links::CommandLinks;
pub use engine::{Actuation, Clock, Driver, simulate};
pub use integrator::rk4_step;
pub use navigation_loop::{Navigator, NavigatorSetup};
pub use navigation_report::{ChannelPayload, ChannelReport, NavigationReport};
pub use open_loop::{ConstantTau, ThrusterCommands};
pub use plant::Plant;
pub use step::{DivergenceBounds, step_body};
