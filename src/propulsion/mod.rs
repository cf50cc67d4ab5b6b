//! Propulsion: thrusters placed in frame `O`, the allocation matrix `T_a` generated from them
//! (paper eqs. 1.3-1.6), thruster physics (eqs. 1.7-1.8, motor lag, voltage model), thrust
//! allocation (pseudo-inverse, constrained box QP, thruster failures) and the attainable wrench.
//!
//! Wiring in a run:
//! ```no_run
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! use hauv::base::math::{Vector3, Vector6};
//! use hauv::propulsion::AllocationSettings;
//! let scenario = hauv::scenario::builtin_default()?;
//! let prop = &scenario.fleet().expect("a composed fleet").propulsion;   // thrusters, T_a, limits
//! let mut alloc = prop.allocator(&AllocationSettings::default())?;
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
pub mod error;
#[cfg(test)]
mod kernel_tests;
#[cfg(target_arch = "x86_64")]
mod motor_pairs;
pub mod settings;
pub mod thrust_model;
pub mod thruster;

use crate::base::dof::Dof;
use crate::base::math::{Vector3, Vector6};

pub use allocation::{AllocationReport, Allocator};
pub use allocation_matrix::{AllocationMatrix, PseudoInverse};
pub use attainable::DofRange;
pub use error::PropulsionError;
pub use settings::{
    AllocationMethod, AllocationSettings, CommandKind, DEFAULT_REGULARIZATION, FORCE_LIMIT_RELATIVE,
    SATURATION_SHAFT_FRACTION, ThrustMap, ThrusterCommand, ThrusterFailure, is_saturated,
};
pub(crate) use settings::{SaturationLimits, SaturationSet};
use thrust_model::ThrustKernel;
pub use thrust_model::{KtCurve, ThrustModel};
pub use thruster::Thruster;

/// All thrusters of a body with `T_a` and the force limits, built once at setup.
#[derive(Debug, Clone)]
pub struct Propulsion {
    thrusters: Vec<Thruster>,
    matrix: AllocationMatrix,
    f_min: Vec<f64>,
    f_max: Vec<f64>,
}

impl Propulsion {
    /// From thrusters already placed in frame `O`, in column order of `T_a`. Fails without a
    /// thruster or when two share a name.
    pub fn new(thrusters: Vec<Thruster>) -> Result<Self, PropulsionError> {
        if thrusters.is_empty() {
            return Err(PropulsionError::NoThrusters);
        }
        for (i, t) in thrusters.iter().enumerate() {
            if thrusters[..i].iter().any(|u| u.name == t.name) {
                return Err(PropulsionError::InvalidThruster {
                    thruster: t.name.clone(),
                    key: "name".into(),
                    reason: format!("two thrusters are named `{}`", t.name),
                });
            }
        }
        let matrix = allocation_matrix::allocation_matrix(&thrusters);
        let f_min = thrusters.iter().map(|t| t.min_thrust()).collect();
        let f_max = thrusters.iter().map(|t| t.max_thrust()).collect();
        Ok(Self { thrusters, matrix, f_min, f_max })
    }

    /// Number of thrusters (columns of `T_a`).
    pub fn len(&self) -> usize {
        self.thrusters.len()
    }

    /// `true` without thrusters (never for a value built by [`Self::new`]).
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
    pub fn pseudo_inverse(&self) -> Result<PseudoInverse, PropulsionError> {
        allocation_matrix::pseudo_inverse(&self.matrix, None)
    }

    /// Attainable range of each DOF (X to N) with the others at zero, under the force limits.
    pub fn attainable(&self) -> [DofRange; 6] {
        attainable::attainable(&self.matrix, &self.f_min, &self.f_max)
    }

    /// Attainable range of each DOF (X to N) with the others at zero when the body moves with
    /// velocity `nu` (body axes about `O`) through current `current_body` (m/s, body axes): the
    /// same LP as [`Self::attainable`] with each thruster's limits from its thrust model at its
    /// own advance speed ([`Thruster::limits_at`]; the thrust lost, or gained, with `J_a`).
    pub fn attainable_at(&self, nu: &Vector6, current_body: &Vector3) -> [DofRange; 6] {
        let (lo, hi): (Vec<f64>, Vec<f64>) = self.thrusters.iter().map(|t| t.limits_at(nu, current_body)).unzip();
        attainable::attainable(&self.matrix, &lo, &hi)
    }

    /// Generalized force `tau = T_a f` (N, N m, body axes about `O`) of thrusts `f` (N, column
    /// order). Allocation-free.
    #[inline]
    pub fn wrench(&self, f: &[f64]) -> Vector6 {
        columns_times(self.matrix.as_slice(), f)
    }

    /// The generalized force of the thrusters `columns` alone (a vehicle's own, about `O`) with
    /// thrusts `f` (N, the whole fleet's, column order): `sum_j T_a[:, j] f_j` over `j` in
    /// `columns`, each row summed in column order from 0.0. Allocation-free.
    ///
    /// # Panics
    /// When `columns` reaches past the layout or past `f`, or is reversed (`start > end`).
    #[inline]
    pub fn wrench_of(&self, columns: std::ops::Range<usize>, f: &[f64]) -> Vector6 {
        let storage = &self.matrix.as_slice()[6 * columns.start..6 * columns.end];
        columns_times(storage, &f[columns])
    }

    /// An allocator for this layout ([`Allocator::new`]).
    pub fn allocator(&self, settings: &AllocationSettings) -> Result<Allocator, PropulsionError> {
        Allocator::new(self, settings)
    }

    /// Motor states (all shaft speeds 0) for the thrusters of this layout.
    pub fn thrust_state(&self) -> ThrusterState {
        let kernels: Vec<MotorKernel> = self.thrusters.iter().map(MotorKernel::new).collect();
        #[cfg(target_arch = "x86_64")]
        let pairs = motor_pairs::MotorPairs::new(
            &kernels
                .iter()
                .map(|k| motor_pairs::Lane {
                    position: &k.position,
                    direction: &k.direction,
                    wake_fraction: k.wake_fraction,
                    thrust: &k.thrust,
                })
                .collect::<Vec<_>>(),
        );
        #[cfg(target_arch = "x86_64")]
        let bollard_pairs = motor_pairs::BollardPairs::new(&kernels.iter().map(|k| &k.thrust).collect::<Vec<_>>());
        ThrusterState {
            thrusters: self.thrusters.clone(),
            kernels,
            #[cfg(target_arch = "x86_64")]
            pairs,
            #[cfg(target_arch = "x86_64")]
            bollard_pairs,
            n: vec![0.0; self.len()],
            alpha: vec![1.0; self.len()],
            alpha_dt: f64::NAN,
            failed: vec![false; self.len()],
        }
    }
}

/// What the per-step loops of [`ThrusterState`] read of one thruster, packed: its placement and
/// wake fraction (for [`thrust_model::advance_speed`]) and its [`ThrustKernel`].
#[derive(Debug, Clone, Copy)]
struct MotorKernel {
    position: Vector3,
    direction: Vector3,
    wake_fraction: f64,
    thrust: ThrustKernel,
}

impl MotorKernel {
    fn new(t: &Thruster) -> Self {
        Self {
            position: t.position,
            direction: t.direction,
            wake_fraction: t.model.wake_fraction,
            thrust: ThrustKernel::new(&t.model),
        }
    }

    /// [`Thruster::advance_speed`], bit for bit.
    #[inline(always)]
    fn advance_speed(&self, nu: &Vector6, current_body: &Vector3) -> f64 {
        thrust_model::advance_speed(nu, current_body, &self.position, &self.direction, self.wake_fraction)
    }
}

/// Shaft speeds of all thrusters with first-order motor lag `tau_m n_dot = n_cmd - n`.
#[derive(Debug, Clone)]
pub struct ThrusterState {
    thrusters: Vec<Thruster>,
    /// One per thruster, from `thrusters` (which never change).
    kernels: Vec<MotorKernel>,
    /// The kernels in SIMD pairs (`None` when a `K_T` curve is not a short polynomial).
    #[cfg(target_arch = "x86_64")]
    pairs: Option<motor_pairs::MotorPairs>,
    /// The kernels' bollard maps in SIMD pairs (`None` when a constant is NaN).
    #[cfg(target_arch = "x86_64")]
    bollard_pairs: Option<motor_pairs::BollardPairs>,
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
        #[cfg(target_arch = "x86_64")]
        if let Some(p) = &mut self.pairs {
            p.set_failed(&self.failed);
        }
    }

    /// Current shaft speeds, rev/s.
    pub fn shaft_speeds(&self) -> &[f64] {
        &self.n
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
        let len = self.kernels.len();
        let (n_cmd, f_out) = (&n_cmd[..len], &mut f_out[..len]);
        // the thrusters two at a time where the CPU has the SIMD pairs, the rest one by one
        #[cfg(target_arch = "x86_64")]
        let done = self.pairs.as_ref().map_or(0, |p| p.step(&mut self.n, &self.alpha, n_cmd, nu, current_body, f_out));
        #[cfg(not(target_arch = "x86_64"))]
        let done = 0;
        if done == len {
            return;
        }
        let motors = self.kernels[done..].iter().zip(&self.thrusters[done..]).zip(self.n[done..].iter_mut());
        let lags = self.alpha[done..].iter().zip(&self.failed[done..]);
        for ((((k, th), n), (alpha, failed)), (cmd, f)) in
            motors.zip(lags).zip(n_cmd[done..].iter().zip(f_out[done..].iter_mut()))
        {
            let va = k.advance_speed(nu, current_body);
            *f = advance(k, th, n, *alpha, *failed, *cmd, va);
        }
    }

    /// Bollard shaft-speed commands (rev/s) for the thrust commands `f_cmd` (N): per thruster
    /// [`ThrustModel::shaft_speed_for_thrust`]`(f_cmd[i], 0.0)` bit for bit, with its constants
    /// computed once. The commands [`Self::step_shaft_speed`] takes under
    /// [`ThrustMap::Bollard`]. Allocation-free.
    pub(crate) fn bollard_shaft_speeds(&self, f_cmd: &[f64], n_cmd: &mut [f64]) {
        let len = self.kernels.len();
        let (f_cmd, n_cmd) = (&f_cmd[..len], &mut n_cmd[..len]);
        #[cfg(target_arch = "x86_64")]
        let done = self.bollard_pairs.as_ref().map_or(0, |p| p.map(f_cmd, n_cmd));
        #[cfg(not(target_arch = "x86_64"))]
        let done = 0;
        for ((n, f), k) in n_cmd[done..].iter_mut().zip(&f_cmd[done..]).zip(&self.kernels[done..]) {
            *n = k.thrust.bollard_shaft_speed(*f);
        }
    }

    /// Advance towards the thrust commands `f_cmd` (N): each is turned into a shaft-speed
    /// command by the inverse thrust model at the thruster's current advance speed, then as
    /// [`Self::step_shaft_speed`]. Allocation-free.
    pub fn step(&mut self, f_cmd: &[f64], nu: &Vector6, current_body: &Vector3, dt: f64, f_out: &mut [f64]) {
        self.update_alpha(dt);
        let len = self.kernels.len();
        let motors = self.kernels.iter().zip(&self.thrusters).zip(self.n.iter_mut());
        let lags = self.alpha.iter().zip(&self.failed);
        for ((((k, th), n), (alpha, failed)), (f_cmd, f)) in
            motors.zip(lags).zip(f_cmd[..len].iter().zip(f_out[..len].iter_mut()))
        {
            let va = k.advance_speed(nu, current_body);
            // `th.model.shaft_speed_for_thrust(f_cmd, va)`, on the kernel's constants if it can
            let n_cmd = if k.thrust.is_polynomial() {
                k.thrust.shaft_speed_for_thrust(*f_cmd, va)
            } else {
                th.model.shaft_speed_for_thrust(*f_cmd, va)
            };
            *f = advance(k, th, n, *alpha, *failed, n_cmd, va);
        }
    }
}

/// Advance one thruster's shaft speed `n` over a step towards the command `n_cmd` (rev/s,
/// clipped to `+-n_max`; 0 when failed) with the exact lag discretisation (factor `alpha`), and
/// return its thrust (N) at advance speed `va` (m/s).
#[inline(always)]
fn advance(k: &MotorKernel, th: &Thruster, n: &mut f64, alpha: f64, failed: bool, n_cmd: f64, va: f64) -> f64 {
    let nmax = k.thrust.max_shaft_speed;
    let cmd = if failed { 0.0 } else { n_cmd.clamp(-nmax, nmax) };
    *n += alpha * (cmd - *n);
    if k.thrust.is_polynomial() { k.thrust.thrust(*n, va) } else { th.model.thrust(*n, va) }
}

/// `sum_i column_i f_i` for the column-major `6 x N` storage `columns` and the thrusts `f` (the
/// first `min(N, f.len())`), each row summed over the columns in order from 0.0 (in SIMD pairs of
/// rows where the CPU has them).
#[inline]
fn columns_times(columns: &[f64], f: &[f64]) -> Vector6 {
    #[cfg(target_arch = "x86_64")]
    let tau = motor_pairs::wrench(columns, f);
    #[cfg(not(target_arch = "x86_64"))]
    let tau = {
        let mut tau = [0.0; 6];
        for (column, fi) in columns.chunks_exact(6).zip(f) {
            for k in 0..6 {
                tau[k] += column[k] * fi;
            }
        }
        tau
    };
    Vector6::from(tau)
}
