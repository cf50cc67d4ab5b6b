//! A small dense box-constrained convex QP, solved by a primal active-set method without heap
//! allocation after setup:
//!
//! `minimise 0.5 x^T H x - c^T x  subject to  lo <= x <= hi`, with `H` symmetric positive definite.
//!
//! Two stages, both solving the equality-constrained subproblem on the free variables with a
//! dense Cholesky factorisation in preallocated buffers:
//! 1. a few primal-dual active-set iterations (Hintermüller, Ito & Kunisch 2002): all free
//!    variables outside the box are fixed at the violated bound and all bounds with a wrong-sign
//!    multiplier released at once; it usually ends in 2-4 iterations with the exact KKT point;
//! 2. if stage 1 has not settled after [`PDAS_MAX_ITER`] iterations (it can cycle on
//!    non-M-matrix Hessians), a primal active-set method from the clipped point: a step that hits
//!    a bound adds that bound to the working set, a bound with a wrong-sign multiplier is released
//!    (Nocedal & Wright, *Numerical Optimization*, 2nd ed., algorithm 16.3); finite termination
//!    for strictly convex problems, with an iteration cap against degenerate cycling.
//!
//! The active set of the previous solve is the warm start.

// Dense index arithmetic over H, x and the bounds reads better with explicit indices.
#![allow(clippy::needless_range_loop)]

/// Iterations of the primal-dual active-set stage before the primal active-set fallback.
pub const PDAS_MAX_ITER: usize = 8;

/// Workspace and data of a box QP of fixed size `n`.
#[derive(Debug, Clone)]
pub struct BoxQp {
    n: usize,
    /// `H`, row-major `n x n`.
    h: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    x: Vec<f64>,
    /// 0: free; -1: at `lo`; +1: at `hi`; 2: fixed (`lo == hi`).
    state: Vec<i8>,
    free: Vec<usize>,
    chol: Vec<f64>,
    rhs: Vec<f64>,
    max_iter: usize,
    pdas_iter: usize,
}

impl BoxQp {
    /// Set up for `h` (row-major `n x n`, symmetric positive definite) and bounds `lo <= hi`.
    pub fn new(h: Vec<f64>, lo: Vec<f64>, hi: Vec<f64>) -> Self {
        let n = lo.len();
        debug_assert_eq!(h.len(), n * n);
        let mut qp = Self {
            n,
            h,
            lo,
            hi,
            x: vec![0.0; n],
            state: vec![0; n],
            free: Vec::with_capacity(n),
            chol: vec![0.0; n * n],
            rhs: vec![0.0; n],
            max_iter: 4 * n + 20,
            pdas_iter: PDAS_MAX_ITER,
        };
        qp.reset();
        qp
    }

    /// Limit the primal-dual stage to `k` iterations (0: primal active set only; default
    /// [`PDAS_MAX_ITER`]).
    pub fn set_pdas_iterations(&mut self, k: usize) {
        self.pdas_iter = k;
    }

    /// Number of variables.
    pub fn len(&self) -> usize {
        self.n
    }

    /// `true` for a problem without variables.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Forget the warm start: `x` = the point of the box closest to 0, all bounds inactive
    /// (except fixed variables).
    pub fn reset(&mut self) {
        for i in 0..self.n {
            self.x[i] = 0.0_f64.clamp(self.lo[i], self.hi[i]);
            self.state[i] = if self.lo[i] == self.hi[i] {
                2
            } else if self.x[i] == self.lo[i] {
                -1
            } else if self.x[i] == self.hi[i] {
                1
            } else {
                0
            };
        }
    }

    /// The solution of the last [`Self::solve`].
    pub fn solution(&self) -> &[f64] {
        &self.x
    }

    /// Number of variables at a (non-fixed) bound in the last solution.
    pub fn active_bounds(&self) -> usize {
        self.state.iter().filter(|s| **s == 1 || **s == -1).count()
    }

    /// The reduced system on the free set, `H_FF y = c_F - H_FB x_B`, into `rhs[..m]`; `false`
    /// when `H_FF` is not positive definite.
    fn solve_free(&mut self, c: &[f64], m: usize) -> bool {
        let n = self.n;
        for (a, &i) in self.free.iter().enumerate() {
            let mut r = c[i];
            for j in 0..n {
                if self.state[j] != 0 {
                    r -= self.h[i * n + j] * self.x[j];
                }
            }
            self.rhs[a] = r;
        }
        self.factor_and_solve(m)
    }

    /// Solve for linear term `c` (length `n`); returns the number of iterations. The solution is
    /// in [`Self::solution`].
    pub fn solve(&mut self, c: &[f64]) -> usize {
        let n = self.n;
        let scale = c.iter().fold(1e-300_f64, |a, v| a.max(v.abs()));
        let mult_tol = 1e-11 * scale;
        // Stage 1: primal-dual active set.
        for it in 0..self.pdas_iter {
            self.free.clear();
            for i in 0..n {
                match self.state[i] {
                    0 => self.free.push(i),
                    -1 => self.x[i] = self.lo[i],
                    1 | 2 => self.x[i] = self.hi[i],
                    _ => {}
                }
            }
            let m = self.free.len();
            if m > 0 {
                if !self.solve_free(c, m) {
                    break;
                }
                for (a, &i) in self.free.iter().enumerate() {
                    self.x[i] = self.rhs[a];
                }
            }
            let mut changed = false;
            let xs = self.x.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
            let ftol = 1e-13 * xs;
            for i in 0..n {
                match self.state[i] {
                    0 => {
                        if self.x[i] > self.hi[i] + ftol {
                            self.state[i] = 1;
                            changed = true;
                        } else if self.x[i] < self.lo[i] - ftol {
                            self.state[i] = -1;
                            changed = true;
                        }
                    }
                    s @ (-1 | 1) => {
                        let mut lambda = c[i];
                        for j in 0..n {
                            lambda -= self.h[i * n + j] * self.x[j];
                        }
                        // -gradient: must be <= 0 at lo and >= 0 at hi.
                        if (s < 0 && lambda > mult_tol) || (s > 0 && lambda < -mult_tol) {
                            self.state[i] = 0;
                            changed = true;
                        }
                    }
                    _ => {}
                }
            }
            if !changed {
                for i in 0..n {
                    self.x[i] = self.x[i].clamp(self.lo[i], self.hi[i]);
                }
                return it + 1;
            }
        }
        // Stage 2: primal active set from the clipped point (feasible).
        for i in 0..n {
            if self.state[i] == 2 {
                continue;
            }
            if self.x[i] >= self.hi[i] {
                self.x[i] = self.hi[i];
                self.state[i] = 1;
            } else if self.x[i] <= self.lo[i] {
                self.x[i] = self.lo[i];
                self.state[i] = -1;
            } else {
                self.state[i] = 0;
            }
        }
        for it in self.pdas_iter..self.pdas_iter + self.max_iter {
            // Free set and reduced system H_FF y = c_F - H_FB x_B.
            self.free.clear();
            for i in 0..n {
                if self.state[i] == 0 {
                    self.free.push(i);
                }
            }
            let m = self.free.len();
            if m > 0 {
                if !self.solve_free(c, m) {
                    // Not positive definite on the free set: keep the current (feasible) point.
                    return it + 1;
                }
                // Direction p = y - x_F; largest feasible step.
                let mut alpha = 1.0;
                let mut block: Option<(usize, i8)> = None;
                let mut pmax = 0.0_f64;
                for (a, &i) in self.free.iter().enumerate() {
                    let p = self.rhs[a] - self.x[i];
                    pmax = pmax.max(p.abs());
                    if p < 0.0 {
                        let s = (self.lo[i] - self.x[i]) / p;
                        if s < alpha {
                            alpha = s;
                            block = Some((i, -1));
                        }
                    } else if p > 0.0 {
                        let s = (self.hi[i] - self.x[i]) / p;
                        if s < alpha {
                            alpha = s;
                            block = Some((i, 1));
                        }
                    }
                }
                let xs = self.x.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
                if pmax > 1e-13 * xs {
                    let alpha = alpha.max(0.0);
                    for (a, &i) in self.free.iter().enumerate() {
                        let y = self.rhs[a];
                        self.x[i] += alpha * (y - self.x[i]);
                    }
                    if let Some((i, s)) = block {
                        self.x[i] = if s < 0 { self.lo[i] } else { self.hi[i] };
                        self.state[i] = s;
                        continue;
                    }
                }
            }
            // At the subproblem minimum: check the multipliers of the active bounds.
            let mut worst = -mult_tol;
            let mut release = None;
            for i in 0..n {
                let s = self.state[i];
                if s == 1 || s == -1 {
                    let mut g = -c[i];
                    for j in 0..n {
                        g += self.h[i * n + j] * self.x[j];
                    }
                    // At lo the multiplier is g (must be >= 0); at hi it is -g.
                    let lambda = if s < 0 { g } else { -g };
                    if lambda < worst {
                        worst = lambda;
                        release = Some(i);
                    }
                }
            }
            match release {
                Some(i) => self.state[i] = 0,
                None => return it + 1,
            }
        }
        self.pdas_iter + self.max_iter
    }

    /// Cholesky-factor `H_FF` (size `m`) into `chol` and solve in place on `rhs[..m]`.
    fn factor_and_solve(&mut self, m: usize) -> bool {
        let n = self.n;
        for a in 0..m {
            for b in 0..=a {
                let mut s = self.h[self.free[a] * n + self.free[b]];
                for k in 0..b {
                    s -= self.chol[a * n + k] * self.chol[b * n + k];
                }
                if a == b {
                    if s <= 0.0 {
                        return false;
                    }
                    self.chol[a * n + a] = s.sqrt();
                } else {
                    self.chol[a * n + b] = s / self.chol[b * n + b];
                }
            }
        }
        for a in 0..m {
            let mut s = self.rhs[a];
            for k in 0..a {
                s -= self.chol[a * n + k] * self.rhs[k];
            }
            self.rhs[a] = s / self.chol[a * n + a];
        }
        for a in (0..m).rev() {
            let mut s = self.rhs[a];
            for k in a + 1..m {
                s -= self.chol[k * n + a] * self.rhs[k];
            }
            self.rhs[a] = s / self.chol[a * n + a];
        }
        true
    }
}
