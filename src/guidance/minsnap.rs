//! The O(N) exact minimum-snap solver (clamped degree-7 interpolating spline).
//!
//! ## Formulation
//! Through waypoints `(t_i, y_i)`, `i = 0..N-1`, one septic per interval, C6 at interior
//! waypoints, velocity = acceleration = jerk = 0 at both ends. This is the paper's system
//! (eqs. 1.9-1.15) and, by the Holladay / de Boor theorem, the unique minimiser of
//! `integral (f'''')^2 dt` among interpolants with those end conditions.
//!
//! ## Method (exact, O(N), no dense solve, no inverse)
//! Each piece is written in Hermite form from the value and the first three derivatives at its
//! two ends. Values are the waypoints; the unknowns are `(v, a, j)` at the interior knots. The
//! spline is the minimiser of the snap energy over this space of C3 piecewise septics (which
//! contains it), so its knot derivatives solve the stationarity equations: a **block-tridiagonal
//! system with 3x3 blocks** (symmetric positive definite up to row scaling). It is solved by block
//! Gaussian elimination (block Thomas algorithm: no pivoting across blocks, which the positive
//! definiteness allows), each 3x3 pivot block by LU without pivoting, in O(N) time and 4 N
//! numbers of work memory besides the output (each knot's 12-number record of the forward sweep
//! keeps 8 of them in the output block the back substitution overwrites after reading it).
//!
//! Scaling: the unknowns at knot `j` are `T_j^k d^k y / dt^k` and its equations are multiplied
//! by `T_j^7`, with `T_j` the length of the interval that starts at knot `j`, so entries are
//! O(1) for any time scale (the same effect as scaling the paper's continuity rows by `T_i^k`).
//!
//! ## Stops
//! A waypoint marked as a stop gets `v = a = j = 0`: the problem splits there into independent
//! rest-to-rest clamped systems, which are solved one after the other.

use super::error::GuidanceError;
use super::spline::{self, NCOEF, PiecewisePoly};

// The knot checks live with the piecewise polynomial (which also validates its knots);
// re-exported here, where they have always been reachable.
pub use super::spline::{MIN_RELATIVE_INTERVAL, check_times};

/// Snap-energy Gram matrix of the Hermite basis on `[0, 1]`: for a septic `g` with
/// `u = [g(0), g'(0), g''(0), g'''(0), g(1), g'(1), g''(1), g'''(1)]`,
/// `integral_0^1 (g'''')^2 ds = u^T K u` (exact integers).
const K: [[f64; 8]; 8] = [
    [100800.0, 50400.0, 10080.0, 840.0, -100800.0, 50400.0, -10080.0, 840.0],
    [50400.0, 25920.0, 5400.0, 480.0, -50400.0, 24480.0, -4680.0, 360.0],
    [10080.0, 5400.0, 1200.0, 120.0, -10080.0, 4680.0, -840.0, 60.0],
    [840.0, 480.0, 120.0, 16.0, -840.0, 360.0, -60.0, 4.0],
    [-100800.0, -50400.0, -10080.0, -840.0, 100800.0, -50400.0, 10080.0, -840.0],
    [50400.0, 24480.0, 4680.0, 360.0, -50400.0, 25920.0, -5400.0, 480.0],
    [-10080.0, -4680.0, -840.0, -60.0, 10080.0, -5400.0, 1200.0, -120.0],
    [840.0, 360.0, 60.0, 4.0, -840.0, 480.0, -120.0, 16.0],
];

/// Hermite to power basis, upper half: `[c4, c5, c6, c7] = P u` (with `c0..c3 = u0, u1, u2/2,
/// u3/6`), for the Hermite data `u` of [`K`].
const P: [[f64; 8]; 4] = [
    [-35.0, -20.0, -5.0, -2.0 / 3.0, 35.0, -15.0, 5.0 / 2.0, -1.0 / 6.0],
    [84.0, 45.0, 10.0, 1.0, -84.0, 39.0, -7.0, 1.0 / 2.0],
    [-70.0, -36.0, -15.0 / 2.0, -2.0 / 3.0, 70.0, -34.0, 13.0 / 2.0, -1.0 / 2.0],
    [20.0, 10.0, 2.0, 1.0 / 6.0, -20.0, 10.0, -2.0, 1.0 / 6.0],
];

/// Checks that `values` (one number per waypoint) matches `times` and is finite.
pub fn check_values(times: &[f64], values: &[f64]) -> Result<(), GuidanceError> {
    if values.len() != times.len() {
        return Err(GuidanceError::LengthMismatch { times: times.len(), values: values.len() });
    }
    for (i, &v) in values.iter().enumerate() {
        if !v.is_finite() {
            return Err(GuidanceError::NonFinite { what: "values".into(), index: i, value: v });
        }
    }
    Ok(())
}

/// Converts stop times (s) into sorted, de-duplicated waypoint indices. A time matches a
/// waypoint when it equals it to within `1e-9 * max(1, |t|)` s; otherwise
/// [`GuidanceError::RestNotWaypoint`]. End points are accepted (they are at rest anyway).
pub fn rest_indices(times: &[f64], rest_at: &[f64]) -> Result<Vec<usize>, GuidanceError> {
    let mut out = Vec::with_capacity(rest_at.len());
    for (i, &t) in rest_at.iter().enumerate() {
        if !t.is_finite() {
            return Err(GuidanceError::NonFinite { what: "rest_at".into(), index: i, value: t });
        }
        let k = times.partition_point(|&x| x < t);
        let tol = 1e-9 * t.abs().max(1.0);
        let hit =
            [k.checked_sub(1), Some(k)].into_iter().flatten().find(|&j| j < times.len() && (times[j] - t).abs() <= tol);
        match hit {
            Some(j) => out.push(j),
            None => return Err(GuidanceError::RestNotWaypoint { index: i, time: t }),
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// Reusable work memory of the solver (so that repeated solves, e.g. one per axis, do not
/// allocate again).
#[derive(Debug, Default, Clone)]
pub struct Workspace {
    /// Per interior knot `b`: entries 8..12 of its forward-sweep record (the last multiplier of
    /// `X` and the reduced right-hand side `z`); entries 0..8 wait in the output block `b` until
    /// the back substitution overwrites it (two thirds less memory than a separate record).
    rest: Vec<[f64; 4]>,
    /// Coefficients of [`solve_into`] before they are checked (then swapped into its output).
    coeffs: Vec<[f64; NCOEF]>,
}

/// Solves the 1-D clamped minimum-snap spline through `(times[i], values[i])` (s, any unit),
/// with a stop (`v = a = j = 0`) at each waypoint index in `stops` (indices out of order or at the
/// ends are fine). Returns the piecewise coefficients. O(N).
///
/// Values too large for double precision (e.g. `1e308`) make coefficients overflow: that is
/// [`GuidanceError::TooLarge`] naming the piece, never a polynomial that evaluates to NaN.
pub fn solve(times: &[f64], values: &[f64], stops: &[usize]) -> Result<PiecewisePoly, GuidanceError> {
    let mut ws = Workspace::default();
    solve_with(times, values, stops, &mut ws)
}

/// [`solve`] with caller-provided work memory.
pub fn solve_with(
    times: &[f64],
    values: &[f64],
    stops: &[usize],
    ws: &mut Workspace,
) -> Result<PiecewisePoly, GuidanceError> {
    check_times(times)?;
    check_values(times, values)?;
    let mut coeffs = vec![[0.0; NCOEF]; times.len() - 1];
    solve_parts(times, values, stops, ws, &mut coeffs);
    spline::check_coeffs(times, &coeffs)?;
    Ok(PiecewisePoly::from_parts(times.to_vec(), coeffs))
}

/// [`solve`] into an existing polynomial, reusing its memory (for repeated planning: no
/// allocation once the buffers, `out`'s and the workspace's, are large enough). On error `out`
/// is left unchanged (the coefficients are solved in the workspace, checked, then swapped in).
pub fn solve_into(
    times: &[f64],
    values: &[f64],
    stops: &[usize],
    ws: &mut Workspace,
    out: &mut PiecewisePoly,
) -> Result<(), GuidanceError> {
    check_times(times)?;
    check_values(times, values)?;
    let mut scratch = std::mem::take(&mut ws.coeffs);
    scratch.resize(times.len() - 1, [0.0; NCOEF]);
    solve_parts(times, values, stops, ws, &mut scratch);
    let checked = spline::check_coeffs(times, &scratch);
    if checked.is_ok() {
        let (t_buf, c_buf) = out.buffers_mut();
        t_buf.clear();
        t_buf.extend_from_slice(times);
        std::mem::swap(c_buf, &mut scratch);
    }
    ws.coeffs = scratch;
    checked
}

/// Splits at the stops and solves every clamped part (validated input).
fn solve_parts(times: &[f64], values: &[f64], stops: &[usize], ws: &mut Workspace, coeffs: &mut [[f64; NCOEF]]) {
    let n = times.len();
    let mut lo = 0;
    let mut cuts: Vec<usize> = stops.iter().copied().filter(|&s| s > 0 && s + 1 < n).collect();
    cuts.sort_unstable();
    cuts.dedup();
    for &c in cuts.iter().chain(std::iter::once(&(n - 1))) {
        solve_clamped(&times[lo..=c], &values[lo..=c], &mut coeffs[lo..c], ws);
        lo = c;
    }
}

/// Solves one clamped system on validated input (`t.len() >= 2`), writing `t.len() - 1`
/// coefficient blocks.
///
/// Knot `j` uses the time scale `T_j = t_{j+1} - t_j` (the interval that starts there): its
/// unknowns are `x_jk = T_j^k y^(k)(t_j)` and its equations are multiplied by `T_j^7`. With
/// `g = T_{j-1} / T_j` the blocks are then `lo = g^(k-7) K_RL`, `a = g^(k+m-7) K_RR + K_LL`,
/// `up = K_LR g'^m` (`g' = T_j / T_{j+1}`): few operations and O(1) entries for any time scale.
fn solve_clamped(t: &[f64], y: &[f64], out: &mut [[f64; NCOEF]], ws: &mut Workspace) {
    let n = t.len();
    let h = |i: usize| t[i + 1] - t[i];
    let ni = n - 2; // interior knots = unknown blocks
    if ws.rest.len() < ni {
        ws.rest.resize(ni, [0.0; 4]);
    }
    // Forward sweep over knot rows j = 1..=n-2 (block b = j - 1). The previous block's
    // multipliers stay in registers (`xp`, `zp`); for b = 0 they are zero: the clamped start.
    let mut xp = [0.0; 9];
    let mut zp = [0.0; 3];
    let mut inv_hl = 1.0 / h(0);
    for (b, (head, rest)) in out[..ni].iter_mut().zip(&mut ws.rest[..ni]).enumerate() {
        let j = b + 1;
        let hr = h(j);
        let last = b + 1 == ni;
        let ig = hr * inv_hl; // 1 / g
        let inv_hr = 1.0 / hr;
        // g' = T_j / T_{j+1}; unused (up = 0) at the last interior knot
        let gn = if last { 1.0 } else { hr / h(j + 1) };
        let ig2 = ig * ig;
        let ig4 = ig2 * ig2;
        // ipow[e] = g^-e, e = 0..=7
        let ipow = [1.0, ig, ig2, ig2 * ig, ig4, ig4 * ig, ig4 * ig2, ig4 * ig2 * ig];
        let gp = [gn, gn * gn, gn * gn * gn];
        let mut a = [[0.0; 3]; 3];
        let mut r = [0.0; 3];
        for p in 0..3 {
            let k = p + 1;
            let fl = ipow[7 - k];
            let lo = [fl * K[4 + k][1], fl * K[4 + k][2], fl * K[4 + k][3]];
            r[p] = -fl * K[4 + k][0] * y[j - 1]
                - (fl * K[4 + k][4] + K[k][0]) * y[j]
                - K[k][4] * y[j + 1]
                - (lo[0] * zp[0] + lo[1] * zp[1] + lo[2] * zp[2]);
            for q in 0..3 {
                let m = q + 1;
                // a = g^(k+m-7) K_RR + K_LL, minus the Schur term lo * X_prev
                a[p][q] = ipow[7 - k - m] * K[4 + k][4 + m] + K[k][m]
                    - (lo[0] * xp[q] + lo[1] * xp[3 + q] + lo[2] * xp[6 + q]);
            }
        }
        let mut up = [[0.0; 3]; 3];
        if !last {
            for p in 0..3 {
                for q in 0..3 {
                    up[p][q] = K[p + 1][5 + q] * gp[q];
                }
            }
        }
        let (xb, zb) = solve3(&a, &up, &r);
        // the record [X row-major | z] of knot b: its first 8 entries in the output block b (free
        // until the back substitution writes piece b, after it has read them), the rest aside
        head.copy_from_slice(&xb[..8]);
        *rest = [xb[8], zb[0], zb[1], zb[2]];
        xp = xb;
        zp = zb;
        inv_hl = inv_hr;
    }
    // Back substitution fused with the coefficients of every piece. Piece i uses the unknowns of
    // knots i (scale T_i: ratio 1) and i + 1 (scale T_{i+1}: ratio T_i / T_{i+1}), zero at the
    // clamped ends.
    let piece = |i: usize, rr: f64, dl: [f64; 3], dr: [f64; 3], c: &mut [f64; NCOEF]| {
        let u = [y[i], dl[0], dl[1], dl[2], y[i + 1], rr * dr[0], rr * rr * dr[1], rr * rr * rr * dr[2]];
        c[0] = u[0];
        c[1] = u[1];
        c[2] = 0.5 * u[2];
        c[3] = u[3] * (1.0 / 6.0);
        for (row, cj) in P.iter().zip(c[4..].iter_mut()) {
            *cj = row.iter().zip(u.iter()).map(|(p, v)| p * v).sum();
        }
    };
    let mut next = [0.0; 3]; // unknowns at knot b + 2
    let mut h_next = h(n - 2); // T_{b+2} (any value at the end: its unknowns are zero)
    for b in (0..ni).rev() {
        // the record of knot b (block b + 1, written below, held knot b + 1's: already read)
        let (head, rest) = (out[b], ws.rest[b]);
        let xz = [
            head[0], head[1], head[2], head[3], head[4], head[5], head[6], head[7], rest[0], rest[1], rest[2], rest[3],
        ];
        let mut cur = [0.0; 3];
        for p in 0..3 {
            cur[p] = xz[9 + p] - (xz[3 * p] * next[0] + xz[3 * p + 1] * next[1] + xz[3 * p + 2] * next[2]);
        }
        let hb = h(b + 1);
        // piece b + 1 spans knots b + 1 (unknowns `cur`) and b + 2 (`next`)
        piece(b + 1, hb / h_next, cur, next, &mut out[b + 1]);
        next = cur;
        h_next = hb;
    }
    piece(0, h(0) / h_next, [0.0; 3], next, &mut out[0]);
}

/// Solves `a [X | z] = [up | r]` for a 3x3 block `a` by Gaussian elimination without pivoting,
/// which is backward stable here: `a` is a Schur complement of a diagonally scaled symmetric
/// positive definite matrix, and elimination without pivoting is insensitive to diagonal scaling.
/// (Cramer's rule was measured to lose up to 30x accuracy when neighbouring intervals differ by
/// 10x.) Returns `X` row-major and `z`.
#[inline]
fn solve3(a: &[[f64; 3]; 3], up: &[[f64; 3]; 3], r: &[f64; 3]) -> ([f64; 9], [f64; 3]) {
    // augmented rows [a | up | r]
    let mut m = [[0.0; 7]; 3];
    for p in 0..3 {
        m[p][..3].copy_from_slice(&a[p]);
        m[p][3..6].copy_from_slice(&up[p]);
        m[p][6] = r[p];
    }
    let mut inv = [0.0; 3];
    for c in 0..3 {
        inv[c] = 1.0 / m[c][c];
        let pivot_row = m[c];
        for row in m.iter_mut().skip(c + 1) {
            let f = row[c] * inv[c];
            for (v, &pv) in row[c + 1..].iter_mut().zip(&pivot_row[c + 1..]) {
                *v -= f * pv;
            }
        }
    }
    // back substitution on the 4 right-hand columns
    let mut sol = [[0.0; 4]; 3];
    for p in (0..3).rev() {
        for col in 0..4 {
            let mut s = m[p][3 + col];
            for q in p + 1..3 {
                s -= m[p][q] * sol[q][col];
            }
            sol[p][col] = s * inv[p];
        }
    }
    let mut x = [0.0; 9];
    let mut z = [0.0; 3];
    for p in 0..3 {
        x[3 * p..3 * p + 3].copy_from_slice(&sol[p][..3]);
        z[p] = sol[p][3];
    }
    (x, z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_to_rest_is_the_closed_form_septic() {
        let p = solve(&[0.0, 10.0], &[0.0, 2.0], &[]).unwrap();
        let c = p.coeffs()[0];
        let want = [0.0, 0.0, 0.0, 0.0, 70.0, -168.0, 140.0, -40.0];
        for (a, b) in c.iter().zip(want.iter()) {
            assert!((a - b).abs() < 1e-12, "{c:?}");
        }
    }

    #[test]
    fn overflowing_coefficients_are_an_error() {
        let e = solve(&[0.0, 1.0], &[0.0, 1e308], &[]).unwrap_err();
        assert!(matches!(e, GuidanceError::TooLarge { axis: None, piece: 0, time: None, .. }), "{e:?}");
        // a little smaller, the coefficients still fit
        assert!(solve(&[0.0, 1.0], &[0.0, 1e306], &[]).is_ok());
    }

    #[test]
    fn interpolates_and_is_c6() {
        let t: Vec<f64> = (0..20).map(|i| i as f64 + 0.3 * (i as f64 * 1.7).sin()).collect();
        let y: Vec<f64> = (0..20).map(|i| (i as f64 * 0.9).cos()).collect();
        let p = solve(&t, &y, &[]).unwrap();
        for i in 1..19 {
            let left = p.eval_piece(i - 1, t[i]);
            let right = p.eval_piece(i, t[i]);
            assert!((left[0] - y[i]).abs() < 1e-12);
            for k in 1..7 {
                let sc = left[k].abs().max(1.0);
                assert!((left[k] - right[k]).abs() < 1e-8 * sc, "knot {i} k {k}");
            }
        }
    }
}
