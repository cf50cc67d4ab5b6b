//! One block measurement update in Joseph form, on fixed-size arrays (no heap; the long loops
//! run down the columns of the column-major `P`, so they vectorize).
//!
//! With `H = [0 .. Hb .. 0]` non-zero in six columns from `c`, `y = z - h(x)`, `R = diag(var)`:
//!
//! - `HP = Hb P[c..c+6, :]`, `S = HP[:, c..c+6] Hb^T + R`, `S = L L^T` (Cholesky),
//!   `nis = y^T S^-1 y`,
//! - `K^T = S^-1 HP` (`K = P H^T S^-1`, `P` symmetric), `x += K y`,
//! - Joseph form (Bucy & Joseph 1968; Grewal & Andrews 2015, sec. 5.4), exact for any gain:
//!   `(I - K H) P (I - K H)^T + K R K^T = W - Z K^T` with `W = P - K HP`,
//!   `Z = W H^T - K R` (`W H^T = W[:, c..c+6] Hb^T`), i.e.
//!   `P_ij - sum_m (K_im HP_mj + Z_im K_jm)`, whose upper triangle is kept and mirrored (`P`
//!   stays exactly symmetric): rows `0..=j` of column `j` only, about 1.2k multiply-adds for 3
//!   components.
//!
//! The update is refused (nothing changes) when `S` is not positive definite, anything comes
//! out non-finite, a new variance negative, or (with the check on, the default) the new `P` is
//! not positive definite ([`positive_definite`]: a right-looking `L D L^T` factorisation, 286
//! multiply-subtracts, about 1.2k instructions, 40 % of the former left-looking one's). The last guards against round-off, not the algebra:
//! the Joseph form is positive definite for any gain in exact arithmetic, but once `P` holds
//! eigenvalues below its rounding (`R / P` under about 1e-16, e.g. a 1e-9 m sensor against a
//! 0.5 m prior) the computed result can be indefinite, and then only a refusal keeps it sound.
//!
//! On x86-64 CPUs with AVX2 (detected at run time) the update and the check run as AVX2
//! builds of the same code: 4-wide vectors, the same operations in the same order and no fused
//! multiply-add, so bit for bit the baseline result (a test pins it).

use crate::base::math::Vector12;
use crate::navigation::ekf::Matrix12;
use crate::navigation::ekf::filter::Gate;
use crate::navigation::ekf::history::SlotStatus;
use crate::navigation::ekf::observation::{Linearized, Observation};

/// Whether the symmetric matrix with columns `cols` (only the lower triangle counts) is
/// positive definite: its factorisation `L D L^T` (unit lower `L`, the Cholesky
/// factorisation without square roots) exists with finite positive pivots `D`.
#[inline]
pub(crate) fn positive_definite(cols: &[[f64; 12]; 12]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (detected just above)
        return unsafe { positive_definite_avx2(cols) };
    }
    positive_definite_impl(cols)
}

/// [`positive_definite_impl`] compiled for AVX2 (4-wide vectors; the same operations in the same
/// order, no fused multiply-add: bit for bit the baseline result).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn positive_definite_avx2(cols: &[[f64; 12]; 12]) -> bool {
    positive_definite_impl(cols)
}

#[inline(always)]
fn positive_definite_impl(cols: &[[f64; 12]; 12]) -> bool {
    // LDL^T, right-looking on the lower triangle, in place on a copy: after pivot k, column j
    // > k of the Schur complement is A[:, j] - A[:, k] L[j][k] (rows j.. only, from an even
    // row so that the pairs vectorize; the extra entry above the diagonal is never read): 286
    // multiply-subtracts, the columns of one pivot independent of each other. One function per
    // pivot (all loop bounds constant: unrolled, no bounds checks)
    let mut a = *cols;
    ldl_pivot::<0>(&mut a)
        && ldl_pivot::<1>(&mut a)
        && ldl_pivot::<2>(&mut a)
        && ldl_pivot::<3>(&mut a)
        && ldl_pivot::<4>(&mut a)
        && ldl_pivot::<5>(&mut a)
        && ldl_pivot::<6>(&mut a)
        && ldl_pivot::<7>(&mut a)
        && ldl_pivot::<8>(&mut a)
        && ldl_pivot::<9>(&mut a)
        && ldl_pivot::<10>(&mut a)
        && ldl_pivot::<11>(&mut a)
}

/// Pivot `K` of [`positive_definite`]: false when it is not finite and positive.
#[inline(always)]
fn ldl_pivot<const K: usize>(a: &mut [[f64; 12]; 12]) -> bool {
    let d = a[K][K];
    if !(d > 0.0 && d.is_finite()) {
        return false;
    }
    let inv = 1.0 / d;
    let ck = a[K];
    for j in K + 1..12 {
        let l = ck[j] * inv;
        let lo = j & !1;
        for i in lo..12 {
            a[j][i] -= ck[i] * l;
        }
    }
    true
}

/// [`positive_definite`] of a [`Matrix12`].
#[inline]
pub(crate) fn positive_definite_matrix(p: &Matrix12) -> bool {
    positive_definite(&p.data.0)
}

/// One update of `(x, p)` with `obs` linearized at `x`; `(verdict, nis)`.
/// `check`: refuse an update whose covariance is not positive definite ([`positive_definite`]);
/// without it only negative variances are refused.
#[inline]
pub(crate) fn update(
    x: &mut Vector12,
    p: &mut Matrix12,
    obs: &Observation,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2 (detected just above)
        return unsafe { update_avx2(x, p, obs, gate, check) };
    }
    update_impl(x, p, obs, gate, check)
}

/// [`update_impl`] compiled for AVX2 (4-wide vectors; the same operations in the same order,
/// no fused multiply-add: bit for bit the baseline result).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn update_avx2(
    x: &mut Vector12,
    p: &mut Matrix12,
    obs: &Observation,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    update_impl(x, p, obs, gate, check)
}

#[inline(always)]
fn update_impl(
    x: &mut Vector12,
    p: &mut Matrix12,
    obs: &Observation,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    let l = obs.linearize(x);
    if l.dim == 1 { update_block::<1>(x, p, &l, gate, check) } else { update_block::<3>(x, p, &l, gate, check) }
}

#[inline(always)]
#[allow(clippy::needless_range_loop)]
fn update_block<const M: usize>(
    x: &mut Vector12,
    p: &mut Matrix12,
    lin: &Linearized,
    gate: Option<&Gate>,
    check: bool,
) -> (SlotStatus, f64) {
    let c = lin.col;
    let mut hb = [[0.0; 6]; M];
    let mut y = [0.0; M];
    let mut var = [0.0; M];
    for m in 0..M {
        for k in 0..6 {
            hb[m][k] = lin.block[(m, k)];
        }
        y[m] = lin.residual[m];
        var[m] = lin.variance[m];
    }
    // column-major storage: pc[j][i] = P[i][j]; every long inner loop runs down a column
    let pc = &p.data.0;
    let pcol = |j: usize| -> &[f64; 12] { &pc[j] };
    // HP (M x 12): row m is sum_k Hb[m][k] P[c+k, :] = sum_k Hb[m][k] P[:, c+k] (P is exactly
    // symmetric), six column axpys per row
    let mut hp = [[0.0; 12]; M];
    for k in 0..6 {
        let pk = pcol(c + k);
        for m in 0..M {
            let b = hb[m][k];
            for i in 0..12 {
                hp[m][i] += b * pk[i];
            }
        }
    }
    // S = HP[:, c..c+6] Hb^T + R, its Cholesky factor L and S^-1 = L^-T L^-1
    let mut s = [[0.0; M]; M];
    for a in 0..M {
        for b in 0..=a {
            let mut v = 0.0;
            for k in 0..6 {
                v += hp[a][c + k] * hb[b][k];
            }
            s[a][b] = v;
        }
        s[a][a] += var[a];
    }
    let mut l = [[0.0; M]; M];
    for i in 0..M {
        for j in 0..=i {
            let mut v = s[i][j];
            for k in 0..j {
                v -= l[i][k] * l[j][k];
            }
            if i == j {
                if !(v > 0.0 && v.is_finite()) {
                    return (SlotStatus::Failed, f64::NAN);
                }
                l[i][i] = v.sqrt();
            } else {
                l[i][j] = v / l[j][j];
            }
        }
    }
    // L^-1 (lower) by forward substitution, then S^-1
    let mut li = [[0.0; M]; M];
    for j in 0..M {
        li[j][j] = 1.0 / l[j][j];
        for i in j + 1..M {
            let mut v = 0.0;
            for k in j..i {
                v -= l[i][k] * li[k][j];
            }
            li[i][j] = v / l[i][i];
        }
    }
    let mut si = [[0.0; M]; M];
    for a in 0..M {
        for b in 0..M {
            let mut v = 0.0;
            for k in a.max(b)..M {
                v += li[k][a] * li[k][b];
            }
            si[a][b] = v;
        }
    }
    let mut nis = 0.0;
    for a in 0..M {
        for b in 0..M {
            nis += y[a] * si[a][b] * y[b];
        }
    }
    if !nis.is_finite() {
        return (SlotStatus::Failed, nis);
    }
    if let Some(g) = gate
        && nis > g.threshold(M)
    {
        return (SlotStatus::Gated, nis);
    }
    // K^T = S^-1 HP: kt[m][i] = K[i][m]
    let mut kt = [[0.0; 12]; M];
    for m in 0..M {
        for n in 0..M {
            let b = si[m][n];
            for i in 0..12 {
                kt[m][i] += b * hp[n][i];
            }
        }
    }
    // W[:, c+k] = P[:, c+k] - K HP[:, c+k]; Z^T[m] = sum_k W[:, c+k] Hb[m][k] - K[:, m] R_m
    let mut zt = [[0.0; 12]; M];
    for m in 0..M {
        for i in 0..12 {
            zt[m][i] = -kt[m][i] * var[m];
        }
    }
    for k in 0..6 {
        let mut wk = *pcol(c + k);
        for m in 0..M {
            let b = hp[m][c + k];
            for i in 0..12 {
                wk[i] -= kt[m][i] * b;
            }
        }
        for m in 0..M {
            let b = hb[m][k];
            for i in 0..12 {
                zt[m][i] += wk[i] * b;
            }
        }
    }
    // the upper triangle of P[:, j] - sum_m (K[:, m] HP[m][j] + Z[:, m] K[j][m]), rows
    // 0..=j rounded up to an even count (pairs vectorize; the extra entry below the diagonal
    // is overwritten by the mirror), then mirrored: P stays exactly symmetric
    let mut out = *pc;
    let finite = joseph_col::<0, M>(&mut out[0], &hp, &kt, &zt)
        & joseph_col::<1, M>(&mut out[1], &hp, &kt, &zt)
        & joseph_col::<2, M>(&mut out[2], &hp, &kt, &zt)
        & joseph_col::<3, M>(&mut out[3], &hp, &kt, &zt)
        & joseph_col::<4, M>(&mut out[4], &hp, &kt, &zt)
        & joseph_col::<5, M>(&mut out[5], &hp, &kt, &zt)
        & joseph_col::<6, M>(&mut out[6], &hp, &kt, &zt)
        & joseph_col::<7, M>(&mut out[7], &hp, &kt, &zt)
        & joseph_col::<8, M>(&mut out[8], &hp, &kt, &zt)
        & joseph_col::<9, M>(&mut out[9], &hp, &kt, &zt)
        & joseph_col::<10, M>(&mut out[10], &hp, &kt, &zt)
        & joseph_col::<11, M>(&mut out[11], &hp, &kt, &zt);
    let mut ok = finite;
    for j in 0..12 {
        ok &= out[j][j] >= 0.0;
        for i in 0..j {
            out[i][j] = out[j][i];
        }
    }
    let mut dx = [0.0; 12];
    for m in 0..M {
        for i in 0..12 {
            dx[i] += kt[m][i] * y[m];
        }
    }
    ok &= dx.iter().fold(true, |f, v| f & v.is_finite());
    if !ok || (check && !positive_definite_impl(&out)) {
        return (SlotStatus::Failed, nis);
    }
    for (xi, d) in x.iter_mut().zip(dx) {
        *xi += d;
    }
    p.data.0 = out;
    (SlotStatus::Applied, nis)
}
/// Rows `0..=J` (rounded up to an even count) of column `J` of the Joseph-form covariance:
/// `P[:, J] - sum_m (K[:, m] HP[m][J] + Z[:, m] K[J][m])`, in place; whether they are finite.
/// One function per column: the loop bounds are constants (unrolled, no bounds checks).
#[inline(always)]
fn joseph_col<const J: usize, const M: usize>(
    oj: &mut [f64; 12],
    hp: &[[f64; 12]; M],
    kt: &[[f64; 12]; M],
    zt: &[[f64; 12]; M],
) -> bool {
    let n = (J + 2) & !1;
    for m in 0..M {
        let (b1, b2) = (hp[m][J], kt[m][J]);
        for i in 0..n {
            oj[i] -= kt[m][i] * b1 + zt[m][i] * b2;
        }
    }
    oj[..n].iter().fold(true, |f, v| f & v.is_finite())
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
            let (mut x1, mut p1) = (x, p);
            let (status, nis) = if dim == 1 {
                update_block::<1>(&mut x1, &mut p1, &lin, None, true)
            } else {
                update_block::<3>(&mut x1, &mut p1, &lin, None, true)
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
                    update_block::<1>(&mut xa, &mut pa, &lin, None, true)
                } else {
                    update_block::<3>(&mut xa, &mut pa, &lin, None, true)
                };
                // SAFETY: AVX2 detected above
                let rb = unsafe { block_avx2(&mut xb, &mut pb, &lin) };
                assert_eq!((ra.0, ra.1.to_bits(), xa, pa), (rb.0, rb.1.to_bits(), xb, pb), "case {case}");
                // SAFETY: as above
                assert_eq!(positive_definite_impl(&pa.data.0), unsafe { positive_definite_avx2(&pa.data.0) });
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn block_avx2(x: &mut Vector12, p: &mut Matrix12, lin: &Linearized) -> (SlotStatus, f64) {
        if lin.dim == 1 { update_block::<1>(x, p, lin, None, true) } else { update_block::<3>(x, p, lin, None, true) }
    }
}
