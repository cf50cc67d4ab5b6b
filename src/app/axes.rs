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
    let mut mission_segments = match tracked {
        Tracked::Mission(m, dt, until) => remembered_segments(m, dt, until).map(Some),
        Tracked::Setpoint { .. } => Default::default(),
    };
    let mut axes = Axis::ALL.map(|axis| {
        let segments = match tracked {
            Tracked::Mission(..) => mission_segments[axis.index()].take().unwrap_or_default(),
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

/// The inputs and result of the last [`segments`] call on this thread.
type LastSegments = Option<(Mission, u64, u64, [Vec<Segment>; 4])>;

thread_local! {
    /// A campaign's runs mostly fly one mission: each worker thread keeps the last one's segments.
    static LAST_SEGMENTS: std::cell::RefCell<LastSegments> = const { std::cell::RefCell::new(None) };
}

/// [`segments`], remembered for the last `(m, dt, until)` asked on this thread: a pure function
/// of them, so an equal mission (`PartialEq`: every knot and coefficient; NaN never equal) and
/// bit-equal `dt` and `until` give the same segments. (`PartialEq` takes `-0.0 == 0.0`: two
/// missions that differ only in the sign of a zero knot or coefficient share an entry, and their
/// segments can differ only in the sign of a zero time or value.)
fn remembered_segments(m: &Mission, dt: f64, until: f64) -> [Vec<Segment>; 4] {
    LAST_SEGMENTS.with_borrow_mut(|last| {
        if let Some((lm, ldt, luntil, segs)) = last.as_ref()
            && lm == m
            && *ldt == dt.to_bits()
            && *luntil == until.to_bits()
        {
            return segs.clone();
        }
        let segs = segments(m, dt, until);
        *last = Some((m.clone(), dt.to_bits(), until.to_bits(), segs.clone()));
        segs
    })
}

/// The directional segments of each axis (x, y, z, psi, in [`Axis::index`] order) over the part
/// of the mission that is flown (to its end or `until`, the end of the run), sampled every `dt`,
/// in two passes over the sampler that serve every axis (no buffer: memory does not grow with
/// the mission).
fn segments(m: &Mission, dt: f64, until: f64) -> [Vec<Segment>; 4] {
    let t0 = m.start_time();
    let t1 = m.end_time().min(until).max(t0);
    let n = ((t1 - t0) / dt).round().max(1.0) as usize;
    let at = |k: usize| (t0 + k as f64 * dt).min(t1);
    let mut sampler = m.sampler();
    let mut scale = [0.0f64; 4];
    for k in 0..=n {
        let p = sampler.position(at(k));
        for (s, v) in scale.iter_mut().zip(p) {
            *s = s.max(v.abs());
        }
    }
    // a change below 1e-9 of the axis's largest value is round-off, not motion
    let eps = scale.map(|s| 1e-9 * s.max(1e-12));
    let mut out: [Vec<Segment>; 4] = Default::default();
    let mut cur: [Option<(f64, f64, f64)>; 4] = [None; 4]; // (t_start, value_start, direction)
    let mut sampler = m.sampler();
    let (mut t_prev, mut prev) = (at(0), sampler.position(at(0)));
    for k in 1..=n {
        let t = at(k);
        let next = sampler.position(t);
        for a in 0..4 {
            let d = next[a] - prev[a];
            let dir = if d > eps[a] {
                1.0
            } else if d < -eps[a] {
                -1.0
            } else {
                0.0
            };
            match cur[a] {
                Some((ts, vs, cd)) if dir != cd => {
                    out[a].push(Segment { t0: ts, t1: t_prev, from: vs, to: prev[a] });
                    cur[a] = if dir != 0.0 { Some((t_prev, prev[a], dir)) } else { None };
                }
                None if dir != 0.0 => cur[a] = Some((t_prev, prev[a], dir)),
                _ => {}
            }
        }
        (t_prev, prev) = (t, next);
    }
    for ((o, c), p) in out.iter_mut().zip(cur).zip(prev) {
        if let Some((ts, vs, _)) = c {
            o.push(Segment { t0: ts, t1: t_prev, from: vs, to: p });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The straightforward form: one axis at a time, two passes of full samples each.
    fn one_axis_segments(m: &Mission, axis: Axis, dt: f64, until: f64) -> Vec<Segment> {
        let t0 = m.start_time();
        let t1 = m.end_time().min(until).max(t0);
        let n = ((t1 - t0) / dt).round().max(1.0) as usize;
        let at = |k: usize| (t0 + k as f64 * dt).min(t1);
        let pos = |k: usize| m.sample(at(k)).pos[axis.index()];
        let eps = 1e-9 * (0..=n).map(|k| pos(k).abs()).fold(0.0, f64::max).max(1e-12);
        let mut out = Vec::new();
        let mut cur: Option<(f64, f64, f64)> = None;
        let mut prev = (at(0), pos(0));
        for k in 1..=n {
            let next = (at(k), pos(k));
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

    #[test]
    fn every_axis_at_once_gives_each_axis_segments_bit_for_bit() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let bits = |s: &[Segment]| s.iter().map(|g| [g.t0, g.t1, g.from, g.to].map(f64::to_bits)).collect::<Vec<_>>();
        let mut moving = [0usize; 4];
        for file in
            ["paper-trajectory.toml", "improved-trajectory.toml", "three-vehicles-box.toml", "failure-trajectory.toml"]
        {
            let s = crate::scenario::load(&dir.join(file)).unwrap();
            let m = s.mission.as_ref().unwrap_or_else(|| panic!("{file} has a mission"));
            // the whole mission, and a run that ends in the middle of a motion
            for until in [s.duration, 0.5 * (m.start_time() + m.end_time())] {
                let all = segments(m, s.dt, until);
                for axis in Axis::ALL {
                    let one = one_axis_segments(m, axis, s.dt, until);
                    assert_eq!(bits(&all[axis.index()]), bits(&one), "{file}, {axis}, until {until} s");
                    moving[axis.index()] += one.len();
                }
            }
        }
        assert!(moving.iter().filter(|n| **n > 0).count() >= 2, "too few moving axes to compare: {moving:?}");
    }

    #[test]
    fn remembered_segments_follow_the_mission_dt_and_end_asked() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let a = crate::scenario::load(&dir.join("paper-trajectory.toml")).unwrap();
        let b = crate::scenario::load(&dir.join("paper-trajectory-literal-surface.toml")).unwrap();
        let (ma, mb) = (a.mission.as_ref().unwrap(), b.mission.as_ref().unwrap());
        assert_ne!(
            segments(ma, a.dt, a.duration),
            segments(mb, b.dt, b.duration),
            "two different missions to tell apart"
        );
        let half = 0.5 * (ma.start_time() + ma.end_time());
        // each call in turn: a repeat (remembered), a new end, a new step, a new mission; each
        // change of key changes the segments, so a memo that ignored it would fail here
        let calls = [
            (ma, a.dt, a.duration),
            (ma, a.dt, a.duration),
            (ma, a.dt, half),
            (ma, 2.5 * a.dt, half),
            (mb, 2.5 * a.dt, half),
        ];
        let fresh: Vec<_> = calls.iter().map(|(m, dt, until)| segments(m, *dt, *until)).collect();
        for k in 2..calls.len() {
            assert_ne!(fresh[k], fresh[k - 1], "call {k} changes the segments");
        }
        for ((m, dt, until), f) in calls.iter().zip(&fresh) {
            assert_eq!(remembered_segments(m, *dt, *until), *f, "dt {dt}, until {until}");
        }
    }
}
