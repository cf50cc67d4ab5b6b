//! The tracked axes of a closed-loop scenario: each axis's motion segments and hold band.

use crate::analysis::metrics::{AxisSpec, Segment};
use crate::base::dof::Axis;
use crate::guidance::mission::Mission;
use crate::model::kinematics::wrap_to_pi;
use crate::scenario::{ClosedLoopConfig, ReferenceKind, Scenario};

/// Heading hold band when none is given: 5 deg, in rad.
pub const DEFAULT_HEADING_HOLD_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// What the closed loop tracks, as the axes see it.
#[derive(Debug, Clone, Copy)]
pub enum Tracked<'a> {
    /// A mission sampled every `dt` (s) up to the end of the run (s): `Mission(m, dt, until)`.
    Mission(&'a Mission, f64, f64),
    /// A set point `[x, y, z, psi]` reached from the initial pose `eta0`.
    Setpoint {
        /// The target, m and rad.
        target: [f64; 4],
        /// The initial pose.
        eta0: &'a crate::base::math::Vector6,
    },
}

/// Per-axis motion segments of the reference (x, y, z, psi): maximal intervals in which the
/// desired value moves in one direction; for a set point, one step from the initial pose (the
/// heading step wrapped to (-pi, pi]). Hold bands: `hold_m` (m) and `hold_rad` (rad) when given,
/// else the smallest band of the moving translational axes (or `tolerance` of 1 m without any)
/// and [`DEFAULT_HEADING_HOLD_RAD`].
pub fn tracked_axes(tracked: Tracked<'_>, tolerance: f64, hold_m: Option<f64>, hold_rad: Option<f64>) -> [AxisSpec; 4] {
    let mut axes = Axis::ALL.map(|axis| {
        let segments = match tracked {
            Tracked::Mission(m, dt, until) => segments(m, axis, dt, until),
            Tracked::Setpoint { target, eta0 } => {
                let from = eta0[axis.eta_index()];
                // the heading step is the wrapped difference (the controller's error is wrapped)
                let to = match axis {
                    Axis::Psi => from + wrap_to_pi(target[axis.index()] - from),
                    _ => target[axis.index()],
                };
                if (to - from).abs() > 0.0 { vec![Segment { t0: 0.0, t1: 0.0, from, to }] } else { vec![] }
            }
        };
        AxisSpec { axis, segments, hold_band: 0.0 }
    });
    let smallest = axes
        .iter()
        .filter(|a| a.axis.is_translation() && a.travel() > 0.0)
        .map(|a| a.tolerance(tolerance))
        .fold(f64::INFINITY, f64::min);
    let position = hold_m.unwrap_or(if smallest.is_finite() { smallest } else { tolerance });
    let heading = hold_rad.unwrap_or(DEFAULT_HEADING_HOLD_RAD);
    for a in &mut axes {
        a.hold_band = if a.axis.is_translation() { position } else { heading };
    }
    axes
}

/// [`tracked_axes`] of a closed-loop scenario.
pub fn reference_axes(s: &Scenario, cfg: &ClosedLoopConfig) -> [AxisSpec; 4] {
    let eta0 = s.initial.fixed_rows::<6>(0).into_owned();
    let tracked = match (cfg.reference, &s.mission) {
        (ReferenceKind::Trajectory, Some(m)) => Tracked::Mission(m, s.dt, s.duration),
        _ => Tracked::Setpoint { target: cfg.setpoint, eta0: &eta0 },
    };
    tracked_axes(tracked, cfg.tolerance, cfg.hold_tolerance_m, cfg.hold_tolerance_rad)
}

/// The directional segments of `axis` over the part of the mission that is flown (to its end or
/// `until`, the end of the run), sampled every `dt`, in two passes over the sampler (no buffer:
/// memory does not grow with the mission).
fn segments(m: &Mission, axis: Axis, dt: f64, until: f64) -> Vec<Segment> {
    let t0 = m.start_time();
    let t1 = m.end_time().min(until).max(t0);
    let n = ((t1 - t0) / dt).round().max(1.0) as usize;
    let at = |k: usize| (t0 + k as f64 * dt).min(t1);
    let mut sampler = m.sampler();
    let scale = (0..=n).map(|k| sampler.sample(at(k)).pos[axis.index()].abs()).fold(0.0, f64::max).max(1e-12);
    // a change below 1e-9 of the axis's largest value is round-off, not motion
    let eps = 1e-9 * scale;
    let mut out: Vec<Segment> = Vec::new();
    let mut cur: Option<(f64, f64, f64)> = None; // (t_start, value_start, direction)
    let mut sampler = m.sampler();
    let mut prev = (at(0), sampler.sample(at(0)).pos[axis.index()]);
    for k in 1..=n {
        let t = at(k);
        let next = (t, sampler.sample(t).pos[axis.index()]);
        let d = next.1 - prev.1;
        let dir = if d > eps {
            1.0
        } else if d < -eps {
            -1.0
        } else {
            0.0
        };
        match cur {
            Some((ts, vs, cd)) if dir != cd => {
                out.push(Segment { t0: ts, t1: prev.0, from: vs, to: prev.1 });
                cur = if dir != 0.0 { Some((prev.0, prev.1, dir)) } else { None };
            }
            None if dir != 0.0 => cur = Some((prev.0, prev.1, dir)),
            _ => {}
        }
        prev = next;
    }
    if let Some((ts, vs, _)) = cur {
        out.push(Segment { t0: ts, t1: prev.0, from: vs, to: prev.1 });
    }
    out
}
