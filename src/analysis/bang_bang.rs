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
    /// Earliest time to enter the band `distance +- band` and stay in it (full thrust, then full
    /// reverse thrust so as to stop at the band's far edge), s; `None` without a band.
    pub band_entry_time: Option<f64>,
}

#[allow(clippy::too_many_arguments)]
fn simulate(m: f64, dl: f64, dq: f64, f_acc: f64, f_brake: f64, ts: f64, dt: f64) -> (f64, f64, f64) {
    simulate_crossing(m, dl, dq, f_acc, f_brake, ts, dt, f64::INFINITY).0
}

/// `((distance when stopped, time when stopped, peak speed), time of first crossing `x_cross`)`.
#[allow(clippy::too_many_arguments)]
fn simulate_crossing(
    m: f64,
    dl: f64,
    dq: f64,
    f_acc: f64,
    f_brake: f64,
    ts: f64,
    dt: f64,
    x_cross: f64,
) -> ((f64, f64, f64), Option<f64>) {
    let mut crossed = None;
    let (mut x, mut v, mut t, mut vmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let acc = |v: f64, f: f64| (f - dl * v - dq * v.abs() * v) / m;
    loop {
        let f = if t < ts { f_acc } else { f_brake };
        if t >= ts && v <= 0.0 {
            return ((x, t, vmax), crossed);
        }
        // RK2 on (x, v)
        let a1 = acc(v, f);
        let vm = v + 0.5 * dt * a1;
        let a2 = acc(vm, f);
        let x_prev = x;
        x += dt * vm;
        v += dt * a2;
        t += dt;
        vmax = vmax.max(v);
        if crossed.is_none() && x >= x_cross {
            crossed = Some(t - dt * (x - x_cross) / (x - x_prev).max(1e-300));
        }
        if t > 1e5 {
            return ((x, t, vmax), crossed);
        }
    }
}

/// [`bang_bang_time`] plus the earliest entry into the band `distance +- band` (`band > 0`).
pub fn bang_bang_with_band(
    m: f64,
    dl: f64,
    dq: f64,
    f_max: f64,
    f_min: f64,
    distance: f64,
    band: f64,
) -> Option<BangBang> {
    let mut b = bang_bang_time(m, dl, dq, f_max, f_min, distance)?;
    if band > 0.0 && band < distance {
        let far = bang_bang_time(m, dl, dq, f_max, f_min, distance + band)?;
        let (_, cross) = simulate_crossing(m, dl, dq, f_max, f_min, far.switch_time, 1e-3, distance - band);
        b.band_entry_time = cross;
    }
    Some(b)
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
        band_entry_time: None,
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
    fn band_entry_is_earlier_than_stopping_at_the_target() {
        // no drag, symmetric: stop at d + b; the crossing of d - b is at the closed-form time
        let (m, f, d, b) = (100.0, 50.0, 8.0, 0.4);
        let r = bang_bang_with_band(m, 0.0, 0.0, f, -f, d, b).unwrap();
        let a = f / m;
        let half = (d + b) / 2.0; // accelerate to the midpoint of 0..d+b
        let ts = (2.0 * half / a).sqrt();
        let vs = a * ts;
        // braking from vs: x(t) = half + vs tau - a tau^2 / 2 = d - b
        let rest = d - b - half;
        let tau = (vs - (vs * vs - 2.0 * a * rest).sqrt()) / a;
        let exact = ts + tau;
        let got = r.band_entry_time.unwrap();
        assert!((got - exact).abs() < 5e-3, "{got} vs {exact}");
        assert!(got < r.min_time);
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
