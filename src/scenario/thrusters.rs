//! Thruster entries of a vehicle model in a parameter file.
//!
//! ```toml
//! [[vehicle_models.minerva.thrusters]]
//! name = "lat"
//! position = [0.166, 0.0, -0.15]      # m, from the vehicle origin, vehicle axes
//! direction = [0.0, 1.0, 0.0]         # direction of positive thrust (normalised on load)
//! diameter = 0.19                     # propeller diameter D, m
//! kt_forward = [0.5, -0.66, -0.25, 0.24]   # K_T(J_a) for n > 0, polynomial, highest power first
//! kt_reverse = [-0.025, -0.28, -0.17, 0.15] # K_T(J_a) for n < 0 (J_a > 0 advancing astern)
//! thrust_loss_forward = 1.04          # thrust-loss factor for n > 0, -
//! thrust_loss_reverse = 1.04          # thrust-loss factor for n < 0, -
//! max_shaft_speed = 20.0              # n_max, rev/s
//! motor_time_constant = 0.2           # first-order motor lag, s (0: none)
//! # optional (defaults in brackets):
//! wake_fraction = 0.0                 # w: V_a = (1 - w) d . v_rel, - [0]
//! max_voltage = 48.0                  # V_max of the quasi-static motor n_ss = n_max sat(V / V_max), V [none]
//! kt_forward_table = [[0.0, 0.24], [0.5, 0.0]]  # [J_a, K_T] pairs; replaces kt_forward when given [none]
//! kt_reverse_table = [[0.0, 0.15], [0.5, 0.0]] # replaces kt_reverse when given [none]
//! ```

use serde::Deserialize;

use crate::base::math::Vector3;
use crate::model::part::Pose;
use crate::propulsion::error::PropulsionError;
use crate::propulsion::{KtCurve, ThrustModel, Thruster};

/// Most coefficients of a `K_T(J_a)` polynomial (degree 11): the curve is evaluated for every
/// thruster at every step, and open-water fits use degree 2 to 4.
pub const MAX_KT_COEFFICIENTS: usize = 12;

/// Most `[J_a, K_T]` pairs of a `K_T` table (open-water tests give tens).
pub const MAX_KT_TABLE_POINTS: usize = 1000;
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

/// Largest bollard thrust accepted from one thruster, N (the largest marine thrusters give about
/// 2 MN; a value beyond this is a unit or typing error, or overflows).
pub const MAX_BOLLARD_THRUST: f64 = 1e8;

impl ThrusterConfig {
    /// The thruster of vehicle `vehicle` placed at `pose` (vehicle -> `O`).
    /// `key` is the entry's key in the file (e.g. `vehicle_models.minerva.thrusters[2]`), used
    /// in error messages. Position and direction are carried into `O` by the pose, so a vehicle
    /// turned 180 deg about z flips the x and y components of both.
    pub fn build(&self, vehicle: &str, pose: &Pose, rho: f64, key: &str) -> Result<Thruster, PropulsionError> {
        let cfg = self;
        let name = format!("{vehicle}.{}", cfg.name);
        let bad = |field: &str, reason: String| PropulsionError::InvalidThruster {
            thruster: name.clone(),
            key: format!("{key}.{field}"),
            reason: format!("`{field}` {reason}"),
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(bad(field, format!("must be a positive number, got {v}")))
            }
        };
        let diameter = positive("diameter", cfg.diameter.value)?;
        let max_shaft_speed = positive("max_shaft_speed", cfg.max_shaft_speed.value)?;
        let loss_forward = positive("thrust_loss_forward", cfg.thrust_loss_forward.value)?;
        let loss_reverse = positive("thrust_loss_reverse", cfg.thrust_loss_reverse.value)?;
        if !rho.is_finite() || rho <= 0.0 {
            return Err(bad("diameter", format!("cannot be used with water density {rho}")));
        }
        let tm = cfg.motor_time_constant.value;
        if !tm.is_finite() || tm < 0.0 {
            return Err(bad("motor_time_constant", format!("must be >= 0 s, got {tm}")));
        }
        let wake = cfg.wake_fraction.value;
        if !wake.is_finite() || !(0.0..1.0).contains(&wake) {
            return Err(bad("wake_fraction", format!("must be in [0, 1), got {wake}")));
        }
        let max_voltage = match &cfg.max_voltage {
            Some(v) => Some(positive("max_voltage", v.value)?),
            None => None,
        };
        let curve = |field: &str, table_field: &str, poly: &[f64], table: Option<&Vec<[f64; 2]>>, sign: f64| {
            let c = match table {
                Some(t) => {
                    if t.len() < 2 || t.len() > MAX_KT_TABLE_POINTS {
                        return Err(bad(
                            table_field,
                            format!("needs 2 to {MAX_KT_TABLE_POINTS} [J_a, K_T] pairs, got {}", t.len()),
                        ));
                    }
                    if t.iter().flatten().any(|x| !x.is_finite()) || t.windows(2).any(|w| w[1][0] <= w[0][0]) {
                        return Err(bad(table_field, "must hold finite pairs with strictly increasing J_a".into()));
                    }
                    KtCurve::Table { j: t.iter().map(|p| p[0]).collect(), kt: t.iter().map(|p| p[1]).collect() }
                }
                None => {
                    if poly.is_empty() || poly.iter().any(|x| !x.is_finite()) {
                        return Err(bad(field, "must be a non-empty list of finite coefficients".into()));
                    }
                    if poly.len() > MAX_KT_COEFFICIENTS {
                        return Err(bad(
                            field,
                            format!(
                                "{} coefficients: a K_T polynomial has at most {MAX_KT_COEFFICIENTS} (degree {}); use kt_*_table for a measured curve",
                                poly.len(),
                                MAX_KT_COEFFICIENTS - 1
                            ),
                        ));
                    }
                    KtCurve::Polynomial(poly.to_vec())
                }
            };
            let k0 = c.eval(0.0);
            if k0.is_nan() || k0 <= 0.0 {
                let f = if table.is_some() { table_field } else { field };
                return Err(bad(
                    f,
                    format!("gives K_T(0) = {k0}: the {sign:+} branch must give positive bollard thrust"),
                ));
            }
            Ok(c)
        };
        let kt_forward = curve(
            "kt_forward",
            "kt_forward_table",
            &cfg.kt_forward.value,
            cfg.kt_forward_table.as_ref().map(|p| &p.value),
            1.0,
        )?;
        let kt_reverse = curve(
            "kt_reverse",
            "kt_reverse_table",
            &cfg.kt_reverse.value,
            cfg.kt_reverse_table.as_ref().map(|p| &p.value),
            -1.0,
        )?;
        let model = ThrustModel {
            diameter,
            rho,
            kt_forward,
            kt_reverse,
            loss_forward,
            loss_reverse,
            max_shaft_speed,
            motor_time_constant: tm,
            wake_fraction: wake,
            max_voltage,
        };
        // a diameter or shaft-speed limit off by orders of magnitude overflows the thrust (inf,
        // then NaN in the allocation) or is a typing error: refused with the thrust it gives
        let (f_max, f_min) = (model.max_thrust(), model.min_thrust());
        if !(f_max.abs() <= MAX_BOLLARD_THRUST && f_min.abs() <= MAX_BOLLARD_THRUST) {
            let field = if diameter > 10.0 { "diameter" } else { "max_shaft_speed" };
            return Err(bad(
                field,
                format!(
                    "gives a bollard thrust range [{}, {}] N (diameter {diameter} m, {max_shaft_speed} rev/s); \
                     beyond {MAX_BOLLARD_THRUST:e} N, 50 times the largest marine thrusters",
                    crate::base::message::num(f_min, 1),
                    crate::base::message::num(f_max, 1)
                ),
            ));
        }
        let p = Vector3::from(cfg.position.value);
        let d = Vector3::from(cfg.direction.value);
        Thruster::new(&name, pose.transform_point(&p), pose.transform_vector(&d), model)
            .map_err(|e| match e {
                PropulsionError::InvalidThruster { thruster, key: field, reason } => {
                    PropulsionError::InvalidThruster { thruster, key: format!("{key}.{field}"), reason }
                }
                other => other,
            })
            .map(|t| t.with_label(&cfg.name))
    }
}
