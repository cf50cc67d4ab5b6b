//! The process model: one RK4 step of the nominal [`BodyModel`], its state-transition Jacobian
//! `F`, the white-acceleration process noise `Q_d`, and the covariance propagation
//! `P = F P F^T + Q_d`.

use std::ops::SubAssign;

use crate::base::math::{Matrix3, Matrix6, Vector3, Vector6, Vector12, skew};
use crate::model::BodyModel;
use crate::model::dynamics::QuadraticDrag;
use crate::model::kinematics::angle_sin_cos;
use crate::model::kinematics::{rzyx, rzyx_sc, tzyx};
use crate::navigation::ekf::Matrix12;
#[cfg(target_arch = "x86_64")]
use crate::navigation::ekf::kernels::Avx2;
use crate::navigation::ekf::kernels::{Kernels, Scalar};
use crate::navigation::ekf::update::{all_finite, positive_definite_matrix};

/// Continuous white-acceleration process noise: the spectral densities of a white acceleration
/// added to each of the six body-axis accelerations `nu_dot`.
///
/// Discretised over a step `h` (Van Loan 1978, eq. 1.3 ff.; the "continuous white noise
/// acceleration" model of Bar-Shalom, Li & Kirubarajan 2001, sec. 6.2.2, eq. 6.2.2-12) with the
/// kinematic coupling `eta_dot = J(eta) nu` held over the step and the kinetics' own decay
/// neglected (an `O(h)` relative error in each block, the usual choice):
///
/// `Q_d = [[J Q_c J^T h^3/3, J Q_c h^2/2], [Q_c J^T h^2/2, Q_c h]]`,
/// `Q_c = diag(q_lin I3, q_ang I3)`, `J = blockdiag(R, T)`,
///
/// which is `int_0^h e^(F s) G Q_c G^T e^(F^T s) ds` for `F = [[0, J], [0, 0]]`, `G = [0; I6]`.
/// With one `q_lin` for the three axes the position block is `q_lin h^3/3 I3` whatever the
/// heading (`R R^T = I`); the angle block carries `T T^T`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoise {
    q_lin: f64,
    q_ang: f64,
}

impl ProcessNoise {
    /// `q_lin` (m^2/s^3) for surge, sway and heave accelerations, `q_ang` (rad^2/s^3) for roll,
    /// pitch and yaw accelerations; each non-negative and finite.
    pub fn new(q_lin: f64, q_ang: f64) -> Result<Self, String> {
        if !(q_lin.is_finite() && q_lin >= 0.0) {
            return Err(format!("process noise: q_lin must be non-negative and finite, got {q_lin} m^2/s^3"));
        }
        if !(q_ang.is_finite() && q_ang >= 0.0) {
            return Err(format!("process noise: q_ang must be non-negative and finite, got {q_ang} rad^2/s^3"));
        }
        Ok(Self { q_lin, q_ang })
    }

    /// Trusted constant densities (non-negative and finite by construction), for defaults.
    pub(crate) const fn from_trusted(q_lin: f64, q_ang: f64) -> Self {
        Self { q_lin, q_ang }
    }

    /// Linear spectral density, m^2/s^3.
    pub fn q_lin(&self) -> f64 {
        self.q_lin
    }

    /// Angular spectral density, rad^2/s^3.
    pub fn q_ang(&self) -> f64 {
        self.q_ang
    }

    /// The discrete covariance `Q_d` over a step `dt` (s) from the pose `eta` (see the type).
    pub fn discrete(&self, eta: &Vector6, dt: f64) -> Matrix12 {
        self.discrete_with(&rzyx(eta[3], eta[4], eta[5]), &tzyx(eta[3], eta[4]), dt)
    }

    /// [`Self::discrete`] from the blocks `R` and `T` of `J` (the filter passes those of its
    /// transition Jacobian, at the step's midpoint estimate, and needs no sines and cosines of
    /// its own). Holding `J` over the step is first order in `h |dJ/dt|` either way; the exact
    /// blocks weight `J` towards the end of the step (centroids at `2h/3` and `3h/4`), so the
    /// midpoint errs less than the start of the step.
    pub fn discrete_with(&self, r: &Matrix3, t: &Matrix3, dt: f64) -> Matrix12 {
        let (h1, h2, h3) = (dt, dt * dt / 2.0, dt * dt * dt / 3.0);
        let mut q = Matrix12::zeros();
        q.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * (self.q_lin * h3)));
        q.fixed_view_mut::<3, 3>(3, 3).copy_from(&(t * t.transpose() * (self.q_ang * h3)));
        let lin = r * (self.q_lin * h2);
        let ang = t * (self.q_ang * h2);
        q.fixed_view_mut::<3, 3>(0, 6).copy_from(&lin);
        q.fixed_view_mut::<3, 3>(6, 0).copy_from(&lin.transpose());
        q.fixed_view_mut::<3, 3>(3, 9).copy_from(&ang);
        q.fixed_view_mut::<3, 3>(9, 3).copy_from(&ang.transpose());
        q.fixed_view_mut::<3, 3>(6, 6).copy_from(&(Matrix3::identity() * (self.q_lin * h1)));
        q.fixed_view_mut::<3, 3>(9, 9).copy_from(&(Matrix3::identity() * (self.q_ang * h1)));
        q
    }
}

/// How the state-transition Jacobian `F = d x_{k+1} / d x_k` is formed.
///
/// The two midpoint forms take `F = I + A h + (A h)^2 / 2` with `A = df/dx` at the step's
/// midpoint estimate `x + (h/2) f(x)`, where the RK4 step has evaluated `f` already (its second
/// stage): the midpoint rule for the variational equation `Phi_dot = A(x(t)) Phi`. Against the
/// exact Jacobian of the RK4 step the error is `O(h^3)` per step (6e-5 of `|F - I|` for the
/// test body in motion at 0.01 s; `A` at the start of the step instead gives 2.4e-3).
///
/// Cost of one whole prediction (RK4, `F`, `Q_d`, `F P F^T + Q_d`; `benches/ekf.rs`, the
/// two-Minerva body, diagonal model with matrix drag / full model with drag part by part):
/// analytic 1.3 / 2.6 us, differences 1.6 / 2.9 us, RK4 central differences 6.9 / 16.8 us,
/// measured before the covariance propagation and the definiteness check were cut to the upper
/// triangle, a right-looking factorisation and AVX2 builds (about 25 % fewer instructions per
/// analytic prediction since).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TransitionJacobian {
    /// `A` in closed form ([`flow_jacobian_analytic`]): the kinematics, the Coriolis, damping,
    /// restoring and current terms of the model differentiated by hand, the quadratic drag
    /// analytic for matrix drag and by forward differences of [`BodyModel::damping_force`]
    /// for part-by-part drag (6 drag evaluations). A body with a free surface falls back to
    /// [`Self::MidpointDifferences`]. The fastest.
    #[default]
    MidpointAnalytic,
    /// `A` with its kinetic rows by forward differences of the whole model
    /// ([`flow_jacobian_differences`]): 8 model evaluations (roll, pitch, six velocities), 9
    /// with a current (yaw), 12 with a free surface (position). Valid for any model.
    MidpointDifferences,
    /// Central differences of the whole RK4 step in all 12 states (24 RK4 steps = 96 model
    /// evaluations): the Jacobian of exactly the discrete map the filter propagates with. The
    /// reference.
    Rk4CentralDifference,
}

/// One classical RK4 step of [`BodyModel::state_derivative`] over `dt` (s) with `tau` and the
/// current held: stages at `t, t + dt/2, t + dt/2, t + dt`, combined in the same order of
/// operations as `crate::sim::integrator::rk4_step`, with the same sines and cosines: bit for
/// bit the simulator's step on the same model.
#[inline]
pub fn rk4(model: &BodyModel, x: &Vector12, tau: &Vector6, current_ned: &Vector3, dt: f64) -> Vector12 {
    rk4_with_midpoint(model, x, tau, current_ned, dt).0
}

/// [`rk4`], also returning the first midpoint `x + (dt/2) f(x)` and `f` there (the second stage).
#[inline]
fn rk4_with_midpoint(
    model: &BodyModel,
    x: &Vector12,
    tau: &Vector6,
    current_ned: &Vector3,
    dt: f64,
) -> (Vector12, Vector12, Vector12) {
    let h2 = 0.5 * dt;
    let k1 = model.state_derivative(x, tau, current_ned);
    let mid = x + k1 * h2;
    let k2 = model.state_derivative(&mid, tau, current_ned);
    let k3 = model.state_derivative(&(x + k2 * h2), tau, current_ned);
    let k4 = model.state_derivative(&(x + k3 * dt), tau, current_ned);
    (x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0), mid, k2)
}

/// Central-difference step for state component `v` (the reference Jacobian).
#[inline]
fn central_step(v: f64) -> f64 {
    1e-5 * (1.0 + v.abs())
}

/// Forward-difference step for state component `v`: `sqrt(eps) (1 + |v|)`, which balances
/// truncation (`h f''/2`) against round-off (`eps f / h`) to about 1e-8 relative.
#[inline]
fn forward_step(v: f64) -> f64 {
    1.5e-8 * (1.0 + v.abs())
}

/// The state-transition Jacobian `F` of one step `dt` (s) from `x` with `tau` and the current
/// held, formed as `kind` says ([`TransitionJacobian`]).
pub fn transition_jacobian(
    model: &BodyModel,
    x: &Vector12,
    tau: &Vector6,
    current_ned: &Vector3,
    dt: f64,
    kind: TransitionJacobian,
) -> Matrix12 {
    if kind == TransitionJacobian::Rk4CentralDifference {
        return rk4_central_difference(model, x, tau, current_ned, dt);
    }
    let (_, mid, f_mid) = rk4_with_midpoint(model, x, tau, current_ned, dt);
    let ah = midpoint_flow_jacobian(model, kind, &mid, &f_mid, tau, current_ned).0 * dt;
    let mut f = ah * ah * 0.5 + ah;
    for i in 0..12 {
        f[(i, i)] += 1.0;
    }
    f
}

fn rk4_central_difference(model: &BodyModel, x: &Vector12, tau: &Vector6, current_ned: &Vector3, dt: f64) -> Matrix12 {
    let mut f = Matrix12::zeros();
    for j in 0..12 {
        let e = central_step(x[j]);
        let mut xp = *x;
        let mut xm = *x;
        xp[j] += e;
        xm[j] -= e;
        let d = (rk4(model, &xp, tau, current_ned, dt) - rk4(model, &xm, tau, current_ned, dt)) / (xp[j] - xm[j]);
        f.set_column(j, &d);
    }
    f
}

/// `A` at the midpoint `x` (with `f(x)`) as `kind` says, and whether its position columns are
/// zero (no free surface).
#[inline]
fn midpoint_flow_jacobian(
    model: &BodyModel,
    kind: TransitionJacobian,
    x: &Vector12,
    f_x: &Vector12,
    tau: &Vector6,
    current_ned: &Vector3,
) -> (Matrix12, bool) {
    if kind == TransitionJacobian::MidpointAnalytic
        && let Some(a) = flow_jacobian_analytic(model, x, current_ned)
    {
        return (a, true);
    }
    differences_from(model, x, f_x, tau, current_ned)
}

/// The kinematic rows of `A` (`eta_dot = J(eta) nu`), with `R`, `T^-1` and the sines and
/// cosines of roll and pitch.
///
/// With `delta omega = T^-1 delta Theta` and `delta R = R S(delta omega)`:
/// `d(R v)/dTheta = -R S(v) T^-1`, `d(R v)/dv = R`, `d(T omega)/dphi = (dT/dphi) omega`,
/// `d(T omega)/dtheta = (dT/dtheta) omega`, `d(T omega)/domega = T`; nothing depends on the
/// position, nor on yaw through `T`.
#[inline]
fn kinematic_rows(x: &Vector12) -> (Matrix12, Matrix3, Matrix3, (f64, f64), (f64, f64)) {
    let v = Vector3::new(x[6], x[7], x[8]);
    let w = Vector3::new(x[9], x[10], x[11]);
    let ((sp, cp), (st, ct)) = (angle_sin_cos(x[3]), angle_sin_cos(x[4]));
    let r = rzyx_sc((sp, cp), (st, ct), angle_sin_cos(x[5]));
    let (tt, c2) = (st / ct, ct * ct);
    // T and T^-1 (Fossen 2021, eq. 2.41)
    let t = Matrix3::new(1.0, sp * tt, cp * tt, 0.0, cp, -sp, 0.0, sp / ct, cp / ct);
    let t_inv = Matrix3::new(1.0, 0.0, -st, 0.0, cp, ct * sp, 0.0, -sp, ct * cp);
    let mut a = Matrix12::zeros();
    a.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-(r * skew(&v)) * t_inv));
    a.fixed_view_mut::<3, 3>(0, 6).copy_from(&r);
    a.fixed_view_mut::<3, 3>(3, 9).copy_from(&t);
    let dphi = Vector3::new(cp * tt * w.y - sp * tt * w.z, -sp * w.y - cp * w.z, (cp * w.y - sp * w.z) / ct);
    let dth = Vector3::new((sp * w.y + cp * w.z) / c2, 0.0, (sp * w.y + cp * w.z) * st / c2);
    a.fixed_view_mut::<3, 1>(3, 3).copy_from(&dphi);
    a.fixed_view_mut::<3, 1>(3, 4).copy_from(&dth);
    (a, r, t_inv, (sp, cp), (st, ct))
}

/// `A = df/dx` of `f = [J(eta) nu; nu_dot]` at `x`, the kinetic rows by forward differences of
/// [`BodyModel::state_derivative`] in the columns the model depends on: roll and pitch
/// (restoring forces), the six velocities; yaw only with a current (`R^T v_c`), the position
/// only with a free surface. Valid for any model.
pub fn flow_jacobian_differences(model: &BodyModel, x: &Vector12, tau: &Vector6, current_ned: &Vector3) -> Matrix12 {
    let f = model.state_derivative(x, tau, current_ned);
    differences_from(model, x, &f, tau, current_ned).0
}

#[inline]
fn differences_from(
    model: &BodyModel,
    x: &Vector12,
    f_x: &Vector12,
    tau: &Vector6,
    current_ned: &Vector3,
) -> (Matrix12, bool) {
    let mut a = kinematic_rows(x).0;
    let eta = x.fixed_rows::<6>(0).into_owned();
    let free_surface = model.immersion(&eta).is_some();
    let with_current = current_ned.iter().any(|c| *c != 0.0);
    for j in 0..12 {
        let needed = match j {
            0..=2 => free_surface,
            5 => free_surface || with_current,
            _ => true,
        };
        if !needed {
            continue;
        }
        let mut xp = *x;
        xp[j] += forward_step(x[j]);
        let den = xp[j] - x[j];
        let fp = model.state_derivative(&xp, tau, current_ned);
        for i in 6..12 {
            a[(i, j)] = (fp[i] - f_x[i]) / den;
        }
    }
    (a, !free_surface)
}

/// `d (C(nu) nu) / d nu` for the Coriolis force of a symmetric mass matrix `m`
/// ([`crate::model::rigid_body::coriolis_force`]: `[w x p1; v x p1 + w x p2]`, `p = m nu`):
/// `C(nu) + [[S(w), 0], [S(v), S(w)]] m`, with `C(nu) = [[0, -S(p1)], [-S(p1), -S(p2)]]`.
#[inline]
pub fn coriolis_jacobian(m: &Matrix6, nu: &Vector6) -> Matrix6 {
    let p = m * nu;
    let (p1, p2) = (Vector3::new(p[0], p[1], p[2]), Vector3::new(p[3], p[4], p[5]));
    let (v, w) = (Vector3::new(nu[0], nu[1], nu[2]), Vector3::new(nu[3], nu[4], nu[5]));
    let (sw, sv) = (skew(&w), skew(&v));
    let mut j = Matrix6::zeros();
    // [[S(w), 0], [S(v), S(w)]] m, by block rows
    let m_top = m.fixed_rows::<3>(0).into_owned();
    let m_bot = m.fixed_rows::<3>(3).into_owned();
    j.fixed_rows_mut::<3>(0).copy_from(&(sw * m_top));
    j.fixed_rows_mut::<3>(3).copy_from(&(sv * m_top + sw * m_bot));
    let (s1, s2) = (skew(&p1), skew(&p2));
    for r in 0..3 {
        for c in 0..3 {
            j[(r, 3 + c)] -= s1[(r, c)];
            j[(3 + r, c)] -= s1[(r, c)];
            j[(3 + r, 3 + c)] -= s2[(r, c)];
        }
    }
    j
}

/// `d (D(nu) nu) / d nu` of the model's damping force at `nu` (relative to the water): `D_L +
/// D_Q diag(2 |nu|)` for matrix drag, forward differences of [`BodyModel::damping_force`] for
/// part-by-part drag.
#[inline]
fn damping_jacobian(model: &BodyModel, nu: &Vector6) -> Matrix6 {
    match model.quadratic_drag() {
        QuadraticDrag::Matrix => {
            let mut d = model.hydro.linear_damping;
            for j in 0..6 {
                let a = 2.0 * nu[j].abs();
                for i in 0..6 {
                    d[(i, j)] += model.hydro.quadratic_damping[(i, j)] * a;
                }
            }
            d
        }
        QuadraticDrag::Parts(_) => {
            let base = model.damping_force(nu);
            let mut d = Matrix6::zeros();
            for j in 0..6 {
                let mut np = *nu;
                np[j] += forward_step(nu[j]);
                let col = (model.damping_force(&np) - base) / (np[j] - nu[j]);
                d.set_column(j, &col);
            }
            d
        }
    }
}

/// `A = df/dx` in closed form for a deep body, `None` when the model has a free surface.
///
/// The model (Fossen 2021, eq. 10.138): `nu_dot = M^-1 (tau - p)` with
/// `p = C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(phi, theta) + M_A [w x v_cb; 0]`,
/// `v_cb = R^T v_c`, `nu_r = nu - [v_cb; 0]` (without a current, `C(M) nu` on `nu`). Then
/// `d nu_dot / dx = -M^-1 dp/dx` with, writing `J_r = (dC_A + dD)(nu_r)` and
/// `d v_cb = S(v_cb) T^-1 dTheta`:
///
/// - `dp/dnu = dC_RB(nu) + J_r`, minus `M_A[:, 0..3] S(v_cb)` in the angular-velocity columns;
/// - `dp/dTheta = dg/dTheta - J_r[:, 0..3] S(v_cb) T^-1 + M_A[:, 0..3] S(w) S(v_cb) T^-1`;
/// - `dg/dphi`, `dg/dtheta` from the closed form of
///   [`crate::model::hydrostatics::restoring_force`], `dC` from [`coriolis_jacobian`], `dD`
///   analytic for matrix drag and by forward differences of [`BodyModel::damping_force`] for
///   part-by-part drag.
///
/// The tests compare it with central differences of the model.
pub fn flow_jacobian_analytic(model: &BodyModel, x: &Vector12, current_ned: &Vector3) -> Option<Matrix12> {
    let eta = x.fixed_rows::<6>(0).into_owned();
    if model.immersion(&eta).is_some() {
        return None;
    }
    let (mut a, r, t_inv, (sp, cp), (st, ct)) = kinematic_rows(x);
    let nu = x.fixed_rows::<6>(6).into_owned();
    // restoring: g = [wb st, -wb ct sp, -wb ct cp, -my ct cp + mz ct sp, mz st + mx ct cp,
    // -mx ct sp - my st]
    let (w, b) = (model.weight, model.buoyancy);
    let wb = w - b;
    let mx = model.r_g.x * w - model.r_b.x * b;
    let my = model.r_g.y * w - model.r_b.y * b;
    let mz = model.r_g.z * w - model.r_b.z * b;
    let mut dp_theta = nalgebra::SMatrix::<f64, 6, 3>::zeros();
    let dg_phi =
        Vector6::new(0.0, -wb * ct * cp, wb * ct * sp, my * ct * sp + mz * ct * cp, -mx * ct * sp, -mx * ct * cp);
    let dg_theta = Vector6::new(
        wb * ct,
        wb * st * sp,
        wb * st * cp,
        my * st * cp - mz * st * sp,
        mz * ct - mx * st * cp,
        mx * st * sp - my * ct,
    );
    dp_theta.set_column(0, &dg_phi);
    dp_theta.set_column(1, &dg_theta);
    let dp_nu = if current_ned.iter().all(|c| *c == 0.0) {
        coriolis_jacobian(model.mass_matrix(), &nu) + damping_jacobian(model, &nu)
    } else {
        let vcb = r.transpose() * current_ned;
        let nu_r = Vector6::new(nu[0] - vcb.x, nu[1] - vcb.y, nu[2] - vcb.z, nu[3], nu[4], nu[5]);
        let jr = coriolis_jacobian(&model.hydro.added_mass, &nu_r) + damping_jacobian(model, &nu_r);
        let ma3 = model.hydro.added_mass.fixed_columns::<3>(0).into_owned();
        let mut dp_nu = coriolis_jacobian(&model.m_rb, &nu) + jr;
        let s_vcb = skew(&vcb);
        dp_nu.fixed_columns_mut::<3>(3).sub_assign(&(ma3 * s_vcb));
        let dv = s_vcb * t_inv;
        let w = Vector3::new(nu[3], nu[4], nu[5]);
        dp_theta += ma3 * (skew(&w) * dv) - jr.fixed_columns::<3>(0) * dv;
        dp_nu
    };
    let minv = model.mass_matrix_inverse();
    a.fixed_view_mut::<6, 6>(6, 6).copy_from(&(-(minv * dp_nu)));
    a.fixed_view_mut::<6, 3>(6, 3).copy_from(&(-(minv * dp_theta)));
    Some(a)
}

/// `out = F P F^T + Q` for `F = I + A h + (A h)^2 / 2` (every entry of `out` written; no
/// matrix returned by value), the upper triangle mirrored onto the lower (the result is exactly
/// symmetric). When the position columns of `A` are zero (`position_free`,
/// a body without free surface) `F`'s first three columns are unit vectors, and the products
/// skip them, and the zero entries of `A` are skipped in forming `F`: about 3.4k multiply-adds
/// instead of 5184, every one in a 12-entry column axpy. On x86-64 CPUs with AVX2 (detected at
/// run time) the axpys run as AVX2 kernels ([`Kernels`]): the same operations in the same order,
/// no fused multiply-add, bit for bit the baseline result. (Forming only the upper triangle
/// saves a third of the second product but its ragged columns do not vectorize: 2x slower.)
#[inline]
fn propagate_covariance(a: &Matrix12, position_free: bool, h: f64, p: &Matrix12, q: &Matrix12, out: &mut Matrix12) {
    #[cfg(target_arch = "x86_64")]
    if let Some(k) = Avx2::detect() {
        // SAFETY: the CPU supports AVX2 (the token exists only after detection)
        return unsafe { propagate_covariance_avx2(k, a, position_free, h, p, q, out) };
    }
    propagate_covariance_impl(Scalar, a, position_free, h, p, q, out)
}

/// [`propagate_covariance_impl`] compiled for AVX2 (4-wide vectors; the same operations in the
/// same order, no fused multiply-add: bit for bit the baseline result).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn propagate_covariance_avx2(
    k: Avx2,
    a: &Matrix12,
    position_free: bool,
    h: f64,
    p: &Matrix12,
    q: &Matrix12,
    out: &mut Matrix12,
) {
    propagate_covariance_impl(k, a, position_free, h, p, q, out)
}

/// `kernels`: the plain or the AVX2 arithmetic ([`Kernels`]).
#[inline(always)]
fn propagate_covariance_impl<K: Kernels>(
    kernels: K,
    a: &Matrix12,
    position_free: bool,
    h: f64,
    p: &Matrix12,
    q: &Matrix12,
    out: &mut Matrix12,
) {
    if !position_free {
        let ah = a * h;
        let mut f = ah * ah * 0.5 + ah;
        for i in 0..12 {
            f[(i, i)] += 1.0;
        }
        *out = f * p * f.transpose() + q;
        mirror_upper(out);
        return;
    }
    // column-major arrays: m[j][i] is row i of column j; every inner loop is a 12-entry axpy
    // down a column (three 4-wide vectors)
    let ac = &a.data.0;
    // G = F[:, 3..12] = E + A[:, 3..] h + (A A)[:, 3..] h^2/2, where (A A)[:, 3..] =
    // A[:, 3..] A[3.., 3..] because the position columns of A are zero (a zero entry of A, as
    // most of the kinematic rows' are, skips its column)
    let h22 = 0.5 * h * h;
    let mut g = [[0.0; 12]; 9];
    for (k, gk) in g.iter_mut().enumerate() {
        let ak = &ac[3 + k];
        kernels.axpy(gk, h, ak);
        for l in 0..9 {
            if ak[3 + l] == 0.0 {
                continue;
            }
            kernels.axpy(gk, ak[3 + l] * h22, &ac[3 + l]);
        }
        gk[3 + k] += 1.0;
    }
    // Y = F P = E P[0..3, :] + G P[3.., :]
    let pc = &p.data.0;
    let mut y = [[0.0; 12]; 12];
    for (yj, pj) in y.iter_mut().zip(pc) {
        yj[..3].copy_from_slice(&pj[..3]);
        for (gk, b) in g.iter().zip(&pj[3..]) {
            kernels.axpy(yj, *b, gk);
        }
    }
    // F P F^T + Q = Y E^T + Y[:, 3..] G^T + Q, column j = Y[:, j] (j < 3) + sum_k Y[:, 3+k]
    // G[j][k] + Q[:, j]: whole columns, then the upper triangle mirrored (the result exactly
    // symmetric)
    for (j, (oj, qj)) in out.data.0.iter_mut().zip(&q.data.0).enumerate() {
        let mut acc = *qj;
        if j < 3 {
            kernels.axpy(&mut acc, 1.0, &y[j]);
        }
        for k in 0..9 {
            kernels.axpy(&mut acc, g[k][j], &y[3 + k]);
        }
        *oj = acc;
    }
    mirror_upper(out);
}

/// Copy the upper triangle onto the lower.
#[inline]
pub(crate) fn mirror_upper(m: &mut Matrix12) {
    for j in 0..12 {
        for i in 0..j {
            m[(j, i)] = m[(i, j)];
        }
    }
}

/// Why a propagation failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PropagationFailure {
    /// State or covariance not finite.
    Diverged,
    /// The propagated covariance is not positive definite (round-off of an ill-conditioned
    /// `P`).
    NotPositiveDefinite,
    /// The propagated pitch (rad) is at the Euler-angle singularity.
    EulerSingular(f64),
}

/// One prediction of `(x, p)` over `dt` with `(tau, current)` held: the new state, the new
/// covariance written into `p_out` (every entry; on a failure it holds anything); `check`:
/// refuse a covariance that is not positive definite (else only negative variances).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn propagate(
    model: &BodyModel,
    noise: &ProcessNoise,
    kind: TransitionJacobian,
    dt: f64,
    x: &Vector12,
    p: &Matrix12,
    tau: &Vector6,
    current: &Vector3,
    check: bool,
    p_out: &mut Matrix12,
) -> Result<Vector12, PropagationFailure> {
    let (x1, mid, f_mid) = rk4_with_midpoint(model, x, tau, current, dt);
    if !x1.iter().all(|v| v.is_finite()) {
        return Err(PropagationFailure::Diverged);
    }
    if crate::navigation::ekf::observation::pitch_singular(x1[4]) {
        return Err(PropagationFailure::EulerSingular(x1[4]));
    }
    match kind {
        TransitionJacobian::MidpointAnalytic | TransitionJacobian::MidpointDifferences => {
            let (a, position_free) = midpoint_flow_jacobian(model, kind, &mid, &f_mid, tau, current);
            // J = blockdiag(R, T) at the midpoint: the kinematic blocks of A
            let r = a.fixed_view::<3, 3>(0, 6).into_owned();
            let t = a.fixed_view::<3, 3>(3, 9).into_owned();
            let q = noise.discrete_with(&r, &t, dt);
            propagate_covariance(&a, position_free, dt, p, &q, p_out);
        }
        TransitionJacobian::Rk4CentralDifference => {
            let eta = x.fixed_rows::<6>(0).into_owned();
            let q = noise.discrete(&eta, dt);
            let f = rk4_central_difference(model, x, tau, current, dt);
            *p_out = f * p * f.transpose() + q;
            mirror_upper(p_out);
        }
    }
    if !all_finite(&p_out.data.0) {
        return Err(PropagationFailure::Diverged);
    }
    let definite = if check { positive_definite_matrix(p_out) } else { (0..12).all(|i| p_out[(i, i)] >= 0.0) };
    if !definite {
        return Err(PropagationFailure::NotPositiveDefinite);
    }
    Ok(x1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structured_propagation_equals_the_dense_product() {
        let mut a = Matrix12::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.5);
        for i in 0..12 {
            for j in 0..3 {
                a[(i, j)] = 0.0;
            }
        }
        let l = Matrix12::from_fn(|i, j| if j <= i { ((i + 2 * j) % 5) as f64 * 0.2 + 0.1 } else { 0.0 });
        let p = l * l.transpose();
        let q = Matrix12::identity() * 1e-3;
        let h = 0.01;
        let (mut dense, mut fast) = (Matrix12::zeros(), Matrix12::zeros());
        propagate_covariance(&a, false, h, &p, &q, &mut dense);
        propagate_covariance(&a, true, h, &p, &q, &mut fast);
        assert!((dense - fast).abs().max() < 1e-13 * p.abs().max(), "{:e}", (dense - fast).abs().max());
        assert_eq!(fast, fast.transpose());
        // the AVX2 build is bit for bit the baseline one
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            for free in [false, true] {
                // SAFETY: AVX2 detected above
                let (mut v, mut w) = (Matrix12::zeros(), Matrix12::zeros());
                unsafe { propagate_covariance_avx2(Avx2::detect().unwrap(), &a, free, h, &p, &q, &mut v) };
                propagate_covariance_impl(Scalar, &a, free, h, &p, &q, &mut w);
                assert!(crate::navigation::ekf::kernels::same_bits(v.as_slice(), w.as_slice()), "free {free}");
            }
        } else {
            eprintln!("the AVX2 covariance propagation was not compared: this CPU has no AVX2");
        }
        // and the dense one is F P F^T + Q
        let ah = a * h;
        let f = Matrix12::identity() + ah + ah * ah * 0.5;
        assert!((dense - (f * p * f.transpose() + q)).abs().max() < 1e-13 * p.abs().max());
    }
}
