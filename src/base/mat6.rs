//! `M v` for a 6x6 matrix and a 6-vector, bit for bit nalgebra's `M * v`, in SSE2 lanes on
//! x86_64 (the body model's inner loop takes about 30 of these products per step).
//!
//! nalgebra forms a static matrix-vector product column by column (`gemv`): row `i` is
//! `((((m_i0 v_0 + m_i1 v_1) + m_i2 v_2) + m_i3 v_3) + m_i4 v_4) + m_i5 v_5`, each product
//! rounded, each sum left to right (its `1 * m_ij` and `1 * y_i` factors are exact). The kernel
//! does the same operations in the same order on rows in pairs, so each lane is that row's
//! scalar sum; the portable path is nalgebra's product itself.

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
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            state
        };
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
}
