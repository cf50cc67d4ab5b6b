//! Why a simulation stopped early.

use std::fmt;

use crate::math::Vector12;

/// A run stopped because the state left the model's domain. Carries the time and full state.
#[derive(Debug, Clone, PartialEq)]
pub struct SimError {
    /// What happened.
    pub kind: SimErrorKind,
    /// Simulation time at which it was detected, s.
    pub time: f64,
    /// The state `[eta; nu]` at that time (the last finite state for divergence).
    pub state: Vector12,
}

/// The kinds of [`SimError`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimErrorKind {
    /// Pitch reached +-90 deg, where zyx Euler-angle kinematics are singular.
    EulerSingularity,
    /// The state became NaN or infinite, or exceeded the divergence bounds.
    Diverged,
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match self.kind {
            SimErrorKind::EulerSingularity => {
                "pitch reached +-90 deg, where the zyx Euler-angle kinematics are singular"
            }
            SimErrorKind::Diverged => "the state diverged (non-finite or beyond the divergence bounds)",
        };
        let s = &self.state;
        write!(
            f,
            "{what} at t = {:.3} s; state eta = [x {:.4} m, y {:.4} m, z {:.4} m, phi {:.2} deg, theta {:.2} deg, psi {:.2} deg], \
             nu = [u {:.4}, v {:.4}, w {:.4} m/s, p {:.4}, q {:.4}, r {:.4} rad/s]",
            self.time,
            s[0],
            s[1],
            s[2],
            s[3].to_degrees(),
            s[4].to_degrees(),
            s[5].to_degrees(),
            s[6],
            s[7],
            s[8],
            s[9],
            s[10],
            s[11]
        )
    }
}

impl std::error::Error for SimError {}
