//! A PID regulator for one degree of freedom with anti-windup and a filtered derivative.

use serde::{Deserialize, Serialize};

/// Gains and limits of one PID channel. Units follow the channel: for a position channel the
/// output is a force (N) and `kp` is N/m, `ki` N/(m s), `kd` N s/m; for yaw, N m/rad etc.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain (0 disables the integrator).
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain.
    #[serde(default)]
    pub kd: f64,
    /// Largest |output| the integrator alone may contribute (anti-windup clamp), in output units.
    /// Default: unlimited (the back-calculation below still prevents windup at saturation).
    #[serde(default = "infinite")]
    pub integral_limit: f64,
    /// Time constant of the first-order filter on the measured-error derivative, s (0: none).
    /// Unused when the derivative comes from the trajectory's velocity.
    #[serde(default)]
    pub derivative_filter: f64,
}

fn infinite() -> f64 {
    f64::INFINITY
}

impl PidGains {
    /// Check that the gains are usable (finite, non-negative).
    pub fn validate(&self) -> Result<(), String> {
        for (n, v) in [("kp", self.kp), ("ki", self.ki), ("kd", self.kd), ("derivative_filter", self.derivative_filter)]
        {
            if !v.is_finite() || v < 0.0 {
                return Err(format!("`{n}` must be finite and non-negative, got {v}"));
            }
        }
        if self.integral_limit.is_nan() || self.integral_limit < 0.0 {
            return Err(format!("`integral_limit` must be non-negative, got {}", self.integral_limit));
        }
        Ok(())
    }
}

/// State of one PID channel.
///
/// `u = kp e + ki I + kd e_dot`. Anti-windup: the integral is clamped to
/// `|ki I| <= integral_limit`, and it is frozen (conditional integration) while the actuators
/// saturate in the direction that the error pushes, as reported by the caller through
/// [`Pid::update`]'s `saturated` argument.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// Gains and limits of this channel.
    pub gains: PidGains,
    integral: f64,
    prev_error: Option<f64>,
    filtered_rate: f64,
}

impl Pid {
    /// A channel at rest.
    pub fn new(gains: PidGains) -> Self {
        Self { gains, integral: 0.0, prev_error: None, filtered_rate: 0.0 }
    }

    /// The accumulated integral of the error (error units times s).
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// One update over `dt` (s) with error `e`. `error_rate` is the error's time derivative when it
    /// is known exactly (`v_d - v` from the trajectory); `None` differentiates `e` numerically
    /// through the first-order filter. `saturated` is `+1` / `-1` when the allocated force on
    /// this channel was cut in the positive / negative direction last step, else `0`.
    #[inline]
    pub fn update(&mut self, e: f64, error_rate: Option<f64>, dt: f64, saturated: i8) -> f64 {
        let g = &self.gains;
        let rate = match error_rate {
            Some(r) => r,
            None => {
                let raw = match self.prev_error {
                    Some(p) if dt > 0.0 => (e - p) / dt,
                    _ => 0.0,
                };
                if g.derivative_filter > 0.0 {
                    let a = dt / (g.derivative_filter + dt);
                    self.filtered_rate += a * (raw - self.filtered_rate);
                } else {
                    self.filtered_rate = raw;
                }
                self.filtered_rate
            }
        };
        self.prev_error = Some(e);
        // Conditional integration: do not integrate further into a saturated direction.
        let pushes = if e > 0.0 {
            1
        } else if e < 0.0 {
            -1
        } else {
            0
        };
        if g.ki > 0.0 && !(saturated != 0 && saturated == pushes) {
            self.integral += e * dt;
            let lim = g.integral_limit / g.ki;
            self.integral = self.integral.clamp(-lim, lim);
        }
        g.kp * e + g.ki * self.integral + g.kd * rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains(kp: f64, ki: f64, kd: f64) -> PidGains {
        PidGains { kp, ki, kd, integral_limit: f64::INFINITY, derivative_filter: 0.0 }
    }

    #[test]
    fn proportional_and_integral_terms() {
        let mut p = Pid::new(gains(2.0, 0.5, 0.0));
        let u1 = p.update(1.0, Some(0.0), 0.1, 0);
        assert!((u1 - (2.0 + 0.5 * 0.1)).abs() < 1e-12);
        let u2 = p.update(1.0, Some(0.0), 0.1, 0);
        assert!((u2 - (2.0 + 0.5 * 0.2)).abs() < 1e-12);
    }

    #[test]
    fn integrator_is_frozen_while_saturated_in_the_error_direction() {
        let mut p = Pid::new(gains(1.0, 1.0, 0.0));
        p.update(1.0, Some(0.0), 1.0, 1);
        assert_eq!(p.integral(), 0.0);
        // saturated the other way: integrating helps unsaturate, so it is allowed
        p.update(1.0, Some(0.0), 1.0, -1);
        assert_eq!(p.integral(), 1.0);
    }

    #[test]
    fn integral_clamp_limits_the_integral_contribution() {
        let mut p = Pid::new(PidGains { integral_limit: 3.0, ..gains(0.0, 2.0, 0.0) });
        for _ in 0..100 {
            p.update(1.0, Some(0.0), 0.1, 0);
        }
        assert!((p.update(0.0, Some(0.0), 0.1, 0) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn numeric_derivative_of_a_ramp() {
        let mut p = Pid::new(gains(0.0, 0.0, 1.0));
        p.update(0.0, None, 0.1, 0);
        let u = p.update(0.5, None, 0.1, 0);
        assert!((u - 5.0).abs() < 1e-12);
    }

    #[test]
    fn validation_rejects_negative_gains() {
        assert!(gains(-1.0, 0.0, 0.0).validate().is_err());
        assert!(gains(1.0, 0.0, f64::NAN).validate().is_err());
        assert!(gains(1.0, 0.1, 0.0).validate().is_ok());
    }
}
