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
    /// The display name of what it happened to: the thruster (thruster events) or the vehicle
    /// (link events).
    pub subject: String,
}

impl NamedEvent {
    /// Name the subject of `e` from the thruster column names and the vehicle names.
    pub fn new(e: &RunEvent, thrusters: &[String], vehicles: &[String]) -> Self {
        let (names, i, what) = match e.kind {
            EventKind::ThrusterFailed { thruster } | EventKind::AllocationReconfigured { thruster } => {
                (thrusters, thruster, "thruster column")
            }
            EventKind::CommandLinkLost { vehicle } | EventKind::CommandLinkRestored { vehicle } => {
                (vehicles, vehicle, "vehicle")
            }
        };
        // an event names an index of the same fleet whose names are given: it is in range
        let subject = match names.get(i) {
            Some(n) => n.clone(),
            None => format!("{what} {i}"),
        };
        Self { time: e.time, kind: e.kind, subject }
    }

    /// The event in words.
    pub fn describe(&self) -> String {
        match self.kind {
            EventKind::ThrusterFailed { .. } => format!("thruster {} failed", self.subject),
            EventKind::AllocationReconfigured { .. } => format!("allocation reconfigured without {}", self.subject),
            EventKind::CommandLinkLost { .. } => {
                format!("command link to {} timed out: its thrusters stopped (safe state)", self.subject)
            }
            EventKind::CommandLinkRestored { .. } => format!("command link to {} restored", self.subject),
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
    /// The water: current model, sea state, seabed, and what the run met at `O`.
    pub environment: EnvironmentSummary,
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

/// The water of a run, as `summary.json` reports it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EnvironmentSummary {
    /// One line: the current model, the sea state and the seabed depth.
    pub description: String,
    /// Seabed depth below the still surface, m.
    pub water_depth: f64,
    /// The sea state, if the surface is not calm.
    pub waves: Option<SeaSummary>,
    /// What the run met at `O`.
    pub at_origin: WaterStats,
}

/// The sea state of a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SeaSummary {
    /// `jonswap`, `pierson_moskowitz` or `regular`.
    pub spectrum: &'static str,
    /// Significant wave height `Hs` (regular: the wave height), m.
    pub hs: f64,
    /// Peak period `Tp` (regular: the period), s.
    pub tp: f64,
    /// JONSWAP peak enhancement (JONSWAP only).
    pub gamma: Option<f64>,
    /// Direction toward which the waves travel, deg from north.
    pub direction_deg: f64,
    /// `cos^2s` spreading exponent `s` (0: long-crested).
    pub spreading: f64,
    /// Number of components.
    pub components: usize,
    /// Seed of the random phases.
    pub seed: u64,
    /// `4 sqrt(m0)` of the discrete components, m: the realised `Hs` of the sea the run sees (for a
    /// regular wave `sqrt(2)` times its height: the `Hs` of an irregular sea of equal variance).
    pub discrete_hs: f64,
    /// Shortest component wavelength, m (Morison's validity: parts small against it).
    pub shortest_wavelength: f64,
}

/// Statistics of the water at `O` over the recorded steps.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct WaterStats {
    /// Largest current speed at `O`, m/s.
    pub max_current_speed: f64,
    /// Mean current at `O`, NED, m/s.
    pub mean_current: [f64; 3],
    /// Highest and lowest surface elevation above `O`, m (positive up).
    pub elevation_max: f64,
    /// Lowest surface elevation above `O`, m.
    pub elevation_min: f64,
    /// Standard deviation of the elevation above `O`, m (`Hs / 4` for a long record).
    pub elevation_std: f64,
    #[serde(skip)]
    n: usize,
    #[serde(skip)]
    sum: [f64; 4],
    #[serde(skip)]
    sum_sq: f64,
}

impl WaterStats {
    /// Add one step's water at `O`.
    pub fn add(&mut self, w: &crate::record::WaterAtO) {
        if self.n == 0 {
            self.elevation_max = w.elevation;
            self.elevation_min = w.elevation;
        }
        self.n += 1;
        self.max_current_speed = self.max_current_speed.max(w.current.norm());
        self.elevation_max = self.elevation_max.max(w.elevation);
        self.elevation_min = self.elevation_min.min(w.elevation);
        for k in 0..3 {
            self.sum[k] += w.current[k];
        }
        self.sum[3] += w.elevation;
        self.sum_sq += w.elevation * w.elevation;
        let n = self.n as f64;
        self.mean_current = [self.sum[0] / n, self.sum[1] / n, self.sum[2] / n];
        let mean = self.sum[3] / n;
        self.elevation_std = (self.sum_sq / n - mean * mean).max(0.0).sqrt();
    }
}

impl EnvironmentSummary {
    /// The summary of `env`, with what the run met at `O`.
    pub fn new(env: &crate::environment::Environment, at_origin: &WaterStats) -> Self {
        use crate::environment::waves::Spectrum;
        let waves = env.waves().map(|w| {
            let s = w.spec();
            let (spectrum, hs, tp, gamma) = match s.spectrum {
                Spectrum::Jonswap { hs, tp, gamma } => ("jonswap", hs, tp, Some(gamma)),
                Spectrum::PiersonMoskowitz { hs, tp } => ("pierson_moskowitz", hs, tp, None),
                Spectrum::Regular { height, period } => ("regular", height, period, None),
            };
            SeaSummary {
                spectrum,
                hs,
                tp,
                gamma,
                direction_deg: s.direction.to_degrees(),
                spreading: s.spreading,
                components: w.components().len(),
                seed: s.seed,
                discrete_hs: 4.0 * w.discrete_m0().sqrt(),
                shortest_wavelength: w.shortest_wavelength(),
            }
        });
        Self { description: env.describe(), water_depth: env.water_depth(), waves, at_origin: *at_origin }
    }
}
