//! Control: PID regulators and the centralized controller of the combined body.

pub mod controller;
pub mod pid;

pub use controller::{ControlOutput, Controller, DerivativeSource, Desired, Feedforward, GainsConfig};
pub use pid::{Pid, PidGains};
