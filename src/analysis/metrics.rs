//! Metrics of a closed-loop run, measured while it runs: [`RunMetrics`] is a [`Recorder`] that
//! keeps only running peaks, sums and settling times, so its memory does not grow with the run
//! and Monte Carlo runs need no time series.
//!
//! **Tracking tolerance (requirement 2, "+-5%").** For each tracked axis the mission is split into
//! segments; an axis *moves* in a segment when its desired value changes there. The axis's
//! **travel** is the largest single-segment change of its desired value (paper mission: 2 m in z,
//! 4 m in x). The tolerance band is `fraction x travel` (the paper's fraction is 0.05), constant
//! over the whole run (0.10 m in z and 0.20 m in x for the paper's mission), and the requirement
//! holds when `|eta_d - eta|` stays inside it at every sample on every moving axis. Axes that do
//! not move must **hold**: their error stays within a hold band (default: the smallest band of the
//! moving translational axes for x, y, z, 5 deg for psi), so a drift in sway or heading fails the
//! requirement too. When judged [`Judging::AfterSettling`] (a set-point run) a moving axis must
//! settle into its band before the end of the run and stay there; the other axes hold.
//!
//! **Saturation** has one definition, [`crate::propulsion::is_saturated`], which every driver
//! applies and records ([`crate::record::StepRecord::saturated`]): shaft speed at its limit or
//! commanded force at a limit. The metrics report the fraction of samples at which it held.

use serde::Serialize;

use crate::analysis::connection_peaks::ConnectionPeaks;
use crate::base::dof::Axis;
use crate::base::error::Error;
use crate::fleet::{Connection, Rating};
use crate::record::{ClearanceNeed, DetailNeed, Recorder, StepRecord};

/// One directional motion of one axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// Start time, s.
    pub t0: f64,
    /// End time, s.
    pub t1: f64,
    /// Desired value at `t0`.
    pub from: f64,
    /// Desired value at `t1`.
    pub to: f64,
}

/// What the metrics need to know about one tracked axis.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisSpec {
    /// The axis.
    pub axis: Axis,
    /// Segments in which the axis moves.
    pub segments: Vec<Segment>,
    /// Band half-width for an axis that does not move (m or rad).
    pub hold_band: f64,
}

impl AxisSpec {
    /// Largest single-segment travel (absolute).
    pub fn travel(&self) -> f64 {
        self.segments.iter().map(|s| (s.to - s.from).abs()).fold(0.0, f64::max)
    }

    /// Tolerance band half-width: `fraction x travel` for a moving axis, the hold band otherwise.
    pub fn tolerance(&self, fraction: f64) -> f64 {
        let t = self.travel();
        if t > 0.0 { fraction * t } else { self.hold_band }
    }
}

/// How the tracking error is judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Judging {
    /// At every sample (trajectory runs).
    EverySample,
    /// A moving axis from the moment it enters its band for good (set-point runs).
    AfterSettling,
}

/// A thruster as the metrics see it.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterSpec {
    /// Display name (`<vehicle>.<thruster>`).
    pub name: String,
    /// Bollard force limits, N.
    pub min: f64,
    /// Bollard force limits, N.
    pub max: f64,
}

impl ThrusterSpec {
    /// Every thruster of `prop` in column order, with its bollard limits.
    pub fn of(prop: &crate::propulsion::Propulsion) -> Vec<ThrusterSpec> {
        prop.thrusters()
            .iter()
            .enumerate()
            .map(|(i, t)| ThrusterSpec { name: t.name.clone(), min: prop.f_min()[i], max: prop.f_max()[i] })
            .collect()
    }
}

/// Everything the metrics of a run are measured against.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricsSpec {
    /// The four tracked axes in [`Axis::ALL`] order (`axes[i].axis == Axis::ALL[i]`).
    pub axes: [AxisSpec; 4],
    /// Tracking tolerance as a fraction of each moving axis's travel (0.05: the paper's +-5%).
    pub tolerance: f64,
    /// How the error is judged.
    pub judging: Judging,
    /// Thrusters in column order.
    pub thrusters: Vec<ThrusterSpec>,
    /// Connections in fleet order (names and ratings are used).
    pub connections: Vec<Connection>,
    /// Largest |roll| and |pitch| accepted as "attitude stable", deg.
    pub attitude_limit_deg: f64,
    /// Integration step, s (for the thrust impulse).
    pub dt: f64,
    /// Names of the body's parts (for the `submerged` requirement at a free surface); empty when
    /// the run has no free surface.
    pub parts: Vec<String>,
}

/// The interaction utilisation `|F| / F_r + |M| / M_r` of a section carrying force `f` (N) and
/// moment `m` (N m) under `rating` (only the rated terms; `None` without any rating).
pub fn interaction(f: f64, m: f64, rating: Rating) -> Option<f64> {
    match (rating.force, rating.moment) {
        (None, None) => None,
        (rf, rm) => Some(rf.map_or(0.0, |r| f / r) + rm.map_or(0.0, |r| m / r)),
    }
}

/// Metrics of one axis.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AxisMetrics {
    /// The axis.
    pub axis: Axis,
    /// Unit (`m` or `rad`).
    pub unit: &'static str,
    /// Whether the desired value moves on this axis.
    pub moving: bool,
    /// Largest single-segment travel.
    pub travel: f64,
    /// Band half-width (`fraction x travel`, or the hold band).
    pub tolerance: f64,
    /// max |e| over every sample of the run.
    pub max_abs_error: f64,
    /// Time of [`Self::max_abs_error`], s.
    pub time_of_max_error: f64,
    /// max |e| after the axis entered its band for good (set-point runs judge this one; null when
    /// the run is judged on every sample, or the axis never settles).
    pub max_abs_error_after_settling: Option<f64>,
    /// The max |e| the requirement judges: [`Self::max_abs_error_after_settling`] when the axis is
    /// judged after settling and settles, else [`Self::max_abs_error`].
    pub judged_max_error: f64,
    /// Root-mean-square error over the run.
    pub rms_error: f64,
    /// [`Self::judged_max_error`] as a percentage of travel (null when the axis does not move).
    pub max_error_pct_of_travel: Option<f64>,
    /// Time after the last segment's end at which |e| enters the band for good, s (null: never).
    pub settling_time: Option<f64>,
    /// Largest excursion beyond a segment's end value in its direction of motion, % of that travel.
    pub overshoot_pct: f64,
    /// Whether the error stayed within the band.
    pub within_tolerance: bool,
}

/// Statistics of one thruster.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ThrusterMetrics {
    /// Display name.
    pub name: String,
    /// Lower bollard force limit, N.
    pub min: f64,
    /// Upper bollard force limit, N.
    pub max: f64,
    /// Peak |thrust| delivered, N. The plant's thrust depends on the advance ratio (inflow), so at a
    /// shaft speed inside its limit the delivered force can exceed the bollard limit `min`/`max`
    /// (which is the force at zero inflow); saturation is judged on the shaft speed and the
    /// commanded force, not on this value.
    pub peak_abs_thrust: f64,
    /// Largest delivered forward thrust, N (0 when it never pushed forward).
    pub peak_forward_thrust: f64,
    /// Largest delivered reverse thrust as a negative force, N (0 when it never reversed).
    pub peak_reverse_thrust: f64,
    /// Largest delivered thrust as a fraction of the bollard limit on its side (`f / max` forward,
    /// `f / min` reverse); above 1 when inflow added thrust (see [`Self::peak_abs_thrust`]).
    pub peak_fraction_of_limit: f64,
    /// Fraction of samples at which the delivered thrust was at or beyond 95% of the limit on its
    /// side: how long it ran near saturation without being saturated.
    pub near_limit_fraction: f64,
    /// Fraction of samples at which it was saturated (see the module docs).
    pub saturated_fraction: f64,
}

/// Which end of an arm governs its utilisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ArmEnd {
    /// The payload-side root.
    Root,
    /// The vehicle-side joint.
    Joint,
}

/// Peak loads of one connection at both ends, and its utilisation by the interaction rule.
///
/// **Interaction rule** (documented design assumption, the linear interaction of a section under
/// combined force and bending): at each sample and each end, `u = |F| / F_rated + |M| / M_rated`
/// (only the rated terms when one rating is absent); the connection's utilisation is the largest
/// `u` over the run and both ends, and it is intact while `u < 1`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ConnectionMetrics {
    /// Display name.
    pub name: String,
    /// Peak |F| at the root, N.
    pub peak_force: f64,
    /// Time of the peak |F| at the root, s.
    pub time_of_peak_force: f64,
    /// Peak |M| at the root, N m.
    pub peak_moment: f64,
    /// Peak |F| at the joint, N.
    pub joint_peak_force: f64,
    /// Peak |M| at the joint, N m.
    pub joint_peak_moment: f64,
    /// Rated |F|, N.
    pub rated_force: Option<f64>,
    /// Rated |M|, N m.
    pub rated_moment: Option<f64>,
    /// Largest `|F|/F_r + |M|/M_r` over the run and both ends (null without ratings).
    pub utilisation: Option<f64>,
    /// The end and the time of the largest utilisation.
    pub governing_end: Option<ArmEnd>,
    /// Time of the largest utilisation, s.
    pub time_of_max_utilisation: Option<f64>,
    /// Utilisation below 1 (true when unrated).
    pub intact: bool,
}

/// How close the body came to the free surface.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SurfaceClearance {
    /// Smallest depth of the highest point of any part below the surface over the run, m
    /// (negative: that much of it stuck out).
    pub min_clearance_m: f64,
    /// When, s.
    pub time: f64,
    /// Which part.
    pub part: String,
}

/// Thrust spent over the run.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct ControlEffort {
    /// Integral of `sum |f_i|` over time, N s.
    #[serde(rename = "thrust_impulse_Ns")]
    pub thrust_impulse: f64,
    /// RMS over samples of the thrust vector's magnitude, N.
    #[serde(rename = "rms_thrust_N")]
    pub rms_thrust: f64,
}

/// All metrics of a closed-loop run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Metrics {
    /// Per tracked axis, [`Axis::ALL`] order.
    pub axes: Vec<AxisMetrics>,
    /// Largest |roll| of the combined body, deg.
    pub max_abs_roll_deg: f64,
    /// Largest |pitch| of the combined body, deg.
    pub max_abs_pitch_deg: f64,
    /// Per thruster, column order.
    pub thrusters: Vec<ThrusterMetrics>,
    /// Per connection.
    pub connections: Vec<ConnectionMetrics>,
    /// Thrust spent.
    pub control_effort: ControlEffort,
    /// Clearance below the free surface (runs with a free surface).
    pub surface_clearance: Option<SurfaceClearance>,
}

impl Metrics {
    /// The metrics of `axis`.
    pub fn axis(&self, axis: Axis) -> &AxisMetrics {
        &self.axes[axis.index()]
    }
}

/// One thruster's running peaks and counts, with its limits (N).
#[derive(Debug, Clone)]
struct ThrusterAcc {
    /// Largest forward and reverse thrust the thruster can give, N (`max >= 0 >= min`).
    max: f64,
    min: f64,
    /// The thrusts (N) from which on a sample counts as near its limit: `f >= near_forward`
    /// exactly when `f / max >= NEAR_LIMIT`, `f <= near_reverse` exactly when `f / min >=
    /// NEAR_LIMIT` (NaN for a side the thruster has no limit on: never).
    near_forward: f64,
    near_reverse: f64,
    peak: f64,
    forward: f64,
    reverse: f64,
    near_limit: usize,
    saturated: usize,
}

impl ThrusterAcc {
    /// The largest fraction of its limit on its side any sample's thrust reached: the largest
    /// `f / max` (`f > 0`) or `f / min` (`f < 0`) over the samples, 0 without any. Each quotient
    /// rounds monotonically in `f`, so the largest is the peak forward (reverse) thrust's.
    fn peak_fraction(&self) -> f64 {
        let forward = if self.forward > 0.0 && self.max > 0.0 { self.forward / self.max } else { 0.0 };
        let reverse = if self.reverse < 0.0 && self.min < 0.0 { self.reverse / self.min } else { 0.0 };
        let mut out = 0.0;
        raise(&mut out, forward);
        raise(&mut out, reverse);
        out
    }
}

/// The fraction of its limit at which a thruster counts as near it.
const NEAR_LIMIT: f64 = 0.95;

/// The least thrust `f > 0` (N) whose fraction `f / limit` of a positive finite `limit` is at
/// least `NEAR_LIMIT` (NaN for any other limit), so that `f >= near_threshold(limit)` is
/// `f / limit >= NEAR_LIMIT` for every `f`: the quotient rounds monotonically in `f`, so the set
/// is a ray, found from `NEAR_LIMIT * limit` (within an ulp or two of its end) by stepping. For a
/// negative limit use `-near_threshold(-limit)` with `f <=` (the quotient's sign is the same).
fn near_threshold(limit: f64) -> f64 {
    if !(limit > 0.0 && limit.is_finite()) {
        return f64::NAN;
    }
    // the neighbours of a positive double are its bit patterns' (`f64::next_up` is newer than
    // the MSRV); the product is positive (`limit` is at least the least subnormal, 0.95 of which
    // rounds to it)
    let (up, down) = (|c: f64| f64::from_bits(c.to_bits() + 1), |c: f64| f64::from_bits(c.to_bits() - 1));
    let mut c = NEAR_LIMIT * limit;
    while c > 0.0 && down(c) / limit >= NEAR_LIMIT {
        c = down(c);
    }
    while c / limit < NEAR_LIMIT {
        c = up(c);
    }
    c
}

#[derive(Debug, Clone, Default)]
struct AxisAcc {
    samples: usize,
    sum_sq: f64,
    max_all: f64,
    t_max_all: f64,
    /// max |e| since the last sample outside the band (the set-point judgement)
    max_after: f64,
    /// time of the first sample after the last one outside the band (`None`: the last sample
    /// was outside)
    settled_at: Option<f64>,
    overshoot: f64,
}

/// The streaming metrics of a run (a [`Recorder`]); [`RunMetrics::finish`] gives the metrics.
#[derive(Debug, Clone)]
pub struct RunMetrics {
    spec: MetricsSpec,
    bands: [f64; 4],
    axes: [AxisAcc; 4],
    /// One accumulator per thruster, in column order.
    thrusters: Vec<ThrusterAcc>,
    /// One accumulator per connection, in fleet order.
    connections: Vec<ConnectionPeaks>,
    roll: f64,
    pitch: f64,
    /// (depth, time, part) of the smallest clearance below the surface
    clearance: Option<(f64, f64, usize)>,
    impulse: f64,
    sum_sq_thrust: f64,
    samples: usize,
    non_finite: Option<String>,
}

impl RunMetrics {
    /// Empty accumulators for `spec`.
    pub fn new(spec: MetricsSpec) -> Self {
        let connections = spec.connections.iter().map(|c| ConnectionPeaks::new(c.rating)).collect();
        let bands = std::array::from_fn(|i| spec.axes[i].tolerance(spec.tolerance));
        let axes = std::array::from_fn(|_| AxisAcc { settled_at: Some(0.0), ..Default::default() });
        let thrusters = spec
            .thrusters
            .iter()
            .map(|t| ThrusterAcc {
                max: t.max,
                min: t.min,
                near_forward: near_threshold(t.max),
                near_reverse: -near_threshold(-t.min),
                peak: 0.0,
                forward: 0.0,
                reverse: 0.0,
                near_limit: 0,
                saturated: 0,
            })
            .collect();
        Self {
            spec,
            bands,
            axes,
            thrusters,
            connections,
            roll: 0.0,
            pitch: 0.0,
            clearance: None,
            impulse: 0.0,
            sum_sq_thrust: 0.0,
            samples: 0,
            non_finite: None,
        }
    }

    /// The spec measured against.
    pub fn spec(&self) -> &MetricsSpec {
        &self.spec
    }

    /// Largest |error| so far on each tracked axis over every sample (m, rad).
    pub fn max_abs_error(&self) -> [f64; 4] {
        std::array::from_fn(|i| self.axes[i].max_all)
    }

    fn note_non_finite(&mut self, what: impl FnOnce() -> String) {
        if self.non_finite.is_none() {
            self.non_finite = Some(what());
        }
    }

    /// The metrics. Errors when a recorded value was not finite (naming the first one and its
    /// time) or when no sample was recorded.
    pub fn finish(&self) -> Result<Metrics, Error> {
        if let Some(w) = &self.non_finite {
            return Err(Error::NonFinite { what: w.clone() });
        }
        if self.samples == 0 {
            return Err(Error::NonFinite { what: "the run recorded no sample to measure".into() });
        }
        let n = self.samples as f64;
        let mut axes = Vec::with_capacity(4);
        for (i, (spec, acc)) in self.spec.axes.iter().zip(&self.axes).enumerate() {
            let travel = spec.travel();
            let tol = self.bands[i];
            let moving = travel > 0.0;
            let after = self.spec.judging == Judging::AfterSettling && moving;
            // judged after settling; an axis that never settles is judged on every sample
            let max_e = if after && acc.settled_at.is_some() { acc.max_after } else { acc.max_all };
            let t_end = spec.segments.iter().map(|s| s.t1).fold(0.0, f64::max);
            axes.push(AxisMetrics {
                axis: spec.axis,
                unit: spec.axis.unit(),
                moving,
                travel,
                tolerance: tol,
                max_abs_error: acc.max_all,
                time_of_max_error: acc.t_max_all,
                max_abs_error_after_settling: if after && acc.settled_at.is_some() {
                    Some(acc.max_after)
                } else {
                    None
                },
                judged_max_error: max_e,
                rms_error: (acc.sum_sq / acc.samples.max(1) as f64).sqrt(),
                max_error_pct_of_travel: if moving { Some(max_e / travel * 100.0) } else { None },
                settling_time: acc.settled_at.map(|s| (s - t_end).max(0.0)),
                overshoot_pct: acc.overshoot.max(0.0),
                within_tolerance: if after { acc.settled_at.is_some() } else { max_e <= tol },
            });
        }
        let thrusters = self
            .spec
            .thrusters
            .iter()
            .enumerate()
            .map(|(i, t)| ThrusterMetrics {
                name: t.name.clone(),
                min: t.min,
                max: t.max,
                peak_abs_thrust: self.thrusters[i].peak,
                peak_forward_thrust: self.thrusters[i].forward,
                peak_reverse_thrust: self.thrusters[i].reverse,
                peak_fraction_of_limit: self.thrusters[i].peak_fraction(),
                near_limit_fraction: self.thrusters[i].near_limit as f64 / n,
                saturated_fraction: self.thrusters[i].saturated as f64 / n,
            })
            .collect();
        let connections = self
            .spec
            .connections
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let acc = &self.connections[i];
                let worst = acc.worst();
                let utilisation = worst.map(|w| w.0);
                let (peak_force, time_of_peak_force) = acc.peak_force();
                let (peak_moment, joint_peak_force, joint_peak_moment) = acc.peak_moment_and_joint();
                ConnectionMetrics {
                    name: c.name.clone(),
                    peak_force,
                    time_of_peak_force,
                    peak_moment,
                    joint_peak_force,
                    joint_peak_moment,
                    rated_force: c.rating.force,
                    rated_moment: c.rating.moment,
                    utilisation,
                    governing_end: worst.map(|w| w.1),
                    time_of_max_utilisation: worst.map(|w| w.2),
                    intact: utilisation.is_none_or(|u| u < 1.0),
                }
            })
            .collect();
        Ok(Metrics {
            axes,
            max_abs_roll_deg: self.roll.to_degrees(),
            max_abs_pitch_deg: self.pitch.to_degrees(),
            thrusters,
            connections,
            control_effort: ControlEffort { thrust_impulse: self.impulse, rms_thrust: (self.sum_sq_thrust / n).sqrt() },
            surface_clearance: match (self.clearance, self.spec.parts.is_empty()) {
                (Some((d, t, p)), false) => Some(SurfaceClearance {
                    min_clearance_m: d,
                    time: t,
                    part: self.spec.parts.get(p).cloned().unwrap_or_else(|| format!("part {p}")),
                }),
                (None, false) => {
                    return Err(Error::Model("a free-surface run recorded no surface clearance".into()));
                }
                _ => None,
            },
        })
    }
}

/// `*acc = max(*acc, x)` for a running maximum that is never NaN: `x` replaces it only when
/// strictly larger, so a NaN `x` (which the recorder also notes as non-finite) leaves it, and of
/// two equal values (`0` and `-0`) the one already kept stays, on every platform (`f64::max`
/// leaves the sign of an equal zero unspecified); a compare and a branch instead of `max` with
/// its NaN fix-up (five SSE2 instructions).
#[inline]
fn raise(acc: &mut f64, x: f64) {
    if x > *acc {
        *acc = x;
    }
}

/// `*acc = min(*acc, x)` for a running minimum that is never NaN (see [`raise`]).
#[inline]
fn lower(acc: &mut f64, x: f64) {
    if x < *acc {
        *acc = x;
    }
}

impl Recorder for RunMetrics {
    fn detail_need(&self) -> DetailNeed {
        // the requirements judge the connection loads; no metric reads the vehicles' records
        if self.spec.connections.is_empty() { DetailNeed::Nothing } else { DetailNeed::ConnectionLoads }
    }

    /// Only a step that may be shallower than the least clearance so far: a deeper one cannot
    /// change it (`record` keeps a clearance only when it is strictly less).
    fn clearance_need(&self) -> ClearanceNeed {
        match self.clearance {
            Some((d, _, _)) => ClearanceNeed::Below(d),
            None => ClearanceNeed::Every,
        }
    }

    fn record(&mut self, r: &StepRecord<'_>) -> Result<(), Error> {
        let t = r.t;
        if let Some(i) = r.state.iter().position(|v| !v.is_finite()) {
            self.note_non_finite(|| format!("state component {i} at t = {t} s"));
        }
        self.samples += 1;
        raise(&mut self.roll, r.state[3].abs());
        raise(&mut self.pitch, r.state[4].abs());
        if let Some((d, p)) = r.clearance
            && self.clearance.is_none_or(|c| d < c.0)
        {
            self.clearance = Some((d, t, p));
        }
        if let Some(c) = r.control {
            for (k, ax) in Axis::ALL.iter().enumerate() {
                let e = c.error[k];
                if !e.is_finite() {
                    self.note_non_finite(|| format!("tracking error of {ax} at t = {t} s"));
                    continue;
                }
                let a = &mut self.axes[k];
                let abs = e.abs();
                a.samples += 1;
                a.sum_sq += e * e;
                if abs > a.max_all || a.samples == 1 {
                    a.max_all = abs;
                    a.t_max_all = t;
                }
                if abs > self.bands[k] {
                    a.settled_at = None;
                    a.max_after = 0.0;
                } else {
                    if a.settled_at.is_none() {
                        a.settled_at = Some(t);
                    }
                    if abs > a.max_after {
                        a.max_after = abs;
                    }
                }
                let x = r.state[ax.eta_index()];
                let segs = &self.spec.axes[k].segments;
                for (j, s) in segs.iter().enumerate() {
                    let d = s.to - s.from;
                    let until = segs.get(j + 1).map(|n| n.t0).unwrap_or(f64::INFINITY);
                    if d != 0.0 && t >= s.t0 && t <= until {
                        raise(&mut a.overshoot, (x - s.to) * d.signum() / d.abs() * 100.0);
                    }
                }
            }
        }
        let mut sum_abs = 0.0;
        let mut sum_sq = 0.0;
        // (a generalized-force driver reports no thrusts: then there is nothing to accumulate)
        if r.thrust.len() > self.thrusters.len() {
            return Err(Error::Model(format!(
                "the record at t = {t} s has {} thrusts for {} thrusters",
                r.thrust.len(),
                self.thrusters.len()
            )));
        }
        if r.saturated.len() < r.thrust.len() {
            return Err(Error::Model(format!(
                "the record at t = {t} s has no saturation flag for thruster {}",
                r.saturated.len()
            )));
        }
        let mut first_non_finite = None;
        for (i, ((f, acc), sat)) in r.thrust.iter().zip(self.thrusters.iter_mut()).zip(r.saturated).enumerate() {
            if !f.is_finite() && first_non_finite.is_none() {
                first_non_finite = Some(i);
            }
            raise(&mut acc.peak, f.abs());
            raise(&mut acc.forward, *f);
            lower(&mut acc.reverse, *f);
            // `f / max >= NEAR_LIMIT` forward or `f / min >= NEAR_LIMIT` reverse, without dividing
            if *f >= acc.near_forward || *f <= acc.near_reverse {
                acc.near_limit += 1;
            }
            if *sat {
                acc.saturated += 1;
            }
            sum_abs += f.abs();
            sum_sq += f * f;
        }
        if let Some(i) = first_non_finite {
            let name = &self.spec.thrusters[i].name;
            let what = format!("thrust of {name} at t = {t} s");
            self.note_non_finite(|| what);
        }
        self.impulse += sum_abs * self.spec.dt;
        self.sum_sq_thrust += sum_sq;
        if !self.spec.connections.is_empty() {
            let Some(d) = r.detail else {
                return Err(Error::Model(format!(
                    "the run gave no connection loads at t = {t} s although the fleet has connections"
                )));
            };
            // (only the first non-finite value of a run is named)
            let mut non_finite = None;
            for (i, ((w, j), acc)) in
                d.connection_loads.iter().zip(d.joint_loads).zip(&mut self.connections).enumerate()
            {
                if !acc.add(t, w, j) && non_finite.is_none() {
                    non_finite = Some(i);
                }
            }
            if let Some(i) = non_finite {
                let what = format!("load of connection {} at t = {t} s", self.spec.connections[i].name);
                self.note_non_finite(|| what);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_extremes_are_max_and_min_keeping_the_first_of_equal_values_and_ignoring_nan() {
        let values = [0.0, -0.0, 1.5, -2.25, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e-300, -1e300];
        for start in [0.0, -0.0, 3.0, -3.0, f64::NEG_INFINITY, f64::INFINITY] {
            for x in values {
                let (mut hi, mut lo) = (start, start);
                raise(&mut hi, x);
                lower(&mut lo, x);
                if x.is_nan() || x == start {
                    // a NaN, or a value equal to the kept one (0 and -0 too), leaves it bit for bit
                    assert_eq!((hi.to_bits(), lo.to_bits()), (start.to_bits(), start.to_bits()), "({start}, {x})");
                } else {
                    assert_eq!((hi, lo), (start.max(x), start.min(x)), "({start}, {x})");
                }
            }
        }
        // the signs of equal zeros, spelled out
        let (mut a, mut b) = (0.0, -0.0);
        raise(&mut a, -0.0);
        lower(&mut b, 0.0);
        assert!(a.is_sign_positive() && b.is_sign_negative());
    }
    use crate::base::math::{Vector6, Vector12};

    fn spec() -> MetricsSpec {
        MetricsSpec {
            axes: Axis::ALL.map(|axis| AxisSpec { axis, segments: vec![], hold_band: 1.0 }),
            tolerance: 0.05,
            judging: Judging::EverySample,
            // asymmetric limits, and one thruster that cannot reverse
            thrusters: vec![
                ThrusterSpec { name: "a.t0".into(), min: -40.0, max: 50.0 },
                ThrusterSpec { name: "a.t1".into(), min: -10.0, max: 20.0 },
                ThrusterSpec { name: "b.t0".into(), min: 0.0, max: 30.0 },
            ],
            connections: vec![],
            attitude_limit_deg: 30.0,
            dt: 0.5,
            parts: vec![],
        }
    }

    fn record<'a>(
        t: f64,
        x: &'a Vector12,
        tau: &'a Vector6,
        thrust: &'a [f64],
        saturated: &'a [bool],
    ) -> StepRecord<'a> {
        StepRecord {
            step: 0,
            t,
            state: x,
            tau,
            thrust,
            saturated,
            control: None,
            detail: None,
            clearance: None,
            water: Default::default(),
            navigation: None,
            measurements: &[],
        }
    }

    #[test]
    fn the_near_limit_threshold_is_the_quotients_test_and_the_peak_fraction_the_largest_quotient() {
        // limits of every scale (subnormal to huge) and none; thrusts at and next to each
        // threshold, at random, and the non-finite ones
        let mut rng = crate::base::test_lcg::Lcg::new(0x2545_F491_4F6C_DD1D_u64);
        let mut unit = || rng.unit();
        let mut limits = vec![1.0, 50.0, 508.03, 1e-310, 5e-324, 1e300, f64::MAX, f64::MIN_POSITIVE];
        limits.extend((0..200).map(|_| 10f64.powf(12.0 * unit() - 6.0)));
        let (mut near, mut tested) = (0, 0);
        for (k, &max) in limits.iter().enumerate() {
            // asymmetric: the reverse limit another scale, or none (0) or unbounded
            let min = match k % 7 {
                0 => 0.0,
                1 => f64::NEG_INFINITY,
                _ => -max * (0.2 + 2.0 * unit()),
            };
            let mut acc = ThrusterAcc {
                max,
                min,
                near_forward: near_threshold(max),
                near_reverse: -near_threshold(-min),
                peak: 0.0,
                forward: 0.0,
                reverse: 0.0,
                near_limit: 0,
                saturated: 0,
            };
            let mut fraction: f64 = 0.0;
            let mut thrusts = vec![0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
            for t in [acc.near_forward, acc.near_reverse].into_iter().filter(|t| t.is_finite()) {
                // the threshold and both its neighbours
                thrusts.extend([t, f64::from_bits(t.to_bits() + 1), f64::from_bits(t.to_bits() - 1)]);
            }
            thrusts.extend((0..200).map(|_| max * (2.4 * unit() - 1.2)));
            thrusts.extend((0..50).map(|_| max * (0.94 + 0.02 * unit())));
            for f in thrusts {
                let frac = if f > 0.0 && max > 0.0 {
                    f / max
                } else if f < 0.0 && min < 0.0 {
                    f / min
                } else {
                    0.0
                };
                let by_quotient = frac >= NEAR_LIMIT;
                assert_eq!(f >= acc.near_forward || f <= acc.near_reverse, by_quotient, "limits [{min}, {max}], f {f}");
                near += usize::from(by_quotient);
                tested += 1;
                if frac > fraction {
                    fraction = frac;
                }
                raise(&mut acc.forward, f);
                lower(&mut acc.reverse, f);
                assert_eq!(acc.peak_fraction().to_bits(), fraction.to_bits(), "limits [{min}, {max}] after f {f}");
            }
        }
        assert!(near > 1000 && tested > 50_000, "{near} of {tested} near");
    }

    #[test]
    fn each_thruster_keeps_its_own_peaks_fractions_and_counts() {
        let mut m = RunMetrics::new(spec());
        let (x, tau) = (Vector12::zeros(), Vector6::zeros());
        let steps: [([f64; 3], [bool; 3]); 4] = [
            ([49.0, -9.5, 0.0], [false, false, false]),
            ([-30.0, 19.0, -5.0], [false, true, false]),
            ([10.0, -2.0, 28.5], [true, true, false]),
            ([0.0, 0.0, 3.0], [false, false, false]),
        ];
        for (k, (f, s)) in steps.iter().enumerate() {
            m.record(&record(k as f64, &x, &tau, f, s)).unwrap();
        }
        let th = m.finish().unwrap().thrusters;
        let got: Vec<[f64; 6]> = th
            .iter()
            .map(|t| {
                [
                    t.peak_abs_thrust,
                    t.peak_forward_thrust,
                    t.peak_reverse_thrust,
                    t.peak_fraction_of_limit,
                    t.near_limit_fraction,
                    t.saturated_fraction,
                ]
            })
            .collect();
        assert_eq!(
            got,
            vec![
                // 49/50 near the limit once; -30/-40 = 0.75; saturated once
                [49.0, 49.0, -30.0, 49.0 / 50.0, 0.25, 0.25],
                // -9.5/-10 and 19/20 both at 0.95: near the limit twice
                [19.0, 19.0, -9.5, 0.95, 0.5, 0.5],
                // no reverse limit: -5 N counts as no fraction
                [28.5, 28.5, -5.0, 0.95, 0.25, 0.0],
            ]
        );
        assert_eq!(th.iter().map(|t| t.name.as_str()).collect::<Vec<_>>(), ["a.t0", "a.t1", "b.t0"]);
        // the impulse sums |f| dt over every thruster and step
        let impulse: f64 = steps.iter().flat_map(|(f, _)| f.iter()).map(|f| f.abs()).sum::<f64>() * 0.5;
        assert!((m.impulse - impulse).abs() < 1e-12, "{} != {impulse}", m.impulse);
    }

    #[test]
    fn a_record_without_a_flag_or_with_too_many_thrusts_or_a_bad_thrust_is_refused() {
        let (x, tau) = (Vector12::zeros(), Vector6::zeros());
        let mut m = RunMetrics::new(spec());
        let e = m.record(&record(1.5, &x, &tau, &[1.0, 2.0, 3.0], &[false, false])).unwrap_err().to_string();
        assert!(e.contains("t = 1.5 s has no saturation flag for thruster 2"), "{e}");
        let e = m.record(&record(2.0, &x, &tau, &[1.0; 4], &[false; 4])).unwrap_err().to_string();
        assert!(e.contains("t = 2 s has 4 thrusts for 3 thrusters"), "{e}");
        // a generalized-force driver reports no thrusts at all
        m.record(&record(2.5, &x, &tau, &[], &[])).unwrap();
        // the first non-finite thrust is the one named
        m.record(&record(3.0, &x, &tau, &[1.0, f64::NAN, f64::INFINITY], &[false; 3])).unwrap();
        let e = m.finish().unwrap_err().to_string();
        assert!(e.contains("thrust of a.t1 at t = 3 s"), "{e}");
    }
}
