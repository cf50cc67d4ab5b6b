//! The centralized controller of the combined body (paper section 4, Figure 3):
//!
//! `e = eta_d - eta` (psi wrapped to (-pi, pi]) -> PID per controlled DOF -> `tau_e` (earth frame)
//! -> body frame -> (+ feedforward) -> `tau_d`, which the allocation turns into thruster forces.
//!
//! **Earth to body.** The paper writes `tau_d = J^-1 tau_e`. For generalized *forces* the right map
//! is the transpose: power is frame-independent, `tau_b . nu = tau_e . eta_dot = tau_e . J nu`, so
//! `tau_b = J^T tau_e`. In translation `J = R` is orthogonal and `R^T = R^-1`, so the two agree;
//! in rotation `T^T != T^-1` away from zero roll and pitch. We use `J^T`.
//!
//! **Feedforward** (optional, off in the paper's scenarios): restoring forces `g(eta)`, and the
//! model force of the desired motion `M nu_dot_d + C(nu_d) nu_d + D(nu_d) nu_d` with
//! `nu_d = J^-1 eta_dot_d` and `v_dot_d = R^T a_d - omega x v_d` (angular: `T^-1` applied to the
//! desired Euler accelerations, neglecting `T_dot`), all from the nominal model.

use serde::Deserialize;

use crate::base::math::{Matrix3, Vector3, Vector6};
use crate::control::pid::{Pid, PidGains};
use crate::model::dynamics::BodyModel;
use crate::model::kinematics::{Attitude, tzyx_inverse_sc, tzyx_sc, wrap_to_pi};

/// Gains of the controller, per DOF. Roll and pitch are optional (the paper relies on static
/// stability).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Gains {
    /// Surge/north position channel, N/m, N/(m s), N s/m.
    pub x: PidGains,
    /// Sway/east position channel.
    pub y: PidGains,
    /// Heave/depth channel.
    pub z: PidGains,
    /// Yaw channel, N m/rad, N m/(rad s), N m s/rad.
    pub psi: PidGains,
    /// Optional roll PD (N m/rad ...).
    #[serde(default)]
    pub roll: Option<PidGains>,
    /// Optional pitch PD.
    #[serde(default)]
    pub pitch: Option<PidGains>,
}

/// Feedforward switches.
#[derive(Debug, Clone, Copy, Default, Deserialize, serde::Serialize, PartialEq, Eq)]
#[serde(deny_unknown_fields)]
pub struct Feedforward {
    /// Add the net hydrostatic force of the nominal model (`W - B` in body axes, and its yaw
    /// moment), never its righting moments: see [`restoring_feedforward`].
    #[serde(default)]
    pub restoring: bool,
    /// Add the nominal model force of the desired motion.
    #[serde(default)]
    pub model: bool,
}

/// Where the derivative term's error rate comes from.
#[derive(Debug, Clone, Copy, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DerivativeSource {
    /// `eta_dot_d - J(eta) nu`: exact, from the trajectory's velocity and the measured velocity.
    #[default]
    Trajectory,
    /// Numerically differentiated error through each channel's first-order filter.
    Filtered,
}

/// What the controller wants, at one instant, in the earth frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Desired {
    /// `eta_d` (roll and pitch demands are zero in the paper's scheme).
    pub eta: Vector6,
    /// `eta_dot_d`.
    pub eta_dot: Vector6,
    /// `eta_ddot_d`.
    pub eta_ddot: Vector6,
}

/// The part of the restoring forces `g(eta)` worth feeding forward: the net weight `W - B`
/// resolved in body axes (rows X, Y, Z) and the yaw row N (a controlled DOF); never the roll and
/// pitch moments K, M. Those are the righting moment `B BG sin(angle)` that gives the body its
/// attitude stiffness (the paper leaves roll and pitch to static stability): cancelling them would
/// leave the body with none, so a disturbance would leave a standing tilt.
pub fn restoring_feedforward(g: &Vector6) -> Vector6 {
    Vector6::new(g[0], g[1], g[2], 0.0, 0.0, g[5])
}

/// `J v` for `J = blockdiag(r, t)`, bit for bit the dense `Matrix6` product `J * v`: nalgebra
/// sums row `i` over the columns in order from the first product,
/// `((J_i0 v_0 + J_i1 v_1) + ...) + J_i5 v_5`, the zero block's products `0 v_j` included (they decide the sign of a zero sum).
/// Their sum is taken once per block: adding signed zeros (or a NaN) in any grouping gives the
/// same result, so `x + ((0 v_3 + 0 v_4) + 0 v_5)` is `((x + 0 v_3) + 0 v_4) + 0 v_5`; the
/// leading zeros of the lower rows stay in front.
#[inline]
fn jacobian_mul(r: &Matrix3, t: &Matrix3, v: &Vector6) -> Vector6 {
    let upper_zeros = 0.0 * v[3] + 0.0 * v[4] + 0.0 * v[5];
    let lower_zeros = 0.0 * v[0] + 0.0 * v[1] + 0.0 * v[2];
    let lin = |i: usize| (r[(i, 0)] * v[0] + r[(i, 1)] * v[1] + r[(i, 2)] * v[2]) + upper_zeros;
    let ang = |i: usize| lower_zeros + t[(i, 0)] * v[3] + t[(i, 1)] * v[4] + t[(i, 2)] * v[5];
    Vector6::new(lin(0), lin(1), lin(2), ang(0), ang(1), ang(2))
}

/// `J^T v` for `J = blockdiag(r, t)`, bit for bit the dense `J.transpose() * v` (see
/// [`jacobian_mul`]).
#[inline]
fn jacobian_tr_mul(r: &Matrix3, t: &Matrix3, v: &Vector6) -> Vector6 {
    let upper_zeros = 0.0 * v[3] + 0.0 * v[4] + 0.0 * v[5];
    let lower_zeros = 0.0 * v[0] + 0.0 * v[1] + 0.0 * v[2];
    let lin = |i: usize| (r[(0, i)] * v[0] + r[(1, i)] * v[1] + r[(2, i)] * v[2]) + upper_zeros;
    let ang = |i: usize| lower_zeros + t[(0, i)] * v[3] + t[(1, i)] * v[4] + t[(2, i)] * v[5];
    Vector6::new(lin(0), lin(1), lin(2), ang(0), ang(1), ang(2))
}

/// One controller output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// `e = eta_d - eta` (psi wrapped).
    pub error: Vector6,
    /// PID output in the earth frame, `tau_e`.
    pub tau_earth: Vector6,
    /// Demanded generalized force in body axes about `O` (feedback plus feedforward), `tau_d`.
    pub tau_body: Vector6,
}

/// The centralized PID controller.
#[derive(Debug, Clone)]
pub struct Controller {
    pids: [Option<Pid>; 6],
    feedforward: Feedforward,
    derivative: DerivativeSource,
    nominal: BodyModel,
    current_ned: Vector3,
}

impl Controller {
    /// A controller with the given gains; `nominal` is the model used for feedforward (the
    /// controller never sees a perturbed plant).
    pub fn new(gains: &Gains, feedforward: Feedforward, derivative: DerivativeSource, nominal: BodyModel) -> Self {
        let pids = [
            Some(Pid::new(gains.x)),
            Some(Pid::new(gains.y)),
            Some(Pid::new(gains.z)),
            gains.roll.map(Pid::new),
            gains.pitch.map(Pid::new),
            Some(Pid::new(gains.psi)),
        ];
        Self { pids, feedforward, derivative, nominal, current_ned: Vector3::zeros() }
    }

    /// Change the current the model feedforward assumes (NED, m/s), e.g. each update from a
    /// current sensor.
    pub fn set_current(&mut self, current_ned: Vector3) {
        self.current_ned = current_ned;
    }

    /// The current the model feedforward assumes (NED, m/s).
    pub fn current(&self) -> Vector3 {
        self.current_ned
    }

    /// Tell the model feedforward about a known constant current (NED, m/s): the hydrodynamic
    /// terms of the desired motion are then taken on the velocity relative to the water.
    pub fn with_current(mut self, current_ned: Vector3) -> Self {
        self.current_ned = current_ned;
        self
    }

    /// Which DOFs have a regulator (x, y, z, roll, pitch, psi).
    pub fn controlled(&self) -> [bool; 6] {
        std::array::from_fn(|i| self.pids[i].is_some())
    }

    /// One control update over `dt` at state `(eta, nu)`. `saturated[i]` is `+1`/`-1` when the
    /// earth-frame demand of DOF `i` was cut in that direction by the last allocation, else 0
    /// (conditional-integration anti-windup).
    pub fn update(
        &mut self,
        desired: &Desired,
        eta: &Vector6,
        nu: &Vector6,
        dt: f64,
        saturated: &[i8; 6],
    ) -> ControlOutput {
        self.update_at(desired, eta, &Attitude::of(eta), nu, dt, saturated)
    }

    /// [`Self::update`] with the attitude terms of `eta` given (`att = Attitude::of(eta)`, shared
    /// with the caller's other uses of the same pose): bit for bit the same output.
    pub fn update_at(
        &mut self,
        desired: &Desired,
        eta: &Vector6,
        att: &Attitude,
        nu: &Vector6,
        dt: f64,
        saturated: &[i8; 6],
    ) -> ControlOutput {
        let mut e = desired.eta - eta;
        e[5] = wrap_to_pi(e[5]);
        self.update_with_error(desired, &e, eta, att, nu, dt, saturated)
    }

    /// [`Self::update_at`] with its error `e = desired.eta - eta` (psi wrapped with
    /// [`wrap_to_pi`]) given, for a caller that has computed it already: bit for bit the same
    /// output when `e` is that error.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn update_with_error(
        &mut self,
        desired: &Desired,
        e: &Vector6,
        eta: &Vector6,
        att: &Attitude,
        nu: &Vector6,
        dt: f64,
        saturated: &[i8; 6],
    ) -> ControlOutput {
        let e = *e;
        // J = blockdiag(R, T) (`jacobian_at(att)`), applied block by block as the dense 6 x 6
        // product sums it
        let t = tzyx_sc(att.phi, att.theta);
        let eta_dot = jacobian_mul(&att.rotation, &t, nu);
        let mut tau_e = Vector6::zeros();
        for i in 0..6 {
            if let Some(pid) = self.pids[i].as_mut() {
                let rate = match self.derivative {
                    DerivativeSource::Trajectory => Some(desired.eta_dot[i] - eta_dot[i]),
                    DerivativeSource::Filtered => None,
                };
                tau_e[i] = pid.update(e[i], rate, dt, saturated[i]);
            }
        }
        let mut tau_b = jacobian_tr_mul(&att.rotation, &t, &tau_e);
        if self.feedforward.restoring {
            tau_b += restoring_feedforward(&self.nominal.restoring(eta));
        }
        if self.feedforward.model {
            tau_b += self.model_feedforward(desired, eta, att, nu);
        }
        ControlOutput { error: e, tau_earth: tau_e, tau_body: tau_b }
    }

    /// `M nu_dot_d + C(nu_d) nu_d + D(nu_d) nu_d` of the nominal model, body axes; with a
    /// current, the hydrodynamic terms on the relative velocity ([`BodyModel::passive_forces`]
    /// without the restoring term, which has its own switch).
    fn model_feedforward(&self, d: &Desired, eta: &Vector6, att: &Attitude, nu: &Vector6) -> Vector6 {
        let t_inv = tzyx_inverse_sc(att.phi, att.theta);
        let rt = att.rotation.transpose();
        let v_d = rt * Vector3::new(d.eta_dot[0], d.eta_dot[1], d.eta_dot[2]);
        let w_d = t_inv * Vector3::new(d.eta_dot[3], d.eta_dot[4], d.eta_dot[5]);
        let omega = Vector3::new(nu[3], nu[4], nu[5]);
        let vdot_d = rt * Vector3::new(d.eta_ddot[0], d.eta_ddot[1], d.eta_ddot[2]) - omega.cross(&v_d);
        let wdot_d = t_inv * Vector3::new(d.eta_ddot[3], d.eta_ddot[4], d.eta_ddot[5]);
        let nu_d = Vector6::new(v_d.x, v_d.y, v_d.z, w_d.x, w_d.y, w_d.z);
        let nu_dot_d = Vector6::new(vdot_d.x, vdot_d.y, vdot_d.z, wdot_d.x, wdot_d.y, wdot_d.z);
        self.nominal.mass_matrix() * nu_dot_d + self.nominal.passive_forces(eta, &nu_d, &self.current_ned)
            - self.nominal.restoring(eta)
    }

    /// [`Self::saturation_signs`] for this controller: the rows of DOFs without a regulator
    /// (roll, pitch when not controlled) are ignored, so that their residual cannot freeze
    /// another channel's integrator through `T^-T`.
    pub fn saturated_channels(&self, eta: &Vector6, unachieved: &Vector6, threshold: f64) -> [i8; 6] {
        self.saturated_channels_at(&Attitude::of(eta), unachieved, threshold)
    }

    /// [`Self::saturated_channels`] with the pose's attitude terms given (`Attitude::of(eta)`).
    pub fn saturated_channels_at(&self, att: &Attitude, unachieved: &Vector6, threshold: f64) -> [i8; 6] {
        let mut u = *unachieved;
        for i in 0..6 {
            if self.pids[i].is_none() {
                u[i] = 0.0;
            }
        }
        let s = Self::saturation_signs_at(att, &u, threshold);
        std::array::from_fn(|i| if self.pids[i].is_some() { s[i] } else { 0 })
    }

    /// The earth-frame direction in which an unachieved body wrench `unachieved = tau_d - tau`
    /// cuts each channel: `+1`, `-1` or `0` (below `threshold` in N or N m).
    pub fn saturation_signs(eta: &Vector6, unachieved: &Vector6, threshold: f64) -> [i8; 6] {
        Self::saturation_signs_at(&Attitude::of(eta), unachieved, threshold)
    }

    /// [`Self::saturation_signs`] with the pose's attitude terms given (`Attitude::of(eta)`).
    pub fn saturation_signs_at(att: &Attitude, unachieved: &Vector6, threshold: f64) -> [i8; 6] {
        // tau_b = J^T tau_e  =>  tau_e = J^-T tau_b; translation: R tau_b; rotation: T^-T tau_b.
        // (the 3 x 3 products written out, summed as nalgebra's `R * u` and `T^-T * u` sum them)
        let (r, u) = (&att.rotation, unachieved);
        let lin = |i: usize| r[(i, 0)] * u[0] + r[(i, 1)] * u[1] + r[(i, 2)] * u[2];
        // T^-T = (T^-1)^T, in closed form
        let ti = tzyx_inverse_sc(att.phi, att.theta);
        let ang = |i: usize| ti[(0, i)] * u[3] + ti[(1, i)] * u[4] + ti[(2, i)] * u[5];
        let v = [lin(0), lin(1), lin(2), ang(0), ang(1), ang(2)];
        std::array::from_fn(|i| {
            if v[i] > threshold {
                1
            } else if v[i] < -threshold {
                -1
            } else {
                0
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::Matrix3;
    use crate::model::hydrodynamics::Hydrodynamics;
    use crate::model::rigid_body::rigid_body_mass;

    fn model() -> BodyModel {
        let m_rb = rigid_body_mass(100.0, &Vector3::zeros(), &Matrix3::from_diagonal_element(10.0));
        let h = Hydrodynamics::from_sname_diagonal([-50.0; 6], [-10.0; 6], [-20.0; 6]);
        BodyModel::new(100.0, m_rb, h, 1000.0, 990.0, Vector3::zeros(), Vector3::new(0.0, 0.0, -0.1)).unwrap()
    }

    fn gains(kp: f64) -> PidGains {
        PidGains { kp, ki: 0.0, kd: 0.0, integral_limit: f64::INFINITY, derivative_filter: 0.0 }
    }

    fn controller(ff: Feedforward) -> Controller {
        let g = Gains { x: gains(10.0), y: gains(20.0), z: gains(30.0), psi: gains(5.0), roll: None, pitch: None };
        Controller::new(&g, ff, DerivativeSource::Trajectory, model())
    }

    #[test]
    fn earth_frame_force_is_rotated_into_body_axes() {
        let mut c = controller(Feedforward::default());
        let d = Desired { eta: Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0), ..Default::default() };
        // heading east: a north force is a port (negative sway) force in body axes
        let eta = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let out = c.update(&d, &eta, &Vector6::zeros(), 0.01, &[0; 6]);
        assert!((out.tau_earth[0] - 10.0).abs() < 1e-12);
        assert!(out.tau_body[0].abs() < 1e-12 && (out.tau_body[1] + 10.0).abs() < 1e-12);
        // yaw error wraps: desired psi = -179 deg, actual +179 deg -> error +2 deg
        let d = Desired { eta: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, (-179.0f64).to_radians()), ..Default::default() };
        let eta = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 179.0f64.to_radians());
        let out = c.update(&d, &eta, &Vector6::zeros(), 0.01, &[0; 6]);
        assert!((out.error[5] - 2.0f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn model_feedforward_is_mass_times_acceleration_at_rest() {
        let mut c = controller(Feedforward { restoring: true, model: true });
        let d = Desired { eta_ddot: Vector6::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.0), ..Default::default() };
        let out = c.update(&d, &Vector6::zeros(), &Vector6::zeros(), 0.01, &[0; 6]);
        // (100 + 50) * 0.2 = 30 N surge; restoring: -(W - B) = -10 N in heave
        assert!((out.tau_body[0] - 30.0).abs() < 1e-12);
        assert!((out.tau_body[2] + 10.0).abs() < 1e-12);
    }

    #[test]
    fn model_feedforward_holds_station_against_a_current() {
        // at rest in a 0.5 m/s northward current the water drags the body north; holding station
        // needs D(nu_r) nu_r with nu_r = -0.5: -(10 * 0.5 + 20 * 0.25) = -10 N (push south)
        let mut c = controller(Feedforward { restoring: false, model: true }).with_current(Vector3::new(0.5, 0.0, 0.0));
        let out = c.update(&Desired::default(), &Vector6::zeros(), &Vector6::zeros(), 0.01, &[0; 6]);
        assert!((out.tau_body[0] + 10.0).abs() < 1e-12, "{}", out.tau_body[0]);
    }

    #[test]
    fn residuals_of_unregulated_dofs_do_not_freeze_other_integrators() {
        let c = controller(Feedforward::default());
        // pitched and rolled, a roll/pitch residual would leak into the yaw channel through T^-T
        let eta = Vector6::new(0.0, 0.0, 0.0, 0.3, 0.4, 0.0);
        let u = Vector6::new(0.0, 0.0, 0.0, 50.0, 80.0, 0.0);
        assert_ne!(Controller::saturation_signs(&eta, &u, 1.0)[5], 0);
        assert_eq!(c.saturated_channels(&eta, &u, 1.0), [0; 6]);
    }

    #[test]
    fn saturation_signs_follow_the_earth_frame() {
        let eta = Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2);
        // unachieved +sway in body axes while heading east = unachieved -north... (R * [0,1,0] = [-1,0,0])
        let s = Controller::saturation_signs(&eta, &Vector6::new(0.0, 5.0, 0.0, 0.0, 0.0, 0.0), 1.0);
        assert_eq!(s, [-1, 0, 0, 0, 0, 0]);
    }

    /// Poses and vectors that probe the signs of zero sums: zeros of both signs, NaN, extremes.
    fn probes() -> Vec<(Vector6, Vector6)> {
        let mut x = 0x2545f4914f6cdd1d_u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let special = [0.0, -0.0, 1.0, -1.0, 1e300, f64::NAN, f64::INFINITY];
        let mut out = Vec::new();
        for k in 0..2000 {
            let eta = Vector6::from_fn(|i, _| match (k + i) % 9 {
                0 => 0.0,
                1 => -0.0,
                _ => 3.0 * next(),
            });
            let v =
                Vector6::from_fn(|i, _| if (k * 7 + i) % 3 == 0 { special[(k + i) % special.len()] } else { next() });
            out.push((eta, v));
        }
        out
    }

    fn same(a: &Vector6, b: &Vector6) -> bool {
        a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
    }

    #[test]
    fn block_products_are_the_dense_jacobian_products_bit_for_bit() {
        for (eta, v) in probes() {
            let att = Attitude::of(&eta);
            let j = crate::model::kinematics::jacobian_at(&att);
            let t = tzyx_sc(att.phi, att.theta);
            assert!(same(&jacobian_mul(&att.rotation, &t, &v), &(j * v)), "J v at {eta:?}, {v:?}");
            assert!(same(&jacobian_tr_mul(&att.rotation, &t, &v), &(j.transpose() * v)), "J^T v at {eta:?}, {v:?}");
        }
    }

    #[test]
    fn saturation_signs_are_those_of_the_nalgebra_products() {
        for (eta, u) in probes() {
            let att = Attitude::of(&eta);
            let lin = att.rotation * Vector3::new(u[0], u[1], u[2]);
            let ang = tzyx_inverse_sc(att.phi, att.theta).transpose() * Vector3::new(u[3], u[4], u[5]);
            let v = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
            for threshold in [0.0, 0.5, -0.5] {
                let expected: [i8; 6] = std::array::from_fn(|i| {
                    if v[i] > threshold {
                        1
                    } else if v[i] < -threshold {
                        -1
                    } else {
                        0
                    }
                });
                assert_eq!(Controller::saturation_signs_at(&att, &u, threshold), expected, "{eta:?} {u:?}");
            }
        }
    }
}
