//! Multi-axis missions: waypoints in `x, y, z` (m, NED, z down) and heading `psi` (rad), with
//! absolute times or segment durations (s) and a per-waypoint stop flag; the paper's mission and
//! its three readings; the TOML `[trajectory]` table of scenario files.
//!
//! ## The paper's mission (section 5)
//! Dive to 2 m depth in 10 s, advance 4 m in 10 s, return to 0 m depth in 10 s (sampled by the
//! simulation at dt = 0.01 s). Three readings (see `docs/guidance.md`):
//! - [`Reading::RestAtCorners`] (default): corner waypoints, at rest at each corner; every
//!   segment is the rest-to-rest septic `35 s^4 - 84 s^5 + 70 s^6 - 20 s^7` times the step
//!   (peak |v| 0.875 / 0.4375 m/s in x / z).
//! - [`Reading::SingleSpline`]: one clamped spline through the corners without stopping. Smooth,
//!   but it overshoots: z reaches 3.18 m instead of 2 m and x goes 0.22 m behind the start.
//! - [`Reading::PaperLinearSamples`]: the paper's literal recipe: each 10 s segment is densified
//!   into 1000 linearly interpolated samples (spacing 10/999 s), one clamped spline per segment.
//!   **It does not give a smooth profile**: the result follows the straight line at constant
//!   speed and rings at every start and stop, with peak |a| of 147 / 73 m/s^2, |jerk| of
//!   4.8e4 / 2.4e4 m/s^3 and |snap| of 5.2e7 / 2.6e7 m/s^4 in x / z.
//!
//! ## TOML
//! ```toml
//! [trajectory]
//! reading = "rest_at_corners"   # or "single_spline", "paper_linear_samples"
//! start = [0.0, 0.0, 0.0, 0.0]  # x, y, z (m, NED), psi (rad)
//! [[trajectory.waypoints]]
//! duration = 10.0   # s (or `time = 10.0` absolute; exactly one of them)
//! position = [0.0, 0.0, 2.0]
//! psi = 0.0
//! stop = true
//! ```

use serde::Deserialize;

use super::error::GuidanceError;
use super::trajectory::{Sampler, Trajectory};

/// How waypoints are turned into a trajectory; also sets the default of each waypoint's `stop`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reading {
    /// Corner waypoints, stopping at each (default `stop = true`). Physically sane derivatives.
    #[default]
    RestAtCorners,
    /// One clamped spline through all waypoints (default `stop = false`); overshoots corners.
    SingleSpline,
    /// The paper's literal densification: `samples_per_segment` linear samples per segment,
    /// stopping at the corners (default `stop = true`). Gives ringing derivatives.
    PaperLinearSamples,
}

impl Reading {
    fn default_stop(self) -> bool {
        !matches!(self, Reading::SingleSpline)
    }
}

/// One waypoint of the `[trajectory]` table.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WaypointConfig {
    /// Time since the previous waypoint, s (> 0). Exactly one of `duration` and `time`.
    #[serde(default)]
    pub duration: Option<f64>,
    /// Absolute time, s (after the previous waypoint). Exactly one of `duration` and `time`.
    #[serde(default)]
    pub time: Option<f64>,
    /// Position `[x, y, z]`, m, NED (z positive down).
    #[serde(deserialize_with = "crate::base::exact::array")]
    pub position: [f64; 3],
    /// Heading, rad (default: the previous waypoint's heading).
    #[serde(default)]
    pub psi: Option<f64>,
    /// Stop here (`v = a = j = 0`). Default from [`Reading`]. Ignored on the last waypoint,
    /// which is always at rest.
    #[serde(default)]
    pub stop: Option<bool>,
}

/// The `[trajectory]` table of a scenario file (see the module doc for the TOML shape).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionConfig {
    /// Reading of the waypoints (default `rest_at_corners`).
    #[serde(default)]
    pub reading: Reading,
    /// Start state `[x, y, z, psi]` (m, m, m, rad), at rest.
    #[serde(deserialize_with = "crate::base::exact::array")]
    pub start: [f64; 4],
    /// Time of the start point, s (default 0).
    #[serde(default)]
    pub start_time: f64,
    /// Linear samples per segment for `paper_linear_samples`, both ends included (default 1000,
    /// at least 2).
    #[serde(default = "default_samples")]
    pub samples_per_segment: usize,
    /// Waypoints after the start (at least 1).
    pub waypoints: Vec<WaypointConfig>,
}

/// Largest `samples_per_segment` accepted (the samples are held in memory).
pub const MAX_SAMPLES_PER_SEGMENT: usize = 1_000_000;

fn default_samples() -> usize {
    1000
}

/// Validated corners of a mission: times (s), states `[x, y, z, psi]`, stop flags.
type Corners = (Vec<f64>, Vec<[f64; 4]>, Vec<bool>);

impl MissionConfig {
    /// The paper's mission in the given reading: start at rest at the origin, dive to z = 2 m in
    /// 10 s, advance x to 4 m in 10 s, return to z = 0 m in 10 s; psi = 0.
    pub fn paper(reading: Reading) -> Self {
        let wp = |x: f64, z: f64| WaypointConfig {
            duration: Some(10.0),
            time: None,
            position: [x, 0.0, z],
            psi: Some(0.0),
            stop: None,
        };
        Self {
            reading,
            start: [0.0; 4],
            start_time: 0.0,
            samples_per_segment: default_samples(),
            waypoints: vec![wp(0.0, 2.0), wp(4.0, 2.0), wp(4.0, 0.0)],
        }
    }

    /// Corner times (s), corner states `[x, y, z, psi]` and stop flags, validated.
    fn corners(&self) -> Result<Corners, GuidanceError> {
        if self.waypoints.is_empty() {
            return Err(GuidanceError::TooFewWaypoints { count: 1 });
        }
        for (k, &v) in self.start.iter().enumerate() {
            if !v.is_finite() {
                return Err(GuidanceError::NonFinite { what: "start".into(), index: k, value: v });
            }
        }
        if !self.start_time.is_finite() {
            return Err(GuidanceError::NonFinite { what: "start_time".into(), index: 0, value: self.start_time });
        }
        let mut times = vec![self.start_time];
        let mut states = vec![self.start];
        let mut stops = vec![true];
        for (i, w) in self.waypoints.iter().enumerate() {
            let prev_t = times[times.len() - 1];
            let prev = states[states.len() - 1];
            let t = match (w.duration, w.time) {
                (Some(d), None) => {
                    if !d.is_finite() || d <= 0.0 {
                        return Err(GuidanceError::InvalidWaypoint {
                            index: i,
                            reason: format!("duration = {d} s must be a positive finite number"),
                        });
                    }
                    prev_t + d
                }
                (None, Some(t)) => {
                    if !t.is_finite() || t <= prev_t {
                        return Err(GuidanceError::InvalidWaypoint {
                            index: i,
                            reason: format!("time = {t} s must be finite and after the previous time {prev_t} s"),
                        });
                    }
                    t
                }
                (Some(_), Some(_)) => {
                    return Err(GuidanceError::InvalidWaypoint {
                        index: i,
                        reason: "give either `duration` or `time`, not both".into(),
                    });
                }
                (None, None) => {
                    return Err(GuidanceError::InvalidWaypoint {
                        index: i,
                        reason: "missing `duration` (s) or `time` (s)".into(),
                    });
                }
            };
            let psi = w.psi.unwrap_or(prev[3]);
            let s = [w.position[0], w.position[1], w.position[2], psi];
            if let Some(k) = s.iter().position(|v| !v.is_finite()) {
                return Err(GuidanceError::InvalidWaypoint {
                    index: i,
                    reason: format!("{} = {} is not a finite number", crate::base::dof::Axis::ALL[k].name(), s[k]),
                });
            }
            times.push(t);
            states.push(s);
            stops.push(w.stop.unwrap_or(self.reading.default_stop()));
        }
        Ok((times, states, stops))
    }

    /// Builds the 4-axis mission (x, y, z, psi).
    pub fn build(&self) -> Result<Mission, GuidanceError> {
        let (times, states, stops) = self.corners()?;
        let rows = |s: &[[f64; 4]]| s.iter().map(|r| r.to_vec()).collect::<Vec<_>>();
        let stop_idx =
            |flags: &[bool]| flags.iter().enumerate().filter(|(_, f)| **f).map(|(i, _)| i).collect::<Vec<_>>();
        let traj = match self.reading {
            Reading::RestAtCorners | Reading::SingleSpline => {
                Trajectory::from_rows(&times, &rows(&states), &stop_idx(&stops))?
            }
            Reading::PaperLinearSamples => {
                let n = self.samples_per_segment;
                if !(2..=MAX_SAMPLES_PER_SEGMENT).contains(&n) {
                    return Err(GuidanceError::InvalidParameter {
                        name: "samples_per_segment".into(),
                        value: n as f64,
                        reason: format!("need 2 to {MAX_SAMPLES_PER_SEGMENT} samples per segment (both ends included)"),
                    });
                }
                let mut t_all = vec![times[0]];
                let mut v_all = vec![states[0].to_vec()];
                let mut stop_all = Vec::new();
                for seg in 0..times.len() - 1 {
                    let (ta, tb) = (times[seg], times[seg + 1]);
                    let (a, b) = (states[seg], states[seg + 1]);
                    for k in 1..n {
                        let f = k as f64 / (n - 1) as f64;
                        let t = if k == n - 1 { tb } else { ta + f * (tb - ta) };
                        t_all.push(t);
                        v_all.push((0..4).map(|c| a[c] + f * (b[c] - a[c])).collect());
                    }
                    if stops[seg + 1] {
                        stop_all.push(t_all.len() - 1);
                    }
                }
                Trajectory::from_rows(&t_all, &v_all, &stop_all)?
            }
        };
        Ok(Mission { traj, reading: self.reading })
    }
}

impl TryFrom<&MissionConfig> for Mission {
    type Error = GuidanceError;
    fn try_from(c: &MissionConfig) -> Result<Self, GuidanceError> {
        c.build()
    }
}

/// Desired state at one time: `[x, y, z, psi]` position (m, m, m, rad), velocity (m/s, rad/s)
/// and acceleration (m/s^2, rad/s^2), NED.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DesiredState {
    /// `[x, y, z, psi]`, m and rad.
    pub pos: [f64; 4],
    /// Time derivative of `pos`, m/s and rad/s.
    pub vel: [f64; 4],
    /// Second time derivative of `pos`, m/s^2 and rad/s^2.
    pub acc: [f64; 4],
}

/// A 4-axis (x, y, z, psi) minimum-snap mission.
#[derive(Debug, Clone, PartialEq)]
pub struct Mission {
    traj: Trajectory,
    reading: Reading,
}

impl Mission {
    /// The paper's mission in the default reading ([`Reading::RestAtCorners`]).
    pub fn paper_default() -> Self {
        Self::paper(Reading::RestAtCorners)
    }

    /// The paper's mission in any reading.
    pub fn paper(reading: Reading) -> Self {
        match MissionConfig::paper(reading).build() {
            Ok(m) => m,
            // The built-in configuration is valid by construction; this arm is unreachable.
            Err(e) => unreachable!("built-in paper mission is invalid: {e}"),
        }
    }

    /// The reading this mission was built with.
    pub fn reading(&self) -> Reading {
        self.reading
    }

    /// The underlying 4-axis trajectory (for all derivatives up to 6).
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }

    /// Start time, s.
    pub fn start_time(&self) -> f64 {
        self.traj.start()
    }

    /// End time, s.
    pub fn end_time(&self) -> f64 {
        self.traj.end()
    }

    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.end_time() - self.start_time()
    }

    /// Desired state at `t` (s). Times before the start or after the end are clamped (the
    /// mission is at rest there, so the state is held). Binary search for the piece; use
    /// [`Self::sampler`] for sequential sampling.
    pub fn sample(&self, t: f64) -> DesiredState {
        self.sampler().sample(t)
    }

    /// A sequential sampler: O(1) per increasing sample, no allocation.
    pub fn sampler(&self) -> MissionSampler<'_> {
        MissionSampler { inner: self.traj.sampler(), start: self.start_time(), end: self.end_time() }
    }
}

/// Sequential sampler of a [`Mission`].
#[derive(Debug, Clone)]
pub struct MissionSampler<'a> {
    inner: Sampler<'a>,
    start: f64,
    end: f64,
}

impl MissionSampler<'_> {
    /// Desired state at `t` (s), clamped to the mission's time range (NaN gives the start).
    #[inline]
    pub fn sample(&mut self, t: f64) -> DesiredState {
        let t = if t.is_nan() { self.start } else { t.clamp(self.start, self.end) };
        let mut d = [[0.0; 3]; 4];
        self.inner.eval_pva_into(t, &mut d);
        let mut out = DesiredState::default();
        for (a, da) in d.iter().enumerate() {
            out.pos[a] = da[0];
            out.vel[a] = da[1];
            out.acc[a] = da[2];
        }
        out
    }

    /// The desired position `[x, y, z, psi]` at `t` (s), clamped like [`Self::sample`]: bit for
    /// bit its `pos`, without the velocity and acceleration.
    #[inline]
    pub fn position(&mut self, t: f64) -> [f64; 4] {
        let t = if t.is_nan() { self.start } else { t.clamp(self.start, self.end) };
        let mut d = [[0.0; 1]; 4];
        self.inner.eval_n_into(t, &mut d);
        d.map(|[p]| p)
    }
}
