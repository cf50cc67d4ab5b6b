//! Observations of the combined body through rigid offsets from its origin `O`: the measurement
//! functions `h(x)` and their analytic Jacobians `H = dh/dx`.
//!
//! Notation: `x = [eta; nu]`, `eta = [p; Theta]` (NED position of `O`, zyx Euler angles
//! `Theta = [phi, theta, psi]`), `nu = [v; omega]` (body axes), `R = R_zyx(Theta)` body -> NED,
//! `T = T_zyx(phi, theta)` with `Theta_dot = T omega` (Fossen 2021, eqs. 2.18 and 2.41), `S(a)` the
//! cross-product matrix. A sensor sits at `r` (body axes, m, from `O`); its axes are turned by the
//! mount `M` (sensor axes -> body axes).
//!
//! Every Jacobian follows from one identity: a small rotation `delta omega` (body axes) changes
//! `R` by `R S(delta omega)`, and `delta omega = T^-1 delta Theta`:
//!
//! | kind | `h(x)` | non-zero block of `H` |
//! |---|---|---|
//! | `Position` | `p + R r` | `d/dp = I`, `d/dTheta = -R S(r) T^-1` |
//! | `Depth` | third row of `p + R r` | third row of the same |
//! | `Attitude` | zyx angles of `R M` | `d/dTheta = T(Theta_s) M^T T(Theta)^-1` |
//! | `AngularRate` | `M^T omega` | `d/domega = M^T` |
//! | `Velocity` | `M^T (v + omega x r)` | `d/dv = M^T`, `d/domega = -M^T S(r)` |
//!
//! (The attitude row: the sensor frame `Q = R M` turns as `Q S(M^T delta omega)`, and its own
//! angles change by `T(Theta_s)` times that sensor-axes rotation.) Each non-zero block lies in
//! the six `eta` columns or in the six `nu` columns, which the update exploits
//! (see `update.rs`). The tests compare every `H` with central differences of `h`.

use nalgebra::SMatrix;

use crate::base::math::{Matrix3, Vector3, Vector12, skew};
use crate::model::kinematics::angle_sin_cos;
use crate::model::kinematics::{euler_singular, rzyx_sc, wrap_to_pi};

/// 3 x 6 matrix: the non-zero block of an observation Jacobian.
pub type Matrix3x6 = SMatrix<f64, 3, 6>;
/// 3 x 12 matrix: a full observation Jacobian (rows beyond [`Observation::dim`] are zero).
pub type Matrix3x12 = SMatrix<f64, 3, 12>;

/// What a sensor measured, where it sits on the combined body, and its 1-sigma noise.
///
/// Build an [`Observation`] from it with [`Observation::new`], which checks every field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Measurement {
    /// NED position of a body point (USBL, GNSS antenna), m.
    Position {
        /// The sensor point from `O`, body axes, m.
        point: Vector3,
        /// Measured NED position of the point, m.
        value: Vector3,
        /// 1-sigma of each NED component, m (positive).
        std: Vector3,
    },
    /// Depth (NED `z`, positive down, 0 at the still-water surface) of a body point (pressure
    /// sensor), m.
    Depth {
        /// The sensor point from `O`, body axes, m.
        point: Vector3,
        /// Measured depth of the point, m.
        value: f64,
        /// 1-sigma, m (positive).
        std: f64,
    },
    /// zyx Euler angles of a sensor frame (AHRS, gyro-compass), rad. The angle residuals are
    /// wrapped to `(-pi, pi]`.
    Attitude {
        /// Sensor axes -> body axes (a rotation matrix).
        mount: Matrix3,
        /// Measured `[phi, theta, psi]` of the sensor frame w.r.t. NED, rad
        /// (`|theta| < 90 deg`).
        value: Vector3,
        /// 1-sigma of each angle, rad (positive).
        std: Vector3,
    },
    /// Angular velocity of the body in the sensor axes (gyro), rad/s.
    AngularRate {
        /// Sensor axes -> body axes (a rotation matrix).
        mount: Matrix3,
        /// Measured angular velocity, sensor axes, rad/s.
        value: Vector3,
        /// 1-sigma of each component, rad/s (positive).
        std: Vector3,
    },
    /// Velocity over ground of a body point in the sensor axes (DVL in bottom lock), m/s.
    Velocity {
        /// The sensor point from `O`, body axes, m.
        point: Vector3,
        /// Sensor axes -> body axes (a rotation matrix).
        mount: Matrix3,
        /// Measured velocity of the point over ground, sensor axes, m/s.
        value: Vector3,
        /// 1-sigma of each component, m/s (positive).
        std: Vector3,
    },
}

/// A checked [`Measurement`] with the time at which it was valid.
///
/// Only [`Observation::new`] (and the shorthands that call it) build one, so every observation
/// the filter sees has finite values, positive finite standard deviations and rotation mounts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    t_valid: f64,
    measurement: Measurement,
    /// `mount` is exactly the identity (skips the angle extraction of `Attitude`).
    identity_mount: bool,
}

/// An observation linearized at a state: the residual `z - h(x)` (wrapped for angles), the
/// non-zero block of `H` and its column offset, and the measurement variances.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Linearized {
    /// 1 (depth) or 3.
    pub dim: usize,
    /// `z - h(x)`; rows beyond `dim` are zero.
    pub residual: Vector3,
    /// `H = [0 .. block .. 0]`: the 6 columns from `col`; rows beyond `dim` are zero.
    pub block: Matrix3x6,
    /// 0 (the `eta` columns) or 6 (the `nu` columns).
    pub col: usize,
    /// `std^2` per row.
    pub variance: Vector3,
}

/// [`wrap_to_pi`] bit for bit, without the library's remainder for `|a| < 2 pi` (where
/// `a rem_euclid 2 pi` is `a`, or `a + 2 pi` for a negative `a`, exactly as the remainder
/// gives them).
#[inline(always)]
pub(crate) fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    if a > -tau && a < tau {
        let mut w = if a < 0.0 { a + tau } else { a };
        if w > std::f64::consts::PI {
            w -= tau;
        }
        w
    } else {
        wrap_to_pi(a)
    }
}

/// [`euler_singular`] without its cosine for `|theta| <= 1` rad, where the cosine is at
/// least `cos 1 = 0.54` and so far above the margin's sine (a test pins the margin).
#[inline(always)]
pub(crate) fn pitch_singular(theta: f64) -> bool {
    (theta.abs() > 1.0 || theta.is_nan()) && euler_singular(theta)
}

fn check_vec(what: &str, field: &str, v: &Vector3, unit: &str) -> Result<(), String> {
    for (i, c) in v.iter().enumerate() {
        if !c.is_finite() {
            return Err(format!("{what}: {field}[{i}] must be finite, got {c} {unit}"));
        }
    }
    Ok(())
}

fn check_std(what: &str, v: &Vector3, unit: &str) -> Result<(), String> {
    for (i, c) in v.iter().enumerate() {
        if !(c.is_finite() && *c > 0.0) {
            return Err(format!("{what}: std[{i}] must be positive and finite, got {c} {unit}"));
        }
    }
    Ok(())
}

fn check_mount(what: &str, m: &Matrix3) -> Result<(), String> {
    if !m.iter().all(|c| c.is_finite()) {
        return Err(format!("{what}: mount has a non-finite entry"));
    }
    let off = (m.transpose() * m - Matrix3::identity()).abs().max();
    let det = m.determinant();
    if off > 1e-9 || (det - 1.0).abs() > 1e-9 {
        return Err(format!(
            "{what}: mount must be a rotation matrix (M^T M = I, det M = +1), got |M^T M - I| = {off:.3e}, det = {det}"
        ));
    }
    Ok(())
}

impl Observation {
    /// Check `measurement` and stamp it with `t_valid` (s, the filter's clock): every value and
    /// point finite, every `std` positive and finite, every mount a rotation (to 1e-9), an attitude
    /// `theta` away from +-90 deg. The error names the field at fault.
    pub fn new(t_valid: f64, measurement: Measurement) -> Result<Self, String> {
        Self::checked(t_valid, measurement, None)
    }

    /// [`Self::new`], the point and mount checked only without `identity` (which then gives
    /// whether the mount, already checked, is the identity).
    fn checked(t_valid: f64, measurement: Measurement, identity: Option<bool>) -> Result<Self, String> {
        let geometry = identity.is_none();
        if !t_valid.is_finite() {
            return Err(format!("observation: t_valid must be finite, got {t_valid} s"));
        }
        let mut identity_mount = false;
        match &measurement {
            Measurement::Position { point, value, std } => {
                let w = "position observation";
                check_vec(w, "point", point, "m")?;
                check_vec(w, "value", value, "m")?;
                check_std(w, std, "m")?;
            }
            Measurement::Depth { point, value, std } => {
                let w = "depth observation";
                check_vec(w, "point", point, "m")?;
                if !value.is_finite() {
                    return Err(format!("{w}: value must be finite, got {value} m"));
                }
                if !(std.is_finite() && *std > 0.0) {
                    return Err(format!("{w}: std must be positive and finite, got {std} m"));
                }
            }
            Measurement::Attitude { mount, value, std } => {
                let w = "attitude observation";
                if geometry {
                    check_mount(w, mount)?;
                }
                check_vec(w, "value", value, "rad")?;
                check_std(w, std, "rad")?;
                if pitch_singular(value[1]) {
                    return Err(format!("{w}: value[1] (theta) must be away from +-90 deg, got {} rad", value[1]));
                }
                identity_mount = identity.unwrap_or_else(|| *mount == Matrix3::identity());
            }
            Measurement::AngularRate { mount, value, std } => {
                let w = "angular-rate observation";
                if geometry {
                    check_mount(w, mount)?;
                }
                check_vec(w, "value", value, "rad/s")?;
                check_std(w, std, "rad/s")?;
                identity_mount = identity.unwrap_or_else(|| *mount == Matrix3::identity());
            }
            Measurement::Velocity { point, mount, value, std } => {
                let w = "velocity observation";
                if geometry {
                    check_vec(w, "point", point, "m")?;
                    check_mount(w, mount)?;
                }
                check_vec(w, "value", value, "m/s")?;
                check_std(w, std, "m/s")?;
                identity_mount = identity.unwrap_or_else(|| *mount == Matrix3::identity());
            }
        }
        Ok(Self { t_valid, measurement, identity_mount })
    }

    /// Shorthand for [`Measurement::Position`].
    pub fn position(t_valid: f64, point: Vector3, value: Vector3, std: Vector3) -> Result<Self, String> {
        Self::new(t_valid, Measurement::Position { point, value, std })
    }

    /// Shorthand for [`Measurement::Depth`].
    pub fn depth(t_valid: f64, point: Vector3, value: f64, std: f64) -> Result<Self, String> {
        Self::new(t_valid, Measurement::Depth { point, value, std })
    }

    /// Shorthand for [`Measurement::Attitude`].
    pub fn attitude(t_valid: f64, mount: Matrix3, value: Vector3, std: Vector3) -> Result<Self, String> {
        Self::new(t_valid, Measurement::Attitude { mount, value, std })
    }

    /// Shorthand for [`Measurement::AngularRate`].
    pub fn angular_rate(t_valid: f64, mount: Matrix3, value: Vector3, std: Vector3) -> Result<Self, String> {
        Self::new(t_valid, Measurement::AngularRate { mount, value, std })
    }

    /// Shorthand for [`Measurement::Velocity`].
    pub fn velocity(
        t_valid: f64,
        point: Vector3,
        mount: Matrix3,
        value: Vector3,
        std: Vector3,
    ) -> Result<Self, String> {
        Self::new(t_valid, Measurement::Velocity { point, mount, value, std })
    }

    /// The same observation valid at `t_valid` (s): for a sensor whose layout and noise stay
    /// fixed, checked once, then re-stamped (only `t_valid` is checked).
    pub fn with_t_valid(&self, t_valid: f64) -> Result<Self, String> {
        if !t_valid.is_finite() {
            return Err(format!("observation: t_valid must be finite, got {t_valid} s"));
        }
        Ok(Self { t_valid, ..*self })
    }

    /// The same sensor's reading `value` with `std` (the units of [`Self::value`]; for depth
    /// only `[0]`), valid at `t_valid`: the point and mount of this observation, checked when it
    /// was built, are kept, and only the reading is checked (a sensor's observations differ in
    /// nothing else, so its template is checked once).
    pub fn with_reading(&self, t_valid: f64, value: Vector3, std: Vector3) -> Result<Self, String> {
        let mut m = self.measurement;
        match &mut m {
            Measurement::Position { value: v, std: s, .. }
            | Measurement::Attitude { value: v, std: s, .. }
            | Measurement::AngularRate { value: v, std: s, .. }
            | Measurement::Velocity { value: v, std: s, .. } => {
                *v = value;
                *s = std;
            }
            Measurement::Depth { value: v, std: s, .. } => {
                *v = value[0];
                *s = std[0];
            }
        }
        Self::checked(t_valid, m, Some(self.identity_mount))
    }

    /// The same observation with the measured value `value` (the units of
    /// [`Self::value`]; for depth only `value[0]` counts), checked finite.
    pub fn with_value(&self, value: Vector3) -> Result<Self, String> {
        let mut m = self.measurement;
        match &mut m {
            Measurement::Position { value: v, .. }
            | Measurement::Attitude { value: v, .. }
            | Measurement::AngularRate { value: v, .. }
            | Measurement::Velocity { value: v, .. } => *v = value,
            Measurement::Depth { value: v, .. } => *v = value[0],
        }
        Self::new(self.t_valid, m)
    }

    /// The time at which the measurement was valid, s (the filter's clock).
    pub fn t_valid(&self) -> f64 {
        self.t_valid
    }

    /// The measurement.
    pub fn measurement(&self) -> &Measurement {
        &self.measurement
    }

    /// Number of scalar components: 1 for `Depth`, else 3.
    pub fn dim(&self) -> usize {
        match self.measurement {
            Measurement::Depth { .. } => 1,
            _ => 3,
        }
    }

    /// The measured value `z` (rows beyond [`Self::dim`] are zero).
    pub fn value(&self) -> Vector3 {
        match self.measurement {
            Measurement::Position { value, .. }
            | Measurement::Attitude { value, .. }
            | Measurement::AngularRate { value, .. }
            | Measurement::Velocity { value, .. } => value,
            Measurement::Depth { value, .. } => Vector3::new(value, 0.0, 0.0),
        }
    }

    /// The predicted measurement `h(x)` (units of the measurement; rows beyond [`Self::dim`]
    /// are zero). Attitude angles come out as `phi, psi` in `(-pi, pi]`, `theta` in
    /// `[-pi/2, pi/2]`.
    pub fn h(&self, x: &Vector12) -> Vector3 {
        self.eval(x, false).0
    }

    /// The analytic Jacobian `H = dh/dx` at `x` (rows beyond [`Self::dim`] are zero).
    pub fn jacobian(&self, x: &Vector12) -> Matrix3x12 {
        let l = self.linearize(x);
        let mut h = Matrix3x12::zeros();
        h.fixed_view_mut::<3, 6>(0, l.col).copy_from(&l.block);
        h
    }

    /// The residual `z - h(x)`, with the angle components of an attitude wrapped to `(-pi, pi]`.
    pub fn residual(&self, x: &Vector12) -> Vector3 {
        self.linearize(x).residual
    }

    /// Residual, Jacobian block and variances at `x`. A plain inline hint: forced into the AVX2
    /// update (`#[inline(always)]`, 0.8k instructions per step less), it made LLVM emit a VEX
    /// `vmovq` register form that valgrind 3.19 cannot decode, which stopped the instruction
    /// counts of `scripts/step-cost.sh`.
    #[inline]
    pub(crate) fn linearize(&self, x: &Vector12) -> Linearized {
        let (hx, block, col) = self.eval(x, true);
        let z = self.value();
        let mut residual = z - hx;
        let (dim, variance) = match self.measurement {
            Measurement::Depth { std, .. } => {
                residual[1] = 0.0;
                residual[2] = 0.0;
                (1, Vector3::new(std * std, 0.0, 0.0))
            }
            Measurement::Attitude { std, .. } => {
                residual = residual.map(wrap_angle);
                (3, std.component_mul(&std))
            }
            Measurement::Position { std, .. }
            | Measurement::AngularRate { std, .. }
            | Measurement::Velocity { std, .. } => (3, std.component_mul(&std)),
        };
        Linearized { dim, residual, block, col, variance }
    }

    /// `h(x)`, and (if `with_jacobian`) the non-zero block of `H` with its column offset.
    #[inline]
    fn eval(&self, x: &Vector12, with_jacobian: bool) -> (Vector3, Matrix3x6, usize) {
        let mut block = Matrix3x6::zeros();
        match &self.measurement {
            Measurement::Position { point, .. } | Measurement::Depth { point, .. } => {
                let (sc_phi, sc_theta) = (angle_sin_cos(x[3]), angle_sin_cos(x[4]));
                let r = rzyx_sc(sc_phi, sc_theta, angle_sin_cos(x[5]));
                let p = Vector3::new(x[0], x[1], x[2]);
                let mut hx = p + r * point;
                if with_jacobian {
                    block.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
                    let d_theta = -(r * skew(point)) * t_inverse(sc_phi, sc_theta);
                    block.fixed_view_mut::<3, 3>(0, 3).copy_from(&d_theta);
                }
                if matches!(self.measurement, Measurement::Depth { .. }) {
                    hx = Vector3::new(hx[2], 0.0, 0.0);
                    let row = block.row(2).into_owned();
                    block = Matrix3x6::zeros();
                    block.set_row(0, &row);
                }
                (hx, block, 0)
            }
            Measurement::Attitude { mount, .. } => {
                let (phi, theta, psi) = (x[3], x[4], x[5]);
                if self.identity_mount {
                    // the sensor frame is the body frame: h = Theta, H = I (T(Theta) I T^-1(Theta))
                    if with_jacobian {
                        block.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
                    }
                    return (Vector3::new(phi, theta, psi), block, 0);
                }
                let (sc_phi, sc_theta) = (angle_sin_cos(phi), angle_sin_cos(theta));
                let q = rzyx_sc(sc_phi, sc_theta, angle_sin_cos(psi)) * mount;
                // the sensor's angles (Fossen 2021, eq. 2.22 ff.), pitch by atan2 of
                // (sin, cos) = (-q31, |(q32, q33)|), robust near +-90 deg
                let c_s = q[(2, 1)].hypot(q[(2, 2)]);
                let hx = Vector3::new(q[(2, 1)].atan2(q[(2, 2)]), (-q[(2, 0)]).atan2(c_s), q[(1, 0)].atan2(q[(0, 0)]));
                if with_jacobian {
                    // T(Theta_s) from the same entries: s(phi_s) = q32 / c, c(phi_s) = q33 / c,
                    // tan(theta_s) = -q31 / c
                    let (sp, cp, tt) = (q[(2, 1)] / c_s, q[(2, 2)] / c_s, -q[(2, 0)] / c_s);
                    let t_s = Matrix3::new(1.0, sp * tt, cp * tt, 0.0, cp, -sp, 0.0, sp / c_s, cp / c_s);
                    let d = t_s * mount.transpose() * t_inverse(sc_phi, sc_theta);
                    block.fixed_view_mut::<3, 3>(0, 3).copy_from(&d);
                }
                (hx, block, 0)
            }
            Measurement::AngularRate { mount, .. } => {
                let omega = Vector3::new(x[9], x[10], x[11]);
                if self.identity_mount {
                    if with_jacobian {
                        block.fixed_view_mut::<3, 3>(0, 3).copy_from(&Matrix3::identity());
                    }
                    return (omega, block, 6);
                }
                let mt = mount.transpose();
                if with_jacobian {
                    block.fixed_view_mut::<3, 3>(0, 3).copy_from(&mt);
                }
                (mt * omega, block, 6)
            }
            Measurement::Velocity { point, mount, .. } => {
                let v = Vector3::new(x[6], x[7], x[8]);
                let omega = Vector3::new(x[9], x[10], x[11]);
                let mt = mount.transpose();
                let hx = mt * (v + omega.cross(point));
                if with_jacobian {
                    block.fixed_view_mut::<3, 3>(0, 0).copy_from(&mt);
                    block.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(mt * skew(point))));
                }
                (hx, block, 6)
            }
        }
    }
}

/// `T_zyx^-1` (Fossen 2021, eq. 2.41) from the sines and cosines of roll and pitch.
#[inline]
fn t_inverse((sp, cp): (f64, f64), (st, ct): (f64, f64)) -> Matrix3 {
    Matrix3::new(1.0, 0.0, -st, 0.0, cp, ct * sp, 0.0, -sp, ct * cp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kinematics::{rzyx, tzyx_inverse};
    use std::f64::consts::FRAC_PI_2;

    fn state() -> Vector12 {
        // a non-trivial attitude (every angle well away from 0 and from the singularity)
        Vector12::from_column_slice(&[3.0, -2.0, 15.0, 0.4, -0.6, 2.3, 0.8, -0.3, 0.2, 0.15, -0.25, 0.35])
    }

    fn mount() -> Matrix3 {
        rzyx(0.3, -0.2, 1.1)
    }

    fn all_kinds(t: f64) -> Vec<Observation> {
        let p = Vector3::new(1.2, -0.7, 0.4);
        let s = Vector3::new(0.1, 0.2, 0.3);
        vec![
            Observation::position(t, p, Vector3::zeros(), s).unwrap(),
            Observation::depth(t, p, 0.0, 0.1).unwrap(),
            Observation::attitude(t, mount(), Vector3::zeros(), s).unwrap(),
            Observation::attitude(t, Matrix3::identity(), Vector3::zeros(), s).unwrap(),
            Observation::angular_rate(t, mount(), Vector3::zeros(), s).unwrap(),
            Observation::angular_rate(t, Matrix3::identity(), Vector3::zeros(), s).unwrap(),
            Observation::velocity(t, p, mount(), Vector3::zeros(), s).unwrap(),
            Observation::velocity(t, p, Matrix3::identity(), Vector3::zeros(), s).unwrap(),
        ]
    }

    #[test]
    fn the_fast_angle_helpers_are_the_library_ones() {
        use crate::model::kinematics::EULER_SINGULARITY_MARGIN;
        // the cosine of |theta| <= 1 is above the margin's sine: nothing singular there
        assert!(1f64.cos() > 10.0 * EULER_SINGULARITY_MARGIN.sin());
        let tau = std::f64::consts::TAU;
        let mut cases = vec![0.0, -0.0, tau, -tau, std::f64::consts::PI, -std::f64::consts::PI, 1.0, -1.0, 1.5, -1.5];
        cases.extend([FRAC_PI_2, -FRAC_PI_2, 1e300, -1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        cases.extend([tau - 1e-15, -tau + 1e-15, std::f64::consts::PI + 1e-15, 100.0, -100.0]);
        let mut rng = crate::base::random::SplitMix64::new(9);
        for _ in 0..20_000 {
            cases.push(rng.range(-8.0, 8.0));
        }
        for a in cases {
            assert_eq!(wrap_angle(a).to_bits(), wrap_to_pi(a).to_bits(), "wrap {a}");
            assert_eq!(pitch_singular(a), euler_singular(a), "singular {a}");
        }
    }

    #[test]
    fn local_t_inverse_is_the_kinematics_one() {
        let (phi, theta) = (0.4f64, -0.7f64);
        assert_eq!(t_inverse(angle_sin_cos(phi), angle_sin_cos(theta)), tzyx_inverse(phi, theta));
    }

    #[test]
    fn jacobians_match_central_differences() {
        let x = state();
        for o in all_kinds(0.0) {
            let h = o.jacobian(&x);
            let mut fd = Matrix3x12::zeros();
            for j in 0..12 {
                let e = 1e-6 * (1.0 + x[j].abs());
                let mut xp = x;
                let mut xm = x;
                xp[j] += e;
                xm[j] -= e;
                let d = (o.h(&xp) - o.h(&xm)) / (2.0 * e);
                fd.set_column(j, &d);
            }
            let scale = h.abs().max().max(1.0);
            let err = (h - fd).abs().max();
            assert!(
                err < 1e-6 * scale,
                "{:?}: |H - FD| = {err:e} (scale {scale})\nH = {h}\nFD = {fd}",
                o.measurement()
            );
            assert!(h.abs().max() > 0.1, "{:?}: Jacobian is all zero", o.measurement());
        }
    }

    #[test]
    fn position_of_a_point_by_hand() {
        // yaw 90 deg: body x points east, body y points south... (NED: y east) -> R e_x = e_y,
        // R e_y = -e_x; the point (1, 2, 3) is at p + (-2, 1, 3)
        let mut x = Vector12::zeros();
        x[0] = 10.0;
        x[1] = 20.0;
        x[2] = 5.0;
        x[5] = FRAC_PI_2;
        let o =
            Observation::position(0.0, Vector3::new(1.0, 2.0, 3.0), Vector3::zeros(), Vector3::repeat(1.0)).unwrap();
        assert!((o.h(&x) - Vector3::new(8.0, 21.0, 8.0)).norm() < 1e-12);
        // pitch 90 deg nose up would put body x at -z (up); use 30 deg: z of a point 2 m ahead
        // is z_O - 2 sin 30 = z_O - 1
        let mut x = Vector12::zeros();
        x[2] = 5.0;
        x[4] = 30f64.to_radians();
        let d = Observation::depth(0.0, Vector3::new(2.0, 0.0, 0.0), 0.0, 1.0).unwrap();
        assert!((d.h(&x)[0] - 4.0).abs() < 1e-12);
        assert_eq!(d.dim(), 1);
    }

    #[test]
    fn attitude_of_a_turned_sensor_by_hand() {
        // body yawed 30 deg, sensor mounted turned 40 deg in yaw: it reads 70 deg of yaw
        let mut x = Vector12::zeros();
        x[5] = 30f64.to_radians();
        let o = Observation::attitude(0.0, rzyx(0.0, 0.0, 40f64.to_radians()), Vector3::zeros(), Vector3::repeat(0.01))
            .unwrap();
        assert!((o.h(&x) - Vector3::new(0.0, 0.0, 70f64.to_radians())).norm() < 1e-12);
        // a sensor rolled 180 deg (upside down) on a level body reads roll pi
        let o =
            Observation::attitude(0.0, rzyx(std::f64::consts::PI, 0.0, 0.0), Vector3::zeros(), Vector3::repeat(0.01))
                .unwrap();
        let h = o.h(&Vector12::zeros());
        assert!((h[0].abs() - std::f64::consts::PI).abs() < 1e-12 && h[1].abs() < 1e-12 && h[2].abs() < 1e-12);
    }

    #[test]
    fn attitude_residual_is_wrapped() {
        let mut x = Vector12::zeros();
        x[5] = 3.1;
        let o = Observation::attitude(0.0, Matrix3::identity(), Vector3::new(0.0, 0.0, -3.1), Vector3::repeat(0.01))
            .unwrap();
        // -3.1 - 3.1 = -6.2 -> -6.2 + 2 pi = 0.0832
        assert!((o.residual(&x)[2] - (-6.2 + std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn dvl_reads_rotation_velocity_of_its_point() {
        // pure yaw rate r = 0.5 rad/s, DVL 2 m ahead: the point moves 1 m/s to starboard; the DVL
        // is mounted turned +90 deg in yaw (its x is the body's starboard): it reads (1, 0, 0)
        let mut x = Vector12::zeros();
        x[11] = 0.5;
        let o = Observation::velocity(
            0.0,
            Vector3::new(2.0, 0.0, 0.0),
            rzyx(0.0, 0.0, FRAC_PI_2),
            Vector3::zeros(),
            Vector3::repeat(0.01),
        )
        .unwrap();
        assert!((o.h(&x) - Vector3::new(1.0, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn restamping_keeps_the_checked_sensor() {
        let o =
            Observation::velocity(1.0, Vector3::new(1.0, 0.0, 0.0), mount(), Vector3::zeros(), Vector3::repeat(0.1))
                .unwrap();
        let x = state();
        let z = o.with_value(o.h(&x)).unwrap().with_t_valid(2.5).unwrap();
        assert_eq!(z.t_valid(), 2.5);
        assert!(z.residual(&x).norm() < 1e-15);
        assert_eq!(z.jacobian(&x), o.jacobian(&x));
        assert!(o.with_t_valid(f64::NAN).unwrap_err().contains("t_valid"));
        assert!(o.with_value(Vector3::new(0.0, f64::INFINITY, 0.0)).unwrap_err().contains("value[1]"));
        let d = Observation::depth(0.0, Vector3::zeros(), 1.0, 0.1)
            .unwrap()
            .with_value(Vector3::new(7.0, 9.0, 9.0))
            .unwrap();
        assert_eq!(d.value(), Vector3::new(7.0, 0.0, 0.0));
    }

    #[test]
    fn bad_observations_name_the_field() {
        let p = Vector3::zeros();
        let s = Vector3::repeat(0.1);
        let e = Observation::position(0.0, p, p, Vector3::new(0.1, f64::NAN, 0.1)).unwrap_err();
        assert!(e.contains("std[1]") && e.contains("positive and finite"), "{e}");
        let e = Observation::position(0.0, p, p, Vector3::new(0.1, 0.1, 0.0)).unwrap_err();
        assert!(e.contains("std[2]"), "{e}");
        let e = Observation::depth(0.0, p, 1.0, -1.0).unwrap_err();
        assert!(e.contains("std must be positive"), "{e}");
        let e = Observation::depth(f64::INFINITY, p, 1.0, 1.0).unwrap_err();
        assert!(e.contains("t_valid"), "{e}");
        let e = Observation::attitude(0.0, Matrix3::identity() * 2.0, p, s).unwrap_err();
        assert!(e.contains("mount must be a rotation"), "{e}");
        let mut mirror = Matrix3::identity();
        mirror[(2, 2)] = -1.0;
        let e = Observation::angular_rate(0.0, mirror, p, s).unwrap_err();
        assert!(e.contains("det"), "{e}");
        let e = Observation::velocity(0.0, Vector3::new(f64::NAN, 0.0, 0.0), Matrix3::identity(), p, s).unwrap_err();
        assert!(e.contains("point[0]"), "{e}");
        let e = Observation::attitude(0.0, Matrix3::identity(), Vector3::new(0.0, FRAC_PI_2, 0.0), s).unwrap_err();
        assert!(e.contains("theta"), "{e}");
        let e = Observation::velocity(0.0, p, Matrix3::identity(), Vector3::new(0.0, 0.0, f64::NAN), s).unwrap_err();
        assert!(e.contains("value[2]"), "{e}");
    }
}
