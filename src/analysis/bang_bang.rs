//! Minimum time to move a distance along one axis under the thrust limits (bang-bang bound).
//!
//! One-dimensional surge (or sway, heave) model `m x_ddot = F - d_l x_dot - d_q |x_dot| x_dot`
//! (`m` including added mass), full force `f_max` until a switching time, then full reverse
//! force `f_min` until the body stops. The switching time is found by bisection so that it stops
//! exactly at the target. No controller can do better on this model; it tells a reader how
//! aggressive the gains and the mission are.

use serde::Serialize;

/// Result of [`bang_bang_time`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BangBang {
    /// Distance, m.
    pub distance: f64,
    /// Minimum time, s.
    pub min_time: f64,
    /// Switching time, s.
    pub switch_time: f64,
    /// Peak speed, m/s.
    pub peak_speed: f64,
    /// Accelerating force used, N.
    pub accelerating_force: f64,
    /// Braking force used, N (negative).
    pub braking_force: f64,
}

fn simulate(m: f64, dl: f64, dq: f64, f_acc: f64, f_brake: f64, ts: f64, dt: f64) -> (f64, f64, f64) {
    // returns (distance when stopped, time when stopped, peak speed)
    let (mut x, mut v, mut t, mut vmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let acc = |v: f64, f: f64| (f - dl * v - dq * v.abs() * v) / m;
    loop {
        let f = if t < ts { f_acc } else { f_brake };
        if t >= ts && v <= 0.0 {
            return (x, t, vmax);
        }
        // RK2 on (x, v)
        let a1 = acc(v, f);
        let vm = v + 0.5 * dt * a1;
        let a2 = acc(vm, f);
        x += dt * vm;
        v += dt * a2;
        t += dt;
        vmax = vmax.max(v);
        if t > 1e5 {
            return (x, t, vmax);
        }
    }
}

/// Bang-bang bound for moving `distance > 0` with forces `f_max > 0` then `f_min < 0`.
pub fn bang_bang_time(m: f64, dl: f64, dq: f64, f_max: f64, f_min: f64, distance: f64) -> Option<BangBang> {
    if !(m > 0.0 && f_max > 0.0 && f_min < 0.0 && distance > 0.0) {
        return None;
    }
    let dt = 1e-3;
    let (mut lo, mut hi) = (0.0, 1.0);
    while simulate(m, dl, dq, f_max, f_min, hi, dt).0 < distance {
        hi *= 2.0;
        if hi > 1e5 {
            return None;
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if simulate(m, dl, dq, f_max, f_min, mid, dt).0 < distance {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (_, t, vmax) = simulate(m, dl, dq, f_max, f_min, hi, dt);
    Some(BangBang {
        distance,
        min_time: t,
        switch_time: hi,
        peak_speed: vmax,
        accelerating_force: f_max,
        braking_force: f_min,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_drag_matches_closed_form() {
        // symmetric force, no drag: t = 2 sqrt(d m / F)
        let b = bang_bang_time(100.0, 0.0, 0.0, 50.0, -50.0, 8.0).unwrap();
        let exact = 2.0 * (8.0f64 * 100.0 / 50.0).sqrt();
        assert!((b.min_time - exact).abs() < 5e-3, "{} vs {exact}", b.min_time);
        assert!((b.switch_time - exact / 2.0).abs() < 5e-3);
    }

    #[test]
    fn drag_makes_it_slower_and_caps_speed() {
        let no = bang_bang_time(1702.5, 0.0, 0.0, 477.0, -477.0, 10.0).unwrap();
        let d = bang_bang_time(1702.5, 63.0, 658.5, 477.0, -477.0, 10.0).unwrap();
        assert!(d.min_time > no.min_time);
        // terminal speed of 63 u + 658.5 u^2 = 477 is 0.804 m/s
        assert!(d.peak_speed < 0.805);
    }
}
