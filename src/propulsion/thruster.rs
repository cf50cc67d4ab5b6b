//! A thruster placed in frame `O`: its name, position, direction, physical model and column of
//! the allocation matrix (paper eq. 1.3).

use crate::math::{Vector3, Vector6};
use crate::model::part::Pose;
use crate::propulsion::error::PropulsionError;
use crate::propulsion::thrust_model::{KtCurve, ThrustModel};
use crate::scenario::thrusters::ThrusterConfig;

/// One thruster in frame `O` (body axes of the combined body, origin `O`).
#[derive(Debug, Clone, PartialEq)]
pub struct Thruster {
    /// Column name `<vehicle>.<thruster>`, e.g. `V1.lat`.
    pub name: String,
    /// Position `l` of the thruster in frame `O`, m.
    pub position: Vector3,
    /// Unit direction `d` of positive thrust in `O` axes.
    pub direction: Vector3,
    /// Thrust physics.
    pub model: ThrustModel,
}

/// Allocation column of a unit thrust along `d` acting at `l`: `[d; l x d]` (paper eq. 1.3).
/// A thrust `f` (N) then gives the wrench `f [d; l x d]` (N, N m) about `O`.
#[inline]
pub fn column(position: &Vector3, direction: &Vector3) -> Vector6 {
    let m = position.cross(direction);
    Vector6::new(direction.x, direction.y, direction.z, m.x, m.y, m.z)
}

impl Thruster {
    /// A thruster from its position (m) and direction (any non-zero length, normalised) in
    /// frame `O`; components of magnitude below 1e-12 become exactly 0. Fails on a zero or non-finite direction or position.
    pub fn new(name: &str, position: Vector3, direction: Vector3, model: ThrustModel) -> Result<Self, PropulsionError> {
        let bad = |key: &str, reason: String| PropulsionError::InvalidThruster {
            thruster: name.to_string(),
            key: key.to_string(),
            reason,
        };
        if !position.iter().all(|x| x.is_finite()) {
            return Err(bad("position", format!("position {:?} is not finite", position.as_slice())));
        }
        let norm = direction.norm();
        if !norm.is_finite() || norm < 1e-9 {
            return Err(bad(
                "direction",
                format!("direction {:?} is a zero (or non-finite) vector", direction.as_slice()),
            ));
        }
        // Components below 1e-12 (round-off of a rotation such as sin(pi)) are set to exactly 0.
        let snap = |v: Vector3| v.map(|x| if x.abs() < 1e-12 { 0.0 } else { x });
        Ok(Self { name: name.to_string(), position: snap(position), direction: snap(direction / norm), model })
    }

    /// Build from a parameter-file entry of vehicle `vehicle` placed at `pose` (vehicle -> `O`).
    /// `key` is the entry's key in the file (e.g. `vehicle_models.minerva.thrusters[2]`), used
    /// in error messages. Position and direction are carried into `O` by the pose, so a vehicle
    /// turned 180 deg about z flips the x and y components of both.
    pub fn from_config(
        vehicle: &str,
        pose: &Pose,
        cfg: &ThrusterConfig,
        rho: f64,
        key: &str,
    ) -> Result<Self, PropulsionError> {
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
                    if t.len() < 2 {
                        return Err(bad(table_field, "needs at least two [J_a, K_T] pairs".into()));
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
        let p = Vector3::from(cfg.position.value);
        let d = Vector3::from(cfg.direction.value);
        Thruster::new(&name, pose.transform_point(&p), pose.transform_vector(&d), model).map_err(|e| match e {
            PropulsionError::InvalidThruster { thruster, key: field, reason } => {
                PropulsionError::InvalidThruster { thruster, key: format!("{key}.{field}"), reason }
            }
            other => other,
        })
    }

    /// Allocation column `[d; l x d]` (eq. 1.3).
    #[inline]
    pub fn column(&self) -> Vector6 {
        column(&self.position, &self.direction)
    }

    /// Upper force limit (bollard thrust at `+n_max`), N.
    pub fn max_thrust(&self) -> f64 {
        self.model.max_thrust()
    }

    /// Lower force limit (bollard thrust at `-n_max`), N (negative).
    pub fn min_thrust(&self) -> f64 {
        self.model.min_thrust()
    }

    /// Advance speed of this thruster (m/s) for body velocity `nu` and current `current_body`
    /// (body axes), see [`crate::propulsion::thrust_model::advance_speed`].
    #[inline]
    pub fn advance_speed(&self, nu: &Vector6, current_body: &Vector3) -> f64 {
        crate::propulsion::thrust_model::advance_speed(
            nu,
            current_body,
            &self.position,
            &self.direction,
            self.model.wake_fraction,
        )
    }
}
