//! The `summary.json` of a closed-loop run: metrics and the paper's three requirements.

use serde_json::{Value, json};

use crate::analysis::metrics::{
    AxisMetrics, AxisSpec, attitude_peaks, axis_metrics, connection_metrics, control_effort, thruster_metrics,
};
use crate::model::connection::Connection;
use crate::output::TimeSeries;
use crate::propulsion::Propulsion;
use crate::scenario::ReferenceKind;

/// Inputs of [`closed_loop_metrics`].
#[derive(Debug)]
pub struct MetricsInput<'a> {
    /// Recorded run.
    pub series: &'a TimeSeries,
    /// Controlled axes with their motion segments.
    pub axes: &'a [AxisSpec],
    /// Tolerance fraction (0.05).
    pub tolerance: f64,
    /// Set-point or trajectory run.
    pub reference: ReferenceKind,
    /// Thrusters (names and limits).
    pub propulsion: &'a Propulsion,
    /// Connections with ratings.
    pub connections: &'a [Connection],
    /// Attitude limit, deg.
    pub attitude_limit_deg: f64,
    /// Step, s.
    pub dt: f64,
    /// Saturated fraction per thruster counted in the loop (shaft speed or allocated force at a
    /// limit); `None`: estimated from the recorded thrust against the bollard limits.
    pub saturation: Option<&'a [f64]>,
}

/// Metrics and requirements of a recorded closed-loop run: `(metrics, requirements, all_pass)`.
pub fn closed_loop_metrics(m: &MetricsInput) -> (Value, Value, bool) {
    let setpoint = m.reference == ReferenceKind::Setpoint;
    let axes: Vec<AxisMetrics> = m.axes.iter().map(|a| axis_metrics(m.series, a, m.tolerance, setpoint)).collect();
    let names = m.propulsion.names();
    let thrusters: Vec<_> = names
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let mut t = thruster_metrics(m.series, n, m.propulsion.f_min()[i], m.propulsion.f_max()[i]);
            if let Some(f) = m.saturation.and_then(|s| s.get(i)) {
                t.saturated_fraction = *f;
            }
            t
        })
        .collect();
    let conns: Vec<_> =
        m.connections.iter().map(|c| connection_metrics(m.series, &c.name, c.rated_force, c.rated_moment)).collect();
    let (roll, pitch) = attitude_peaks(m.series);
    let (impulse, rms) = control_effort(m.series, &names, m.dt);
    let metrics = json!({
        "axes": axes,
        "max_abs_roll_deg": roll,
        "max_abs_pitch_deg": pitch,
        "thrusters": thrusters,
        "connections": conns,
        "control_effort": { "thrust_impulse_Ns": impulse, "rms_thrust_N": rms },
    });
    let moving: Vec<&AxisMetrics> = axes.iter().filter(|a| a.moving).collect();
    let tracking_pass = !moving.is_empty() && axes.iter().all(|a| a.within_tolerance);
    let mut tracking = serde_json::Map::new();
    tracking.insert("pass".into(), json!(tracking_pass));
    tracking.insert(
        "definition".into(),
        json!(if setpoint {
            "every moving axis settles into 5% of its step before the end and stays; every other axis holds within its hold band at every sample"
        } else {
            "|e| <= 5% of the largest single-segment travel of the axis at every sample on every moving axis; every other axis holds within its hold band"
        }),
    );
    for a in &axes {
        tracking.insert(
            a.axis.clone(),
            json!({"moving": a.moving, "pass": a.within_tolerance, "max_abs_error": a.max_abs_error, "tolerance": a.tolerance, "pct_of_travel": a.max_error_pct_of_travel, "time_of_max_error": a.time_of_max_error, "settling_time": a.settling_time}),
        );
    }
    let conn_pass = conns.iter().all(|c| c.intact);
    let mut conn = serde_json::Map::new();
    conn.insert("pass".into(), json!(conn_pass));
    conn.insert(
        "definition".into(),
        json!("peak |F| and |M| through each manipulator root stay below its rating at all times"),
    );
    for c in &conns {
        conn.insert(
            c.name.clone(),
            json!({"peak_force_N": c.peak_force, "rated_force_N": c.rated_force, "peak_moment_Nm": c.peak_moment, "rated_moment_Nm": c.rated_moment, "utilisation": c.utilisation}),
        );
    }
    let att_pass = roll < m.attitude_limit_deg && pitch < m.attitude_limit_deg;
    let requirements = json!({
        "tracking_within_5pct": Value::Object(tracking),
        "connection_intact": Value::Object(conn),
        "attitude_stable": {"pass": att_pass, "max_abs_roll_deg": roll, "max_abs_pitch_deg": pitch, "limit_deg": m.attitude_limit_deg},
    });
    (metrics, requirements, tracking_pass && conn_pass && att_pass)
}
