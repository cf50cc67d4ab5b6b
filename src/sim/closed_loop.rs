//! The closed loop of the paper's Figure 3, for any fleet:
//!
//! `eta_d` (guidance) -> controller (`e`, PID, `J^T`, feedforward) -> `tau_d` -> allocation
//! (`T_a^+` and clip, or the constrained QP; failures) -> thruster model (inverse map, motor lag,
//! saturation, advance ratio) -> `tau = T_a f` -> RK4 on the plant.
//!
//! The controller runs every `ctrl_every` integration steps and holds its output in between
//! (zero-order hold). The plant may differ from the controller's nominal model (robustness runs).
//! While recording, every step also yields each vehicle's pose and each connection's load
//! ([`crate::model::connection`]).

use crate::control::{Controller, Desired};
use crate::error::Error;
use crate::guidance::mission::Mission;
use crate::math::rotation6;
use crate::math::{Vector3, Vector6, Vector12};
use crate::model::connection::{Connection, PartDynamics, connection_load, wrench_about};
use crate::model::dynamics::BodyModel;
use crate::model::kinematics::rzyx;
use crate::model::member_state::member_state;
use crate::model::part::{Part, Pose};
use crate::output::TimeSeries;
use crate::propulsion::{Allocator, Propulsion, ThrusterState};
use crate::scenario::ThrustMap;
use crate::sim::open_loop::{STATE_COLUMNS, TAU_COLUMNS};
use crate::sim::step::{DivergenceBounds, step_body};

/// Per-vehicle columns: pose in NED (`x ... psi`), velocity and acceleration in the vehicle's own
/// axes (`u ... r`, `u_dot ... r_dot`), and the wrench of its own thrusters in its own axes about
/// its own origin (`tau_X ... tau_N`).
pub const VEHICLE_COLUMNS: [&str; 24] = [
    "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "u_dot", "v_dot", "w_dot", "p_dot", "q_dot",
    "r_dot", "tau_X", "tau_Y", "tau_Z", "tau_K", "tau_M", "tau_N",
];

/// What the controller tracks.
#[derive(Debug, Clone, Copy)]
pub enum Reference<'a> {
    /// A minimum-snap mission.
    Trajectory(&'a Mission),
    /// A fixed target `[x, y, z, psi]` from `t = 0`.
    Setpoint([f64; 4]),
}

/// A vehicle as the loop needs it: its pose in `O` and the columns of its thrusters.
#[derive(Debug, Clone)]
pub struct LoopVehicle {
    /// Name.
    pub name: String,
    /// Pose in `O`.
    pub pose: Pose,
    /// Indices of its thrusters in `T_a`.
    pub thrusters: Vec<usize>,
}

/// Everything one closed-loop run needs.
#[derive(Debug)]
pub struct ClosedLoop<'a> {
    /// The plant (possibly perturbed).
    pub plant: &'a BodyModel,
    /// The plant's parts (for connection loads), with the same perturbation as `plant`.
    pub parts: &'a [Part],
    /// Vehicles.
    pub vehicles: Vec<LoopVehicle>,
    /// Connections.
    pub connections: Vec<Connection>,
    /// Thrusters and `T_a`.
    pub propulsion: &'a Propulsion,
    /// The configured allocator (consumed state: failures, warm start).
    pub allocator: Allocator,
    /// The controller.
    pub controller: Controller,
    /// What to track.
    pub reference: Reference<'a>,
    /// Constant current, NED, m/s.
    pub current_ned: Vector3,
    /// Initial state.
    pub initial: Vector12,
    /// Step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// Controller period in steps.
    pub ctrl_every: usize,
    /// Tolerance band half-widths `[x, y, z, psi]` recorded as `tol_*` columns.
    pub tolerance_band: [f64; 4],
    /// Thrust-to-shaft-speed map.
    pub thrust_map: ThrustMap,
    /// Thruster failures in the plant: `(time, thruster index)`. The thruster stops at that time;
    /// the allocation learns of it at its next update (the controller's rate).
    pub plant_failures: Vec<(f64, usize)>,
}

/// Events during a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RunEvent {
    /// Time, s.
    pub time: f64,
    /// What happened.
    pub what: String,
}

/// Result of a closed-loop run.
#[derive(Debug, Clone)]
pub struct ClosedLoopResult {
    /// Recorded time series (empty when not recording).
    pub series: TimeSeries,
    /// Final state.
    pub final_state: Vector12,
    /// Largest error on x, y, z, psi (also computed without recording).
    pub max_abs_error: [f64; 4],
    /// Events (thruster failures).
    pub events: Vec<RunEvent>,
    /// Per thruster, the fraction of steps it was saturated: shaft speed at `n_max` (which
    /// catches the thrust lost at speed) or its allocated force at a limit.
    pub saturated_fraction: Vec<f64>,
}

impl ClosedLoop<'_> {
    /// Column names of the recorded series.
    pub fn columns(&self) -> Vec<String> {
        let mut c: Vec<String> = STATE_COLUMNS.iter().map(|s| s.to_string()).collect();
        for a in ["x", "y", "z", "psi"] {
            c.push(format!("{a}_d"));
        }
        for a in ["x", "y", "z", "psi"] {
            c.push(format!("e_{a}"));
        }
        for a in ["x", "y", "z", "psi"] {
            c.push(format!("tol_{a}"));
        }
        c.extend(TAU_COLUMNS.iter().map(|s| s.to_string()));
        c.extend(TAU_COLUMNS.iter().map(|s| format!("{s}_d")));
        c.extend(self.propulsion.names());
        for v in &self.vehicles {
            for k in VEHICLE_COLUMNS {
                c.push(format!("{}.{k}", v.name));
            }
        }
        for conn in &self.connections {
            for k in ["Fx", "Fy", "Fz", "Mx", "My", "Mz"] {
                c.push(format!("{}.{k}", conn.name));
            }
        }
        c
    }

    /// Run the loop. With `record = false` nothing is stored per step and no vehicle states or
    /// connection loads are computed (the fast path for benchmarks and Monte Carlo runs); the
    /// result still carries the final state and the peak errors.
    pub fn run(mut self, record: bool) -> Result<ClosedLoopResult, Error> {
        let n = self.propulsion.len();
        let names = self.propulsion.names();
        let mut motors: ThrusterState = self.propulsion.thrust_state();
        let (mut f_cmd, mut f, mut n_cmd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let part_dyn: Vec<PartDynamics> = if record {
            self.parts
                .iter()
                .map(PartDynamics::from_part)
                .collect::<Result<_, _>>()
                .map_err(|e| Error::Model(format!("a part of the plant: {e}")))?
        } else {
            Vec::new()
        };
        let mut part_w = vec![Vector6::zeros(); part_dyn.len()];
        let mut vehicle_thrust = vec![Vector6::zeros(); self.vehicles.len()];
        let columns = if record { self.columns() } else { Vec::new() };
        let width = columns.len();
        let mut series = TimeSeries::new(columns, if record { self.steps + 1 } else { 0 });
        let mut row = vec![0.0; width];
        let bounds = DivergenceBounds::default();
        let mut sampler = match self.reference {
            Reference::Trajectory(m) => Some(m.sampler()),
            Reference::Setpoint(_) => None,
        };
        let mut x = self.initial;
        let mut sat = [0i8; 6];
        let mut tau_d = Vector6::zeros();
        let mut max_e = [0.0f64; 4];
        let mut events = Vec::new();
        let (f_min, f_max) = (self.propulsion.f_min().to_vec(), self.propulsion.f_max().to_vec());
        let mut sat_count = vec![0usize; n];
        let mut failed_before = vec![false; n];
        let mut plant_failed = vec![false; n];
        for k in 0..=self.steps {
            let t = k as f64 * self.dt;
            let eta = x.fixed_rows::<6>(0).into_owned();
            let nu = x.fixed_rows::<6>(6).into_owned();
            let desired = match (&mut sampler, self.reference) {
                (Some(s), _) => {
                    let d = s.sample(t);
                    Desired {
                        eta: Vector6::new(d.pos[0], d.pos[1], d.pos[2], 0.0, 0.0, d.pos[3]),
                        eta_dot: Vector6::new(d.vel[0], d.vel[1], d.vel[2], 0.0, 0.0, d.vel[3]),
                        eta_ddot: Vector6::new(d.acc[0], d.acc[1], d.acc[2], 0.0, 0.0, d.acc[3]),
                    }
                }
                (None, Reference::Setpoint(sp)) => {
                    Desired { eta: Vector6::new(sp[0], sp[1], sp[2], 0.0, 0.0, sp[3]), ..Default::default() }
                }
                (None, Reference::Trajectory(_)) => Desired::default(),
            };
            let mut error = desired.eta - eta;
            error[5] = crate::model::kinematics::wrap_to_pi(error[5]);
            for (i, dof) in [0usize, 1, 2, 5].iter().enumerate() {
                max_e[i] = max_e[i].max(error[*dof].abs());
            }
            let mut plant_changed = false;
            for &(tf, i) in &self.plant_failures {
                if tf <= t + 1e-12 && !plant_failed[i] {
                    plant_failed[i] = true;
                    plant_changed = true;
                    events.push(RunEvent { time: t, what: format!("thruster {} failed", names[i]) });
                }
            }
            if plant_changed {
                motors.set_failed(&plant_failed);
            }
            if k % self.ctrl_every == 0 && k < self.steps {
                let dt_ctrl = self.dt * self.ctrl_every as f64;
                let out = self.controller.update(&desired, &eta, &nu, dt_ctrl, &sat);
                tau_d = out.tau_body;
                let report = self
                    .allocator
                    .allocate(t, &tau_d, &mut f_cmd)
                    .map_err(|e| Error::Model(format!("at t = {t:.3} s: {e}")))?;
                sat = self.controller.saturated_channels(&eta, &report.unachieved, 1e-3 * tau_d.norm().max(1.0));
                let failed = self.allocator.failed();
                if failed != failed_before.as_slice() {
                    for (i, (a, b)) in failed.iter().zip(failed_before.iter()).enumerate() {
                        if *a && !*b {
                            events.push(RunEvent {
                                time: t,
                                what: format!("allocation reconfigured without {}", names[i]),
                            });
                        }
                    }
                    failed_before.copy_from_slice(failed);
                }
            }
            let current_body = rzyx(eta[3], eta[4], eta[5]).transpose() * self.current_ned;
            match self.thrust_map {
                ThrustMap::Advance => motors.step(&f_cmd, &nu, &current_body, self.dt, &mut f),
                ThrustMap::Bollard => {
                    if k % self.ctrl_every == 0 {
                        for (i, th) in self.propulsion.thrusters().iter().enumerate() {
                            n_cmd[i] = th.model.shaft_speed_for_thrust(f_cmd[i], 0.0);
                        }
                    }
                    motors.step_shaft_speed(&n_cmd, &nu, &current_body, self.dt, &mut f);
                }
            }
            let tau = self.propulsion.wrench(&f);
            for (i, th) in self.propulsion.thrusters().iter().enumerate() {
                let n_sat = motors.shaft_speeds()[i].abs() >= 0.999 * th.model.max_shaft_speed;
                let f_sat = f_cmd[i] >= f_max[i] * (1.0 - 1e-9) || f_cmd[i] <= f_min[i] * (1.0 - 1e-9);
                if !plant_failed[i] && (n_sat || (f_sat && f_cmd[i] != 0.0)) {
                    sat_count[i] += 1;
                }
            }
            if record {
                self.record(
                    &mut row,
                    t,
                    &x,
                    &desired,
                    &error,
                    &tau,
                    &tau_d,
                    &f,
                    &part_dyn,
                    &mut part_w,
                    &mut vehicle_thrust,
                );
                series.push(&row);
            }
            if k == self.steps {
                break;
            }
            x = step_body(self.plant, &x, &tau, &self.current_ned, t, self.dt, &bounds)?;
        }
        let saturated_fraction = sat_count.iter().map(|c| *c as f64 / (self.steps + 1) as f64).collect();
        Ok(ClosedLoopResult { series, final_state: x, max_abs_error: max_e, events, saturated_fraction })
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &self,
        row: &mut [f64],
        t: f64,
        x: &Vector12,
        d: &Desired,
        e: &Vector6,
        tau: &Vector6,
        tau_d: &Vector6,
        f: &[f64],
        part_dyn: &[PartDynamics],
        part_w: &mut [Vector6],
        vehicle_thrust: &mut [Vector6],
    ) {
        let eta = x.fixed_rows::<6>(0).into_owned();
        let nu = x.fixed_rows::<6>(6).into_owned();
        let mut i = 0;
        let mut put = |v: f64| {
            row[i] = v;
            i += 1;
        };
        put(t);
        x.iter().for_each(|v| put(*v));
        for dof in [0, 1, 2, 5] {
            put(d.eta[dof]);
        }
        for dof in [0, 1, 2, 5] {
            put(e[dof]);
        }
        self.tolerance_band.iter().for_each(|v| put(*v));
        tau.iter().for_each(|v| put(*v));
        tau_d.iter().for_each(|v| put(*v));
        f.iter().for_each(|v| put(*v));
        let nu_dot = self.plant.nu_dot(&eta, &nu, tau, &self.current_ned);
        let m = self.propulsion.matrix();
        for (vt, v) in vehicle_thrust.iter_mut().zip(&self.vehicles) {
            *vt = Vector6::zeros();
            for &j in &v.thrusters {
                for r in 0..6 {
                    vt[r] += m[(r, j)] * f[j];
                }
            }
        }
        for (v, vt) in self.vehicles.iter().zip(vehicle_thrust.iter()) {
            let s = member_state(&v.pose, &eta, &nu, &nu_dot);
            s.eta.iter().for_each(|q| put(*q));
            s.nu.iter().for_each(|q| put(*q));
            s.acceleration.iter().for_each(|q| put(*q));
            // own thrust wrench: about the vehicle origin, in its axes
            let w = rotation6(&v.pose.rotation).transpose() * wrench_about(vt, &v.pose.position);
            w.iter().for_each(|q| put(*q));
        }
        if !self.connections.is_empty() {
            for (w, p) in part_w.iter_mut().zip(part_dyn) {
                *w = p.wrench(&eta, &nu, &nu_dot, &self.current_ned);
            }
            for c in &self.connections {
                let load = connection_load(c, part_w, vehicle_thrust);
                load.iter().for_each(|q| put(*q));
            }
        }
    }
}
