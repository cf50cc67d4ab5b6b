//! `summary.json` as a typed record: [`RunSummary`] is serialized, never parsed back.

use serde::Serialize;

use crate::analysis::NavigationErrorStats;
use crate::analysis::bang_bang::SurgeBound;
use crate::analysis::feasibility::MissionFeasibility;
use crate::analysis::navigation_metrics::STATE_NAMES;
use crate::analysis::{Metrics, Requirements};
use crate::base::error::Error;
use crate::base::math::Vector12;
use crate::comms::{CommunicationSettings, LinkPreset, LinkStats};
use crate::control::Feedforward;
use crate::model::perturbation::Perturbation;
use crate::navigation::ekf::EkfCounters;
use crate::navigation::{NavigationMode, NavigationSettings, SensorKind, SensorSpec};
use crate::propulsion::AllocationMethod;
use crate::record::{EventKind, RunEvent};
use crate::scenario::ReferenceKind;
use crate::sim::{ChannelPayload, ChannelReport, NavigationReport};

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
    /// Navigation and communication of a closed-loop run: settings, estimation error, the EKF's
    /// counters and every link channel (`null` for runs that report none).
    pub navigation: Option<NavigationSummary>,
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

/// A sensor as `summary.json` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorSummary {
    /// `depth`, `ahrs`, `dvl`, `usbl` or `gnss`.
    pub kind: SensorKind,
    /// Instance among the sensors of that kind on the vehicle (0 first).
    pub instance: usize,
    /// Sample rate, Hz.
    pub rate_hz: f64,
}

/// The sensors of one vehicle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleSensors {
    /// Vehicle display name.
    pub vehicle: String,
    /// Its sensors in suite order.
    pub sensors: Vec<SensorSummary>,
}

/// The link of a run as `summary.json` reports it (every channel uses this spec).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinkSummary {
    /// The preset the spec started from.
    pub preset: LinkPreset,
    /// Fixed delay, s.
    pub latency: f64,
    /// Mean (= standard deviation) of the exponential extra delay, s.
    pub jitter: f64,
    /// Probability that a message is lost.
    pub loss: f64,
    /// Most messages per second, Hz (`null`: no limit).
    pub rate_hz: Option<f64>,
    /// Silence after which the link counts as lost, s (`null`: never).
    pub timeout: Option<f64>,
    /// Seed of the link's random draws.
    pub seed: u64,
}

impl LinkSummary {
    /// From the scenario's communication settings.
    pub fn new(comm: &CommunicationSettings) -> Self {
        let s = &comm.spec;
        Self {
            preset: comm.preset,
            latency: s.latency,
            jitter: s.jitter,
            loss: s.loss,
            rate_hz: s.rate.is_finite().then_some(s.rate),
            timeout: s.timeout.is_finite().then_some(s.timeout),
            seed: s.seed,
        }
    }

    /// One line: `acoustic (latency 1.00667 s, jitter 0.2 s, loss 15%, rate 0.5 Hz, timeout 10 s)`.
    pub fn describe(&self) -> String {
        let rate = self.rate_hz.map_or("unlimited rate".to_string(), |r| format!("rate {r} Hz"));
        let timeout = self.timeout.map_or("no timeout".to_string(), |t| format!("timeout {t} s"));
        format!(
            "{} (latency {} s, jitter {} s, loss {}%, {rate}, {timeout})",
            self.preset.name(),
            self.latency,
            self.jitter,
            self.loss * 100.0
        )
    }
}

/// One link channel and what it did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelSummary {
    /// `V2 -> V1 dvl[0]` (sensor data to the master) or `V1 -> V2 commands`.
    pub channel: String,
    /// Messages handed to the link.
    pub offered: u64,
    /// Messages that reached the receiver.
    pub delivered: u64,
    /// Messages the channel lost.
    pub lost: u64,
    /// Largest delay of a delivered message, s (`null`: none delivered).
    pub max_latency: Option<f64>,
    /// Mean delay of the delivered messages, s (`null`: none delivered).
    pub mean_latency: Option<f64>,
    /// Every counter of the channel.
    pub stats: LinkStats,
}

/// The estimation error of one state component.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisErrorSummary {
    /// Unit of the error.
    pub unit: &'static str,
    /// RMS of `x_hat - x`.
    pub rms: f64,
    /// Largest `|x_hat - x|`.
    pub max: f64,
    /// Time of the largest, s.
    pub time_of_max: f64,
    /// Fraction of steps with `|e| <= 3 sigma`.
    pub within_3_sigma: f64,
}

/// The estimation error per state component, serialized as an object keyed `x .. r` in state
/// order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateErrors(pub [AxisErrorSummary; 12]);

impl Serialize for StateErrors {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(12))?;
        for (name, e) in STATE_NAMES.iter().zip(self.0.iter()) {
            m.serialize_entry(name, e)?;
        }
        m.end()
    }
}

/// The NEES of an EKF run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NeesSummary {
    /// Mean NEES (12 for a consistent filter).
    pub mean: f64,
    /// Largest NEES.
    pub max: f64,
    /// Fraction of steps inside the two-sided 95% chi-square interval (0.95 for a consistent
    /// filter).
    pub inside_95: f64,
    /// That interval for 12 degrees of freedom, `[4.404, 23.337]`.
    pub bounds_95: [f64; 2],
    /// Steps measured.
    pub steps: u64,
}

/// Navigation and communication of a closed-loop run, as `summary.json` reports it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NavigationSummary {
    /// `truth` or `ekf`.
    pub mode: NavigationMode,
    /// Seed of the sensor streams.
    pub seed: u64,
    /// The sensors of each vehicle (fleet order).
    pub sensors: Vec<VehicleSensors>,
    /// The link between the master and the other vehicles.
    pub link: LinkSummary,
    /// The vehicle that runs the controller and the filter.
    pub master: String,
    /// Estimation error `x_hat - x` per state component (EKF runs).
    pub error: Option<StateErrors>,
    /// NEES statistics (EKF runs).
    pub nees: Option<NeesSummary>,
    /// The filter's counters (EKF runs).
    pub ekf: Option<EkfCounters>,
    /// Every link channel.
    pub channels: Vec<ChannelSummary>,
    /// Measurements the sensors took.
    pub measurements_taken: u64,
    /// Measurements that reached the filter.
    pub measurements_delivered: u64,
    /// Seconds during which some vehicle's thrusters were in the safe state (summed over
    /// vehicles).
    pub safe_state_time: f64,
}

/// The sample rate of a sensor spec, Hz.
pub fn sensor_rate(spec: &SensorSpec) -> f64 {
    match spec {
        SensorSpec::Depth(s) => s.rate_hz,
        SensorSpec::Ahrs(s) => s.rate_hz,
        SensorSpec::Dvl(s) => s.rate_hz,
        SensorSpec::Usbl(s) => s.rate_hz,
        SensorSpec::Gnss(s) => s.rate_hz,
    }
}

/// The sensors of every vehicle with instance numbers; an error when `settings` has sensors for
/// a different number of vehicles than `vehicle_names`.
pub fn vehicle_sensors(settings: &NavigationSettings, vehicle_names: &[String]) -> Result<Vec<VehicleSensors>, Error> {
    if settings.sensors.len() != vehicle_names.len() {
        return Err(Error::Model(format!(
            "navigation settings list sensors for {} vehicles, the fleet has {}",
            settings.sensors.len(),
            vehicle_names.len()
        )));
    }
    Ok(settings
        .sensors
        .iter()
        .zip(vehicle_names)
        .map(|(specs, name)| {
            let sensors = specs
                .iter()
                .enumerate()
                .map(|(k, spec)| SensorSummary {
                    kind: spec.kind(),
                    instance: specs[..k].iter().filter(|o| o.kind() == spec.kind()).count(),
                    rate_hz: sensor_rate(spec),
                })
                .collect();
            VehicleSensors { vehicle: name.clone(), sensors }
        })
        .collect())
}

/// The display name of a channel: `V2 -> V1 dvl[0]` or `V1 -> V2 commands`; an error when a
/// vehicle index is outside `vehicle_names`.
pub fn channel_name(c: &ChannelReport, vehicle_names: &[String]) -> Result<String, Error> {
    let name = |i: usize| {
        vehicle_names.get(i).ok_or_else(|| {
            Error::Model(format!("a link channel names vehicle {i}; the fleet has {}", vehicle_names.len()))
        })
    };
    let what = match c.payload {
        ChannelPayload::Sensor { sensor, instance } => format!("{}[{instance}]", sensor.name()),
        ChannelPayload::Commands => "commands".to_string(),
    };
    Ok(format!("{} -> {} {what}", name(c.from)?, name(c.to)?))
}

impl NavigationSummary {
    /// The summary of a run with `settings` and `comm`, the error statistics `stats` (EKF runs)
    /// and the driver's `report`, vehicles named by `vehicle_names` (fleet order). Errors when
    /// an index (master, channel end) or the number of sensor lists does not match the names.
    pub fn new(
        settings: &NavigationSettings,
        comm: &CommunicationSettings,
        stats: Option<&NavigationErrorStats>,
        report: &NavigationReport,
        vehicle_names: &[String],
    ) -> Result<Self, Error> {
        let master = vehicle_names
            .get(comm.master)
            .ok_or_else(|| {
                Error::Model(format!("the master is vehicle {}; the fleet has {}", comm.master, vehicle_names.len()))
            })?
            .clone();
        let channels = report
            .channels
            .iter()
            .map(|c| {
                Ok(ChannelSummary {
                    channel: channel_name(c, vehicle_names)?,
                    offered: c.stats.offered,
                    delivered: c.stats.delivered,
                    lost: c.stats.lost,
                    max_latency: c.stats.max_latency,
                    mean_latency: c.stats.mean_latency,
                    stats: c.stats,
                })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let error = stats.map(|s| {
            StateErrors(s.components.map(|c| AxisErrorSummary {
                unit: c.unit,
                rms: c.rms,
                max: c.max_abs,
                time_of_max: c.time_of_max,
                within_3_sigma: c.within_3_sigma,
            }))
        });
        let nees = stats.map(|s| NeesSummary {
            mean: s.nees.mean,
            max: s.nees.max,
            inside_95: s.nees.inside_95,
            bounds_95: [s.nees.lower_95, s.nees.upper_95],
            steps: s.steps,
        });
        Ok(Self {
            mode: settings.mode,
            seed: settings.seed,
            sensors: vehicle_sensors(settings, vehicle_names)?,
            link: LinkSummary::new(comm),
            master,
            error,
            nees,
            ekf: report.ekf,
            channels,
            measurements_taken: report.measurements_taken,
            measurements_delivered: report.measurements_delivered,
            safe_state_time: report.safe_state_time,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::navigation_metrics::{ComponentError, NeesStats};
    use crate::comms::LinkSpec;

    fn names() -> Vec<String> {
        vec!["V1".into(), "V2".into()]
    }

    fn report() -> NavigationReport {
        let stats = LinkStats {
            offered: 10,
            sent: 10,
            delivered: 8,
            lost: 2,
            max_latency: Some(1.5),
            mean_latency: Some(1.1),
            ..LinkStats::default()
        };
        NavigationReport {
            mode: NavigationMode::Ekf,
            ekf: Some(EkfCounters { predictions: 100, ..EkfCounters::default() }),
            channels: vec![
                ChannelReport {
                    from: 1,
                    to: 0,
                    payload: ChannelPayload::Sensor { sensor: SensorKind::Dvl, instance: 0 },
                    stats,
                },
                ChannelReport { from: 0, to: 1, payload: ChannelPayload::Commands, stats },
            ],
            measurements_taken: 50,
            measurements_delivered: 45,
            safe_state_time: 0.5,
        }
    }

    #[test]
    fn navigation_summary_names_channels_and_reads_in_json() {
        let mut settings = NavigationSettings::truth(2);
        settings.mode = NavigationMode::Ekf;
        settings.seed = 7;
        let comm = CommunicationSettings { preset: LinkPreset::Acoustic, spec: LinkSpec::acoustic(), master: 0 };
        let comp = |i: usize| ComponentError {
            name: STATE_NAMES[i],
            unit: "m",
            rms: 0.1 * i as f64,
            max_abs: 0.2,
            time_of_max: 3.0,
            within_3_sigma: 1.0,
        };
        let stats = NavigationErrorStats {
            steps: 100,
            components: std::array::from_fn(comp),
            nees: NeesStats { mean: 11.0, max: 30.0, lower_95: 4.4, upper_95: 23.3, inside_95: 0.93 },
        };
        let n = NavigationSummary::new(&settings, &comm, Some(&stats), &report(), &names()).unwrap();
        assert_eq!(n.channels[0].channel, "V2 -> V1 dvl[0]");
        assert_eq!(n.channels[1].channel, "V1 -> V2 commands");
        assert_eq!(n.master, "V1");
        let j = serde_json::to_value(&n).unwrap();
        assert_eq!(j["mode"], "ekf");
        assert_eq!(j["link"]["preset"], "acoustic");
        assert_eq!(j["link"]["rate_hz"], 0.5);
        assert_eq!(j["error"]["psi"]["rms"], 0.5);
        assert_eq!(j["nees"]["inside_95"], 0.93);
        assert_eq!(j["sensors"][1]["vehicle"], "V2");
        assert_eq!(j["sensors"][1]["sensors"][2]["kind"], "dvl");
        // the keys of the error object in state order
        let text = serde_json::to_string(&n.error).unwrap();
        let pos = |k: &str| text.find(&format!("\"{k}\":")).unwrap();
        assert!(pos("x") < pos("y") && pos("psi") < pos("u") && pos("q") < pos("r"), "{text}");
        // an ideal link serializes without infinities (summary.json stays finite)
        let ideal = NavigationSummary::new(
            &NavigationSettings::truth(2),
            &CommunicationSettings::default(),
            None,
            &report(),
            &names(),
        )
        .unwrap();
        assert!(crate::base::finite::check_finite(&ideal).is_ok());
        assert_eq!(ideal.link.rate_hz, None);
        assert!(ideal.link.describe().contains("unlimited rate"), "{}", ideal.link.describe());
        // an index outside the fleet is an error, not a made-up name
        let mut bad = report();
        bad.channels[0].from = 5;
        assert!(NavigationSummary::new(&settings, &comm, None, &bad, &names()).is_err());
        assert!(NavigationSummary::new(&settings, &comm, None, &report(), &names()[..1]).is_err());
    }
}
