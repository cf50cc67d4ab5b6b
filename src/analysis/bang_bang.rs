//! Minimum time to move a distance along one axis under the thrust limits (bang-bang bound).
//!
//! One-dimensional surge (or sway, heave) model `m x_ddot = F - d_l x_dot - d_q |x_dot| x_dot`
//! (`m` including added mass), full force until a switching time, then full reverse force until
//! the body stops. The switching time is found by bisection so that it stops exactly at the
//! target. No controller can do better on this model; it tells a reader how aggressive the gains
//! and the mission are.
//!
//! The forces are either constant (the bollard limits, [`bang_bang_time`]) or functions of the
//! speed ([`bang_bang_speed_dependent`]): a propeller's thrust at full shaft speed changes with
//! its advance ratio `J_a = V_a / (n D)`, so the thrust the thrusters can give at 1.4 m/s is not
//! the bollard thrust. [`surge_bound`] gives both for a body and its thrusters.

use serde::Serialize;

use crate::base::math::{Vector3, Vector6};
use crate::model::dynamics::BodyModel;
use crate::propulsion::Propulsion;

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
    /// Accelerating force at rest, N.
    pub accelerating_force: f64,
    /// Braking force at rest, N (negative).
    pub braking_force: f64,
    /// Accelerating force at the peak speed, N (the force at rest when the forces are constant).
    pub accelerating_force_at_peak: f64,
    /// Braking force at the peak speed, N (negative).
    pub braking_force_at_peak: f64,
    /// Earliest time to enter the band `distance +- band` and stay in it (full thrust, then full
    /// reverse thrust so as to stop at the band's far edge), s; `None` without a band.
    pub band_entry_time: Option<f64>,
}

/// The 1-D model: mass (with added mass) and drag.
#[derive(Clone, Copy)]
struct Axis1 {
    m: f64,
    dl: f64,
    dq: f64,
}

/// One bang-bang run: `((distance when stopped, time when stopped, peak speed), time of first
/// crossing of `x_cross`)`.
fn simulate_crossing(
    a: Axis1,
    f_acc: &dyn Fn(f64) -> f64,
    f_brake: &dyn Fn(f64) -> f64,
    ts: f64,
    dt: f64,
    x_cross: f64,
) -> Option<((f64, f64, f64), Option<f64>)> {
    let mut crossed = None;
    let mut steps = 0usize;
    let (mut x, mut v, mut t, mut vmax) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let acc = |v: f64, f: &dyn Fn(f64) -> f64| (f(v) - a.dl * v - a.dq * v.abs() * v) / a.m;
    loop {
        let f: &dyn Fn(f64) -> f64 = if t < ts { f_acc } else { f_brake };
        if t >= ts && v <= 0.0 {
            return Some(((x, t, vmax), crossed));
        }
        // a 1-D model stiffer than the step (huge damping) never settles: no bound, not a hang
        steps += 1;
        if steps > MAX_STEPS_1D || !v.is_finite() {
            return None;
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
            return Some(((x, t, vmax), crossed));
        }
    }
}

fn simulate(
    a: Axis1,
    f_acc: &dyn Fn(f64) -> f64,
    f_brake: &dyn Fn(f64) -> f64,
    ts: f64,
    dt: f64,
) -> Option<(f64, f64, f64)> {
    simulate_crossing(a, f_acc, f_brake, ts, dt, f64::INFINITY).map(|r| r.0)
}

/// Most integration steps of one 1-D simulation (the bound is searched with about 60 of them; a
/// normal one takes 2 x [`STEPS_PER_SWITCH`]).
const MAX_STEPS_1D: usize = 200_000;

/// Integration step of the 1-D bound, s: 1 ms, or the switch time over this many steps when that
/// is longer (a 30 km set point then costs as much as a 10 m one; the 1-D model's time constant
/// `m / (2 D_Q v)` is of the order of a second, so the step stays far below it).
const STEPS_PER_SWITCH: f64 = 20_000.0;

/// Longest switch time searched, s: a bound beyond this is not computed (`None`).
const MAX_SWITCH_TIME: f64 = 1e5;

fn step_for(ts: f64) -> f64 {
    (ts / STEPS_PER_SWITCH).max(1e-3)
}

fn time_with(a: Axis1, f_acc: &dyn Fn(f64) -> f64, f_brake: &dyn Fn(f64) -> f64, distance: f64) -> Option<BangBang> {
    if !(a.m > 0.0 && f_acc(0.0) > 0.0 && f_brake(0.0) < 0.0 && distance > 0.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    while simulate(a, f_acc, f_brake, hi, step_for(hi))?.0 < distance {
        hi *= 2.0;
        if hi > MAX_SWITCH_TIME {
            return None;
        }
    }
    let dt = step_for(hi);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if simulate(a, f_acc, f_brake, mid, dt)?.0 < distance {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (_, t, vmax) = simulate(a, f_acc, f_brake, hi, dt)?;
    Some(BangBang {
        distance,
        min_time: t,
        switch_time: hi,
        peak_speed: vmax,
        accelerating_force: f_acc(0.0),
        braking_force: f_brake(0.0),
        accelerating_force_at_peak: f_acc(vmax),
        braking_force_at_peak: f_brake(vmax),
        band_entry_time: None,
    })
}

fn with_band(
    a: Axis1,
    f_acc: &dyn Fn(f64) -> f64,
    f_brake: &dyn Fn(f64) -> f64,
    distance: f64,
    band: f64,
) -> Option<BangBang> {
    let mut b = time_with(a, f_acc, f_brake, distance)?;
    if band > 0.0 && band < distance {
        let far = time_with(a, f_acc, f_brake, distance + band)?;
        let (_, cross) =
            simulate_crossing(a, f_acc, f_brake, far.switch_time, step_for(far.switch_time), distance - band)?;
        b.band_entry_time = cross;
    }
    Some(b)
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
    with_band(Axis1 { m, dl, dq }, &|_| f_max, &|_| f_min, distance, band)
}

/// Bang-bang bound for moving `distance > 0` with constant forces `f_max > 0` then `f_min < 0`.
pub fn bang_bang_time(m: f64, dl: f64, dq: f64, f_max: f64, f_min: f64, distance: f64) -> Option<BangBang> {
    time_with(Axis1 { m, dl, dq }, &|_| f_max, &|_| f_min, distance)
}

/// Bang-bang bound for moving `distance > 0` with forces that depend on the speed `v >= 0`
/// (m/s) along the move: `f_acc(v)` (N, > 0 at rest) while accelerating, then `f_brake(v)`
/// (N, < 0 at rest) until the body stops; with the band entry as [`bang_bang_with_band`]
/// (`band = 0`: none). `None` when a force has the wrong sign at rest or the target is not
/// reached.
pub fn bang_bang_speed_dependent(
    m: f64,
    dl: f64,
    dq: f64,
    f_acc: &dyn Fn(f64) -> f64,
    f_brake: &dyn Fn(f64) -> f64,
    distance: f64,
    band: f64,
) -> Option<BangBang> {
    with_band(Axis1 { m, dl, dq }, f_acc, f_brake, distance, band)
}

/// The surge force the thrusters can give at one speed of pure surge (heading kept).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SurgeThrust {
    /// Speed along the move, m/s.
    pub speed: f64,
    /// Largest force along the move, N.
    pub accelerating: f64,
    /// Largest force against the move, N (negative).
    pub braking: f64,
}

/// The bang-bang bound of a surge step twice: with the bollard limits (the thrust at rest, as a
/// DP system's static map assumes) and with the thrust the thrusters give at each speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SurgeBound {
    /// Constant forces: the attainable surge force at rest (`J_a = 0`).
    pub bollard: BangBang,
    /// Forces at each speed: the attainable surge force with every thruster's limits from its
    /// thrust model at its advance speed in pure surge (`V_a = (1 - w) d_x u`), the turned
    /// vehicle's reversing thrusters included. The bound to compare a run with.
    pub speed_dependent: BangBang,
    /// The speed-dependent forces at rest, every 0.5 m/s below the peak speeds, and at both
    /// peak speeds.
    pub thrust_at_speed: Vec<SurgeThrust>,
}

/// Number of intervals of the speed table the speed-dependent bound interpolates.
const TABLE_INTERVALS: usize = 400;

/// The bang-bang bounds of a surge step of `step` m (sign: direction of the body's x axis; the
/// heading is assumed constant, so an earth-x step of a body at heading 0) for `model` and
/// `propulsion`, with the band entry for `band` (m, 0: none). Still water: the drag and the
/// thrusters' advance speeds use the speed through the water of a body moving in pure surge.
///
/// The speed-dependent forces are the surge range of the attainable-wrench LP (the other five
/// DOFs held at zero) with each thruster's limits at its advance speed
/// ([`Propulsion::attainable_at`]), tabulated on 400 intervals up to 1.5 times the bollard
/// bound's peak speed (held constant beyond) and interpolated linearly.
pub fn surge_bound(model: &BodyModel, propulsion: &Propulsion, step: f64, band: f64) -> Option<SurgeBound> {
    let (m, dl, dq) =
        (model.mass_matrix()[(0, 0)], model.hydro.linear_damping[(0, 0)], model.hydro.quadratic_damping[(0, 0)]);
    let s = if step >= 0.0 { 1.0 } else { -1.0 };
    let distance = step.abs();
    // forces along the move at speed v >= 0 along it (body surge u = s v)
    let at = |v: f64| {
        let r = propulsion.attainable_at(&Vector6::new(s * v, 0.0, 0.0, 0.0, 0.0, 0.0), &Vector3::zeros())[0];
        if s > 0.0 { (r.max, r.min) } else { (-r.min, -r.max) }
    };
    let (acc0, brake0) = at(0.0);
    let bollard = bang_bang_with_band(m, dl, dq, acc0, brake0, distance, band)?;
    let top = 1.5 * bollard.peak_speed;
    let h = top / TABLE_INTERVALS as f64;
    let table: Vec<(f64, f64)> = (0..=TABLE_INTERVALS).map(|k| at(k as f64 * h)).collect();
    let lookup = |v: f64, brake: bool| {
        let x = (v.max(0.0) / h).min(TABLE_INTERVALS as f64);
        let k = (x.floor() as usize).min(TABLE_INTERVALS - 1);
        let w = x - k as f64;
        let pick = |i: usize| if brake { table[i].1 } else { table[i].0 };
        pick(k) * (1.0 - w) + pick(k + 1) * w
    };
    let speed_dependent =
        bang_bang_speed_dependent(m, dl, dq, &|v| lookup(v, false), &|v| lookup(v, true), distance, band)?;
    let mut speeds: Vec<f64> = (0..).map(|k| 0.5 * k as f64).take_while(|v| *v < bollard.peak_speed).collect();
    speeds.extend([speed_dependent.peak_speed, bollard.peak_speed]);
    speeds.sort_by(f64::total_cmp);
    speeds.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let thrust_at_speed = speeds
        .into_iter()
        .map(|v| {
            let (accelerating, braking) = at(v);
            SurgeThrust { speed: v, accelerating, braking }
        })
        .collect();
    Some(SurgeBound { bollard, speed_dependent, thrust_at_speed })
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

    #[test]
    fn force_falling_linearly_with_speed_matches_closed_form() {
        // No drag, F(v) = F0 (1 - v / c) accelerating from rest: m v' = F0 (1 - v/c) gives
        // v(t) = c (1 - exp(-t/T)), T = m c / F0, x(t) = c (t - T (1 - exp(-t/T))). With a braking
        // force of -F0 (1 + v / c): m v' = -F0 - F0 v / c, v(tau) = (v_s + c) exp(-tau/T) - c, it
        // stops at tau* = T ln(1 + v_s / c) after x_b = T (v_s - c ln(1 + v_s / c)).
        let (m, f0, c, ts) = (100.0_f64, 50.0_f64, 2.0_f64, 3.0_f64);
        let tc = m * c / f0;
        let vs = c * (1.0 - (-ts / tc).exp());
        let xa = c * (ts - tc * (1.0 - (-ts / tc).exp()));
        let tau = tc * (1.0 + vs / c).ln();
        let xb = tc * (vs - c * (1.0 + vs / c).ln());
        let d = xa + xb;
        let b =
            bang_bang_speed_dependent(m, 0.0, 0.0, &|v| f0 * (1.0 - v / c), &|v| -f0 * (1.0 + v / c), d, 0.0).unwrap();
        assert!((b.switch_time - ts).abs() < 5e-3, "{} vs {ts}", b.switch_time);
        assert!((b.min_time - (ts + tau)).abs() < 5e-3, "{} vs {}", b.min_time, ts + tau);
        assert!((b.peak_speed - vs).abs() < 1e-3);
        assert!((b.accelerating_force_at_peak - f0 * (1.0 - vs / c)).abs() < 0.05);
        // constant forces through the same entry point give the constant-force result
        let k = bang_bang_speed_dependent(m, 0.0, 0.0, &|_| f0, &|_| -f0, 8.0, 0.0).unwrap();
        assert_eq!(k, bang_bang_time(m, 0.0, 0.0, f0, -f0, 8.0).unwrap());
    }
}
