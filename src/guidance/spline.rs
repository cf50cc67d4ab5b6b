//! Piecewise degree-7 polynomials: storage and Horner evaluation of derivatives 0..6.
//!
//! Piece `i` covers `[t_i, t_{i+1}]` with `T_i = t_{i+1} - t_i` and is stored in the paper's
//! normalised form (eq. 1.9): `p_i(t) = sum_j alpha_ij s^j`, `s = (t - t_i) / T_i`. The k-th time
//! derivative is `p_i^(k)(t) = g_i^(k)(s) / T_i^k`.
//!
//! Piece lookup is right-continuous: at an interior knot `t_i` the piece that *starts* there is
//! used; at the last knot the last piece (at `s = 1`) is used.

use super::error::GuidanceError;

/// Number of coefficients of one piece (degree 7).
pub const NCOEF: usize = 8;
/// Highest derivative order the evaluators return (6: C6 continuity order).
pub const MAX_DERIV: usize = 6;

/// Names of derivatives 0..=6, for messages.
pub const DERIV_NAMES: [&str; MAX_DERIV + 1] = ["value", "velocity", "acceleration", "jerk", "snap", "crackle", "pop"];

/// A 1-D piecewise degree-7 polynomial in normalised local time (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewisePoly {
    times: Vec<f64>,
    coeffs: Vec<[f64; NCOEF]>,
}

/// Returns the factorial `k!` for `k <= 7`.
#[inline]
const fn fact(k: usize) -> f64 {
    match k {
        0 | 1 => 1.0,
        2 => 2.0,
        3 => 6.0,
        4 => 24.0,
        5 => 120.0,
        6 => 720.0,
        _ => 5040.0,
    }
}

impl PiecewisePoly {
    /// Builds a piecewise polynomial from knot times (s, strictly increasing, at least 2) and one
    /// coefficient block per piece (`times.len() - 1` blocks, normalised local time).
    pub fn new(times: Vec<f64>, coeffs: Vec<[f64; NCOEF]>) -> Result<Self, GuidanceError> {
        check_times(&times)?;
        if coeffs.len() + 1 != times.len() {
            return Err(GuidanceError::LengthMismatch { times: times.len(), values: coeffs.len() + 1 });
        }
        for (i, c) in coeffs.iter().enumerate() {
            for &v in c {
                if !v.is_finite() {
                    return Err(GuidanceError::NonFinite { what: "coeffs".into(), index: i, value: v });
                }
            }
        }
        Ok(Self { times, coeffs })
    }

    /// Internal constructor for already validated data.
    pub(crate) fn from_parts(times: Vec<f64>, coeffs: Vec<[f64; NCOEF]>) -> Self {
        debug_assert_eq!(times.len(), coeffs.len() + 1);
        Self { times, coeffs }
    }

    /// Mutable access to the buffers for in-place solvers (keeps the invariant up to the
    /// caller: `coeffs.len() + 1 == times.len()`, times validated).
    pub(crate) fn buffers_mut(&mut self) -> (&mut Vec<f64>, &mut Vec<[f64; NCOEF]>) {
        (&mut self.times, &mut self.coeffs)
    }

    /// Knot times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Coefficients `alpha_i0..alpha_i7` of every piece (normalised local time, units of the
    /// interpolated quantity).
    pub fn coeffs(&self) -> &[[f64; NCOEF]] {
        &self.coeffs
    }

    /// Number of pieces (`times().len() - 1`).
    pub fn pieces(&self) -> usize {
        self.coeffs.len()
    }

    /// First knot time, s.
    pub fn start(&self) -> f64 {
        self.times[0]
    }

    /// Last knot time, s.
    pub fn end(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// Index of the piece containing `t` (right-continuous, clamped to the valid range), by
    /// binary search. O(log N).
    pub fn locate(&self, t: f64) -> usize {
        let m = self.coeffs.len();
        // number of knots <= t, minus one, clamped to [0, m-1]
        let k = self.times.partition_point(|&x| x <= t);
        k.saturating_sub(1).min(m - 1)
    }

    /// Derivatives 0..=6 at time `t` (s) on piece `i`: position, velocity, acceleration, jerk,
    /// snap, crackle, pop in units/s^k. Does not check that `t` lies in the piece (it
    /// extrapolates). No allocation.
    #[inline]
    pub fn eval_piece(&self, i: usize, t: f64) -> [f64; MAX_DERIV + 1] {
        let t0 = self.times[i];
        let h = self.times[i + 1] - t0;
        let s = (t - t0) / h;
        taylor(&self.coeffs[i], s, 1.0 / h)
    }

    /// Position, velocity and acceleration only (3 Horner passes instead of 7): what a
    /// controller samples every step.
    #[inline]
    pub fn eval_piece_pva(&self, i: usize, t: f64) -> [f64; 3] {
        self.eval_piece_n::<3>(i, t)
    }

    /// Derivatives `0..N` (`N <= 8`) at time `t` (s) on piece `i`, bit for bit the first `N` of
    /// [`Self::eval_piece`] at `N` Horner passes instead of 7 (see there).
    #[inline]
    pub fn eval_piece_n<const N: usize>(&self, i: usize, t: f64) -> [f64; N] {
        let t0 = self.times[i];
        let h = self.times[i + 1] - t0;
        let s = (t - t0) / h;
        taylor_n::<N>(&self.coeffs[i], s, 1.0 / h)
    }

    /// Derivative of order `k` (0..=6, larger orders give 0) at time `t` (s) on piece `i`,
    /// by Horner's scheme on the differentiated coefficients. No allocation.
    #[inline]
    pub fn eval_piece_deriv(&self, i: usize, t: f64, k: usize) -> f64 {
        if k >= NCOEF {
            return 0.0;
        }
        let t0 = self.times[i];
        let h = self.times[i + 1] - t0;
        let s = (t - t0) / h;
        let c = &self.coeffs[i];
        let mut acc = 0.0;
        for j in (k..NCOEF).rev() {
            acc = acc * s + c[j] * (fact(j) / fact(j - k));
        }
        acc / h.powi(k as i32)
    }

    /// Derivatives 0..=6 at `t` (s), locating the piece by binary search (right-continuous).
    /// Times outside the range extrapolate the first/last piece; use [`Self::eval_checked`] to
    /// reject them.
    pub fn eval(&self, t: f64) -> [f64; MAX_DERIV + 1] {
        self.eval_piece(self.locate(t), t)
    }

    /// Like [`Self::eval`] but returns [`GuidanceError::QueryOutOfRange`] (index 0) or
    /// [`GuidanceError::NonFinite`] for a time outside `[start, end]` or not finite.
    pub fn eval_checked(&self, t: f64) -> Result<[f64; MAX_DERIV + 1], GuidanceError> {
        check_query(0, t, self.start(), self.end())?;
        Ok(self.eval(t))
    }

    /// The piece containing `t` (right-continuous, clamped), searched from piece `from`: walks
    /// forward a few pieces (sequential sampling costs O(1)), binary search for jumps.
    #[inline]
    pub fn seek_from(&self, from: usize, t: f64) -> usize {
        let m = self.coeffs.len();
        let mut i = from.min(m - 1);
        if t < self.times[i] {
            return self.locate(t);
        }
        let mut steps = 0;
        while i + 1 < m && t >= self.times[i + 1] {
            i += 1;
            steps += 1;
            if steps > 8 {
                return self.locate(t);
            }
        }
        i
    }

    /// A sequential cursor over this polynomial (see [`Cursor`]).
    pub fn cursor(&self) -> Cursor<'_> {
        Cursor { poly: self, idx: 0 }
    }

    /// The [`GuidanceError::TooLarge`] (no axis) for a derivative of order `order` (0..=6) that
    /// evaluates to `value`, not finite, at `t` (s) on piece `i`.
    pub(crate) fn sample_too_large(&self, i: usize, order: usize, t: f64, value: f64) -> GuidanceError {
        GuidanceError::TooLarge {
            axis: None,
            quantity: DERIV_NAMES[order.min(MAX_DERIV)].into(),
            piece: i,
            start: self.times[i],
            end: self.times[i + 1],
            time: Some(t),
            value,
        }
    }
}

/// Checks solved coefficients (one block per piece between consecutive `times`, s):
/// [`GuidanceError::TooLarge`] (no axis) naming the piece and the power of `s` of the first
/// coefficient that is infinite or NaN, which happens when finite waypoint values are too large
/// (e.g. a rest-to-rest step of `1e308`: its septic's coefficients reach 168 times the step).
pub fn check_coeffs(times: &[f64], coeffs: &[[f64; NCOEF]]) -> Result<(), GuidanceError> {
    if crate::base::math::all_finite_slice(coeffs.as_flattened()) {
        return Ok(());
    }
    for (i, c) in coeffs.iter().enumerate() {
        if let Some((j, &v)) = c.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(GuidanceError::TooLarge {
                axis: None,
                quantity: format!("s^{j} coefficient"),
                piece: i,
                start: times[i],
                end: times[i + 1],
                time: None,
                value: v,
            });
        }
    }
    Ok(())
}

/// Checks waypoint times: at least 2, all finite, strictly increasing.
pub fn check_times(times: &[f64]) -> Result<(), GuidanceError> {
    if times.len() < 2 {
        return Err(GuidanceError::TooFewWaypoints { count: times.len() });
    }
    for (i, &t) in times.iter().enumerate() {
        if !t.is_finite() {
            return Err(GuidanceError::NonFinite { what: "times".into(), index: i, value: t });
        }
        if i > 0 && t <= times[i - 1] {
            return Err(GuidanceError::TimesNotIncreasing {
                index: i,
                value: t,
                prev_index: i - 1,
                prev: times[i - 1],
            });
        }
    }
    // Intervals far below the span make the degree-7 pieces overflow (T^-7): refuse them.
    let span = times[times.len() - 1] - times[0];
    for i in 1..times.len() {
        let h = times[i] - times[i - 1];
        if h < MIN_RELATIVE_INTERVAL * span {
            return Err(GuidanceError::InvalidParameter {
                name: format!("times[{i}]"),
                value: times[i],
                reason: format!(
                    "the interval {h:e} s from times[{}] is shorter than {MIN_RELATIVE_INTERVAL:e} of the whole span ({span} s)",
                    i - 1
                ),
            });
        }
    }
    Ok(())
}

/// Shortest interval between waypoints accepted, as a fraction of the trajectory's span.
pub const MIN_RELATIVE_INTERVAL: f64 = 1e-9;

/// Checks one query time (s) against `[start, end]` (s): [`GuidanceError::NonFinite`] or
/// [`GuidanceError::QueryOutOfRange`] naming `index`.
pub fn check_query(index: usize, t: f64, start: f64, end: f64) -> Result<(), GuidanceError> {
    if !t.is_finite() {
        return Err(GuidanceError::NonFinite { what: "query_times".into(), index, value: t });
    }
    if t < start || t > end {
        return Err(GuidanceError::QueryOutOfRange { index, time: t, start, end });
    }
    Ok(())
}

/// Taylor expansion of one piece at `s`: returns `g^(k)(s) * inv_h^k` for k = 0..=6, computed
/// by repeated synthetic division (Horner), no allocation.
#[inline]
fn taylor(c: &[f64; NCOEF], s: f64, inv_h: f64) -> [f64; MAX_DERIV + 1] {
    taylor_n::<{ MAX_DERIV + 1 }>(c, s, inv_h)
}

/// Derivatives `0..N` by `N` passes of synthetic division (Horner's scheme for the Taylor
/// coefficients); `N <= NCOEF`.
#[inline]
fn taylor_n<const N: usize>(c: &[f64; NCOEF], s: f64, inv_h: f64) -> [f64; N] {
    let mut b = *c;
    // After pass k, b[k] = g^(k)(s) / k!.
    for k in 0..N {
        for j in (k + 1..NCOEF).rev() {
            b[j - 1] += s * b[j];
        }
    }
    let mut out = [0.0; N];
    let mut scale = 1.0;
    for (k, o) in out.iter_mut().enumerate() {
        *o = b[k] * fact(k) * scale;
        scale *= inv_h;
    }
    out
}

/// Two polynomials of as many pieces, piece by piece in the two lanes of SSE2 vectors, for
/// [`Self::eval_pva`]: per piece the start `t_i`, the length `h = t_{i+1} - t_i` and `1.0 / h`,
/// each computed once exactly as [`PiecewisePoly::eval_piece_n`] computes it per call, and the
/// coefficients of both lanes side by side.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PvaPair {
    pieces: Vec<PairPiece>,
}

/// One piece of a [`PvaPair`], `[lane]`.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy, PartialEq)]
struct PairPiece {
    t0: [f64; 2],
    h: [f64; 2],
    inv_h: [f64; 2],
    c: [[f64; 2]; NCOEF],
}

#[cfg(target_arch = "x86_64")]
impl PvaPair {
    /// `a` in lane 0, `b` in lane 1; `None` unless they have the same number of pieces.
    pub(crate) fn new(a: &PiecewisePoly, b: &PiecewisePoly) -> Option<Self> {
        if a.pieces() != b.pieces() {
            return None;
        }
        let lane = |p: &PiecewisePoly, i: usize| {
            let t0 = p.times[i];
            let h = p.times[i + 1] - t0;
            (t0, h, 1.0 / h)
        };
        let pieces = (0..a.pieces())
            .map(|i| {
                let ((ta, ha, ia), (tb, hb, ib)) = (lane(a, i), lane(b, i));
                PairPiece {
                    t0: [ta, tb],
                    h: [ha, hb],
                    inv_h: [ia, ib],
                    c: std::array::from_fn(|j| [a.coeffs[i][j], b.coeffs[i][j]]),
                }
            })
            .collect();
        Some(Self { pieces })
    }

    /// [`PiecewisePoly::eval_piece_n`]`::<3>(i, t)` (position, velocity, acceleration) of both
    /// polynomials: the same division for `s`, the same passes of synthetic division and the
    /// same scaling as [`taylor_n`], so each lane is bit for bit the one-polynomial result.
    /// Panics for a piece `i` out of range (as `eval_piece_n` does).
    #[inline]
    pub(crate) fn eval_pva(&self, i: usize, t: f64) -> [[f64; 3]; 2] {
        /// # Safety
        /// The CPU must support SSE2 (every x86_64 CPU does).
        #[target_feature(enable = "sse2")]
        #[inline]
        unsafe fn sse2(p: &PairPiece, t: f64) -> [[f64; 3]; 2] {
            use std::arch::x86_64::{
                _mm_add_pd, _mm_div_pd, _mm_loadu_pd, _mm_mul_pd, _mm_set1_pd, _mm_storeu_pd, _mm_sub_pd,
            };
            // SAFETY (all loads): each array holds two f64; unaligned
            let ld = |a: &[f64; 2]| unsafe { _mm_loadu_pd(a.as_ptr()) };
            let s = _mm_div_pd(_mm_sub_pd(_mm_set1_pd(t), ld(&p.t0)), ld(&p.h));
            let inv_h = ld(&p.inv_h);
            let mut c: [_; NCOEF] = std::array::from_fn(|j| ld(&p.c[j]));
            for k in 0..3 {
                for j in (k + 1..NCOEF).rev() {
                    c[j - 1] = _mm_add_pd(c[j - 1], _mm_mul_pd(s, c[j]));
                }
            }
            // b[k] * k! * inv_h^k with the scale taken as `taylor_n` takes it: 1, 1 * inv_h (=
            // inv_h), inv_h * inv_h; the factors 1 (0!, 1!, the first scale) are exact, left out
            let out = [
                c[0],
                _mm_mul_pd(c[1], inv_h),
                _mm_mul_pd(_mm_mul_pd(c[2], _mm_set1_pd(fact(2))), _mm_mul_pd(inv_h, inv_h)),
            ];
            let mut lanes = [[0.0; 2]; 3];
            for (l, v) in lanes.iter_mut().zip(out) {
                // SAFETY: `l` holds two f64; unaligned store
                unsafe { _mm_storeu_pd(l.as_mut_ptr(), v) };
            }
            [[lanes[0][0], lanes[1][0], lanes[2][0]], [lanes[0][1], lanes[1][1], lanes[2][1]]]
        }
        // SAFETY: SSE2 is part of every x86_64 CPU (the baseline of the target)
        unsafe { sse2(&self.pieces[i], t) }
    }
}

/// A cursor for sequential sampling: remembers the last piece so that increasing (or slowly
/// varying) query times cost O(1) each instead of a search from the start. Falls back to binary
/// search for jumps.
#[derive(Debug, Clone)]
pub struct Cursor<'a> {
    poly: &'a PiecewisePoly,
    idx: usize,
}

impl Cursor<'_> {
    /// Moves to the piece containing `t` (right-continuous, clamped) and returns its index.
    #[inline]
    pub fn seek(&mut self, t: f64) -> usize {
        self.idx = self.poly.seek_from(self.idx, t);
        self.idx
    }

    /// Derivatives 0..=6 at `t` (s); see [`PiecewisePoly::eval`].
    #[inline]
    pub fn eval(&mut self, t: f64) -> [f64; MAX_DERIV + 1] {
        let i = self.seek(t);
        self.poly.eval_piece(i, t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pva_matches_full_evaluation() {
        let c = [0.3, -1.0, 2.0, 0.5, -0.25, 1.5, -0.7, 0.2];
        let p = PiecewisePoly::from_parts(vec![1.0, 3.0], vec![c]);
        for t in [1.0, 1.7, 2.9] {
            let all = p.eval(t);
            let pva = p.eval_piece_pva(0, t);
            for k in 0..3 {
                assert!((all[k] - pva[k]).abs() <= 1e-13 * all[k].abs().max(1.0));
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn paired_pva_is_bit_for_bit_the_one_axis_evaluation() {
        let a = PiecewisePoly::from_parts(
            vec![0.0, 2.5, 4.0],
            vec![[0.3, -1.0, 2.0, 0.5, -0.25, 1.5, -0.7, 0.2], [-3.0, 0.0, -0.0, 1e-3, 7.0, -2.0, 0.0, 1e5]],
        );
        let b = PiecewisePoly::from_parts(
            vec![0.0, 2.0, 4.5],
            vec![[1.0, 2.0, -3.0, 4.0, -5.0, 6.0, -7.0, 8.0], [0.0; NCOEF]],
        );
        for k in 0..=500 {
            let t = -0.5 + k as f64 * 0.011;
            for i in 0..2 {
                let [p, q] = PvaPair::new(&a, &b).unwrap().eval_pva(i, t);
                let (pa, pb) = (a.eval_piece_n::<3>(i, t), b.eval_piece_n::<3>(i, t));
                assert_eq!(p.map(f64::to_bits), pa.map(f64::to_bits), "t {t}, piece {i}");
                assert_eq!(q.map(f64::to_bits), pb.map(f64::to_bits), "t {t}, piece {i}");
            }
        }
    }

    #[test]
    fn fewer_orders_are_bit_for_bit_the_first_of_all_seven() {
        let c = [0.3, -1.0, 2.0, 0.5, -0.25, 1.5, -0.7, 0.2];
        let p = PiecewisePoly::from_parts(vec![1.0, 3.0], vec![c]);
        for t in [1.0, 1.37, 2.9, 3.0] {
            let all = p.eval_piece(0, t);
            assert_eq!(p.eval_piece_n::<5>(0, t)[..], all[..5]);
            assert_eq!(p.eval_piece_pva(0, t)[..], all[..3]);
        }
    }

    #[test]
    fn taylor_matches_direct_horner() {
        let c = [0.3, -1.0, 2.0, 0.5, -0.25, 1.5, -0.7, 0.2];
        let p = PiecewisePoly::from_parts(vec![1.0, 3.0], vec![c]);
        let t = 2.3;
        let all = p.eval(t);
        for (k, &v) in all.iter().enumerate() {
            let d = p.eval_piece_deriv(0, t, k);
            assert!((v - d).abs() <= 1e-12 * d.abs().max(1.0), "k={k}: {v} vs {d}");
        }
    }

    #[test]
    fn cursor_matches_binary_search() {
        let times: Vec<f64> = (0..50).map(|i| i as f64 * 0.5 + (i as f64).sin() * 0.1).collect();
        let coeffs = vec![[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]; 49];
        let p = PiecewisePoly::from_parts(times, coeffs);
        let mut cur = p.cursor();
        for q in [0.0, 0.1, 3.0, 3.0, 20.0, 1.0, 24.0, 24.4, 0.0] {
            assert_eq!(cur.seek(q), p.locate(q), "t = {q}");
        }
    }
}
