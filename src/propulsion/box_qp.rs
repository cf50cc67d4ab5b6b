//! A small dense box-constrained convex QP, solved by a primal active-set method without heap
//! allocation after setup:
//!
//! `minimise 0.5 x^T H x - c^T x  subject to  lo <= x <= hi`, with `H` symmetric positive definite.
//!
//! Each iteration solves the equality-constrained subproblem on the free variables with a dense
//! Cholesky factorisation in preallocated buffers; a step that hits a bound adds that bound to the
//! working set, and a bound whose multiplier has the wrong sign is released (Nocedal & Wright,
//! *Numerical Optimization*, 2nd ed., algorithm 16.3). The active set of the previous solve is
//! used as a warm start. Finite termination for strictly convex problems; an iteration cap guards
//! against degenerate cycling.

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
        };
        qp.reset();
        qp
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

    /// Solve for linear term `c` (length `n`); returns the number of iterations. The solution is
    /// in [`Self::solution`].
    pub fn solve(&mut self, c: &[f64]) -> usize {
        let n = self.n;
        let scale = c.iter().fold(1e-300_f64, |a, v| a.max(v.abs()));
        let mult_tol = 1e-11 * scale;
        for it in 0..self.max_iter {
            // Free set and reduced system H_FF y = c_F - H_FB x_B.
            self.free.clear();
            for i in 0..n {
                if self.state[i] == 0 {
                    self.free.push(i);
                }
            }
            let m = self.free.len();
            if m > 0 {
                for (a, &i) in self.free.iter().enumerate() {
                    let mut r = c[i];
                    for j in 0..n {
                        if self.state[j] != 0 {
                            r -= self.h[i * n + j] * self.x[j];
                        }
                    }
                    self.rhs[a] = r;
                }
                if !self.factor_and_solve(m) {
                    // Not positive definite on the free set: keep the current point.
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
        self.max_iter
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
