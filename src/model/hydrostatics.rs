//! Restoring forces `g(eta)` from weight and buoyancy (Fossen 2021, eq. 4.6; MSS `gvect`).

use crate::base::math::{Vector3, Vector6};

/// Restoring generalized force `g(eta)` for weight `w` (N), buoyancy `b` (N), centre of gravity
/// `r_g` and centre of buoyancy `r_b` (m, body axes, relative to the body origin, z down), at roll
/// `phi` and pitch `theta` (rad). It appears on the left-hand side: `... + g(eta) = tau`.
///
/// `g = [(W-B) s_th, -(W-B) c_th s_ph, -(W-B) c_th c_ph,
///       -(y_g W - y_b B) c_th c_ph + (z_g W - z_b B) c_th s_ph,
///        (z_g W - z_b B) s_th + (x_g W - x_b B) c_th c_ph,
///       -(x_g W - x_b B) c_th s_ph - (y_g W - y_b B) s_th]`.
#[inline]
pub fn restoring_force(w: f64, b: f64, r_g: &Vector3, r_b: &Vector3, phi: f64, theta: f64) -> Vector6 {
    let (sph, cph) = crate::model::kinematics::angle_sin_cos(phi);
    let (sth, cth) = crate::model::kinematics::angle_sin_cos(theta);
    restoring_force_sc(w, b, r_g, r_b, (sph, cph), (sth, cth))
}

/// [`restoring_force`] from the sines and cosines of roll and pitch, `(sin phi, cos phi)` and
/// `(sin theta, cos theta)`, for callers that have them already (the integrator's inner loop).
#[inline]
pub fn restoring_force_sc(w: f64, b: f64, r_g: &Vector3, r_b: &Vector3, phi: (f64, f64), theta: (f64, f64)) -> Vector6 {
    RestoringTerms::new(w, b, r_g, r_b).force(phi, theta)
}

/// The pose-independent factors of `g(eta)`: `W - B` (N) and `r_g W - r_b B` (N m, body axes),
/// formed once for a body whose weight and buoyancy do not change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestoringTerms {
    wb: f64,
    mx: f64,
    my: f64,
    mz: f64,
}

impl RestoringTerms {
    /// The factors for weight `w`, buoyancy `b`, centres `r_g` and `r_b` (as [`restoring_force`]).
    #[inline]
    pub fn new(w: f64, b: f64, r_g: &Vector3, r_b: &Vector3) -> Self {
        Self { wb: w - b, mx: r_g.x * w - r_b.x * b, my: r_g.y * w - r_b.y * b, mz: r_g.z * w - r_b.z * b }
    }

    /// `g(eta)` from the sines and cosines of roll and pitch: bit for bit [`restoring_force_sc`]
    /// of the same body (the same operations; only the factors are formed once).
    #[inline]
    pub fn force(&self, phi: (f64, f64), theta: (f64, f64)) -> Vector6 {
        let (sph, cph) = phi;
        let (sth, cth) = theta;
        let Self { wb, mx, my, mz } = *self;
        Vector6::new(
            wb * sth,
            -wb * cth * sph,
            -wb * cth * cph,
            -my * cth * cph + mz * cth * sph,
            mz * sth + mx * cth * cph,
            -mx * cth * sph - my * sth,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heavy_body_sinks_and_upright_has_no_moment() {
        let g = restoring_force(110.0, 100.0, &Vector3::zeros(), &Vector3::new(0.0, 0.0, -0.1), 0.0, 0.0);
        // W > B: g_z = -(W-B) on the left-hand side, i.e. a net +10 N downward force.
        assert!((g[2] + 10.0).abs() < 1e-14);
        assert!(g.fixed_rows::<3>(3).norm() < 1e-14);
    }
}
