//! Fixed-size linear-algebra types and the few operators every model file needs.
//!
//! All types are stack-allocated `nalgebra` matrices, so the physics never touches the heap.

use nalgebra::{SMatrix, SVector};

/// 3-vector (m, m/s, N, ... by context).
pub type Vector3 = SVector<f64, 3>;
/// 6-vector: a generalized position, velocity or force `[linear; angular]`.
pub type Vector6 = SVector<f64, 6>;
/// 12-vector: the simulation state `x = [eta; nu]`.
pub type Vector12 = SVector<f64, 12>;
/// 3x3 matrix.
pub type Matrix3 = SMatrix<f64, 3, 3>;
/// 6x6 matrix (mass, Coriolis, damping, transformation).
pub type Matrix6 = SMatrix<f64, 6, 6>;

/// Standard gravity used when a file does not give one, m/s^2 (CGPM 1901).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Skew-symmetric cross-product matrix: `skew(a) * b == a x b`.
///
/// `S(a) = [[0, -a3, a2], [a3, 0, -a1], [-a2, a1, 0]]` (Fossen 2021, eq. 2.10).
#[inline]
pub fn skew(a: &Vector3) -> Matrix3 {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rigid-body velocity transformation `H(r) = [[I, -S(r)], [0, I]]` (Fossen 2021, eq. 3.28).
///
/// If `nu_o` is the velocity of a body at its origin `O`, then `H(r) nu_o` is the velocity of the
/// same rigid body at the point `r` (body axes): `v_r = v_o + omega x r`. Its transpose carries a
/// wrench acting at `r` back to `O`: `tau_o = H(r)^T tau_r`.
#[inline]
pub fn transport(r: &Vector3) -> Matrix6 {
    let mut h = Matrix6::identity();
    h.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    h
}

/// Block-diagonal 6x6 rotation `diag(R, R)`: rotates a 6-vector given in a part's axes into the
/// axes of the combined body when `R` maps part axes to body axes.
#[inline]
pub fn rotation6(r: &Matrix3) -> Matrix6 {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    m
}

/// Symmetric part `(A + A^T) / 2`.
#[inline]
pub fn symmetrize(a: &Matrix6) -> Matrix6 {
    (a + a.transpose()) * 0.5
}

/// `true` when every entry is finite.
pub fn all_finite<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> bool {
    m.iter().all(|x| x.is_finite())
}

/// `true` when every value of `v` is finite: a branch-free test of the exponent bits that the
/// compiler vectorizes (a bulk check of millions of values, e.g. a solved trajectory's
/// coefficients, before a slower search names the first bad one).
pub fn all_finite_slice(v: &[f64]) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    !v.iter().fold(false, |bad, x| bad | (x.to_bits() & EXP == EXP))
}

/// Piecewise-linear interpolation in a table sorted by `x`, clamped at both ends.
///
/// Used for the empirical coefficient tables (DNV, Hoerner) of [`crate::model::shapes`].
pub fn interp_clamped(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    debug_assert_eq!(xs.len(), ys.len());
    if x <= xs[0] {
        return ys[0];
    }
    let last = xs.len() - 1;
    if x >= xs[last] {
        return ys[last];
    }
    let i = xs.partition_point(|&xi| xi <= x) - 1;
    let f = (x - xs[i]) / (xs[i + 1] - xs[i]);
    ys[i] + f * (ys[i + 1] - ys[i])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_finite_slice_agrees_with_is_finite_on_every_class_of_value() {
        let finite = [0.0, -0.0, 1.0, -1.5e-310, f64::MIN_POSITIVE, f64::MAX, f64::MIN, 4.9e-324];
        assert!(all_finite_slice(&finite));
        assert!(all_finite_slice(&[]));
        for bad in [f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::from_bits(0x7ff0_0000_0000_0001)] {
            for at in 0..finite.len() {
                let mut v = finite.to_vec();
                v[at] = bad;
                assert!(!all_finite_slice(&v), "{bad} at {at}");
            }
        }
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vector3::new(1.0, -2.0, 0.5);
        let b = Vector3::new(0.3, 4.0, -1.0);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }

    #[test]
    fn transport_moves_velocity_and_wrench() {
        let r = Vector3::new(1.5, -0.2, 0.3);
        let nu = Vector6::new(0.1, 0.2, -0.3, 0.4, -0.5, 0.6);
        let v = transport(&r) * nu;
        let omega = Vector3::new(0.4, -0.5, 0.6);
        let expected = Vector3::new(0.1, 0.2, -0.3) + omega.cross(&r);
        assert!((v.fixed_rows::<3>(0) - expected).norm() < 1e-15);
        // A force f at r gives moment r x f about O.
        let f = Vector3::new(3.0, -1.0, 2.0);
        let w = transport(&r).transpose() * Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
        assert!((w.fixed_rows::<3>(3) - r.cross(&f)).norm() < 1e-14);
    }

    #[test]
    fn interpolation_is_clamped_and_linear() {
        let xs = [1.0, 2.0, 4.0];
        let ys = [10.0, 20.0, 0.0];
        assert_eq!(interp_clamped(&xs, &ys, 0.0), 10.0);
        assert_eq!(interp_clamped(&xs, &ys, 5.0), 0.0);
        assert!((interp_clamped(&xs, &ys, 1.5) - 15.0).abs() < 1e-12);
        assert!((interp_clamped(&xs, &ys, 3.0) - 10.0).abs() < 1e-12);
    }
}
