//! Branch-free `sin`/`cos` and `exp` for the hot paths: the wave kinematics, and every pose's
//! Euler angles ([`crate::model::kinematics::angle_sin_cos`]: the plant, the controller, the
//! sensors and the navigation filter).
//!
//! `std`'s `sin`, `cos` and `exp` are calls into the platform libm (about 15-30 ns each and
//! opaque to the vectoriser). The wave field evaluates one `sin`/`cos` pair and one exponential
//! per point and component, so it needs versions that are straight-line floating-point and 64-bit
//! integer operations, which LLVM turns into SSE2 vector code when they are called inside a plain
//! loop over arrays. Nothing here uses `target_feature`, `mul_add` (a libm call without
//! hardware FMA) or `round` (a libm call on baseline x86-64), and only [`sin_cos_3`] (a pose's
//! three angles, two of them in one SSE2 vector) uses `unsafe`: a single pose is no loop for the
//! vectoriser.
//!
//! Two families:
//! - [`sin_cos`] (radians) and [`exp`] (base e): general-purpose, with Cody-Waite reduction
//!   (Cody & Waite 1980, "Software Manual for the Elementary Functions");
//! - [`sin_cos_quarter_turns`] (`sin(pi q/2)`, `cos(pi q/2)`) and [`exp2`] (base 2): what the hot
//!   path uses. The wave field stores its coefficients in quarter turns and in `1/ln 2` units, so
//!   the reduction is one exact subtraction instead of a multi-part Cody-Waite sequence.
//!
//! Method:
//! - `n`, the nearest integer, comes from the "magic number" trick: adding and subtracting
//!   `1.5 * 2^52` rounds a double below `2^51` in magnitude to an integer (ties to even) in the
//!   default rounding mode, and the low bits of the sum hold `n` in two's complement;
//! - radians: `x = n pi/2 + r` with `pi/2` in four parts (27 + 27 + 27 + 53 bits): the products
//!   `n * part` are exact for `|n| < 2^26`, the subtractions are then exact by Sterbenz's lemma and
//!   only the last one rounds, so `r` keeps its relative precision even next to a multiple of pi;
//!   base e: `x = n ln2 + r` with `ln 2` in two parts (42 + 53 bits);
//! - polynomials on the reduced range: `sin r = r + r^3 P(r^2)` (to `r^13`) and `cos r = 1 - r^2/2
//!   + r^4 Q(r^2)` (to `r^12`) on `|r| <= pi/4`; `e^r = 1 + r + r^2 R(r)` (to `r^10`) on
//!   `|r| <= ln2/2`; `sin(pi f/2) = f P(f^2)` (to `f^11`), `cos(pi f/2) = 1 + f^2 Q(f^2)` (to
//!   `f^12`) and `2^f = 1 + f R(f)` (to `f^10`, evaluated as even + odd halves so that `2^-f`
//!   comes at the cost of one subtraction) on `|f| <= 1/2`;
//! - the quadrant `n mod 4` swaps and negates sin and cos through bit masks (no branch), and
//!   `2^n` is assembled in the exponent bits.
//!
//! The coefficients are Chebyshev near-minimax fits computed for this file with
//! `mpmath.chebyfit` (50 digits): of `(sin(sqrt z)/sqrt z - 1)/z`, `(cos(sqrt z) - 1 + z/2)/z^2`
//! on `z in [0, (pi/4)^2]`, `(e^r - 1 - r)/r^2` on `[-ln2/2, ln2/2]`, `sin(pi sqrt(z)/2)/sqrt z`,
//! `(cos(pi sqrt(z)/2) - 1)/z` on `[0, 1/4]` and `(2^f - 1)/f` on `[-1/2, 1/2]`. Truncation
//! errors measured in 60-digit arithmetic: `2.0e-17`, `1.1e-15`, `1.2e-15`, `4.7e-15`, `2.6e-16`,
//! `5.7e-16` relative.
//!
//! Accuracy against `std`, tested in this module (maximum relative error observed, test bound
//! `1e-14`): `sin_cos` 1.3e-15 for `|x| <= 1e6` and still 1.3e-15 up to `|x| = 1e8`, also next
//! to multiples of `pi/4`; `exp` 1.4e-15 on `[-708, 709]`; `sin_cos_quarter_turns` 5.0e-15;
//! `exp2` 7.7e-16 on `[-1021, 1023]`; the `(2^-y, 2^y)` pair 9.3e-16 on `[0, 1010]`.

/// `1.5 * 2^52`: adding and subtracting it rounds a double of magnitude below `2^51` to an integer.
const MAGIC: f64 = 6_755_399_441_055_744.0;
/// `2 / pi`.
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// `pi/2` rounded to 27 significant bits (so `n * PIO2_1` is exact for `|n| < 2^26`).
const PIO2_1: f64 = 1.570_796_325_802_803;
/// The next 27 bits of `pi/2`.
const PIO2_2: f64 = 9.920_935_739_593_517e-10;
/// The next 27 bits of `pi/2`.
const PIO2_3: f64 = 5.721_188_709_663_575e-18;
/// The remainder `pi/2 - PIO2_1 - PIO2_2 - PIO2_3`, rounded (the four parts are within `2.1e-43`
/// of pi/2).
const PIO2_4: f64 = 1.644_625_693_632_425_8e-26;
/// `1 / ln 2`.
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// `ln 2` rounded to 42 significant bits (so `n * LN2_HI` is exact for `|n| < 2^11`).
const LN2_HI: f64 = 0.693_147_180_559_890_3;
/// `ln 2 - LN2_HI`, rounded.
const LN2_LO: f64 = 5.497_923_018_708_371e-14;

/// `P(z)` for `sin r = r + r^3 P(r^2)`, highest degree first.
const SIN_P: [f64; 6] = [
    1.591_812_929_486_660_8e-10,
    -2.505_113_184_500_362_4e-8,
    2.755_731_610_255_244e-6,
    -1.984_126_983_675_857_4e-4,
    8.333_333_333_330_948e-3,
    -0.166_666_666_666_666_66,
];
/// `Q(z)` for `cos r = 1 - r^2/2 + r^4 Q(r^2)`, highest degree first.
const COS_Q: [f64; 5] = [
    2.070_060_048_343_311_7e-9,
    -2.755_636_969_557_300_7e-7,
    2.480_158_521_099_051_5e-5,
    -1.388_888_888_727_734_2e-3,
    4.166_666_666_666_468e-2,
];
/// `R(r)` for `e^r = 1 + r + r^2 R(r)`, highest degree first.
const EXP_R: [f64; 9] = [
    2.761_379_555_451_986e-7,
    2.762_510_200_538_810_8e-6,
    2.480_153_640_906_408_7e-5,
    1.984_120_875_699_232e-4,
    1.388_888_890_587_134_7e-3,
    8.333_333_353_717_156e-3,
    4.166_666_666_665_136_4e-2,
    0.166_666_666_666_483_03,
    0.5,
];

/// `P(z)` for `sin(pi f / 2) = f P(f^2)`, `|f| <= 1/2`, highest degree first. The constant
/// term is the fitted value, `6.7e-15` off `pi/2` (the minimax trade-off), hence the allow.
#[allow(clippy::approx_constant)]
const SINQ_P: [f64; 6] = [
    -3.556_386_260_704_784e-6,
    1.604_292_650_449_561_6e-4,
    -4.681_752_591_458_209e-3,
    7.969_262_615_574_603e-2,
    -0.645_964_097_504_309,
    1.570_796_326_794_89,
];
/// `Q(z)` for `cos(pi f / 2) = 1 + f^2 Q(f^2)`, `|f| <= 1/2`, highest degree first.
const COSQ_Q: [f64; 6] = [
    4.663_205_388_690_343_7e-7,
    -2.520_070_376_196_541_4e-5,
    9.192_601_014_426_249e-4,
    -2.086_348_075_319_688e-2,
    0.253_669_507_900_830_4,
    -1.233_700_550_136_169,
];
/// `R(f)` for `2^f = 1 + f R(f)`, `|f| <= 1/2`, highest degree first.
const EXP2_R: [f64; 10] = [
    7.070_977_866_508_138e-9,
    1.020_590_541_376_559_5e-7,
    1.321_545_163_322_143_4e-6,
    1.525_267_292_485_073_7e-5,
    1.540_353_042_477_652_9e-4,
    1.333_355_820_079_459_2e-3,
    9.618_129_107_618_665e-3,
    5.550_410_866_465_167e-2,
    0.240_226_506_959_100_75,
    0.693_147_180_559_946_2,
];

/// The even part `(2^f + 2^-f)/2 = 1 + z E(z)` and odd part `(2^f - 2^-f)/2 = f O(z)`,
/// `z = f^2`, of the same fit (a near-minimax polynomial on a symmetric interval has exactly these
/// even and odd halves), highest degree first.
const EXP2_EVEN: [f64; 5] = [
    7.070_977_866_508_138e-9,
    1.321_545_163_322_143_4e-6,
    1.540_353_042_477_652_9e-4,
    9.618_129_107_618_665e-3,
    0.240_226_506_959_100_75,
];
/// See [`EXP2_EVEN`].
const EXP2_ODD: [f64; 5] = [
    1.020_590_541_376_559_5e-7,
    1.525_267_292_485_073_7e-5,
    1.333_355_820_079_459_2e-3,
    5.550_410_866_465_167e-2,
    0.693_147_180_559_946_2,
];

/// Horner evaluation of a polynomial with coefficients highest degree first.
#[inline(always)]
fn horner<const N: usize>(c: &[f64; N], x: f64) -> f64 {
    let mut s = c[0];
    for &a in &c[1..] {
        s = s * x + a;
    }
    s
}

/// `(sin x, cos x)` for `x` in radians, branch-free.
///
/// Accurate to a relative error below `1e-14` (against `std`, tested) for `|x| <= 1e8`; beyond
/// `|x| ~ 1e8` (`|n| >= 2^26`) the four-part reduction is no longer exact and
/// the error grows in proportion to `|x|`, and beyond `2^51` the result is meaningless. A NaN or
/// infinite argument gives NaN.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let t = x * TWO_OVER_PI + MAGIC;
    let n = t - MAGIC;
    let q = t.to_bits();
    let r = (((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3) - n * PIO2_4;
    let z = r * r;
    let s = r + r * z * horner(&SIN_P, z);
    let c = (1.0 - 0.5 * z) + z * z * horner(&COS_Q, z);
    quadrant(q, s, c)
}

/// `e^x` for `x` in `[-708.3, 709.7]`, with no range check (the callers clamp first).
#[inline(always)]
pub(crate) fn exp_in_range(x: f64) -> f64 {
    let t = x * INV_LN2 + MAGIC;
    let n = t - MAGIC;
    let r = (x - n * LN2_HI) - n * LN2_LO;
    let p = 1.0 + r + r * r * horner(&EXP_R, r);
    let ni = (t.to_bits() as i64).wrapping_sub(MAGIC.to_bits() as i64);
    let scale = f64::from_bits((ni.wrapping_add(1023) as u64) << 52);
    p * scale
}

/// `e^x`, branch-free.
///
/// Relative error below `1e-14` against `std` (tested) for `x` in `[-708, 709]`. Outside: `x >
/// 709` gives `+inf` (true values above `8.2e307`, near the largest double), `x < -708` gives `0`
/// (true values below `3.3e-308`, at the bottom of the normal range: an absolute error below
/// `3.3e-308`). NaN gives NaN.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let y = exp_in_range(x.clamp(-708.0, 709.0));
    if x < -708.0 {
        0.0
    } else if x > 709.0 {
        f64::INFINITY
    } else {
        y
    }
}

/// `(sin(pi q / 2), cos(pi q / 2))`: sine and cosine of an angle `q` given in quarter turns,
/// branch-free.
///
/// With the unit folded into the caller's coefficients, the reduction is exact: `n` is `q`
/// rounded to an integer and `f = q - n`, `|f| <= 1/2`, has no rounding error for any `|q| <
/// 2^51`; the polynomials (`f P(f^2)` to `f^11`, `1 + f^2 Q(f^2)` to `f^12`, truncation errors
/// `4.7e-15` and `2.6e-16` relative) do the rest. Relative error below `1e-14` (tested against
/// `std` on the reduced angle `pi f / 2`). A NaN or infinite argument gives NaN.
#[inline(always)]
pub fn sin_cos_quarter_turns(q: f64) -> (f64, f64) {
    let t = q + MAGIC;
    let n = t - MAGIC;
    let f = q - n;
    let z = f * f;
    let s = f * horner(&SINQ_P, z);
    let c = 1.0 + z * horner(&COSQ_Q, z);
    quadrant(t.to_bits(), s, c)
}

/// `[sin_cos(a[0]), sin_cos(a[1]), sin_cos(a[2])]` bit for bit, the first two in the two lanes
/// of one SSE2 vector on x86_64 (the same operations in the same order, lane by lane: IEEE
/// arithmetic gives each lane the scalar's result) and the third beside them: a pose's three
/// Euler angles at about two thirds of the cost of three calls. The one `unsafe` of this file:
/// SSE2 intrinsics, part of the x86_64 baseline.
#[inline(always)]
pub fn sin_cos_3(a: [f64; 3]) -> [(f64, f64); 3] {
    #[cfg(target_arch = "x86_64")]
    {
        let (p, q) = sin_cos_pair(a[0], a[1]);
        [p, q, sin_cos(a[2])]
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        a.map(sin_cos)
    }
}

/// [`sin_cos`] of `a` and of `b` in the two lanes of an SSE2 vector (see [`sin_cos_3`]).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn sin_cos_pair(a: f64, b: f64) -> ((f64, f64), (f64, f64)) {
    use std::arch::x86_64::*;
    // SAFETY: SSE2 is part of every x86_64 CPU (the target's baseline); no memory is touched
    unsafe {
        let (add, sub, mul) = (|x, y| _mm_add_pd(x, y), |x, y| _mm_sub_pd(x, y), |x, y| _mm_mul_pd(x, y));
        let k = |c: f64| _mm_set1_pd(c);
        let horner = |c: &[f64], z: __m128d| c[1..].iter().fold(k(c[0]), |acc, &ci| add(mul(acc, z), k(ci)));
        let x = _mm_set_pd(b, a);
        let t = add(mul(x, k(TWO_OVER_PI)), k(MAGIC));
        let n = sub(t, k(MAGIC));
        let r = sub(sub(sub(sub(x, mul(n, k(PIO2_1))), mul(n, k(PIO2_2))), mul(n, k(PIO2_3))), mul(n, k(PIO2_4)));
        let z = mul(r, r);
        let s = add(r, mul(mul(r, z), horner(&SIN_P, z)));
        let c = add(sub(k(1.0), mul(k(0.5), z)), mul(mul(z, z), horner(&COS_Q, z)));
        // `quadrant`, lane by lane
        let q = _mm_castpd_si128(t);
        let odd = _mm_and_si128(q, _mm_set1_epi64x(1));
        let (sb, cb) = (_mm_castpd_si128(s), _mm_castpd_si128(c));
        let d = _mm_and_si128(_mm_xor_si128(sb, cb), _mm_sub_epi64(_mm_setzero_si128(), odd));
        let sign_s = _mm_slli_epi64::<62>(_mm_and_si128(q, _mm_set1_epi64x(2)));
        let sign_c = _mm_xor_si128(sign_s, _mm_slli_epi64::<63>(odd));
        let s = _mm_castsi128_pd(_mm_xor_si128(_mm_xor_si128(sb, d), sign_s));
        let c = _mm_castsi128_pd(_mm_xor_si128(_mm_xor_si128(cb, d), sign_c));
        let lo = |v: __m128d| _mm_cvtsd_f64(v);
        let hi = |v: __m128d| _mm_cvtsd_f64(_mm_unpackhi_pd(v, v));
        ((lo(s), lo(c)), (hi(s), hi(c)))
    }
}

/// Applies the quadrant `n mod 4` (the low bits of `n + 1.5 * 2^52`) to `(sin r, cos r)`:
/// 0 (s, c), 1 (c, -s), 2 (-s, -c), 3 (-c, s), by bit masks.
#[inline(always)]
fn quadrant(q: u64, s: f64, c: f64) -> (f64, f64) {
    let odd = q & 1;
    let (sb, cb) = (s.to_bits(), c.to_bits());
    // xor swap under a mask of all ones when n is odd
    let d = (sb ^ cb) & 0u64.wrapping_sub(odd);
    // sin is negated in quadrants 2 and 3, cos in 1 and 2: bit 1 of n, and of n + 1
    let sign_s = (q & 2) << 62;
    let sign_c = sign_s ^ (odd << 63);
    (f64::from_bits(sb ^ d ^ sign_s), f64::from_bits(cb ^ d ^ sign_c))
}

/// `2^y` for `y` in `[-1021, 1023]`, with no range check (the callers clamp first).
#[inline(always)]
pub(crate) fn exp2_in_range(y: f64) -> f64 {
    let t = y + MAGIC;
    let n = t - MAGIC;
    let f = y - n;
    let p = 1.0 + f * horner(&EXP2_R, f);
    let ni = (t.to_bits() as i64).wrapping_sub(MAGIC.to_bits() as i64);
    p * f64::from_bits((ni.wrapping_add(1023) as u64) << 52)
}

/// `(2^-y, 2^y)` for `y` in `[0, 1010]` (no range check; the callers clamp): one reduction
/// `y = n + f` and one polynomial evaluation split into even and odd parts, `2^(+-f) = even +-
/// odd`, then `2^(-+n)` in the exponent bits. Used for `e^(-k d)` and `e^(+k d)` together, which
/// replaces a division. Same accuracy as [`exp2`] (tested).
#[inline(always)]
pub(crate) fn exp2_pair(y: f64) -> (f64, f64) {
    let t = y + MAGIC;
    let n = t - MAGIC;
    let f = y - n;
    let z = f * f;
    let even = 1.0 + z * horner(&EXP2_EVEN, z);
    let odd = f * horner(&EXP2_ODD, z);
    // the bits of t are MAGIC's plus n: shift (n + 1023) and (1023 - n) into the exponent field
    let tb = t.to_bits();
    let up = f64::from_bits(tb.wrapping_add(1023u64.wrapping_sub(MAGIC.to_bits())) << 52);
    let down = f64::from_bits(1023u64.wrapping_add(MAGIC.to_bits()).wrapping_sub(tb) << 52);
    ((even - odd) * down, (even + odd) * up)
}

/// `2^y`, branch-free: `y` split exactly into an integer `n` and `|f| <= 1/2`, `2^f` by a
/// polynomial (degree 10, truncation error `5.7e-16` relative), `2^n` in the exponent bits.
///
/// Relative error below `1e-14` against `std`'s `exp2` (tested) for `y` in `[-1021, 1023]`;
/// `y < -1021` gives `0` (true values below `4.5e-308`), `y > 1023` gives `+inf` (true values
/// above `9e307`). NaN gives NaN.
#[inline(always)]
pub fn exp2(y: f64) -> f64 {
    let v = exp2_in_range(y.clamp(-1021.0, 1023.0));
    if y < -1021.0 {
        0.0
    } else if y > 1023.0 {
        f64::INFINITY
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::random::SplitMix64;

    fn rel(a: f64, b: f64) -> f64 {
        if a == b { 0.0 } else { (a - b).abs() / b.abs() }
    }

    /// Max relative error of sin and cos over `n` uniform draws in `[-xmax, xmax]`.
    fn sin_cos_err(xmax: f64, n: usize, seed: u64) -> (f64, f64) {
        let mut g = SplitMix64::new(seed);
        let (mut es, mut ec) = (0.0f64, 0.0f64);
        for _ in 0..n {
            let x = g.range(-xmax, xmax);
            let (s, c) = sin_cos(x);
            es = es.max(rel(s, x.sin()));
            ec = ec.max(rel(c, x.cos()));
        }
        (es, ec)
    }

    #[test]
    fn sin_cos_matches_std_to_1e_14_relative_up_to_1e8() {
        for (xmax, seed) in [(1.0, 1), (std::f64::consts::FRAC_PI_4, 2), (10.0, 3), (1e3, 4), (1e6, 5)] {
            let (es, ec) = sin_cos_err(xmax, 200_000, seed);
            println!("sin_cos |x| <= {xmax:e}: max relative error sin {es:.2e}, cos {ec:.2e}");
            assert!(es < 1e-14 && ec < 1e-14, "|x| <= {xmax}: sin {es:e}, cos {ec:e}");
        }
        let (es, ec) = sin_cos_err(1e8, 100_000, 6);
        println!("sin_cos |x| <= 1e8: max relative error sin {es:.2e}, cos {ec:.2e}");
        assert!(es < 1e-14 && ec < 1e-14, "|x| <= 1e8: sin {es:e}, cos {ec:e}");
    }

    #[test]
    fn three_at_once_are_bit_for_bit_one_at_a_time() {
        let mut g = SplitMix64::new(11);
        let mut special =
            vec![0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e-310, -5e-324, 1e8, -3e15, 2e51];
        for m in -40i32..40 {
            let x = m as f64 * std::f64::consts::FRAC_PI_4;
            special.extend([x, f64::from_bits(x.to_bits() + 1), f64::from_bits(x.to_bits().wrapping_sub(1))]);
        }
        let mut values: Vec<f64> = special.clone();
        values.extend((0..30_000).map(|k| {
            let u = g.range(-1.0, 1.0);
            // angles of a pose, and of everything up to 1e8
            if k % 3 == 0 { 1e8 * u } else { 4.0 * u }
        }));
        let bits = |p: (f64, f64)| (p.0.to_bits(), p.1.to_bits());
        for w in values.windows(3) {
            let three = sin_cos_3([w[0], w[1], w[2]]);
            for (i, (got, x)) in three.into_iter().zip(w).enumerate() {
                let one = sin_cos(*x);
                // NaN payloads aside (both are NaN or neither)
                if one.0.is_nan() || one.1.is_nan() {
                    assert!(got.0.is_nan() == one.0.is_nan() && got.1.is_nan() == one.1.is_nan(), "lane {i}, x {x}");
                } else {
                    assert_eq!(bits(got), bits(one), "lane {i}, x {x}");
                }
            }
        }
    }

    #[test]
    fn sin_cos_at_quadrant_boundaries_and_near_zeros() {
        // the rounding to n flips exactly at odd multiples of pi/4; near multiples of pi the
        // result is small and the relative error is that of the reduced argument
        for m in -4000i32..4000 {
            for dx in [-1e-9, -1e-15, 0.0, 1e-15, 1e-9] {
                let x = m as f64 * std::f64::consts::FRAC_PI_4 + dx;
                let (s, c) = sin_cos(x);
                assert!(rel(s, x.sin()) < 1e-14, "sin({x}) {s} vs {}", x.sin());
                assert!(rel(c, x.cos()) < 1e-14, "cos({x}) {c} vs {}", x.cos());
            }
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn quarter_turn_sin_cos_matches_std_on_the_exact_reduction() {
        // q - round(q) is exact, so std's sin/cos of pi/2 times it (|angle| <= pi/4, no
        // reduction error of std's own) plus the quadrant is an independent reference
        let mut g = SplitMix64::new(9);
        let mut e = 0.0f64;
        for i in 0..600_000 {
            let qmax = [0.5, 2.0, 1e3, 1e6, 6e5, 1e9][i % 6];
            let q = g.range(-qmax, qmax);
            let n = q.round();
            let a = std::f64::consts::FRAC_PI_2 * (q - n);
            let (s0, c0) = (a.sin(), a.cos());
            let (s1, c1) = match (n as i64).rem_euclid(4) {
                0 => (s0, c0),
                1 => (c0, -s0),
                2 => (-s0, -c0),
                _ => (-c0, s0),
            };
            let (s, c) = sin_cos_quarter_turns(q);
            e = e.max(rel(s, s1)).max(rel(c, c1));
        }
        println!("sin_cos_quarter_turns: max relative error {e:.2e}");
        assert!(e < 1e-14, "max relative error {e:e}");
        // exact quadrant values and the radian function on the same angles
        assert_eq!(sin_cos_quarter_turns(0.0), (0.0, 1.0));
        assert_eq!(sin_cos_quarter_turns(1.0), (1.0, 0.0));
        assert_eq!(sin_cos_quarter_turns(-2.0), (-0.0, -1.0));
        for q in [0.3, -7.7, 123.456] {
            let (a, b) = sin_cos_quarter_turns(q);
            let x = q * std::f64::consts::FRAC_PI_2;
            assert!((a - x.sin()).abs() < 1e-14 && (b - x.cos()).abs() < 1e-14);
        }
        assert!(sin_cos_quarter_turns(f64::NAN).0.is_nan());
    }

    #[test]
    fn exp2_matches_std_to_1e_14_relative() {
        let mut g = SplitMix64::new(10);
        let mut e = 0.0f64;
        for i in 0..400_000 {
            let y = if i % 2 == 0 { g.range(-1021.0, 1023.0) } else { g.range(-2.0, 2.0) };
            e = e.max(rel(exp2(y), y.exp2()));
        }
        for m in -2042i32..=2046 {
            let y = 0.5 * m as f64;
            if (-1021.0..=1023.0).contains(&y) {
                e = e.max(rel(exp2(y), y.exp2()));
            }
        }
        println!("exp2 on [-1021, 1023]: max relative error {e:.2e}");
        assert!(e < 1e-14, "exp2 max relative error {e:e}");
        let mut e = 0.0f64;
        for i in 0..200_000 {
            let y = if i % 2 == 0 { g.range(0.0, 1010.0) } else { g.range(0.0, 3.0) };
            let (dn, up) = exp2_pair(y);
            e = e.max(rel(dn, (-y).exp2())).max(rel(up, y.exp2()));
        }
        println!("exp2_pair on [0, 1010]: max relative error {e:.2e}");
        assert!(e < 1e-14, "exp2_pair max relative error {e:e}");
        assert_eq!(exp2_pair(0.0), (1.0, 1.0));
        assert_eq!(exp2_pair(3.0), (0.125, 8.0));
        assert_eq!(exp2(0.0), 1.0);
        assert_eq!(exp2(-10.0), 1.0 / 1024.0);
        assert_eq!(exp2(-1100.0), 0.0);
        assert_eq!(exp2(1100.0), f64::INFINITY);
        assert!(exp2(f64::NAN).is_nan());
    }

    #[test]
    fn exp_matches_std_to_1e_14_relative() {
        let mut g = SplitMix64::new(7);
        let mut e = 0.0f64;
        for _ in 0..400_000 {
            let x = g.range(-708.0, 709.0);
            e = e.max(rel(exp(x), x.exp()));
        }
        for _ in 0..200_000 {
            let x = g.range(-1.0, 1.0);
            e = e.max(rel(exp(x), x.exp()));
        }
        // the reduction boundaries (multiples of ln2/2) and the ends
        for m in -2042i32..=2046 {
            let x = m as f64 * 0.5 * std::f64::consts::LN_2;
            if (-708.0..=709.0).contains(&x) {
                e = e.max(rel(exp(x), x.exp()));
            }
        }
        for x in [-708.0, -700.0, 0.0, -0.0, 1e-300, -1e-300, 709.0] {
            e = e.max(rel(exp(x), x.exp()));
        }
        println!("exp on [-708, 709]: max relative error {e:.2e}");
        assert!(e < 1e-14, "exp max relative error {e:e}");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-800.0), 0.0);
        assert_eq!(exp(710.0), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
    }
}
