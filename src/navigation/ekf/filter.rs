//! The filter: prediction with the nominal model, sequential Joseph-form updates, and exact
//! replay of late measurements over a history window.

use nalgebra::Cholesky;

use crate::base::math::{Vector3, Vector6, Vector12};
use crate::model::BodyModel;
use crate::model::kinematics::euler_singular;
use crate::navigation::ekf::Matrix12;
use crate::navigation::ekf::history::{Entry, History, Slot, SlotStatus};
use crate::navigation::ekf::observation::{Observation, wrap_angle};
use crate::navigation::ekf::process::{ProcessNoise, PropagationFailure, TransitionJacobian, propagate};
use crate::navigation::ekf::update::{normalized_squared, update, update_in_place};

/// The estimation error `x_hat - x` of a 12-state estimate, the three Euler-angle errors wrapped
/// to `(-pi, pi]` (the one definition used by the filter's NEES, the run's metrics and the tests).
pub fn estimation_error(x_hat: &Vector12, x: &Vector12) -> Vector12 {
    let mut e = x_hat - x;
    for i in 3..6 {
        e[i] = wrap_angle(e[i]);
    }
    e
}

/// A chi-square innovation gate: an observation whose normalised innovation squared
/// `y^T S^-1 y` exceeds the threshold for its dimension is kept out of the estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate {
    nis_1: f64,
    nis_3: f64,
}

impl Gate {
    /// Thresholds for 1-component (depth) and 3-component observations; positive and finite.
    pub fn new(nis_1dof: f64, nis_3dof: f64) -> Result<Self, String> {
        for (name, v) in [("nis_1dof", nis_1dof), ("nis_3dof", nis_3dof)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("gate: {name} must be positive and finite, got {v}"));
            }
        }
        Ok(Self { nis_1: nis_1dof, nis_3: nis_3dof })
    }

    /// The 99.9 % gate: chi-square upper critical values 10.828 (1 degree of freedom) and
    /// 16.266 (3), from the table of the NIST/SEMATECH e-Handbook of Statistical Methods
    /// (sec. 1.3.6.7.4).
    pub fn chi2_999() -> Self {
        Self { nis_1: 10.828, nis_3: 16.266 }
    }

    /// The threshold for an observation of `dim` components.
    pub fn threshold(&self, dim: usize) -> f64 {
        if dim == 1 { self.nis_1 } else { self.nis_3 }
    }
}

/// Filter settings besides the model, the initial state and the process noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EkfSettings {
    /// The filter step, s (positive).
    pub dt: f64,
    /// How far back a late observation may be valid, s (at least `dt`): the history holds
    /// `round(window_s / dt) + 1` steps.
    pub window_s: f64,
    /// Time of step 0, s (the clock of `t_valid`).
    pub t0: f64,
    /// Observations stored per step (at least 1); a step that is full refuses more.
    pub obs_per_step: usize,
    /// The innovation gate, `None` (the default): every observation is applied.
    pub gate: Option<Gate>,
    /// How `F` is formed.
    pub jacobian: TransitionJacobian,
    /// Check that `P` is positive definite (an `L D L^T` factorisation, about 0.75k
    /// instructions) after every prediction and after every update with an ill-conditioned
    /// component (`R / S` below 1e-8, where round-off can break it; `update.rs`), and
    /// refuse the update (or the prediction) otherwise; the default. Off, only negative
    /// variances are refused: round-off of an ill-conditioned `P` (a sensor far more precise
    /// than the prior, `R / P` below about 1e-16) can then leave `P` indefinite unnoticed.
    pub check_definite: bool,
}

impl EkfSettings {
    /// `dt` and `window_s` with the defaults: `t0 = 0`, 16 observations per step, no gate,
    /// [`TransitionJacobian::MidpointAnalytic`], the definiteness check on.
    pub fn new(dt: f64, window_s: f64) -> Self {
        Self {
            dt,
            window_s,
            t0: 0.0,
            obs_per_step: 16,
            gate: None,
            jacobian: TransitionJacobian::MidpointAnalytic,
            check_definite: true,
        }
    }
}

/// Why a prediction was refused (the filter is left as it was).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PredictError {
    /// `tau` or the current has a non-finite entry.
    #[error("predict: {field} has a non-finite entry")]
    NonFiniteInput {
        /// `tau` or `current_ned`.
        field: &'static str,
    },
    /// The propagated state or covariance is not finite.
    #[error("predict: the propagated state or covariance is not finite")]
    Diverged,
    /// The propagated covariance is not positive definite (round-off of an ill-conditioned
    /// covariance; [`EkfSettings::check_definite`]), or a variance negative.
    #[error("predict: the propagated covariance is not positive definite")]
    NotPositiveDefinite,
    /// The propagated pitch is within [`crate::model::kinematics::EULER_SINGULARITY_MARGIN`]
    /// of +-90 deg, where the Euler-angle kinematics are singular.
    #[error("predict: pitch {theta} rad is at the Euler-angle singularity")]
    EulerSingular {
        /// The propagated pitch, rad.
        theta: f64,
    },
}

/// What [`Ekf::observe`] did with an observation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ObserveOutcome {
    /// Valid at the current step and applied.
    AppliedNow,
    /// Valid `steps_replayed` steps ago: inserted at that step, and the filter replayed from
    /// there to now.
    AppliedLate {
        /// Steps predicted again.
        steps_replayed: u64,
    },
    /// Refused by the gate (normalised innovation squared `nis` over the threshold). It stays
    /// stored at its step and is gated again whenever that step is replayed.
    Gated {
        /// `y^T S^-1 y`.
        nis: f64,
        /// Steps replayed (0 when valid now).
        steps_replayed: u64,
    },
    /// The innovation covariance was not positive definite, or the updated covariance not
    /// finite or not positive definite: not applied (kept stored, like a gated one).
    NotApplied {
        /// Steps replayed (0 when valid now).
        steps_replayed: u64,
    },
    /// Valid before the start of the history window: refused.
    TooOld {
        /// How long before the current step's time it was valid, s.
        age_s: f64,
    },
    /// Valid more than half a step after the current step: refused (predict first).
    FromFuture {
        /// How far ahead of the current step's time, s.
        ahead_s: f64,
    },
    /// Its step already holds `obs_per_step` observations: refused.
    StepFull,
    /// A prediction failed during the replay: the observation was taken out again and the
    /// filter restored to its state before the call.
    ReplayFailed(PredictError),
}

/// What [`Ekf::observe_batch`] did (the verdicts are in [`Ekf::counters`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BatchOutcome {
    /// Observations refused because their step was full.
    pub step_full: usize,
    /// Steps predicted again.
    pub steps_replayed: u64,
    /// The first prediction that failed in the replay of an observation observed one by one
    /// after the batch's replay failed (that observation was refused and the filter restored).
    pub replay_failed: Option<PredictError>,
}

/// Running counts of what the filter did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct EkfCounters {
    /// Successful [`Ekf::predict`] calls.
    pub predictions: u64,
    /// Observations applied at their own step on arrival.
    pub applied_now: u64,
    /// Late observations applied through a replay.
    pub applied_late: u64,
    /// Observations refused by the gate on arrival.
    pub gated: u64,
    /// Observations not applied for a numerical reason on arrival.
    pub not_applied: u64,
    /// Observations refused as older than the window.
    pub too_old: u64,
    /// Observations refused as from the future.
    pub from_future: u64,
    /// Observations refused because their step was full.
    pub step_full: u64,
    /// Replays run.
    pub replays: u64,
    /// Steps predicted again in all replays.
    pub replayed_steps: u64,
    /// Stored observations whose gate (or numerical) verdict changed in a replay.
    pub verdicts_changed: u64,
    /// Replays that failed (and were undone).
    pub replays_failed: u64,
}

/// A centralized extended Kalman filter of the combined body `x = [eta; nu]` (12 states).
///
/// - **Prediction** ([`Self::predict`]): the nominal [`BodyModel`] driven by the applied
///   generalized force `tau` and a known constant current, both held over the step; the state by
///   one classical RK4 step of [`BodyModel::state_derivative`] ([`super::rk4`], the same scheme,
///   stage for stage, as `crate::sim::integrator::rk4_step`, which this layer cannot import),
///   the covariance by `P = F P F^T + Q_d` ([`TransitionJacobian`], [`ProcessNoise`]), its upper
///   triangle computed and mirrored.
/// - **Update** ([`Self::observe`], [`Self::observe_batch`]): one update per observation (3
///   components, or 1 for depth), in order of arrival, each linearized at the estimate left by
///   the previous one; its components are processed one after the other on that one
///   linearization (the block update's `x` and `P` in exact arithmetic), each in the Joseph
///   form `P = (I - k h) P (I - k h)^T + r k k^T` (Bucy & Joseph 1968; Grewal & Andrews 2015,
///   sec. 5.4), exact for any gain, `P` mirrored to exact symmetry (`update.rs`). An update
///   whose covariance comes out non-finite or with a negative variance, or ill-conditioned
///   (`R / S` below 1e-8) and not positive definite, is refused, the filter staying as it was.
///   Every prediction checks its covariance is positive definite ([`EkfSettings::check_definite`]).
/// - **Late measurements**: the history ([`EkfSettings::window_s`]) keeps every step's prior,
///   input and observations. An observation valid at an earlier step is appended to that step's
///   observations, and the filter is re-run from that step's prior to now with the stored
///   inputs and observations, in their order: bit for bit what processing it on time (after the
///   other observations of its step) would have given. [`Self::observe_batch`] stores all the
///   late observations of a batch first and replays once. The cost is one prediction plus the
///   updates per step replayed: in the closed loop of `paper-trajectory-realistic` (two
///   vehicles' attitude and rate at 100 Hz, depth, DVL and USBL, the diagonal two-Minerva model)
///   the filter and the sensors take about 49k instructions per step, a USBL fix 0.11 s late
///   replaying 11 steps. An observation older than the window is refused
///   ([`ObserveOutcome::TooOld`], counted in [`EkfCounters::too_old`]).
/// - **Time**: the filter owns its clock, `t = t0 + k dt` at step `k`. An observation belongs
///   to the step nearest its `t_valid` (a time-alignment error of at most `dt / 2`).
///
/// Extension states (a current estimate, sensor biases) would be appended to `x` after `nu`,
/// with their own rows of `F` and `Q_d` in `predict` and columns of `H` in the observations;
/// this version estimates the body's 12 states only, the current being known.
#[derive(Debug, Clone)]
pub struct Ekf {
    model: BodyModel,
    noise: ProcessNoise,
    settings: EkfSettings,
    step: u64,
    x: Vector12,
    /// The covariance, `p[cur]`, and the buffer the next prediction or update forms its result
    /// in, `p[1 - cur]` (accepted by flipping `cur`: no copy in, out or back).
    p: [Matrix12; 2],
    /// Which of `p` holds the covariance (0 or 1).
    cur: usize,
    history: History,
    counters: EkfCounters,
    /// Step, slot and batch index of every observation [`Ekf::observe_batch`] stored for its
    /// replay.
    stored: Vec<(u64, usize, usize)>,
}

/// The covariance `p[cur]` to read and the other buffer to write.
#[inline]
fn split(p: &mut [Matrix12; 2], cur: usize) -> (&Matrix12, &mut Matrix12) {
    let [a, b] = p;
    if cur == 0 { (a, b) } else { (b, a) }
}

/// Largest history the filter will allocate, bytes.
const MAX_HISTORY_BYTES: usize = 1 << 30;

impl Ekf {
    /// A filter from the nominal `model`, the initial estimate `x0` with covariance `p0`
    /// (symmetric positive definite), the process noise, a history window `window_s` (s, at
    /// least `dt`) and the step `dt` (s); the other settings as [`EkfSettings::new`].
    pub fn new(
        model: BodyModel,
        x0: Vector12,
        p0: Matrix12,
        noise: ProcessNoise,
        window_s: f64,
        dt: f64,
    ) -> Result<Self, String> {
        Self::with_settings(model, x0, p0, noise, EkfSettings::new(dt, window_s))
    }

    /// A filter with explicit [`EkfSettings`]. Every check names the field at fault.
    pub fn with_settings(
        model: BodyModel,
        x0: Vector12,
        p0: Matrix12,
        noise: ProcessNoise,
        settings: EkfSettings,
    ) -> Result<Self, String> {
        let EkfSettings { dt, window_s, t0, obs_per_step, .. } = settings;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("ekf: dt must be positive and finite, got {dt} s"));
        }
        if !(window_s.is_finite() && window_s >= dt) {
            return Err(format!("ekf: window_s must be finite and at least dt = {dt} s, got {window_s} s"));
        }
        if !t0.is_finite() {
            return Err(format!("ekf: t0 must be finite, got {t0} s"));
        }
        if obs_per_step == 0 {
            return Err("ekf: obs_per_step must be at least 1, got 0".to_string());
        }
        for (i, v) in x0.iter().enumerate() {
            if !v.is_finite() {
                return Err(format!("ekf: x0[{i}] must be finite, got {v}"));
            }
        }
        if euler_singular(x0[4]) {
            return Err(format!("ekf: x0[4] (pitch) must be away from +-90 deg, got {} rad", x0[4]));
        }
        if !p0.iter().all(|v| v.is_finite()) {
            return Err("ekf: p0 has a non-finite entry".to_string());
        }
        let asym = (p0 - p0.transpose()).abs().max();
        if asym > 1e-12 * p0.abs().max() {
            return Err(format!("ekf: p0 must be symmetric, largest |P - P^T| = {asym:e}"));
        }
        if Cholesky::new(p0).is_none() {
            return Err("ekf: p0 must be positive definite (its Cholesky factorisation fails)".to_string());
        }
        let steps = (window_s / dt).round();
        let entry = std::mem::size_of::<Entry>();
        let slot = std::mem::size_of::<Slot>();
        let bytes = (steps + 1.0) * (entry as f64 + obs_per_step as f64 * slot as f64);
        if bytes > MAX_HISTORY_BYTES as f64 {
            return Err(format!(
                "ekf: window_s / dt x obs_per_step too large: {window_s} s / {dt} s x {obs_per_step} would need {:.0} MB of history (limit {} MB)",
                bytes / 1e6,
                MAX_HISTORY_BYTES / 1_000_000
            ));
        }
        let placeholder = Observation::depth(t0, Vector3::zeros(), 0.0, 1.0)?;
        let p0 = (p0 + p0.transpose()) * 0.5;
        let history = History::new(steps as usize + 1, obs_per_step, &x0, &p0, placeholder);
        Ok(Self {
            model,
            noise,
            settings,
            step: 0,
            x: x0,
            p: [p0; 2],
            cur: 0,
            history,
            counters: EkfCounters::default(),
            // a batch may carry late observations of several steps besides the current ones
            stored: Vec::with_capacity(4 * obs_per_step),
        })
    }

    /// The current estimate `x = [eta; nu]` (after the observations applied so far).
    pub fn state(&self) -> &Vector12 {
        &self.x
    }

    /// The current covariance `P` (symmetric).
    pub fn covariance(&self) -> &Matrix12 {
        &self.p[self.cur]
    }

    /// Time of the current step, s: `t0 + k dt`.
    pub fn time(&self) -> f64 {
        self.settings.t0 + self.step as f64 * self.settings.dt
    }

    /// Index `k` of the current step.
    pub fn step_index(&self) -> u64 {
        self.step
    }

    /// The settings.
    pub fn settings(&self) -> &EkfSettings {
        &self.settings
    }

    /// The nominal model.
    pub fn model(&self) -> &BodyModel {
        &self.model
    }

    /// The process noise.
    pub fn process_noise(&self) -> &ProcessNoise {
        &self.noise
    }

    /// Steps held in the history (`round(window_s / dt) + 1`).
    pub fn history_steps(&self) -> usize {
        self.history.capacity()
    }

    /// The running counts.
    pub fn counters(&self) -> &EkfCounters {
        &self.counters
    }

    /// Normalised estimation error squared `e^T P^-1 e`, `e = truth - x` with the three angle
    /// errors wrapped to `(-pi, pi]`; chi-square with 12 degrees of freedom for a consistent
    /// filter (Bar-Shalom, Li & Kirubarajan 2001, sec. 5.4.2). Err when `P` is not positive
    /// definite.
    pub fn nees(&self, truth: &Vector12) -> Result<f64, String> {
        let e = -estimation_error(&self.x, truth);
        normalized_squared(&self.p[self.cur], &e)
            .ok_or_else(|| "nees: the covariance is not positive definite".to_string())
    }

    /// Advance one step `dt` with the generalized force `tau` (N, N m, body axes, about `O`)
    /// and the constant current `current_ned` (m/s, NED; zeros for none) held over it.
    /// Allocation-free. On error nothing changes.
    pub fn predict(&mut self, tau: &Vector6, current_ned: &Vector3) -> Result<(), PredictError> {
        if !tau.iter().all(|v| v.is_finite()) {
            return Err(PredictError::NonFiniteInput { field: "tau" });
        }
        if !current_ned.iter().all(|v| v.is_finite()) {
            return Err(PredictError::NonFiniteInput { field: "current_ned" });
        }
        let s = &self.settings;
        let (p, p_next) = split(&mut self.p, self.cur);
        self.x = propagate(
            &self.model,
            &self.noise,
            s.jacobian,
            s.dt,
            &self.x,
            p,
            tau,
            current_ned,
            s.check_definite,
            p_next,
        )
        .map_err(predict_error)?;
        self.cur ^= 1;
        self.history.set_input(self.step, tau, current_ned);
        self.step += 1;
        self.history.begin(self.step, &self.x, &self.p[self.cur]);
        self.counters.predictions += 1;
        Ok(())
    }

    /// Apply `obs`: now if it is valid at the current step, else by insertion at its step and a
    /// replay (see the type). Allocation-free.
    pub fn observe(&mut self, obs: &Observation) -> ObserveOutcome {
        let now = self.time();
        let rel = round_positive((obs.t_valid() - self.settings.t0) / self.settings.dt);
        let k_now = self.step as f64;
        if rel > k_now {
            self.counters.from_future += 1;
            return ObserveOutcome::FromFuture { ahead_s: obs.t_valid() - now };
        }
        let back = k_now - rel;
        if rel < 0.0 || back > (self.history.capacity() - 1) as f64 {
            self.counters.too_old += 1;
            return ObserveOutcome::TooOld { age_s: now - obs.t_valid() };
        }
        let back = back as u64;
        let j = self.step - back;
        let Some(slot) = self.history.push(j, obs) else {
            self.counters.step_full += 1;
            return ObserveOutcome::StepFull;
        };
        let status = if back == 0 {
            let (p, p_next) = split(&mut self.p, self.cur);
            let (status, nis) =
                update(&mut self.x, p, p_next, obs, self.settings.gate.as_ref(), self.settings.check_definite);
            if status == SlotStatus::Applied {
                self.cur ^= 1;
            }
            self.history.set_verdict(j, slot, status, nis);
            (status, nis)
        } else {
            self.counters.replays += 1;
            self.counters.replayed_steps += back;
            let (x, p, changed) = (self.x, self.p[self.cur], self.counters.verdicts_changed);
            if let Err(e) = self.replay_from(j) {
                self.counters.replays_failed += 1;
                self.history.pop(j);
                // the stored priors after `j` are rewritten by replaying the inputs and
                // observations that gave them before the call: the same (successful)
                // arithmetic again, bit for bit; the estimate is restored from its copy
                if self.replay_from(j).is_err() {
                    self.counters.replays_failed += 1;
                }
                self.x = x;
                self.p[self.cur] = p;
                self.counters.verdicts_changed = changed;
                return ObserveOutcome::ReplayFailed(e);
            }
            let s = self.history.slot(j, slot);
            (s.status, s.nis)
        };
        match status.0 {
            SlotStatus::Applied if back == 0 => {
                self.counters.applied_now += 1;
                ObserveOutcome::AppliedNow
            }
            SlotStatus::Applied => {
                self.counters.applied_late += 1;
                ObserveOutcome::AppliedLate { steps_replayed: back }
            }
            SlotStatus::Gated => {
                self.counters.gated += 1;
                ObserveOutcome::Gated { nis: status.1, steps_replayed: back }
            }
            SlotStatus::Failed | SlotStatus::Pending => {
                self.counters.not_applied += 1;
                ObserveOutcome::NotApplied { steps_replayed: back }
            }
        }
    }

    /// Apply a batch of observations, as [`Self::observe`] on each in order would, with at most
    /// one replay: those valid at the current step are applied at once until the first late
    /// one; from then on every observation is stored at its step, and the filter replays once
    /// from the earliest. The estimate is bit for bit that of observing them one by one (each
    /// step's observations are applied in the same order), at the cost of one replay instead of
    /// one per late observation. Refusals (too old, from the future, step full) are counted as
    /// [`Self::observe`] counts them; each stored observation's verdict is counted once, as it
    /// stands after the replay (one by one, a verdict that a later late observation flips is
    /// counted as it was on arrival and the flip in [`EkfCounters::verdicts_changed`]). When
    /// the replay fails (counted in [`EkfCounters::replays_failed`]), the stored observations
    /// are taken out again, the filter restored, and they are observed one by one: the failing
    /// ones refused, the others applied, as observing them in order would have done
    /// ([`BatchOutcome::replay_failed`] holds the first failure). Allocation-free for batches
    /// of up to `4` [`EkfSettings::obs_per_step`] observations.
    pub fn observe_batch(&mut self, batch: &[Observation]) -> BatchOutcome {
        let mut out = BatchOutcome::default();
        self.stored.clear();
        let mut earliest: Option<u64> = None;
        for (index, obs) in batch.iter().enumerate() {
            let rel = round_positive((obs.t_valid() - self.settings.t0) / self.settings.dt);
            let k_now = self.step as f64;
            let on_time = rel == k_now;
            if on_time && earliest.is_none() {
                // nothing stored for a replay yet: applied now, exactly as observe does
                if self.observe(obs) == ObserveOutcome::StepFull {
                    out.step_full += 1;
                }
                continue;
            }
            if rel > k_now {
                self.counters.from_future += 1;
                continue;
            }
            let back = k_now - rel;
            if rel < 0.0 || back > (self.history.capacity() - 1) as f64 {
                self.counters.too_old += 1;
                continue;
            }
            let j = self.step - back as u64;
            let Some(slot) = self.history.push(j, obs) else {
                self.counters.step_full += 1;
                out.step_full += 1;
                continue;
            };
            self.stored.push((j, slot, index));
            earliest = Some(earliest.map_or(j, |e| e.min(j)));
        }
        let Some(j) = earliest else {
            return out;
        };
        let back = self.step - j;
        if back > 0 {
            self.counters.replays += 1;
            self.counters.replayed_steps += back;
            out.steps_replayed += back;
        }
        let (x, p, changed) = (self.x, self.p[self.cur], self.counters.verdicts_changed);
        if self.replay_from(j).is_err() {
            // take the stored ones out again, restore, and observe them one by one: exactly what
            // observe in order gives (the failing ones refused, the others applied)
            self.counters.replays_failed += 1;
            for &(step, _, _) in self.stored.iter().rev() {
                self.history.pop(step);
            }
            if self.replay_from(j).is_err() {
                self.counters.replays_failed += 1;
            }
            self.x = x;
            self.p[self.cur] = p;
            self.counters.verdicts_changed = changed;
            for k in 0..self.stored.len() {
                let obs = batch[self.stored[k].2];
                match self.observe(&obs) {
                    ObserveOutcome::ReplayFailed(e) => out.replay_failed = out.replay_failed.or(Some(e)),
                    ObserveOutcome::StepFull => out.step_full += 1,
                    ObserveOutcome::AppliedLate { steps_replayed }
                    | ObserveOutcome::Gated { steps_replayed, .. }
                    | ObserveOutcome::NotApplied { steps_replayed } => out.steps_replayed += steps_replayed,
                    _ => {}
                }
            }
            return out;
        }
        for k in 0..self.stored.len() {
            let (step, slot, _) = self.stored[k];
            let late = step < self.step;
            match self.history.slot(step, slot).status {
                SlotStatus::Applied if late => self.counters.applied_late += 1,
                SlotStatus::Applied => self.counters.applied_now += 1,
                SlotStatus::Gated => self.counters.gated += 1,
                SlotStatus::Failed | SlotStatus::Pending => self.counters.not_applied += 1,
            }
        }
        out
    }

    /// Re-run the filter from the prior of step `j` to the current step with the stored inputs
    /// and observations (a slot still pending, just inserted, has no verdict to change).
    fn replay_from(&mut self, j: u64) -> Result<(), PredictError> {
        let e = self.history.entry(j);
        let mut x = e.x;
        let mut p = e.p;
        self.apply_stored(j, &mut x, &mut p);
        for i in j..self.step {
            let e = self.history.entry(i);
            let (tau, current) = (e.tau, e.current);
            let (x1, p1) = self.propagate(&x, &p, &tau, &current)?;
            x = x1;
            p = p1;
            self.history.set_prior(i + 1, &x, &p);
            self.apply_stored(i + 1, &mut x, &mut p);
        }
        self.x = x;
        self.p[self.cur] = p;
        Ok(())
    }

    /// Apply the stored observations of step `step`, in order, to `(x, p)`.
    fn apply_stored(&mut self, step: u64, x: &mut Vector12, p: &mut Matrix12) {
        let (gate, check) = (self.settings.gate, self.settings.check_definite);
        for k in 0..self.history.entry(step).count {
            let s = *self.history.slot(step, k);
            let (status, nis) = update_in_place(x, p, &s.obs, gate.as_ref(), check);
            if status != s.status && s.status != SlotStatus::Pending {
                self.counters.verdicts_changed += 1;
            }
            self.history.set_verdict(step, k, status, nis);
        }
    }

    /// One prediction of `(x, p)` over `dt` with `(tau, current)` held.
    #[inline]
    fn propagate(
        &self,
        x: &Vector12,
        p: &Matrix12,
        tau: &Vector6,
        current: &Vector3,
    ) -> Result<(Vector12, Matrix12), PredictError> {
        let s = &self.settings;
        // NaN until written: an entry the propagation left unwritten would fail the checks
        // downstream instead of passing on a stale value
        let mut p1 = Matrix12::from_element(f64::NAN);
        let x1 = propagate(&self.model, &self.noise, s.jacobian, s.dt, x, p, tau, current, s.check_definite, &mut p1)
            .map_err(predict_error)?;
        Ok((x1, p1))
    }
}

/// `v.round()` (half away from zero), exactly, without the library call for `0 < v < 2^52`
/// (there `v as i64` truncates exactly and `v - t` is the exact fraction); the library's
/// otherwise (zero, negative, large or not finite).
#[inline(always)]
fn round_positive(v: f64) -> f64 {
    if v > 0.0 && v < 4_503_599_627_370_496.0 {
        let t = (v as i64) as f64;
        if v - t >= 0.5 { t + 1.0 } else { t }
    } else {
        v.round()
    }
}

/// The filter's error for a failed propagation.
fn predict_error(e: PropagationFailure) -> PredictError {
    match e {
        PropagationFailure::Diverged => PredictError::Diverged,
        PropagationFailure::NotPositiveDefinite => PredictError::NotPositiveDefinite,
        PropagationFailure::EulerSingular(theta) => PredictError::EulerSingular { theta },
    }
}

#[cfg(test)]
mod round_tests {
    use super::round_positive;

    #[test]
    fn round_positive_is_the_library_round_bit_for_bit() {
        let mut rng = crate::base::random::SplitMix64::new(13);
        let mut cases = vec![0.0, -0.0, 0.5, 1.5, 2.5, -0.5, -0.3, 0.49999999999999994, 4_503_599_627_370_495.5];
        cases.extend([4.5e15, 1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MIN_POSITIVE]);
        for _ in 0..10_000 {
            let e = rng.range(-20.0, 60.0);
            cases.push(rng.range(-1.0, 1.0) * 2f64.powf(e));
            cases.push(rng.range(0.0, 1e6).floor() + 0.5);
        }
        for v in cases {
            assert_eq!(round_positive(v).to_bits(), v.round().to_bits(), "{v}");
        }
    }
}
