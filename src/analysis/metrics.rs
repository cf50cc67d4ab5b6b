//! Metrics of a closed-loop run and the paper's three requirements, measured.
//!
//! **Tracking tolerance (requirement 2, "+-5%").** For each controlled axis the mission is split into
//! segments; an axis *moves* in a segment when its desired value changes there. The axis's
//! **travel** is the largest single-segment change of its desired value (paper mission: 2 m in z,
//! 4 m in x). The tolerance band is `5% x travel`, constant over the whole run (0.10 m in z and
//! 0.20 m in x for the paper's mission), and the requirement holds when `|eta_d - eta|` stays
//! inside it at every sample on every moving axis. Axes that do not move must **hold**: their
//! error stays within a hold band (default: the smallest band of the moving translational axes for
//! x, y, z, 5 deg for psi; `hold_tolerance_m`, `hold_tolerance_rad` in the scenario), so a drift
//! in sway or heading fails the requirement too. For a set-point run (no trajectory) a moving
//! axis must settle into its band before the end of the run and stay there; the other axes hold.

use serde::Serialize;

use crate::output::TimeSeries;

/// One directional motion of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// Start time, s.
    pub t0: f64,
    /// End time, s.
    pub t1: f64,
    /// Desired value at `t0`.
    pub from: f64,
    /// Desired value at `t1`.
    pub to: f64,
}

/// What the metrics need to know about one controlled axis.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisSpec {
    /// Axis name: `x`, `y`, `z` or `psi` (columns `<name>`, `<name>_d`, `e_<name>`).
    pub name: String,
    /// Unit for display (`m`, `rad`).
    pub unit: String,
    /// Segments in which the axis moves.
    pub segments: Vec<Segment>,
    /// Band half-width for an axis that does not move (same unit).
    pub hold_band: f64,
}

impl AxisSpec {
    /// Largest single-segment travel (absolute).
    pub fn travel(&self) -> f64 {
        self.segments.iter().map(|s| (s.to - s.from).abs()).fold(0.0, f64::max)
    }

    /// Tolerance band half-width: `fraction x travel` for a moving axis, the hold band otherwise.
    pub fn tolerance(&self, fraction: f64) -> f64 {
        let t = self.travel();
        if t > 0.0 { fraction * t } else { self.hold_band }
    }
}

/// Metrics of one axis.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AxisMetrics {
    /// Axis name.
    pub axis: String,
    /// Unit.
    pub unit: String,
    /// Whether the desired value moves on this axis.
    pub moving: bool,
    /// Largest single-segment travel.
    pub travel: f64,
    /// Tolerance band half-width (5% of travel, or the hold band).
    pub tolerance: f64,
    /// max |e| (after settling for set-point runs).
    pub max_abs_error: f64,
    /// Time of max |e|, s.
    pub time_of_max_error: f64,
    /// Root-mean-square error over the run.
    pub rms_error: f64,
    /// max |e| as a percentage of travel (null when the axis does not move).
    pub max_error_pct_of_travel: Option<f64>,
    /// Time after the last segment's end at which |e| enters the band for good, s (null: never).
    pub settling_time: Option<f64>,
    /// Largest excursion beyond a segment's end value in its direction of motion, % of that travel.
    pub overshoot_pct: f64,
    /// Whether the error stayed within the band.
    pub within_tolerance: bool,
}

fn col(ts: &TimeSeries, name: &str) -> Vec<f64> {
    ts.column(name).unwrap_or_else(|| vec![0.0; ts.len()])
}

/// Metrics for one axis; `setpoint` judges the error only after settling.
pub fn axis_metrics(ts: &TimeSeries, spec: &AxisSpec, fraction: f64, setpoint: bool) -> AxisMetrics {
    let t = col(ts, "t");
    let e = col(ts, &format!("e_{}", spec.name));
    let x = col(ts, &spec.name);
    let travel = spec.travel();
    let tol = spec.tolerance(fraction);
    let moving = travel > 0.0;
    let t_end = spec.segments.iter().map(|s| s.t1).fold(0.0, f64::max);
    // settling: last time |e| was outside the band, measured from the end of the motion
    let last_out = (0..t.len()).rev().find(|&i| e[i].abs() > tol);
    let settled_at = match last_out {
        None => Some(0.0),
        Some(i) if i + 1 < t.len() => Some(t[i + 1]),
        Some(_) => None,
    };
    let settling_time = settled_at.map(|s| (s - t_end).max(0.0));
    let judge_from = if setpoint && moving { settled_at.unwrap_or(f64::INFINITY) } else { f64::NEG_INFINITY };
    let (mut max_e, mut t_max) = (0.0, 0.0);
    let mut sq = 0.0;
    for i in 0..t.len() {
        sq += e[i] * e[i];
        if t[i] >= judge_from && e[i].abs() > max_e {
            max_e = e[i].abs();
            t_max = t[i];
        }
    }
    let rms = if t.is_empty() { 0.0 } else { (sq / t.len() as f64).sqrt() };
    let mut overshoot: f64 = 0.0;
    for (k, s) in spec.segments.iter().enumerate() {
        let d = s.to - s.from;
        if d == 0.0 {
            continue;
        }
        let until = spec.segments.get(k + 1).map(|n| n.t0).unwrap_or(f64::INFINITY);
        for i in 0..t.len() {
            if t[i] >= s.t0 && t[i] <= until {
                overshoot = overshoot.max((x[i] - s.to) * d.signum() / d.abs() * 100.0);
            }
        }
    }
    let within = if setpoint && moving { settled_at.is_some() } else { max_e <= tol };
    AxisMetrics {
        axis: spec.name.clone(),
        unit: spec.unit.clone(),
        moving,
        travel,
        tolerance: tol,
        max_abs_error: max_e,
        time_of_max_error: t_max,
        rms_error: rms,
        max_error_pct_of_travel: if moving { Some(max_e / travel * 100.0) } else { None },
        settling_time,
        overshoot_pct: overshoot.max(0.0),
        within_tolerance: within,
    }
}

/// Saturation statistics of one thruster.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ThrusterMetrics {
    /// Column name `<vehicle>.<thruster>`.
    pub name: String,
    /// Limits, N.
    pub min: f64,
    /// Limits, N.
    pub max: f64,
    /// Peak |thrust|, N.
    pub peak_abs_thrust: f64,
    /// Fraction of samples at a limit (within 0.5% of it).
    pub saturated_fraction: f64,
}

/// Thruster statistics from the time series.
pub fn thruster_metrics(ts: &TimeSeries, name: &str, min: f64, max: f64) -> ThrusterMetrics {
    let f = col(ts, name);
    let n = f.len().max(1) as f64;
    let at_limit = |v: f64| v >= max - 0.005 * max.abs() || v <= min + 0.005 * min.abs();
    ThrusterMetrics {
        name: name.to_string(),
        min,
        max,
        peak_abs_thrust: f.iter().fold(0.0, |a, v| a.max(v.abs())),
        saturated_fraction: f.iter().filter(|v| at_limit(**v)).count() as f64 / n,
    }
}

/// Peak loads of one connection.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ConnectionMetrics {
    /// Manipulator name.
    pub name: String,
    /// Peak |F|, N.
    pub peak_force: f64,
    /// Time of peak |F|, s.
    pub time_of_peak_force: f64,
    /// Peak |M|, N m.
    pub peak_moment: f64,
    /// Rated |F|, N.
    pub rated_force: Option<f64>,
    /// Rated |M|, N m.
    pub rated_moment: Option<f64>,
    /// `peak / rating`, the larger of force and moment (null without ratings).
    pub utilisation: Option<f64>,
    /// Both peaks below their ratings (true when unrated).
    pub intact: bool,
}

/// Connection statistics from the columns `<name>.Fx` ... `<name>.Mz`.
pub fn connection_metrics(
    ts: &TimeSeries,
    name: &str,
    rated_force: Option<f64>,
    rated_moment: Option<f64>,
) -> ConnectionMetrics {
    let t = col(ts, "t");
    let c: Vec<Vec<f64>> =
        ["Fx", "Fy", "Fz", "Mx", "My", "Mz"].iter().map(|k| col(ts, &format!("{name}.{k}"))).collect();
    let (mut pf, mut tpf, mut pm) = (0.0, 0.0, 0.0f64);
    for i in 0..t.len() {
        let f = (c[0][i].powi(2) + c[1][i].powi(2) + c[2][i].powi(2)).sqrt();
        let m = (c[3][i].powi(2) + c[4][i].powi(2) + c[5][i].powi(2)).sqrt();
        if f > pf {
            pf = f;
            tpf = t[i];
        }
        pm = pm.max(m);
    }
    let uf = rated_force.map(|r| pf / r);
    let um = rated_moment.map(|r| pm / r);
    let utilisation = match (uf, um) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    };
    ConnectionMetrics {
        name: name.to_string(),
        peak_force: pf,
        time_of_peak_force: tpf,
        peak_moment: pm,
        rated_force,
        rated_moment,
        utilisation,
        intact: utilisation.is_none_or(|u| u < 1.0),
    }
}

/// Largest |roll| and |pitch| of the combined body, degrees.
pub fn attitude_peaks(ts: &TimeSeries) -> (f64, f64) {
    let peak = |n: &str| col(ts, n).iter().fold(0.0f64, |a, v| a.max(v.abs())).to_degrees();
    (peak("phi"), peak("theta"))
}

/// Control effort: `(integral of sum |f_i| dt` in N s, RMS of the total thrust magnitude in N).
pub fn control_effort(ts: &TimeSeries, thrusters: &[String], dt: f64) -> (f64, f64) {
    let cols: Vec<Vec<f64>> = thrusters.iter().map(|n| col(ts, n)).collect();
    let n = ts.len();
    let (mut impulse, mut sq) = (0.0, 0.0);
    for i in 0..n {
        let s: f64 = cols.iter().map(|c| c[i].abs()).sum();
        impulse += s * dt;
        sq += cols.iter().map(|c| c[i] * c[i]).sum::<f64>();
    }
    (impulse, if n == 0 { 0.0 } else { (sq / n as f64).sqrt() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series() -> TimeSeries {
        let mut ts = TimeSeries::new(
            ["t", "x", "x_d", "e_x", "a.Fx", "a.Fy", "a.Fz", "a.Mx", "a.My", "a.Mz", "T1"]
                .iter()
                .map(|s| s.to_string())
                .collect(),
            0,
        );
        for k in 0..=200 {
            let t = k as f64 * 0.1;
            let xd = if t < 10.0 { 0.4 * t } else { 4.0 };
            let x = xd - 0.1 * (t * 0.5).sin();
            ts.push(&[t, x, xd, xd - x, 3.0, 4.0, 0.0, 0.0, 0.0, 12.0, if k % 2 == 0 { 100.0 } else { 50.0 }]);
        }
        ts
    }

    #[test]
    fn axis_error_and_tolerance() {
        let spec = AxisSpec {
            name: "x".into(),
            unit: "m".into(),
            segments: vec![Segment { t0: 0.0, t1: 10.0, from: 0.0, to: 4.0 }],
            hold_band: 0.05,
        };
        let m = axis_metrics(&series(), &spec, 0.05, false);
        assert!((m.tolerance - 0.2).abs() < 1e-12);
        assert!((m.max_abs_error - 0.1).abs() < 1e-3);
        assert!(m.within_tolerance);
        assert!((m.max_error_pct_of_travel.unwrap() - 2.5).abs() < 0.05);
        let tight = axis_metrics(&series(), &spec, 0.01, false);
        assert!(!tight.within_tolerance, "0.1 m error exceeds the 0.04 m band");
        // the same error on an axis that should hold still fails its 0.05 m hold band
        let hold = AxisSpec { segments: vec![], ..spec.clone() };
        let h = axis_metrics(&series(), &hold, 0.05, false);
        assert!(!h.moving && (h.tolerance - 0.05).abs() < 1e-12 && !h.within_tolerance);
    }

    #[test]
    fn connection_peak_and_rating() {
        let c = connection_metrics(&series(), "a", Some(10.0), Some(10.0));
        assert!((c.peak_force - 5.0).abs() < 1e-12 && (c.peak_moment - 12.0).abs() < 1e-12);
        assert!(!c.intact && (c.utilisation.unwrap() - 1.2).abs() < 1e-12);
        assert!(connection_metrics(&series(), "a", Some(10.0), Some(20.0)).intact);
    }

    #[test]
    fn saturation_fraction_counts_samples_at_limit() {
        let m = thruster_metrics(&series(), "T1", -76.0, 100.0);
        assert!((m.saturated_fraction - 101.0 / 201.0).abs() < 1e-12);
    }
}
