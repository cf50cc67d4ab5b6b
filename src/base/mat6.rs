//! `M v` for a 6x6 matrix and a 6-vector, bit for bit nalgebra's `M * v`, in SSE2 lanes on
//! x86_64 (the body model's inner loop takes about 30 of these products per step).
//!
//! nalgebra forms a static matrix-vector product column by column (`gemv`): row `i` is
//! `((((m_i0 v_0 + m_i1 v_1) + m_i2 v_2) + m_i3 v_3) + m_i4 v_4) + m_i5 v_5`, each product
//! rounded, each sum left to right (its `1 * m_ij` and `1 * y_i` factors are exact). The kernel
//! does the same operations in the same order on rows in pairs, so each lane is that row's
//! scalar sum; the portable path is nalgebra's product itself. A matrix whose entries with
//! `i + j` odd are zero (a body symmetric about its x-z plane) is also held split, for
//! [`kernel_vec6`]'s product over its other half only: nalgebra's but for the sign of a zero
//! row (see [`Matrix6Kernel`]).

use crate::base::math::{Matrix6, Vector6};

/// A 6x6 matrix held 16-byte aligned, for the products a step takes most often (the body
/// model's `M^-1`, `M`, `M_RB` and `D_L`). Its column pairs are then aligned, so the SSE2 kernel
/// loads them with aligned loads, which the compiler can fold into a multiplication (an SSE2
/// instruction takes a memory operand only if it is aligned). It folds one of each column's
/// three, the last product the column's broadcast serves (the other two keep the broadcast and
/// load the matrix into a register of their own, as SSE2's two-operand multiplication
/// overwrites one operand): 6 instructions fewer per product, the same operations in the same
/// order (bit for bit [`mat6_vec6`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(16))]
pub struct AlignedMatrix6(pub Matrix6);

/// A 6x6 matrix the kernels multiply: a [`Matrix6`] anywhere in memory, or an
/// [`AlignedMatrix6`] (each bit for bit nalgebra's `m * v`).
pub trait Mat6Times {
    /// `self * v`.
    fn times(&self, v: &Vector6) -> Vector6;
}

impl Mat6Times for Matrix6 {
    #[inline]
    fn times(&self, v: &Vector6) -> Vector6 {
        mat6_vec6(self, v)
    }
}

impl Mat6Times for AlignedMatrix6 {
    #[inline]
    fn times(&self, v: &Vector6) -> Vector6 {
        mat6_vec6_aligned(self, v)
    }
}

/// `m * v`, bit for bit nalgebra's product, signed zeros and infinities included (a NaN where
/// nalgebra gives NaN, its payload and sign not guaranteed).
///
/// Not inlined: about a dozen call sites run every step of a campaign run, and one shared copy
/// keeps the code that step executes small enough for the instruction cache (inlined, each
/// site held its own 0.4 KB copy; the step ran slower although it executed fewer instructions).
#[inline(never)]
pub fn mat6_vec6(m: &Matrix6, v: &Vector6) -> Vector6 {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target); unaligned loads
        unsafe { sse2::<false>(m, v) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        m * v
    }
}

/// [`mat6_vec6`] of an aligned matrix (bit for bit the same; fewer instructions). Not inlined,
/// for the same reason.
#[inline(never)]
pub fn mat6_vec6_aligned(m: &AlignedMatrix6, v: &Vector6) -> Vector6 {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE2 is part of every x86_64 CPU; `AlignedMatrix6` is 16-byte aligned, so every
        // column pair (offset 16 k bytes) is too
        unsafe { sse2::<true>(&m.0, v) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        m.0 * v
    }
}

/// The two f64 of `a` (at least two) in one SSE2 register: an aligned load with `ALIGNED`, which
/// the compiler can fold into the arithmetic that uses it, else an unaligned one.
///
/// # Safety
/// The CPU must support SSE2; with `ALIGNED`, `a` must start at a 16-byte boundary.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
#[inline]
unsafe fn load_pair<const ALIGNED: bool>(a: &[f64]) -> std::arch::x86_64::__m128d {
    use std::arch::x86_64::{_mm_load_pd, _mm_loadu_pd};
    debug_assert!(a.len() >= 2 && (!ALIGNED || a.as_ptr().align_offset(16) == 0), "a misaligned pair");
    // SAFETY: the caller's promises
    unsafe { if ALIGNED { _mm_load_pd(a.as_ptr()) } else { _mm_loadu_pd(a.as_ptr()) } }
}

/// # Safety
/// The CPU must support SSE2 (every x86_64 CPU does); with `ALIGNED`, `m` must be 16-byte
/// aligned.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
#[inline]
unsafe fn sse2<const ALIGNED: bool>(m: &Matrix6, v: &Vector6) -> Vector6 {
    use std::arch::x86_64::{__m128d, _mm_add_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd};
    // column-major storage: column j is `s[6 j..6 j + 6]`, rows in pairs `(0, 1), (2, 3), (4, 5)`
    let s: &[f64] = m.as_slice();
    assert!(s.len() == 36);
    let load = |k: usize| -> __m128d {
        // SAFETY: `s[k..k + 2]` holds two f64; with ALIGNED, `k` is even and the matrix 16-byte
        // aligned (the caller's promise), so the pair is too
        unsafe { load_pair::<ALIGNED>(&s[k..k + 2]) }
    };
    let x = _mm_set1_pd(v[0]);
    let mut acc = [_mm_mul_pd(load(0), x), _mm_mul_pd(load(2), x), _mm_mul_pd(load(4), x)];
    for j in 1..6 {
        let x = _mm_set1_pd(v[j]);
        for (r, a) in acc.iter_mut().enumerate() {
            *a = _mm_add_pd(*a, _mm_mul_pd(load(6 * j + 2 * r), x));
        }
    }
    let mut out = [0.0; 6];
    for (r, a) in acc.into_iter().enumerate() {
        let o = &mut out[2 * r..2 * r + 2];
        // SAFETY: `o` holds two f64; unaligned store
        unsafe { _mm_storeu_pd(o.as_mut_ptr(), a) };
    }
    Vector6::from(out)
}

/// `(m * a, m * b)`: two products with one matrix, each bit for bit [`mat6_vec6`]'s (the same
/// operations in the same order; the matrix's columns are loaded once for both).
#[inline]
pub fn mat6_vec6_pair(m: &Matrix6, a: &Vector6, b: &Vector6) -> (Vector6, Vector6) {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
        unsafe { sse2_pair(m, a, b) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        (m * a, m * b)
    }
}

/// # Safety
/// The CPU must support SSE2 (every x86_64 CPU does).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
#[inline]
unsafe fn sse2_pair(m: &Matrix6, a: &Vector6, b: &Vector6) -> (Vector6, Vector6) {
    use std::arch::x86_64::{__m128d, _mm_add_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd};
    let s: &[f64] = m.as_slice();
    assert!(s.len() == 36);
    // (each column pair serves both products, so it is loaded into a register either way: an
    // aligned matrix would not save an instruction here)
    let load = |k: usize| -> __m128d {
        // SAFETY: `s[k..k + 2]` holds two f64; unaligned load
        unsafe { load_pair::<false>(&s[k..k + 2]) }
    };
    let column = |j: usize| [load(6 * j), load(6 * j + 2), load(6 * j + 4)];
    let c0 = column(0);
    let (xa, xb) = (_mm_set1_pd(a[0]), _mm_set1_pd(b[0]));
    let mut acc_a = c0.map(|c| _mm_mul_pd(c, xa));
    let mut acc_b = c0.map(|c| _mm_mul_pd(c, xb));
    for j in 1..6 {
        let c = column(j);
        let (xa, xb) = (_mm_set1_pd(a[j]), _mm_set1_pd(b[j]));
        for r in 0..3 {
            acc_a[r] = _mm_add_pd(acc_a[r], _mm_mul_pd(c[r], xa));
            acc_b[r] = _mm_add_pd(acc_b[r], _mm_mul_pd(c[r], xb));
        }
    }
    let store = |acc: [__m128d; 3]| {
        let mut out = [0.0; 6];
        for (r, v) in acc.into_iter().enumerate() {
            let o = &mut out[2 * r..2 * r + 2];
            // SAFETY: `o` holds two f64; unaligned store
            unsafe { _mm_storeu_pd(o.as_mut_ptr(), v) };
        }
        Vector6::from(out)
    };
    (store(acc_a), store(acc_b))
}

/// A 6x6 matrix whose entries `(i, j)` with `i + j` odd are all zero, held for
/// [`kernel_vec6`]: rows `0, 2, 4` read only columns `0, 2, 4` and rows `1, 3, 5` only columns
/// `1, 3, 5` (surge, heave, pitch against sway, roll, yaw: the linear terms of a body symmetric
/// about its x-z plane, every built-in part and the paper's fleet, whose `M`, `M^-1`, `M_RB`,
/// `M_A` and `D_L` all have this pattern). Stored as the three row pairs' three column pairs,
/// `c[p][k] = (m[2p][2k], m[2p + 1][2k + 1])`, 16-byte aligned: each row pair is then three
/// products of a pair of the matrix with a pair of `v` as it lies in memory, no broadcasts.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(16))]
struct SplitMatrix6 {
    c: [[[f64; 2]; 3]; 3],
}

impl SplitMatrix6 {
    /// `m` split, or `None` when an entry with `i + j` odd is not zero.
    fn of(m: &Matrix6) -> Option<Self> {
        if (0..6).any(|i| (0..6).any(|j| (i + j) % 2 == 1 && m[(i, j)] != 0.0)) {
            return None;
        }
        let mut c = [[[0.0; 2]; 3]; 3];
        for (p, row) in c.iter_mut().enumerate() {
            for (k, pair) in row.iter_mut().enumerate() {
                *pair = [m[(2 * p, 2 * k)], m[(2 * p + 1, 2 * k + 1)]];
            }
        }
        Some(Self { c })
    }
}

/// A 6x6 matrix as the body model multiplies it every step: the matrix, 16-byte aligned, and
/// its split form when its entries with `i + j` odd are all zero.
///
/// [`kernel_vec6`] of a split matrix sums each row's three terms in nalgebra's order and skips
/// the three zero entries' products `0 * v_j`. A zero added to a sum leaves it unchanged unless
/// the sum is itself zero, so the product is bit for bit nalgebra's except in two cases that no
/// result of the crate depended on when it was introduced (every shipped scenario's time series
/// and the 20-run campaign were byte for byte those of the dense products;
/// `tests/navigation_modes.rs` keeps four of those time series pinned):
/// - a row whose three kept terms are all zero (the velocities of its group exactly zero, as
///   at rest) is a zero whose sign can differ: nalgebra's sum is `-0` only if all six terms are;
/// - a non-finite `v_j` makes the rows of its own group non-finite, as nalgebra does, but the
///   rows of the other group are whatever their own terms give, finite or infinite, where
///   nalgebra's `0 * inf` makes them NaN; the step that took such a product is refused as
///   diverged either way.
///
/// (A NaN comes out where nalgebra gives NaN otherwise, its payload not guaranteed, as for the
/// dense kernels.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matrix6Kernel {
    /// The matrix.
    pub dense: AlignedMatrix6,
    split: Option<SplitMatrix6>,
}

impl Matrix6Kernel {
    /// The kernel of `m` (split when its pattern allows).
    pub fn new(m: Matrix6) -> Self {
        Self { dense: AlignedMatrix6(m), split: SplitMatrix6::of(&m) }
    }

    /// Whether products take the split form.
    pub fn is_split(&self) -> bool {
        self.split.is_some()
    }

    /// The kernel of `m` without its split form (for tests that compare the two).
    #[cfg(test)]
    pub(crate) fn dense_only(m: Matrix6) -> Self {
        Self { dense: AlignedMatrix6(m), split: None }
    }
}

impl Mat6Times for Matrix6Kernel {
    #[inline]
    fn times(&self, v: &Vector6) -> Vector6 {
        kernel_vec6(self, v)
    }
}

/// `m * v`: the split product when `m` has one (see [`Matrix6Kernel`]; on x86_64), else
/// [`mat6_vec6_aligned`]. Not inlined, for the reason [`mat6_vec6`] gives.
#[inline(never)]
pub fn kernel_vec6(m: &Matrix6Kernel, v: &Vector6) -> Vector6 {
    #[cfg(target_arch = "x86_64")]
    if let Some(s) = &m.split {
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
        return unsafe { split_sse2(s, [v]) }[0];
    }
    mat6_vec6_aligned(&m.dense, v)
}

/// `(m * a, m * b)` as [`kernel_vec6`] gives each (the split matrix's pairs loaded once for
/// both), else [`mat6_vec6_pair`].
#[inline(never)]
pub fn kernel_vec6_pair(m: &Matrix6Kernel, a: &Vector6, b: &Vector6) -> (Vector6, Vector6) {
    #[cfg(target_arch = "x86_64")]
    if let Some(s) = &m.split {
        // SAFETY: SSE2 is part of every x86_64 CPU
        let [pa, pb] = unsafe { split_sse2(s, [a, b]) };
        return (pa, pb);
    }
    mat6_vec6_pair(&m.dense.0, a, b)
}

/// `s * v` for each `v` in `vs`: row pair `p` is `(c[p][0] (v_0, v_1) + c[p][1] (v_2, v_3)) +
/// c[p][2] (v_4, v_5)`, lane 0 row `2p`'s sum over columns `0, 2, 4` and lane 1 row `2p + 1`'s
/// over columns `1, 3, 5`, each left to right as nalgebra sums it.
///
/// # Safety
/// The CPU must support SSE2 (every x86_64 CPU does).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "sse2")]
#[inline]
unsafe fn split_sse2<const N: usize>(s: &SplitMatrix6, vs: [&Vector6; N]) -> [Vector6; N] {
    use std::arch::x86_64::{__m128d, _mm_add_pd, _mm_load_pd, _mm_mul_pd, _mm_storeu_pd};
    let x: [[__m128d; 3]; N] = vs.map(|v| {
        let v = v.as_slice();
        // SAFETY: `v` holds six f64; unaligned loads of its pairs
        std::array::from_fn(|k| unsafe { load_pair::<false>(&v[2 * k..2 * k + 2]) })
    });
    let mut out = [[0.0; 6]; N];
    for (p, row) in s.c.iter().enumerate() {
        // SAFETY: the struct is 16-byte aligned and each pair is 16 bytes, so every pair is aligned
        let c: [__m128d; 3] = std::array::from_fn(|k| unsafe { _mm_load_pd(row[k].as_ptr()) });
        for (o, x) in out.iter_mut().zip(&x) {
            let acc = _mm_add_pd(_mm_add_pd(_mm_mul_pd(c[0], x[0]), _mm_mul_pd(c[1], x[1])), _mm_mul_pd(c[2], x[2]));
            // SAFETY: `o[2p..2p + 2]` holds two f64; unaligned store
            unsafe { _mm_storeu_pd(o[2 * p..2 * p + 2].as_mut_ptr(), acc) };
        }
    }
    out.map(Vector6::from)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values that decide bits: signed zeros, tiny, huge (products that overflow), infinities,
    /// NaN, and ordinary numbers whose sums round.
    const SPECIAL: [f64; 12] =
        [0.0, -0.0, 1.0, -1.0, 0.1, -0.3, 1e-310, -1e300, 3.0e300, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];

    fn same(a: &Vector6, b: &Vector6) -> bool {
        a.iter().zip(b.iter()).all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
    }

    #[test]
    fn is_bit_for_bit_nalgebras_product() {
        // a small counter-based generator: every entry an ordinary value or one of SPECIAL
        let mut rng = crate::base::test_lcg::Lcg::new(0x9E37_79B9_7F4A_7C15_u64);
        let mut next = || rng.next_u64();
        let mut draw = |special_share: u64| {
            let r = next();
            if r % 100 < special_share {
                SPECIAL[(r >> 32) as usize % SPECIAL.len()]
            } else {
                ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi(((r >> 3) % 9) as i32 - 4)
            }
        };
        let mut checked = 0;
        for round in 0..20_000 {
            let share = [0, 5, 30, 80][round % 4];
            let m = Matrix6::from_fn(|_, _| draw(share));
            let v = Vector6::from_fn(|_, _| draw(share));
            let (a, b) = (mat6_vec6(&m, &v), m * v);
            assert!(same(&a, &b), "round {round}: m = {m}, v = {v}: {a} != {b}");
            // the aligned matrix's kernel (aligned loads folded into the products), and the trait
            let al = AlignedMatrix6(m);
            let c = mat6_vec6_aligned(&al, &v);
            assert!(same(&c, &b), "round {round}: aligned, m = {m}, v = {v}: {c} != {b}");
            assert!(same(&al.times(&v), &b) && same(&m.times(&v), &b), "round {round}: Mat6Times");
            // the paired product: each of its two is nalgebra's, whatever the other vector
            let w = Vector6::from_fn(|_, _| draw(share));
            let (pa, pb) = mat6_vec6_pair(&m, &v, &w);
            assert!(same(&pa, &b) && same(&pb, &(m * w)), "round {round}: pair, m = {m}, v = {v}, w = {w}");
            checked += 1;
        }
        assert_eq!(checked, 20_000);
    }

    #[test]
    fn an_aligned_matrix_is_aligned_wherever_it_is_held() {
        // in an array (odd elements), in a struct after a lone f64, boxed: 16-byte boundaries
        struct Held {
            _pad: f64,
            m: AlignedMatrix6,
        }
        let many = [AlignedMatrix6(Matrix6::identity()); 3];
        let held = Held { _pad: 1.0, m: AlignedMatrix6(Matrix6::identity()) };
        let boxed = Box::new(AlignedMatrix6(Matrix6::identity()));
        for m in [&many[1], &held.m, &*boxed] {
            assert_eq!(m.0.as_slice().as_ptr().align_offset(16), 0);
        }
        assert_eq!(std::mem::align_of::<AlignedMatrix6>(), 16);
    }

    #[test]
    fn rows_are_not_mixed_up() {
        // one non-zero entry at a time: the product must put m_ij v_j in row i only
        for i in 0..6 {
            for j in 0..6 {
                let mut m = Matrix6::zeros();
                m[(i, j)] = 2.0;
                let v = Vector6::from_fn(|k, _| (k + 1) as f64);
                let (p, q) = (mat6_vec6(&m, &v), mat6_vec6_aligned(&AlignedMatrix6(m), &v));
                for r in 0..6 {
                    let want = if r == i { 2.0 * (j + 1) as f64 } else { 0.0 };
                    assert_eq!((p[r], q[r]), (want, want), "entry ({i}, {j}), row {r}");
                }
            }
        }
    }

    #[test]
    fn sums_left_to_right() {
        // terms whose order matters: ((1e16 + 1) + 1) = 1e16 (each 1 is lost to the tie-to-even
        // rounding) whereas 1e16 + (1 + 1) = 1e16 + 2
        let mut m = Matrix6::zeros();
        m[(0, 0)] = 1e16;
        m[(0, 1)] = 1.0;
        m[(0, 2)] = 1.0;
        let v = Vector6::new(1.0, 1.0, 1.0, 0.0, 0.0, 0.0);
        assert_eq!(mat6_vec6(&m, &v)[0], 1e16);
        assert_eq!(mat6_vec6_aligned(&AlignedMatrix6(m), &v)[0], 1e16);
        assert_eq!((m * v)[0], 1e16);
    }

    /// A matrix with the split pattern (entries with `i + j` odd zero, of either sign) and
    /// entries drawn by `draw`.
    fn patterned(draw: &mut impl FnMut() -> f64, signed_zeros: bool) -> Matrix6 {
        Matrix6::from_fn(
            |i, j| {
                if (i + j) % 2 == 1 { if signed_zeros && draw() < 0.0 { -0.0 } else { 0.0 } } else { draw() }
            },
        )
    }

    #[test]
    fn split_products_are_nalgebras_except_the_sign_of_a_zero_row() {
        let mut rng = crate::base::test_lcg::Lcg::new(0x2545_F491_4F6C_DD1D_u64);
        let mut next = move || rng.next_u64();
        let mut draw = move || {
            let r = next();
            // zeros of both signs in a tenth of the draws (rows whose kept terms all vanish)
            match r % 20 {
                0 => 0.0,
                1 => -0.0,
                _ => ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi(((r >> 3) % 9) as i32 - 4),
            }
        };
        let (mut exact, mut zero_rows) = (0, 0);
        for round in 0..20_000 {
            let m = patterned(&mut draw, round % 2 == 0);
            let k = Matrix6Kernel::new(m);
            assert!(k.is_split(), "round {round}: {m}");
            let (a, b) = (Vector6::from_fn(|_, _| draw()), Vector6::from_fn(|_, _| draw()));
            let (pa, pb) = kernel_vec6_pair(&k, &a, &b);
            for (v, got) in [(a, kernel_vec6(&k, &a)), (a, pa), (b, pb)] {
                let want = m * v;
                for r in 0..6 {
                    if want[r] == 0.0 {
                        // the documented exception: a zero, its sign free
                        assert_eq!(got[r], 0.0, "round {round}, row {r}: {m} {v}");
                        zero_rows += 1;
                    } else {
                        assert_eq!(got[r].to_bits(), want[r].to_bits(), "round {round}, row {r}: {m} {v}");
                        exact += 1;
                    }
                }
            }
        }
        // both cases were exercised
        assert!(exact > 300_000 && zero_rows > 1_000, "{exact} exact rows, {zero_rows} zero rows");
    }

    #[test]
    fn a_split_zero_row_takes_the_sign_of_its_own_terms() {
        // row 0 keeps (-1) (+0) three times: -0; nalgebra adds the zero entries' +0 products: +0
        let mut m = Matrix6::identity();
        m[(0, 0)] = -1.0;
        m[(0, 2)] = -1.0;
        m[(0, 4)] = -1.0;
        let v = Vector6::zeros();
        let (split, dense) = (kernel_vec6(&Matrix6Kernel::new(m), &v), m * v);
        assert_eq!((split[0].to_bits(), dense[0].to_bits()), ((-0.0f64).to_bits(), 0.0f64.to_bits()));
        // a non-finite velocity: its own group's rows non-finite, as nalgebra's; the other group's
        // finite where nalgebra's `0 * inf` gives NaN
        let v = Vector6::new(f64::INFINITY, 1.0, 1.0, 1.0, 1.0, 1.0);
        let (split, dense) = (kernel_vec6(&Matrix6Kernel::new(m), &v), m * v);
        assert!(!split[0].is_finite() && !dense[0].is_finite());
        assert!(split[1].is_finite() && dense[1].is_nan());
    }

    #[test]
    fn a_matrix_off_the_pattern_is_multiplied_dense() {
        for (i, j) in [(0, 1), (5, 0), (2, 3)] {
            let mut m = Matrix6::identity() * 2.0;
            m[(i, j)] = 1e-300;
            let k = Matrix6Kernel::new(m);
            assert!(!k.is_split(), "entry ({i}, {j})");
            let v = Vector6::new(0.0, -0.0, 1.5, -2.0, 0.25, -0.0);
            assert_eq!(kernel_vec6(&k, &v).map(f64::to_bits), (m * v).map(f64::to_bits));
            let (p, q) = kernel_vec6_pair(&k, &v, &(v * 3.0));
            assert_eq!(
                (p.map(f64::to_bits), q.map(f64::to_bits)),
                ((m * v).map(f64::to_bits), (m * (v * 3.0)).map(f64::to_bits))
            );
        }
        assert!(Matrix6Kernel::new(Matrix6::zeros()).is_split(), "an all-zero matrix has the pattern");
    }
}
