//! The paper's three requirements (section 6), judged from the metrics of a run, as typed
//! records that serialize to `summary.json`.

use serde::Serialize;

use crate::analysis::metrics::{Judging, Metrics, MetricsSpec};
use crate::base::dof::Axis;

/// The verdict of the tracking requirement on one axis.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct AxisVerdict {
    /// The axis.
    pub axis: Axis,
    /// Whether its desired value moves.
    pub moving: bool,
    /// Whether it stayed within its band.
    pub pass: bool,
    /// The |e| the verdict judges (m or rad): [`Self::max_abs_error_after_settling`] for a
    /// set-point run whose axis settles, else [`Self::max_abs_error`].
    pub judged_max_error: f64,
    /// Largest |e| over every sample of the run (m or rad).
    pub max_abs_error: f64,
    /// Largest |e| after the axis entered its band for good (m or rad; set-point runs only).
    pub max_abs_error_after_settling: Option<f64>,
    /// Band half-width (m or rad).
    pub tolerance: f64,
    /// `judged_max_error` as % of the travel (null when not moving).
    pub pct_of_travel: Option<f64>,
    /// Time of [`Self::max_abs_error`], s.
    pub time_of_max_error: f64,
    /// Time after the end of the motion at which the error enters the band for good, s.
    pub settling_time: Option<f64>,
}

/// Requirement 2: tracking within the tolerance (the paper's +-5%).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TrackingRequirement {
    /// Every axis within its band (and at least one axis moves).
    pub pass: bool,
    /// The band as a fraction of each moving axis's travel (0.05 in the paper).
    pub tolerance_fraction: f64,
    /// What is checked, in words (with the fraction as a percentage).
    pub definition: String,
    /// Per tracked axis.
    pub axes: Vec<AxisVerdict>,
}

impl TrackingRequirement {
    /// The verdict of `axis`.
    pub fn axis(&self, axis: Axis) -> &AxisVerdict {
        &self.axes[axis.index()]
    }
}

/// The verdict on one connection.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ConnectionVerdict {
    /// Display name.
    pub name: String,
    /// Below both ratings.
    pub pass: bool,
    /// Peak |F|, N.
    #[serde(rename = "peak_force_N")]
    pub peak_force: f64,
    /// Rated |F|, N.
    #[serde(rename = "rated_force_N")]
    pub rated_force: Option<f64>,
    /// Peak |M|, N m.
    #[serde(rename = "peak_moment_Nm")]
    pub peak_moment: f64,
    /// Rated |M|, N m.
    #[serde(rename = "rated_moment_Nm")]
    pub rated_moment: Option<f64>,
    /// Peak |F| at the vehicle-side joint, N.
    #[serde(rename = "joint_peak_force_N")]
    pub joint_peak_force: f64,
    /// Peak |M| at the vehicle-side joint, N m.
    #[serde(rename = "joint_peak_moment_Nm")]
    pub joint_peak_moment: f64,
    /// Largest `|F|/F_r + |M|/M_r` over the run and both ends.
    pub utilisation: Option<f64>,
    /// The end where it occurred.
    pub governing_end: Option<crate::analysis::metrics::ArmEnd>,
}

/// Requirement 1: every connection intact.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ConnectionRequirement {
    /// Every connection below its ratings.
    pub pass: bool,
    /// What is checked, in words.
    pub definition: String,
    /// Per connection.
    pub connections: Vec<ConnectionVerdict>,
}

/// Attitude stability (max |roll|, |pitch| below a limit).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct AttitudeRequirement {
    /// Both peaks below the limit.
    pub pass: bool,
    /// Largest |roll|, deg.
    pub max_abs_roll_deg: f64,
    /// Largest |pitch|, deg.
    pub max_abs_pitch_deg: f64,
    /// The limit, deg.
    pub limit_deg: f64,
}

/// The body stays under water: every part's highest point below the free surface at every sample
/// (the paper's "deeply submerged" assumption, checked).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SubmergedRequirement {
    /// Clearance above 0 throughout.
    pub pass: bool,
    /// Smallest depth of the highest point of any part below the surface, m.
    pub min_clearance_m: f64,
    /// When, s.
    pub time: f64,
    /// Which part.
    pub part: String,
}

/// The requirements of a closed-loop run.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Requirements {
    /// Tracking within the tolerance on every axis.
    pub tracking_within_tolerance: TrackingRequirement,
    /// Every connection intact.
    pub connection_intact: ConnectionRequirement,
    /// Attitude stable.
    pub attitude_stable: AttitudeRequirement,
    /// Submerged throughout (runs with a free surface).
    pub submerged: Option<SubmergedRequirement>,
}

impl Requirements {
    /// Judge the metrics `m` of a run measured against `spec` (its band fraction, how the error
    /// is judged, its attitude limit).
    pub fn judge(m: &Metrics, spec: &MetricsSpec) -> Self {
        let (tolerance, judging, attitude_limit_deg) = (spec.tolerance, spec.judging, spec.attitude_limit_deg);
        let pct = tolerance * 100.0;
        let axes: Vec<AxisVerdict> = m
            .axes
            .iter()
            .map(|a| AxisVerdict {
                axis: a.axis,
                moving: a.moving,
                pass: a.within_tolerance,
                judged_max_error: a.judged_max_error,
                max_abs_error: a.max_abs_error,
                max_abs_error_after_settling: a.max_abs_error_after_settling,
                tolerance: a.tolerance,
                pct_of_travel: a.max_error_pct_of_travel,
                time_of_max_error: a.time_of_max_error,
                settling_time: a.settling_time,
            })
            .collect();
        let tracking_pass = axes.iter().any(|a| a.moving) && axes.iter().all(|a| a.pass);
        let definition = match judging {
            Judging::AfterSettling => format!(
                "every moving axis settles into {pct}% of its step before the end and stays; every other axis holds within its hold band at every sample"
            ),
            Judging::EverySample => format!(
                "|e| <= {pct}% of the largest single-segment travel of the axis at every sample on every moving axis; every other axis holds within its hold band"
            ),
        };
        let connections: Vec<ConnectionVerdict> = m
            .connections
            .iter()
            .map(|c| ConnectionVerdict {
                name: c.name.clone(),
                pass: c.intact,
                peak_force: c.peak_force,
                rated_force: c.rated_force,
                peak_moment: c.peak_moment,
                rated_moment: c.rated_moment,
                joint_peak_force: c.joint_peak_force,
                joint_peak_moment: c.joint_peak_moment,
                utilisation: c.utilisation,
                governing_end: c.governing_end,
            })
            .collect();
        let (roll, pitch) = (m.max_abs_roll_deg, m.max_abs_pitch_deg);
        Self {
            tracking_within_tolerance: TrackingRequirement {
                pass: tracking_pass,
                tolerance_fraction: tolerance,
                definition,
                axes,
            },
            connection_intact: ConnectionRequirement {
                pass: connections.iter().all(|c| c.pass),
                definition: "at both ends of each manipulator (payload-side root, vehicle-side joint) and at every sample, |F|/F_rated + |M|/M_rated < 1".into(),
                connections,
            },
            attitude_stable: AttitudeRequirement {
                pass: roll < attitude_limit_deg && pitch < attitude_limit_deg,
                max_abs_roll_deg: roll,
                max_abs_pitch_deg: pitch,
                limit_deg: attitude_limit_deg,
            },
            submerged: m.surface_clearance.as_ref().map(|c| SubmergedRequirement {
                pass: c.min_clearance_m > 0.0,
                min_clearance_m: c.min_clearance_m,
                time: c.time,
                part: c.part.clone(),
            }),
        }
    }

    /// Every requirement met.
    pub fn all_met(&self) -> bool {
        self.tracking_within_tolerance.pass
            && self.connection_intact.pass
            && self.attitude_stable.pass
            && self.submerged.as_ref().is_none_or(|s| s.pass)
    }

    /// `(name, pass)` of each requirement, in the order of the paper.
    pub fn verdicts(&self) -> Vec<(&'static str, bool)> {
        let mut v = vec![
            ("connection_intact", self.connection_intact.pass),
            ("tracking_within_tolerance", self.tracking_within_tolerance.pass),
            ("attitude_stable", self.attitude_stable.pass),
        ];
        if let Some(s) = &self.submerged {
            v.push(("submerged", s.pass));
        }
        v
    }
}
