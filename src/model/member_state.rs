//! The state of one member (vehicle) of the combined body from the combined state and the
//! member's rigid offset (the paper's `eta_1`, `eta_2`).

use crate::base::math::{Matrix3, Vector3, Vector6};
use crate::model::kinematics::rzyx;
use crate::model::part::Pose;

/// Pose, velocity and acceleration of a member.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemberState {
    /// `[x, y, z, phi, theta, psi]` of the member's origin in NED, zyx Euler angles of its axes, m and rad.
    pub eta: Vector6,
    /// `[u, v, w, p, q, r]` in the member's own axes, m/s and rad/s.
    pub nu: Vector6,
    /// Inertial acceleration of the member's origin and angular acceleration, in its own axes,
    /// m/s^2 and rad/s^2.
    pub acceleration: Vector6,
}

/// zyx Euler angles `(phi, theta, psi)` of a rotation matrix (body -> NED), rad.
pub fn euler_from_rotation(r: &Matrix3) -> (f64, f64, f64) {
    euler_from_entries(r[(2, 0)], r[(2, 1)], r[(2, 2)], r[(1, 0)], r[(0, 0)])
}

/// [`euler_from_rotation`] from the five entries it reads, `(r20, r21, r22, r10, r00)`.
#[inline]
fn euler_from_entries(r20: f64, r21: f64, r22: f64, r10: f64, r00: f64) -> (f64, f64, f64) {
    let theta = -r20.clamp(-1.0, 1.0).asin();
    let phi = r21.atan2(r22);
    let psi = r10.atan2(r00);
    (phi, theta, psi)
}

/// The member at `offset` (its pose in frame `O`) when the combined body has state
/// `(eta, nu)` and body acceleration `nu_dot` (all about `O`).
pub fn member_state(offset: &Pose, eta: &Vector6, nu: &Vector6, nu_dot: &Vector6) -> MemberState {
    member_state_at(offset, eta, &rzyx(eta[3], eta[4], eta[5]), nu, nu_dot)
}

/// [`member_state`] with the body -> NED rotation `r = R(eta)` given (for callers that evaluate
/// several members at one pose).
pub fn member_state_at(offset: &Pose, eta: &Vector6, r: &Matrix3, nu: &Vector6, nu_dot: &Vector6) -> MemberState {
    let ri = offset.position;
    let p = Vector3::new(eta[0], eta[1], eta[2]) + r * ri;
    // the five entries of `r * offset.rotation` the Euler angles read, each summed in the order
    // nalgebra's product sums it (`r_i0 o_0j + r_i1 o_1j + r_i2 o_2j`): bit for bit the same angles
    let o = &offset.rotation;
    let rm = |i: usize, j: usize| r[(i, 0)] * o[(0, j)] + r[(i, 1)] * o[(1, j)] + r[(i, 2)] * o[(2, j)];
    let (phi, theta, psi) = euler_from_entries(rm(2, 0), rm(2, 1), rm(2, 2), rm(1, 0), rm(0, 0));
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let vd = Vector3::new(nu_dot[0], nu_dot[1], nu_dot[2]);
    let wd = Vector3::new(nu_dot[3], nu_dot[4], nu_dot[5]);
    let vp = v + w.cross(&ri);
    // inertial acceleration of a body-fixed point, in body axes: v_dot + w x v + w_dot x r + w x (w x r)
    let ap = vd + w.cross(&v) + wd.cross(&ri) + w.cross(&w.cross(&ri));
    let rt = offset.rotation.transpose();
    let (vl, wl, al, wdl) = (rt * vp, rt * w, rt * ap, rt * wd);
    MemberState {
        eta: Vector6::new(p.x, p.y, p.z, phi, theta, psi),
        nu: Vector6::new(vl.x, vl.y, vl.z, wl.x, wl.y, wl.z),
        acceleration: Vector6::new(al.x, al.y, al.z, wdl.x, wdl.y, wdl.z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::kinematics::rotation_from_rpy_deg;

    #[test]
    fn euler_round_trip() {
        for &(a, b, c) in &[(0.1, -0.3, 2.5), (-1.0, 0.7, -3.0), (0.0, 0.0, 3.0)] {
            let (p, t, s) = euler_from_rotation(&rzyx(a, b, c));
            assert!((p - a).abs() < 1e-12 && (t - b).abs() < 1e-12 && (s - c).abs() < 1e-12);
        }
    }

    #[test]
    fn turned_member_at_rest_faces_the_other_way() {
        let off = Pose { position: Vector3::new(1.52, 0.0, 0.0), rotation: rotation_from_rpy_deg([0.0, 0.0, 180.0]) };
        let eta = Vector6::new(2.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        let s = member_state(&off, &eta, &Vector6::zeros(), &Vector6::zeros());
        assert!((s.eta[0] - 3.52).abs() < 1e-12 && (s.eta[2] - 1.0).abs() < 1e-12);
        assert!((s.eta[5].abs() - std::f64::consts::PI).abs() < 1e-12);
        // combined surge at 1 m/s is -1 m/s in the turned vehicle's own axes
        let s = member_state(&off, &eta, &Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0), &Vector6::zeros());
        assert!((s.nu[0] + 1.0).abs() < 1e-12);
    }
}
