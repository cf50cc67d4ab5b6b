//! Propulsion: thrusters placed in frame `O`, the allocation matrix `T_a` generated from them
//! (paper eqs. 1.3-1.6), thruster physics (eqs. 1.7-1.8, motor lag, voltage model), thrust
//! allocation (pseudo-inverse, constrained box QP, thruster failures) and the attainable wrench.
//!
//! Wiring in a run:
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use hauv::math::{Vector3, Vector6};
//! use hauv::propulsion::{AllocationConfig, Propulsion};
//! let scenario = hauv::scenario::builtin_default()?;
//! let prop = Propulsion::from_scenario(&scenario)?;           // thrusters, T_a, limits
//! let mut alloc = prop.allocator(&AllocationConfig::default())
//!     .map_err(|e| e.into_config_error(&scenario.source, "allocation"))?;
//! let mut motors = prop.thrust_state();                         // shaft speeds with lag
//! let (mut f_cmd, mut f) = (vec![0.0; prop.len()], vec![0.0; prop.len()]);
//! let (t, dt, nu, tau_d) = (0.0, 0.01, Vector6::zeros(), Vector6::new(100.0, 0.0, 50.0, 0.0, 0.0, 10.0));
//! let report = alloc.allocate(t, &tau_d, &mut f_cmd)?;        // no heap allocation
//! motors.step(&f_cmd, &nu, &Vector3::zeros(), dt, &mut f);      // actual thrusts after the lag
//! let tau = prop.wrench(&f);                                    // generalized force on the body
//! # let _ = (report, tau); Ok(()) }
//! ```

pub mod allocation;
pub mod allocation_matrix;
pub mod attainable;
pub mod box_qp;
pub mod config;
pub mod error;
pub mod thrust_model;
pub mod thruster;

use crate::error::ConfigError;
use crate::math::{Vector3, Vector6};
use crate::scenario::assembly::Assembly;
use crate::scenario::{Body, Scenario};

pub use allocation::{AllocationReport, Allocator};
pub use allocation_matrix::{AllocationMatrix, PseudoInverse};
pub use attainable::DofRange;
pub use config::{
    AllocationConfig, AllocationMethod, CommandKind, FailureConfig, ThrusterCommand, ThrusterCommandConfig,
    ThrusterValues,
};
pub use error::{Dof, PropulsionError};
pub use thrust_model::{KtCurve, ThrustModel};
pub use thruster::Thruster;

/// All thrusters of a body with `T_a` and the force limits, built once at setup.
#[derive(Debug, Clone)]
pub struct Propulsion {
    thrusters: Vec<Thruster>,
    matrix: AllocationMatrix,
    f_min: Vec<f64>,
    f_max: Vec<f64>,
    /// Parameter-file key of each thruster's vehicle model (`vehicle_models.<model>.thrusters`).
    model_keys: Vec<String>,
}

impl Propulsion {
    /// Thrusters of every vehicle of `assembly`, in vehicle order then thruster order (the
    /// column order of `T_a`), carried into frame `O` by each vehicle's pose; `rho` (kg/m^3) is
    /// the water density of the thrust model. Fails on a bad thruster entry (the error's key is
    /// `vehicle_models.<model>.thrusters[<i>].<field>`) or when there is no thruster.
    /// A rank-deficient `T_a` is accepted here; see [`Self::check_full_rank`].
    pub fn from_assembly(assembly: &Assembly, rho: f64) -> Result<Self, PropulsionError> {
        let mut thrusters = Vec::new();
        let mut model_keys = Vec::new();
        for v in &assembly.vehicles {
            for (i, cfg) in v.thrusters.iter().enumerate() {
                let mkey = format!("vehicle_models.{}.thrusters", v.model);
                let key = format!("{mkey}[{i}]");
                let th = Thruster::from_config(&v.name, &v.pose, cfg, rho, &key)?;
                if thrusters.iter().any(|t: &Thruster| t.name == th.name) {
                    return Err(PropulsionError::InvalidThruster {
                        thruster: th.name.clone(),
                        key: format!("{key}.name"),
                        reason: format!("two thrusters are named `{}`", th.name),
                    });
                }
                thrusters.push(th);
                model_keys.push(mkey);
            }
        }
        if thrusters.is_empty() {
            return Err(PropulsionError::NoThrusters);
        }
        Ok(Self::from_parts(thrusters, model_keys))
    }

    /// From thrusters already placed in frame `O` (tests, custom layouts).
    pub fn from_thrusters(thrusters: Vec<Thruster>) -> Self {
        let keys = vec![String::new(); thrusters.len()];
        Self::from_parts(thrusters, keys)
    }

    fn from_parts(thrusters: Vec<Thruster>, model_keys: Vec<String>) -> Self {
        let matrix = allocation_matrix::allocation_matrix(&thrusters);
        let f_min = thrusters.iter().map(|t| t.min_thrust()).collect();
        let f_max = thrusters.iter().map(|t| t.max_thrust()).collect();
        Self { thrusters, matrix, f_min, f_max, model_keys }
    }

    /// The propulsion of a scenario's composed body (water density from its parameter file).
    /// Errors name the parameter file and the key. An explicit body has no thrusters: error.
    pub fn from_scenario(s: &Scenario) -> Result<Self, ConfigError> {
        match &s.body {
            Body::Composed { assembly, file, .. } => {
                Self::from_assembly(assembly, assembly.environment.rho).map_err(|e| match e {
                    PropulsionError::NoThrusters => ConfigError::new(file, "vehicle_models", e.to_string()),
                    e => e.into_config_error(file, ""),
                })
            }
            Body::Explicit(_) => Err(ConfigError::new(
                &s.source,
                "body.kind",
                "an explicit body has no thrusters: use kind = \"composed\" with a parameter file",
            )),
        }
    }

    /// Like [`Self::from_scenario`], and also refuses a rank-deficient `T_a`, naming the DOFs
    /// lost (key: the thruster tables of the vehicle models involved).
    pub fn from_scenario_full_rank(s: &Scenario) -> Result<Self, ConfigError> {
        let p = Self::from_scenario(s)?;
        if let Err(e) = p.check_full_rank() {
            let file = match &s.body {
                Body::Composed { file, .. } => file.clone(),
                Body::Explicit(_) => s.source.clone(),
            };
            let mut keys = p.model_keys.clone();
            keys.dedup();
            return Err(ConfigError::new(file, keys.join(", "), e.to_string()));
        }
        Ok(p)
    }

    /// Number of thrusters (columns of `T_a`).
    pub fn len(&self) -> usize {
        self.thrusters.len()
    }

    /// `true` without thrusters (never for a value built by [`Self::from_assembly`]).
    pub fn is_empty(&self) -> bool {
        self.thrusters.is_empty()
    }

    /// The thrusters in column order.
    pub fn thrusters(&self) -> &[Thruster] {
        &self.thrusters
    }

    /// Column names `<vehicle>.<thruster>`.
    pub fn names(&self) -> Vec<String> {
        self.thrusters.iter().map(|t| t.name.clone()).collect()
    }

    /// Column index of a thruster name.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.thrusters.iter().position(|t| t.name == name)
    }

    /// `T_a` (6 x N): `tau = T_a f`.
    pub fn matrix(&self) -> &AllocationMatrix {
        &self.matrix
    }

    /// Lower force limits (bollard thrust at `-n_max`), N, negative.
    pub fn f_min(&self) -> &[f64] {
        &self.f_min
    }

    /// Upper force limits (bollard thrust at `+n_max`), N.
    pub fn f_max(&self) -> &[f64] {
        &self.f_max
    }

    /// Numerical rank of `T_a`.
    pub fn rank(&self) -> usize {
        allocation_matrix::rank(&self.matrix)
    }

    /// `Ok` for rank 6, else the DOFs lost ([`PropulsionError::RankDeficient`]).
    pub fn check_full_rank(&self) -> Result<(), PropulsionError> {
        allocation_matrix::check_full_rank(&self.matrix)
    }

    /// The DOFs `T_a` can produce one at a time.
    pub fn spanned_dofs(&self) -> Vec<Dof> {
        allocation_matrix::spanned_dofs(&self.matrix)
    }

    /// Unweighted Moore-Penrose pseudo-inverse `T_a^+` (N x 6).
    pub fn pseudo_inverse(&self) -> PseudoInverse {
        allocation_matrix::pseudo_inverse(&self.matrix, None)
    }

    /// Attainable range of each DOF (X to N) with the others at zero, under the force limits.
    pub fn attainable(&self) -> [DofRange; 6] {
        attainable::attainable(&self.matrix, &self.f_min, &self.f_max)
    }

    /// Generalized force `tau = T_a f` (N, N m, body axes about `O`) of thrusts `f` (N, column
    /// order). Allocation-free.
    pub fn wrench(&self, f: &[f64]) -> Vector6 {
        let mut tau = Vector6::zeros();
        for (i, fi) in f.iter().enumerate().take(self.len()) {
            for k in 0..6 {
                tau[k] += self.matrix[(k, i)] * fi;
            }
        }
        tau
    }

    /// An allocator for this layout ([`Allocator::from_config`]).
    pub fn allocator(&self, cfg: &AllocationConfig) -> Result<Allocator, PropulsionError> {
        Allocator::from_config(self, cfg)
    }

    /// Resolve constant open-loop commands ([`ThrusterCommandConfig::resolve`]).
    pub fn commands(&self, cfg: &ThrusterCommandConfig) -> Result<ThrusterCommand, PropulsionError> {
        cfg.resolve(self)
    }

    /// Motor states (all shaft speeds 0) for the thrusters of this layout.
    pub fn thrust_state(&self) -> ThrusterState {
        ThrusterState {
            thrusters: self.thrusters.clone(),
            n: vec![0.0; self.len()],
            alpha: vec![1.0; self.len()],
            alpha_dt: f64::NAN,
            failed: vec![false; self.len()],
        }
    }
}

/// Shaft speeds of all thrusters with first-order motor lag `tau_m n_dot = n_cmd - n`.
#[derive(Debug, Clone)]
pub struct ThrusterState {
    thrusters: Vec<Thruster>,
    n: Vec<f64>,
    alpha: Vec<f64>,
    alpha_dt: f64,
    failed: Vec<bool>,
}

/// All `step*` methods index `n_cmd` / `f_cmd` / `v_cmd` and `f_out` by thruster: they panic if
/// a slice is shorter than the number of thrusters (a programming error, not user input).
impl ThrusterState {
    /// Mark thrusters failed (e.g. `Allocator::failed()`): a failed thruster's shaft stops at
    /// once and it gives no thrust.
    pub fn set_failed(&mut self, failed: &[bool]) {
        for (i, f) in failed.iter().enumerate().take(self.failed.len()) {
            self.failed[i] = *f;
            if *f {
                self.n[i] = 0.0;
            }
        }
    }

    /// Current shaft speeds, rev/s.
    pub fn shaft_speeds(&self) -> &[f64] {
        &self.n
    }

    /// Set all shaft speeds (rev/s; clipped to `+-n_max`).
    pub fn set_shaft_speeds(&mut self, n: &[f64]) {
        for (i, th) in self.thrusters.iter().enumerate() {
            self.n[i] = n[i].clamp(-th.model.max_shaft_speed, th.model.max_shaft_speed);
        }
    }

    fn update_alpha(&mut self, dt: f64) {
        if dt != self.alpha_dt {
            for (a, th) in self.alpha.iter_mut().zip(&self.thrusters) {
                *a = th.model.lag_factor(dt);
            }
            self.alpha_dt = dt;
        }
    }

    /// Advance over `dt` (s) towards the shaft-speed commands `n_cmd` (rev/s, clipped to
    /// `+-n_max`) with the exact discretisation `n += (1 - exp(-dt/tau_m)) (n_cmd - n)`, and write
    /// the actual thrusts (N) at the end of the step for body velocity `nu` and current
    /// `current_body` (body axes, m/s) into `f_out`. Allocation-free (the lag factor is cached
    /// per `dt`).
    pub fn step_shaft_speed(
        &mut self,
        n_cmd: &[f64],
        nu: &Vector6,
        current_body: &Vector3,
        dt: f64,
        f_out: &mut [f64],
    ) {
        self.update_alpha(dt);
        for (i, th) in self.thrusters.iter().enumerate() {
            let nmax = th.model.max_shaft_speed;
            let cmd = if self.failed[i] { 0.0 } else { n_cmd[i].clamp(-nmax, nmax) };
            self.n[i] += self.alpha[i] * (cmd - self.n[i]);
            f_out[i] = th.model.thrust(self.n[i], th.advance_speed(nu, current_body));
        }
    }

    /// Advance towards the thrust commands `f_cmd` (N): each is turned into a shaft-speed
    /// command by the inverse thrust model at the thruster's current advance speed, then as
    /// [`Self::step_shaft_speed`]. Allocation-free.
    pub fn step(&mut self, f_cmd: &[f64], nu: &Vector6, current_body: &Vector3, dt: f64, f_out: &mut [f64]) {
        self.update_alpha(dt);
        for (i, th) in self.thrusters.iter().enumerate() {
            let va = th.advance_speed(nu, current_body);
            let cmd = if self.failed[i] { 0.0 } else { th.model.shaft_speed_for_thrust(f_cmd[i], va) };
            self.n[i] += self.alpha[i] * (cmd - self.n[i]);
            f_out[i] = th.model.thrust(self.n[i], va);
        }
    }

    /// Advance towards voltage commands `v_cmd` (V, saturated to `+-V_max`; steady speed
    /// `n_max V / V_max`), as the paper's note: `V_d = f_f^-1(f_d)` is computed by the caller
    /// with [`ThrustModel::voltage_for_thrust`]. Thrusters without a voltage model get `n_cmd = 0`.
    pub fn step_voltage(&mut self, v_cmd: &[f64], nu: &Vector6, current_body: &Vector3, dt: f64, f_out: &mut [f64]) {
        self.update_alpha(dt);
        for (i, th) in self.thrusters.iter().enumerate() {
            let cmd = if self.failed[i] { 0.0 } else { th.model.shaft_speed_for_voltage(v_cmd[i]).unwrap_or(0.0) };
            self.n[i] += self.alpha[i] * (cmd - self.n[i]);
            f_out[i] = th.model.thrust(self.n[i], th.advance_speed(nu, current_body));
        }
    }
}
