//! Fixed-step integrators, separate from the dynamics they integrate.

use nalgebra::SVector;

/// One classical Runge-Kutta 4 step of `x_dot = f(t, x)` from `(t, x)` over `dt`
/// (stages at `t`, `t + dt/2`, `t + dt/2`, `t + dt`). Inputs the caller holds constant over the
/// step (thrust, commands) are simply captured by `f`. No heap allocation.
#[inline]
pub fn rk4_step<const N: usize, F>(f: &mut F, t: f64, x: &SVector<f64, N>, dt: f64) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let k1 = f(t, x);
    rk4_step_from(f, t, x, dt, &k1)
}

/// [`rk4_step`] with its first stage `k1 = f(t, x)` already evaluated by the caller (who needed
/// the derivative at `(t, x)` anyway): the same arithmetic, one evaluation fewer.
#[inline]
pub fn rk4_step_from<const N: usize, F>(
    f: &mut F,
    t: f64,
    x: &SVector<f64, N>,
    dt: f64,
    k1: &SVector<f64, N>,
) -> SVector<f64, N>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    let h2 = 0.5 * dt;
    let k2 = f(t + h2, &along(x, k1, h2));
    let k3 = f(t + h2, &along(x, &k2, h2));
    let k4 = f(t + dt, &along(x, &k3, dt));
    x + (k1 + (k2 + k3) * 2.0 + k4) * (dt / 6.0)
}

/// The stage state `x + k h`, bit for bit nalgebra's `x + k * h` (each component `x_i + k_i h`).
/// One out-of-line copy for the three stages: inline, each stage's unrolled copy added to the
/// code a step executes, which bounds the step as much as its arithmetic (README, "Scale").
#[inline(never)]
fn along<const N: usize>(x: &SVector<f64, N>, k: &SVector<f64, N>, h: f64) -> SVector<f64, N> {
    x + k * h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_integrates_exponential_to_fourth_order() {
        // x' = -x, x(0) = 1: error after 1 s shrinks ~16x when dt halves.
        let mut f = |_t: f64, x: &SVector<f64, 1>| -x;
        let mut err = |dt: f64| {
            let mut x = SVector::<f64, 1>::new(1.0);
            let n = (1.0 / dt).round() as usize;
            for k in 0..n {
                x = rk4_step(&mut f, k as f64 * dt, &x, dt);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!(ratio > 14.0 && ratio < 18.0, "ratio {ratio}");
    }
}
