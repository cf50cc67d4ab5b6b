//! Run a scenario end to end: feasibility before the run, the plant, the driver, the metrics
//! and the typed summary after it. Used by `hauv run`, the robustness study, the examples and
//! the tests. The caller's recorder (e.g. the time series of `hauv run`) sees every step.

use crate::analysis::Requirements;
use crate::analysis::bang_bang::surge_bound;
use crate::analysis::feasibility::{MissionFeasibility, mission_feasibility};
use crate::analysis::metrics::{Judging, MetricsSpec, RunMetrics, ThrusterSpec};
use crate::analysis::navigation_metrics::NavigationMetrics;
use crate::app::axes::reference_axes;
use crate::app::summary::{
    ClosedLoopSummary, EnvironmentSummary, FailureImpact, FinalState, NamedEvent, NavigationSummary, RunMode,
    RunSummary, WaterStats,
};
use crate::base::dof::Axis;
use crate::base::error::{Error, Result};
use crate::base::finite::check_finite;
use crate::base::math::Vector3;
use crate::comms::LinkSpec;
use crate::control::Controller;
use crate::fleet::Fleet;
use crate::model::composition::{compose, free_surface_at};
use crate::model::perturbation::{Perturbation, perturb_parts};
use crate::navigation::NavigationMode;
use crate::propulsion::{AllocationMethod, AllocationSettings, PropulsionError};
use crate::record::{Recorder, RunEvent, StepRecord};
use crate::scenario::check::propulsion_error;
use crate::scenario::{Body, ClosedLoopConfig, Control, CurrentEstimate, ReferenceKind, Scenario};
use crate::sim::closed_loop::ControllerCurrent;
use crate::sim::{Clock, ClosedLoopDriver, ClosedLoopSetup, ConstantTau, Plant, Reference, ThrusterCommands, simulate};
use crate::sim::{CommandLinks, Navigator, NavigatorSetup};

/// How to run.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunOptions {
    /// Perturb the plant (controller unchanged).
    pub perturbation: Option<Perturbation>,
    /// Run a mission the feasibility check says cannot be flown.
    pub allow_infeasible: bool,
}

/// The feasibility of the scenario's mission for its nominal model and thrusters, if it has both.
///
/// The verdict is for the intact thrusters; with scheduled failures, the shortfall after them is
/// reported in `after_failures` (informative: a failure scenario asks what the loop makes of it).
pub fn feasibility(s: &Scenario) -> Result<Option<MissionFeasibility>> {
    let (Some(m), Some(p)) = (s.mission.as_ref(), s.propulsion()) else { return Ok(None) };
    let run = |failures| -> Result<MissionFeasibility> {
        let cfg = AllocationSettings { method: AllocationMethod::Constrained, failures, ..s.allocation.clone() };
        // failures at t = 0 that lose a controlled DOF: no joint check (the run reports the loss)
        let mut alloc = match p.allocator(&cfg) {
            Ok(a) => Some(a),
            Err(PropulsionError::DofsLost { .. }) => None,
            Err(e) => return Err(propulsion_error(e, &s.source, "allocation").into()),
        };
        let a = alloc.as_mut().map(|a| (a, p.len()));
        mission_feasibility(m, s.body.model(), &p.attainable(), a, &nominal_current(s), feasibility_step(s), s.duration)
    };
    let mut f = run(Vec::new())?;
    if !s.allocation.failures.is_empty() {
        f.after_failures = run(s.allocation.failures.clone())?.joint_shortfall;
    }
    Ok(Some(f))
}

/// Most instants the feasibility check samples: the demand of a minimum-snap mission is smooth
/// (C^6 within a segment), so 10^6 samples over the run find its peaks to round-off, and a
/// scenario with a tiny step (1e7 steps of 1e-7 s) is checked in a fraction of a second
/// instead of seconds.
pub const MAX_FEASIBILITY_SAMPLES: f64 = 1e6;

/// The feasibility check's sampling step, s: the scenario's `dt`, or `duration / 10^6` when
/// that is longer ([`MAX_FEASIBILITY_SAMPLES`]).
pub fn feasibility_step(s: &Scenario) -> f64 {
    s.dt.max(s.duration / MAX_FEASIBILITY_SAMPLES)
}

/// The plant of `s`, perturbed when `perturbation` is given (composed bodies only).
/// The plant's parts are [`Scenario::plant_parts`] when the scenario has them (a campaign run's
/// dispersed plant), else the body's; `perturbation` applies on top.
pub fn plant(s: &Scenario, perturbation: Option<&Perturbation>) -> Result<Plant> {
    let (model, parts, parts_at_o) = match (&s.body, perturbation, &s.plant_parts) {
        (Body::Composed { body, .. }, None, None) => (body.model.clone(), body.parts.clone(), body.parts_at_o.clone()),
        (Body::Composed { body, .. }, None, Some(parts)) => {
            let c = compose(parts.clone(), body.coupling).map_err(|e| Error::Model(format!("dispersed plant: {e}")))?;
            (c.model, c.parts, c.parts_at_o)
        }
        (Body::Composed { body, .. }, Some(p), own) => {
            let parts = perturb_parts(own.as_deref().unwrap_or(&body.parts), p);
            let c = compose(parts, body.coupling).map_err(|e| Error::Model(format!("perturbed plant: {e}")))?;
            (c.model, c.parts, c.parts_at_o)
        }
        (Body::Explicit(m), None, None) => (m.as_ref().clone(), Vec::new(), Vec::new()),
        (Body::Explicit(_), _, _) => return Err(Error::Refused("perturbation needs a composed body".into())),
    };
    let model = match (&s.body, s.free_surface) {
        (Body::Composed { body, .. }, true) => {
            let fs = free_surface_at(&parts, &parts_at_o, body.coupling)
                .map_err(|r| Error::Model(format!("free surface: {r}")))?;
            model.with_free_surface(fs)
        }
        _ => model,
    };
    Ok(Plant { model, parts, parts_at_o, environment: s.environment.clone(), free_surface: s.free_surface })
}

/// The mean current at the start of `s`'s mission (or of its initial state), NED, m/s: what the
/// quasi-static feasibility check and a fixed controller estimate take (the waves' particle
/// velocity averages out and is not in it).
pub fn nominal_current(s: &Scenario) -> Vector3 {
    s.environment.mean_current_at(&Vector3::new(s.initial[0], s.initial[1], s.initial[2]))
}

/// The clock of a run of `s`.
pub fn clock(s: &Scenario) -> Clock {
    Clock { dt: s.dt, steps: s.steps() }
}

/// Keeps the last record's time, the events (the summary's final state and event list) and the
/// statistics of the water at `O`.
#[derive(Debug, Default)]
struct Tail {
    t: f64,
    events: Vec<RunEvent>,
    water: WaterStats,
}

impl Recorder for Tail {
    fn record(&mut self, r: &StepRecord<'_>) -> Result<()> {
        self.t = r.t;
        self.water.add(&r.water);
        Ok(())
    }
    fn event(&mut self, e: &RunEvent) {
        self.events.push(*e);
    }
}

fn header(s: &Scenario, mode: RunMode, tail: &Tail, x: &crate::base::math::Vector12) -> RunSummary {
    let t = tail.t;
    RunSummary {
        environment: EnvironmentSummary::new(&s.environment, &tail.water),
        scenario: s.name.clone(),
        description: s.description.clone(),
        source: s.source.display().to_string(),
        provenance: crate::app::provenance::Provenance::for_scenario(s),
        warnings: s.warnings.iter().map(|w| w.to_string()).collect(),
        duration: s.duration,
        dt: s.dt,
        steps: s.steps(),
        mass: s.body.model().mass,
        mode,
        closed_loop: None,
        navigation: None,
        final_state: FinalState::new(t, x),
    }
}

/// Run `s`; every step also goes to `recorder`.
pub fn run_scenario(s: &Scenario, opts: &RunOptions, recorder: &mut impl Recorder) -> Result<RunSummary> {
    let summary = run_unchecked(s, opts, recorder).map_err(|e| e.in_scenario(&s.name))?;
    check_finite(&summary).map_err(|e| Error::NonFinite { what: format!("scenario `{}`: summary: {e}", s.name) })?;
    Ok(summary)
}

fn run_unchecked(s: &Scenario, opts: &RunOptions, recorder: &mut impl Recorder) -> Result<RunSummary> {
    let p = plant(s, opts.perturbation.as_ref())?;
    let mut tail = Tail::default();
    match &s.control {
        Control::OpenLoop { tau } => {
            let x = simulate(&p, s.fleet(), clock(s), &s.initial, &mut ConstantTau(*tau), &mut (&mut tail, recorder))?;
            Ok(header(s, RunMode::OpenLoop, &tail, &x))
        }
        Control::Thrusters(cmd) => {
            let fleet = need_fleet(s)?;
            let mut d = ThrusterCommands { propulsion: &fleet.propulsion, command: cmd, water: &s.environment };
            let x = simulate(&p, Some(fleet), clock(s), &s.initial, &mut d, &mut (&mut tail, recorder))?;
            Ok(header(s, RunMode::OpenLoopThrusters, &tail, &x))
        }
        Control::ClosedLoop(cfg) => run_closed_loop(s, cfg, &p, opts, recorder),
    }
}

fn need_fleet(s: &Scenario) -> Result<&Fleet> {
    s.fleet().ok_or_else(|| Error::Refused(format!("scenario `{}` has no thrusters", s.name)))
}

/// The measurement spec of a closed-loop run of `s`.
pub fn metrics_spec(s: &Scenario, cfg: &ClosedLoopConfig, fleet: &Fleet) -> MetricsSpec {
    let prop = &fleet.propulsion;
    MetricsSpec {
        axes: reference_axes(s, cfg),
        tolerance: cfg.tolerance,
        judging: match cfg.reference {
            ReferenceKind::Trajectory => Judging::EverySample,
            ReferenceKind::Setpoint => Judging::AfterSettling,
        },
        thrusters: ThrusterSpec::of(prop),
        connections: fleet.connections.clone(),
        attitude_limit_deg: cfg.attitude_limit_deg,
        dt: s.dt,
        parts: match (&s.body, s.free_surface) {
            (Body::Composed { body, .. }, true) => body.parts.iter().map(|p| p.name.clone()).collect(),
            _ => Vec::new(),
        },
    }
}

/// The closed-loop driver of `s` (the controller on the nominal model; `failures` is whether the
/// scenario's thruster failures are applied); `band` is recorded with each step for display.
pub fn closed_loop_driver<'a>(
    s: &'a Scenario,
    cfg: &ClosedLoopConfig,
    fleet: &'a Fleet,
    plant: &'a Plant,
    band: [f64; 4],
    failures: bool,
) -> Result<ClosedLoopDriver<'a>> {
    let prop = &fleet.propulsion;
    let mut settings = s.allocation.clone();
    if !failures {
        settings.failures.clear();
    }
    let allocator = prop.allocator(&settings).map_err(|e| propulsion_error(e, &s.source, "allocation"))?;
    let nominal = match (&s.body, cfg.model_coupling) {
        (Body::Composed { body, .. }, Some(c)) => {
            compose(body.parts.clone(), c).map_err(|e| Error::Model(format!("the controller's model: {e}")))?.model
        }
        _ => s.body.model().clone(),
    };
    let navigator = match s.navigation.mode {
        NavigationMode::Truth => None,
        NavigationMode::Ekf => Some(Navigator::new(NavigatorSetup {
            settings: &s.navigation,
            communication: &s.communication,
            fleet,
            plant_model: &plant.model,
            water: &plant.environment,
            filter_model: nominal.clone(),
            x0: s.initial,
            dt: s.dt,
        })?),
    };
    let commands = if s.communication.spec.with_seed(0) == LinkSpec::ideal() {
        None
    } else {
        let period = s.dt * cfg.ctrl_every as f64;
        if s.communication.spec.timeout <= period {
            return Err(Error::Refused(format!(
                "{}: communication.timeout = {} s is not longer than the controller's period {period} s: the remote \
                 thrusters would fall into the safe state between every two commands",
                s.source.display(),
                s.communication.spec.timeout
            )));
        }
        Some(CommandLinks::new(fleet, &s.communication)?)
    };
    let controller = Controller::new(&cfg.gains, cfg.feedforward, cfg.derivative, nominal)
        .with_current(cfg.current_estimate.value(&nominal_current(s)));
    let reference = match (cfg.reference, &s.mission) {
        (ReferenceKind::Trajectory, Some(m)) => Reference::Trajectory(m),
        (ReferenceKind::Trajectory, None) => {
            return Err(Error::Refused(format!("scenario `{}`: a trajectory reference needs a mission", s.name)));
        }
        (ReferenceKind::Setpoint, _) => Reference::Setpoint(cfg.setpoint),
    };
    let mut driver = ClosedLoopDriver::new(ClosedLoopSetup {
        propulsion: prop,
        allocator,
        controller,
        reference,
        water: &s.environment,
        controller_current: match cfg.current_estimate {
            CurrentEstimate::True => ControllerCurrent::TrueAtO,
            e => ControllerCurrent::Fixed(e.value(&Vector3::zeros())),
        },
        dt: s.dt,
        steps: s.steps(),
        ctrl_every: cfg.ctrl_every,
        band,
        thrust_map: cfg.thrust_map,
        plant_failures: settings.failures.clone(),
    });
    if let Some(n) = navigator {
        driver = driver.with_navigation(n);
    }
    if let Some(c) = commands {
        driver = driver.with_command_links(c);
    }
    Ok(driver)
}

fn run_closed_loop(
    s: &Scenario,
    cfg: &ClosedLoopConfig,
    p: &Plant,
    opts: &RunOptions,
    recorder: &mut impl Recorder,
) -> Result<RunSummary> {
    let fleet = need_fleet(s)?;
    let prop = &fleet.propulsion;
    let feasibility = feasibility(s)?;
    if let Some(f) = &feasibility
        && !f.feasible
        && !opts.allow_infeasible
    {
        return Err(Error::Refused(format!(
            "{}: the mission cannot be flown with these thrusters: {} (run with --allow-infeasible to simulate it anyway)",
            s.source.display(),
            f.violations().join("; ")
        )));
    }
    let bang_bang_surge = (cfg.reference == ReferenceKind::Setpoint).then(|| {
        // heading 0 assumed: the earth-x step is a body-surge step (as in the set-point scenarios)
        let d = cfg.setpoint[0] - s.initial[0];
        surge_bound(s.body.model(), prop, d, cfg.tolerance * d.abs())
    });
    let spec = metrics_spec(s, cfg, fleet);
    let band = std::array::from_fn(|i| spec.axes[i].tolerance(cfg.tolerance));
    let mut metrics = RunMetrics::new(spec);
    let mut tail = Tail::default();
    let mut d = closed_loop_driver(s, cfg, fleet, p, band, true)?;
    let mut nav = NavigationMetrics::new();
    let x =
        simulate(p, Some(fleet), clock(s), &s.initial, &mut d, &mut (&mut metrics, (&mut nav, (&mut tail, recorder))))?;
    let m = metrics.finish()?;
    let report = d.navigation_report();
    let stats = match s.navigation.mode {
        NavigationMode::Ekf => Some(nav.finish()?),
        NavigationMode::Truth => None,
    };
    let requirements = Requirements::judge(&m, metrics.spec());
    let failure_impact =
        if s.allocation.failures.is_empty() { None } else { Some(failure_impact(s, cfg, fleet, p, band, &metrics)?) };
    let names = prop.names();
    let vehicle_names: Vec<String> = fleet.vehicles.iter().map(|v| v.name.clone()).collect();
    let mut summary = header(s, RunMode::ClosedLoop, &tail, &x);
    // truth over the ideal link: nothing to report (the runs before navigation existed)
    if s.navigation.mode == NavigationMode::Ekf || s.communication.spec.with_seed(0) != LinkSpec::ideal() {
        summary.navigation =
            Some(NavigationSummary::new(&s.navigation, &s.communication, stats.as_ref(), &report, &vehicle_names)?);
    }
    summary.closed_loop = Some(ClosedLoopSummary {
        reference: cfg.reference,
        allocation: s.allocation.method,
        feedforward: cfg.feedforward,
        current_assumed_by_controller: cfg.current_estimate.value(&nominal_current(s)).into(),
        feasibility,
        bang_bang_surge: bang_bang_surge.flatten(),
        all_requirements_met: requirements.all_met(),
        requirements,
        metrics: m,
        events: tail.events.iter().map(|e| NamedEvent::new(e, &names, &vehicle_names)).collect(),
        failure_impact,
        perturbation: opts.perturbation,
    });
    Ok(summary)
}

/// The same run without its thruster failures: how much of each axis's band the failure cost.
fn failure_impact(
    s: &Scenario,
    cfg: &ClosedLoopConfig,
    fleet: &Fleet,
    p: &Plant,
    band: [f64; 4],
    with_failure: &RunMetrics,
) -> Result<Vec<FailureImpact>> {
    let mut base = RunMetrics::new(metrics_spec(s, cfg, fleet));
    let mut d = closed_loop_driver(s, cfg, fleet, p, band, false)?;
    simulate(p, Some(fleet), clock(s), &s.initial, &mut d, &mut base)?;
    let (without, with) = (base.max_abs_error(), with_failure.max_abs_error());
    Ok(Axis::ALL
        .iter()
        .filter(|a| band[a.index()] > 0.0)
        .map(|a| {
            let (i, tol) = (a.index(), band[a.index()]);
            FailureImpact {
                axis: *a,
                max_abs_error_without_failure: without[i],
                max_abs_error_with_failure: with[i],
                tolerance: tol,
                tolerance_used_pct_without_failure: without[i] / tol * 100.0,
                tolerance_used_pct_with_failure: with[i] / tol * 100.0,
                tolerance_lost_pct: (with[i] - without[i]) / tol * 100.0,
            }
        })
        .collect())
}
