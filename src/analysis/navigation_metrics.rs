//! How well the filter of an EKF run knew the state, measured while the run goes:
//! [`NavigationMetrics`] is a [`Recorder`] that keeps running sums and peaks of the estimation
//! error `e = x_hat - x` (angles wrapped to `(-pi, pi]`) of every step that carries a
//! [`NavigationRecord`](crate::record::NavigationRecord), so its memory does not grow with the
//! run.
//!
//! Per state component `[x y z phi theta psi u v w p q r]` (m, rad, m/s, rad/s): the RMS error,
//! the largest `|e|` and its time, and the **3-sigma containment**, the fraction of steps with
//! `|e_i| <= 3 sqrt(P_ii)` (0.9973 for a consistent filter with Gaussian errors).
//!
//! **NEES consistency.** For a consistent filter the normalised estimation error squared
//! `e^T P^-1 e` is chi-square distributed with 12 degrees of freedom; the fraction of steps
//! inside the two-sided 95% interval `[chi2_12(0.025), chi2_12(0.975)] = [4.404, 23.337]`
//! (Abramowitz & Stegun, Table 26.8; Bar-Shalom, Li & Kirubarajan, "Estimation with
//! Applications to Tracking and Navigation", 2001, sec. 5.4) should be near 0.95. The bounds are
//! computed here ([`chi_square_quantile`]) from the closed-form distribution function of an even
//! number of degrees of freedom, not copied; the table values are the test's reference.

use serde::Serialize;

use crate::base::dof::{ETA_NAMES, NU_NAMES};
use crate::base::error::Error;
use crate::navigation::ekf::estimation_error;
use crate::record::{Recorder, StepRecord};

/// Degrees of freedom of the NEES of the 12-component state.
pub const NEES_DOF: u32 = 12;

/// Probability in each tail outside the NEES interval (two-sided 95%).
pub const NEES_TAIL: f64 = 0.025;

/// Names of the 12 state components in order (`x .. r`).
pub const STATE_NAMES: [&str; 12] = [
    ETA_NAMES[0],
    ETA_NAMES[1],
    ETA_NAMES[2],
    ETA_NAMES[3],
    ETA_NAMES[4],
    ETA_NAMES[5],
    NU_NAMES[0],
    NU_NAMES[1],
    NU_NAMES[2],
    NU_NAMES[3],
    NU_NAMES[4],
    NU_NAMES[5],
];

/// Units of the 12 state components in order.
pub const STATE_UNITS: [&str; 12] =
    ["m", "m", "m", "rad", "rad", "rad", "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s"];

/// `true` for the angle components (`phi`, `theta`, `psi`), whose error is wrapped.
pub const fn is_angle(i: usize) -> bool {
    matches!(i, 3..=5)
}

/// The chi-square distribution function `P(X <= x)` for an **even** number `dof` of degrees of
/// freedom: `1 - exp(-x/2) sum_{j < dof/2} (x/2)^j / j!` (Abramowitz & Stegun 26.4.21). `None`
/// for an odd or zero `dof`; 0 for `x <= 0`.
pub fn chi_square_cdf_even(x: f64, dof: u32) -> Option<f64> {
    if dof == 0 || dof % 2 != 0 {
        return None;
    }
    if x <= 0.0 {
        return Some(0.0);
    }
    let h = 0.5 * x;
    let mut term = 1.0;
    let mut sum = 1.0;
    for j in 1..dof / 2 {
        term *= h / f64::from(j);
        sum += term;
    }
    Some((1.0 - (-h).exp() * sum).clamp(0.0, 1.0))
}

/// The `p`-quantile of the chi-square distribution with an even `dof`, by bisection of
/// [`chi_square_cdf_even`] to 1e-12 relative. `None` for an odd or zero `dof` or `p` outside
/// `(0, 1)`.
pub fn chi_square_quantile(p: f64, dof: u32) -> Option<f64> {
    if !(p > 0.0 && p < 1.0) {
        return None;
    }
    chi_square_cdf_even(1.0, dof)?;
    let (mut lo, mut hi) = (0.0_f64, f64::from(dof).max(1.0));
    while chi_square_cdf_even(hi, dof)? < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chi_square_cdf_even(mid, dof)? < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * hi {
            break;
        }
    }
    Some(0.5 * (lo + hi))
}

/// The two-sided 95% interval of the NEES of the 12-component state:
/// `(chi2_12(0.025), chi2_12(0.975))` = (4.404, 23.337).
pub fn nees_bounds_95() -> (f64, f64) {
    // dof 12 is even and both probabilities are inside (0, 1): both quantiles exist
    let q = |p| chi_square_quantile(p, NEES_DOF).unwrap_or(f64::NAN);
    (q(NEES_TAIL), q(1.0 - NEES_TAIL))
}

/// The error statistics of one state component.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ComponentError {
    /// Component name (`x .. r`).
    pub name: &'static str,
    /// Unit (`m`, `rad`, `m/s`, `rad/s`).
    pub unit: &'static str,
    /// Root-mean-square of `e = x_hat - x` over the steps with navigation (angles wrapped).
    pub rms: f64,
    /// Largest `|e|`.
    pub max_abs: f64,
    /// Time of [`Self::max_abs`] (the first step at which it occurred), s.
    pub time_of_max: f64,
    /// Fraction of steps with `|e| <= 3 sqrt(P_ii)`.
    pub within_3_sigma: f64,
}

/// The NEES statistics of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NeesStats {
    /// Mean NEES over the steps (12 for a consistent filter).
    pub mean: f64,
    /// Largest NEES.
    pub max: f64,
    /// Lower bound of the two-sided 95% chi-square interval for 12 degrees of freedom.
    pub lower_95: f64,
    /// Upper bound of that interval.
    pub upper_95: f64,
    /// Fraction of steps with `lower_95 <= NEES <= upper_95` (0.95 for a consistent filter).
    pub inside_95: f64,
}

/// What [`NavigationMetrics::finish`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NavigationErrorStats {
    /// Number of steps that carried navigation.
    pub steps: u64,
    /// Per state component, `x .. r` order.
    pub components: [ComponentError; 12],
    /// NEES statistics.
    pub nees: NeesStats,
}

/// A [`Recorder`] of the estimation error of an EKF run (see the module docs). Steps without
/// navigation are skipped (a truth run records nothing; [`Self::finish`] then errors).
#[derive(Debug, Clone, PartialEq)]
pub struct NavigationMetrics {
    steps: u64,
    sum_sq: [f64; 12],
    max_abs: [f64; 12],
    time_of_max: [f64; 12],
    within: [u64; 12],
    nees_sum: f64,
    nees_max: f64,
    nees_inside: u64,
    bounds: (f64, f64),
}

impl Default for NavigationMetrics {
    fn default() -> Self {
        Self::new()
    }
}

impl NavigationMetrics {
    /// Empty metrics, with the NEES bounds of [`nees_bounds_95`].
    pub fn new() -> Self {
        Self {
            steps: 0,
            sum_sq: [0.0; 12],
            max_abs: [0.0; 12],
            time_of_max: [0.0; 12],
            within: [0; 12],
            nees_sum: 0.0,
            nees_max: 0.0,
            nees_inside: 0,
            bounds: nees_bounds_95(),
        }
    }

    /// Steps recorded so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The statistics; an error when no step carried navigation.
    pub fn finish(&self) -> Result<NavigationErrorStats, Error> {
        if self.steps == 0 {
            return Err(Error::Model(
                "navigation metrics: no step carried the filter's estimate (not an EKF run?)".into(),
            ));
        }
        let n = self.steps as f64;
        let components = std::array::from_fn(|i| ComponentError {
            name: STATE_NAMES[i],
            unit: STATE_UNITS[i],
            rms: (self.sum_sq[i] / n).sqrt(),
            max_abs: self.max_abs[i],
            time_of_max: self.time_of_max[i],
            within_3_sigma: self.within[i] as f64 / n,
        });
        Ok(NavigationErrorStats {
            steps: self.steps,
            components,
            nees: NeesStats {
                mean: self.nees_sum / n,
                max: self.nees_max,
                lower_95: self.bounds.0,
                upper_95: self.bounds.1,
                inside_95: self.nees_inside as f64 / n,
            },
        })
    }
}

impl Recorder for NavigationMetrics {
    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        let Some(nav) = r.navigation else { return Ok(()) };
        let at = |what: String| Error::NonFinite { what: format!("navigation record at t = {} s: {what}", r.t) };
        // check the whole record and compute the errors before adding any of it
        let err = estimation_error(&nav.estimate, r.state);
        for (i, name) in STATE_NAMES.iter().enumerate() {
            if !nav.estimate[i].is_finite() {
                return Err(at(format!("estimate {name}_hat = {}", nav.estimate[i])));
            }
            if !(nav.variance[i].is_finite() && nav.variance[i] >= 0.0) {
                return Err(at(format!("variance P_{name} = {} (finite and >= 0 expected)", nav.variance[i])));
            }
            if !err[i].is_finite() {
                return Err(at(format!("error in {name} (true state {})", r.state[i])));
            }
        }
        if !(nav.nees.is_finite() && nav.nees >= 0.0) {
            return Err(at(format!("NEES = {} (finite and >= 0 expected)", nav.nees)));
        }
        self.steps += 1;
        for (i, e) in err.iter().enumerate() {
            self.sum_sq[i] += e * e;
            if e.abs() > self.max_abs[i] || self.steps == 1 {
                self.max_abs[i] = e.abs();
                self.time_of_max[i] = r.t;
            }
            if e.abs() <= 3.0 * nav.variance[i].sqrt() {
                self.within[i] += 1;
            }
        }
        self.nees_sum += nav.nees;
        self.nees_max = self.nees_max.max(nav.nees);
        if nav.nees >= self.bounds.0 && nav.nees <= self.bounds.1 {
            self.nees_inside += 1;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::{Vector6, Vector12};
    use crate::record::{NavigationRecord, WaterAtO};
    use std::f64::consts::PI;

    fn feed(m: &mut NavigationMetrics, step: usize, x: &Vector12, nav: Option<&NavigationRecord>) -> Result<(), Error> {
        let tau = Vector6::zeros();
        m.record(&StepRecord {
            step,
            t: 0.1 * step as f64,
            state: x,
            tau: &tau,
            thrust: &[],
            saturated: &[],
            control: None,
            detail: None,
            clearance: None,
            water: WaterAtO::default(),
            navigation: nav,
            measurements: &[],
        })
    }

    #[test]
    fn nees_bounds_match_the_table() {
        // Abramowitz & Stegun Table 26.8, nu = 12: chi2(0.025) = 4.40379, chi2(0.975) = 23.3367
        let (lo, hi) = nees_bounds_95();
        assert!((lo - 4.40379).abs() < 1e-5, "{lo}");
        assert!((hi - 23.3367).abs() < 1e-4, "{hi}");
        // dof 2: the distribution is exponential, quantile -2 ln(1 - p)
        let q = chi_square_quantile(0.9, 2).unwrap();
        assert!((q + 2.0 * 0.1_f64.ln()).abs() < 1e-10, "{q}");
        // the median of chi2_12 (table: 11.3403)
        assert!((chi_square_quantile(0.5, 12).unwrap() - 11.3403).abs() < 1e-4);
        assert_eq!(chi_square_quantile(0.5, 3), None);
        assert_eq!(chi_square_quantile(1.0, 12), None);
    }

    #[test]
    fn a_constant_error_gives_rms_and_max_equal_to_it() {
        let mut m = NavigationMetrics::new();
        let x = Vector12::from_fn(|i, _| i as f64 * 0.3 - 1.0);
        let err = Vector12::from_fn(|i, _| 0.01 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 });
        // odd components: sigma = |e| / 2, so |e| = 2 sigma is inside 3 sigma; even ones:
        // sigma = |e| / 4, |e| = 4 sigma is outside
        let variance = Vector12::from_fn(|i, _| {
            let s = if i % 2 == 0 { err[i].abs() / 4.0 } else { err[i].abs() / 2.0 };
            s * s
        });
        let nav = NavigationRecord { estimate: x + err, variance, nees: 12.0 };
        for k in 0..50 {
            feed(&mut m, k, &x, Some(&nav)).unwrap();
        }
        // steps without navigation are not counted
        feed(&mut m, 50, &x, None).unwrap();
        let s = m.finish().unwrap();
        assert_eq!(s.steps, 50);
        for (i, c) in s.components.iter().enumerate() {
            assert!((c.rms - err[i].abs()).abs() < 1e-12 * (1.0 + err[i].abs()), "{i}: {c:?}");
            assert!((c.max_abs - err[i].abs()).abs() < 1e-12, "{i}: {c:?}");
            assert_eq!(c.time_of_max, 0.0);
            assert_eq!(c.within_3_sigma, if i % 2 == 0 { 0.0 } else { 1.0 }, "{i}");
            assert_eq!(c.name, STATE_NAMES[i]);
        }
        assert_eq!(s.nees.mean, 12.0);
        assert_eq!(s.nees.inside_95, 1.0);
    }

    #[test]
    fn angle_errors_are_wrapped_and_the_max_is_timed() {
        let mut m = NavigationMetrics::new();
        let mut x = Vector12::zeros();
        x[5] = PI - 0.01; // psi just below +pi
        let mut est = x;
        est[5] = -PI + 0.01; // just above -pi: 0.02 rad ahead, not 2 pi - 0.02 behind
        est[0] = 0.5;
        let nav = NavigationRecord { estimate: est, variance: Vector12::from_element(1.0), nees: 2.0 };
        feed(&mut m, 0, &x, Some(&nav)).unwrap();
        let mut est2 = x;
        est2[0] = -2.0;
        est2[5] = x[5] + 0.005;
        let nav2 = NavigationRecord { estimate: est2, variance: Vector12::from_element(1.0), nees: 30.0 };
        feed(&mut m, 7, &x, Some(&nav2)).unwrap();
        let s = m.finish().unwrap();
        let psi = &s.components[5];
        assert!((psi.max_abs - 0.02).abs() < 1e-12, "{psi:?}");
        assert!((psi.rms - ((0.02_f64.powi(2) + 0.005_f64.powi(2)) / 2.0).sqrt()).abs() < 1e-12);
        assert_eq!(psi.time_of_max, 0.0);
        let xe = &s.components[0];
        assert_eq!((xe.max_abs, xe.time_of_max), (2.0, 0.1 * 7.0));
        // |e_x| = 0.5 and 2, both inside 3 sigma = 3
        assert_eq!(xe.within_3_sigma, 1.0);
        // NEES 2 (below 4.404) and 30 (above 23.337): none inside
        assert_eq!(s.nees.inside_95, 0.0);
        assert_eq!(s.nees.mean, 16.0);
        assert_eq!(s.nees.max, 30.0);
    }

    #[test]
    fn no_navigation_and_bad_values_are_errors() {
        let mut m = NavigationMetrics::new();
        let x = Vector12::zeros();
        feed(&mut m, 0, &x, None).unwrap();
        assert!(m.finish().unwrap_err().to_string().contains("no step"));
        let mut v = Vector12::from_element(1.0);
        v[4] = -1.0;
        let bad = NavigationRecord { estimate: x, variance: v, nees: 1.0 };
        let e = feed(&mut m, 1, &x, Some(&bad)).unwrap_err().to_string();
        assert!(e.contains("P_theta") && e.contains("t = 0.1 s"), "{e}");
        let nan = NavigationRecord { estimate: x, variance: Vector12::from_element(1.0), nees: f64::NAN };
        assert!(feed(&mut m, 2, &x, Some(&nan)).unwrap_err().to_string().contains("NEES"));
        assert_eq!(m.steps(), 0);
    }
}
