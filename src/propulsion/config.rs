//! Serde configuration of the propulsion layer for scenario files: the `[allocation]` table and
//! constant open-loop thruster commands.
//!
//! ```toml
//! [allocation]
//! method = "constrained"            # "pseudo_inverse" (default) | "constrained"
//! weights = { "V1.lat" = 2.0 }      # per-thruster weights W_i (> 0, default 1); or a list in column order
//! dof_weights = [1, 1, 1, 1, 1, 1]  # Q diagonal for X Y Z K M N (>= 0, default ones)
//! regularization = 1e-6             # scale of ||f||_W^2 in the constrained method (> 0, default 1e-6)
//! controlled_dofs = ["X", "Y", "Z", "K", "M", "N"]  # DOFs that must stay producible (default all six)
//! [[allocation.failures]]
//! thruster = "V1.lat"               # a column name `<vehicle>.<thruster>`
//! time = 12.0                       # s from the start (>= 0, default 0)
//!
//! [control.thrusters]               # open-loop constant commands
//! kind = "force"                    # "force" (N) | "shaft_speed" (rev/s) | "voltage" (V)
//! values = { "V2.axial_port" = 50.0, "V2.axial_stbd" = 50.0 }   # or a list in column order
//! ```

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::math::{Vector3, Vector6};
use crate::propulsion::Propulsion;
use crate::propulsion::error::{Dof, PropulsionError};

/// Allocation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AllocationMethod {
    /// The paper's method: `f = clip(T_a^+ tau_d)` with the (weighted) Moore-Penrose inverse.
    #[default]
    PseudoInverse,
    /// `min ||T_a f - tau_d||_Q^2 + r ||f||_W^2` subject to `f_min <= f <= f_max` (box QP).
    Constrained,
}

/// Per-thruster values: a table `name -> value` (missing names take the default) or a list in
/// column order (exactly one value per thruster).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum ThrusterValues {
    /// One value per thruster, in column order of `T_a`.
    List(Vec<f64>),
    /// `"<vehicle>.<thruster>" = value`.
    Table(BTreeMap<String, f64>),
}

impl ThrusterValues {
    /// Resolve to one value per column of `names`. `key` names this table (for errors);
    /// `default` fills names missing from a table.
    pub fn resolve(&self, names: &[String], key: &str, default: f64) -> Result<Vec<f64>, PropulsionError> {
        let out = match self {
            ThrusterValues::List(v) => {
                if v.len() != names.len() {
                    return Err(PropulsionError::InvalidConfig {
                        key: key.to_string(),
                        reason: format!(
                            "has {} values but there are {} thrusters ({})",
                            v.len(),
                            names.len(),
                            names.join(", ")
                        ),
                    });
                }
                v.clone()
            }
            ThrusterValues::Table(t) => {
                let mut out = vec![default; names.len()];
                for (name, v) in t {
                    let i = names.iter().position(|n| n == name).ok_or_else(|| PropulsionError::UnknownThruster {
                        key: format!("{key}.\"{name}\""),
                        name: name.clone(),
                        known: names.to_vec(),
                    })?;
                    out[i] = *v;
                }
                out
            }
        };
        for (i, v) in out.iter().enumerate() {
            if !v.is_finite() {
                return Err(PropulsionError::InvalidConfig {
                    key: key.to_string(),
                    reason: format!("value for `{}` must be a finite number, got {v}", names[i]),
                });
            }
        }
        Ok(out)
    }
}

/// One thruster failure: from `time` on, the thruster gives no thrust.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FailureConfig {
    /// Column name `<vehicle>.<thruster>`.
    pub thruster: String,
    /// Time of the failure, s (>= 0; default 0: failed from the start).
    #[serde(default)]
    pub time: f64,
}

/// The `[allocation]` table of a scenario.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AllocationConfig {
    /// Method (default `pseudo_inverse`).
    #[serde(default)]
    pub method: AllocationMethod,
    /// Thruster weights `W_i` (> 0, default 1): larger means "use this thruster less".
    #[serde(default)]
    pub weights: Option<ThrusterValues>,
    /// `Q` diagonal: weights of the wrench error in X, Y, Z, K, M, N (>= 0, default ones; units
    /// 1/N^2 and 1/(N m)^2).
    #[serde(default = "ones6")]
    pub dof_weights: [f64; 6],
    /// Scale `r` of the thrust penalty `r ||f||_W^2` (constrained method), 1/N^2 (> 0, default 1e-6).
    #[serde(default = "default_regularization")]
    pub regularization: f64,
    /// DOFs that must stay producible; if a failure leaves one of them outside the range of
    /// `T_a`, allocation reports which. Default: all six.
    #[serde(default = "all_dofs")]
    pub controlled_dofs: Vec<Dof>,
    /// Thruster failures.
    #[serde(default)]
    pub failures: Vec<FailureConfig>,
}

fn ones6() -> [f64; 6] {
    [1.0; 6]
}

/// Default of [`AllocationConfig::regularization`].
pub const DEFAULT_REGULARIZATION: f64 = 1e-6;

fn default_regularization() -> f64 {
    DEFAULT_REGULARIZATION
}

fn all_dofs() -> Vec<Dof> {
    Dof::ALL.to_vec()
}

impl Default for AllocationConfig {
    fn default() -> Self {
        Self {
            method: AllocationMethod::PseudoInverse,
            weights: None,
            dof_weights: ones6(),
            regularization: DEFAULT_REGULARIZATION,
            controlled_dofs: all_dofs(),
            failures: Vec::new(),
        }
    }
}

impl AllocationConfig {
    /// The default configuration with another method.
    pub fn with_method(method: AllocationMethod) -> Self {
        Self { method, ..Self::default() }
    }
}

/// Kind of an open-loop thruster command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandKind {
    /// Thrust, N (clipped to the bollard limits `[f_min, f_max]`).
    Force,
    /// Shaft speed `n`, rev/s (clipped to `+-n_max`; thrust from eq. 1.7 at the current `J_a`).
    ShaftSpeed,
    /// Motor voltage, V (clipped to `+-V_max`; `n = n_max V / V_max`, thrust from eq. 1.7).
    Voltage,
}

/// Constant per-thruster commands of one kind (open-loop runs).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterCommandConfig {
    /// What the values are.
    pub kind: CommandKind,
    /// One value per thruster (table by name, missing = 0; or a list in column order).
    pub values: ThrusterValues,
}

/// Resolved constant thruster commands (one value per column of `T_a`).
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterCommand {
    /// What the values are.
    pub kind: CommandKind,
    /// N, rev/s or V by `kind`, column order.
    pub values: Vec<f64>,
}

impl ThrusterCommandConfig {
    /// Check the names and values against `prop` (a voltage command needs `max_voltage` on every
    /// thruster it drives).
    pub fn resolve(&self, prop: &Propulsion) -> Result<ThrusterCommand, PropulsionError> {
        let names = prop.names();
        let values = self.values.resolve(&names, "values", 0.0)?;
        if self.kind == CommandKind::Voltage {
            for (i, th) in prop.thrusters().iter().enumerate() {
                if values[i] != 0.0 && th.model.max_voltage.is_none() {
                    return Err(PropulsionError::InvalidConfig {
                        key: "kind".into(),
                        reason: format!(
                            "voltage commands need `max_voltage` in the thruster table of `{}` (parameter file)",
                            th.name
                        ),
                    });
                }
            }
        }
        Ok(ThrusterCommand { kind: self.kind, values })
    }
}

impl ThrusterCommand {
    /// Actual thrusts (N, written to `f_out`, saturated) and the generalized force
    /// `tau = T_a f` (N, N m, body axes about `O`) at body velocity `nu` and current
    /// `current_body` (m/s, body axes). Quasi-static: no motor lag. Allocation-free.
    pub fn apply(&self, prop: &Propulsion, nu: &Vector6, current_body: &Vector3, f_out: &mut [f64]) -> Vector6 {
        for (i, th) in prop.thrusters().iter().enumerate() {
            let v = self.values[i];
            f_out[i] = match self.kind {
                CommandKind::Force => v.clamp(prop.f_min()[i], prop.f_max()[i]),
                CommandKind::ShaftSpeed => {
                    let n = v.clamp(-th.model.max_shaft_speed, th.model.max_shaft_speed);
                    th.model.thrust(n, th.advance_speed(nu, current_body))
                }
                CommandKind::Voltage => {
                    th.model.thrust_for_voltage(v, th.advance_speed(nu, current_body)).unwrap_or(0.0)
                }
            };
        }
        prop.wrench(f_out)
    }
}
