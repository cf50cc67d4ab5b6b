//! Rigid-body kinetics: `M_RB` and `C_RB(nu)` (Fossen 2021, sec. 3.3).

use crate::base::mat6::Mat6Times;
use crate::base::math::{Matrix3, Matrix6, Vector3, Vector6, skew, transport};

/// Rigid-body mass matrix about the body origin for a body of mass `m` (kg) whose centre of
/// gravity is at `r_g` (m, body axes) and whose inertia tensor about the CG is `inertia_cg`
/// (kg m^2, body axes):
///
/// `M_RB = H(r_g)^T diag(m I3, I_g) H(r_g) = [[m I3, -m S(r_g)], [m S(r_g), I_g - m S(r_g)^2]]`
/// (Fossen 2021, eq. 3.44). With `r_g = 0` it reduces to the paper's `diag(m, m, m, Ix, Iy, Iz)`.
pub fn rigid_body_mass(m: f64, r_g: &Vector3, inertia_cg: &Matrix3) -> Matrix6 {
    let mut mcg = Matrix6::zeros();
    mcg.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * m));
    mcg.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia_cg);
    let h = transport(r_g);
    h.transpose() * mcg * h
}

/// Coriolis-centripetal matrix of a symmetric 6x6 mass matrix (Fossen 2021, Thm. 3.2; MSS `m2c`):
///
/// with `P = M nu = [P1; P2]`, `C(nu) = [[0, -S(P1)], [-S(P1), -S(P2)]]`.
///
/// It serves both `C_RB = coriolis(M_RB, nu)` and `C_A = coriolis(M_A, nu)`. The result is
/// skew-symmetric for any `nu`, so it does no work: `nu^T C(nu) nu = 0`. `mass` must be
/// symmetric (as every mass matrix is; [`crate::model::BodyModel`] checks and symmetrizes it).
pub fn coriolis(mass: &Matrix6, nu: &Vector6) -> Matrix6 {
    let p = mass.times(nu);
    let s1 = skew(&Vector3::new(p[0], p[1], p[2]));
    let s2 = skew(&Vector3::new(p[3], p[4], p[5]));
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-s1));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-s2));
    c
}

/// `C(nu) nu` for [`coriolis`] without forming the matrix:
/// `[nu2 x P1; nu1 x P1 + nu2 x P2]` with `P = M nu`. `mass` is a [`Matrix6`] or an
/// [`crate::base::mat6::AlignedMatrix6`] (the same result, bit for bit).
#[inline]
pub fn coriolis_force(mass: &impl Mat6Times, nu: &Vector6) -> Vector6 {
    coriolis_force_of(&mass.times(nu), nu)
}

/// [`coriolis_force`] with the momentum `p = M nu` given (bit for bit the same when `p` is
/// `mat6_vec6(mass, nu)`: for callers that form it together with another product of `M`).
#[inline]
pub fn coriolis_force_of(p: &Vector6, nu: &Vector6) -> Vector6 {
    let p1 = Vector3::new(p[0], p[1], p[2]);
    let p2 = Vector3::new(p[3], p[4], p[5]);
    let v1 = Vector3::new(nu[0], nu[1], nu[2]);
    let v2 = Vector3::new(nu[3], nu[4], nu[5]);
    let f = v2.cross(&p1);
    let m = v1.cross(&p1) + v2.cross(&p2);
    Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mrb_reduces_to_diagonal_without_cg_offset() {
        let i = Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0));
        let m = rigid_body_mass(10.0, &Vector3::zeros(), &i);
        let d = Matrix6::from_diagonal(&Vector6::new(10.0, 10.0, 10.0, 1.0, 2.0, 3.0));
        assert!((m - d).norm() < 1e-15);
    }

    #[test]
    fn mrb_with_cg_offset_matches_fossen_blocks() {
        let r = Vector3::new(0.1, -0.2, 0.3);
        let i = Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, 3.0));
        let m = rigid_body_mass(5.0, &r, &i);
        let s = skew(&r);
        assert!((m.fixed_view::<3, 3>(0, 3) - (-5.0 * s)).norm() < 1e-14);
        assert!((m.fixed_view::<3, 3>(3, 0) - (5.0 * s)).norm() < 1e-14);
        assert!((m.fixed_view::<3, 3>(3, 3) - (i - 5.0 * s * s)).norm() < 1e-14);
        assert!((m - m.transpose()).norm() < 1e-14);
    }

    #[test]
    fn coriolis_force_matches_matrix_product() {
        let m = rigid_body_mass(3.0, &Vector3::new(0.1, 0.0, 0.2), &Matrix3::identity());
        let nu = Vector6::new(0.3, -0.1, 0.2, 0.05, -0.4, 0.7);
        assert!((coriolis(&m, &nu) * nu - coriolis_force(&m, &nu)).norm() < 1e-14);
    }
}
