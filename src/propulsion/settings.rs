//! Domain settings of the allocation and resolved open-loop thruster commands: plain values
//! indexed by thruster column, checked and built by the scenario layer from its files.

use crate::base::dof::Dof;
use crate::base::math::{Vector3, Vector6};
use crate::propulsion::Propulsion;

/// A thruster counts as saturated when its shaft speed is within 0.1% of `n_max`: the
/// first-order motor lag approaches a clipped command exponentially and never reaches it exactly,
/// so an equality test would never fire. Dimensionless fraction of `n_max`.
pub const SATURATION_SHAFT_FRACTION: f64 = 0.999;

/// An allocated or commanded force counts as "at a limit" within this relative distance of it
/// (round-off of the clip and of the box QP's active set).
pub const FORCE_LIMIT_RELATIVE: f64 = 1e-9;

/// The one definition of a saturated thruster: its shaft speed `shaft_speed` (rev/s) within
/// [`SATURATION_SHAFT_FRACTION`] of `max_shaft_speed`, or its commanded force `f_cmd` (N, non-zero)
/// at or beyond a bollard limit `f_min` / `f_max` (within [`FORCE_LIMIT_RELATIVE`]). A failed
/// thruster is not counted (the caller passes `failed`).
#[inline]
pub fn is_saturated(failed: bool, max_shaft_speed: f64, shaft_speed: f64, f_cmd: f64, f_min: f64, f_max: f64) -> bool {
    SaturationLimits::new(max_shaft_speed, f_min, f_max).is_saturated(failed, shaft_speed, f_cmd)
}

/// The thresholds [`is_saturated`] compares one thruster against, computed once (for a loop that
/// tests the same thruster every step): the test is [`is_saturated`]'s, bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SaturationLimits {
    shaft_speed: f64,
    f_max: f64,
    f_min: f64,
}

impl SaturationLimits {
    /// The thresholds of a thruster with shaft-speed limit `max_shaft_speed` (rev/s) and bollard
    /// limits `f_min`, `f_max` (N).
    #[inline]
    pub fn new(max_shaft_speed: f64, f_min: f64, f_max: f64) -> Self {
        Self {
            shaft_speed: SATURATION_SHAFT_FRACTION * max_shaft_speed,
            f_max: f_max * (1.0 - FORCE_LIMIT_RELATIVE),
            f_min: f_min * (1.0 - FORCE_LIMIT_RELATIVE),
        }
    }

    /// [`is_saturated`] at shaft speed `shaft_speed` (rev/s) and commanded force `f_cmd` (N).
    #[inline]
    pub fn is_saturated(&self, failed: bool, shaft_speed: f64, f_cmd: f64) -> bool {
        // (`&` and `|`: every comparison is made, without branches)
        let n_sat = shaft_speed.abs() >= self.shaft_speed;
        let f_sat = (f_cmd != 0.0) & ((f_cmd >= self.f_max) | (f_cmd <= self.f_min));
        !failed & (n_sat | f_sat)
    }
}

/// How the controller turns a thrust demand into a shaft-speed command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ThrustMap {
    /// The static bollard curve `n = sign(f) sqrt(|f| / (theta K_T(0) rho D^4))`, as a DP system's
    /// thrust-to-rpm map: the plant's thrust then falls off with the advance ratio, a real
    /// disturbance the feedback must handle.
    #[default]
    Bollard,
    /// The exact inverse of eq. 1.7 at the thruster's current advance speed (an ideal thruster
    /// controller that knows `V_a`).
    Advance,
}

/// Allocation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AllocationMethod {
    /// The paper's method: `f = clip(T_a^+ tau_d)` with the (weighted) Moore-Penrose inverse.
    #[default]
    PseudoInverse,
    /// `min ||T_a f - tau_d||_Q^2 + r ||f||_W^2` subject to `f_min <= f <= f_max` (box QP).
    Constrained,
}

/// One thruster failure: from `time` on, thruster column `thruster` gives no thrust.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ThrusterFailure {
    /// Column index of the thruster in `T_a`.
    pub thruster: usize,
    /// Time of the failure, s (>= 0; 0: failed from the start).
    pub time: f64,
}

/// How to allocate: the method and its weights, by thruster column.
#[derive(Debug, Clone, PartialEq)]
pub struct AllocationSettings {
    /// Method.
    pub method: AllocationMethod,
    /// Thruster weights `W_i` (> 0) in column order; `None`: all 1. Larger means "use this
    /// thruster less".
    pub weights: Option<Vec<f64>>,
    /// `Q` diagonal: weights of the wrench error in X, Y, Z, K, M, N (>= 0; units 1/N^2 and
    /// 1/(N m)^2).
    pub dof_weights: [f64; 6],
    /// Scale `r` of the thrust penalty `r ||f||_W^2` (constrained method), 1/N^2 (> 0).
    pub regularization: f64,
    /// DOFs that must stay producible; if a failure leaves one of them outside the range of
    /// `T_a`, allocation reports which.
    pub controlled_dofs: Vec<Dof>,
    /// Thruster failures.
    pub failures: Vec<ThrusterFailure>,
}

/// Default of [`AllocationSettings::regularization`], 1/N^2: small enough that a feasible demand
/// is reproduced to well below 1 N, large enough to keep the QP Hessian well conditioned.
pub const DEFAULT_REGULARIZATION: f64 = 1e-6;

impl Default for AllocationSettings {
    fn default() -> Self {
        Self {
            method: AllocationMethod::PseudoInverse,
            weights: None,
            dof_weights: [1.0; 6],
            regularization: DEFAULT_REGULARIZATION,
            controlled_dofs: Dof::ALL.to_vec(),
            failures: Vec::new(),
        }
    }
}

impl AllocationSettings {
    /// The default settings with another method.
    pub fn with_method(method: AllocationMethod) -> Self {
        Self { method, ..Self::default() }
    }
}

/// Kind of an open-loop thruster command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandKind {
    /// Thrust, N (clipped to the bollard limits `[f_min, f_max]`).
    Force,
    /// Shaft speed `n`, rev/s (clipped to `+-n_max`; thrust from eq. 1.7 at the current `J_a`).
    ShaftSpeed,
    /// Motor voltage, V (clipped to `+-V_max`; `n = n_max V / V_max`, thrust from eq. 1.7).
    Voltage,
}

/// Resolved constant thruster commands (one value per column of `T_a`).
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterCommand {
    kind: CommandKind,
    values: Vec<f64>,
    /// What the thruster is driven with: the force (N) for [`CommandKind::Force`], the shaft
    /// speed (rev/s, clipped to `+-n_max`) otherwise; a voltage is turned into its steady shaft
    /// speed `n_max sat(V / V_max)` once, here.
    drive: Vec<f64>,
}

impl ThrusterCommand {
    /// Commands of `kind` with one value per thruster of `prop` (N, rev/s or V). Errors name the
    /// first thruster whose value is not finite, or that gets a non-zero voltage without a
    /// voltage model (`max_voltage`).
    pub fn new(prop: &Propulsion, kind: CommandKind, values: Vec<f64>) -> Result<Self, String> {
        if values.len() != prop.len() {
            return Err(format!("{} values for {} thrusters", values.len(), prop.len()));
        }
        let mut drive = Vec::with_capacity(values.len());
        for (i, (th, v)) in prop.thrusters().iter().zip(&values).enumerate() {
            if !v.is_finite() {
                return Err(format!("value for `{}` must be a finite number, got {v}", th.name));
            }
            drive.push(match kind {
                CommandKind::Force => v.clamp(prop.f_min()[i], prop.f_max()[i]),
                CommandKind::ShaftSpeed => v.clamp(-th.model.max_shaft_speed, th.model.max_shaft_speed),
                CommandKind::Voltage => match th.model.shaft_speed_for_voltage(*v) {
                    Some(n) => n,
                    None if *v == 0.0 => 0.0,
                    None => {
                        return Err(format!(
                            "voltage commands need `max_voltage` in the thruster table of `{}` (parameter file)",
                            th.name
                        ));
                    }
                },
            });
        }
        Ok(Self { kind, values, drive })
    }

    /// What the values are.
    pub fn kind(&self) -> CommandKind {
        self.kind
    }

    /// The commanded values as given (N, rev/s or V by [`Self::kind`]), column order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Shaft speed that thruster `i` is driven at, rev/s (0 for a force command).
    pub fn shaft_speed(&self, i: usize) -> f64 {
        match self.kind {
            CommandKind::Force => 0.0,
            CommandKind::ShaftSpeed | CommandKind::Voltage => self.drive[i],
        }
    }

    /// Actual thrusts (N, written to `f_out`, saturated) and the generalized force
    /// `tau = T_a f` (N, N m, body axes about `O`) at body velocity `nu` and current
    /// `current_body` (m/s, body axes). Quasi-static: no motor lag. Allocation-free.
    pub fn apply(&self, prop: &Propulsion, nu: &Vector6, current_body: &Vector3, f_out: &mut [f64]) -> Vector6 {
        for (i, th) in prop.thrusters().iter().enumerate() {
            f_out[i] = match self.kind {
                CommandKind::Force => self.drive[i],
                CommandKind::ShaftSpeed | CommandKind::Voltage => {
                    th.model.thrust(self.drive[i], th.advance_speed(nu, current_body))
                }
            };
        }
        prop.wrench(f_out)
    }
}

/// [`SaturationLimits`] of every thruster of a layout, for the per-step flags of all of them.
#[derive(Debug, Clone)]
pub(crate) struct SaturationSet {
    limits: Vec<SaturationLimits>,
    /// `limits` of the thrusters `2p`, `2p + 1` in lanes: `[shaft_speed, f_max, f_min][lane]`.
    #[cfg(target_arch = "x86_64")]
    pairs: Vec<[[f64; 2]; 3]>,
}

impl SaturationSet {
    /// The limits of each of `limits` (column order).
    pub fn new(limits: Vec<SaturationLimits>) -> Self {
        #[cfg(target_arch = "x86_64")]
        let pairs = limits
            .chunks_exact(2)
            .map(|l| [[l[0].shaft_speed, l[1].shaft_speed], [l[0].f_max, l[1].f_max], [l[0].f_min, l[1].f_min]])
            .collect();
        Self {
            limits,
            #[cfg(target_arch = "x86_64")]
            pairs,
        }
    }

    /// `out[i] = limits[i].is_saturated(failed[i], shaft_speed[i], f_cmd[i])` for every thruster
    /// (two at a time in SSE2 lanes on x86_64, the same comparisons). Panics if a slice is shorter
    /// than the number of thrusters.
    #[inline]
    pub fn flags(&self, failed: &[bool], shaft_speed: &[f64], f_cmd: &[f64], out: &mut [bool]) {
        let n = self.limits.len();
        let (failed, shaft_speed, f_cmd, out) = (&failed[..n], &shaft_speed[..n], &f_cmd[..n], &mut out[..n]);
        #[cfg(target_arch = "x86_64")]
        let done = {
            /// # Safety
            /// The CPU must support SSE2 (every x86_64 CPU does).
            #[target_feature(enable = "sse2")]
            #[inline]
            unsafe fn sse2(pairs: &[[[f64; 2]; 3]], failed: &[bool], n: &[f64], f: &[f64], out: &mut [bool]) {
                use std::arch::x86_64::{
                    _mm_and_pd, _mm_andnot_pd, _mm_cmpge_pd, _mm_cmple_pd, _mm_cmpneq_pd, _mm_loadu_pd,
                    _mm_movemask_pd, _mm_or_pd, _mm_set1_pd, _mm_setzero_pd,
                };
                let (sign_bit, zero) = (_mm_set1_pd(-0.0), _mm_setzero_pd());
                let lanes =
                    failed.chunks_exact(2).zip(n.chunks_exact(2)).zip(f.chunks_exact(2).zip(out.chunks_exact_mut(2)));
                for (p, ((failed, n), (f, out))) in pairs.iter().zip(lanes) {
                    // SAFETY (all loads): each array or chunk holds two f64; unaligned
                    let ld = |a: &[f64]| {
                        assert!(a.len() >= 2);
                        unsafe { _mm_loadu_pd(a.as_ptr()) }
                    };
                    let (n, f) = (ld(n), ld(f));
                    let n_sat = _mm_cmpge_pd(_mm_andnot_pd(sign_bit, n), ld(&p[0]));
                    let f_sat = _mm_and_pd(
                        _mm_cmpneq_pd(f, zero),
                        _mm_or_pd(_mm_cmpge_pd(f, ld(&p[1])), _mm_cmple_pd(f, ld(&p[2]))),
                    );
                    let bits = _mm_movemask_pd(_mm_or_pd(n_sat, f_sat));
                    out[0] = !failed[0] & (bits & 1 != 0);
                    out[1] = !failed[1] & (bits & 2 != 0);
                }
            }
            // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
            unsafe { sse2(&self.pairs, failed, shaft_speed, f_cmd, out) };
            2 * self.pairs.len()
        };
        #[cfg(not(target_arch = "x86_64"))]
        let done = 0;
        for i in done..n {
            out[i] = self.limits[i].is_saturated(failed[i], shaft_speed[i], f_cmd[i]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturation_limits_test_as_is_saturated_writes_it() {
        let direct = |failed: bool, nmax: f64, n: f64, f: f64, lo: f64, hi: f64| {
            let n_sat = n.abs() >= SATURATION_SHAFT_FRACTION * nmax;
            let f_sat = f != 0.0 && (f >= hi * (1.0 - FORCE_LIMIT_RELATIVE) || f <= lo * (1.0 - FORCE_LIMIT_RELATIVE));
            !failed && (n_sat || f_sat)
        };
        let speeds = [0.0, -0.0, 34.9, 34.965, 35.0, -35.0, 40.0, f64::NAN];
        let forces = [0.0, -0.0, 100.0, 507.9999995, 508.0, -234.0, -233.99999977, 1e9, f64::NAN, f64::INFINITY];
        for failed in [false, true] {
            for &n in &speeds {
                for &f in &forces {
                    let l = SaturationLimits::new(35.0, -234.0, 508.0);
                    assert_eq!(l.is_saturated(failed, n, f), direct(failed, 35.0, n, f, -234.0, 508.0), "{n} {f}");
                    assert_eq!(
                        is_saturated(failed, 35.0, n, f, -234.0, 508.0),
                        direct(failed, 35.0, n, f, -234.0, 508.0)
                    );
                }
            }
        }
        // the set's flags, thrusters in pairs and alone, every combination of the values above
        for count in 1..=5 {
            let limits: Vec<_> = (0..count).map(|i| SaturationLimits::new(35.0 - i as f64, -234.0, 508.0)).collect();
            let set = SaturationSet::new(limits.clone());
            for k in 0..(2 * speeds.len() * forces.len()) {
                let failed: Vec<bool> = (0..count).map(|i| (k + i) % 7 == 0).collect();
                let n: Vec<f64> = (0..count).map(|i| speeds[(k + 3 * i) % speeds.len()]).collect();
                let f: Vec<f64> = (0..count).map(|i| forces[(k / 2 + i) % forces.len()]).collect();
                let mut out = vec![false; count];
                set.flags(&failed, &n, &f, &mut out);
                for i in 0..count {
                    assert_eq!(out[i], limits[i].is_saturated(failed[i], n[i], f[i]), "{count} thrusters, {k}, {i}");
                }
            }
        }
    }
}
