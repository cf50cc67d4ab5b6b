//! Open-loop runs: a constant generalized force on the body.

use crate::math::{Vector6, Vector12};
use crate::model::dynamics::BodyModel;
use crate::output::TimeSeries;
use crate::sim::error::SimError;
use crate::sim::step::{DivergenceBounds, step_body};

/// State columns of every time series: `t` and `[eta; nu]`, SI units and radians.
pub const STATE_COLUMNS: [&str; 13] = ["t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"];

/// Generalized-force columns, body axes about `O`.
pub const TAU_COLUMNS: [&str; 6] = ["X", "Y", "Z", "K", "M", "N"];

/// Integrate `steps` RK4 steps of `dt` from `x0` under a constant `tau` and current; record
/// every step (including `t = 0`).
pub fn run_constant_tau(
    model: &BodyModel,
    x0: &Vector12,
    tau: &Vector6,
    current_ned: &crate::math::Vector3,
    dt: f64,
    steps: usize,
) -> Result<TimeSeries, SimError> {
    let names = STATE_COLUMNS.iter().chain(TAU_COLUMNS.iter()).map(|s| s.to_string()).collect();
    let mut ts = TimeSeries::new(names, steps + 1);
    let bounds = DivergenceBounds::default();
    let mut x = *x0;
    let mut row = [0.0; 19];
    let mut record = |ts: &mut TimeSeries, t: f64, x: &Vector12| {
        row[0] = t;
        row[1..13].copy_from_slice(x.as_slice());
        row[13..19].copy_from_slice(tau.as_slice());
        ts.push(&row);
    };
    record(&mut ts, 0.0, &x);
    for k in 0..steps {
        let t = k as f64 * dt;
        x = step_body(model, &x, tau, current_ned, t, dt, &bounds)?;
        record(&mut ts, (k + 1) as f64 * dt, &x);
    }
    Ok(ts)
}

/// Integrate under constant per-thruster commands (force, shaft speed or voltage): each step the
/// thrust model gives the actual thrusts at the current velocity (advance ratio), held over the
/// step. Records the state, `tau` and one column per thruster.
pub fn run_thruster_commands(
    model: &BodyModel,
    propulsion: &crate::propulsion::Propulsion,
    command: &crate::propulsion::ThrusterCommand,
    x0: &Vector12,
    current_ned: &crate::math::Vector3,
    dt: f64,
    steps: usize,
) -> Result<TimeSeries, SimError> {
    let mut names: Vec<String> = STATE_COLUMNS.iter().chain(TAU_COLUMNS.iter()).map(|s| s.to_string()).collect();
    names.extend(propulsion.names());
    let width = names.len();
    let mut ts = TimeSeries::new(names, steps + 1);
    let bounds = DivergenceBounds::default();
    let mut f = vec![0.0; propulsion.len()];
    let mut row = vec![0.0; width];
    let mut x = *x0;
    for k in 0..=steps {
        let t = k as f64 * dt;
        let eta = x.fixed_rows::<6>(0).into_owned();
        let nu = x.fixed_rows::<6>(6).into_owned();
        let current_body = crate::model::kinematics::rzyx(eta[3], eta[4], eta[5]).transpose() * current_ned;
        let tau = command.apply(propulsion, &nu, &current_body, &mut f);
        row[0] = t;
        row[1..13].copy_from_slice(x.as_slice());
        row[13..19].copy_from_slice(tau.as_slice());
        row[19..].copy_from_slice(&f);
        ts.push(&row);
        if k < steps {
            x = step_body(model, &x, &tau, current_ned, t, dt, &bounds)?;
        }
    }
    Ok(ts)
}
