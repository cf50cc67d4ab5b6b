//! The closed loop of the paper's Figure 3 as a [`Driver`], for any fleet:
//!
//! `eta_d` (guidance) -> controller (`e`, PID, `J^T`, feedforward) -> `tau_d` -> allocation
//! (`T_a^+` and clip, or the constrained QP; failures) -> thruster model (inverse map, motor lag,
//! saturation, advance ratio) -> `tau = T_a f`, which the engine applies to the plant.
//!
//! The controller runs every `ctrl_every` integration steps and holds its output in between
//! (zero-order hold). The plant may differ from the controller's nominal model (robustness runs).

use crate::base::dof::{Axis, eta_from_axes};
use crate::base::error::Error;
use crate::base::math::{Vector3, Vector6, Vector12};
use crate::control::{Controller, Desired};
use crate::environment::Environment;
use crate::guidance::mission::{Mission, MissionSampler};
use crate::model::kinematics::{Attitude, wrap_to_pi};
use crate::navigation::NavigationMode;
use crate::propulsion::{
    Allocator, Propulsion, SaturationLimits, SaturationSet, ThrustMap, ThrusterFailure, ThrusterState,
};
use crate::record::{ControlRecord, EventKind, RunEvent};
use crate::sim::command_links::CommandLinks;
use crate::sim::engine::{Actuation, Driver};
use crate::sim::navigation_loop::Navigator;
use crate::sim::navigation_report::NavigationReport;
use crate::sim::open_loop::water_velocity_at_o;

/// A channel counts as cut by the allocation (conditional-integration anti-windup) when its
/// unachieved wrench exceeds this fraction of the demand's magnitude `|tau_d|` (at least 1 N or
/// N m): far above the allocators' round-off (about 1e-9 relative), far below any deficit that
/// matters. `|tau_d|` is the Euclidean norm of the 6-vector and so mixes N and N m; at the
/// demands of these missions (hundreds of N and of N m) the two scales are comparable.
pub const ANTIWINDUP_RELATIVE_THRESHOLD: f64 = 1e-3;

/// Two times closer than this (s) are the same instant (a failure scheduled at `t` acts at the
/// step whose time is `t` up to the round-off of `k dt`).
const TIME_EPS: f64 = 1e-12;

/// What the controller tracks.
#[derive(Debug, Clone, Copy)]
pub enum Reference<'a> {
    /// A minimum-snap mission.
    Trajectory(&'a Mission),
    /// A fixed target `[x, y, z, psi]` (m, rad) from `t = 0`.
    Setpoint([f64; 4]),
}

enum Source<'a> {
    Trajectory(MissionSampler<'a>),
    Setpoint(Desired),
}

impl Source<'_> {
    fn desired(&mut self, t: f64) -> Desired {
        match self {
            Source::Trajectory(s) => {
                let d = s.sample(t);
                Desired { eta: eta_from_axes(d.pos), eta_dot: eta_from_axes(d.vel), eta_ddot: eta_from_axes(d.acc) }
            }
            Source::Setpoint(d) => *d,
        }
    }
}

/// The current the controller's model feedforward is told.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerCurrent {
    /// A fixed value, NED, m/s (zero: none known).
    Fixed(Vector3),
    /// The true current at `O` (without the waves) at each controller update: an ideal current
    /// sensor.
    TrueAtO,
}

/// The centralized closed loop as a driver of the engine.
pub struct ClosedLoopDriver<'a> {
    propulsion: &'a Propulsion,
    allocator: Allocator,
    controller: Controller,
    motors: ThrusterState,
    source: Source<'a>,
    water: &'a Environment,
    controller_current: ControllerCurrent,
    dt: f64,
    ctrl_every: usize,
    steps: usize,
    band: [f64; 4],
    thrust_map: ThrustMap,
    plant_failures: Vec<ThrusterFailure>,
    /// Per thruster, the thresholds of [`crate::propulsion::is_saturated`].
    saturation: SaturationSet,
    // state
    f_cmd: Vec<f64>,
    n_cmd: Vec<f64>,
    sat: [i8; 6],
    tau_d: Vector6,
    failed_before: Vec<bool>,
    /// `allocator.failures_applied()` when `failed_before` was last brought up to date.
    failures_seen: usize,
    plant_failed: Vec<bool>,
    // navigation and communication (None: the true state, shared instantly)
    navigator: Option<Navigator<'a>>,
    commands: Option<CommandLinks>,
    /// What each thruster runs with command links: the held command (N).
    f_held: Vec<f64>,
    t_last: f64,
}

/// Settings of a [`ClosedLoopDriver`].
#[derive(Debug, Clone)]
pub struct ClosedLoopSetup<'a> {
    /// Thrusters and `T_a`.
    pub propulsion: &'a Propulsion,
    /// The configured allocator (its failures are those the allocation learns of).
    pub allocator: Allocator,
    /// The controller (on its nominal model).
    pub controller: Controller,
    /// What to track.
    pub reference: Reference<'a>,
    /// The water (its velocity at `O` gives the thrusters' advance speed).
    pub water: &'a Environment,
    /// The current the controller's model feedforward is told.
    pub controller_current: ControllerCurrent,
    /// Integration step, s.
    pub dt: f64,
    /// Number of integration steps of the run.
    pub steps: usize,
    /// The controller runs every `ctrl_every` integration steps (1: every step).
    pub ctrl_every: usize,
    /// Band half-width of each tracked axis `[x, y, z, psi]` (m, rad), recorded for display.
    pub band: [f64; 4],
    /// Thrust-to-shaft-speed map.
    pub thrust_map: ThrustMap,
    /// Thruster failures in the plant: the thruster stops at its time; the allocation learns of
    /// it at its next update (the controller's rate).
    pub plant_failures: Vec<ThrusterFailure>,
}

impl<'a> ClosedLoopDriver<'a> {
    /// A driver from its settings.
    pub fn new(s: ClosedLoopSetup<'a>) -> Self {
        let n = s.propulsion.len();
        let source = match s.reference {
            Reference::Trajectory(m) => Source::Trajectory(m.sampler()),
            Reference::Setpoint(sp) => Source::Setpoint(Desired { eta: eta_from_axes(sp), ..Default::default() }),
        };
        Self {
            motors: s.propulsion.thrust_state(),
            propulsion: s.propulsion,
            allocator: s.allocator,
            controller: s.controller,
            source,
            water: s.water,
            controller_current: s.controller_current,
            dt: s.dt,
            ctrl_every: s.ctrl_every.max(1),
            steps: s.steps,
            band: s.band,
            thrust_map: s.thrust_map,
            plant_failures: s.plant_failures,
            saturation: SaturationSet::new(
                s.propulsion
                    .thrusters()
                    .iter()
                    .zip(s.propulsion.f_min().iter().zip(s.propulsion.f_max()))
                    .map(|(th, (lo, hi))| SaturationLimits::new(th.model.max_shaft_speed, *lo, *hi))
                    .collect(),
            ),
            f_cmd: vec![0.0; n],
            n_cmd: vec![0.0; n],
            sat: [0; 6],
            tau_d: Vector6::zeros(),
            failed_before: vec![false; n],
            failures_seen: 0,
            plant_failed: vec![false; n],
            navigator: None,
            commands: None,
            f_held: vec![0.0; n],
            t_last: 0.0,
        }
    }

    /// The controller sees the navigator's estimate instead of the true state.
    pub fn with_navigation(mut self, navigator: Navigator<'a>) -> Self {
        self.navigator = Some(navigator);
        self
    }

    /// The other vehicles' thrusters get their commands over these links.
    pub fn with_command_links(mut self, links: CommandLinks) -> Self {
        self.commands = Some(links);
        self
    }

    /// Capacity the engine's measurement buffer needs for this driver (0 without navigation).
    pub fn measurement_capacity(&self) -> usize {
        self.navigator.as_ref().map_or(0, |n| n.sensor_count())
    }

    /// What the navigation and the links did (after the run).
    pub fn navigation_report(&self) -> NavigationReport {
        let mut channels = self.navigator.as_ref().map(|n| n.channels()).unwrap_or_default();
        if let Some(c) = &self.commands {
            channels.extend(c.channels());
        }
        let (taken, delivered) = self.navigator.as_ref().map_or((0, 0), |n| n.counts());
        NavigationReport {
            mode: if self.navigator.is_some() { NavigationMode::Ekf } else { NavigationMode::Truth },
            ekf: self.navigator.as_ref().map(|n| *n.ekf().counters()),
            channels,
            measurements_taken: taken,
            measurements_delivered: delivered,
            safe_state_time: self.commands.as_ref().map_or(0.0, |c| c.safe_state_time(self.t_last)),
        }
    }
}

/// The values of `v` on the tracked axes, in [`Axis::ALL`] order.
#[inline(always)]
fn on_axes(v: &Vector6) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (o, ax) in out.iter_mut().zip(Axis::ALL) {
        *o = v[ax.eta_index()];
    }
    out
}

impl Driver for ClosedLoopDriver<'_> {
    fn thrusters(&self) -> usize {
        self.propulsion.len()
    }

    fn actuate(
        &mut self,
        k: usize,
        t: f64,
        x: &Vector12,
        att_true: &Attitude,
        a: &mut Actuation,
        events: &mut dyn FnMut(RunEvent),
    ) -> Result<(), Error> {
        self.t_last = t;
        if k == 0 {
            // the one allocation: the buffer for the most samples a step can take
            a.measurements.reserve(self.measurement_capacity());
        }
        let eta_true = x.fixed_rows::<6>(0).into_owned();
        // what the controller sees: the estimate with a navigator, else the truth
        let (eta, nu) = match &mut self.navigator {
            Some(nav) => {
                if k > 0 {
                    // the engine hands back the force it applied over the step that ended at t
                    nav.predict(&a.tau, &self.controller.current())?;
                }
                let tau_prev = if k > 0 { a.tau } else { Vector6::zeros() };
                nav.sense(t, x, &tau_prev, &mut a.measurements)?;
                a.navigation = Some(nav.record(x)?);
                let xh = nav.estimate();
                (xh.fixed_rows::<6>(0).into_owned(), xh.fixed_rows::<6>(6).into_owned())
            }
            None => (eta_true, x.fixed_rows::<6>(6).into_owned()),
        };
        // the sines and cosines of the pose the controller sees: the true pose's (the engine's)
        // without a navigator
        let att = if self.navigator.is_some() { Attitude::of(&eta) } else { *att_true };
        let desired = self.source.desired(t);
        // the record's error is the true one (the requirements judge the motion, not the estimate)
        let mut error = desired.eta - eta_true;
        error[5] = wrap_to_pi(error[5]);
        let mut plant_changed = false;
        for f in &self.plant_failures {
            if f.time <= t + TIME_EPS && !self.plant_failed[f.thruster] {
                self.plant_failed[f.thruster] = true;
                plant_changed = true;
                events(RunEvent { time: t, kind: EventKind::ThrusterFailed { thruster: f.thruster } });
            }
        }
        if plant_changed {
            self.motors.set_failed(&self.plant_failed);
        }
        let control_step = k % self.ctrl_every == 0;
        if control_step && k < self.steps {
            let dt_ctrl = self.dt * self.ctrl_every as f64;
            if self.controller_current == ControllerCurrent::TrueAtO {
                self.controller.set_current(self.water.current_at(&Vector3::new(eta[0], eta[1], eta[2]), t));
            }
            let out = if self.navigator.is_none() {
                // the controller sees the true pose: its error is the record's
                self.controller.update_with_error(&desired, &error, &eta, &att, &nu, dt_ctrl, &self.sat)
            } else {
                self.controller.update_at(&desired, &eta, &att, &nu, dt_ctrl, &self.sat)
            };
            self.tau_d = out.tau_body;
            let report = self
                .allocator
                .allocate(t, &self.tau_d, &mut self.f_cmd)
                .map_err(|e| Error::Model(format!("at t = {t:.3} s: {e}")))?;
            let threshold = ANTIWINDUP_RELATIVE_THRESHOLD * self.tau_d.norm().max(1.0);
            self.sat = self.controller.saturated_channels_at(&att, &report.unachieved, threshold);
            // (`failed()` changes only when a failure is applied)
            if self.allocator.failures_applied() != self.failures_seen {
                self.failures_seen = self.allocator.failures_applied();
                let failed = self.allocator.failed();
                for (i, (now, before)) in failed.iter().zip(self.failed_before.iter_mut()).enumerate() {
                    if *now && !*before {
                        events(RunEvent { time: t, kind: EventKind::AllocationReconfigured { thruster: i } });
                    }
                    *before = *now;
                }
            }
            if let Some(c) = &mut self.commands {
                c.send(t, &self.f_cmd);
            }
        }
        // what the thrusters run: the allocation's command, or what the links delivered
        let held_changed = match &mut self.commands {
            Some(c) => c.deliver(t, &self.f_cmd, &mut self.f_held, events)?,
            None => false,
        };
        let f_run: &[f64] = if self.commands.is_some() { &self.f_held } else { &self.f_cmd };
        let nu_true = x.fixed_rows::<6>(6).into_owned();
        let current_body = att_true.rotation.transpose() * water_velocity_at_o(self.water, x, t);
        match self.thrust_map {
            ThrustMap::Advance => self.motors.step(f_run, &nu_true, &current_body, self.dt, &mut a.thrust),
            ThrustMap::Bollard => {
                if control_step || held_changed {
                    // `shaft_speed_for_thrust(f_run[i], 0.0)` of each thruster's model
                    self.motors.bollard_shaft_speeds(f_run, &mut self.n_cmd);
                }
                self.motors.step_shaft_speed(&self.n_cmd, &nu_true, &current_body, self.dt, &mut a.thrust);
            }
        }
        a.tau = self.propulsion.wrench(&a.thrust);
        self.saturation.flags(&self.plant_failed, self.motors.shaft_speeds(), f_run, &mut a.saturated);
        a.control = Some(ControlRecord {
            desired: on_axes(&desired.eta),
            error: on_axes(&error),
            band: self.band,
            tau_demand: self.tau_d,
        });
        Ok(())
    }
}
