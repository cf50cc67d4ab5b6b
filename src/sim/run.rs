//! Run a scenario end to end: feasibility before the run, the simulation, metrics and the
//! summary after it. Used by `hauv run`, the robustness study and the tests.

use serde_json::{Value, json};

use crate::analysis::bang_bang::bang_bang_with_band;
use crate::analysis::feasibility::{MissionFeasibility, mission_feasibility};
use crate::analysis::summary::{MetricsInput, closed_loop_metrics};
use crate::error::{Error, Result};
use crate::model::perturbation::Perturbation;
use crate::output::TimeSeries;
use crate::output::plots::{ConnectionRatingInfo, PlotSpec, ThrusterLimits};
use crate::scenario::{Control, ReferenceKind, Scenario};
use crate::sim::closed_loop::ClosedLoopResult;
use crate::sim::open_loop::{run_constant_tau, run_thruster_commands};
use crate::sim::setup::{closed_loop, plant, reference_axes};

/// How to run.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Perturb the plant (controller unchanged).
    pub perturbation: Option<Perturbation>,
    /// Run a mission the feasibility check says cannot be flown.
    pub allow_infeasible: bool,
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The recorded time series.
    pub series: TimeSeries,
    /// `summary.json`.
    pub summary: Value,
    /// What the plots need (closed-loop runs).
    pub plot_spec: Option<PlotSpec>,
    /// All requirements met (closed-loop runs).
    pub requirements_pass: Option<bool>,
}

/// The feasibility of the scenario's mission for its nominal model and thrusters, if it has both.
///
/// The verdict is for the intact thrusters; with scheduled failures, the shortfall after them is
/// reported in `after_failures` (informative: a failure scenario asks what the loop makes of it).
pub fn feasibility(s: &Scenario) -> Option<MissionFeasibility> {
    let (m, p) = (s.mission.as_ref()?, s.propulsion.as_ref()?);
    let constrained = |failures| crate::propulsion::AllocationConfig {
        method: crate::propulsion::AllocationMethod::Constrained,
        failures,
        ..s.allocation.clone()
    };
    let run = |cfg: crate::propulsion::AllocationConfig| {
        let mut alloc = p.allocator(&cfg).ok();
        let a = alloc.as_mut().map(|a| (a, p.len()));
        mission_feasibility(m, s.body.model(), &p.attainable(), a, &s.current_ned, s.dt)
    };
    let mut f = run(constrained(Vec::new()));
    if !s.allocation.failures.is_empty() {
        f.after_failures = run(constrained(s.allocation.failures.clone())).joint_shortfall;
    }
    Some(f)
}

fn header(s: &Scenario) -> serde_json::Map<String, Value> {
    let mut h = serde_json::Map::new();
    h.insert("scenario".into(), json!(s.name));
    h.insert("description".into(), json!(s.description));
    h.insert("source".into(), json!(s.source.display().to_string()));
    h.insert("duration".into(), json!(s.duration));
    h.insert("dt".into(), json!(s.dt));
    h.insert("steps".into(), json!(s.steps()));
    h.insert("mass".into(), json!(s.body.model().mass));
    h
}

fn final_state(ts: &TimeSeries) -> Value {
    let last = ts.row(ts.len() - 1);
    Value::Object(ts.names().iter().zip(last).map(|(n, v)| (n.clone(), json!(v))).collect())
}

/// Run `s`.
pub fn run_scenario(s: &Scenario, opts: &RunOptions) -> Result<RunOutcome> {
    let mut summary = header(s);
    let p = plant(s, opts.perturbation.as_ref())?;
    match &s.control {
        Control::OpenLoop { tau } => {
            let series = run_constant_tau(&p.model, &s.initial, tau, &s.current_ned, s.dt, s.steps())?;
            summary.insert("mode".into(), json!("open_loop"));
            summary.insert("final".into(), final_state(&series));
            Ok(RunOutcome { series, summary: Value::Object(summary), plot_spec: None, requirements_pass: None })
        }
        Control::Thrusters(cfg) => {
            let prop = s.propulsion.as_ref().ok_or_else(|| Error::Refused("no thrusters".into()))?;
            let cmd = prop.commands(cfg).map_err(|e| e.into_config_error(&s.source, "control.thrusters"))?;
            let series = run_thruster_commands(&p.model, prop, &cmd, &s.initial, &s.current_ned, s.dt, s.steps())?;
            summary.insert("mode".into(), json!("open_loop_thrusters"));
            summary.insert("final".into(), final_state(&series));
            Ok(RunOutcome { series, summary: Value::Object(summary), plot_spec: None, requirements_pass: None })
        }
        Control::ClosedLoop(cfg) => {
            let prop = s.propulsion.as_ref().ok_or_else(|| Error::Refused("no thrusters".into()))?;
            if let Some(f) = feasibility(s) {
                if !f.feasible && !opts.allow_infeasible {
                    return Err(Error::Refused(format!(
                        "{}: the mission cannot be flown with these thrusters: {} (run with --allow-infeasible to simulate it anyway)",
                        s.source.display(),
                        f.violations().join("; ")
                    )));
                }
                summary.insert("feasibility".into(), json!(f));
            }
            if cfg.reference == ReferenceKind::Setpoint {
                let m = s.body.model();
                let att = prop.attainable();
                let d = cfg.setpoint[0] - s.initial[0];
                let (fmax, fmin) = if d >= 0.0 { (att[0].max, att[0].min) } else { (-att[0].min, -att[0].max) };
                // heading 0 assumed: the earth-x step is a body-surge step (as in the set-point scenarios)
                let bb = bang_bang_with_band(
                    m.mass_matrix()[(0, 0)],
                    m.hydro.linear_damping[(0, 0)],
                    m.hydro.quadratic_damping[(0, 0)],
                    fmax,
                    fmin,
                    d.abs(),
                    cfg.tolerance * d.abs(),
                );
                summary.insert("bang_bang_surge".into(), json!(bb));
            }
            let lp = closed_loop(s, &p, prop)?;
            let vehicles: Vec<String> = lp.vehicles.iter().map(|v| v.name.clone()).collect();
            let connections = lp.connections.clone();
            let result: ClosedLoopResult = lp.run(true)?;
            let axes = reference_axes(s, cfg);
            let (metrics, requirements, pass) = closed_loop_metrics(&MetricsInput {
                series: &result.series,
                axes: &axes,
                tolerance: cfg.tolerance,
                reference: cfg.reference,
                propulsion: prop,
                connections: &connections,
                attitude_limit_deg: cfg.attitude_limit_deg,
                dt: s.dt,
                saturation: Some(&result.saturated_fraction),
            });
            summary.insert("mode".into(), json!("closed_loop"));
            summary.insert("reference".into(), json!(cfg.reference));
            summary.insert("allocation".into(), json!(s.allocation.method));
            summary.insert(
                "feedforward".into(),
                json!({"restoring": cfg.feedforward.restoring, "model": cfg.feedforward.model}),
            );
            summary.insert("requirements".into(), requirements);
            summary.insert("all_requirements_met".into(), json!(pass));
            summary.insert("metrics".into(), metrics);
            summary.insert("events".into(), json!(result.events));
            if !s.allocation.failures.is_empty() {
                summary.insert("failure_impact".into(), failure_impact(s, &p, prop, &result, &axes, cfg.tolerance)?);
            }
            if opts.perturbation.is_some() {
                summary.insert("perturbation".into(), json!(format!("{:?}", opts.perturbation)));
            }
            summary.insert("final".into(), final_state(&result.series));
            let names = prop.names();
            let thrusters = names
                .iter()
                .enumerate()
                .map(|(i, n)| ThrusterLimits {
                    name: n.clone(),
                    vehicle: n.split('.').next().unwrap_or("").to_string(),
                    min: prop.f_min()[i],
                    max: prop.f_max()[i],
                })
                .collect();
            let spec = PlotSpec {
                title: s.name.clone(),
                vehicles,
                thrusters,
                connections: connections
                    .iter()
                    .map(|c| ConnectionRatingInfo {
                        name: c.name.clone(),
                        rated_force: c.rated_force,
                        rated_moment: c.rated_moment,
                    })
                    .collect(),
                controlled_axes: axes.iter().map(|a| a.name.clone()).collect(),
            };
            Ok(RunOutcome {
                series: result.series,
                summary: Value::Object(summary),
                plot_spec: Some(spec),
                requirements_pass: Some(pass),
            })
        }
    }
}

/// The same run without its thruster failures: how much of each axis's tolerance the failure cost.
fn failure_impact(
    s: &Scenario,
    p: &crate::sim::setup::Plant,
    prop: &crate::propulsion::Propulsion,
    with_failure: &ClosedLoopResult,
    axes: &[crate::analysis::metrics::AxisSpec],
    tolerance: f64,
) -> Result<Value> {
    let mut nominal = s.clone();
    nominal.allocation.failures.clear();
    let base = closed_loop(&nominal, p, prop)?.run(false)?;
    let mut out = serde_json::Map::new();
    for (i, a) in axes.iter().enumerate() {
        let tol = a.tolerance(tolerance);
        if tol <= 0.0 {
            continue;
        }
        out.insert(
            a.name.clone(),
            json!({
                "max_abs_error_without_failure": base.max_abs_error[i],
                "max_abs_error_with_failure": with_failure.max_abs_error[i],
                "tolerance": tol,
                "tolerance_used_pct_without_failure": base.max_abs_error[i] / tol * 100.0,
                "tolerance_used_pct_with_failure": with_failure.max_abs_error[i] / tol * 100.0,
                "tolerance_lost_pct": (with_failure.max_abs_error[i] - base.max_abs_error[i]) / tol * 100.0,
            }),
        );
    }
    Ok(Value::Object(out))
}
