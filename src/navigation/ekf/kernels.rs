//! The arithmetic kernels of the filter's inner loops, a 12-entry `axpy`, the rank-2 Joseph
//! update of a 12 x 12 covariance (whole, or only its upper triangle) and the column update of
//! an `L D L^T` factorisation, in a plain build ([`Scalar`]) and an AVX2 build
//! ([`Avx2`], x86-64 only) that performs the same operations in the same order per entry (no
//! fused multiply-add): bit for bit the same results (the update's and the propagation's tests
//! pin it).
//!
//! An [`Avx2`] value can only be made by [`Avx2::detect`] on a CPU that supports AVX2, so the
//! safe methods of [`Kernels`] can never run AVX2 instructions on a CPU without them. The
//! callers pass the kernel by value (a zero-sized type) into their own AVX2-compiled builds,
//! where the kernels inline.

/// The arithmetic kernels (see the module).
pub(crate) trait Kernels: Copy {
    /// `b += h col`.
    fn axpy(self, b: &mut [f64; 12], h: f64, col: &[f64; 12]);

    /// One scalar Joseph update of the whole `w` (column-major, `w[j][i] = P[i][j]`),
    /// `P - k b^T - z k^T` with `b = P h^T`, `k = b / s`, `z = b - s k`: the expansion of
    /// `(I - k h) P (I - k h)^T + r k k^T`, exact for any gain; entry `(i, j)` becomes
    /// `w_ji - (k_i b_j + z_i k_j)`. All twelve rows of every column: the entries below the
    /// diagonal differ from their mirror images by round-off only, and the caller copies the
    /// upper triangle onto them at the end.
    fn joseph(self, w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]);

    /// [`Self::joseph`] on the upper triangle only, for the last component of an update (whose
    /// lower triangle the caller overwrites with the mirror of the upper): column `j` in rows
    /// `0 .. 4 (j / 4 + 1)` (whole 4-row groups down to the diagonal's, 24 of the 36 groups),
    /// each entry by the same operations as [`Self::joseph`], so the upper triangle is bit for
    /// bit the same; the rows below are left as they were.
    fn joseph_upper(self, w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]);

    /// [`Self::joseph`] out of place: `w` becomes the update of `src` (the first component of
    /// an update, which so leaves the prior untouched without a copy of it).
    fn joseph_into(self, src: &[[f64; 12]; 12], w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]);

    /// [`Self::joseph_upper`] out of place: the upper groups of `w` become those of the
    /// update of `src`; the rows below are left as they were in `w`.
    fn joseph_upper_into(
        self,
        src: &[[f64; 12]; 12],
        w: &mut [[f64; 12]; 12],
        kg: &[f64; 12],
        z: &[f64; 12],
        b: &[f64; 12],
    );

    /// `col[i] -= src[i] l` for the rows `i` from `from` (0, 4 or 8) to 11: one column of a
    /// pivot's Schur-complement update in the `L D L^T` factorisation (whole 4-row groups).
    fn sub_scaled(self, col: &mut [f64; 12], l: f64, src: &[f64; 12], from: usize);
}

/// The plain build.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scalar;

impl Kernels for Scalar {
    #[inline(always)]
    fn axpy(self, b: &mut [f64; 12], h: f64, col: &[f64; 12]) {
        for (bi, ci) in b.iter_mut().zip(col) {
            *bi += h * ci;
        }
    }

    #[inline(always)]
    fn joseph(self, w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
        for (wj, (bj, kj)) in w.iter_mut().zip(b.iter().zip(kg)) {
            for i in 0..12 {
                wj[i] -= kg[i] * bj + z[i] * kj;
            }
        }
    }

    #[inline(always)]
    fn joseph_upper(self, w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
        for (j, (wj, (bj, kj))) in w.iter_mut().zip(b.iter().zip(kg)).enumerate() {
            for i in 0..4 * (j / 4 + 1) {
                wj[i] -= kg[i] * bj + z[i] * kj;
            }
        }
    }

    #[inline(always)]
    fn joseph_into(self, src: &[[f64; 12]; 12], w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
        for ((wj, sj), (bj, kj)) in w.iter_mut().zip(src).zip(b.iter().zip(kg)) {
            for i in 0..12 {
                wj[i] = sj[i] - (kg[i] * bj + z[i] * kj);
            }
        }
    }

    #[inline(always)]
    fn joseph_upper_into(
        self,
        src: &[[f64; 12]; 12],
        w: &mut [[f64; 12]; 12],
        kg: &[f64; 12],
        z: &[f64; 12],
        b: &[f64; 12],
    ) {
        for (j, ((wj, sj), (bj, kj))) in w.iter_mut().zip(src).zip(b.iter().zip(kg)).enumerate() {
            for i in 0..4 * (j / 4 + 1) {
                wj[i] = sj[i] - (kg[i] * bj + z[i] * kj);
            }
        }
    }

    #[inline(always)]
    fn sub_scaled(self, col: &mut [f64; 12], l: f64, src: &[f64; 12], from: usize) {
        debug_assert!(from % 4 == 0 && from <= 8, "sub_scaled from row {from}: must be 0, 4 or 8");
        for i in from..12 {
            col[i] -= src[i] * l;
        }
    }
}

/// The AVX2 build: proof that the CPU supports AVX2.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2 {
    _detected: (),
}

#[cfg(target_arch = "x86_64")]
impl Avx2 {
    /// `Some` on a CPU with AVX2 (detected at run time, cached by the standard library).
    #[inline]
    pub(crate) fn detect() -> Option<Self> {
        std::arch::is_x86_feature_detected!("avx2").then_some(Self { _detected: () })
    }
}

#[cfg(target_arch = "x86_64")]
impl Kernels for Avx2 {
    #[inline(always)]
    fn axpy(self, b: &mut [f64; 12], h: f64, col: &[f64; 12]) {
        // SAFETY: an Avx2 value exists only on a CPU with AVX2 (Avx2::detect)
        unsafe { axpy_avx2(b, h, col) }
    }

    #[inline(always)]
    fn joseph(self, w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
        let p = w.as_mut_ptr();
        // SAFETY: as in axpy; source and destination are the one valid array (each entry is
        // read before it is written, by the same vector)
        unsafe { joseph_avx2(p, p, kg, z, b) }
    }

    #[inline(always)]
    fn joseph_upper(self, w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
        let p = w.as_mut_ptr();
        // SAFETY: as in joseph
        unsafe { joseph_upper_avx2(p, p, kg, z, b) }
    }

    #[inline(always)]
    fn joseph_into(self, src: &[[f64; 12]; 12], w: &mut [[f64; 12]; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
        // SAFETY: as in axpy; two valid arrays (distinct: one is borrowed mutably)
        unsafe { joseph_avx2(src.as_ptr(), w.as_mut_ptr(), kg, z, b) }
    }

    #[inline(always)]
    fn joseph_upper_into(
        self,
        src: &[[f64; 12]; 12],
        w: &mut [[f64; 12]; 12],
        kg: &[f64; 12],
        z: &[f64; 12],
        b: &[f64; 12],
    ) {
        // SAFETY: as in joseph_into
        unsafe { joseph_upper_avx2(src.as_ptr(), w.as_mut_ptr(), kg, z, b) }
    }

    #[inline(always)]
    fn sub_scaled(self, col: &mut [f64; 12], l: f64, src: &[f64; 12], from: usize) {
        // whole 4-row groups only: another start would skip rows the scalar build updates
        debug_assert!(from % 4 == 0 && from <= 8, "sub_scaled from row {from}: must be 0, 4 or 8");
        // SAFETY: as in axpy
        unsafe { sub_scaled_avx2(col, l, src, from) }
    }
}

/// [`Kernels::sub_scaled`] in 4-wide AVX vectors (multiply, then subtract).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn sub_scaled_avx2(col: &mut [f64; 12], l: f64, src: &[f64; 12], from: usize) {
    use std::arch::x86_64::{_mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd, _mm256_sub_pd};
    let lv = _mm256_set1_pd(l);
    for o in [0, 4, 8] {
        if o < from {
            continue;
        }
        // SAFETY: o + 4 <= 12 lies in both arrays; unaligned loads and stores
        unsafe {
            let v = _mm256_sub_pd(
                _mm256_loadu_pd(col.as_ptr().add(o)),
                _mm256_mul_pd(_mm256_loadu_pd(src.as_ptr().add(o)), lv),
            );
            _mm256_storeu_pd(col.as_mut_ptr().add(o), v);
        }
    }
}

/// [`Kernels::axpy`] in three 4-wide AVX vectors (multiply, then add).
///
/// # Safety
/// The CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn axpy_avx2(b: &mut [f64; 12], h: f64, col: &[f64; 12]) {
    use std::arch::x86_64::{_mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd};
    let hv = _mm256_set1_pd(h);
    for o in [0, 4, 8] {
        // SAFETY: o + 4 <= 12 lies in both arrays; unaligned loads and stores
        unsafe {
            let v = _mm256_add_pd(
                _mm256_loadu_pd(b.as_ptr().add(o)),
                _mm256_mul_pd(hv, _mm256_loadu_pd(col.as_ptr().add(o))),
            );
            _mm256_storeu_pd(b.as_mut_ptr().add(o), v);
        }
    }
}

/// [`Kernels::joseph`] in 4-wide AVX vectors from the columns at `src` to those at `dst` (the
/// same array in place): per column three loads, four multiplies or adds each and three
/// stores, `k` and `z` held in registers.
///
/// # Safety
/// The CPU must support AVX2; `src` and `dst` must each point to 12 valid columns, `dst`
/// writable and not otherwise borrowed, and be either the same array or disjoint ones.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn joseph_avx2(src: *const [f64; 12], dst: *mut [f64; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd, _mm256_sub_pd,
    };
    // SAFETY: every offset o + 4 <= 12 lies in the 12-entry arrays; unaligned loads and stores
    unsafe {
        let kv =
            [_mm256_loadu_pd(kg.as_ptr()), _mm256_loadu_pd(kg.as_ptr().add(4)), _mm256_loadu_pd(kg.as_ptr().add(8))];
        let zv = [_mm256_loadu_pd(z.as_ptr()), _mm256_loadu_pd(z.as_ptr().add(4)), _mm256_loadu_pd(z.as_ptr().add(8))];
        for j in 0..12 {
            let (bj, kj) = (_mm256_set1_pd(b[j]), _mm256_set1_pd(kg[j]));
            let (s, p) = (src.add(j).cast::<f64>(), dst.add(j).cast::<f64>());
            for (c, o) in [0usize, 4, 8].into_iter().enumerate() {
                let t = _mm256_add_pd(_mm256_mul_pd(kv[c], bj), _mm256_mul_pd(zv[c], kj));
                _mm256_storeu_pd(p.add(o), _mm256_sub_pd(_mm256_loadu_pd(s.add(o)), t));
            }
        }
    }
}

/// [`Kernels::joseph_upper`] in 4-wide AVX vectors from `src` to `dst` (as in
/// [`joseph_avx2`]): the columns in three groups of four, with one, two and three vectors per
/// column (constant trip counts, unrolled).
///
/// # Safety
/// As [`joseph_avx2`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn joseph_upper_avx2(src: *const [f64; 12], dst: *mut [f64; 12], kg: &[f64; 12], z: &[f64; 12], b: &[f64; 12]) {
    use std::arch::x86_64::_mm256_loadu_pd;
    // SAFETY: every offset o + 4 <= 12 lies in the 12-entry arrays; unaligned loads
    let (kv, zv) = unsafe {
        (
            [_mm256_loadu_pd(kg.as_ptr()), _mm256_loadu_pd(kg.as_ptr().add(4)), _mm256_loadu_pd(kg.as_ptr().add(8))],
            [_mm256_loadu_pd(z.as_ptr()), _mm256_loadu_pd(z.as_ptr().add(4)), _mm256_loadu_pd(z.as_ptr().add(8))],
        )
    };
    // SAFETY: the CPU supports AVX2 and the pointers are valid (this function's contract)
    unsafe {
        joseph_group_avx2::<0>(src, dst, &kv, &zv, kg, b);
        joseph_group_avx2::<1>(src, dst, &kv, &zv, kg, b);
        joseph_group_avx2::<2>(src, dst, &kv, &zv, kg, b);
    }
}

/// Columns `4 G .. 4 G + 4` of [`joseph_upper_avx2`], rows `0 .. 4 (G + 1)`.
///
/// # Safety
/// As [`joseph_avx2`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn joseph_group_avx2<const G: usize>(
    src: *const [f64; 12],
    dst: *mut [f64; 12],
    kv: &[std::arch::x86_64::__m256d; 3],
    zv: &[std::arch::x86_64::__m256d; 3],
    kg: &[f64; 12],
    b: &[f64; 12],
) {
    use std::arch::x86_64::{
        _mm256_add_pd, _mm256_loadu_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_storeu_pd, _mm256_sub_pd,
    };
    for j in 4 * G..4 * G + 4 {
        let (bj, kj) = (_mm256_set1_pd(b[j]), _mm256_set1_pd(kg[j]));
        // SAFETY: j < 12 columns lie in both arrays (this function's contract)
        let (s, p) = unsafe { (src.add(j).cast::<f64>(), dst.add(j).cast::<f64>()) };
        for c in 0..=G {
            let t = _mm256_add_pd(_mm256_mul_pd(kv[c], bj), _mm256_mul_pd(zv[c], kj));
            // SAFETY: 4 c + 4 <= 12 lies in the 12-entry column; unaligned load and store
            unsafe { _mm256_storeu_pd(p.add(4 * c), _mm256_sub_pd(_mm256_loadu_pd(s.add(4 * c)), t)) };
        }
    }
}

/// Whether two slices hold the same bits entry by entry (unlike `==`, it tells `-0.0` from
/// `+0.0` and compares NaNs): the AVX2-against-scalar tests' comparison.
#[cfg(test)]
pub(crate) fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::random::SplitMix64;

    fn random(rng: &mut SplitMix64) -> ([[f64; 12]; 12], [f64; 12], [f64; 12], [f64; 12]) {
        let mut u = || 2.0 * rng.uniform() - 1.0;
        let w = std::array::from_fn(|_| std::array::from_fn(|_| u()));
        let (kg, z, b) = (std::array::from_fn(|_| u()), std::array::from_fn(|_| u()), std::array::from_fn(|_| u()));
        (w, kg, z, b)
    }

    #[test]
    fn the_upper_joseph_is_the_whole_one_on_and_above_the_diagonal() {
        let mut rng = SplitMix64::new(3);
        for _ in 0..20 {
            let (w, kg, z, b) = random(&mut rng);
            let (mut whole, mut upper) = (w, w);
            Scalar.joseph(&mut whole, &kg, &z, &b);
            Scalar.joseph_upper(&mut upper, &kg, &z, &b);
            for j in 0..12 {
                for i in 0..12 {
                    let expected = if i < 4 * (j / 4 + 1) { whole[j][i] } else { w[j][i] };
                    assert_eq!(upper[j][i].to_bits(), expected.to_bits(), "({i}, {j})");
                }
            }
            // out of place: the same entries from src, the rows below the upper groups kept
            let (mut whole_into, mut upper_into) = ([[7.0; 12]; 12], [[7.0; 12]; 12]);
            Scalar.joseph_into(&w, &mut whole_into, &kg, &z, &b);
            Scalar.joseph_upper_into(&w, &mut upper_into, &kg, &z, &b);
            assert_eq!(whole_into, whole);
            for j in 0..12 {
                for i in 0..12 {
                    let expected = if i < 4 * (j / 4 + 1) { whole[j][i] } else { 7.0 };
                    assert_eq!(upper_into[j][i].to_bits(), expected.to_bits(), "into ({i}, {j})");
                }
            }
            #[cfg(target_arch = "x86_64")]
            if let Some(k) = Avx2::detect() {
                let (mut wa, mut ua) = (w, w);
                k.joseph(&mut wa, &kg, &z, &b);
                k.joseph_upper(&mut ua, &kg, &z, &b);
                assert!(same_bits(wa.as_flattened(), whole.as_flattened()), "AVX2 joseph");
                assert!(same_bits(ua.as_flattened(), upper.as_flattened()), "AVX2 joseph_upper");
                let (mut wi, mut ui) = ([[7.0; 12]; 12], [[7.0; 12]; 12]);
                k.joseph_into(&w, &mut wi, &kg, &z, &b);
                k.joseph_upper_into(&w, &mut ui, &kg, &z, &b);
                assert!(same_bits(wi.as_flattened(), whole_into.as_flattened()), "AVX2 joseph_into");
                assert!(same_bits(ui.as_flattened(), upper_into.as_flattened()), "AVX2 joseph_upper_into");
            } else {
                eprintln!("the AVX2 kernels were not compared: this CPU has no AVX2");
            }
        }
    }
}
