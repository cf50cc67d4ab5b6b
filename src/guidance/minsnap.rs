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
//! Gaussian elimination (Thomas algorithm) with partial pivoting inside each 3x3 block, in
//! O(N) time and 12 N numbers of work memory.
//!
//! Scaling: the unknowns at knot `j` are `tau_j^k d^k y / dt^k` and its equations are multiplied
//! by `tau_j^7`, with `tau_j` the mean of the adjacent interval lengths, so entries are O(1) for
//! any time scale (the same effect as scaling the paper's continuity rows by `T_i^k`).
//!
//! ## Stops
//! A waypoint marked as a stop gets `v = a = j = 0`: the problem splits there into independent
//! rest-to-rest clamped systems, which are solved one after the other.

use super::error::GuidanceError;
use super::spline::{NCOEF, PiecewisePoly};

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
    Ok(())
}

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
        let hit = [k.checked_sub(1), Some(k)]
            .into_iter()
            .flatten()
            .find(|&j| j < times.len() && (times[j] - t).abs() <= tol);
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
    x: Vec<[f64; 9]>,
    z: Vec<[f64; 3]>,
}

/// Solves the 1-D clamped minimum-snap spline through `(times[i], values[i])` (s, any unit),
/// with a stop (`v = a = j = 0`) at each waypoint index in `stops` (indices out of order or at the
/// ends are fine). Returns the piecewise coefficients. O(N).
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
    let n = times.len();
    let mut cuts: Vec<usize> = stops.iter().copied().filter(|&s| s > 0 && s + 1 < n).collect();
    cuts.sort_unstable();
    cuts.dedup();
    let mut coeffs = vec![[0.0; NCOEF]; n - 1];
    let mut lo = 0;
    for &c in cuts.iter().chain(std::iter::once(&(n - 1))) {
        solve_clamped(&times[lo..=c], &values[lo..=c], &mut coeffs[lo..c], ws);
        lo = c;
    }
    Ok(PiecewisePoly::from_parts(times.to_vec(), coeffs))
}

/// Time scale of knot `j` (see the module doc).
#[inline]
fn tau(h: impl Fn(usize) -> f64, j: usize, n: usize) -> f64 {
    if j == 0 {
        h(0)
    } else if j + 1 == n {
        h(n - 2)
    } else {
        0.5 * (h(j - 1) + h(j))
    }
}

/// Solves one clamped system on validated input (`t.len() >= 2`), writing `t.len() - 1`
/// coefficient blocks.
fn solve_clamped(t: &[f64], y: &[f64], out: &mut [[f64; NCOEF]], ws: &mut Workspace) {
    let n = t.len();
    let h = |i: usize| t[i + 1] - t[i];
    let ni = n - 2; // interior knots = unknown blocks
    if ws.x.len() < ni {
        ws.x.resize(ni, [0.0; 9]);
        ws.z.resize(ni, [0.0; 3]);
    }
    // Forward sweep: assemble knot rows j = 1..=n-2 (block index b = j - 1) and eliminate.
    for b in 0..ni {
        let j = b + 1;
        let tj = tau(h, j, n);
        let tl = tau(h, j - 1, n);
        let tr = tau(h, j + 1, n);
        let (hl, hr) = (h(j - 1), h(j));
        // left interval (j-1, j): knot j is its right end, Hermite slots 4..8
        let wl = (tj / hl).powi(7);
        let rl_left = hl / tl; // ratio at knot j-1
        let rl_right = hl / tj; // ratio at knot j
        // right interval (j, j+1): knot j is its left end, slots 0..4
        let wr = (tj / hr).powi(7);
        let rr_left = hr / tj;
        let rr_right = hr / tr;
        let rho_l = [1.0, rl_left, rl_left * rl_left, rl_left * rl_left * rl_left];
        let rho_lr = [1.0, rl_right, rl_right * rl_right, rl_right * rl_right * rl_right];
        let rho_rl = [1.0, rr_left, rr_left * rr_left, rr_left * rr_left * rr_left];
        let rho_r = [1.0, rr_right, rr_right * rr_right, rr_right * rr_right * rr_right];
        let mut a = [[0.0; 3]; 3];
        let mut lo = [[0.0; 3]; 3];
        let mut up = [[0.0; 3]; 3];
        let mut r = [0.0; 3];
        for k in 1..4 {
            // left interval row a = 4 + k
            let ra = 4 + k;
            let fl = wl * rho_lr[k];
            r[k - 1] -= fl * (K[ra][0] * y[j - 1] + K[ra][4] * y[j]);
            // right interval row a = k
            let fr = wr * rho_rl[k];
            r[k - 1] -= fr * (K[k][0] * y[j] + K[k][4] * y[j + 1]);
            for m in 1..4 {
                lo[k - 1][m - 1] = fl * K[ra][m] * rho_l[m];
                a[k - 1][m - 1] = fl * K[ra][4 + m] * rho_lr[m] + fr * K[k][m] * rho_rl[m];
                up[k - 1][m - 1] = fr * K[k][4 + m] * rho_r[m];
            }
        }
        if b > 0 {
            let xp = &ws.x[b - 1];
            let zp = &ws.z[b - 1];
            for p in 0..3 {
                for q in 0..3 {
                    a[p][q] -= lo[p][0] * xp[q] + lo[p][1] * xp[3 + q] + lo[p][2] * xp[6 + q];
                }
                r[p] -= lo[p][0] * zp[0] + lo[p][1] * zp[1] + lo[p][2] * zp[2];
            }
        }
        if b + 1 == ni {
            up = [[0.0; 3]; 3];
        }
        let (xb, zb) = solve3(a, up, r);
        ws.x[b] = xb;
        ws.z[b] = zb;
    }
    // Back substitution: z[b] becomes the unknowns of block b.
    for b in (0..ni.saturating_sub(1)).rev() {
        let nx = ws.z[b + 1];
        let xb = ws.x[b];
        let zb = &mut ws.z[b];
        for p in 0..3 {
            zb[p] -= xb[3 * p] * nx[0] + xb[3 * p + 1] * nx[1] + xb[3 * p + 2] * nx[2];
        }
    }
    // Coefficients of every piece.
    for (i, c) in out.iter_mut().enumerate() {
        let hi = h(i);
        let dl = if i == 0 { [0.0; 3] } else { ws.z[i - 1] };
        let dr = if i + 1 == n - 1 { [0.0; 3] } else { ws.z[i] };
        let rl = hi / tau(h, i, n);
        let rr = hi / tau(h, i + 1, n);
        let u = [
            y[i],
            rl * dl[0],
            rl * rl * dl[1],
            rl * rl * rl * dl[2],
            y[i + 1],
            rr * dr[0],
            rr * rr * dr[1],
            rr * rr * rr * dr[2],
        ];
        c[0] = u[0];
        c[1] = u[1];
        c[2] = 0.5 * u[2];
        c[3] = u[3] / 6.0;
        for (row, cj) in P.iter().zip(c[4..].iter_mut()) {
            *cj = row.iter().zip(u.iter()).map(|(p, v)| p * v).sum();
        }
    }
}

/// Solves `a [X | z] = [up | r]` for a 3x3 `a` by Gaussian elimination with partial pivoting.
/// Returns `X` row-major and `z`.
#[inline]
fn solve3(a: [[f64; 3]; 3], up: [[f64; 3]; 3], r: [f64; 3]) -> ([f64; 9], [f64; 3]) {
    let mut m = [[0.0; 7]; 3];
    for p in 0..3 {
        m[p][..3].copy_from_slice(&a[p]);
        m[p][3..6].copy_from_slice(&up[p]);
        m[p][6] = r[p];
    }
    for c in 0..3 {
        let mut piv = c;
        for p in c + 1..3 {
            if m[p][c].abs() > m[piv][c].abs() {
                piv = p;
            }
        }
        m.swap(c, piv);
        let inv = 1.0 / m[c][c];
        for p in c + 1..3 {
            let f = m[p][c] * inv;
            if f != 0.0 {
                for q in c..7 {
                    m[p][q] -= f * m[c][q];
                }
            }
        }
    }
    let mut x = [0.0; 9];
    let mut z = [0.0; 3];
    for p in (0..3).rev() {
        let inv = 1.0 / m[p][p];
        for col in 0..4 {
            let mut s = m[p][3 + col];
            for q in p + 1..3 {
                let v = if col < 3 { x[3 * q + col] } else { z[q] };
                s -= m[p][q] * v;
            }
            let v = s * inv;
            if col < 3 {
                x[3 * p + col] = v;
            } else {
                z[p] = v;
            }
        }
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
