//! Thrust allocation `tau_d -> f` under asymmetric thruster limits and thruster failures.
//!
//! - [`AllocationMethod::PseudoInverse`] (the paper): `f = clip(T^+_W tau_d)` with the weighted
//!   Moore-Penrose inverse `T^+_W = W^-1 T^T (T W^-1 T^T)^-1`, precomputed once per
//!   configuration, then clipped to each thruster's `[f_min, f_max]`.
//! - [`AllocationMethod::Constrained`]: `minimise ||T f - tau_d||_Q^2 + r ||f||_W^2` subject to
//!   `f_min <= f <= f_max`, an active-set box QP ([`BoxQp`]) whose Hessian
//!   `T^T Q T + r W` is formed once per configuration; warm-started from the last solve.
//! - Controlled DOFs ([`AllocationSettings::controlled_dofs`], default all six): the others are
//!   left free (passive, e.g. roll and pitch): their rows are dropped from the pseudo-inverse and
//!   from `Q`; [`AllocationReport::unachieved`] still reports all six rows.
//! - Failures: at the first call with `t >= time` of a failure, the thruster's column is dropped
//!   (its limits become `[0, 0]`), the pseudo-inverse and the QP Hessian are rebuilt once, and the
//!   controlled DOFs are checked against the range of the remaining `T_a`.
//!
//! [`Allocator::allocate`] does not touch the heap, except at a failure event.

use crate::base::dof::Dof;
use crate::base::math::Vector6;
use crate::propulsion::Propulsion;
use crate::propulsion::allocation_matrix::{AllocationMatrix, PseudoInverse, lost_dofs, pseudo_inverse};
use crate::propulsion::box_qp::BoxQp;
use crate::propulsion::error::PropulsionError;
use crate::propulsion::settings::{AllocationMethod, AllocationSettings};

/// What one allocation achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocationReport {
    /// The part of the demand not produced: `tau_d - T_a f` (N, N m).
    pub unachieved: Vector6,
    /// Number of (working) thrusters whose allocated force is at a limit: the allocator's own
    /// view of its answer; the loop's saturation of a thruster is [`crate::propulsion::is_saturated`].
    pub at_limit: usize,
    /// Active-set iterations (constrained method; 0 for the pseudo-inverse).
    pub iterations: usize,
}

/// A configured allocator for one [`Propulsion`] layout.
#[derive(Debug, Clone)]
pub struct Allocator {
    method: AllocationMethod,
    names: Vec<String>,
    /// `T_a` with the columns of failed thrusters zeroed.
    t: AllocationMatrix,
    f_min: Vec<f64>,
    f_max: Vec<f64>,
    weights: Vec<f64>,
    dof_weights: Vector6,
    regularization: f64,
    controlled: Vec<Dof>,
    /// `(time, thruster index)` sorted by time.
    failures: Vec<(f64, usize)>,
    next_failure: usize,
    failed: Vec<bool>,
    pinv: PseudoInverse,
    /// `pinv` as [`RowPairs`], for the per-step product.
    pinv_pairs: RowPairs,
    /// `[lo, hi]` in use per thruster (`[0, 0]` for failed ones), as the allocation clips.
    limits: Vec<[f64; 2]>,
    /// `limits` and `failed` of the thrusters `2p`, `2p + 1` in lanes (x86_64 SIMD clip).
    #[cfg(target_arch = "x86_64")]
    limit_pairs: Vec<LimitPair>,
    /// Every `lo <= hi` (else `f64::clamp` panics, so the clip keeps to the scalar path).
    limits_ordered: bool,
    /// `T^T Q`, row-major `n x 6`.
    tq: Vec<f64>,
    c: Vec<f64>,
    qp: BoxQp,
    /// `K = (T^T Q T + r W)^-1 T^T Q` (`n x 6`) as [`RowPairs`]: the unconstrained minimiser `K tau_d`,
    /// which is the constrained one whenever it lies inside the box (no QP iteration needed).
    k_unc: RowPairs,
}

/// The rows of an `n x 6` matrix two at a time: pair `p` holds rows `2p` and `2p + 1` as
/// `[k][lane]` (the second lane of the last pair is zero for an odd `n`), so that
/// [`paired_products`] runs two rows in the two lanes of one SIMD register.
type RowPairs = Vec<[[f64; 2]; 6]>;

/// [`RowPairs`] of the `n x 6` matrix whose entry `(i, k)` is `m(i, k)`.
fn row_pairs(n: usize, m: impl Fn(usize, usize) -> f64) -> RowPairs {
    (0..n.div_ceil(2))
        .map(|p| std::array::from_fn(|k| std::array::from_fn(|l| if 2 * p + l < n { m(2 * p + l, k) } else { 0.0 })))
        .collect()
}

/// `out = M tau` for the matrix `M` of `pairs` (`out.len()` rows), each entry summed
/// `((0.0 + m_i0 tau_0) + m_i1 tau_1) + ...`, as `let mut s = 0.0; for k in 0..6 { s += m[(i, k)]
/// * tau[k] }` sums it.
#[inline]
fn paired_products(pairs: &[[[f64; 2]; 6]], tau: &Vector6, out: &mut [f64]) {
    let t: [f64; 6] = (*tau).into();
    let product = |p: &[[f64; 2]; 6]| {
        let mut s = [0.0f64; 2];
        for k in 0..6 {
            s[0] += p[k][0] * t[k];
            s[1] += p[k][1] * t[k];
        }
        s
    };
    let full = out.len() / 2;
    let mut rows = out.chunks_exact_mut(2);
    for (p, o) in pairs.iter().zip(&mut rows) {
        let s = product(p);
        o[0] = s[0];
        o[1] = s[1];
    }
    if let ([o], Some(p)) = (rows.into_remainder(), pairs.get(full)) {
        *o = product(p)[0];
    }
}

/// `tau - T f` for the column-major `6 x N` matrix `columns` (column i is `[6 i, 6 i + 6)` of
/// its storage), taken one column at a time from `tau`, `u[k] -= t_ki f_i` for i in order (rows
/// in pairs, in the two lanes of SSE2 vectors, on x86_64).
#[inline]
fn residual(columns: &[f64], f: &[f64], tau: &Vector6) -> Vector6 {
    #[cfg(target_arch = "x86_64")]
    {
        /// # Safety
        /// The CPU must support SSE2 (every x86_64 CPU does).
        #[target_feature(enable = "sse2")]
        #[inline]
        unsafe fn sse2(columns: &[f64], f: &[f64], tau: &[f64; 6]) -> [f64; 6] {
            use std::arch::x86_64::{_mm_loadu_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd, _mm_sub_pd};
            // SAFETY (all loads): each slice holds at least two f64; unaligned
            let ld = |a: &[f64]| unsafe { _mm_loadu_pd(a[..2].as_ptr()) };
            let mut u = [ld(&tau[0..]), ld(&tau[2..]), ld(&tau[4..])];
            for (column, fi) in columns.chunks_exact(6).zip(f) {
                let fi = _mm_set1_pd(*fi);
                for (r, u) in u.iter_mut().enumerate() {
                    *u = _mm_sub_pd(*u, _mm_mul_pd(ld(&column[2 * r..]), fi));
                }
            }
            let mut out = [0.0; 6];
            for (r, u) in u.into_iter().enumerate() {
                // SAFETY: `out[2 r..]` holds two f64; unaligned store
                unsafe { _mm_storeu_pd(out[2 * r..].as_mut_ptr(), u) };
            }
            out
        }
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
        Vector6::from(unsafe { sse2(columns, f, &(*tau).into()) })
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut u: [f64; 6] = (*tau).into();
        for (column, fi) in columns.chunks_exact(6).zip(f) {
            for k in 0..6 {
                u[k] -= column[k] * fi;
            }
        }
        Vector6::from(u)
    }
}

/// The clip limits of two thrusters in lanes (see [`clip_pairs`]).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
struct LimitPair {
    lo: [f64; 2],
    hi: [f64; 2],
    /// All ones in the lane of a failed thruster, else zero.
    failed: [f64; 2],
}

/// The pseudo-inverse allocation of the thrusters in full pairs: `f = clamp(M tau, lo, hi)` for
/// the matrix of `pairs`, each product summed as [`paired_products`] sums it, two rows in the
/// two lanes of SSE2 vectors, and the count of working thrusters whose product was outside its
/// limits. Every `lo <= hi` (then `f64::clamp(s, lo, hi)` is `minpd(hi, maxpd(lo, s))`: `s < lo`
/// gives lo, then `s > hi` gives hi, a NaN passes). Returns `(thrusters done, count)`.
#[cfg(target_arch = "x86_64")]
#[inline]
fn clip_pairs(pairs: &[[[f64; 2]; 6]], limits: &[LimitPair], tau: &Vector6, f_out: &mut [f64]) -> (usize, usize) {
    /// # Safety
    /// The CPU must support SSE2 (every x86_64 CPU does).
    #[target_feature(enable = "sse2")]
    #[inline]
    unsafe fn sse2(pairs: &[[[f64; 2]; 6]], limits: &[LimitPair], tau: &Vector6, f_out: &mut [f64]) -> (usize, usize) {
        use std::arch::x86_64::{
            _mm_add_pd, _mm_andnot_pd, _mm_cmpgt_pd, _mm_cmplt_pd, _mm_loadu_pd, _mm_max_pd, _mm_min_pd,
            _mm_movemask_pd, _mm_mul_pd, _mm_or_pd, _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd,
        };
        let t: [_; 6] = std::array::from_fn(|k| _mm_set1_pd(tau[k]));
        let (mut done, mut count) = (0, 0);
        for ((p, l), out) in pairs.iter().zip(limits).zip(f_out.chunks_exact_mut(2)) {
            // SAFETY (all loads and the store): each array or chunk holds two f64; unaligned
            let ld = |a: &[f64; 2]| unsafe { _mm_loadu_pd(a.as_ptr()) };
            let mut s = _mm_setzero_pd();
            for k in 0..6 {
                s = _mm_add_pd(s, _mm_mul_pd(ld(&p[k]), t[k]));
            }
            let (lo, hi) = (ld(&l.lo), ld(&l.hi));
            let outside = _mm_andnot_pd(ld(&l.failed), _mm_or_pd(_mm_cmpgt_pd(s, hi), _mm_cmplt_pd(s, lo)));
            let bits = _mm_movemask_pd(outside);
            count += (bits & 1) as usize + (bits >> 1 & 1) as usize;
            unsafe { _mm_storeu_pd(out.as_mut_ptr(), _mm_min_pd(hi, _mm_max_pd(lo, s))) };
            done += 2;
        }
        (done, count)
    }
    // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
    unsafe { sse2(pairs, limits, tau, f_out) }
}

impl Allocator {
    /// Build from settings, checking their values. Failures at `time <= 0` are applied at once.
    /// Errors: bad weights or failure entries, or controlled DOFs that the thrusters cannot span.
    pub fn new(prop: &Propulsion, cfg: &AllocationSettings) -> Result<Self, PropulsionError> {
        let names = prop.names();
        let n = names.len();
        if n == 0 {
            return Err(PropulsionError::NoThrusters);
        }
        let weights = match &cfg.weights {
            Some(w) if w.len() != n => {
                return Err(PropulsionError::InvalidConfig {
                    key: "weights".into(),
                    reason: format!("has {} values but there are {n} thrusters", w.len()),
                });
            }
            Some(w) => w.clone(),
            None => vec![1.0; n],
        };
        if let Some(i) = weights.iter().position(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(PropulsionError::InvalidConfig {
                key: "weights".into(),
                reason: format!("weight of `{}` must be > 0, got {}", names[i], weights[i]),
            });
        }
        for (i, q) in cfg.dof_weights.iter().enumerate() {
            if !q.is_finite() || *q < 0.0 {
                return Err(PropulsionError::InvalidConfig {
                    key: format!("dof_weights[{i}]"),
                    reason: format!("must be a finite number >= 0, got {q}"),
                });
            }
        }
        let r = cfg.regularization;
        if !r.is_finite() || r <= 0.0 {
            return Err(PropulsionError::InvalidConfig {
                key: "regularization".into(),
                reason: format!("must be > 0 (e.g. 1e-6), got {r}"),
            });
        }
        let mut failures = Vec::with_capacity(cfg.failures.len());
        for (k, f) in cfg.failures.iter().enumerate() {
            if f.thruster >= n {
                return Err(PropulsionError::InvalidConfig {
                    key: format!("failures[{k}].thruster"),
                    reason: format!("thruster index {} out of range (0..{n})", f.thruster),
                });
            }
            if !f.time.is_finite() || f.time < 0.0 {
                return Err(PropulsionError::InvalidConfig {
                    key: format!("failures[{k}].time"),
                    reason: format!("must be a finite time >= 0 s, got {}", f.time),
                });
            }
            failures.push((f.time, f.thruster));
        }
        failures.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut controlled = cfg.controlled_dofs.clone();
        controlled.sort();
        controlled.dedup();
        let mut a = Self {
            method: cfg.method,
            names,
            t: prop.matrix().clone(),
            f_min: prop.f_min().to_vec(),
            f_max: prop.f_max().to_vec(),
            weights,
            dof_weights: Vector6::from(cfg.dof_weights),
            regularization: r,
            controlled,
            failures,
            next_failure: 0,
            failed: vec![false; n],
            pinv: PseudoInverse::zeros(n),
            pinv_pairs: row_pairs(n, |_, _| 0.0),
            limits: vec![[0.0; 2]; n],
            #[cfg(target_arch = "x86_64")]
            limit_pairs: Vec::new(),
            limits_ordered: false,
            tq: vec![0.0; n * 6],
            c: vec![0.0; n],
            qp: BoxQp::new(vec![0.0; n * n], vec![0.0; n], vec![0.0; n]),
            k_unc: row_pairs(n, |_, _| 0.0),
        };
        a.check("with the configured thrusters")?;
        a.rebuild()?;
        a.apply_failures(0.0)?;
        Ok(a)
    }

    fn check(&self, context: &str) -> Result<(), PropulsionError> {
        let lost = lost_dofs(&self.t, &self.controlled);
        if lost.is_empty() { Ok(()) } else { Err(PropulsionError::DofsLost { context: context.to_string(), lost }) }
    }

    /// Recompute the pseudo-inverse and the QP data for the current set of working thrusters.
    fn rebuild(&mut self) -> Result<(), PropulsionError> {
        let n = self.names.len();
        // Uncontrolled DOFs are free: their rows are dropped from the inverse and from Q.
        let mask: [f64; 6] = std::array::from_fn(|k| if self.controlled.contains(&Dof::ALL[k]) { 1.0 } else { 0.0 });
        let mut tc = self.t.clone();
        for (k, m) in mask.iter().enumerate() {
            if *m == 0.0 {
                tc.row_mut(k).fill(0.0);
            }
        }
        self.pinv = pseudo_inverse(&tc, Some(&self.weights))?;
        self.pinv_pairs = row_pairs(n, |i, k| self.pinv[(i, k)]);
        self.refresh_limits();
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for (k, m) in mask.iter().enumerate() {
                self.tq[i * 6 + k] = self.t[(k, i)] * self.dof_weights[k] * m;
            }
        }
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for k in 0..6 {
                    s += self.tq[i * 6 + k] * self.t[(k, j)];
                }
                h[i * n + j] = s;
            }
            h[i * n + i] += self.regularization * self.weights[i];
        }
        // Unconstrained minimiser map K = H^-1 T^T Q (H is positive definite: r W > 0).
        let hm = nalgebra::DMatrix::from_row_slice(n, n, &h);
        let tq = nalgebra::DMatrix::from_row_slice(n, 6, &self.tq);
        let ch = nalgebra::Cholesky::new(hm).ok_or_else(|| PropulsionError::Numerical {
            what: "the allocation Hessian T^T Q T + r W is not positive definite (r and W must be > 0)".into(),
        })?;
        let k = ch.solve(&tq);
        self.k_unc = row_pairs(n, |i, j| k[(i, j)]);
        let lo: Vec<f64> = (0..n).map(|i| if self.failed[i] { 0.0 } else { self.f_min[i] }).collect();
        let hi: Vec<f64> = (0..n).map(|i| if self.failed[i] { 0.0 } else { self.f_max[i] }).collect();
        self.qp = BoxQp::new(h, lo, hi);
        Ok(())
    }

    /// `limits` (and their lanes, their order) from `failed`, `f_min` and `f_max`.
    fn refresh_limits(&mut self) {
        for (i, l) in self.limits.iter_mut().enumerate() {
            *l = if self.failed[i] { [0.0, 0.0] } else { [self.f_min[i], self.f_max[i]] };
        }
        self.limits_ordered = self.limits.iter().all(|[lo, hi]| lo <= hi);
        #[cfg(target_arch = "x86_64")]
        {
            let lane = |f: bool| if f { f64::from_bits(u64::MAX) } else { 0.0 };
            self.limit_pairs = self
                .limits
                .chunks_exact(2)
                .zip(self.failed.chunks_exact(2))
                .map(|(l, f)| LimitPair {
                    lo: [l[0][0], l[1][0]],
                    hi: [l[0][1], l[1][1]],
                    failed: [lane(f[0]), lane(f[1])],
                })
                .collect();
        }
    }

    fn apply_failures(&mut self, t: f64) -> Result<(), PropulsionError> {
        let start = self.next_failure;
        while self.next_failure < self.failures.len() && self.failures[self.next_failure].0 <= t {
            let i = self.failures[self.next_failure].1;
            self.failed[i] = true;
            self.t.column_mut(i).fill(0.0);
            self.next_failure += 1;
        }
        self.refresh_limits();
        if self.next_failure > start {
            let which: Vec<String> = self.failures[start..self.next_failure]
                .iter()
                .map(|(time, i)| format!("{} at t = {time} s", self.names[*i]))
                .collect();
            self.check(&format!("after the failure of {}", which.join(", ")))?;
            self.rebuild()?;
        }
        Ok(())
    }

    /// Allocate the demand `tau_d` (N, N m, body axes about `O`) at time `t` (s) into `f_out`
    /// (N, one per column; failed thrusters get 0). Applies failures scheduled at or before
    /// `t` first (the only time this allocates). Errors only when a failure leaves a controlled
    /// DOF unreachable. Panics if `f_out.len()` differs from the number of thrusters.
    pub fn allocate(
        &mut self,
        t: f64,
        tau_d: &Vector6,
        f_out: &mut [f64],
    ) -> Result<AllocationReport, PropulsionError> {
        if self.next_failure < self.failures.len() && self.failures[self.next_failure].0 <= t {
            self.apply_failures(t)?;
        }
        Ok(self.allocate_now(tau_d, f_out))
    }

    /// Allocate with the current configuration (no failure scheduling). Allocation-free.
    pub fn allocate_now(&mut self, tau_d: &Vector6, f_out: &mut [f64]) -> AllocationReport {
        let n = self.names.len();
        assert_eq!(f_out.len(), n, "f_out must have one entry per thruster");
        let mut at_limit = 0;
        let mut iterations = 0;
        match self.method {
            AllocationMethod::PseudoInverse => {
                // f_i = sum_k pinv[(i, k)] tau_d[k], in the order k = 0..6 from 0.0, clipped: the
                // thrusters two at a time where the CPU has the SIMD pairs, the rest one by one
                #[cfg(target_arch = "x86_64")]
                let done = if self.limits_ordered {
                    let (done, count) = clip_pairs(&self.pinv_pairs, &self.limit_pairs, tau_d, f_out);
                    at_limit = count;
                    done
                } else {
                    0
                };
                #[cfg(not(target_arch = "x86_64"))]
                let done = 0;
                let f_out = &mut f_out[done..];
                paired_products(&self.pinv_pairs[done / 2..], tau_d, f_out);
                for (f, ([lo, hi], failed)) in
                    f_out.iter_mut().zip(self.limits[done..].iter().zip(&self.failed[done..]))
                {
                    let s = *f;
                    if !failed && (s > *hi || s < *lo) {
                        at_limit += 1;
                    }
                    *f = s.clamp(*lo, *hi);
                }
            }
            AllocationMethod::Constrained => {
                // The unconstrained minimiser, if inside the box, is the answer (exactly).
                let mut inside = true;
                // K tau_d, summed as the pseudo-inverse's product
                paired_products(&self.k_unc, tau_d, f_out);
                for (f, ([lo, hi], failed)) in f_out.iter_mut().zip(self.limits.iter().zip(&self.failed)) {
                    let mut s = *f;
                    if *failed {
                        s = 0.0;
                    }
                    inside &= s.is_finite() && s >= *lo && s <= *hi;
                    *f = s;
                }
                if !inside {
                    let tau: [f64; 6] = (*tau_d).into();
                    for (c, row) in self.c.iter_mut().zip(self.tq.chunks_exact(6)) {
                        let mut s = 0.0;
                        for k in 0..6 {
                            s += row[k] * tau[k];
                        }
                        *c = s;
                    }
                    iterations = self.qp.solve(&self.c);
                    f_out.copy_from_slice(self.qp.solution());
                    at_limit = self.qp.active_bounds();
                }
            }
        }
        let unachieved = residual(self.t.as_slice(), f_out, tau_d);
        AllocationReport { unachieved, at_limit, iterations }
    }

    /// The method in use.
    pub fn method(&self) -> AllocationMethod {
        self.method
    }

    /// `T_a` as currently used (columns of failed thrusters are zero).
    pub fn matrix(&self) -> &AllocationMatrix {
        &self.t
    }

    /// The DOFs the working (not failed) thrusters can still produce one at a time (all six
    /// rows considered).
    pub fn spanned_dofs(&self) -> Vec<Dof> {
        crate::propulsion::allocation_matrix::spanned_dofs(&self.t)
    }

    /// The controlled DOFs (sorted).
    pub fn controlled_dofs(&self) -> &[Dof] {
        &self.controlled
    }

    /// The current (weighted) pseudo-inverse, N x 6.
    pub fn pseudo_inverse(&self) -> &PseudoInverse {
        &self.pinv
    }

    /// How many of the configured failures have been applied so far: [`Self::failed`] changes
    /// only when this does.
    pub(crate) fn failures_applied(&self) -> usize {
        self.next_failure
    }

    /// Which thrusters have failed so far.
    pub fn failed(&self) -> &[bool] {
        &self.failed
    }

    /// Lower limits in use (0 for failed thrusters), N.
    pub fn lower_limits(&self) -> Vec<f64> {
        (0..self.failed.len()).map(|i| if self.failed[i] { 0.0 } else { self.f_min[i] }).collect()
    }

    /// Upper limits in use (0 for failed thrusters), N.
    pub fn upper_limits(&self) -> Vec<f64> {
        (0..self.failed.len()).map(|i| if self.failed[i] { 0.0 } else { self.f_max[i] }).collect()
    }
}

#[cfg(test)]
mod tests {
    //! The per-step products and the clip against their one-thruster-at-a-time formulas, bit for
    //! bit (NaN: both NaN).
    use super::*;
    use crate::base::math::Vector3;
    use crate::propulsion::settings::ThrusterFailure;
    use crate::propulsion::{KtCurve, ThrustModel, Thruster};

    use crate::propulsion::kernel_tests::{Lcg, same};

    /// `count` thrusters whose force limits all differ (diameter and shaft-speed limit vary), so
    /// a lane that took its pair partner's `f_min` or `f_max` fails.
    fn propulsion(count: usize, g: &mut Lcg) -> Propulsion {
        let model = |i: usize| ThrustModel {
            diameter: 0.22 + 0.01 * (i % 4) as f64,
            rho: 1025.0,
            kt_forward: KtCurve::Polynomial(vec![0.5, -0.66, -0.25, 0.24]),
            kt_reverse: KtCurve::Polynomial(vec![-0.025, -0.28, -0.17, 0.15]),
            loss_forward: 0.72,
            loss_reverse: 0.53,
            max_shaft_speed: 35.0 - 3.0 * (i % 3) as f64,
            motor_time_constant: 0.2,
            wake_fraction: 0.0,
            max_voltage: None,
        };
        let thrusters = (0..count)
            .map(|i| {
                let l = Vector3::new(g.next(), g.next(), g.next());
                let d = Vector3::new(g.next(), g.next(), g.next() + 0.01);
                Thruster::new(&format!("V.t{i}"), l, d, model(i)).unwrap()
            })
            .collect();
        Propulsion::new(thrusters).unwrap()
    }

    /// The pseudo-inverse allocation one thruster at a time, as the scalar code runs it.
    fn reference(a: &Allocator, tau: &Vector6) -> (Vec<f64>, AllocationReport) {
        let n = a.failed.len();
        let mut f = vec![0.0; n];
        let mut at_limit = 0;
        for (i, fi) in f.iter_mut().enumerate() {
            let mut s = 0.0;
            for k in 0..6 {
                s += a.pinv[(i, k)] * tau[k];
            }
            let (lo, hi) = if a.failed[i] { (0.0, 0.0) } else { (a.f_min[i], a.f_max[i]) };
            if !a.failed[i] && (s > hi || s < lo) {
                at_limit += 1;
            }
            *fi = s.clamp(lo, hi);
        }
        let mut unachieved = *tau;
        for (i, fi) in f.iter().enumerate() {
            for k in 0..6 {
                unachieved[k] -= a.t[(k, i)] * fi;
            }
        }
        (f, AllocationReport { unachieved, at_limit, iterations: 0 })
    }

    #[test]
    fn pseudo_inverse_allocation_equals_the_one_thruster_formula() {
        let mut g = Lcg(17);
        for count in [6, 7, 8, 10, 13] {
            let p = propulsion(count, &mut g);
            let settings = AllocationSettings {
                controlled_dofs: vec![Dof::X, Dof::Y, Dof::Z, Dof::N],
                weights: Some((0..count).map(|i| 1.0 + 0.1 * i as f64).collect()),
                // the first lane fails, then its partner with it (the rest keep the four DOFs)
                failures: vec![ThrusterFailure { thruster: 0, time: 0.5 }, ThrusterFailure { thruster: 1, time: 1.0 }],
                ..AllocationSettings::default()
            };
            let mut a = p.allocator(&settings).unwrap();
            let mut f = vec![f64::NAN; count];
            for k in 0..400 {
                let t = k as f64 * 0.01;
                let scale = [0.0, 10.0, 300.0, 3000.0][k % 4];
                let mut tau = Vector6::from_fn(|_, _| scale * g.next());
                if k % 37 == 0 {
                    tau[1] = f64::NAN;
                }
                if k % 41 == 0 {
                    tau = -Vector6::zeros();
                }
                let report = a.allocate(t, &tau, &mut f).unwrap();
                let (f_ref, report_ref) = reference(&a, &tau);
                for i in 0..count {
                    assert!(
                        same(f[i], f_ref[i]),
                        "{count} thrusters, step {k}, thruster {i}: {} != {}",
                        f[i],
                        f_ref[i]
                    );
                }
                for r in 0..6 {
                    assert!(same(report.unachieved[r], report_ref.unachieved[r]), "unachieved row {r}");
                }
                assert_eq!(report.at_limit, report_ref.at_limit, "{count} thrusters, step {k}");
            }
        }
    }

    #[test]
    fn paired_products_sum_each_row_in_order() {
        let mut g = Lcg(23);
        for n in 1..=9 {
            let m: Vec<[f64; 6]> = (0..n).map(|_| std::array::from_fn(|_| 100.0 * g.next())).collect();
            let pairs = row_pairs(n, |i, k| m[i][k]);
            for _ in 0..50 {
                let tau = Vector6::from_fn(|_, _| 1e3 * g.next());
                let mut out = vec![f64::NAN; n];
                paired_products(&pairs, &tau, &mut out);
                for i in 0..n {
                    let mut s = 0.0;
                    for k in 0..6 {
                        s += m[i][k] * tau[k];
                    }
                    assert!(same(out[i], s), "row {i} of {n}");
                }
            }
        }
    }
}
