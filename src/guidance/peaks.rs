//! Peaks of a trajectory before it is flown: peak |v|, |a|, |j| per axis (with the time they
//! occur), and whether the peak inertial force `m_eff * a` exceeds the attainable force of
//! the thrust allocation.
//!
//! [`peaks`] is exact: on every piece the extrema of the k-th derivative (k = 1, 2, 3) lie at the
//! piece's two ends or at a real root of the (k+1)-th derivative inside it, and those roots are
//! found by a cascade on the derivatives of the piece (see [`piece_extrema`]). [`sampled_peaks`]
//! is the former grid version (a uniform grid of step `dt` plus every knot), kept as a reference.
//!
//! The force check maps mission axes to body degrees of freedom: x to surge (X, index 0), y to
//! sway (Y, 1), z to heave (Z, 2), psi to yaw (N, 5). The earth-frame acceleration `(a_x, a_y)`
//! is rotated into the heading frame by psi; roll and pitch are taken as zero. Only the
//! inertial demand is checked (damping, Coriolis and restoring forces are not included), so a
//! reported violation is certain while a pass is necessary but not sufficient.

use std::fmt;

use super::error::GuidanceError;
use super::mission::Mission;
use super::spline::{NCOEF, PiecewisePoly};
use super::trajectory::Trajectory;

/// Largest absolute value of one derivative and when it occurs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Peak {
    /// Largest absolute value (units/s^k).
    pub value: f64,
    /// Time of the peak, s.
    pub time: f64,
}

impl Peak {
    /// Takes the sample `v` at `t` (s) into the peak. A NaN or infinite `v` is refused
    /// (`Err(v)`), never skipped: `NaN > peak` is false, so a plain comparison would keep the old
    /// peak and report a wrong one.
    fn update(&mut self, v: f64, t: f64) -> Result<(), f64> {
        if !v.is_finite() {
            return Err(v);
        }
        if v.abs() > self.value {
            self.value = v.abs();
            self.time = t;
        }
        Ok(())
    }

    /// Like [`Self::update`], but a value at most [`TIE_RELATIVE`] above the peak (relative) is a
    /// tie and keeps the earlier time: equal extrema computed at different points (accelerating
    /// and braking on a rest-to-rest piece) differ in their last bits, and the first is reported.
    /// The peak is then at most that much below the largest value.
    fn update_keep_first(&mut self, v: f64, t: f64) -> Result<(), f64> {
        if !v.is_finite() {
            return Err(v);
        }
        if v.abs() > self.value * (1.0 + TIE_RELATIVE) {
            self.value = v.abs();
            self.time = t;
        }
        Ok(())
    }
}

/// Relative margin within which two exact peaks are a tie (the earlier is kept).
pub const TIE_RELATIVE: f64 = 1e-12;

/// Peaks of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxisPeaks {
    /// Axis index.
    pub axis: usize,
    /// Peak |velocity| (units/s).
    pub vel: Peak,
    /// Peak |acceleration| (units/s^2).
    pub acc: Peak,
    /// Peak |jerk| (units/s^3).
    pub jerk: Peak,
}

/// Calls `f(piece, t)` on the grid `t0 + k dt` and on both ends of every piece; stops at the
/// first error of `f`.
fn visit(
    traj: &Trajectory,
    dt: f64,
    mut f: impl FnMut(usize, f64) -> Result<(), GuidanceError>,
) -> Result<(), GuidanceError> {
    if !dt.is_finite() || dt <= 0.0 {
        return Err(GuidanceError::InvalidParameter {
            name: "dt".into(),
            value: dt,
            reason: "sampling step must be a positive finite number of seconds".into(),
        });
    }
    let times = traj.times();
    let t0 = times[0];
    for i in 0..times.len() - 1 {
        let (a, b) = (times[i], times[i + 1]);
        f(i, a)?;
        // Pieces shorter than a few grid steps also get their own interior samples, so that a
        // coarse `dt` cannot miss a peak inside a piece (a degree-7 piece has at most 6 extrema
        // per derivative; 16 points per piece resolve them to a few percent).
        if b - a < PIECE_SAMPLES as f64 * dt {
            for k in 1..PIECE_SAMPLES {
                f(i, a + (b - a) * k as f64 / PIECE_SAMPLES as f64)?;
            }
        }
        let mut k = ((a - t0) / dt).floor() as u64 + 1;
        loop {
            let t = t0 + k as f64 * dt;
            if t >= b {
                break;
            }
            if t > a {
                f(i, t)?;
            }
            k += 1;
        }
        f(i, b)?;
    }
    Ok(())
}

/// Interior samples per piece for pieces shorter than `PIECE_SAMPLES * dt`.
const PIECE_SAMPLES: usize = 16;

/// Peak |v|, |a|, |j| of every axis of `traj`, exact: on every piece the candidates are the two
/// ends and the real roots inside it of the next derivative ([`piece_extrema`]), so no extremum
/// between samples is missed. On a tie (within [`TIE_RELATIVE`]) the earliest time is kept. A peak that is not finite is
/// [`GuidanceError::TooLarge`] (axis, derivative, piece, time), never a peak. An axis that never
/// moves has peaks 0 at time 0. Cost: O(pieces), no allocation per piece.
pub fn peaks(traj: &Trajectory) -> Result<Vec<AxisPeaks>, GuidanceError> {
    let mut out = Vec::with_capacity(traj.dims());
    for a in 0..traj.dims() {
        if let Some(p) = traj.axis(a) {
            let pk = poly_peaks(p).map_err(|e| e.on_axis(a))?;
            out.push(AxisPeaks { axis: a, ..pk });
        }
    }
    Ok(out)
}

/// Exact peak |v|, |a|, |j| of one polynomial (`axis` 0 in the result); see [`peaks`].
///
/// A piece whose derivatives cannot beat the peaks found so far is skipped: the largest
/// |Bernstein coefficient| of each derivative bounds it on the piece ([`derivative_bounds`]), and
/// only when some bound exceeds its running peak are the piece's extrema computed
/// ([`piece_extrema`]). This changes nothing in the result (a skipped piece could not have
/// raised a peak, and a tie keeps the earlier time anyway) and makes the typical piece cost a
/// few dozen multiplications. A bound that is not finite never skips.
pub fn poly_peaks(p: &PiecewisePoly) -> Result<AxisPeaks, GuidanceError> {
    let mut out = AxisPeaks::default();
    let times = p.times();
    let mut ext = Extrema::default();
    for (i, c) in p.coeffs().iter().enumerate() {
        let (a, b) = (times[i], times[i + 1]);
        let h = b - a;
        let inv_h = 1.0 / h;
        let bound = derivative_bounds(c, inv_h);
        // a NaN bound compares false: the piece is not skipped
        if bound[0] <= out.vel.value && bound[1] <= out.acc.value && bound[2] <= out.jerk.value {
            continue;
        }
        piece_extrema(c, &mut ext);
        for (k, peak) in [(1, &mut out.vel), (2, &mut out.acc), (3, &mut out.jerk)] {
            let (s, v) = (&ext.s[k - 1], &ext.value[k - 1]);
            for j in 0..ext.count[k - 1] {
                let t = if s[j] == 0.0 {
                    a
                } else if s[j] == 1.0 {
                    b
                } else {
                    a + s[j] * h
                };
                // units/s^k: times the scale, then k times 1 / h (as the evaluators scale it), so
                // that no intermediate overflows when the result does not; a zero stays 0
                let mut value = v[j] * ext.scale;
                if value != 0.0 {
                    for _ in 0..k {
                        value *= inv_h;
                    }
                }
                peak.update_keep_first(value, t).map_err(|bad| p.sample_too_large(i, k, t, bad))?;
            }
        }
    }
    Ok(out)
}

/// `n! / (n - k)!` for `k <= n <= 7`, as a table `FALLING[n][k]`.
const FALLING: [[f64; NCOEF]; NCOEF] = {
    let mut t = [[0.0; NCOEF]; NCOEF];
    let mut n = 0;
    while n < NCOEF {
        let mut k = 0;
        let mut r = 1.0;
        while k <= n {
            t[n][k] = r;
            r *= (n - k) as f64;
            k += 1;
        }
        n += 1;
    }
    t
};

/// Weights giving the Bernstein coefficients on `[0, 1]` of the K-th derivative of a piece
/// (degree `N - 1 = 7 - K`) from the piece's own coefficients: `b_i = sum_j W[i][j] c[j + K]`
/// with `W[i][j] = C(i, j) / C(N - 1, j) * (j + K)! / j!`. The first factor is the
/// monomial-to-Bernstein conversion (Farouki and Rajan, "On the numerical condition of
/// polynomials in Bernstein form", Computer Aided Geometric Design 4, 1987), the second
/// differentiates `c[j + K] s^(j + K)` K times.
const fn bernstein_weights<const K: usize, const N: usize>() -> [[f64; N]; N] {
    const fn binom(n: usize, k: usize) -> f64 {
        let mut r = 1.0;
        let mut j = 0;
        while j < k {
            r = r * (n - j) as f64 / (j + 1) as f64;
            j += 1;
        }
        r
    }
    let mut t = [[0.0; N]; N];
    let mut i = 0;
    while i < N {
        let mut j = 0;
        while j <= i {
            t[i][j] = binom(i, j) / binom(N - 1, j) * FALLING[j + K][K];
            j += 1;
        }
        i += 1;
    }
    t
}

/// The largest |Bernstein coefficient| of the K-th derivative (in `s`) of the piece `c`, which
/// bounds that derivative on `[0, 1]` (the Bernstein basis is non-negative and sums to 1). NaN
/// when a coefficient is NaN (overflow), never dropped.
#[inline(always)]
fn bernstein_bound<const K: usize, const N: usize>(c: &[f64; NCOEF]) -> f64 {
    let w = const { bernstein_weights::<K, N>() };
    let mut m = 0.0f64;
    let mut nan = false;
    for (i, wi) in w.iter().enumerate() {
        let mut b = 0.0;
        for j in 0..=i {
            b += wi[j] * c[j + K];
        }
        let b = b.abs();
        nan |= b.is_nan();
        m = if b > m { b } else { m };
    }
    if nan { f64::NAN } else { m }
}

/// Upper bounds of |velocity|, |acceleration| and |jerk| (units/s^k) over one piece with
/// coefficients `c` and `inv_h = 1 / T` (1/s): the largest |Bernstein coefficient| of each
/// derivative of the piece, times `inv_h^k`, raised by 1e-12 relative to cover rounding.
/// Infinite or NaN when the numbers overflow.
pub fn derivative_bounds(c: &[f64; NCOEF], inv_h: f64) -> [f64; 3] {
    let r = (1.0 + 1e-12) * inv_h;
    let r2 = r * inv_h;
    [bernstein_bound::<1, 7>(c) * r, bernstein_bound::<2, 6>(c) * r2, bernstein_bound::<3, 5>(c) * (r2 * inv_h)]
}

/// Most candidates per derivative order: both ends and at most 6 interior roots.
pub const MAX_CANDIDATES: usize = NCOEF;

/// Extremum candidates of derivatives 1..=3 of one piece in normalised time `s` (see
/// [`piece_extrema`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extrema {
    /// Candidate points `s` in `[0, 1]` per order (`s[k - 1]` for the k-th derivative),
    /// increasing, the first 0 and the last 1; only the first `count[k - 1]` are used.
    pub s: [[f64; MAX_CANDIDATES]; 3],
    /// Normalised values there: `g^(k)(s) / scale`, with `g` the piece as a polynomial in `s`.
    pub value: [[f64; MAX_CANDIDATES]; 3],
    /// Number of candidates per order (at least 2: the ends).
    pub count: [usize; 3],
    /// The largest |coefficient| of `s^1..s^7` (units of the piece); the k-th time derivative at
    /// a candidate is `value * scale / T^k` (units/s^k, `T` the piece's duration in s).
    pub scale: f64,
}

impl Default for Extrema {
    fn default() -> Self {
        Self { s: [[0.0; MAX_CANDIDATES]; 3], value: [[0.0; MAX_CANDIDATES]; 3], count: [0; 3], scale: 0.0 }
    }
}

/// Horner evaluation of the polynomial `p[0] + p[1] s + ...` of degree `deg`.
#[inline]
fn horner(p: &[f64; NCOEF], deg: usize, s: f64) -> f64 {
    let mut acc = p[deg];
    for j in (0..deg).rev() {
        acc = acc * s + p[j];
    }
    acc
}

/// The polynomial of degree `deg` and its derivative at `s`.
#[inline]
fn horner_d(p: &[f64; NCOEF], deg: usize, s: f64) -> (f64, f64) {
    let mut f = p[deg];
    let mut df = 0.0;
    for j in (0..deg).rev() {
        df = df * s + f;
        f = f * s + p[j];
    }
    (f, df)
}

/// The root in `(lo, hi)` of `p` (degree `deg`), monotone on `[lo, hi]` with `p(lo) = flo` and
/// `p(hi) = fhi` of strictly opposite signs: Newton's method from the secant point, kept inside
/// the shrinking bracket (bisection when a step leaves it), until a step is at most 4 ulp of 1.
fn bracketed_root(p: &[f64; NCOEF], deg: usize, mut lo: f64, mut hi: f64, flo: f64, fhi: f64) -> f64 {
    let lo_negative = flo < 0.0;
    let mut x = lo - flo * (hi - lo) / (fhi - flo);
    if !(x > lo && x < hi) {
        x = 0.5 * (lo + hi);
    }
    // Newton converges quadratically on a simple root; 64 halvings exhaust any bracket in [0, 1].
    for _ in 0..64 {
        let (f, df) = horner_d(p, deg, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == lo_negative {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - f / df;
        let next = if newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if (next - x).abs() <= 4.0 * f64::EPSILON || next <= lo || next >= hi {
            return next.clamp(lo, hi);
        }
        x = next;
    }
    x
}

/// Extremum candidates of the first three derivatives of one piece with coefficients `c`
/// (`g(s) = sum c_j s^j`, `s` in `[0, 1]`), into `out`.
///
/// The extrema of `g^(k)` on `[0, 1]` are at 0, 1 or at a real root of `g^(k+1)` inside where it
/// changes sign. These roots are found from the top: `g^(6)` is linear; between consecutive
/// sign-changing roots of `g^(m+1)` (and the ends) `g^(m)` is monotone, so it has a root there
/// exactly when its values at the two points have opposite signs, and that root is bracketed
/// (Newton kept in the bracket); a value exactly 0 at an inner point is a root too. Going down from
/// `m = 6` to `m = 2` gives the sign-changing real roots of `g^(4)`, `g^(3)` and `g^(2)` in
/// `(0, 1)`. A root of even multiplicity is no extremum of the derivative below and is not
/// needed. The derivatives are divided by the largest |coefficient| (`out.scale`) first, so no
/// intermediate value overflows. No allocation.
pub fn piece_extrema(c: &[f64; NCOEF], out: &mut Extrema) {
    let scale = c[1..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    out.scale = scale;
    // d[m]: coefficients of g^(m) / scale, degree 7 - m
    let mut d = [[0.0; NCOEF]; NCOEF];
    if scale > 0.0 {
        let inv = 1.0 / scale;
        for (m, dm) in d.iter_mut().enumerate().skip(1) {
            for j in 0..NCOEF - m {
                dm[j] = c[j + m] * inv * FALLING[j + m][m];
            }
        }
    }
    // breakpoints of level m: 0, the sign-changing roots of g^(m+1) in (0, 1), 1
    let mut b = [0.0; MAX_CANDIDATES];
    b[1] = 1.0;
    let mut nb = 2;
    let mut vals = [0.0; MAX_CANDIDATES];
    for m in (1..NCOEF - 1).rev() {
        let deg = NCOEF - 1 - m;
        for j in 0..nb {
            vals[j] = horner(&d[m], deg, b[j]);
        }
        if m <= 3 {
            out.s[m - 1] = b;
            out.value[m - 1] = vals;
            out.count[m - 1] = nb;
        }
        if m == 1 {
            break;
        }
        // at most one new point per interval, so level m has at most 8 - m points
        let mut next = [0.0; MAX_CANDIDATES];
        let mut n = 1;
        for j in 0..nb - 1 {
            if n + 1 >= MAX_CANDIDATES {
                break;
            }
            if j > 0 && vals[j] == 0.0 {
                next[n] = b[j];
                n += 1;
            } else if (vals[j] < 0.0 && vals[j + 1] > 0.0) || (vals[j] > 0.0 && vals[j + 1] < 0.0) {
                next[n] = bracketed_root(&d[m], deg, b[j], b[j + 1], vals[j], vals[j + 1]);
                n += 1;
            }
        }
        next[n] = 1.0;
        b = next;
        nb = n + 1;
    }
}

/// Peak |v|, |a|, |j| of every axis of `traj`, sampled on a grid of step `dt` (s, > 0) plus the
/// knots (and 16 interior points of every piece shorter than 16 grid steps): never above
/// [`peaks`], kept as its reference. A sample that is not finite is [`GuidanceError::TooLarge`]
/// (axis, derivative, piece, time), never a peak.
pub fn sampled_peaks(traj: &Trajectory, dt: f64) -> Result<Vec<AxisPeaks>, GuidanceError> {
    let mut out: Vec<AxisPeaks> = (0..traj.dims()).map(|axis| AxisPeaks { axis, ..Default::default() }).collect();
    visit(traj, dt, |i, t| {
        for (a, pk) in out.iter_mut().enumerate() {
            if let Some(p) = traj.axis(a) {
                let d = p.eval_piece(i, t);
                for (k, peak) in [(1, &mut pk.vel), (2, &mut pk.acc), (3, &mut pk.jerk)] {
                    peak.update(d[k], t).map_err(|v| p.sample_too_large(i, k, t, v).on_axis(a))?;
                }
            }
        }
        Ok(())
    })?;
    Ok(out)
}

/// Attainable force per body degree of freedom and effective masses (rigid body plus added
/// mass), in `[X, Y, Z, K, M, N]` order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceLimits {
    /// `(min, max)` attainable force (N) or moment (N m) per DOF, `min <= max`.
    pub force: [(f64, f64); 6],
    /// Effective mass (kg) or inertia (kg m^2) per DOF, > 0.
    pub effective_mass: [f64; 6],
}

/// The worst excess of attainable force on one DOF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// DOF index (0 surge X, 1 sway Y, 2 heave Z, 5 yaw N).
    pub dof: usize,
    /// Time of the worst excess, s.
    pub time: f64,
    /// Body-frame acceleration there, m/s^2 or rad/s^2.
    pub acceleration: f64,
    /// Effective mass used, kg or kg m^2.
    pub effective_mass: f64,
    /// Required force `m_eff * a`, N or N m.
    pub required: f64,
    /// Attainable minimum, N or N m.
    pub min: f64,
    /// Attainable maximum, N or N m.
    pub max: f64,
}

/// Names of the six DOFs, for messages.
pub const DOF_NAMES: [&str; 6] = ["surge X", "sway Y", "heave Z", "roll K", "pitch M", "yaw N"];

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} at t = {:.4} s: needs {:.6e} (= {:.6e} x {:.6e}) but attainable range is [{:.6e}, {:.6e}]",
            DOF_NAMES[self.dof], self.time, self.required, self.effective_mass, self.acceleration, self.min, self.max
        )
    }
}

/// Result of [`check_mission`].
#[derive(Debug, Clone, PartialEq)]
pub struct FeasibilityReport {
    /// Peaks per mission axis (x, y, z, psi).
    pub peaks: Vec<AxisPeaks>,
    /// At most one (the worst) violation per DOF; empty when feasible.
    pub violations: Vec<Violation>,
}

impl FeasibilityReport {
    /// `true` when no DOF needs more force than attainable.
    pub fn is_feasible(&self) -> bool {
        self.violations.is_empty()
    }
}

impl fmt::Display for FeasibilityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for p in &self.peaks {
            let name = match crate::base::dof::Axis::ALL.get(p.axis) {
                Some(a) => a.name().to_string(),
                None => format!("axis {}", p.axis),
            };
            writeln!(
                f,
                "{name}: peak |v| {:.6} at {:.3} s, |a| {:.6} at {:.3} s, |j| {:.6} at {:.3} s",
                p.vel.value, p.vel.time, p.acc.value, p.acc.time, p.jerk.value, p.jerk.time
            )?;
        }
        if self.violations.is_empty() {
            writeln!(f, "feasible: peak inertial forces within the attainable range")
        } else {
            for v in &self.violations {
                writeln!(f, "INFEASIBLE: {v}")?;
            }
            Ok(())
        }
    }
}

/// Checks a mission against attainable forces (see the module doc): exact peaks ([`peaks`]); the
/// force demand is sampled every `dt` (s, > 0) plus at every knot.
pub fn check_mission(mission: &Mission, limits: &ForceLimits, dt: f64) -> Result<FeasibilityReport, GuidanceError> {
    for (k, &(lo, hi)) in limits.force.iter().enumerate() {
        if !lo.is_finite() || !hi.is_finite() || lo > hi {
            return Err(GuidanceError::InvalidParameter {
                name: format!("force[{k}] ({})", DOF_NAMES[k]),
                value: lo,
                reason: format!("need finite min <= max, got ({lo}, {hi})"),
            });
        }
        let m = limits.effective_mass[k];
        if !m.is_finite() || m <= 0.0 {
            return Err(GuidanceError::InvalidParameter {
                name: format!("effective_mass[{k}] ({})", DOF_NAMES[k]),
                value: m,
                reason: "must be a positive finite number".into(),
            });
        }
    }
    let traj = mission.trajectory();
    let peaks = peaks(traj)?;
    // worst excess per DOF: (excess, violation)
    let mut worst: [Option<(f64, Violation)>; 6] = [None; 6];
    let axes: Vec<_> = (0..4).filter_map(|a| traj.axis(a)).collect();
    if axes.len() != 4 {
        return Err(GuidanceError::RaggedValues { index: 0, expected: 4, found: axes.len() });
    }
    visit(traj, dt, |i, t| {
        let mut d = [[0.0; 7]; 4];
        for (dk, p) in d.iter_mut().zip(&axes) {
            *dk = p.eval_piece(i, t);
        }
        let psi = d[3][0];
        let (s, c) = psi.sin_cos();
        let acc = [(0, c * d[0][2] + s * d[1][2]), (1, -s * d[0][2] + c * d[1][2]), (2, d[2][2]), (5, d[3][2])];
        for (dof, a) in acc {
            let m = limits.effective_mass[dof];
            let (lo, hi) = limits.force[dof];
            let req = m * a;
            // a NaN demand would compare false with both limits and pass silently
            if !req.is_finite() {
                let times = traj.times();
                return Err(GuidanceError::TooLarge {
                    axis: None,
                    quantity: format!("{} force demand m_eff * a", DOF_NAMES[dof]),
                    piece: i,
                    start: times[i],
                    end: times[i + 1],
                    time: Some(t),
                    value: req,
                });
            }
            let excess = if req > hi {
                req - hi
            } else if req < lo {
                lo - req
            } else {
                0.0
            };
            if excess > 0.0 && worst[dof].is_none_or(|(e, _)| excess > e) {
                worst[dof] = Some((
                    excess,
                    Violation { dof, time: t, acceleration: a, effective_mass: m, required: req, min: lo, max: hi },
                ));
            }
        }
        Ok(())
    })?;
    let violations = worst.iter().flatten().map(|(_, v)| *v).collect();
    Ok(FeasibilityReport { peaks, violations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_update_refuses_nan_and_infinity() {
        let mut p = Peak::default();
        p.update(-2.0, 1.0).unwrap();
        p.update(1.5, 2.0).unwrap();
        assert_eq!(p, Peak { value: 2.0, time: 1.0 });
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let e = p.update(bad, 3.0).unwrap_err();
            assert_eq!(e.to_bits(), bad.to_bits());
            assert_eq!(p, Peak { value: 2.0, time: 1.0 }, "a refused sample leaves the peak as it was");
        }
    }
}
