//! One checked RK4 step of the body dynamics with the input held over the step.

use crate::base::error::{SimError, SimErrorKind};
use crate::base::math::{Vector6, Vector12};
use crate::environment::{Environment, Water};
use crate::model::dynamics::BodyModel;
use crate::model::kinematics::{cos_sign_change, euler_singular};
use crate::sim::integrator::rk4_step_from;

/// Limits beyond which a run is declared diverged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DivergenceBounds {
    /// Largest accepted |position| component, m.
    pub position: f64,
    /// Largest accepted |velocity| component (m/s or rad/s).
    pub velocity: f64,
}

impl Default for DivergenceBounds {
    /// 100 km and 1000 m/s (or rad/s): far beyond any underwater transport (vehicles move at a few
    /// m/s within a few km), so only a numerically exploding run reaches them.
    fn default() -> Self {
        Self { position: 1.0e5, velocity: 1.0e3 }
    }
}

/// Advance `x = [eta; nu]` from time `t` by `dt` under the generalized force `tau` (body axes,
/// about `O`, held constant over the step) in `water` (each RK4 stage samples it at its own time).
/// Angles are not wrapped.
///
/// Returns an error with the time and state when the step ends non-finite, beyond `bounds`,
/// within the Euler-angle singularity margin, or on the other side of `theta = +-90 deg` (a
/// pitch fast enough to cross the margin band within one step).
#[inline]
pub fn step_body(
    model: &BodyModel,
    x: &Vector12,
    tau: &Vector6,
    water: &Environment,
    t: f64,
    dt: f64,
    bounds: &DivergenceBounds,
) -> Result<Vector12, SimError> {
    let k1 = model.state_derivative_in(x, tau, water, t);
    step_body_from(model, x, &k1, tau, water, t, dt, bounds)
}

/// [`step_body`] with the derivative at the start of the step, `k1 =
/// model.state_derivative_in(x, tau, water, t)`, already evaluated (bit for bit the same step).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn step_body_from(
    model: &BodyModel,
    x: &Vector12,
    k1: &Vector12,
    tau: &Vector6,
    water: &Environment,
    t: f64,
    dt: f64,
    bounds: &DivergenceBounds,
) -> Result<Vector12, SimError> {
    // a steady uniform current is the same at every stage's time: asked once per step
    let next = match water.steady_uniform() {
        Some(vc) => rk4_step_from(&mut |_, s: &Vector12| model.state_derivative(s, tau, &vc), t, x, dt, k1),
        None => rk4_step_from(&mut |ts, s: &Vector12| model.state_derivative_in(s, tau, water, ts), t, x, dt, k1),
    };
    let t_next = t + dt;
    let finite = next.iter().all(|v| v.is_finite());
    if !finite || next.fixed_rows::<3>(0).amax() > bounds.position || next.fixed_rows::<6>(6).amax() > bounds.velocity {
        return Err(SimError { kind: SimErrorKind::Diverged, time: t_next, state: if finite { next } else { *x } });
    }
    // a fast pitch can step over the margin band around +-90 deg in one step: a change of sign
    // of cos(theta) between the two ends of the step is a crossing too
    if euler_singular(next[4]) || cos_sign_change(x[4], next[4]) {
        return Err(SimError { kind: SimErrorKind::EulerSingularity, time: t_next, state: next });
    }
    Ok(next)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::math::Vector3;

    #[test]
    fn a_pitch_that_jumps_over_the_singularity_band_in_one_step_is_caught() {
        // theta just below 90 deg pitching at 2 rad/s: one 10 ms step lands 20 mrad beyond,
        // far outside the 1 mrad band on either side, and must still be refused
        let m = BodyModel::new(
            100.0,
            crate::base::math::Matrix6::identity() * 100.0,
            crate::model::hydrodynamics::Hydrodynamics::zero(),
            0.0,
            0.0,
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap();
        let mut x = Vector12::zeros();
        x[4] = std::f64::consts::FRAC_PI_2 - 0.01;
        x[10] = 2.0;
        let e = step_body(&m, &x, &Vector6::zeros(), &Environment::still(), 0.0, 0.01, &DivergenceBounds::default())
            .unwrap_err();
        assert_eq!(e.kind, SimErrorKind::EulerSingularity);
        // the same rate well away from 90 deg is fine
        x[4] = 0.3;
        assert!(
            step_body(&m, &x, &Vector6::zeros(), &Environment::still(), 0.0, 0.01, &DivergenceBounds::default())
                .is_ok()
        );
    }
}
