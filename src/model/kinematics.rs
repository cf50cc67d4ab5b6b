//! Kinematics: zyx Euler angles, `R_zyx`, `T_zyx` and `J(eta)` (Fossen 2021, sec. 2.2).
//!
//! `eta = [x, y, z, phi, theta, psi]` (NED position of the body origin and zyx Euler angles),
//! `nu = [u, v, w, p, q, r]` (body-frame velocity). `eta_dot = J(eta) nu` with
//! `J = blockdiag(R_zyx, T_zyx)`.

use crate::base::math::{Matrix3, Matrix6, Vector3, Vector6};

/// Closest |theta| to +-90 deg that the Euler-angle kinematics accept, rad.
///
/// `T_zyx` contains `1/cos(theta)`; at `|theta| = 90 deg` it is singular. Runs that come within
/// `EULER_SINGULARITY_MARGIN` of it stop with an error instead of producing huge numbers or NaN.
pub const EULER_SINGULARITY_MARGIN: f64 = 1e-3;

/// `(sin a, cos a)` of an Euler angle `a` (rad), as every function of this crate that takes a
/// pose computes them (the plant, the controller, the sensors and the navigation filter alike):
/// the branch-free [`crate::environment::fast_math::sin_cos`] (relative to `std`'s: 1.3e-15 the
/// largest error observed for `|a| <= 1e8`, tested to 1e-14 there), inlined, and about a third of the cost of a call into the
/// platform libm. The result is the same on every platform, whatever its libm.
#[inline(always)]
pub fn angle_sin_cos(a: f64) -> (f64, f64) {
    crate::environment::fast_math::sin_cos(a)
}

/// [`angle_sin_cos`] of three angles (a pose's roll, pitch and yaw), bit for bit, two of them
/// at once ([`crate::environment::fast_math::sin_cos_3`]).
#[inline(always)]
pub fn angles_sin_cos(a: [f64; 3]) -> [(f64, f64); 3] {
    crate::environment::fast_math::sin_cos_3(a)
}

/// Rotation matrix body -> NED, `R = Rz(psi) Ry(theta) Rx(phi)` (Fossen 2021, eq. 2.18).
#[inline]
pub fn rzyx(phi: f64, theta: f64, psi: f64) -> Matrix3 {
    rzyx_sc(angle_sin_cos(phi), angle_sin_cos(theta), angle_sin_cos(psi))
}

/// The sines and cosines of a pose's three Euler angles and its body -> NED rotation, computed
/// once (with [`angle_sin_cos`], as every function of this crate that takes `eta` computes them) and
/// shared by the functions that evaluate several parts at the same pose: bit for bit what each
/// would compute on its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    /// `(sin phi, cos phi)`, roll.
    pub phi: (f64, f64),
    /// `(sin theta, cos theta)`, pitch.
    pub theta: (f64, f64),
    /// `(sin psi, cos psi)`, yaw.
    pub psi: (f64, f64),
    /// `R(phi, theta, psi)`, body -> NED ([`rzyx`]).
    pub rotation: Matrix3,
}

impl Attitude {
    /// The attitude of the pose `eta = [x, y, z, phi, theta, psi]` (m, rad).
    #[inline]
    pub fn of(eta: &Vector6) -> Self {
        let [phi, theta, psi] = angles_sin_cos([eta[3], eta[4], eta[5]]);
        Self { phi, theta, psi, rotation: rzyx_sc(phi, theta, psi) }
    }
}

/// [`rzyx`] from the sines and cosines `(sin, cos)` of phi, theta and psi, for callers that
/// already have them.
#[inline]
pub fn rzyx_sc((sphi, cphi): (f64, f64), (sth, cth): (f64, f64), (spsi, cpsi): (f64, f64)) -> Matrix3 {
    Matrix3::new(
        cpsi * cth,
        -spsi * cphi + cpsi * sth * sphi,
        spsi * sphi + cpsi * cphi * sth,
        spsi * cth,
        cpsi * cphi + sphi * sth * spsi,
        -cpsi * sphi + sth * spsi * cphi,
        -sth,
        cth * sphi,
        cth * cphi,
    )
}

/// Angular-velocity transformation `T_zyx(phi, theta)`: `[phi_dot, theta_dot, psi_dot] = T omega`
/// (Fossen 2021, eq. 2.41). Singular at `theta = +-90 deg`; see [`euler_singular`].
#[inline]
pub fn tzyx(phi: f64, theta: f64) -> Matrix3 {
    tzyx_sc(angle_sin_cos(phi), angle_sin_cos(theta))
}

/// [`tzyx`] from the sines and cosines `(sin, cos)` of phi and theta.
#[inline]
pub fn tzyx_sc((sphi, cphi): (f64, f64), (sth, cth): (f64, f64)) -> Matrix3 {
    Matrix3::new(1.0, sphi * sth / cth, cphi * sth / cth, 0.0, cphi, -sphi, 0.0, sphi / cth, cphi / cth)
}

/// Inverse of [`tzyx`] in closed form (Fossen 2021, eq. 2.41): `omega = T^-1(phi, theta) eta_dot_angular`,
///
/// `T^-1 = [[1, 0, -s(theta)], [0, c(phi), c(theta) s(phi)], [0, -s(phi), c(theta) c(phi)]]`,
///
/// finite for every angle (it is `T` itself that is singular at `theta = +-90 deg`), so no
/// numerical inversion and no fallback is needed.
#[inline]
pub fn tzyx_inverse(phi: f64, theta: f64) -> Matrix3 {
    tzyx_inverse_sc(angle_sin_cos(phi), angle_sin_cos(theta))
}

/// [`tzyx_inverse`] from the sines and cosines `(sin, cos)` of phi and theta.
#[inline]
pub fn tzyx_inverse_sc((sp, cp): (f64, f64), (st, ct): (f64, f64)) -> Matrix3 {
    Matrix3::new(1.0, 0.0, -st, 0.0, cp, ct * sp, 0.0, -sp, ct * cp)
}

/// Up to this `|theta|` (rad) the cosine is at least `cos 1 = 0.54` (glibc's `cos` is within an
/// ulp of it), far from zero and from the margin's sine: [`euler_singular`] and
/// [`cos_sign_change`] answer there without evaluating it (a test pins both against the cosine).
const COS_CLEARLY_POSITIVE: f64 = 1.0;

/// `true` when `theta` is within [`EULER_SINGULARITY_MARGIN`] of +-90 deg (or not finite).
#[inline]
pub fn euler_singular(theta: f64) -> bool {
    // a NaN fails the comparison and takes the full test
    if theta.abs() <= COS_CLEARLY_POSITIVE {
        return false;
    }
    !theta.is_finite() || theta.cos().abs() < EULER_SINGULARITY_MARGIN.sin()
}

/// `a.cos() * b.cos() <= 0.0`, the same answer without the cosines when both angles are within
/// 1 rad of zero (both cosines then at least 0.54, their product positive): whether a pitch
/// changed from `a` to `b` (rad) crosses +-90 deg.
#[inline]
pub fn cos_sign_change(a: f64, b: f64) -> bool {
    if a.abs() <= COS_CLEARLY_POSITIVE && b.abs() <= COS_CLEARLY_POSITIVE {
        return false;
    }
    a.cos() * b.cos() <= 0.0
}

/// `J(eta) = blockdiag(R_zyx, T_zyx)` (Fossen 2021, eq. 2.53).
///
/// In translation `J` is orthogonal (`R^T R = I`); in rotation it is not.
pub fn jacobian(eta: &Vector6) -> Matrix6 {
    jacobian_at(&Attitude::of(eta))
}

/// [`jacobian`] of the pose whose attitude terms are `att` (`Attitude::of(eta)`), bit for bit.
#[inline]
pub fn jacobian_at(att: &Attitude) -> Matrix6 {
    let mut j = Matrix6::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&att.rotation);
    j.fixed_view_mut::<3, 3>(3, 3).copy_from(&tzyx_sc(att.phi, att.theta));
    j
}

/// `eta_dot = J(eta) nu`, computed block by block.
#[inline]
pub fn eta_dot(eta: &Vector6, nu: &Vector6) -> Vector6 {
    let r = rzyx(eta[3], eta[4], eta[5]);
    let t = tzyx(eta[3], eta[4]);
    let lin = r * Vector3::new(nu[0], nu[1], nu[2]);
    let ang = t * Vector3::new(nu[3], nu[4], nu[5]);
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}

/// Wrap an angle to `(-pi, pi]`, rad.
#[inline]
pub fn wrap_to_pi(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    // within one turn `a % 2 pi` is `a` exactly, so `rem_euclid` is `a`, or `a + 2 pi` when
    // negative: the same operations without the call to `fmod` (the heading error of every step)
    let mut w = if a.abs() < two_pi { if a < 0.0 { a + two_pi } else { a } } else { a.rem_euclid(two_pi) };
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

/// Rotation matrix from zyx Euler angles in degrees (for poses in parameter files). Entries
/// within 1e-15 of zero are set to zero, so that quarter turns (180 deg: `sin(pi) = 1.2e-16`)
/// give exact permutation matrices and no round-off couplings in the composed matrices.
pub fn rotation_from_rpy_deg(rpy_deg: [f64; 3]) -> Matrix3 {
    rzyx(rpy_deg[0].to_radians(), rpy_deg[1].to_radians(), rpy_deg[2].to_radians())
        .map(|x| if x.abs() < 1e-15 { 0.0 } else { x })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_orthogonal_with_unit_determinant() {
        for &(phi, th, psi) in &[(0.1, -0.4, 2.0), (-1.2, 1.3, -3.0), (3.0, 0.2, 0.7)] {
            let r = rzyx(phi, th, psi);
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn jacobian_translation_block_is_orthogonal() {
        let eta = Vector6::new(1.0, 2.0, 3.0, 0.3, -0.5, 1.1);
        let j = jacobian(&eta);
        let r = j.fixed_view::<3, 3>(0, 0).into_owned();
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-14);
    }

    #[test]
    fn yaw_turns_surge_into_east() {
        let r = rzyx(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let v = r * Vector3::new(1.0, 0.0, 0.0);
        assert!((v - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn singularity_detected_near_ninety_degrees() {
        assert!(euler_singular(std::f64::consts::FRAC_PI_2));
        assert!(euler_singular(-std::f64::consts::FRAC_PI_2 + 1e-5));
        assert!(!euler_singular(1.5));
        assert!(euler_singular(f64::NAN));
    }

    #[test]
    fn the_cosine_free_answers_are_the_cosines() {
        use std::f64::consts::{FRAC_PI_2, PI};
        let near = |x: f64| [x, f64::from_bits(x.to_bits() + 1), f64::from_bits(x.to_bits() - 1)];
        let mut angles = vec![0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, PI, 3.0 * FRAC_PI_2];
        for x in [COS_CLEARLY_POSITIVE, 0.3, FRAC_PI_2, FRAC_PI_2 - 1e-3, FRAC_PI_2 + 1e-3, 1.2] {
            angles.extend(near(x));
            angles.extend(near(x).map(|a| -a));
        }
        // a fine sweep over the clearly positive band and beyond
        angles.extend((0..=4000).map(|k| -2.0 + k as f64 * 1e-3));
        for &a in &angles {
            let full = !a.is_finite() || a.cos().abs() < EULER_SINGULARITY_MARGIN.sin();
            assert_eq!(euler_singular(a), full, "singular {a}");
        }
        for &a in angles.iter().step_by(7) {
            for &b in &angles {
                assert_eq!(cos_sign_change(a, b), a.cos() * b.cos() <= 0.0, "crossing {a} -> {b}");
            }
        }
    }

    #[test]
    fn wrap_maps_into_half_open_interval() {
        use std::f64::consts::PI;
        assert!((wrap_to_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_to_pi(-PI) - PI).abs() < 1e-12);
        assert!((wrap_to_pi(0.5) - 0.5).abs() < 1e-15);
        assert!((wrap_to_pi(-7.0) - (-7.0 + 2.0 * PI)).abs() < 1e-12);
    }

    #[test]
    fn wrap_is_bit_for_bit_the_rem_euclid_form() {
        use std::f64::consts::{PI, TAU};
        // the reference: the form without the one-turn shortcut
        let reference = |a: f64| {
            let mut w = a.rem_euclid(TAU);
            if w > PI {
                w -= TAU;
            }
            w
        };
        let mut a = vec![0.0, -0.0, PI, -PI, TAU, -TAU, 1e-300, -1e-300, -1e-20, 7.0, -7.0, 1e6, -1e6];
        a.extend([f64::INFINITY, f64::NEG_INFINITY, f64::NAN]);
        // both sides of every boundary, and a sweep over three turns each way
        for b in [PI, -PI, TAU, -TAU, 0.0] {
            a.extend([b.next_up(), b.next_down(), b.next_up().next_up(), b.next_down().next_down()]);
        }
        a.extend((-3000..=3000).map(|k| k as f64 * 0.00628318 + 1e-7 * (k % 7) as f64));
        for x in a {
            assert_eq!(wrap_to_pi(x).to_bits(), reference(x).to_bits(), "wrap_to_pi({x:e})");
        }
    }

    #[test]
    fn closed_form_inverse_of_t() {
        for (phi, theta) in [(0.3, -0.7), (-2.0, 1.2), (0.0, 0.0), (1.0, 1.5)] {
            let p = tzyx(phi, theta) * tzyx_inverse(phi, theta);
            assert!((p - Matrix3::identity()).norm() < 1e-9, "{p}");
        }
    }
}
