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
//! Gaussian elimination (block Thomas algorithm, no pivoting needed for SPD), each 3x3 pivot
//! block by Cramer's rule, in O(N) time and 12 N numbers of work memory.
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
    let mut coeffs = vec![[0.0; NCOEF]; times.len() - 1];
    solve_parts(times, values, stops, ws, &mut coeffs);
    Ok(PiecewisePoly::from_parts(times.to_vec(), coeffs))
}

/// [`solve`] into an existing polynomial, reusing its memory (for repeated planning: no
/// allocation once the buffers are large enough). On error `out` is left unchanged.
pub fn solve_into(
    times: &[f64],
    values: &[f64],
    stops: &[usize],
    ws: &mut Workspace,
    out: &mut PiecewisePoly,
) -> Result<(), GuidanceError> {
    check_times(times)?;
    check_values(times, values)?;
    let (t_buf, c_buf) = out.buffers_mut();
    t_buf.clear();
    t_buf.extend_from_slice(times);
    c_buf.resize(times.len() - 1, [0.0; NCOEF]);
    solve_parts(times, values, stops, ws, c_buf);
    Ok(())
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
    // The previous block's multipliers stay in registers (`xp`, `zp`); for b = 0 they are zero,
    // which is exactly the clamped start (x_0 = 0).
    let mut xp = [0.0; 9];
    let mut zp = [0.0; 3];
    // Rolling interval lengths, knot time scales and their reciprocals (2 divisions per knot).
    let mut hl = h(0);
    let mut inv_hl = 1.0 / hl;
    let mut inv_tl = 1.0 / tau(h, 0, n);
    let mut tj = tau(h, 1, n);
    let mut inv_tj = 1.0 / tj;
    for b in 0..ni {
        let j = b + 1;
        let hr = h(j);
        let inv_hr = 1.0 / hr;
        let tr = tau(h, j + 1, n);
        let inv_tr = 1.0 / tr;
        let asm = assemble(hl, inv_hl, inv_tl, tj, inv_tj, hr, inv_hr, inv_tr);
        (hl, inv_hl, inv_tl, tj, inv_tj) = (hr, inv_hr, inv_tj, tr, inv_tr);
        let lo = &asm.lo;
        let mut r = [0.0; 3];
        let mut a = asm.a;
        for p in 0..3 {
            r[p] = asm.rc[p][0] * y[j - 1] + asm.rc[p][1] * y[j] + asm.rc[p][2] * y[j + 1]
                - (lo[p][0] * zp[0] + lo[p][1] * zp[1] + lo[p][2] * zp[2]);
            for q in 0..3 {
                a[p][q] -= lo[p][0] * xp[q] + lo[p][1] * xp[3 + q] + lo[p][2] * xp[6 + q];
            }
        }
        let up = if b + 1 == ni { [[0.0; 3]; 3] } else { asm.up };
        let (xb, zb) = solve3(&a, &up, &r);
        ws.x[b] = xb;
        ws.z[b] = zb;
        xp = xb;
        zp = zb;
    }
    // Back substitution fused with the coefficients of every piece: piece i uses the unknowns
    // of knots i and i + 1 (zero at the clamped ends).
    let piece = |i: usize, inv_tau_l: f64, inv_tau_r: f64, dl: [f64; 3], dr: [f64; 3], c: &mut [f64; NCOEF]| {
        let hi = h(i);
        let rl = hi * inv_tau_l;
        let rr = hi * inv_tau_r;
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
        c[3] = u[3] * (1.0 / 6.0);
        for (row, cj) in P.iter().zip(c[4..].iter_mut()) {
            *cj = row.iter().zip(u.iter()).map(|(p, v)| p * v).sum();
        }
    };
    let mut next = [0.0; 3]; // unknowns at knot b + 2
    let mut inv_tau_next = 1.0 / tau(h, n - 1, n);
    for b in (0..ni).rev() {
        let inv_tau_cur = 1.0 / tau(h, b + 1, n);
        let xb = &ws.x[b];
        let zb = &ws.z[b];
        let mut cur = [0.0; 3];
        for p in 0..3 {
            cur[p] = zb[p] - (xb[3 * p] * next[0] + xb[3 * p + 1] * next[1] + xb[3 * p + 2] * next[2]);
        }
        // piece b + 1 spans knots b + 1 (unknowns `cur`) and b + 2 (`next`)
        piece(b + 1, inv_tau_cur, inv_tau_next, cur, next, &mut out[b + 1]);
        next = cur;
        inv_tau_next = inv_tau_cur;
    }
    piece(0, 1.0 / tau(h, 0, n), inv_tau_next, [0.0; 3], next, &mut out[0]);
}

/// The blocks of one knot row: `a` (diagonal), `lo` (coupling to the previous knot), `up`
/// (to the next knot) and `rc`, the right-hand side as a combination of `y[j-1], y[j], y[j+1]`.
#[derive(Debug, Default, Clone, Copy)]
struct Assembled {
    a: [[f64; 3]; 3],
    lo: [[f64; 3]; 3],
    up: [[f64; 3]; 3],
    rc: [[f64; 3]; 3],
}

/// Assembles the row blocks of knot `j` from the lengths of its intervals (`hl`, `hr`) and the
/// time scales of knots `j - 1, j, j + 1` (given as `1/tau_l`, `tau_j` and `1/tau_j`, `1/tau_r`).
#[allow(clippy::too_many_arguments)]
#[inline]
fn assemble(hl: f64, inv_hl: f64, inv_tl: f64, tj: f64, inv_tj: f64, hr: f64, inv_hr: f64, inv_tr: f64) -> Assembled {
    // left interval (j-1, j): knot j is its right end, Hermite slots 4..8
    let ql = tj * inv_hl;
    let wl = {
        let q2 = ql * ql;
        q2 * q2 * q2 * ql
    };
    let rl_left = hl * inv_tl; // ratio at knot j-1
    let rl_right = hl * inv_tj; // ratio at knot j
    // right interval (j, j+1): knot j is its left end, slots 0..4
    let qr = tj * inv_hr;
    let wr = {
        let q2 = qr * qr;
        q2 * q2 * q2 * qr
    };
    let rr_left = hr * inv_tj;
    let rr_right = hr * inv_tr;
    let rho_l = [1.0, rl_left, rl_left * rl_left, rl_left * rl_left * rl_left];
    let rho_lr = [1.0, rl_right, rl_right * rl_right, rl_right * rl_right * rl_right];
    let rho_rl = [1.0, rr_left, rr_left * rr_left, rr_left * rr_left * rr_left];
    let rho_r = [1.0, rr_right, rr_right * rr_right, rr_right * rr_right * rr_right];
    let mut o = Assembled::default();
    for k in 1..4 {
        // left interval row 4 + k, right interval row k
        let ra = 4 + k;
        let fl = wl * rho_lr[k];
        let fr = wr * rho_rl[k];
        o.rc[k - 1] = [-fl * K[ra][0], -fl * K[ra][4] - fr * K[k][0], -fr * K[k][4]];
        for m in 1..4 {
            o.lo[k - 1][m - 1] = fl * K[ra][m] * rho_l[m];
            o.a[k - 1][m - 1] = fl * K[ra][4 + m] * rho_lr[m] + fr * K[k][m] * rho_rl[m];
            o.up[k - 1][m - 1] = fr * K[k][4 + m] * rho_r[m];
        }
    }
    o
}

/// Solves `a [X | z] = [up | r]` for a 3x3 block `a` by Cramer's rule (cofactors over the
/// determinant: one division, short dependency chain). The blocks are Schur complements of a
/// row-scaled symmetric positive definite matrix, so they are well conditioned.
/// Returns `X` row-major and `z`.
#[inline]
fn solve3(a: &[[f64; 3]; 3], up: &[[f64; 3]; 3], r: &[f64; 3]) -> ([f64; 9], [f64; 3]) {
    let c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
    let c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
    let c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
    let c10 = a[0][2] * a[2][1] - a[0][1] * a[2][2];
    let c11 = a[0][0] * a[2][2] - a[0][2] * a[2][0];
    let c12 = a[0][1] * a[2][0] - a[0][0] * a[2][1];
    let c20 = a[0][1] * a[1][2] - a[0][2] * a[1][1];
    let c21 = a[0][2] * a[1][0] - a[0][0] * a[1][2];
    let c22 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let det = a[0][0] * c00 + a[0][1] * c01 + a[0][2] * c02;
    let id = 1.0 / det;
    // adj(a) = cofactor matrix transposed: row p of adj is (c0p, c1p, c2p)
    let adj = [[c00, c10, c20], [c01, c11, c21], [c02, c12, c22]];
    let mut x = [0.0; 9];
    let mut z = [0.0; 3];
    for p in 0..3 {
        let w = [adj[p][0] * id, adj[p][1] * id, adj[p][2] * id];
        for q in 0..3 {
            x[3 * p + q] = w[0] * up[0][q] + w[1] * up[1][q] + w[2] * up[2][q];
        }
        z[p] = w[0] * r[0] + w[1] * r[1] + w[2] * r[2];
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
