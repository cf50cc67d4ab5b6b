//! Thruster entries of a vehicle model in a parameter file.
//!
//! ```toml
//! [[vehicle_models.minerva.thrusters]]
//! name = "lat"
//! position = [0.166, 0.0, -0.15]      # m, from the vehicle origin, vehicle axes
//! direction = [0.0, 1.0, 0.0]         # direction of positive thrust (normalised on load)
//! diameter = 0.19                     # propeller diameter D, m
//! kt_forward = [0.5, -0.66, -0.25, 0.24]   # K_T(J_a) for n > 0, polynomial, highest power first
//! kt_reverse = [0.025, -0.28, 0.17, 0.15]  # K_T(J_a) for n < 0
//! thrust_loss_forward = 1.04          # thrust-loss factor for n > 0, -
//! thrust_loss_reverse = 1.04          # thrust-loss factor for n < 0, -
//! max_shaft_speed = 20.0              # n_max, rev/s
//! motor_time_constant = 0.2           # first-order motor lag, s (0: none)
//! # optional (defaults in brackets):
//! wake_fraction = 0.0                 # w: V_a = (1 - w) d . v_rel, - [0]
//! max_voltage = 48.0                  # V_max of the quasi-static motor n_ss = n_max sat(V / V_max), V [none]
//! kt_forward_table = [[0.0, 0.24], [0.5, 0.0]]  # [J_a, K_T] pairs; replaces kt_forward when given [none]
//! kt_reverse_table = [[-0.5, 0.0], [0.0, 0.15]] # replaces kt_reverse when given [none]
//! ```

use serde::Deserialize;

use crate::scenario::param::Param;

/// One thruster of a vehicle model, as written in the parameter file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterConfig {
    /// Name, unique within the vehicle model (columns are named `<vehicle>.<name>`).
    pub name: String,
    /// Position from the vehicle origin, vehicle axes, m.
    pub position: Param<[f64; 3]>,
    /// Direction of positive thrust, vehicle axes (any non-zero length; normalised on load).
    pub direction: Param<[f64; 3]>,
    /// Propeller diameter `D`, m (> 0).
    pub diameter: Param<f64>,
    /// Open-water thrust coefficient `K_T(J_a)` for `n > 0`: polynomial coefficients, highest power first.
    pub kt_forward: Param<Vec<f64>>,
    /// `K_T(J_a)` for `n < 0`, highest power first.
    pub kt_reverse: Param<Vec<f64>>,
    /// Thrust-loss factor for `n > 0` (installation losses), -.
    #[serde(default = "one")]
    pub thrust_loss_forward: Param<f64>,
    /// Thrust-loss factor for `n < 0`, -.
    #[serde(default = "one")]
    pub thrust_loss_reverse: Param<f64>,
    /// Shaft-speed limit `n_max`, rev/s (> 0).
    pub max_shaft_speed: Param<f64>,
    /// First-order motor time constant, s (0 = no lag).
    #[serde(default = "zero")]
    pub motor_time_constant: Param<f64>,
    /// Wake fraction `w` (0 <= w < 1): `V_a = (1 - w) d . v_rel`, -. Default 0.
    #[serde(default = "zero")]
    pub wake_fraction: Param<f64>,
    /// Motor voltage giving `n_max` in the quasi-static voltage model, V (> 0). Default: none
    /// (voltage commands are refused for this thruster).
    #[serde(default)]
    pub max_voltage: Option<Param<f64>>,
    /// Tabulated `K_T(J_a)` for `n > 0` as `[J_a, K_T]` pairs (J strictly increasing; linear
    /// interpolation, clamped at the ends). Replaces `kt_forward` when given.
    #[serde(default)]
    pub kt_forward_table: Option<Param<Vec<[f64; 2]>>>,
    /// Tabulated `K_T(J_a)` for `n < 0`; replaces `kt_reverse` when given.
    #[serde(default)]
    pub kt_reverse_table: Option<Param<Vec<[f64; 2]>>>,
}

fn one() -> Param<f64> {
    Param::bare(1.0)
}

fn zero() -> Param<f64> {
    Param::bare(0.0)
}
