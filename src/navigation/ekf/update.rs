//! One measurement update in Joseph form, on fixed-size arrays (no heap; the long loops run
//! down the columns of the column-major `P`, so they vectorize).
//!
//! With `H = [0 .. Hb .. 0]` non-zero in six columns from `c`, `y = z - h(x)` and
//! `R = diag(var)`, the `M` components (1 for depth, else 3) are processed one after the other
//! on the one linearization `(y, H)` (sequential processing of uncorrelated components: the
//! same `x` and `P` as the block update in exact arithmetic; Bar-Shalom, Li & Kirubarajan 2001,
//! sec. 5.2; Grewal & Andrews 2015, sec. 5.5.3). Component `m`, with `h` its row of `H`:
//!
//! - `b = P h^T` (down the columns of the non-zero entries of `h`), `s = h b + r`,
//!   innovation `y_m - h dx` (`dx` the correction so far), `k = b / s`, `dx += k y'`;
//! - the Joseph form (Bucy & Joseph 1968; Grewal & Andrews 2015, sec. 5.4), exact for any gain:
//!   `(I - k h) P (I - k h)^T + r k k^T = P - k b^T - z k^T`, `z = b - s k`, in place (288
//!   multiply-adds per component, in 4-wide vectors; the last component forms only the 4-row
//!   groups down to the diagonal, 192, its lower triangle being overwritten), the upper
//!   triangle mirrored at the end (`P` stays exactly symmetric);
//! - `nis = sum_m y'_m^2 / s_m`, which is `y^T S^-1 y` of the block (`S = H P H^T + R`: the
//!   sequential innovations are its `L D L^T` decorrelation).
//!
//! Against the former block form (`S`, its inverse, `K = P H^T S^-1`, the 3-column Joseph
//! product and a definiteness check every time) this is about a quarter of the arithmetic.
//!
//! The update is refused (nothing changes) when an innovation variance `s` is not positive,
//! anything comes out non-finite, a new variance negative, the gate refuses it, or (with the
//! check on, the default) a component is ill-conditioned (`r / s` below [`ILL_CONDITIONED`])
//! and the new `P` is not positive definite ([`positive_definite`]: a right-looking `L D L^T`
//! factorisation, 100 4-wide vector multiply-subtracts). The check guards against round-off, not the
//! algebra: the Joseph form is positive definite for any gain in exact arithmetic, but once the
//! update removes nearly all the variance along `h` (`r / s` under about 1e-16, e.g. a 1e-9 m
//! sensor against a 0.5 m prior) the computed result can be indefinite, and then only a refusal
//! keeps it sound. A well-conditioned update keeps the variance along `h` far above the
//! round-off of `P`'s entries (about `eps sqrt(P_ii P_jj)`), so it is not checked; what that
//! leaves unchecked (a prior whose correlations are themselves singular to about 1e-14, or
//! round-off accumulated over several updates of one step) is left to the full check of every
//! predicted covariance (where a full-rank `Q_d` may also restore definiteness unnoticed) and,
//! in a closed-loop run, to the NEES of every step, which factorises the updated `P` and stops
//! the run with an error when it is not positive definite.
//!
//! On x86-64 CPUs with AVX2 (detected at run time) the update and the checks run as AVX2
//! builds of the same code: 4-wide vectors, the same operations in the same order and no fused
//! multiply-add, so bit for bit the baseline result (a test pins it).

use crate::base::math::Vector12;
use crate::navigation::ekf::Matrix12;
use crate::navigation::ekf::filter::Gate;
use crate::navigation::ekf::history::SlotStatus;
#[cfg(target_arch = "x86_64")]
use crate::navigation::ekf::kernels::Avx2;
use crate::navigation::ekf::kernels::{Kernels, Scalar};
use crate::navigation::ekf::observation::{Linearized, Observation};

/// Whether the symmetric matrix with columns `cols` (only the lower triangle counts) is
/// positive definite: its factorisation `L D L^T` (unit lower `L`, the Cholesky
/// factorisation without square roots) exists with finite positive pivots `D`.
#[inline]
pub(crate) fn positive_definite(cols: &[[f64; 12]; 12]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if let Some(k) = Avx2::detect() {
        // SAFETY: the CPU supports AVX2 (the token exists only after detection)
        return unsafe { positive_definite_avx2(k, cols) };
    }
    positive_definite_impl(Scalar, cols)
}

/// [`positive_definite_impl`] compiled for AVX2 (4-wide vectors; the same operations in the same
/// order, no fused multiply-add: bit for bit the baseline result).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn positive_definite_avx2(k: Avx2, cols: &[[f64; 12]; 12]) -> bool {
    positive_definite_impl(k, cols)
}

#[inline(always)]
fn positive_definite_impl<K: Kernels>(k: K, cols: &[[f64; 12]; 12]) -> bool {
    // LDL^T, right-looking on the lower triangle, in place on a copy: after pivot k, column j
    // > k of the Schur complement is A[:, j] - A[:, k] L[j][k] (rows j.. only, from the start
    // of j's 4-row group so that whole 4-wide vectors do it; the extra entries above the
    // diagonal are never read, and every entry on and below it sees the same operations as
    // rows j.. alone would give it): 100 vector multiply-subtracts, the columns of one pivot
    // independent of each other. One function per pivot (all loop bounds constant: unrolled, no
    // bounds checks)
    let mut a = *cols;
    ldl_in_place(k, &mut a)
}

/// The `L D L^T` factorisation of `a` in place ([`positive_definite`]); false at the first
/// pivot that is not finite and positive.
#[inline(always)]
fn ldl_in_place<K: Kernels>(k: K, a: &mut [[f64; 12]; 12]) -> bool {
    ldl_pivot::<0, K>(k, a)
        && ldl_pivot::<1, K>(k, a)
        && ldl_pivot::<2, K>(k, a)
        && ldl_pivot::<3, K>(k, a)
        && ldl_pivot::<4, K>(k, a)
        && ldl_pivot::<5, K>(k, a)
        && ldl_pivot::<6, K>(k, a)
        && ldl_pivot::<7, K>(k, a)
        && ldl_pivot::<8, K>(k, a)
        && ldl_pivot::<9, K>(k, a)
        && ldl_pivot::<10, K>(k, a)
        && ldl_pivot::<11, K>(k, a)
}

/// Pivot `P` of [`positive_definite`]: false when it is not finite and positive.
#[inline(always)]
fn ldl_pivot<const P: usize, K: Kernels>(k: K, a: &mut [[f64; 12]; 12]) -> bool {
    let d = a[P][P];
    if !(d > 0.0 && d.is_finite()) {
        return false;
    }
    let inv = 1.0 / d;
    let ck = a[P];
    for j in P + 1..12 {
        let l = ck[j] * inv;
        k.sub_scaled(&mut a[j], l, &ck, j & !3);
    }
    true
}

/// Whether every entry of the columns `cols` is finite, branch-free: `v * 0` is 0 for a finite
/// `v` and NaN for an infinite or NaN one, and a sum holding a NaN is NaN (down the columns, so
/// it vectorizes; an early-exit test of each entry costs three times as many instructions).
#[inline(always)]
pub(crate) fn all_finite(cols: &[[f64; 12]; 12]) -> bool {
    let mut acc = [0.0; 12];
    for col in cols {
        for (a, v) in acc.iter_mut().zip(col) {
            *a += v * 0.0;
        }
    }
    acc.iter().all(|a| *a == 0.0)
}

/// [`positive_definite`] of a [`Matrix12`].
#[inline]
pub(crate) fn positive_definite_matrix(p: &Matrix12) -> bool {
    positive_definite(&p.data.0)
}

/// One update of `(x, p)` with `obs` linearized at `x`, the prior covariance read from `src`
/// and the posterior written to `dst` (out of place: a refused update leaves `src` as it was
/// with no copy to restore from; `dst` is then unspecified); `(verdict, nis)`, `x` changed only
/// when the verdict is `Applied`.
/// `check`: refuse an update whose covariance is not positive definite ([`positive_definite`]);
/// without it only negative variances are refused.
#[inline]
pub(crate) fn update(
    x: &mut Vector12,
    src: &Matrix12,
    dst: &mut Matrix12,
    obs: &Observation,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    #[cfg(target_arch = "x86_64")]
    if let Some(k) = Avx2::detect() {
        // SAFETY: the CPU supports AVX2 (the token exists only after detection)
        return unsafe { update_avx2(k, x, src, dst, obs, gate, check) };
    }
    update_impl(Scalar, x, src, dst, obs, gate, check)
}

/// [`update`] in place on `p` (restored from a copy when the update is refused).
#[inline]
pub(crate) fn update_in_place(
    x: &mut Vector12,
    p: &mut Matrix12,
    obs: &Observation,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    let prior = *p;
    let (status, nis) = update(x, &prior, p, obs, gate, check);
    if status != SlotStatus::Applied {
        *p = prior;
    }
    (status, nis)
}

/// [`update_impl`] compiled for AVX2 (4-wide vectors; the same operations in the same order,
/// no fused multiply-add: bit for bit the baseline result).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn update_avx2(
    k: Avx2,
    x: &mut Vector12,
    src: &Matrix12,
    dst: &mut Matrix12,
    obs: &Observation,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    update_impl(k, x, src, dst, obs, gate, check)
}

#[inline(always)]
fn update_impl<K: Kernels>(
    k: K,
    x: &mut Vector12,
    src: &Matrix12,
    dst: &mut Matrix12,
    obs: &Observation,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    let l = obs.linearize(x);
    if l.dim == 1 {
        update_block::<1, K>(k, x, src, dst, &l, gate, check)
    } else {
        update_block::<3, K>(k, x, src, dst, &l, gate, check)
    }
}

/// Below this ratio `R_m / S_m` of a component's measurement variance to its innovation
/// variance, the update removes all but that fraction of the prior variance along `H_m`, and
/// round-off of order `eps |P|` can then leave `P` indefinite: such an update is checked at once
/// ([`positive_definite`]). Above it (every shipped sensor by many orders of magnitude) the
/// margin is at least `1e-8 / eps = 4.5e7`, and the check after every prediction suffices.
pub(crate) const ILL_CONDITIONED: f64 = 1e-8;

#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn update_block<const M: usize, K: Kernels>(
    k: K,
    x: &mut Vector12,
    src: &Matrix12,
    dst: &mut Matrix12,
    lin: &Linearized,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    let mut hb = [[0.0; 6]; M];
    for m in 0..M {
        for k in 0..6 {
            hb[m][k] = lin.block[(m, k)];
        }
    }
    let (status, nis, dx) = sequential::<M, K>(k, &src.data.0, &mut dst.data.0, lin, &hb, gate, check);
    if status != SlotStatus::Applied {
        return (status, nis);
    }
    for (xi, d) in x.iter_mut().zip(dx) {
        *xi += d;
    }
    (SlotStatus::Applied, nis)
}

/// The components of [`update_block`] one after the other, the first from the prior `src`
/// into `w`, the others in place on `w` (`P` column-major, `w[j][i] = P[i][j]`, its upper
/// triangle mirrored at the end): the verdict, the normalised innovation squared and the state
/// correction. When the verdict is not `Applied`, `w` is left part-way (`src` is never
/// written).
#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn sequential<const M: usize, K: Kernels>(
    kernels: K,
    src: &[[f64; 12]; 12],
    w: &mut [[f64; 12]; 12],
    lin: &Linearized,
    hb: &[[f64; 6]; M],
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64, [f64; 12]) {
    let c = lin.col;
    let mut dx = [0.0; 12];
    let mut nis = 0.0;
    let mut ill = false;
    for m in 0..M {
        // b = P h^T, down the columns c + k (a zero entry of h, as half of an AHRS block's
        // are, skips its column)
        let mut b = [0.0; 12];
        for k in 0..6 {
            let h = hb[m][k];
            if h == 0.0 {
                continue;
            }
            kernels.axpy(&mut b, h, if m == 0 { &src[c + k] } else { &w[c + k] });
        }
        let (mut hph, mut hdx) = (0.0, 0.0);
        for k in 0..6 {
            hph += hb[m][k] * b[c + k];
            hdx += hb[m][k] * dx[c + k];
        }
        let var = lin.variance[m];
        let s = hph + var;
        if !(s > 0.0 && s.is_finite()) {
            return (SlotStatus::Failed, f64::NAN, dx);
        }
        ill |= var < ILL_CONDITIONED * s;
        // the innovation of component m after components 0..m, on the one linearization
        let y = lin.residual[m] - hdx;
        nis += y * y / s;
        let inv = 1.0 / s;
        let mut kg = [0.0; 12];
        let mut z = [0.0; 12];
        for i in 0..12 {
            kg[i] = b[i] * inv;
            z[i] = b[i] - kg[i] * s;
            dx[i] += kg[i] * y;
        }
        // the first component reads the prior, the others what the previous one left in w;
        // the last forms only the upper triangle, its lower being overwritten by the mirror below
        match (m == 0, m + 1 < M) {
            (true, true) => kernels.joseph_into(src, w, &kg, &z, &b),
            (true, false) => kernels.joseph_upper_into(src, w, &kg, &z, &b),
            (false, true) => kernels.joseph(w, &kg, &z, &b),
            (false, false) => kernels.joseph_upper(w, &kg, &z, &b),
        }
    }
    if !nis.is_finite() {
        return (SlotStatus::Failed, nis, dx);
    }
    if let Some(g) = gate
        && nis > g.threshold(M)
    {
        return (SlotStatus::Gated, nis, dx);
    }
    let mut ok = true;
    for j in 0..12 {
        ok &= w[j][j] >= 0.0;
        for i in 0..j {
            w[i][j] = w[j][i];
        }
    }
    ok &= all_finite(w) && dx.iter().all(|v| v.is_finite());
    if !ok || (check && ill && !positive_definite_impl(kernels, w)) {
        return (SlotStatus::Failed, nis, dx);
    }
    (SlotStatus::Applied, nis, dx)
}

/// The normalised squared error `e^T P^-1 e` by the `L D L^T` factorisation of
/// [`positive_definite`] (`P = L D L^T`, `u = L^-1 e`, `sum u_k^2 / d_k`); `None` when `P` is
/// not positive definite.
#[inline]
pub(crate) fn normalized_squared(p: &Matrix12, e: &Vector12) -> Option<f64> {
    #[cfg(target_arch = "x86_64")]
    if let Some(k) = Avx2::detect() {
        // SAFETY: the CPU supports AVX2 (the token exists only after detection)
        return unsafe { normalized_squared_avx2(k, &p.data.0, e) };
    }
    normalized_squared_impl(Scalar, &p.data.0, e)
}

/// [`normalized_squared_impl`] compiled for AVX2 (bit for bit the baseline result).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn normalized_squared_avx2(k: Avx2, cols: &[[f64; 12]; 12], e: &Vector12) -> Option<f64> {
    normalized_squared_impl(k, cols, e)
}

#[inline(always)]
fn normalized_squared_impl<K: Kernels>(k: K, cols: &[[f64; 12]; 12], e: &Vector12) -> Option<f64> {
    let mut a = *cols;
    if !ldl_in_place(k, &mut a) {
        return None;
    }
    // below the diagonal, column k holds d_k L[:, k]: forward substitution L u = e, right-looking
    let mut u = [0.0; 12];
    u.copy_from_slice(e.as_slice());
    let mut sum = 0.0;
    for k in 0..12 {
        let d = a[k][k];
        let uk = u[k];
        sum += uk * uk / d;
        let l = uk / d;
        for i in k + 1..12 {
            u[i] -= a[k][i] * l;
        }
    }
    sum.is_finite().then_some(sum)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SymmetricEigen;

    #[test]
    fn definiteness_agrees_with_the_eigenvalues() {
        // Q diag(lambda) Q^T with one eigenvalue swept through zero
        let l = Matrix12::from_fn(|i, j| if j <= i { ((i + 2 * j) % 5) as f64 * 0.2 + 0.1 } else { 0.0 });
        let q = SymmetricEigen::new(l * l.transpose()).eigenvectors;
        for (lam, expected) in [(1e-3, true), (1e-12, true), (0.0, false), (-1e-12, false), (-1e-3, false)] {
            let mut d = Matrix12::identity();
            d[(7, 7)] = lam;
            let p = q * d * q.transpose();
            let p = (p + p.transpose()) * 0.5;
            assert_eq!(positive_definite_matrix(&p), expected, "eigenvalue {lam:e}");
        }
        let mut p = Matrix12::identity();
        p[(3, 5)] = f64::NAN;
        p[(5, 3)] = f64::NAN;
        assert!(!positive_definite_matrix(&p));
    }
}

#[cfg(test)]
mod factorisation_tests {
    use super::*;
    use crate::base::random::SplitMix64;

    /// The textbook right-looking `L D L^T` on rows `j..` of each column only, and the
    /// normalised squared error from it.
    fn reference(cols: &[[f64; 12]; 12], e: &Vector12) -> ([[f64; 12]; 12], Option<f64>) {
        let mut a = *cols;
        for k in 0..12 {
            let d = a[k][k];
            if !(d > 0.0 && d.is_finite()) {
                return (a, None);
            }
            let inv = 1.0 / d;
            let ck = a[k];
            for j in k + 1..12 {
                let l = ck[j] * inv;
                for i in j..12 {
                    a[j][i] -= ck[i] * l;
                }
            }
        }
        let mut u = [0.0; 12];
        u.copy_from_slice(e.as_slice());
        let mut sum = 0.0;
        for k in 0..12 {
            let (d, uk) = (a[k][k], u[k]);
            sum += uk * uk / d;
            let l = uk / d;
            for i in k + 1..12 {
                u[i] -= a[k][i] * l;
            }
        }
        (a, sum.is_finite().then_some(sum))
    }

    #[test]
    fn the_grouped_factorisation_is_bit_for_bit_the_textbook_one() {
        let mut rng = SplitMix64::new(5);
        for case in 0..100 {
            let mut u = || 2.0 * rng.uniform() - 1.0;
            let l = Matrix12::from_fn(|i, j| if j <= i { u() } else { 0.0 });
            // every fifth case indefinite (a negative shift)
            let shift = if case % 5 == 4 { -0.5 } else { 0.05 };
            let p = l * l.transpose() + Matrix12::identity() * shift;
            let p = (p + p.transpose()) * 0.5;
            let e = Vector12::from_fn(|_, _| u());
            let (lref, nref) = reference(&p.data.0, &e);
            let mut a = p.data.0;
            let ok = ldl_in_place(Scalar, &mut a);
            assert_eq!(ok, nref.is_some(), "case {case}");
            if ok {
                for j in 0..12 {
                    for i in j..12 {
                        assert_eq!(a[j][i].to_bits(), lref[j][i].to_bits(), "case {case} ({i}, {j})");
                    }
                }
            }
            let n = normalized_squared_impl(Scalar, &p.data.0, &e);
            assert_eq!(n.map(f64::to_bits), nref.map(f64::to_bits), "case {case}");
            assert_eq!(normalized_squared(&p, &e).map(f64::to_bits), nref.map(f64::to_bits), "case {case}");
            assert_eq!(positive_definite_matrix(&p), nref.is_some(), "case {case}");
        }
    }
}

#[cfg(test)]
mod structured_tests {
    use super::*;
    use crate::base::math::Vector3;
    use crate::base::random::SplitMix64;
    use nalgebra::{DMatrix, DVector, Matrix3x6};

    /// A random symmetric positive definite `P` (`L L^T + 0.1 I`, `L` lower with entries in
    /// `[-1, 1)`), a state and a random 1- or 3-row `H` block at columns 0 or 6.
    fn random_case(rng: &mut SplitMix64, dim: usize, col: usize) -> (Vector12, Matrix12, Linearized) {
        let mut u = || 2.0 * rng.uniform() - 1.0;
        let l = Matrix12::from_fn(|i, j| if j <= i { u() } else { 0.0 });
        let p = l * l.transpose() + Matrix12::identity() * 0.1;
        let p = (p + p.transpose()) * 0.5;
        let x = Vector12::from_fn(|_, _| u());
        let mut block = Matrix3x6::from_fn(|_, _| u());
        let mut residual = Vector3::from_fn(|_, _| u());
        let mut variance = Vector3::from_fn(|_, _| 0.01 + u().abs());
        for r in dim..3 {
            block.set_row(r, &nalgebra::RowVector6::zeros());
            residual[r] = 0.0;
            variance[r] = 0.0;
        }
        (x, p, Linearized { dim, residual, block, col, variance })
    }

    #[test]
    fn the_structured_update_equals_the_dense_joseph_form() {
        // the dense reference: H (dim x 12), S = H P H^T + R, K = P H^T S^-1, x + K y and
        // (I - K H) P (I - K H)^T + K R K^T, all with nalgebra's general products and inverse
        let mut rng = SplitMix64::new(7);
        let mut worst = 0.0f64;
        for case in 0..200 {
            let (dim, col) = ([1, 3][case % 2], [0, 6][(case / 2) % 2]);
            let (x, p, lin) = random_case(&mut rng, dim, col);
            let mut h = DMatrix::zeros(dim, 12);
            for r in 0..dim {
                for k in 0..6 {
                    h[(r, col + k)] = lin.block[(r, k)];
                }
            }
            let pd = DMatrix::from_column_slice(12, 12, p.as_slice());
            let r = DMatrix::from_diagonal(&DVector::from_iterator(dim, lin.variance.iter().take(dim).copied()));
            let s = &h * &pd * h.transpose() + &r;
            let k = &pd * h.transpose() * s.clone().try_inverse().unwrap();
            let y = DVector::from_iterator(dim, lin.residual.iter().take(dim).copied());
            let x_ref = DVector::from_column_slice(x.as_slice()) + &k * &y;
            let ikh = DMatrix::identity(12, 12) - &k * &h;
            let p_ref = &ikh * &pd * ikh.transpose() + &k * &r * k.transpose();
            let nis_ref = (y.transpose() * s.try_inverse().unwrap() * &y)[(0, 0)];
            // out of place into a buffer of NaN: every entry must be written
            let (mut x1, mut p1) = (x, Matrix12::from_element(f64::NAN));
            let (status, nis) = if dim == 1 {
                update_block::<1, _>(Scalar, &mut x1, &p, &mut p1, &lin, None, true)
            } else {
                update_block::<3, _>(Scalar, &mut x1, &p, &mut p1, &lin, None, true)
            };
            assert_eq!(status, SlotStatus::Applied);
            assert_eq!(p1, p1.transpose(), "P not exactly symmetric");
            let scale = p.abs().max();
            let dp = (DMatrix::from_column_slice(12, 12, p1.as_slice()) - &p_ref).abs().max() / scale;
            let dx = (DVector::from_column_slice(x1.as_slice()) - &x_ref).abs().max() / x_ref.abs().max();
            let dnis = (nis - nis_ref).abs() / nis_ref;
            worst = worst.max(dp).max(dx).max(dnis);
            assert!(dp < 1e-12 && dx < 1e-12 && dnis < 1e-12, "case {case}: dP {dp:e} dx {dx:e} nis {dnis:e}");
        }
        println!("structured vs dense Joseph update: worst relative difference {worst:e}");
    }

    #[test]
    fn the_avx2_build_is_bit_for_bit_the_baseline() {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            let mut rng = SplitMix64::new(11);
            for case in 0..50 {
                let (x, p, lin) = random_case(&mut rng, [1, 3][case % 2], [0, 6][(case / 2) % 2]);
                let (mut xa, mut pa, mut xb, mut pb) = (x, p, x, p);
                let ra = if lin.dim == 1 {
                    update_block::<1, _>(Scalar, &mut xa, &p, &mut pa, &lin, None, true)
                } else {
                    update_block::<3, _>(Scalar, &mut xa, &p, &mut pa, &lin, None, true)
                };
                // SAFETY: AVX2 detected above
                let rb = unsafe { block_avx2(Avx2::detect().unwrap(), &mut xb, &mut pb, &lin) };
                assert_eq!((ra.0, ra.1.to_bits()), (rb.0, rb.1.to_bits()), "case {case}");
                assert!(
                    crate::navigation::ekf::kernels::same_bits(xa.as_slice(), xb.as_slice())
                        && crate::navigation::ekf::kernels::same_bits(pa.as_slice(), pb.as_slice()),
                    "case {case}"
                );
                // SAFETY: as above
                let k = Avx2::detect().unwrap();
                assert_eq!(positive_definite_impl(Scalar, &pa.data.0), unsafe {
                    positive_definite_avx2(k, &pa.data.0)
                });
                let e = Vector12::from_fn(|i, _| (i as f64 * 0.37).sin());
                // SAFETY: as above
                let nees = unsafe { normalized_squared_avx2(k, &pa.data.0, &e) };
                assert_eq!(normalized_squared_impl(Scalar, &pa.data.0, &e).map(f64::to_bits), nees.map(f64::to_bits));
            }
        } else {
            eprintln!("the AVX2 update was not compared: this CPU has no AVX2");
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn block_avx2(k: Avx2, x: &mut Vector12, p: &mut Matrix12, lin: &Linearized) -> (SlotStatus, f64) {
        let src = *p;
        if lin.dim == 1 {
            update_block::<1, _>(k, x, &src, p, lin, None, true)
        } else {
            update_block::<3, _>(k, x, &src, p, lin, None, true)
        }
    }
}
