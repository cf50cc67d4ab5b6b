//! Thruster physics: open-water thrust `f = theta K_T(J_a) rho D^4 |n| n` (paper eq. 1.7) with the
//! advance ratio `J_a = V_a / (n D)` (eq. 1.8), its inverse (thrust -> shaft-speed command), the
//! first-order motor lag and the quasi-static voltage model of parameters.md 2.7.
//!
//! Sign conventions: `n > 0` (rev/s) pushes along the thruster's direction `d`, `f > 0` (N) is a
//! force along `d`. `V_a` (m/s) is the speed of the thruster through the water along `d`
//! (positive when the thruster moves in the direction it pushes at `n > 0`), so `J_a > 0` whenever
//! the propeller advances along the thrust it gives: ahead (`n > 0`, `V_a > 0`, first quadrant) and
//! backing (`n < 0`, `V_a < 0`, third quadrant); `J_a < 0` in crash-back (`n < 0`, `V_a > 0`) and
//! crash-ahead (`n > 0`, `V_a < 0`). Published four-quadrant data (e.g. the Wageningen B-series)
//! fall with `J_a > 0` in both the first and the third quadrant (docs/propulsion.md 2.1). Every
//! evaluation is allocation-free.

use crate::base::math::{Vector3, Vector6};

/// The advance ratio is clamped to `[-J_CLAMP, J_CLAMP]` before `K_T` is evaluated, so that the
/// cubic fits are never extrapolated far outside their range (|J| <= 1 covers the open-water
/// fits of parameters.md 2.4; as `n -> 0` with `V_a != 0` the thrust then tends to 0 smoothly).
pub const J_CLAMP: f64 = 1.0;

/// An open-water thrust-coefficient curve `K_T(J_a)` (dimensionless).
#[derive(Debug, Clone, PartialEq)]
pub enum KtCurve {
    /// Polynomial coefficients, highest power first (`[a3, a2, a1, a0]` is `a3 J^3 + ... + a0`).
    Polynomial(Vec<f64>),
    /// `(J_a, K_T)` samples with strictly increasing `J_a`; linear interpolation, clamped at the ends.
    Table {
        /// Advance ratios, strictly increasing.
        j: Vec<f64>,
        /// `K_T` at each `j`.
        kt: Vec<f64>,
    },
}

impl KtCurve {
    /// `K_T(J)` (after clamping `J` to `[-J_CLAMP, J_CLAMP]`).
    #[inline]
    pub fn eval(&self, j: f64) -> f64 {
        let j = j.clamp(-J_CLAMP, J_CLAMP);
        match self {
            KtCurve::Polynomial(c) => c.iter().fold(0.0, |acc, a| acc * j + a),
            KtCurve::Table { j: js, kt } => crate::base::math::interp_clamped(js, kt, j),
        }
    }

    /// `(K_T(J), dK_T/dJ)`; the slope is 0 where `J` is clamped (outside `[-J_CLAMP, J_CLAMP]`
    /// or the table's range).
    #[inline]
    pub fn eval_with_slope(&self, j: f64) -> (f64, f64) {
        let clamped = !(-J_CLAMP..=J_CLAMP).contains(&j);
        let j = j.clamp(-J_CLAMP, J_CLAMP);
        match self {
            KtCurve::Polynomial(c) => {
                let (mut v, mut d) = (0.0, 0.0);
                for a in c {
                    d = d * j + v;
                    v = v * j + a;
                }
                (v, if clamped { 0.0 } else { d })
            }
            KtCurve::Table { j: js, kt } => {
                let v = crate::base::math::interp_clamped(js, kt, j);
                let last = js.len() - 1;
                if clamped || j <= js[0] || j >= js[last] {
                    return (v, 0.0);
                }
                let i = js.partition_point(|&x| x <= j) - 1;
                (v, (kt[i + 1] - kt[i]) / (js[i + 1] - js[i]))
            }
        }
    }
}

/// The physical model of one thruster (everything except its placement).
#[derive(Debug, Clone, PartialEq)]
pub struct ThrustModel {
    /// Propeller diameter `D`, m (> 0).
    pub diameter: f64,
    /// Water density `rho`, kg/m^3 (> 0).
    pub rho: f64,
    /// `K_T(J_a)` for `n > 0`.
    pub kt_forward: KtCurve,
    /// `K_T(J_a)` for `n < 0`.
    pub kt_reverse: KtCurve,
    /// Thrust-loss factor `theta` for `n > 0`, -.
    pub loss_forward: f64,
    /// Thrust-loss factor `theta` for `n < 0`, -.
    pub loss_reverse: f64,
    /// Shaft-speed limit `n_max`, rev/s (> 0).
    pub max_shaft_speed: f64,
    /// Motor time constant `tau_m`, s (0 = no lag).
    pub motor_time_constant: f64,
    /// Wake fraction `w` (0 <= w < 1), -.
    pub wake_fraction: f64,
    /// `V_max` of the voltage model, V (`None`: no voltage model).
    pub max_voltage: Option<f64>,
}

impl ThrustModel {
    /// `rho D^4`, kg m.
    #[inline]
    fn rho_d4(&self) -> f64 {
        self.rho * self.diameter.powi(4)
    }

    /// Advance ratio `J_a = V_a / (n D)` (0 at `n = 0`), -.
    #[inline]
    pub fn advance_ratio(&self, n: f64, va: f64) -> f64 {
        if n == 0.0 { 0.0 } else { va / (n * self.diameter) }
    }

    /// `theta K_T(J_a)` of the branch selected by `sign(n)`.
    #[inline]
    fn coefficient(&self, n: f64, va: f64) -> f64 {
        let j = self.advance_ratio(n, va);
        if n >= 0.0 { self.loss_forward * self.kt_forward.eval(j) } else { self.loss_reverse * self.kt_reverse.eval(j) }
    }

    /// Thrust `f = theta K_T(J_a) rho D^4 |n| n`, N, for shaft speed `n` (rev/s) and advance speed
    /// `va` (m/s). `n` is used as given (no clamping to `n_max`).
    #[inline]
    pub fn thrust(&self, n: f64, va: f64) -> f64 {
        self.coefficient(n, va) * self.rho_d4() * n.abs() * n
    }

    /// `theta K_T(0) rho D^4` of the branch of `sign(s)` (`s` = +1 or -1): the bollard constant
    /// `k0` of [`Self::shaft_speed_for_thrust`], which computes it exactly this way.
    #[inline]
    pub(crate) fn bollard_constant(&self, s: f64) -> f64 {
        self.coefficient(s, 0.0) * self.rho_d4()
    }

    /// Bollard (`J = 0`) thrust at `n = +n_max`, N: the upper force limit.
    pub fn max_thrust(&self) -> f64 {
        self.thrust(self.max_shaft_speed, 0.0)
    }

    /// Bollard thrust at `n = -n_max`, N (negative): the lower force limit.
    pub fn min_thrust(&self) -> f64 {
        self.thrust(-self.max_shaft_speed, 0.0)
    }

    /// Shaft-speed command (rev/s, within `[-n_max, n_max]`) that gives thrust `f` (N) at advance
    /// speed `va` (m/s). At `va = 0` closed form `n = sign(f) sqrt(|f| / (theta K_T(0) rho D^4))`;
    /// otherwise the scalar equation `thrust(n, va) = f` is solved on `[0, n_max]` (or
    /// `[-n_max, 0]`) by Newton's method started from the bollard value, safeguarded by a
    /// bracket with bisection (typically 3-4 steps, at most 50; no allocation). A thrust beyond what `n_max` gives returns `+-n_max`.
    pub fn shaft_speed_for_thrust(&self, f: f64, va: f64) -> f64 {
        shaft_speed_search(self, f, va)
    }

    /// Steady shaft speed of the quasi-static motor, `n_ss = n_max sat(V / V_max)`, rev/s.
    /// Returns `None` without a voltage model.
    pub fn shaft_speed_for_voltage(&self, voltage: f64) -> Option<f64> {
        let vmax = self.max_voltage?;
        Some(self.max_shaft_speed * (voltage / vmax).clamp(-1.0, 1.0))
    }

    /// Thrust at motor voltage `voltage` (V, saturated to `+-V_max`) and advance speed `va`, N.
    pub fn thrust_for_voltage(&self, voltage: f64, va: f64) -> Option<f64> {
        self.shaft_speed_for_voltage(voltage).map(|n| self.thrust(n, va))
    }

    /// Voltage command `V_d` (V, within `[-V_max, V_max]`) that gives thrust `f` at advance speed
    /// `va`: the inverse of [`Self::thrust_for_voltage`], saturated on voltage.
    pub fn voltage_for_thrust(&self, f: f64, va: f64) -> Option<f64> {
        let vmax = self.max_voltage?;
        Some(vmax * self.shaft_speed_for_thrust(f, va) / self.max_shaft_speed)
    }

    /// Factor `alpha = 1 - exp(-dt / tau_m)` of the exact discretisation of the motor lag
    /// `tau_m n_dot = n_cmd - n` over a step `dt` (s) with `n_cmd` held: `n += alpha (n_cmd - n)`.
    pub fn lag_factor(&self, dt: f64) -> f64 {
        if self.motor_time_constant <= 0.0 { 1.0 } else { 1.0 - (-dt / self.motor_time_constant).exp() }
    }
}

/// A `K_T` curve as the shaft-speed search evaluates it.
trait SlopeCurve {
    /// `(K_T(J), dK_T/dJ)` as [`KtCurve::eval_with_slope`].
    fn eval_with_slope(&self, j: f64) -> (f64, f64);
}

impl SlopeCurve for KtCurve {
    #[inline(always)]
    fn eval_with_slope(&self, j: f64) -> (f64, f64) {
        KtCurve::eval_with_slope(self, j)
    }
}

/// What the shaft-speed search reads of a thrust model: [`ThrustModel`] computes it per call,
/// [`ThrustKernel`] holds it, computed once the same way.
trait SearchModel {
    type Curve: SlopeCurve;
    fn max_shaft_speed(&self) -> f64;
    fn diameter(&self) -> f64;
    /// `theta K_T(0) rho D^4` of the branch of `s` (+1 or -1).
    fn bollard_constant(&self, s: f64) -> f64;
    /// `theta rho D^4` and the `K_T` curve of the branch of `s` (`s > 0`: forward).
    fn branch(&self, s: f64) -> (f64, &Self::Curve);
    /// `(K_T(0), dK_T/dJ(0))` of the branch of `s`.
    fn at_zero(&self, s: f64) -> (f64, f64);
}

impl SearchModel for ThrustModel {
    type Curve = KtCurve;
    #[inline(always)]
    fn max_shaft_speed(&self) -> f64 {
        self.max_shaft_speed
    }
    #[inline(always)]
    fn diameter(&self) -> f64 {
        self.diameter
    }
    #[inline(always)]
    fn bollard_constant(&self, s: f64) -> f64 {
        ThrustModel::bollard_constant(self, s)
    }
    #[inline(always)]
    fn branch(&self, s: f64) -> (f64, &KtCurve) {
        let (theta, curve) =
            if s > 0.0 { (self.loss_forward, &self.kt_forward) } else { (self.loss_reverse, &self.kt_reverse) };
        (theta * self.rho_d4(), curve)
    }
    #[inline(always)]
    fn at_zero(&self, s: f64) -> (f64, f64) {
        self.branch(s).1.eval_with_slope(0.0)
    }
}

/// [`ThrustModel::shaft_speed_for_thrust`] on the values `m` gives (see there).
#[inline(always)]
fn shaft_speed_search<M: SearchModel>(model: &M, f: f64, va: f64) -> f64 {
    if f == 0.0 || !f.is_finite() {
        return 0.0;
    }
    let s = f.signum();
    let nmax = model.max_shaft_speed();
    let k0 = model.bollard_constant(s);
    if k0 <= 0.0 {
        return 0.0;
    }
    let bollard = (f.abs() / k0).sqrt().min(nmax);
    if va == 0.0 {
        return s * bollard;
    }
    // Solve g(m) = s thrust(s m, va) - |f| = 0 on m in [0, nmax] by Newton's method on the
    // analytic derivative, safeguarded by a bracket (bisection when a step leaves it).
    let (c, curve) = model.branch(s);
    let target = f.abs();
    // For n = s m: J = s va / (m D) = w / m; thrust magnitude c K(J) m^2;
    // d/dm [K(J) m^2] = 2 m K(J) - K'(J) w.
    let w = s * va / model.diameter();
    let g = |m: f64| -> (f64, f64) {
        if m <= 0.0 {
            return (-target, 0.0);
        }
        let (k, dk) = curve.eval_with_slope(w / m);
        (c * k * m * m - target, c * (2.0 * m * k - dk * w))
    };
    let (gmax, _) = g(nmax);
    if gmax <= 0.0 {
        return s * nmax;
    }
    let (mut a, mut b) = (0.0, nmax);
    // Start from the linearised curve K ~ K0 + K1 J: c (K0 m^2 + K1 w m) = |f|.
    let (k0, k1) = model.at_zero(s);
    let disc = (k1 * w) * (k1 * w) + 4.0 * k0 * target / c;
    let lin = (-k1 * w + disc.max(0.0).sqrt()) / (2.0 * k0);
    let mut m = if lin.is_finite() && lin > 0.0 && lin < nmax { lin } else { bollard };
    for _ in 0..50 {
        let (gm, dg) = g(m);
        if gm.abs() <= 1e-12 * target {
            return s * m;
        }
        if gm < 0.0 {
            a = m;
        } else {
            b = m;
        }
        let newton = if dg > 0.0 { m - gm / dg } else { f64::NAN };
        m = if newton > a && newton < b { newton } else { 0.5 * (a + b) };
        if b - a <= 1e-14 * nmax {
            break;
        }
    }
    s * m
}

/// Coefficients a [`ThrustKernel`] holds per `K_T` polynomial (a cubic; shorter ones are padded).
pub(crate) const KERNEL_COEFFICIENTS: usize = 4;

/// A [`ThrustModel`]'s per-call constants hoisted out of the per-step loops: `rho D^4`, the
/// bollard constants `theta K_T(0) rho D^4` of both branches and, for polynomial `K_T` curves of
/// at most [`KERNEL_COEFFICIENTS`] coefficients, the coefficients in a fixed-size array (no
/// `Vec`, no enum match). Each constant is computed once by the same expression the model
/// evaluates per call, so [`Self::thrust`] and [`Self::bollard_shaft_speed`] equal
/// [`ThrustModel::thrust`] and [`ThrustModel::shaft_speed_for_thrust`] (at `va = 0`) bit for
/// bit. Models with a table or a longer polynomial keep the model's own evaluation
/// ([`Self::is_polynomial`] is `false`; the caller then uses [`ThrustModel::thrust`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ThrustKernel {
    pub(crate) diameter: f64,
    pub(crate) rho_d4: f64,
    pub(crate) loss_forward: f64,
    pub(crate) loss_reverse: f64,
    pub(crate) kt_forward: Padded,
    pub(crate) kt_reverse: Padded,
    polynomial: bool,
    /// `n_max`, rev/s.
    pub(crate) max_shaft_speed: f64,
    pub(crate) bollard_forward: f64,
    pub(crate) bollard_reverse: f64,
    /// `theta rho D^4` of each branch.
    scale_forward: f64,
    scale_reverse: f64,
    /// `(K_T(0), dK_T/dJ(0))` of each branch.
    at_zero_forward: (f64, f64),
    at_zero_reverse: (f64, f64),
}

/// The coefficients of a polynomial `K_T` curve, highest power first, padded in front to
/// [`KERNEL_COEFFICIENTS`] (see [`padded`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Padded(pub(crate) [f64; KERNEL_COEFFICIENTS]);

impl SlopeCurve for Padded {
    /// [`KtCurve::eval_with_slope`]'s polynomial branch (the padding keeps `(v, d) = (+0, +0)`
    /// for every finite `j`, as [`padded`] keeps `v`).
    #[inline(always)]
    fn eval_with_slope(&self, j: f64) -> (f64, f64) {
        let clamped = !(-J_CLAMP..=J_CLAMP).contains(&j);
        let j = j.clamp(-J_CLAMP, J_CLAMP);
        let (mut v, mut d) = (0.0, 0.0);
        for a in &self.0 {
            d = d * j + v;
            v = v * j + a;
        }
        (v, if clamped { 0.0 } else { d })
    }
}

impl SearchModel for ThrustKernel {
    type Curve = Padded;
    #[inline(always)]
    fn max_shaft_speed(&self) -> f64 {
        self.max_shaft_speed
    }
    #[inline(always)]
    fn diameter(&self) -> f64 {
        self.diameter
    }
    #[inline(always)]
    fn bollard_constant(&self, s: f64) -> f64 {
        if s > 0.0 { self.bollard_forward } else { self.bollard_reverse }
    }
    #[inline(always)]
    fn branch(&self, s: f64) -> (f64, &Padded) {
        if s > 0.0 { (self.scale_forward, &self.kt_forward) } else { (self.scale_reverse, &self.kt_reverse) }
    }
    #[inline(always)]
    fn at_zero(&self, s: f64) -> (f64, f64) {
        if s > 0.0 { self.at_zero_forward } else { self.at_zero_reverse }
    }
}

/// The coefficients of a polynomial curve of 1..=[`KERNEL_COEFFICIENTS`] coefficients, padded in
/// front with `+0.0`: Horner's fold from `acc = +0.0` keeps `acc = 0.0 * j + 0.0 = +0.0` through
/// the padding for every finite `j` (and NaN stays NaN), so the padded fold is the fold.
fn padded(curve: &KtCurve) -> Option<[f64; KERNEL_COEFFICIENTS]> {
    match curve {
        KtCurve::Polynomial(c) if (1..=KERNEL_COEFFICIENTS).contains(&c.len()) => {
            let mut p = [0.0; KERNEL_COEFFICIENTS];
            p[KERNEL_COEFFICIENTS - c.len()..].copy_from_slice(c);
            Some(p)
        }
        _ => None,
    }
}

/// [`KtCurve::eval`]'s polynomial fold on padded coefficients (`j` already clamped).
#[inline(always)]
fn horner(c: &[f64; KERNEL_COEFFICIENTS], j: f64) -> f64 {
    let mut acc = 0.0;
    for a in c {
        acc = acc * j + a;
    }
    acc
}

impl ThrustKernel {
    /// The kernel of `model`.
    pub(crate) fn new(model: &ThrustModel) -> Self {
        let (f, r) = (padded(&model.kt_forward), padded(&model.kt_reverse));
        Self {
            diameter: model.diameter,
            rho_d4: model.rho_d4(),
            loss_forward: model.loss_forward,
            loss_reverse: model.loss_reverse,
            kt_forward: Padded(f.unwrap_or_default()),
            kt_reverse: Padded(r.unwrap_or_default()),
            polynomial: f.is_some() && r.is_some(),
            max_shaft_speed: model.max_shaft_speed,
            bollard_forward: model.bollard_constant(1.0),
            bollard_reverse: model.bollard_constant(-1.0),
            scale_forward: SearchModel::branch(model, 1.0).0,
            scale_reverse: SearchModel::branch(model, -1.0).0,
            at_zero_forward: model.kt_forward.eval_with_slope(0.0),
            at_zero_reverse: model.kt_reverse.eval_with_slope(0.0),
        }
    }

    /// [`ThrustModel::shaft_speed_for_thrust`], bit for bit, for a kernel with
    /// [`Self::is_polynomial`]: the same search on the constants computed once.
    #[inline]
    pub(crate) fn shaft_speed_for_thrust(&self, f: f64, va: f64) -> f64 {
        shaft_speed_search(self, f, va)
    }

    /// `true` when [`Self::thrust`] may be used (both curves polynomial, short enough).
    #[inline(always)]
    pub(crate) fn is_polynomial(&self) -> bool {
        self.polynomial
    }

    /// [`ThrustModel::thrust`], bit for bit, for a kernel with [`Self::is_polynomial`].
    #[inline(always)]
    pub(crate) fn thrust(&self, n: f64, va: f64) -> f64 {
        let j = if n == 0.0 { 0.0 } else { va / (n * self.diameter) };
        let j = j.clamp(-J_CLAMP, J_CLAMP);
        let coefficient = if n >= 0.0 {
            self.loss_forward * horner(&self.kt_forward.0, j)
        } else {
            self.loss_reverse * horner(&self.kt_reverse.0, j)
        };
        coefficient * self.rho_d4 * n.abs() * n
    }

    /// [`ThrustModel::shaft_speed_for_thrust`] at `va = 0` (the bollard map), bit for bit, for
    /// any curve: `sign(f) sqrt(|f| / k0)` clipped to `n_max`.
    #[inline(always)]
    pub(crate) fn bollard_shaft_speed(&self, f: f64) -> f64 {
        if f == 0.0 || !f.is_finite() {
            return 0.0;
        }
        let s = f.signum();
        // `bollard_constant(s)` for s = +1 / -1 (f.signum() of a finite non-zero f is one of them)
        let k0 = if s > 0.0 { self.bollard_forward } else { self.bollard_reverse };
        if k0 <= 0.0 {
            return 0.0;
        }
        s * (f.abs() / k0).sqrt().min(self.max_shaft_speed)
    }
}

/// Advance speed `V_a = (1 - w) d . (v + omega x l - v_c)`, m/s, of a thruster at `position` `l`
/// (m, frame `O`) with unit `direction` `d`, for body velocity `nu = [u, v, w, p, q, r]` (body
/// axes about `O`) and current `current_body` (m/s, body axes).
#[inline]
pub fn advance_speed(nu: &Vector6, current_body: &Vector3, position: &Vector3, direction: &Vector3, wake: f64) -> f64 {
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let rel = v + w.cross(position) - current_body;
    (1.0 - wake) * direction.dot(&rel)
}
