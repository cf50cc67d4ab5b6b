//! `summary.json` as a typed record: [`RunSummary`] is serialized, never parsed back.

use serde::Serialize;

use crate::analysis::bang_bang::SurgeBound;
use crate::analysis::feasibility::MissionFeasibility;
use crate::analysis::{Metrics, Requirements};
use crate::base::math::Vector12;
use crate::control::Feedforward;
use crate::model::perturbation::Perturbation;
use crate::propulsion::AllocationMethod;
use crate::record::{EventKind, RunEvent};
use crate::scenario::ReferenceKind;

/// How the run was driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunMode {
    /// A constant generalized force.
    OpenLoop,
    /// Constant thruster commands.
    OpenLoopThrusters,
    /// The centralized controller.
    ClosedLoop,
}

/// The state at the end of the run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FinalState {
    /// Time, s.
    pub t: f64,
    /// North, m.
    pub x: f64,
    /// East, m.
    pub y: f64,
    /// Down, m.
    pub z: f64,
    /// Roll, rad.
    pub phi: f64,
    /// Pitch, rad.
    pub theta: f64,
    /// Yaw, rad.
    pub psi: f64,
    /// Surge, m/s.
    pub u: f64,
    /// Sway, m/s.
    pub v: f64,
    /// Heave, m/s.
    pub w: f64,
    /// Roll rate, rad/s.
    pub p: f64,
    /// Pitch rate, rad/s.
    pub q: f64,
    /// Yaw rate, rad/s.
    pub r: f64,
}

impl FinalState {
    /// From time and state `[eta; nu]`.
    pub fn new(t: f64, x: &Vector12) -> Self {
        Self {
            t,
            x: x[0],
            y: x[1],
            z: x[2],
            phi: x[3],
            theta: x[4],
            psi: x[5],
            u: x[6],
            v: x[7],
            w: x[8],
            p: x[9],
            q: x[10],
            r: x[11],
        }
    }
}

/// An event with the display name of the thruster it concerns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NamedEvent {
    /// Time, s.
    pub time: f64,
    /// What happened, by index.
    #[serde(flatten)]
    pub kind: EventKind,
    /// The thruster's display name.
    pub thruster_name: String,
}

impl NamedEvent {
    /// Name the thruster of `e` from the column names `names`.
    pub fn new(e: &RunEvent, names: &[String]) -> Self {
        let i = match e.kind {
            EventKind::ThrusterFailed { thruster } | EventKind::AllocationReconfigured { thruster } => thruster,
        };
        // an event names a column of the same T_a whose names are given: the index is in range
        let thruster_name = match names.get(i) {
            Some(n) => n.clone(),
            None => format!("thruster column {i}"),
        };
        Self { time: e.time, kind: e.kind, thruster_name }
    }

    /// The event in words.
    pub fn describe(&self) -> String {
        match self.kind {
            EventKind::ThrusterFailed { .. } => format!("thruster {} failed", self.thruster_name),
            EventKind::AllocationReconfigured { .. } => {
                format!("allocation reconfigured without {}", self.thruster_name)
            }
        }
    }
}

/// How much of an axis's band a thruster failure cost.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FailureImpact {
    /// The axis.
    pub axis: crate::base::dof::Axis,
    /// Largest |e| without the failures.
    pub max_abs_error_without_failure: f64,
    /// Largest |e| with them.
    pub max_abs_error_with_failure: f64,
    /// The band.
    pub tolerance: f64,
    /// % of the band used without the failures.
    pub tolerance_used_pct_without_failure: f64,
    /// % used with them.
    pub tolerance_used_pct_with_failure: f64,
    /// The difference, % of the band.
    pub tolerance_lost_pct: f64,
}

/// What a closed-loop run adds to the summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ClosedLoopSummary {
    /// Trajectory or set point.
    pub reference: ReferenceKind,
    /// Allocation method.
    pub allocation: AllocationMethod,
    /// Feedforward switches.
    pub feedforward: Feedforward,
    /// The current the controller's model feedforward assumed, NED, m/s (`current_estimate`;
    /// the plant feels the scenario's current).
    pub current_assumed_by_controller: [f64; 3],
    /// The mission's demand against the thrusters, before the run.
    pub feasibility: Option<MissionFeasibility>,
    /// The bang-bang bounds of a set-point run's surge step: with the bollard thrust and with
    /// the thrust available at each speed.
    pub bang_bang_surge: Option<SurgeBound>,
    /// The paper's requirements.
    pub requirements: Requirements,
    /// Every requirement met.
    pub all_requirements_met: bool,
    /// Per-axis, per-thruster and per-connection metrics of the run.
    pub metrics: Metrics,
    /// Events (thruster failures).
    pub events: Vec<NamedEvent>,
    /// Band cost of the scheduled thruster failures (runs with failures).
    pub failure_impact: Option<Vec<FailureImpact>>,
    /// The plant perturbation of a robustness run.
    pub perturbation: Option<Perturbation>,
}

/// The summary of one run (`summary.json`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// Scenario description.
    pub description: Option<String>,
    /// Where the scenario came from.
    pub source: String,
    /// Program version, build commit, scenario hash and run time.
    pub provenance: crate::app::provenance::Provenance,
    /// Implausible values the scenario was accepted with (`file: key k: reason`, "did you mean
    /// degrees?"), as printed on stderr.
    pub warnings: Vec<String>,
    /// Duration, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    /// Number of steps.
    pub steps: usize,
    /// Mass of the combined body, kg.
    pub mass: f64,
    /// How it was driven.
    pub mode: RunMode,
    /// The closed-loop results.
    #[serde(flatten)]
    pub closed_loop: Option<ClosedLoopSummary>,
    /// The final state.
    #[serde(rename = "final")]
    pub final_state: FinalState,
}

impl RunSummary {
    /// `Some(all met)` for a closed-loop run, `None` otherwise.
    pub fn requirements_pass(&self) -> Option<bool> {
        self.closed_loop.as_ref().map(|c| c.all_requirements_met)
    }
}
